# SPDX-License-Identifier: BSD-3-Clause
# CTest build_info_outside_git: cmake/write_build_info.cmake writes the commit "unknown" for a source
# tree outside git (a release tarball), also when that tree lies inside another repository (here: the
# checkout's own cmake/ folder, which is inside a work tree but not its top), and the version it was given.
#   cmake -DSOURCE_DIR=<phdlab source> -DWORK_DIR=<scratch folder> -P build_info_outside_git.cmake
set(tarball "${WORK_DIR}/build_info_outside_git")
file(REMOVE_RECURSE "${tarball}")
file(MAKE_DIRECTORY "${tarball}")
foreach(where "${tarball}" "${SOURCE_DIR}/cmake")
  set(header "${tarball}/phdlab_build_info.h")
  file(REMOVE "${header}")
  execute_process(COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${where} -DVERSION=9.8.7
    -DINPUT=${SOURCE_DIR}/cmake/phdlab_build_info.h.in -DOUTPUT=${header}
    -P ${SOURCE_DIR}/cmake/write_build_info.cmake RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR NOT EXISTS "${header}")
    message(FATAL_ERROR "write_build_info.cmake failed for ${where} (status ${rc})")
  endif()
  file(READ "${header}" text)
  if(NOT text MATCHES "#define PHDLAB_GIT_COMMIT \"unknown\"" OR NOT text MATCHES "#define PHDLAB_VERSION \"9.8.7\"")
    message(FATAL_ERROR "${where} (not the top of a git work tree) gave:\n${text}")
  endif()
endforeach()
file(REMOVE_RECURSE "${tarball}")

# SPDX-License-Identifier: BSD-3-Clause
# Writes OUTPUT from INPUT (phdlab_build_info.h.in) with PHDLAB_VERSION = VERSION (project(VERSION)) and
# PHDLAB_GIT_COMMIT = the commit SOURCE_DIR is checked out at, "-dirty" appended when tracked files differ
# from it, or "unknown" when SOURCE_DIR is not the top of a git work tree (a release tarball; also a
# tarball unpacked inside some other repository) or git is missing.
#
# Run at every build (cmake -P), so the commit is that of the build, not of the last configure; the file
# is only rewritten when its text changes, so an unchanged commit recompiles nothing.
#   cmake -DSOURCE_DIR=... -DVERSION=0.1.0 -DINPUT=... -DOUTPUT=... -P write_build_info.cmake
set(PHDLAB_VERSION "${VERSION}")
set(PHDLAB_GIT_COMMIT "unknown")
find_program(GIT_PROGRAM git)
if(GIT_PROGRAM)
  execute_process(COMMAND "${GIT_PROGRAM}" -C "${SOURCE_DIR}" rev-parse --show-toplevel HEAD
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0)
    string(REPLACE "\n" ";" out "${out}")
    list(GET out 0 top)
    list(GET out 1 commit)
    file(REAL_PATH "${top}" top)
    file(REAL_PATH "${SOURCE_DIR}" source)
    if(top STREQUAL source AND commit MATCHES "^[0-9a-f]+$")
      set(PHDLAB_GIT_COMMIT "${commit}")
      execute_process(COMMAND "${GIT_PROGRAM}" -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
        RESULT_VARIABLE rc OUTPUT_VARIABLE changes ERROR_QUIET)
      if(NOT rc EQUAL 0 OR NOT changes STREQUAL "")
        string(APPEND PHDLAB_GIT_COMMIT "-dirty")
      endif()
    endif()
  endif()
endif()
configure_file("${INPUT}" "${OUTPUT}" @ONLY)

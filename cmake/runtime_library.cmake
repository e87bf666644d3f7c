# SPDX-License-Identifier: BSD-3-Clause
# phd_runtime_library(<VAR> <library file>): what phd_render needs to dlopen a library it does not link
# (render/dynamic_library.h) and what the .deb must then depend on by hand (dpkg-shlibdeps only sees
# linked libraries):
#   <VAR>_SONAME   the library's SONAME (readelf -d), e.g. libOSMesa.so.8: the name dlopen loads
#   <VAR>_PACKAGE  the Debian package holding <dir>/<SONAME> (dpkg -S), e.g. libosmesa6; empty off Debian
#   <VAR>_DEPENDS  that package's Depends entry from its shlibs file (what dpkg-shlibdeps would write),
#                  e.g. "libosmesa6 (>= 10.2~)"; the bare package name without a shlibs file
find_program(PHD_READELF NAMES ${CMAKE_READELF} readelf REQUIRED)
find_program(PHD_DPKG dpkg)
find_program(PHD_DPKG_QUERY dpkg-query)

function(phd_runtime_library var library)
  execute_process(COMMAND ${PHD_READELF} -d ${library} OUTPUT_VARIABLE dynamic RESULT_VARIABLE rc ERROR_QUIET)
  if(NOT rc EQUAL 0 OR NOT dynamic MATCHES "Library soname: \\[([^]\n]+)\\]")
    message(FATAL_ERROR "${library}: no SONAME (readelf -d); phd_render loads it by its SONAME at run time")
  endif()
  set(soname ${CMAKE_MATCH_1})
  set(package "")
  set(depends "")
  if(PHD_DPKG)
    get_filename_component(dir ${library} DIRECTORY)
    execute_process(COMMAND ${PHD_DPKG} -S ${dir}/${soname} OUTPUT_VARIABLE owner RESULT_VARIABLE rc ERROR_QUIET)
    if(rc EQUAL 0 AND owner MATCHES "^([^:,\n]+)")
      set(package ${CMAKE_MATCH_1})
      set(depends ${package})
      execute_process(COMMAND ${PHD_DPKG_QUERY} --control-path ${package} shlibs OUTPUT_VARIABLE shlibs_file
        OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc ERROR_QUIET)
      if(rc EQUAL 0 AND EXISTS "${shlibs_file}")
        # Lines "<name> <major> <depends>" (libOSMesa.so.8 -> "libOSMesa 8 libosmesa6 (>= 10.2~)").
        string(REGEX MATCH "^(.+)\\.so\\.([^.]+)" _ ${soname})
        file(STRINGS ${shlibs_file} lines REGEX "^${CMAKE_MATCH_1} ${CMAKE_MATCH_2} ")
        if(lines)
          list(GET lines 0 line)
          string(REGEX MATCH "^[^ ]+ [^ ]+ (.+)$" _ "${line}")
          set(depends "${CMAKE_MATCH_1}")
        endif()
      endif()
    endif()
  endif()
  set(${var}_SONAME ${soname} PARENT_SCOPE)
  set(${var}_PACKAGE "${package}" PARENT_SCOPE)
  set(${var}_DEPENDS "${depends}" PARENT_SCOPE)
endfunction()

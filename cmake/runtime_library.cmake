# SPDX-License-Identifier: BSD-3-Clause
# phd_runtime_library(<VAR> <library file>): what phd_render needs to dlopen a library it does not link
# (render/dynamic_library.h) and what the .deb must then depend on by hand (dpkg-shlibdeps only sees
# linked libraries):
#   <VAR>_SONAME   the library's SONAME (readelf -d), e.g. libOSMesa.so.8: the name dlopen loads
#   <VAR>_PACKAGE  the Debian package holding <dir>/<SONAME> (dpkg -S), e.g. libosmesa6; empty off Debian
#   <VAR>_DEPENDS  that package's Depends entry from its shlibs file, e.g. "libosmesa6 (>= 10.2~)"; the
#                  bare package name without a shlibs file. (dpkg-shlibdeps would prefer a .symbols file
#                  where there is one, and so sometimes ask for an older minimum version.)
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
    # dpkg knows a file by the path its package installed; on a merged-/usr system the library may have
    # been found through /lib, and the SONAME may be a symlink: try those spellings.
    get_filename_component(dir ${library} DIRECTORY)
    file(REAL_PATH ${dir}/${soname} real)
    set(candidates ${dir}/${soname} ${real})
    foreach(path IN ITEMS ${dir}/${soname} ${real})
      if(path MATCHES "^/usr(/.*)$")
        list(APPEND candidates ${CMAKE_MATCH_1})
      else()
        list(APPEND candidates /usr${path})
      endif()
    endforeach()
    set(owner "")
    foreach(path IN LISTS candidates)
      execute_process(COMMAND ${PHD_DPKG} -S ${path} OUTPUT_VARIABLE out RESULT_VARIABLE rc ERROR_QUIET)
      if(rc EQUAL 0 AND out MATCHES "^([^,: \n]+(:[^,: \n]+)?):")
        set(owner ${CMAKE_MATCH_1})  # "libosmesa6:amd64": dpkg-query wants it as dpkg -S prints it
        break()
      endif()
    endforeach()
    if(owner MATCHES "^([^:]+)")
      set(package ${CMAKE_MATCH_1})
      set(depends ${package})
      execute_process(COMMAND ${PHD_DPKG_QUERY} --control-path ${owner} shlibs OUTPUT_VARIABLE shlibs_file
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
    else()
      message(WARNING "${library}: no Debian package holds ${soname} (dpkg -S); a .deb built here will not "
                      "depend on it, and a run that needs it names no package to install")
    endif()
  endif()
  set(${var}_SONAME ${soname} PARENT_SCOPE)
  set(${var}_PACKAGE "${package}" PARENT_SCOPE)
  set(${var}_DEPENDS "${depends}" PARENT_SCOPE)
endfunction()

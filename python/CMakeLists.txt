# SPDX-License-Identifier: BSD-3-Clause
# The Python module `phdlab` (pybind11 from Debian): the compiled core phdlab/_core and the pure-Python
# package around it, laid out under ${CMAKE_BINARY_DIR}/python so that PYTHONPATH=build/python imports
# it, and installed by `cmake --install` into the interpreter's site-packages (dist-packages on Debian).
#
# The interpreter is Debian's /usr/bin/python3 unless -DPython3_EXECUTABLE=... says otherwise, so that a
# pyenv or virtualenv python3 earlier on PATH does not pick headers the Debian packages do not serve.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the phdlab module")
endif()
set(_phdlab_python_missing "The Python module needs Debian's python3-dev and pybind11-dev (bash setup.sh installs them); \
or configure with -DPHDLAB_PYTHON=OFF to build without it")
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(NOT Python3_FOUND)
  message(FATAL_ERROR "${Python3_EXECUTABLE}: no Python 3 with its headers. ${_phdlab_python_missing}")
endif()
set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE})  # pybind11's own lookup follows the same interpreter
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "pybind11 not found. ${_phdlab_python_missing}")
endif()

# The module links the static libraries into a shared object: they are compiled position-independent.
set_target_properties(phd_controllers phd_physics phd_render phd_experiments PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(PHDLAB_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/phdlab)
# NO_EXTRAS: no link-time optimisation of the one file (the libraries it links are not LTO objects).
pybind11_add_module(phdlab_python MODULE NO_EXTRAS core.cc)
set_target_properties(phdlab_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${PHDLAB_PYTHON_DIR})
target_link_libraries(phdlab_python PRIVATE phd_experiments phd_warnings)

# The pure-Python files, copied beside _core whenever they change.
file(GLOB PHDLAB_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/phdlab/*.py)
set(PHDLAB_PYTHON_COPIES)
foreach(src IN LISTS PHDLAB_PYTHON_SOURCES)
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${PHDLAB_PYTHON_DIR}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${PHDLAB_PYTHON_DIR}/${name}
                     DEPENDS ${src} COMMENT "phdlab/${name}")
  list(APPEND PHDLAB_PYTHON_COPIES ${PHDLAB_PYTHON_DIR}/${name})
endforeach()
add_custom_target(phdlab_python_files ALL DEPENDS ${PHDLAB_PYTHON_COPIES})
add_dependencies(phdlab_python phdlab_python_files)

# Installed into site-packages: the interpreter's platform directory relative to its prefix (Debian's
# /usr/local/lib/python3.11/dist-packages gives lib/python3.11/dist-packages, on sys.path for the default
# install prefix /usr/local), so that `cmake --install build --prefix DIR` stays inside DIR.
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c [=[
import sys, sysconfig
p = sysconfig.get_path('platlib')
for prefix in ('/usr/local/', sys.prefix.rstrip('/') + '/'):
    if p.startswith(prefix):
        p = p[len(prefix):]
        break
print(p)
]=]
  OUTPUT_VARIABLE _phdlab_platlib OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
set(PHDLAB_PYTHON_INSTALL_DIR ${_phdlab_platlib} CACHE STRING
    "Where `cmake --install` puts the phdlab package, relative to the install prefix")
install(TARGETS phdlab_python LIBRARY DESTINATION ${PHDLAB_PYTHON_INSTALL_DIR}/phdlab COMPONENT python)
install(FILES ${PHDLAB_PYTHON_SOURCES} DESTINATION ${PHDLAB_PYTHON_INSTALL_DIR}/phdlab COMPONENT python)

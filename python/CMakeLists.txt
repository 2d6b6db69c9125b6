# The Python package `coevo` (issue 19): a pybind11 extension coevo._coevo over libcoevo plus the
# pure-Python modules of python/coevo/. Built into ${PROJECT_BINARY_DIR}/python/coevo, so that
# `PYTHONPATH=build/python python3 -c "import coevo"` works from the build tree, and installed
# into the prefix's Python path (COEVO_PYTHON_INSTALL_DIR). docs/python.md.
#
# Skipped (with a message, the rest of the build unchanged) when:
#  - COEVO_SANITIZE is ON: an extension built with AddressSanitizer can only be loaded by an
#    interpreter that was itself started with the ASan runtime preloaded, which python3 is not;
#  - no interpreter with the development files and NumPy is found (Debian: python3-dev,
#    python3-numpy), or pybind11 is missing (Debian: pybind11-dev).
if(COEVO_SANITIZE)
  message(STATUS "coevo Python bindings: OFF (COEVO_SANITIZE=ON: an ASan-built extension cannot be "
                 "loaded by a python3 that does not preload the ASan runtime)")
  return()
endif()

# The interpreter: /usr/bin/python3 (Debian's, with python3-numpy) unless -DPython_EXECUTABLE=...
# is given. A `python3` first on PATH (pyenv, a venv) often has no NumPy.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the coevo bindings and their tests")
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
if(NOT Python_FOUND)
  message(STATUS "coevo Python bindings: OFF (no Python 3 interpreter with development files; Debian: "
                 "python3-dev; scripts/install-deps.sh installs it)")
  return()
endif()
execute_process(COMMAND "${Python_EXECUTABLE}" -c "import numpy; print(numpy.__version__)"
                RESULT_VARIABLE _np_rc OUTPUT_VARIABLE _np_version ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT _np_rc EQUAL 0)
  message(STATUS "coevo Python bindings: OFF (${Python_EXECUTABLE} cannot import numpy; Debian: python3-numpy, "
                 "or configure with -DPython_EXECUTABLE=<an interpreter with numpy>)")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "coevo Python bindings: OFF (pybind11 not found; Debian: pybind11-dev)")
  return()
endif()
message(STATUS "coevo Python bindings: ON (${Python_EXECUTABLE}, Python ${Python_VERSION}, NumPy ${_np_version}, "
               "pybind11 ${pybind11_VERSION})")

set(_pkg "${PROJECT_BINARY_DIR}/python/coevo")
file(GLOB COEVO_PY_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
# NO_EXTRAS: no link-time optimization (it only slowed the link; the work is in libcoevo, compiled without it)
pybind11_add_module(coevo_python MODULE NO_EXTRAS ${COEVO_PY_SOURCES})
target_link_libraries(coevo_python PRIVATE coevo::coevo)
set_target_properties(coevo_python PROPERTIES OUTPUT_NAME _coevo LIBRARY_OUTPUT_DIRECTORY "${_pkg}")
coevo_set_warnings(coevo_python)

# The pure-Python part, copied next to the extension at build time (a change is picked up by the
# next build; the tests depend on the target).
file(GLOB COEVO_PY_FILES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/coevo/*.py")
set(_copied "")
foreach(f IN LISTS COEVO_PY_FILES)
  get_filename_component(n "${f}" NAME)
  add_custom_command(OUTPUT "${_pkg}/${n}" COMMAND ${CMAKE_COMMAND} -E copy_if_different "${f}" "${_pkg}/${n}"
                     DEPENDS "${f}" COMMENT "coevo Python package: ${n}")
  list(APPEND _copied "${_pkg}/${n}")
endforeach()
add_custom_target(coevo_python_files ALL DEPENDS ${_copied})
add_dependencies(coevo_python coevo_python_files)

# Install: Debian's interpreter looks in <prefix>/lib/python3.X/dist-packages (/usr/local and /usr
# alike); any other interpreter in its posix_prefix purelib (lib/python3.X/site-packages).
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
          "import sysconfig as s, sys; v = '%d.%d' % sys.version_info[:2]; print(('lib/python' + v + '/dist-packages') if 'deb_system' in s.get_scheme_names() else s.get_path('platlib', 'posix_prefix', vars={'base': '', 'platbase': ''}).lstrip('/'))"
  OUTPUT_VARIABLE _py_dest OUTPUT_STRIP_TRAILING_WHITESPACE)
set(COEVO_PYTHON_INSTALL_DIR "${_py_dest}" CACHE STRING "Where `coevo` is installed, relative to the prefix")
if(COEVO_INSTALL)
  # component python: `cmake --install build --component python` installs the package alone (libcoevo is
  # linked into the extension statically)
  install(TARGETS coevo_python LIBRARY DESTINATION "${COEVO_PYTHON_INSTALL_DIR}/coevo" COMPONENT python)
  install(FILES ${COEVO_PY_FILES} DESTINATION "${COEVO_PYTHON_INSTALL_DIR}/coevo" COMPONENT python)
endif()

# The pytest suite (label `python`). Registered from here, not from tests/ (which tests/CMakeLists.txt
# globs before this folder and examples/ are configured): tests/python/register.cmake.
if(COEVO_BUILD_TESTS)
  include("${PROJECT_SOURCE_DIR}/tests/python/register.cmake")
endif()

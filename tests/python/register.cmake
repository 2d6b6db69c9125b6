# The pytest suite of the Python bindings (label `python`), included from python/CMakeLists.txt
# once the extension target exists. One ctest per test file, run by the interpreter the
# extension was built for, with the package imported from the build tree.
execute_process(COMMAND "${Python_EXECUTABLE}" -c "import pytest" RESULT_VARIABLE _pytest_rc OUTPUT_QUIET ERROR_QUIET)
if(NOT _pytest_rc EQUAL 0)
  message(STATUS "coevo Python tests: skipped (${Python_EXECUTABLE} cannot import pytest; Debian: python3-pytest)")
  return()
endif()
get_filename_component(_coevo_py_shared "${COEVO_SHARED_DIR}" ABSOLUTE)
set(_coevo_py_env
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
    "COEVO_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "COEVO_SHARED_DIR=${_coevo_py_shared}"
    "COEVO_PYTHON=${Python_EXECUTABLE}"
    "MPLBACKEND=Agg"
    "PYTHONDONTWRITEBYTECODE=1"
    "COEVO_BUILD_DIR=${PROJECT_BINARY_DIR}"
    "COEVO_CMAKE=${CMAKE_COMMAND}")
if(COEVO_INSTALL)  # test_install.py: cmake --install into a scratch prefix, import from there
  list(APPEND _coevo_py_env "COEVO_PYTHON_INSTALL_DIR=${COEVO_PYTHON_INSTALL_DIR}")
endif()
if(TARGET coevo-market AND TARGET coevo-gne AND TARGET coevo-sdp AND TARGET coevo-design)
  list(APPEND _coevo_py_env "COEVO_CLI_DIR=$<TARGET_FILE_DIR:coevo-market>")
endif()
file(GLOB _coevo_py_tests CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/tests/python/test_*.py")
foreach(t IN LISTS _coevo_py_tests)
  get_filename_component(_n "${t}" NAME_WE)
  add_test(NAME python.${_n}
           COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider -rs "${t}"
           WORKING_DIRECTORY "${PROJECT_BINARY_DIR}")
  set_tests_properties(python.${_n} PROPERTIES LABELS python TIMEOUT 600 ENVIRONMENT "${_coevo_py_env}")
endforeach()

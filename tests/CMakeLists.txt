# The ctest suite. GoogleTest from Debian; every TEST is one ctest entry (gtest_discover_tests).
# Labels: unit, integration, slow, sdplib, gnep, soundness, package (docs/testing.md).
# `ctest -L unit`, `ctest -LE slow`.
find_package(GTest 1.10 REQUIRED CONFIG)
include(GoogleTest)

# Test support: shared helpers (tests/support) and the shared-data folder as an absolute path.
add_library(coevo_test_support INTERFACE)
target_include_directories(coevo_test_support INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/support")
get_filename_component(_coevo_shared "${COEVO_SHARED_DIR}" ABSOLUTE)
target_compile_definitions(coevo_test_support INTERFACE COEVO_SHARED_DIR="${_coevo_shared}")
target_link_libraries(coevo_test_support INTERFACE coevo::coevo GTest::gtest GTest::gmock)

# coevo_add_gtest(<name> SOURCES <files...> LABELS <labels...> [LIBS <targets...>])
function(coevo_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LABELS;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE coevo_test_support GTest::gtest_main ${ARG_LIBS})
  coevo_set_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 120)
endfunction()

# Each module keeps its tests in its own folder with its own CMakeLists.txt:
# tests/unit/<module>/, tests/sdplib/, tests/gnep/, tests/integration/, ...
file(GLOB _coevo_test_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/unit/*" "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir IN LISTS _coevo_test_dirs)
  get_filename_component(_name "${dir}" NAME)
  if(IS_DIRECTORY "${dir}" AND EXISTS "${dir}/CMakeLists.txt" AND NOT _name STREQUAL "package")
    add_subdirectory("${dir}")
  endif()
endforeach()

# The installed package: tests/package is a separate CMake project (a user's consumer). The ctest
# `package.consumer` installs this build tree into a scratch prefix, builds the consumer against it
# and runs it (tests/package/run.cmake). Not added with add_subdirectory: it must see only the
# installed files. The consumer gets the same compiler, launcher and (sanitizer) flags.
if(COEVO_INSTALL)
  set(_pkg_flags "${CMAKE_CXX_FLAGS}")
  set(_pkg_link "")
  if(COEVO_SANITIZE)
    string(APPEND _pkg_flags " -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined")
    set(_pkg_link "-fsanitize=address,undefined")
  endif()
  set(_pkg_type "${CMAKE_BUILD_TYPE}")
  if(NOT _pkg_type)
    set(_pkg_type Release)
  endif()
  string(TOUPPER "${_pkg_type}" _pkg_cfg)
  add_test(NAME package.consumer
           COMMAND ${CMAKE_COMMAND}
                   "-DBUILD_DIR=${PROJECT_BINARY_DIR}"
                   "-DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/package"
                   "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package"
                   "-DBUILD_TYPE=${_pkg_type}"
                   "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
                   "-DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}"
                   "-DCXX_FLAGS=${_pkg_flags}"
                   "-DLINKER_FLAGS=${_pkg_link}"
                   "-DCONFIG_FLAGS=${CMAKE_CXX_FLAGS_${_pkg_cfg}}"
                   "-DEXPECT_TOOLS=${COEVO_BUILD_EXAMPLES}"
                   -P "${CMAKE_CURRENT_SOURCE_DIR}/package/run.cmake")
  # RUN_SERIAL: it compiles a translation unit of the whole public API (2 cores shared with ctest -j).
  set_tests_properties(package.consumer PROPERTIES LABELS package TIMEOUT 900 RUN_SERIAL TRUE)
endif()

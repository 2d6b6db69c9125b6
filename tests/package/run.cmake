# ctest `package.consumer`: installs the build tree into a fresh prefix, configures and builds the
# consumer project tests/package against that prefix only, and runs it. Fails (non-zero exit, the
# failing step's output printed) when any step fails. Variables (from tests/CMakeLists.txt):
#   BUILD_DIR  the coevo build tree      SOURCE_DIR  tests/package       WORK_DIR  scratch folder
#   BUILD_TYPE, CXX_COMPILER, LAUNCHER, CXX_FLAGS, LINKER_FLAGS, CONFIG_FLAGS (passed to the consumer)
#   EXPECT_TOOLS  "ON" when the command-line tools were built (then bin/coevo-info must be installed)
cmake_minimum_required(VERSION 3.21)
foreach(v BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "package test: ${v} is not set")
  endif()
endforeach()

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "package test: ${what} failed (exit ${rc})\n${out}\n${err}")
  endif()
  message(STATUS "package test: ${what}: ok")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

set(prefix "${WORK_DIR}/prefix")
set(consumer "${WORK_DIR}/consumer")
file(REMOVE_RECURSE "${prefix}" "${consumer}")

run_step("cmake --install ${BUILD_DIR} --prefix ${prefix}"
         "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}")
if(NOT EXISTS "${prefix}/include/coevo/coevo.hpp")
  message(FATAL_ERROR "package test: ${prefix}/include/coevo/coevo.hpp was not installed")
endif()
if(EXPECT_TOOLS AND NOT EXISTS "${prefix}/bin/coevo-info")
  message(FATAL_ERROR "package test: the tools were built but ${prefix}/bin/coevo-info was not installed")
endif()

set(args -S "${SOURCE_DIR}" -B "${consumer}" "-DCMAKE_PREFIX_PATH=${prefix}"
         "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
if(LAUNCHER)
  list(APPEND args "-DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER}")
endif()
if(CXX_FLAGS)
  list(APPEND args "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}")
endif()
if(LINKER_FLAGS)
  list(APPEND args "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}")
endif()
if(CONFIG_FLAGS)
  string(TOUPPER "${BUILD_TYPE}" _cfg)
  list(APPEND args "-DCMAKE_CXX_FLAGS_${_cfg}=${CONFIG_FLAGS}")
endif()
run_step("configure the consumer against ${prefix}" "${CMAKE_COMMAND}" ${args})
run_step("build the consumer" "${CMAKE_COMMAND}" --build "${consumer}")
run_step("run the consumer" "${consumer}/app")
message(STATUS "${step_output}")

# Fuzzing of the file readers (docs/fuzzing.md).
# Always: one replay driver per target (the target's LLVMFuzzerTestOneInput + replay_main.cpp),
# run by ctest (label unit) over corpus/<target>/ and regressions/<target>/, so that every build,
# including CI's gcc + ASan/UBSan pass, replays the seed corpus and every crash ever found.
# With -DCOEVO_BUILD_FUZZERS=ON (clang; the top-level CMakeLists.txt instruments everything):
# the libFuzzer executables fuzz_<target>, run by scripts/fuzz.sh.
set(_coevo_fuzz_targets sdpa instance edge_list gnep problem solution)
if(COEVO_BUILD_FUZZERS)
  # The fuzzers link only the readers and what they call (src/sdp/sdpa_io.cpp, src/dynamics/,
  # the CHOLMOD adapter), instrumented: the whole library under ASan + coverage builds for over
  # an hour on two cores and none of the rest is reached from a reader.
  file(GLOB _coevo_fuzz_dynamics CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/dynamics/*.cpp")
  add_library(coevo_fuzz_readers STATIC "${PROJECT_SOURCE_DIR}/src/sdp/sdpa_io.cpp"
              ${_coevo_fuzz_dynamics} "${PROJECT_SOURCE_DIR}/src/linalg/cholmod.cpp")
  target_compile_features(coevo_fuzz_readers PUBLIC cxx_std_20)
  target_include_directories(coevo_fuzz_readers PUBLIC "${PROJECT_SOURCE_DIR}/include"
                                                       "${PROJECT_BINARY_DIR}/include")
  target_link_libraries(coevo_fuzz_readers PUBLIC Eigen3::Eigen
                        PRIVATE nlohmann_json::nlohmann_json Spectra::Spectra)
  if(COEVO_HAS_CHOLMOD)
    target_link_libraries(coevo_fuzz_readers PRIVATE SuiteSparse::CHOLMOD)
  endif()
  # The gnep-anchor/1 reader builds a FileGame: it needs the GNE sets (and the Ipopt projection
  # onto a ConvexSet they call), constants_of_jacobian (quadratic_game.cpp), with muparser.
  set(_coevo_fuzz_gne file_game.cpp sets.cpp quadratic_game.cpp ipopt_projection.cpp)
  list(TRANSFORM _coevo_fuzz_gne PREPEND "${PROJECT_SOURCE_DIR}/src/gne/")
  add_library(coevo_fuzz_gne STATIC ${_coevo_fuzz_gne} "${PROJECT_SOURCE_DIR}/src/nlp/ipopt.cpp")
  target_link_libraries(coevo_fuzz_gne PUBLIC coevo_fuzz_readers
                        PRIVATE nlohmann_json::nlohmann_json muparser::muparser)
  if(COEVO_HAS_IPOPT)
    target_link_libraries(coevo_fuzz_gne PRIVATE Ipopt::Ipopt)
  endif()
endif()
foreach(t IN LISTS _coevo_fuzz_targets)
  add_executable(coevo_fuzz_replay_${t} fuzz_${t}.cpp replay_main.cpp)
  # tool_output.hpp: the tools' output layer (examples/cli_output.hpp) and nlohmann-json
  target_include_directories(coevo_fuzz_replay_${t} PRIVATE "${PROJECT_SOURCE_DIR}/examples")
  target_link_libraries(coevo_fuzz_replay_${t} PRIVATE coevo::coevo nlohmann_json::nlohmann_json)
  coevo_set_warnings(coevo_fuzz_replay_${t})
  add_test(NAME fuzz.replay.${t}
           COMMAND coevo_fuzz_replay_${t} "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}"
                   "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t}")
  set_tests_properties(fuzz.replay.${t} PROPERTIES LABELS unit TIMEOUT 120)
  if(COEVO_BUILD_FUZZERS)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_include_directories(fuzz_${t} PRIVATE "${PROJECT_SOURCE_DIR}/examples")
    if(t STREQUAL "gnep")
      target_link_libraries(fuzz_${t} PRIVATE coevo_fuzz_gne nlohmann_json::nlohmann_json)
    elseif(t STREQUAL "problem")  # the coevo-problem/1 reader: src/problem/ on the GNE sets and QuadraticGame
      # (expression.cpp: the expression costs f_i, muparser)
      target_sources(fuzz_${t} PRIVATE "${PROJECT_SOURCE_DIR}/src/problem/problem.cpp" "${PROJECT_SOURCE_DIR}/src/problem/io.cpp"
                                       "${PROJECT_SOURCE_DIR}/src/problem/expression.cpp")
      target_link_libraries(fuzz_${t} PRIVATE coevo_fuzz_gne nlohmann_json::nlohmann_json muparser::muparser)
    elseif(t STREQUAL "solution")  # parse_solution and the check --check-solution prints (certificate.cpp)
      target_sources(fuzz_${t} PRIVATE "${PROJECT_SOURCE_DIR}/src/sdp/certificate.cpp")
      target_link_libraries(fuzz_${t} PRIVATE coevo_fuzz_readers nlohmann_json::nlohmann_json)
    else()
      target_link_libraries(fuzz_${t} PRIVATE coevo_fuzz_readers nlohmann_json::nlohmann_json)
    endif()
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    coevo_set_warnings(fuzz_${t})
  endif()
endforeach()

# The in-memory entry points and the limits the fuzz targets rely on.
coevo_add_gtest(coevo_fuzz_reader_tests SOURCES reader_limits_test.cpp tool_output_test.cpp LABELS unit)
target_include_directories(coevo_fuzz_reader_tests PRIVATE "${PROJECT_SOURCE_DIR}/examples")
target_link_libraries(coevo_fuzz_reader_tests PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(coevo_fuzz_reader_tests PRIVATE COEVO_FUZZ_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus")

# GoogleTest suite: tests/ mirrors src/ one file per source file; tests/scripts holds whole runs.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB_RECURSE TALUS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
add_executable(talus_tests ${TALUS_TEST_SOURCES})
target_link_libraries(talus_tests PRIVATE talus_lib GTest::gtest GTest::gmock GTest::gtest_main)
target_include_directories(talus_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(talus_tests PRIVATE
  TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TALUS_BINARY="$<TARGET_FILE:talus>")
add_dependencies(talus_tests talus)
gtest_discover_tests(talus_tests WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} DISCOVERY_TIMEOUT 60)

# Replays the fuzzer's corpus through the parser (gcc build; the libFuzzer build is TALUS_FUZZ).
add_executable(fuzz_replay fuzz/fuzz_parser.cpp fuzz/replay_main.cpp)
target_link_libraries(fuzz_replay PRIVATE talus_lib)
add_test(NAME fuzz_corpus_replay COMMAND fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)

if(TALUS_FUZZ)
  add_executable(fuzz_parser fuzz/fuzz_parser.cpp)
  # Configure the whole build with CMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined so
  # that the library is instrumented too (README, "Fuzzing the parser").
  target_compile_options(fuzz_parser PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_parser PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_parser PRIVATE talus_lib)
endif()

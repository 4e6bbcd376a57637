# One test executable per module, mirroring core/ and server/. Corpus tests skip when ../shared/corpus is absent.
set(UNFOLD_CORPUS_DIR "${PROJECT_SOURCE_DIR}/../shared/corpus" CACHE PATH "The shared test corpus")
set(UNFOLD_UVJUDGE "${PROJECT_SOURCE_DIR}/../shared/tools/uvjudge/uvjudge.mjs" CACHE FILEPATH "uvjudge")

add_library(unfold_test_support STATIC support/fixtures.cpp support/corpus.cpp support/uvjudge_runner.cpp support/server_process.cpp)
target_include_directories(unfold_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(unfold_test_support PUBLIC
  UNFOLD_CORPUS_DIR="${UNFOLD_CORPUS_DIR}" UNFOLD_UVJUDGE="${UNFOLD_UVJUDGE}")
target_link_libraries(unfold_test_support PUBLIC unfold::core GTest::gtest GTest::gtest_main PRIVATE unfold_warnings)

# Adds a GoogleTest executable; tests are discovered at test time so a missing corpus never breaks the build.
function(unfold_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE unfold_test_support unfold_warnings)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
endfunction()

foreach(dir core/common core/mesh core/io core/segment core/param core/pack core/metrics core/pipeline core/preview server
    client pool)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Benchmarks: built with the tests, run by hand (scripts/bench.sh), never by ctest.
add_executable(unfold-bench bench/stage_bench.cpp)
target_link_libraries(unfold-bench PRIVATE unfold::client unfold::pool unfold_warnings)
add_executable(unfold-components-bench bench/components_bench.cpp)
target_link_libraries(unfold-components-bench PRIVATE unfold_test_support unfold_warnings)

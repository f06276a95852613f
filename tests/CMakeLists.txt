include(GoogleTest)
file(GLOB TEST_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(lightwarp_test_support STATIC ${TEST_SUPPORT_SOURCES})
target_include_directories(lightwarp_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(lightwarp_test_support PUBLIC lightwarp::engine GTest::gtest lightwarp_warnings)
target_compile_definitions(lightwarp_test_support PUBLIC LIGHTWARP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One executable per test file: a broken file does not stop the others from building,
# and ctest runs them in parallel.
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(test_source ${TEST_SOURCES})
  get_filename_component(test_name ${test_source} NAME_WE)
  add_executable(${test_name} ${test_source})
  # Passes linked directly (an OBJECT library): every node's registrar is in the program.
  target_link_libraries(${test_name} PRIVATE lightwarp::passes lightwarp_test_support GTest::gtest_main lightwarp_warnings)
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
# The program tests run the real binary.
target_compile_definitions(test_cli PRIVATE LIGHTWARP_CLI="$<TARGET_FILE:lightwarp>")
add_dependencies(test_cli lightwarp)

if(LIGHTWARP_BUILD_BENCHMARKS)
  file(GLOB BENCHMARK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/bench_*.cpp)
  foreach(benchmark_source ${BENCHMARK_SOURCES})
    get_filename_component(benchmark_name ${benchmark_source} NAME_WE)
    add_executable(${benchmark_name} ${benchmark_source})
    target_link_libraries(${benchmark_name} PRIVATE lightwarp::engine benchmark::benchmark lightwarp_warnings)
    target_compile_definitions(${benchmark_name} PRIVATE LIGHTWARP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
endif()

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
  # lightwarp::passes links every member of the passes archive: every node registers.
  target_link_libraries(${test_name} PRIVATE lightwarp::passes lightwarp_reference lightwarp_test_support GTest::gtest_main
                                             lightwarp_warnings)
  set(test_properties TIMEOUT 600)
  if(test_name STREQUAL "test_view")
    # xvfb-run -a picks a free display number racily: one viewer test at a time.
    list(APPEND test_properties RESOURCE_LOCK xvfb)
  endif()
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60 PROPERTIES ${test_properties})
endforeach()
# The program tests run the real binary.
target_compile_definitions(test_cli PRIVATE LIGHTWARP_CLI="$<TARGET_FILE:lightwarp>")
add_dependencies(test_cli lightwarp)
# The installed-package test installs this build and builds samples/embedding against it.
target_compile_definitions(test_embedding PRIVATE LIGHTWARP_CLI="$<TARGET_FILE:lightwarp>"
  LIGHTWARP_BINARY_DIR="${PROJECT_BINARY_DIR}" LIGHTWARP_CMAKE_COMMAND="${CMAKE_COMMAND}"
  LIGHTWARP_CMAKE_GENERATOR="${CMAKE_GENERATOR}" LIGHTWARP_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}"
  LIGHTWARP_INSTALLABLE=$<NOT:$<BOOL:${LIGHTWARP_SANITIZE}>>)
add_dependencies(test_embedding lightwarp lightwarp_passes_library)
target_compile_definitions(test_view PRIVATE LIGHTWARP_CLI="$<TARGET_FILE:lightwarp>")
add_dependencies(test_view lightwarp)
target_compile_definitions(test_gallery_page PRIVATE LIGHTWARP_CLI="$<TARGET_FILE:lightwarp>")
add_dependencies(test_gallery_page lightwarp)

if(LIGHTWARP_BUILD_BENCHMARKS)
  file(GLOB BENCHMARK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/bench_*.cpp)
  foreach(benchmark_source ${BENCHMARK_SOURCES})
    get_filename_component(benchmark_name ${benchmark_source} NAME_WE)
    add_executable(${benchmark_name} ${benchmark_source})
    target_link_libraries(${benchmark_name} PRIVATE lightwarp::engine benchmark::benchmark lightwarp_warnings)
    target_compile_definitions(${benchmark_name} PRIVATE LIGHTWARP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
# The Python module's tests (tests/python, Debian's pytest) against Debian's interpreter and
# the CLI of this build; PYTHONPATH finds the module in the build tree.
if(LIGHTWARP_PYTHON_MODULE)
  add_test(NAME python COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python PROPERTIES TIMEOUT 900 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;LIGHTWARP_CLI=$<TARGET_FILE:lightwarp>;LIGHTWARP_BINARY_DIR=${PROJECT_BINARY_DIR};LIGHTWARP_CMAKE=${CMAKE_COMMAND}")
endif()
# Replays the fuzz targets' committed inputs through their harness (fuzz/).
target_link_libraries(test_fuzz_inputs PRIVATE lightwarp_fuzz_harness)

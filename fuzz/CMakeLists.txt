# The fuzz targets (docs/fuzzing.md). The harness is built with the tests, whose
# test_fuzz_inputs replays the committed seeds and regression inputs; the libFuzzer
# programs only with LIGHTWARP_FUZZ=ON (clang).
add_library(lightwarp_fuzz_harness OBJECT harness.cpp)
target_include_directories(lightwarp_fuzz_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lightwarp_fuzz_harness PUBLIC lightwarp::passes PRIVATE lightwarp_warnings)
target_compile_definitions(lightwarp_fuzz_harness PUBLIC LIGHTWARP_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

if(LIGHTWARP_FUZZ)
  foreach(fuzz_target gltf_memory gltf_files environment_map graph_json set_param shader_includes mesh_ply mesh_obj
                      mesh_stl)
    add_executable(fuzz_${fuzz_target} fuzz_target.cpp)
    target_compile_definitions(fuzz_${fuzz_target} PRIVATE LIGHTWARP_FUZZ_TARGET="${fuzz_target}")
    target_link_libraries(fuzz_${fuzz_target} PRIVATE lightwarp_fuzz_harness lightwarp::passes lightwarp_warnings)
    target_link_options(fuzz_${fuzz_target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

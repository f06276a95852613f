# An application that owns its Vulkan device and embeds lightwarp's nodes. Built two ways:
# inside lightwarp's build, and as an out-of-tree consumer of an installed lightwarp
# (tests/test_embedding.cpp: cmake -S samples/embedding -DCMAKE_PREFIX_PATH=<prefix>).
cmake_minimum_required(VERSION 3.25)
project(lightwarp_embedding LANGUAGES CXX)

if(NOT TARGET lightwarp::passes)
  find_package(lightwarp 0.2 CONFIG REQUIRED)
endif()

add_executable(embedding main.cpp host_device.cpp host_gbuffer.cpp host_gbuffer_node.cpp)
target_compile_features(embedding PRIVATE cxx_std_20)
target_link_libraries(embedding PRIVATE lightwarp::passes)
target_compile_definitions(embedding PRIVATE EMBEDDING_SHADER_DIR="${CMAKE_CURRENT_SOURCE_DIR}/shaders")

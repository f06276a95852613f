# A third-party node, built apart from passes/ (OBJECT library: its registrar must be linked).
add_library(lightwarp_custom_node_example OBJECT custom_node/desaturate_node.cpp)
target_link_libraries(lightwarp_custom_node_example PUBLIC lightwarp::engine PRIVATE lightwarp_warnings)
target_compile_definitions(lightwarp_custom_node_example PRIVATE
  LIGHTWARP_CUSTOM_NODE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/custom_node")

file(GLOB LIGHTWARP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lightwarp/*.cpp)
add_executable(lightwarp ${LIGHTWARP_CLI_SOURCES})
target_link_libraries(lightwarp PRIVATE lightwarp::passes lightwarp_custom_node_example lightwarp_warnings)
add_subdirectory(embedding)

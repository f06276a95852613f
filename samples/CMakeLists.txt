# A third-party node, built apart from passes/ (OBJECT library: its registrar must be linked).
add_library(lightwarp_custom_node_example OBJECT custom_node/desaturate_node.cpp)
target_link_libraries(lightwarp_custom_node_example PUBLIC lightwarp::engine PRIVATE lightwarp_warnings)
target_compile_definitions(lightwarp_custom_node_example PRIVATE
  LIGHTWARP_CUSTOM_NODE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/custom_node")

# Dear ImGui's GLFW and Vulkan backends: Debian's libimgui-dev ships them as sources to
# compile into the program (docs/viewer.md); built as they are, without our warnings.
add_library(lightwarp_imgui_backends STATIC
  ${IMGUI_BACKEND_DIR}/imgui_impl_glfw.cpp ${IMGUI_BACKEND_DIR}/imgui_impl_vulkan.cpp)
target_link_libraries(lightwarp_imgui_backends PUBLIC PkgConfig::imgui glfw Vulkan::Vulkan)
target_include_directories(lightwarp_imgui_backends PUBLIC ${IMGUI_INCLUDE_DIR} ${IMGUI_INCLUDE_DIR}/backends)

# The `lightwarp` program: its commands, and the viewer's sources for `lightwarp view`. What
# the commands share with the Python module (options, scene and graph set-up, the render run,
# comparisons) is a library of its own: everything in lightwarp/ but main.cpp and command_*.cpp.
file(GLOB LIGHTWARP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lightwarp/*.cpp)
set(LIGHTWARP_COMMAND_SOURCES ${LIGHTWARP_CLI_SOURCES})
list(FILTER LIGHTWARP_COMMAND_SOURCES INCLUDE REGEX "/(main|command_[a-z_]+)\\.cpp$")
list(FILTER LIGHTWARP_CLI_SOURCES EXCLUDE REGEX "/(main|command_[a-z_]+)\\.cpp$")
add_library(lightwarp_cli_core STATIC ${LIGHTWARP_CLI_SOURCES})
target_include_directories(lightwarp_cli_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/lightwarp)
target_link_libraries(lightwarp_cli_core PUBLIC lightwarp::passes PRIVATE lightwarp_warnings)
file(GLOB LIGHTWARP_VIEW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/view/*.cpp)
add_executable(lightwarp ${LIGHTWARP_COMMAND_SOURCES} ${LIGHTWARP_VIEW_SOURCES})
target_include_directories(lightwarp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/view)
target_link_libraries(lightwarp PRIVATE lightwarp_cli_core lightwarp_custom_node_example lightwarp_imgui_backends
                                        lightwarp_warnings)
if(LIGHTWARP_PYTHON_MODULE)
  add_subdirectory(python)
endif()
add_subdirectory(embedding)

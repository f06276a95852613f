file(GLOB ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(lightwarp_engine STATIC ${ENGINE_SOURCES})
add_library(lightwarp::engine ALIAS lightwarp_engine)
target_include_directories(lightwarp_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lightwarp_engine
  PUBLIC Vulkan::Vulkan glm::glm nlohmann_json::nlohmann_json
  PRIVATE lightwarp_warnings glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits
          TinyGLTF::TinyGLTF OpenImageIO::OpenImageIO Threads::Threads)
target_compile_definitions(lightwarp_engine PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS)
# Where the engine looks for shaders when LIGHTWARP_SHADER_PATH is not set.
target_compile_definitions(lightwarp_engine PRIVATE
  LIGHTWARP_DEFAULT_SHADER_DIR="${PROJECT_SOURCE_DIR}/shaders")

file(GLOB ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# Static by default, shared with BUILD_SHARED_LIBS=ON.
add_library(lightwarp_engine ${ENGINE_SOURCES})
add_library(lightwarp::engine ALIAS lightwarp_engine)
set_target_properties(lightwarp_engine PROPERTIES EXPORT_NAME engine OUTPUT_NAME lightwarp_engine
                                                  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MINOR})
target_include_directories(lightwarp_engine PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lightwarp_engine
  PUBLIC Vulkan::Vulkan glm::glm nlohmann_json::nlohmann_json
  PRIVATE $<BUILD_INTERFACE:lightwarp_warnings> glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits
          meshoptimizer::meshoptimizer
          TinyGLTF::TinyGLTF OpenImageIO::OpenImageIO Threads::Threads)
target_compile_definitions(lightwarp_engine PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS)
# Where programs find the nodes' GLSL (lw::packageShaderPaths(), inline in shader.hpp): the
# source tree for targets of this build, the installed copy for consumers of the package.
# An interface definition only: the library itself is compiled without any path.
target_compile_definitions(lightwarp_engine INTERFACE
  "$<BUILD_INTERFACE:LIGHTWARP_PACKAGE_SHADER_DIR=\"${PROJECT_SOURCE_DIR}/shaders\">"
  "$<INSTALL_INTERFACE:LIGHTWARP_PACKAGE_SHADER_DIR=\"$<INSTALL_PREFIX>/${LIGHTWARP_INSTALL_SHADERDIR}\">")

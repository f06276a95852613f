# Every dependency is a Debian 12 package (see scripts/setup.sh); nothing is downloaded.
find_package(Vulkan 1.3 REQUIRED)
find_package(glslang REQUIRED CONFIG)
find_package(glm REQUIRED CONFIG)
find_package(glfw3 REQUIRED CONFIG)
find_package(TinyGLTF REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(OpenImageIO REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(meshoptimizer CONFIG REQUIRED)
# Dear ImGui (libimgui-dev): the library through pkg-config; its backends are sources.
find_package(PkgConfig REQUIRED)
pkg_check_modules(imgui REQUIRED IMPORTED_TARGET imgui)
find_path(IMGUI_INCLUDE_DIR backends/imgui_impl_vulkan.h PATH_SUFFIXES imgui REQUIRED)
find_path(IMGUI_BACKEND_DIR imgui_impl_vulkan.cpp PATHS /usr/share/doc/libimgui-dev/examples/backends REQUIRED NO_DEFAULT_PATH)

include(${CMAKE_CURRENT_LIST_DIR}/OpenImageIOFixup.cmake)

if(LIGHTWARP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(LIGHTWARP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

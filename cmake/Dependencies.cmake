# Every dependency is a Debian 12 package (see scripts/setup.sh); nothing is downloaded.
find_package(Vulkan 1.3 REQUIRED)
find_package(glslang REQUIRED CONFIG)
find_package(glm REQUIRED CONFIG)
find_package(glfw3 REQUIRED CONFIG)
find_package(TinyGLTF REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(OpenImageIO REQUIRED CONFIG)
find_package(Threads REQUIRED)
# Dear ImGui (libimgui-dev): the library through pkg-config; its backends are sources.
find_package(PkgConfig REQUIRED)
pkg_check_modules(imgui REQUIRED IMPORTED_TARGET imgui)
find_path(IMGUI_INCLUDE_DIR backends/imgui_impl_vulkan.h PATH_SUFFIXES imgui REQUIRED)
find_path(IMGUI_BACKEND_DIR imgui_impl_vulkan.cpp PATHS /usr/share/doc/libimgui-dev/examples/backends REQUIRED NO_DEFAULT_PATH)

# Debian 12's OpenImageIO config lists /usr/include/opencv4, which only exists when
# OpenCV is installed; CMake refuses a missing include directory, so drop it.
foreach(oiio_target OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  if(TARGET ${oiio_target})
    get_target_property(oiio_includes ${oiio_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(oiio_includes)
      list(FILTER oiio_includes EXCLUDE REGEX "opencv")
      set_target_properties(${oiio_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${oiio_includes}")
    endif()
  endif()
endforeach()

if(LIGHTWARP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(LIGHTWARP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

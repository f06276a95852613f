# `cmake --install`: headers, the two libraries, the GLSL the nodes compile at run time, and
# a relocatable CMake package (find_package(lightwarp 0.2 CONFIG)) plus lightwarp.pc.
# Layout and use: docs/install.md.
include(CMakePackageConfigHelpers)

install(DIRECTORY engine/include/lightwarp passes/include/lightwarp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The headers include the constants they share with the shaders from their own folder.
install(FILES shaders/include/shared_constants.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lightwarp)
install(DIRECTORY shaders/ DESTINATION ${LIGHTWARP_INSTALL_SHADERDIR})
install(TARGETS lightwarp_engine lightwarp_passes_library lightwarp_passes EXPORT lightwarpTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT lightwarpTargets NAMESPACE lightwarp:: DESTINATION ${LIGHTWARP_INSTALL_CMAKEDIR})

configure_package_config_file(cmake/lightwarpConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/lightwarpConfig.cmake
                              INSTALL_DESTINATION ${LIGHTWARP_INSTALL_CMAKEDIR}
                              PATH_VARS LIGHTWARP_INSTALL_SHADERDIR)
# 0.x: a minor version may break the API, so only the same minor version is compatible.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lightwarpConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lightwarpConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/lightwarpConfigVersion.cmake
              cmake/OpenImageIOFixup.cmake
        DESTINATION ${LIGHTWARP_INSTALL_CMAKEDIR})

if(BUILD_SHARED_LIBS)
  # Nothing references the passes library: keep it needed even under --as-needed.
  set(LIGHTWARP_PC_LIBS "-Wl,--push-state,--no-as-needed -llightwarp_passes -Wl,--pop-state -llightwarp_engine")
  set(LIGHTWARP_PC_PRIVATE "")
else()
  set(LIGHTWARP_PC_LIBS "-Wl,--whole-archive -llightwarp_passes -Wl,--no-whole-archive -llightwarp_engine")
  # glslang's archives in the order its CMake targets link them (what lightwarp uses of them).
  set(LIGHTWARP_PC_PRIVATE "-lSPIRV -lSPIRV-Tools-opt -lSPIRV-Tools -lSPIRV-Tools-link -lglslang-default-resource-limits -lglslang -lMachineIndependent -lOSDependent -lGenericCodeGen -lOGLCompiler -lmeshoptimizer -lpthread")
endif()
# Relocatable like the CMake package: the prefix is found from the .pc file's own folder.
file(RELATIVE_PATH LIGHTWARP_PC_PREFIX_FROM_PCFILEDIR ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
configure_file(cmake/lightwarp.pc.in ${CMAKE_CURRENT_BINARY_DIR}/lightwarp.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lightwarp.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

file(GLOB PASS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lightwarp_passes_library ${PASS_SOURCES})
set_target_properties(lightwarp_passes_library PROPERTIES EXPORT_NAME passes_library OUTPUT_NAME lightwarp_passes
                                                          VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MINOR})
# shared_constants.h, which the headers and the shaders both include, is installed with the headers.
target_include_directories(lightwarp_passes_library PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                           $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                                           $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/shaders/include>
                                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lightwarp_passes_library PUBLIC lightwarp::engine PRIVATE $<BUILD_INTERFACE:lightwarp_warnings>)

# Nodes register themselves through static registrars that nothing references, so a program
# must take every member of the static archive (a shared library runs them when loaded).
# lightwarp::passes is what programs link: it says so once, for the build and the package.
add_library(lightwarp_passes INTERFACE)
add_library(lightwarp::passes ALIAS lightwarp_passes)
set_target_properties(lightwarp_passes PROPERTIES EXPORT_NAME passes)
if(BUILD_SHARED_LIBS)
  # Nothing references the shared library either: keep it needed under --as-needed.
  target_link_libraries(lightwarp_passes INTERFACE "-Wl,--push-state,--no-as-needed" lightwarp_passes_library "-Wl,--pop-state")
else()
  # The export does not rename targets inside $<LINK_LIBRARY>: name each side's target.
  target_link_libraries(lightwarp_passes INTERFACE
    "$<BUILD_INTERFACE:$<LINK_LIBRARY:WHOLE_ARCHIVE,lightwarp_passes_library>>"
    "$<INSTALL_INTERFACE:$<LINK_LIBRARY:WHOLE_ARCHIVE,lightwarp::passes_library>>")
endif()

# The double-precision twins the tests check the GPU against (lw::reference): built for the
# tests and fuzzers only, never installed.
if(LIGHTWARP_BUILD_TESTS)
  add_subdirectory(reference)
endif()

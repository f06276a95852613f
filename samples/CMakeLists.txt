file(GLOB LIGHTWARP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lightwarp/*.cpp)
add_executable(lightwarp ${LIGHTWARP_CLI_SOURCES})
target_link_libraries(lightwarp PRIVATE lightwarp::passes lightwarp_warnings)

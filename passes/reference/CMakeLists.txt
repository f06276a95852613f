file(GLOB REFERENCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lightwarp_reference STATIC ${REFERENCE_SOURCES})
target_include_directories(lightwarp_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Through lightwarp::passes, as its users link the passes (the whole archive: a second,
# plain link of the archive is refused).
target_link_libraries(lightwarp_reference PUBLIC lightwarp::passes PRIVATE lightwarp_warnings)

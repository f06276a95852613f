# Nodes register themselves through static registrars; an OBJECT library keeps every
# registrar in the final program (a static archive would let the linker drop them).
file(GLOB PASS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lightwarp_passes OBJECT ${PASS_SOURCES})
add_library(lightwarp::passes ALIAS lightwarp_passes)
target_include_directories(lightwarp_passes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lightwarp_passes PUBLIC lightwarp::engine PRIVATE lightwarp_warnings)

# LIGHTWARP_SANITIZE: AddressSanitizer + UndefinedBehaviorSanitizer for everything built
# here; any report ends the program (no recovery), so a test with one fails. The
# suppressions in tests/sanitizers/ cover only the Vulkan loader, Mesa and the validation
# layers (docs/fuzzing.md). LIGHTWARP_FUZZ (clang) adds libFuzzer's coverage
# instrumentation and the fuzz/ programs; it implies LIGHTWARP_SANITIZE.
option(LIGHTWARP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LIGHTWARP_FUZZ "Build the libFuzzer programs of fuzz/ (clang; implies LIGHTWARP_SANITIZE)" OFF)
if(LIGHTWARP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LIGHTWARP_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(LIGHTWARP_SANITIZE ON CACHE BOOL "" FORCE)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(LIGHTWARP_SANITIZE)
  # vptr needs RTTI of every polymorphic base, and Debian's glslang is built without it
  # (the link fails on typeinfo for glslang::TShader).
  set(LIGHTWARP_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=all)
  add_compile_options(${LIGHTWARP_SANITIZER_FLAGS} -fno-omit-frame-pointer)
  add_link_options(${LIGHTWARP_SANITIZER_FLAGS})
  # Every program built here reads its sanitizer options and suppression files from the
  # source tree, however it is started (ctest, the CLI tests, a fuzzer, by hand).
  add_library(lightwarp_sanitizer_options OBJECT ${PROJECT_SOURCE_DIR}/tests/sanitizers/default_options.cpp)
  target_compile_definitions(lightwarp_sanitizer_options PRIVATE
    LIGHTWARP_SANITIZER_DIR="${PROJECT_SOURCE_DIR}/tests/sanitizers")
  # Programs only: a static library holding the object too would define it twice once
  # lightwarp::passes links its archive whole.
  link_libraries("$<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>:lightwarp_sanitizer_options>")
endif()

add_library(lightwarp_warnings INTERFACE)
target_compile_options(lightwarp_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)

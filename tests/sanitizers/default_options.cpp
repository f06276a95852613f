// Default options of the sanitizer runtimes, linked into every program of a
// LIGHTWARP_SANITIZE build; the ASAN_OPTIONS, LSAN_OPTIONS and UBSAN_OPTIONS variables
// still add to them. Reports are fatal, and the suppression files beside this one name
// only the Vulkan loader, Mesa and the validation layers. dlclose is a no-op here (below).
#define LW_SANITIZER_EXPORT extern "C" __attribute__((visibility("default"), used))

LW_SANITIZER_EXPORT const char* __asan_default_options() {
    return "detect_leaks=1:check_initialization_order=1:suppressions=" LIGHTWARP_SANITIZER_DIR "/asan.supp";
}

LW_SANITIZER_EXPORT const char* __lsan_default_options() {
    return "print_suppressions=0:suppressions=" LIGHTWARP_SANITIZER_DIR "/lsan.supp";
}

LW_SANITIZER_EXPORT const char* __ubsan_default_options() {
    return "print_stacktrace=1:halt_on_error=1:suppressions=" LIGHTWARP_SANITIZER_DIR "/ubsan.supp";
}

// The Vulkan loader unloads the driver and layer libraries at vkDestroyInstance, and
// LeakSanitizer, which reports at exit, can then neither symbolize what they leaked
// ("<unknown module>") nor match it against the suppressions by library name. Programs
// of the sanitizer build keep every library loaded.
LW_SANITIZER_EXPORT int dlclose(void*) { return 0; }

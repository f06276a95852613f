#pragma once
// Test-only (docs/reliability.md): LIGHTWARP_INJECT_VK_RESULT=CALL:RESULT[:SKIP] makes the
// engine's check of CALL (the start of its description: vkQueueSubmit2, waiting for the
// frame, vkAllocateDescriptorSets, allocating...) report RESULT (VK_ERROR_DEVICE_LOST,
// VK_ERROR_OUT_OF_DEVICE_MEMORY, VK_ERROR_OUT_OF_HOST_MEMORY) once, after SKIP such checks
// passed (lw::testing::injectResult), counting from the first frame `render` or `gallery`
// renders: how the program reports what a healthy device never returns. Unset: nothing
// changes.
namespace lw::cli {

// Arms the injection the environment asks for, on the first call only; a malformed value
// throws lw::Error.
void injectResultFromEnvironment();

}  // namespace lw::cli

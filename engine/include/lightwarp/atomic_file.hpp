#pragma once
// Outputs (images, reports) are written to a temporary file in the target's directory,
// flushed to disk and renamed over the target, so a reader never sees a half-written
// file and a crash or error never leaves one behind.
#include <filesystem>
#include <functional>
#include <string_view>

namespace lw {

// Writes bytes to path atomically. Throws lw::Error("cannot write <path>: <reason>").
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);

// For libraries that insist on opening the file themselves: writeTemporary must create
// and fill temporaryPath (same directory and extension as path), which is then fsync'd
// and renamed over path. The temporary is removed whenever anything fails, including
// writeTemporary throwing (its exception propagates unchanged).
void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path& temporaryPath)>& writeTemporary);

// Creates the missing directories above path. Throws lw::Error naming the directory.
void ensureParentDirectory(const std::filesystem::path& path);

}  // namespace lw

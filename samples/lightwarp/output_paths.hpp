#pragma once
// Output paths checked before any rendering starts (docs/reliability.md): a run that would
// render for minutes and then fail to write its result fails at once instead, with one line
// naming the option and the path.
#include <filesystem>
#include <string>

namespace lw::cli {

// `path` will be written as a file (atomically: a temporary in its folder, renamed over it):
// it must not be a folder, and its folder must exist and take a new file.
void requireWritableFile(const std::string& option, const std::filesystem::path& path);

// Creates the folder when missing; files must then be creatable in it.
void requireWritableFolder(const std::string& option, const std::filesystem::path& dir);

}  // namespace lw::cli

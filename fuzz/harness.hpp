#pragma once
// The fuzz targets: each feeds one input to a parser the way the program does and checks
// what it returns. A rejected input ends in lw::Error, which the caller expects; anything
// else thrown (std::logic_error for a broken invariant of an accepted input, or an
// exception of another library) and any crash is a finding. Shared by the libFuzzer
// programs (fuzz_target.cpp) and the regression test that replays the committed inputs.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace lw::fuzz {

struct Target {
    std::string_view name;
    void (*run)(std::span<const uint8_t> input);
};

// Every target: gltf_memory, gltf_files, environment_map, graph_json, set_param, shader_includes,
// mesh_ply, mesh_obj, mesh_stl.
std::span<const Target> targets();
// Throws std::invalid_argument for an unknown name.
const Target& target(std::string_view name);

// A set of files in one input, for the targets that read several: the main file, then
// each further file after a line "@@file NAME" (NAME: letters, digits, ' ', '.', '_', '-' and
// '/' between components, at most 64 characters, no "." or ".." component). Entries with
// other names are dropped.
struct InputFile {
    std::string name;
    std::span<const uint8_t> bytes;
};
std::vector<InputFile> splitFiles(std::span<const uint8_t> input, const std::string& mainName);

}  // namespace lw::fuzz

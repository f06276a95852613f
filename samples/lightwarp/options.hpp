#pragma once
// A small command-line reader: `--name value` pairs, repeatable options, flags, and a
// clear error for anything unknown or missing.
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "commands.hpp"

namespace lw::cli {

class OptionReader {
public:
    OptionReader(std::string command, const Arguments& args, std::set<std::string> valueOptions, std::set<std::string> flags);

    bool flag(const std::string& name) const;
    std::optional<std::string> value(const std::string& name) const;
    std::string value(const std::string& name, const std::string& fallback) const;
    std::vector<std::string> values(const std::string& name) const;  // every occurrence, in order
    uint32_t positiveInt(const std::string& name, uint32_t fallback) const;

private:
    std::string command_;
    std::vector<std::pair<std::string, std::string>> values_;
    std::set<std::string> flagsSeen_;
};

}  // namespace lw::cli

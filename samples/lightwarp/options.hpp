#pragma once
// A small command-line reader: `--name value` pairs, repeatable options, flags, and a
// clear error for anything unknown or missing.
#include <algorithm>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "commands.hpp"
#include "lightwarp/error.hpp"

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

// A comma-separated list of the names of `known` (items with a `name`), in the order given;
// throws lw::Error naming `option` for an unknown, repeated or empty name, calling one a `kind`.
template <class Item>
std::vector<const Item*> parseNameList(const std::string& list, const std::string& option, std::span<const Item> known,
                                       const std::string& kind) {
    std::vector<const Item*> chosen;
    size_t start = 0;
    while (true) {
        const size_t comma = list.find(',', start);
        const std::string name = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        const auto found = std::find_if(known.begin(), known.end(), [&](const Item& item) { return name == item.name; });
        if (found == known.end()) {
            std::string names;
            for (const Item& item : known) names += std::string(names.empty() ? "" : ", ") + item.name;
            throw Error(option + ": unknown " + kind + " '" + name + "' in '" + list + "' (known: " + names + ")");
        }
        if (std::find(chosen.begin(), chosen.end(), &*found) != chosen.end())
            throw Error(option + ": " + kind + " '" + name + "' given twice in '" + list + "'");
        chosen.push_back(&*found);
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return chosen;
}

}  // namespace lw::cli

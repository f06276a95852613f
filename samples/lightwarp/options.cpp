#include "options.hpp"

#include <charconv>

#include "lightwarp/error.hpp"

namespace lw::cli {

OptionReader::OptionReader(std::string command, const Arguments& args, std::set<std::string> valueOptions,
                           std::set<std::string> flags)
    : command_(std::move(command)) {
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& arg = args[i];
        if (flags.count(arg)) {
            flagsSeen_.insert(arg);
        } else if (valueOptions.count(arg)) {
            if (i + 1 >= args.size()) throw Error("option " + arg + " needs a value");
            values_.emplace_back(arg, args[++i]);
        } else {
            throw Error("unknown option '" + arg + "' (try `lightwarp " + command_ + " --help`)");
        }
    }
}

bool OptionReader::flag(const std::string& name) const { return flagsSeen_.count(name) > 0; }

std::optional<std::string> OptionReader::value(const std::string& name) const {
    std::optional<std::string> last;
    for (const auto& [key, value] : values_)
        if (key == name) last = value;
    return last;
}

std::string OptionReader::value(const std::string& name, const std::string& fallback) const {
    return value(name).value_or(fallback);
}

std::vector<std::string> OptionReader::values(const std::string& name) const {
    std::vector<std::string> all;
    for (const auto& [key, value] : values_)
        if (key == name) all.push_back(value);
    return all;
}

uint32_t OptionReader::positiveInt(const std::string& name, uint32_t fallback) const {
    const auto text = value(name);
    if (!text) return fallback;
    uint32_t result = 0;
    const auto [end, error] = std::from_chars(text->data(), text->data() + text->size(), result);
    if (error != std::errc() || end != text->data() + text->size() || result == 0)
        throw Error("option " + name + " needs a positive integer, got '" + *text + "'");
    return result;
}

}  // namespace lw::cli

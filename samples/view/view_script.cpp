#include "view_script.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "lightwarp/error.hpp"

namespace lw::view {

std::vector<ScriptEvent> loadScript(const std::filesystem::path& file) {
    // The argument counts each command takes.
    static const std::map<std::string, std::vector<size_t>> kArity = {
        {"drag", {5}},    {"scroll", {1}},     {"key", {1}},  {"set", {1}},          {"resize", {2}}, {"view", {1}},
        {"divider", {1}}, {"screenshot", {1}}, {"quit", {0}}, {"await-reload", {0}}, {"drop", {1}},   {"split", {0, 2}},
    };
    std::ifstream in(file);
    if (!in) throw Error("cannot read script " + file.string());
    std::vector<ScriptEvent> events;
    std::string text;
    int line = 0;
    while (std::getline(in, text)) {
        ++line;
        if (const size_t hash = text.find('#'); hash != std::string::npos) text.resize(hash);
        std::istringstream words(text);
        std::string at;
        if (!(words >> at)) continue;
        const std::string where = file.string() + ":" + std::to_string(line) + ": ";
        ScriptEvent event;
        event.line = line;
        std::string frame;
        if (at != "at" || !(words >> frame) || frame.find_first_not_of("0123456789") != std::string::npos)
            throw Error(where + "expected 'at FRAME COMMAND ...'");
        event.frame = std::stoull(frame);
        if (!(words >> event.command)) throw Error(where + "missing command after the frame");
        const auto arity = kArity.find(event.command);
        if (arity == kArity.end()) throw Error(where + "unknown command '" + event.command + "'");
        for (std::string word; words >> word;) event.arguments.push_back(word);
        const std::vector<size_t>& counts = arity->second;
        if (std::find(counts.begin(), counts.end(), event.arguments.size()) == counts.end()) {
            std::string takes;
            for (size_t count : counts) takes += (takes.empty() ? "" : " or ") + std::to_string(count);
            throw Error(where + "'" + event.command + "' takes " + takes + " arguments");
        }
        if (!events.empty() && event.frame < events.back().frame) throw Error(where + "frames must not decrease");
        events.push_back(std::move(event));
    }
    return events;
}

}  // namespace lw::view

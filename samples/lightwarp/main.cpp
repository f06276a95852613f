// lightwarp: the sample program. Errors end as one line on stderr and exit code 1.
#include <cstdio>
#include <exception>
#include <map>
#include <string>

#include "commands.hpp"
#include "lightwarp/error.hpp"
#include "validation_gate.hpp"

namespace {

constexpr const char* kUsage =
    "usage: lightwarp <command> [options]\n"
    "commands:\n"
    "  info      list Vulkan devices, the chosen one and the features the engine uses\n"
    "  render    render a model headless to an image, with a GPU timing report\n"
    "  profile   GPU timing study: sweep passes, scale, lights, env_samples or resolution\n"
    "  graph     print node types, a graph file, or its compiled render graph (--dot)\n"
    "  gallery   every model of a folder under four looks: labelled compare pictures + index.html\n"
    "  soak      a long run: resident and device memory and the image after K and after N frames\n"
    "  view      interactive viewer: a window with the graph's image, its parameters and GPU timings\n"
    "run `lightwarp <command> --help` for its options\n";

}  // namespace

int main(int argc, char** argv) {
    using Command = int (*)(const lw::cli::Arguments&);
    const std::map<std::string, Command> commands = {
        {"info", lw::cli::runInfo},       {"graph", lw::cli::runGraph},     {"render", lw::cli::runRender},
        {"profile", lw::cli::runProfile}, {"gallery", lw::cli::runGallery}, {"soak", lw::cli::runSoak},
        {"view", lw::cli::runView},
    };
    if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
        std::fputs(kUsage, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    const auto command = commands.find(argv[1]);
    if (command == commands.end()) {
        std::fprintf(stderr, "lightwarp: unknown command '%s' (try `lightwarp --help`)\n", argv[1]);
        return 2;
    }
    int status = 1;
    try {
        status = command->second(lw::cli::Arguments(argv + 2, argv + argc));
    } catch (const std::exception& error) {
        std::fprintf(stderr, "lightwarp %s: %s\n", argv[1], error.what());
        return 1;
    }
    // Messages the command could not see (those of the device's destruction) fail it too.
    if (status == 0 && lw::cli::validationMessagesSeen() > 0) {
        std::fprintf(stderr, "lightwarp %s: %u validation messages; first: %s\n", argv[1], lw::cli::validationMessagesSeen(),
                     lw::cli::firstValidationMessage().c_str());
        return 1;
    }
    return status;
}

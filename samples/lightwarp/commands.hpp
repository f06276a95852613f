#pragma once
// The subcommands of the `lightwarp` program. Each parses its own arguments and throws
// lw::Error on bad input; main() prints the message as one line and exits non-zero.
#include <string>
#include <vector>

namespace lw::cli {

using Arguments = std::vector<std::string>;

int runInfo(const Arguments& args);
int runGraph(const Arguments& args);
int runRender(const Arguments& args);
int runProfile(const Arguments& args);
int runGallery(const Arguments& args);
int runSoak(const Arguments& args);
int runView(const Arguments& args);  // samples/view/

}  // namespace lw::cli

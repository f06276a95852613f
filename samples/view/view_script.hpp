#pragma once
// `lightwarp view --script FILE`: input events replayed at given frames, so tests drive the
// viewer through the same handlers as the mouse and keyboard. One event per line:
//   at FRAME drag left|right|middle X0 Y0 X1 Y1   press at (X0,Y0), move in 8 steps, release
//   at FRAME scroll DY                            mouse wheel at the window's centre
//   at FRAME key NAME                             press and release: a letter, a digit, F1, ESCAPE
//   at FRAME set NODE.PARAM=VALUE                 what the parameter panel does on an edit
//   at FRAME resize W H                           resizes the window (the framebuffer follows)
//   at FRAME view final|split|curvature|NODE.SLOT
//   at FRAME split [LEFT RIGHT]                   the split view; with two technique names
//                                                 (samples/lightwarp/techniques.hpp) those sides
//   at FRAME divider FRACTION                     split view divider, 0..1 of the width
//   at FRAME screenshot FILE.png                  the presented image, UI included
//   at FRAME drop FILE                            as if FILE were dropped onto the window
//   at FRAME await-reload                         pause the script until the shader watcher has
//                                                 reloaded (or failed to); at most 60 s
//   at FRAME quit
// '#' starts a comment; FRAME counts presented frames from 0, not those presented while the
// script waits, and never decreases.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace lw::view {

struct ScriptEvent {
    uint64_t frame = 0;
    std::string command;
    std::vector<std::string> arguments;
    int line = 0;  // for error messages
};

// Throws lw::Error "FILE:LINE: ..." for an unknown command, a wrong argument count or a
// frame that goes backwards.
std::vector<ScriptEvent> loadScript(const std::filesystem::path& file);

}  // namespace lw::view

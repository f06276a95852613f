#pragma once
// Diagnostics the library reports instead of printing them: validation messages and what a
// loader changed or skipped. The program decides where they go (the lightwarp CLI prints
// "lightwarp: <source>: <text>" to stderr); without a callback they are dropped.
#include <functional>
#include <string>

namespace lw {

enum class LogLevel { Note, Warning, Error };

struct LogMessage {
    LogLevel level = LogLevel::Note;
    std::string source;  // "validation", or the file a loader read
    std::string text;
};

// May be called from any thread (the validation layer reports from the thread that made the call).
using LogCallback = std::function<void(const LogMessage&)>;

}  // namespace lw

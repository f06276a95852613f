#include "output_paths.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "lightwarp/error.hpp"

namespace lw::cli {
namespace {

namespace fs = std::filesystem;

// Creates and removes a hidden file in `dir`: the only test that also covers read-only
// file systems, ACLs and root (for whom access() says yes to everything).
void probeFolder(const std::string& option, const fs::path& path, const fs::path& dir) {
    const fs::path probe = dir / (".lightwarp-write-test-" + std::to_string(::getpid()));
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    if (fd < 0)
        throw Error(option + " " + path.string() + ": cannot create files in " + dir.string() + ": " + std::strerror(errno));
    ::close(fd);
    ::unlink(probe.c_str());
}

}  // namespace

void requireWritableFile(const std::string& option, const fs::path& path) {
    std::error_code error;
    if (fs::is_directory(path, error)) throw Error(option + " " + path.string() + ": is a folder, not a file");
    const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    if (!fs::exists(dir, error)) throw Error(option + " " + path.string() + ": folder " + dir.string() + " does not exist");
    if (!fs::is_directory(dir, error)) throw Error(option + " " + path.string() + ": " + dir.string() + " is not a folder");
    probeFolder(option, path, dir);
}

void requireWritableFolder(const std::string& option, const fs::path& dir) {
    std::error_code error;
    fs::create_directories(dir, error);
    if (error) throw Error(option + " " + dir.string() + ": cannot create the folder: " + error.message());
    probeFolder(option, dir, dir);
}

}  // namespace lw::cli

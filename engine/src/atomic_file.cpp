#include "lightwarp/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

#include "lightwarp/error.hpp"

namespace lw {
namespace {

[[noreturn]] void throwWriteError(const std::filesystem::path& path, int error) {
    throw Error("cannot write " + path.string() + ": " + std::strerror(error));
}

// ".<name>.tmp<pid>-<n><extension>": hidden, unique per process and call, and it keeps
// the extension because libraries such as OpenImageIO pick the format from it.
std::filesystem::path temporaryPathFor(const std::filesystem::path& path) {
    static std::atomic<unsigned> counter{0};
    const std::string name = "." + path.filename().string() + ".tmp" + std::to_string(::getpid()) + "-" +
                             std::to_string(counter.fetch_add(1)) + path.extension().string();
    return path.parent_path() / name;
}

void fsyncFile(const std::filesystem::path& file, const std::filesystem::path& target) {
    const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throwWriteError(target, errno);
    const bool synced = ::fsync(fd) == 0;
    const int syncError = errno;
    ::close(fd);
    if (!synced) throwWriteError(target, syncError);
}

// Makes the rename itself durable. Best effort: some file systems refuse to fsync a
// directory, and the data is complete either way.
void fsyncDirectoryOf(const std::filesystem::path& path) {
    const std::filesystem::path directory = path.parent_path().empty() ? "." : path.parent_path();
    const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;
    ::fsync(fd);
    ::close(fd);
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
    writeFileAtomically(path, [&](const std::filesystem::path& temporaryPath) {
        const int fd = ::open(temporaryPath.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd < 0) throwWriteError(path, errno);
        std::string_view remaining = bytes;
        while (!remaining.empty()) {
            const ssize_t written = ::write(fd, remaining.data(), remaining.size());
            if (written < 0 && errno == EINTR) continue;
            if (written < 0) {
                const int writeError = errno;
                ::close(fd);
                throwWriteError(path, writeError);
            }
            remaining.remove_prefix(static_cast<size_t>(written));
        }
        if (::close(fd) != 0) throwWriteError(path, errno);
    });
}

void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path& temporaryPath)>& writeTemporary) {
    const std::filesystem::path temporaryPath = temporaryPathFor(path);
    try {
        writeTemporary(temporaryPath);
        fsyncFile(temporaryPath, path);
        if (::rename(temporaryPath.c_str(), path.c_str()) != 0) throwWriteError(path, errno);
    } catch (...) {
        std::error_code ignored;
        std::filesystem::remove(temporaryPath, ignored);
        throw;
    }
    fsyncDirectoryOf(path);
}

void ensureParentDirectory(const std::filesystem::path& path) {
    const std::filesystem::path directory = path.parent_path();
    if (directory.empty()) return;
    std::error_code error;
    std::filesystem::create_directories(directory, error);
    if (error) throw Error("cannot create directory " + directory.string() + ": " + error.message());
}

}  // namespace lw

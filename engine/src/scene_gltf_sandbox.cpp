// tinygltf's parse of an untrusted file: its file system callbacks reach only the model's
// folder and files within the size limit, its image loader decodes only images within the
// texture limits, and it writes nothing.
#include <algorithm>
#include <fstream>
#include <optional>

#include "scene_gltf.hpp"

namespace lw::gltf {

namespace {

// What tinygltf's file callbacks may touch, and the first refusal they met (callbacks
// report through return values, so the message waits here).
struct FolderAccess {
    std::filesystem::path folder;  // canonical
    uint64_t maxFileBytes;
    std::string error;
};

struct ImageBudget {
    const SceneLimits* limits;
    uint64_t texels = 0;
    std::string error;
};

std::string oneLine(std::string text) {
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    for (size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at)) text.replace(at, 1, "; ");
    return text;
}

bool startsWith(const std::filesystem::path& path, const std::filesystem::path& folder) {
    const auto [folderEnd, pathAt] = std::mismatch(folder.begin(), folder.end(), path.begin(), path.end());
    return folderEnd == folder.end() && pathAt != path.end();
}

std::optional<std::filesystem::path> insideFolder(const std::string& path, const FolderAccess& access) {
    std::error_code error;
    const std::filesystem::path resolved = std::filesystem::weakly_canonical(path, error);
    if (error || !startsWith(resolved, access.folder)) return std::nullopt;
    return resolved;
}

bool fileExistsInFolder(const std::string& path, void* userData) {
    FolderAccess& access = *static_cast<FolderAccess*>(userData);
    std::error_code error;
    if (const auto resolved = insideFolder(path, access)) return std::filesystem::is_regular_file(*resolved, error);
    // tinygltf also probes the working directory; only a name inside the folder that
    // resolves elsewhere (a symbolic link) is worth reporting.
    if (startsWith(std::filesystem::path(path).lexically_normal(), access.folder) && std::filesystem::exists(path, error) &&
        access.error.empty()) {
        access.error = "'" + path + "' resolves outside the model's folder";
    }
    return false;
}

std::string unexpandedPath(const std::string& path, void*) { return path; }

bool readFileInFolder(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* userData) {
    FolderAccess& access = *static_cast<FolderAccess*>(userData);
    const auto resolved = insideFolder(path, access);
    try {
        if (!resolved) throw Error("'" + path + "' resolves outside the model's folder");
        *out = readBoundedFile(*resolved, access.maxFileBytes, resolved->string());
        return true;
    } catch (const Error& error) {
        if (access.error.empty()) access.error = error.what();
        if (err) *err = error.what();
        return false;
    }
}

bool refuseWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err = "writing is not allowed";
    return false;
}

// Width and height from a PNG or JPEG header, read before anything is decoded.
std::optional<std::pair<uint32_t, uint32_t>> imageDimensions(const unsigned char* bytes, size_t size) {
    const auto bigEndian = [&](size_t at, size_t count) {
        uint32_t value = 0;
        for (size_t i = 0; i < count; ++i) value = value << 8 | bytes[at + i];
        return value;
    };
    static constexpr unsigned char pngSignature[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    if (size >= 24 && std::memcmp(bytes, pngSignature, 8) == 0 && std::memcmp(bytes + 12, "IHDR", 4) == 0) {
        return std::pair{bigEndian(16, 4), bigEndian(20, 4)};
    }
    if (size < 4 || bytes[0] != 0xFF || bytes[1] != 0xD8) return std::nullopt;
    for (size_t at = 2; at + 4 <= size;) {
        if (bytes[at] != 0xFF) return std::nullopt;
        const unsigned char marker = bytes[at + 1];
        if (marker == 0xFF) {  // fill byte
            ++at;
            continue;
        }
        if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {  // markers without a length
            at += 2;
            continue;
        }
        const bool startOfFrame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
        if (startOfFrame) {
            if (at + 9 > size) return std::nullopt;
            return std::pair{bigEndian(at + 7, 2), bigEndian(at + 5, 2)};
        }
        const uint32_t segmentLength = bigEndian(at + 2, 2);
        if (segmentLength < 2) return std::nullopt;
        at += 2 + segmentLength;
    }
    return std::nullopt;
}

bool loadImageWithinLimits(tinygltf::Image* image, const int imageIndex, std::string* err, std::string* warn, int requiredWidth,
                           int requiredHeight, const unsigned char* bytes, int size, void* userData) {
    ImageBudget& budget = *static_cast<ImageBudget*>(userData);
    const std::string where = "image " + std::to_string(imageIndex);
    const auto dimensions = imageDimensions(bytes, size_t(std::max(size, 0)));
    std::string problem;
    if (!dimensions) {
        problem = where + " is neither a PNG nor a JPEG file";
    } else if (const auto [width, height] = *dimensions; width == 0 || height == 0 ||
                                                         width > budget.limits->maxTextureDimension ||
                                                         height > budget.limits->maxTextureDimension) {
        problem = where + " is " + std::to_string(width) + "x" + std::to_string(height) +
                  ", outside the texture dimension limit of 1.." + std::to_string(budget.limits->maxTextureDimension);
    } else if (budget.texels + uint64_t(width) * height > budget.limits->maxTextureTexels) {
        problem = where + " exceeds the limit of " + std::to_string(budget.limits->maxTextureTexels) + " texels for all textures";
    } else {
        budget.texels += uint64_t(width) * height;
        return tinygltf::LoadImageData(image, imageIndex, err, warn, requiredWidth, requiredHeight, bytes, size, nullptr);
    }
    if (budget.error.empty()) budget.error = problem;
    if (err) *err += problem;
    return false;
}

}  // namespace

std::vector<unsigned char> readBoundedFile(const std::filesystem::path& path, uint64_t maxBytes, const std::string& label) {
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error)) throw Error(label + ": cannot open: not a regular file");
    const uint64_t size = std::filesystem::file_size(path, error);
    if (error) throw Error(label + ": cannot read size: " + error.message());
    if (size > maxBytes) {
        throw Error(label + ": file of " + std::to_string(size) + " bytes exceeds the limit of " + std::to_string(maxBytes) +
                    " bytes");
    }
    std::ifstream stream(path, std::ios::binary);
    std::vector<unsigned char> bytes(size);
    if (!stream.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size))) {
        throw Error(label + ": cannot read");
    }
    return bytes;
}

tinygltf::Model parseInSandbox(std::span<const unsigned char> bytes, bool binary, const std::filesystem::path& modelFolder,
                               const SceneLimits& limits, const std::string& label) {
    std::error_code error;
    const std::filesystem::path folder = std::filesystem::canonical(modelFolder, error);
    if (error) throw Error(label + ": cannot resolve its folder: " + error.message());
    FolderAccess access{folder, maxFileBytes(limits), {}};
    ImageBudget images{&limits};
    tinygltf::TinyGLTF loader;
    loader.SetFsCallbacks({&fileExistsInFolder, &unexpandedPath, &readFileInFolder, &refuseWrite, &access});
    loader.SetImageLoader(&loadImageWithinLimits, &images);
    tinygltf::Model model;
    std::string errors, warnings;
    const bool loaded =
        binary ? loader.LoadBinaryFromMemory(&model, &errors, &warnings, bytes.data(), unsigned(bytes.size()), folder.string())
               : loader.LoadASCIIFromString(&model, &errors, &warnings, reinterpret_cast<const char*>(bytes.data()),
                                            unsigned(bytes.size()), folder.string());
    if (!access.error.empty()) throw Error(label + ": " + access.error);
    if (!images.error.empty()) throw Error(label + ": " + images.error);
    if (!loaded) throw Error(label + ": invalid glTF: " + oneLine(errors));
    return model;
}

}  // namespace lw::gltf

#include "progressive_accumulation.hpp"

#include <vector>

namespace lw {

ProgressiveAccumulation::Frame ProgressiveAccumulation::next(bool enabled, const std::string& key, uint64_t frameNumber) {
    if (!enabled) {
        accumulated_ = 0;
        return {-1, static_cast<uint32_t>(frameNumber)};
    }
    if (accumulated_ == 0 || key != key_) {
        key_ = key;
        accumulated_ = 0;
        seed_ = static_cast<uint32_t>(frameNumber);
    }
    return {accumulated_++, seed_};
}

const Image& ProgressiveAccumulation::history(const Context& context, uint32_t width, uint32_t height, const std::string& name) {
    auto found = histories_.find({width, height});
    if (found == histories_.end()) {
        Image image(
            context,
            {width, height, VK_FORMAT_R32G32B32A32_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, 1},
            name);
        const std::vector<float> zero(size_t(width) * height * 4, 0.0f);
        uploadImage(context, image, asBytes(zero), VK_IMAGE_LAYOUT_GENERAL);
        found = histories_.emplace(std::pair{width, height}, std::move(image)).first;
    }
    return found->second;
}

}  // namespace lw

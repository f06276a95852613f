#pragma once
// ToneMap node (docs/tone_map.md): linear HDR radiance -> display-ready sRGB-encoded
// R8G8B8A8_UNORM. Exposure and operator apply on the next frame without a recompile.
#include <memory>

#include "lightwarp/node.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/resources.hpp"

namespace lw {

class ToneMap : public Node {
public:
    static const NodeTypeInfo& typeInfo();
    void setup(NodeSetup& setup) override;

private:
    std::unique_ptr<ComputePipeline> pipeline_;
    std::unique_ptr<Sampler> sampler_;
};

}  // namespace lw

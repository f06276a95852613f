#pragma once
// The render path `render`, `gallery` and the Python module share: a setup's graph rendered
// for some frames, validation checked, chosen outputs read back, and the GPU timings of
// those frames.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lightwarp/frame_loop.hpp"
#include "lightwarp/image_io.hpp"
#include "lightwarp/profile_report.hpp"
#include "render_setup.hpp"

namespace lw::cli {

struct RenderResult {
    std::map<std::string, ImageRGBA32F> images;  // by graph slot; none when interrupted
    ProfileCapture capture;                      // resolution and compile time filled in
    bool interrupted = false;                    // stopped early: capture holds the frames done
};

// A setup's render graph, kept between renders: a later render rebuilds it only when told
// (a parameter that needs a recompile, a resolution), and passes whose inputs did not change
// keep their outputs from the last render (RenderGraph::setCaching).
class GraphRunner {
public:
    explicit GraphRunner(RenderSetup& setup) : setup_(setup) {}
    GraphRunner(const GraphRunner&) = delete;
    GraphRunner& operator=(const GraphRunner&) = delete;

    // Makes `slots` outputs of setup.nodes and builds and compiles the graph when it has none.
    void prepare(const std::vector<std::string>& slots);
    // The next render rebuilds and recompiles the graph.
    void invalidate() { graph_.reset(); }
    // Renders `frames` frames numbered from `firstFrame` and reads back `slots` (made
    // outputs of setup.nodes where they are not yet). `stopRequested` is asked before each
    // frame; when it says stop, the result is interrupted. Throws lw::Error when validation
    // is on and reported anything, or naming the resolution when the device cannot hold the
    // graph's images. Nothing is in flight afterwards, so the setup's model may be replaced
    // (then invalidate()).
    RenderResult render(uint32_t frames, const std::vector<std::string>& slots, const std::function<bool()>& stopRequested,
                        uint64_t firstFrame = 0);
    // How often the graph was built and compiled.
    uint32_t graphBuilds() const { return graphBuilds_; }

private:
    RenderSetup& setup_;
    std::unique_ptr<RenderGraph> graph_;
    uint32_t graphBuilds_ = 0;
};

// One render of a fresh graph: GraphRunner::render that stops at the next frame boundary
// after SIGINT/SIGTERM (interrupt.hpp).
RenderResult renderAndRead(RenderSetup& setup, uint32_t frames, const std::vector<std::string>& slots);

}  // namespace lw::cli

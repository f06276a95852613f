#pragma once
// The Python module's C++ side, free of Python: a render session built from the same options
// as `lightwarp render` (the module turns keyword arguments into them), holding the device,
// the scene and the graph between renders. docs/python.md.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "lightwarp/image_io.hpp"
#include "render_run.hpp"
#include "render_setup.hpp"

namespace lw::python {

using cli::GraphRunner;
using cli::HostInputs;
using cli::RenderSetup;

struct SessionOptions {
    std::vector<std::string> arguments;  // `lightwarp render` scene options: --model, --width, --set...
    HostInputs host;                     // arrays, a graph document, parameter values
    bool validation = false;
};

struct RenderOutput {
    ImageRGBA32F image;                        // what `render --out x.png` holds, before 8-bit rounding
    std::map<std::string, ImageRGBA32F> aovs;  // by the name asked for
    std::string reportJson;                    // what `render --report` writes
    std::optional<std::string> compareJson;    // the report's compare section, with compare on
};

// The options a Session takes (sceneValueOptions, sceneFlags).
extern const char* const kRenderCommand;

class Session {
public:
    // Loads the scene and the environment, creates the device and builds the graph; throws
    // lw::Error with the line `lightwarp render` would print.
    explicit Session(SessionOptions options);
    ~Session();

    // Renders `frames` frames and reads back the image and `aovs` (the names of --aov).
    // Accumulation starts afresh, so a render equals `lightwarp render --frames N` with the
    // same settings, unless `accumulate` continues the last render's. `stopRequested` is
    // asked before each frame: nullopt is returned when it stopped the render.
    std::optional<RenderOutput> render(uint32_t frames, const std::vector<std::string>& aovs, bool accumulate,
                                       const std::function<bool()>& stopRequested);
    // "node.param" = value as `--set` takes it: a string as its text, anything else as JSON.
    void set(const std::string& name, const nlohmann::json& value);
    nlohmann::json get(const std::string& name) const;
    Camera& camera() { return setup().inputs.camera; }
    // Destroys the graph, the scene and the device; throws when validation is on and the
    // destruction reported anything. Later calls throw.
    void close();
    bool closed() const { return !setup_; }

    uint32_t renders() const { return renders_; }
    uint32_t graphBuilds() const { return runner_ ? runner_->graphBuilds() : 0; }
    uint64_t sceneId() const;
    const RenderSetup& setup() const;
    RenderSetup& setup();
    // Held by a call for its whole duration: a second thread's call finds it taken.
    std::mutex& busy() { return busy_; }

private:
    std::unique_ptr<RenderSetup> setup_;
    std::unique_ptr<GraphRunner> runner_;
    bool validation_ = false, compare_ = false;
    uint32_t validationMessagesBefore_ = 0;
    uint32_t renders_ = 0;
    uint64_t nextFrame_ = 0;
    std::mutex busy_;
};

}  // namespace lw::python

#pragma once
// The viewer's camera control, in window pixels: a left drag orbits the eye around the
// target, a right or middle drag pans, the wheel zooms; reset() frames the scene again. It
// moves the setup's camera (RenderSetup::inputs.camera).
#include "render_setup.hpp"

namespace lw::view {

class OrbitCamera {
public:
    explicit OrbitCamera(cli::RenderSetup& setup) : setup_(setup) {}

    // A mouse move of (dx, dy) pixels while `button` (a GLFW mouse button) is held.
    void drag(int button, float dx, float dy);
    // The mouse wheel: dy notches.
    void scroll(double dy);
    // The framing of the scene's bounds at the setup's aspect, with the options' --eye/--target
    // overrides.
    void reset();
    // No drag or wheel since the last reset (or since the setup framed the model): the viewer
    // frames again when the image's aspect changes, so the model stays in view.
    bool framed() const { return framed_; }

private:
    void orbit(float dx, float dy);
    void pan(float dx, float dy);
    void zoom(float factor);

    cli::RenderSetup& setup_;
    bool framed_ = true;
};

}  // namespace lw::view

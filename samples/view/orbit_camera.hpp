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
    // The framing of the scene's bounds, with the options' --eye/--target overrides.
    void reset();

private:
    void orbit(float dx, float dy);
    void pan(float dx, float dy);
    void zoom(float factor);

    cli::RenderSetup& setup_;
};

}  // namespace lw::view

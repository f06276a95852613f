#include "shade.hpp"

namespace lw {

const NodeTypeInfo& Shade::typeInfo() {
    static const NodeTypeInfo info{
        "Shade",
        "Reflected radiance of delta lights and the environment (no warp), linear HDR",
        {{"normal", SlotKind::Image, "unit view-space normal (xyz), coverage (w)"},
         {"depth", SlotKind::Image, "linear view depth, 0 = background"},
         {"albedo", SlotKind::Image, "linear base color (rgb)"},
         {"curvature", SlotKind::Image,
          "ShapeAnalysis output (kappa_u, kappa_v, u.x, u.y), read only for the radiance scaling (`scaling` > 0) and "
          "the lit-sphere pair (`lit_spheres` = pair)",
          /*optional=*/true}},
        {{"color", SlotKind::Image,
          "R32G32B32A32_SFLOAT linear radiance; alpha 1 on surfaces, 0 on the background (the environment)"}},
        shadingParams(),
    };
    return info;
}

void Shade::setup(NodeSetup& setup) { pass_.setup(setup, *this); }

LW_REGISTER_NODE(Shade)

}  // namespace lw

#include "warped_lighting.hpp"

namespace lw {

const NodeTypeInfo& WarpedLighting::typeInfo() {
    static const NodeTypeInfo info = [] {
        std::vector<ParamInfo> params = shadingParams();
        for (ParamInfo& param : warpParams()) params.push_back(std::move(param));
        return NodeTypeInfo{
            "WarpedLighting",
            "Light warping (Vergne et al. 2009): delta lights by the (J) form, the environment by the (F) form "
            "(or the (J) form, `form`), "
            "compressed along the principal curvature directions; linear HDR",
            {{"normal", SlotKind::Image, "unit view-space normal (xyz), coverage (w)"},
             {"depth", SlotKind::Image, "linear view depth, 0 = background"},
             {"albedo", SlotKind::Image, "linear base color (rgb)"},
             {"curvature", SlotKind::Image, "ShapeAnalysis output: kappa_u, kappa_v (1/pixel), u.x, u.y (image, y up)"}},
            {{"color", SlotKind::Image,
              "R32G32B32A32_SFLOAT linear radiance; alpha 1 on surfaces, 0 on the background (the environment)"}},
            std::move(params),
        };
    }();
    return info;
}

void WarpedLighting::setup(NodeSetup& setup) { pass_.setup(setup, *this); }

LW_REGISTER_NODE(WarpedLighting)

}  // namespace lw

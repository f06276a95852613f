#pragma once
// The `target_contrast` parameter of the nodes whose strength a host may choose for the view
// (`auto`, docs/techniques.md "Matched enhancement"): the local contrast gain at r = 5 against
// the unwarped image that the chosen strength reaches. The node itself never reads it; the
// hosts that choose strengths (render, gallery, the Python module) do.
#include "lightwarp/node.hpp"

namespace lw {

// x1.2: about twice the contrast discrimination threshold (docs/techniques.md).
inline constexpr double kDefaultTargetContrast = 1.2;

inline ParamInfo targetContrastParam() {
    return {"target_contrast",
            ParamType::Float,
            kDefaultTargetContrast,
            1.0,
            10.0,
            {},
            "the local contrast gain (r = 5, against the unwarped image) that an `auto` strength reaches; "
            "--target-contrast sets it on every technique",
            false};
}

}  // namespace lw

#pragma once
// Double-precision CPU reference of the shape analysis (METHOD section 2, exact
// rules in docs/shape_analysis.md): the view-centered curvature tensor H =
// sym(J(s)), s = n.xy, by finite differences once at full resolution, then
// smoothed to scale sigma as a tensor (never s) either by edge-aware diffusion
// or by an edge-aware pyramid: renormalized averages of H keep a linear s
// (constant H) exact up to every contour. Every stage is exposed so tests and
// the GPU comparison can check them one by one; the shaders in
// shaders/curvature_*.comp follow these functions operation by operation. Tests
// only; the scale's passes and pyramid levels, which ShapeAnalysis builds from,
// are the runtime's (lightwarp/curvature_scale.hpp).
//
// Pixel (i, j): i = column (x right), j = row from the top. The analysis uses
// METHOD's image coordinates, x right and y UP, so d/dy = -d/dj; tensors and u
// are in (x, y).
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "lightwarp/curvature_scale.hpp"

namespace lw::reference {

// The G-buffer as read back from the GPU, row 0 at the top, index j * width + i.
// normalCoverage.xyz = unit view-space normal, .w = coverage (> 0.5 covered);
// depth = linear view depth (> 0 where covered).
struct GBufferView {
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<glm::vec4> normalCoverage;
    std::vector<float> depth;
};

// The analysed surface at full resolution.
struct SurfaceField {
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<glm::dvec2> s;  // screen-plane normal (x right, y up); 0 where uncovered
    std::vector<double> depth;  // 0 where uncovered
    std::vector<uint8_t> covered;

    size_t index(uint32_t i, uint32_t j) const { return size_t(j) * width + i; }
};

// Symmetric 2x2 tensor [[xx, xy], [xy, yy]] in 1/pixel of the full resolution.
struct SymmetricTensor {
    double xx = 0.0;
    double xy = 0.0;
    double yy = 0.0;
};

// Tensor of every pixel of one resolution, in the GPU layout rgba32f (xx, xy,
// yy, depth) with a signed depth that says what the pixel holds:
//   depth > 0: a full tensor (both axes had a connected neighbour, or an
//   average of full
//              tensors): the only kind that enters any smoothing, downsampling
//              or upsampling;
//   depth < 0: a partial tensor at -depth (one axis had no connected neighbour,
//   its
//              derivative is 0): kept as the pixel's own answer when nothing
//              full reaches it;
//   depth = 0: no tensor (background, or a covered pixel without connected
//   neighbour).
struct TensorField {
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<SymmetricTensor> tensor;
    std::vector<double> depth;

    size_t index(uint32_t i, uint32_t j) const { return size_t(j) * width + i; }
};

// (kappa_u, kappa_v, u): |kappa_u| >= |kappa_v|, u unit with u.x >= 0 (the sign of an
// eigenvector is arbitrary; compare u up to sign). All zero marks "no curvature":
// background, or a covered pixel without connected neighbour (flagged: u = (0, 0)).
struct CurvatureSample {
    double kappaU = 0.0;
    double kappaV = 0.0;
    double ux = 0.0;
    double uy = 0.0;
};

SurfaceField surfaceFromGBuffer(const GBufferView& gbuffer);

// Two covered samples are connected when |a - b| < threshold * min(a, b) (relative depth).
bool depthsConnected(double depthA, double depthB, double depthThreshold);
bool connected(const SurfaceField& field, size_t a, size_t b, double depthThreshold);

// H = sym(J(s)) at full resolution by central differences where both axis
// neighbours connect, one-sided where one does (both exact on a linear s, so H
// is exact up to the contour), 0 along an axis where none does (a partial
// tensor); no connected neighbour on either axis: no tensor.
TensorField curvatureTensor(const SurfaceField& field, double depthThreshold);

// One edge-aware pass of the 3x3 binomial kernel ([1 2 1]/4 outer product) on
// the tensor: the full tensors of the 3x3 neighbours connected to the centre,
// renormalized (so a constant tensor stays exact on any support). A partial
// centre takes its full neighbours' average and becomes full; with none it,
// like a pixel without tensor, is unchanged. Variance +0.5 px^2 per axis on a
// connected region.
TensorField diffusionPass(const TensorField& field, double depthThreshold);

// Eigen-decomposition with the ordering and sign convention of CurvatureSample.
CurvatureSample eigenDecompose(const SymmetricTensor& tensor);
// kappa_u u u^T + kappa_v v v^T, the inverse of eigenDecompose (for tests and comparison).
SymmetricTensor tensorFromSample(const CurvatureSample& sample);
// Eigen-decomposition of every pixel that holds a tensor (full or partial); the
// others give the zero sample.
std::vector<CurvatureSample> curvatureSamples(const TensorField& field);

// The next pyramid level of tensors, ceil(width / 2) x ceil(height / 2). The
// parent of each 2x2 block takes the depth of its front-most full child and
// averages tensor and depth of the full children of the 4x4 window around it
// that connect to that depth, weights [1 3 3 1] / 8 per axis; a block without
// full child holds no tensor. The result holds full tensors only.
TensorField downsample(const TensorField& fine, double depthThreshold);

// Depth-guided bilinear upsampling of a level's tensor (level >= 1) to
// full-resolution pixel (i, j) whose depth is pixelDepth: the 2x2 bilinear taps
// that hold a full tensor and whose depth is connected to pixelDepth,
// renormalized. Returns false when no tap qualifies.
bool upsampleTensor(const TensorField& level, int levelIndex, uint32_t i, uint32_t j, double pixelDepth, double depthThreshold,
                    SymmetricTensor& result);

// Full-resolution curvature after `passes` diffusion passes of the tensor.
std::vector<CurvatureSample> curvatureDiffusion(const GBufferView& gbuffer, int passes, double depthThreshold);

// Full-resolution curvature at scale sigma from the pyramid: the tensors of the
// two levels of levelBlend(sigma) at full resolution (level 0: the pixel's own
// tensor when full; level >= 1: upsampleTensor) mixed by components before the
// eigen-decomposition. A level without a qualifying tap drops out and the other
// takes its weight; with neither, the pixel's own (full or partial) tensor is
// used; a pixel without tensor stays 0.
std::vector<CurvatureSample> curvaturePyramid(const GBufferView& gbuffer, double sigma, double depthThreshold);

}  // namespace lw::reference

#pragma once
// Double-precision CPU reference of the shape analysis (METHOD section 2, exact rules in
// docs/shape_analysis.md): the view-centered curvature tensor H = sym(J(s)), s = n.xy,
// reached at scale sigma either by edge-aware diffusion or by an edge-aware pyramid.
// Every stage is exposed so tests and the GPU comparison can check them one by one; the
// shaders in shaders/curvature_*.comp follow these functions operation by operation.
//
// Pixel (i, j): i = column (x right), j = row from the top. The analysis uses METHOD's
// image coordinates, x right and y UP, so d/dy = -d/dj; tensors and u are in (x, y).
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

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

// One resolution of the analysed surface (a diffusion state or a pyramid level).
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

// Tensor of every pixel of one resolution. depth is the pixel's depth where it holds a
// tensor and 0 where it does not (uncovered, or no connected neighbour): this is the
// GPU layout rgba32f (xx, xy, yy, depth).
struct TensorField {
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<SymmetricTensor> tensor;
    std::vector<double> depth;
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

// Level l and l+1 of the pyramid mixed as (1 - upperWeight) * lower + upperWeight * upper.
struct LevelBlend {
    int lower = 0;
    int upper = 0;
    double upperWeight = 0.0;
};

SurfaceField surfaceFromGBuffer(const GBufferView& gbuffer);

// Two covered samples are connected when |a - b| < threshold * min(a, b) (relative depth).
bool depthsConnected(double depthA, double depthB, double depthThreshold);
bool connected(const SurfaceField& field, size_t a, size_t b, double depthThreshold);

// One edge-aware pass of the 3x3 binomial kernel ([1 2 1]/4 outer product) on s:
// neighbours not connected to the centre get weight 0 and the rest are renormalized;
// depth and coverage are copied, uncovered pixels stay s = 0. Variance +0.5 px^2 per axis.
SurfaceField diffusionPass(const SurfaceField& field, double depthThreshold);

// Passes of diffusion for an analysis scale: k = round(2 sigma^2) (sigma = sqrt(k / 2)).
int diffusionPassesForSigma(double sigma);

// H = sym(J(s)) by central differences where both axis neighbours connect, one-sided where
// one does, 0 along an axis where none does; multiplied by unitScale (1 / 2^level turns a
// pyramid level's 1/level-pixel into 1/full-resolution-pixel). A pixel with no connected
// neighbour on either axis holds no tensor (depth 0 in the result).
TensorField curvatureTensor(const SurfaceField& field, double depthThreshold, double unitScale);

// Eigen-decomposition with the ordering and sign convention of CurvatureSample.
CurvatureSample eigenDecompose(const SymmetricTensor& tensor);
// kappa_u u u^T + kappa_v v v^T, the inverse of eigenDecompose (for tests and comparison).
SymmetricTensor tensorFromSample(const CurvatureSample& sample);
// Eigen-decomposition of every pixel; pixels without a tensor give the zero sample.
std::vector<CurvatureSample> curvatureSamples(const TensorField& field);

// The next pyramid level, ceil(width / 2) x ceil(height / 2). The parent of each 2x2 block
// takes the depth of its front-most covered child and averages s and depth of the 4x4
// children around it that connect to that depth, weights [1 3 3 1] / 8 per axis; a block
// without covered child is uncovered.
SurfaceField downsample(const SurfaceField& fine, double depthThreshold);

// Highest pyramid level used for a width x height image: floor(log2(min side)) - 1, so the
// coarsest level is at least 2 pixels on each side (never below 0).
int topPyramidLevel(uint32_t width, uint32_t height);
// Analysis scale of pyramid level l, matched to diffusion: sigma_0 = 0 and
// sigma_l^2 = (9 * 4^l - 7) / 12 for l >= 1 (derivation in docs/shape_analysis.md).
double levelSigma(int level);
// The two levels around sigma, weights linear in sigma^2 (so the blended effective
// variance is sigma^2); clamped to level topLevel above its scale.
LevelBlend levelBlend(double sigma, int topLevel);

// Depth-guided bilinear upsampling of a level's tensor to full-resolution pixel (i, j)
// whose depth is pixelDepth: the 2x2 bilinear taps that hold a tensor and whose depth is
// connected to pixelDepth, renormalized. Returns false when no tap qualifies. At level 0
// the only tap with weight is the pixel itself.
bool upsampleTensor(const TensorField& level, int levelIndex, uint32_t i, uint32_t j, double pixelDepth,
                    double depthThreshold, SymmetricTensor& result);

// Full-resolution curvature after `passes` diffusion passes.
std::vector<CurvatureSample> curvatureDiffusion(const GBufferView& gbuffer, int passes, double depthThreshold);

// Full-resolution curvature at scale sigma from the pyramid: the tensors of the two levels
// of levelBlend(sigma) brought to full resolution by upsampleTensor and mixed (tensor
// components, before the eigen-decomposition). A level without a qualifying tap drops
// out and the other takes its weight; with neither, the level-0 tensor of the pixel is used.
std::vector<CurvatureSample> curvaturePyramid(const GBufferView& gbuffer, double sigma, double depthThreshold);

}  // namespace lw::reference

// Shape analysis math shared by the curvature_*.comp passes, the same operations in the
// same order as passes/curvature_reference.cpp (see docs/shape_analysis.md).
// Pixel (i, j) has j counted from the top; tensors are in x right, y UP: d/dy = -d/dj.
// Surfaces are read as a "normal" image (xy = s, w = coverage) plus a depth image;
// texelFetch reads any format and never filters. Tensor levels are rgba32f
// (xx, xy, yy, depth), depth 0 where the pixel holds no tensor.
#ifndef LIGHTWARP_CURVATURE_GLSL
#define LIGHTWARP_CURVATURE_GLSL

const float kHalfPi = 1.57079632679489662;

bool depthsConnected(float depthA, float depthB, float depthThreshold) {
    return abs(depthA - depthB) < depthThreshold * min(depthA, depthB);
}

bool insideImage(ivec2 p, ivec2 size) {
    return all(greaterThanEqual(p, ivec2(0))) && all(lessThan(p, size));
}

// Covered surface sample at p: s and depth, or false for background.
bool surfaceSample(sampler2D normalImage, sampler2D depthImage, ivec2 p, out vec2 s, out float depth) {
    const vec4 normal = texelFetch(normalImage, p, 0);
    depth = texelFetch(depthImage, p, 0).r;
    s = normal.xy;
    return normal.w > 0.5 && depth > 0.0;
}

// Neighbour q of a covered centre with depth centreDepth: its s when inside the image,
// covered and connected.
bool connectedSample(sampler2D normalImage, sampler2D depthImage, ivec2 q, float centreDepth,
                     float depthThreshold, out vec2 s) {
    float depth;
    return insideImage(q, textureSize(normalImage, 0)) && surfaceSample(normalImage, depthImage, q, s, depth) &&
           depthsConnected(centreDepth, depth, depthThreshold);
}

// d/dx or d/dy of s from the neighbours at +step (forward) and -step (backward): central,
// one-sided, or 0 when neither connects (returns false).
bool axisDerivative(sampler2D normalImage, sampler2D depthImage, ivec2 p, ivec2 forwardStep, vec2 centreS,
                    float centreDepth, float depthThreshold, out vec2 derivative) {
    vec2 forwardS, backwardS;
    const bool hasForward =
        connectedSample(normalImage, depthImage, p + forwardStep, centreDepth, depthThreshold, forwardS);
    const bool hasBackward =
        connectedSample(normalImage, depthImage, p - forwardStep, centreDepth, depthThreshold, backwardS);
    if (hasForward && hasBackward) {
        derivative = (forwardS - backwardS) * 0.5;
    } else if (hasForward) {
        derivative = forwardS - centreS;
    } else if (hasBackward) {
        derivative = centreS - backwardS;
    } else {
        derivative = vec2(0.0);
    }
    return hasForward || hasBackward;
}

// H = sym(J(s)) at p times unitScale (1 / 2^level), as (xx, xy, yy); false when p is
// uncovered or has no connected neighbour on either axis. depth receives p's depth.
bool curvatureTensor(sampler2D normalImage, sampler2D depthImage, ivec2 p, float depthThreshold, float unitScale,
                     out vec3 tensor, out float depth) {
    tensor = vec3(0.0);
    vec2 s;
    if (!surfaceSample(normalImage, depthImage, p, s, depth)) return false;
    vec2 dsdx, dsdy;
    const bool hasX = axisDerivative(normalImage, depthImage, p, ivec2(1, 0), s, depth, depthThreshold, dsdx);
    // +y is the row above.
    const bool hasY = axisDerivative(normalImage, depthImage, p, ivec2(0, -1), s, depth, depthThreshold, dsdy);
    if (!hasX && !hasY) return false;
    tensor = vec3(dsdx.x, 0.5 * (dsdy.x + dsdx.y), dsdy.y) * unitScale;
    return true;
}

// (kappa_u, kappa_v, u.x, u.y): |kappa_u| >= |kappa_v|, u unit with u.x >= 0.
vec4 eigenDecompose(vec3 tensor) {
    const float xx = tensor.x, xy = tensor.y, yy = tensor.z;
    const float mean = 0.5 * (xx + yy);
    const float halfDifference = 0.5 * (xx - yy);
    const float radius = sqrt(halfDifference * halfDifference + xy * xy);
    // atan(0, 0) is undefined in GLSL: a diagonal tensor takes its angle directly.
    float angle = xy != 0.0 ? 0.5 * atan(2.0 * xy, xx - yy) : (xx >= yy ? 0.0 : kHalfPi);
    vec2 kappa;
    if (mean >= 0.0) {
        kappa = vec2(mean + radius, mean - radius);
    } else {
        kappa = vec2(mean - radius, mean + radius);
        angle += angle > 0.0 ? -kHalfPi : kHalfPi;
    }
    // cos is >= 0 on (-pi/2, pi/2]; abs() drops the -4e-8 that cos(float(pi / 2)) gives.
    return vec4(kappa, abs(cos(angle)), sin(angle));
}

// Depth-guided bilinear upsampling of a tensor level (level >= 1) to full-resolution
// pixel p of depth pixelDepth: the 2x2 bilinear taps holding a tensor whose depth
// connects to pixelDepth, renormalized; false when none does.
bool upsampleTensor(sampler2D tensorLevel, int level, ivec2 p, float pixelDepth, float depthThreshold,
                    out vec3 tensor) {
    const vec2 position = (vec2(p) + 0.5) * exp2(-float(level)) - 0.5;
    const vec2 origin = floor(position);
    const vec2 fraction = position - origin;
    const ivec2 size = textureSize(tensorLevel, 0);
    vec3 sum = vec3(0.0);
    float weightSum = 0.0;
    for (int b = 0; b < 2; ++b) {
        for (int a = 0; a < 2; ++a) {
            const ivec2 tap = ivec2(origin) + ivec2(a, b);
            if (!insideImage(tap, size)) continue;
            const vec4 texel = texelFetch(tensorLevel, tap, 0);
            if (!(texel.w > 0.0) || !depthsConnected(texel.w, pixelDepth, depthThreshold)) continue;
            const float weight = (a == 1 ? fraction.x : 1.0 - fraction.x) * (b == 1 ? fraction.y : 1.0 - fraction.y);
            sum += texel.xyz * weight;
            weightSum += weight;
        }
    }
    tensor = weightSum > 0.0 ? sum / weightSum : vec3(0.0);
    return weightSum > 0.0;
}

#endif

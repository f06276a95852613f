// Shape analysis math shared by the curvature_*.comp passes, the same operations in the
// same order as passes/reference/curvature.cpp (see docs/shape_analysis.md).
// Pixel (i, j) has j counted from the top; tensors are in x right, y UP: d/dy = -d/dj.
// The surface is read from the G-buffer (normal: xy = s, w = coverage; depth); texelFetch
// reads any format and never filters. Tensor images are rgba32f (xx, xy, yy, signed
// depth): depth > 0 a full tensor (the only kind any average uses), < 0 a partial one at
// -depth (one axis without connected neighbour), 0 none.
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

// H = sym(J(s)) at p as (xx, xy, yy) and its signed depth: -depth when one axis has no
// connected neighbour (partial), 0 when p is uncovered or neither axis has one.
vec4 curvatureTensor(sampler2D normalImage, sampler2D depthImage, ivec2 p, float depthThreshold) {
    vec2 s;
    float depth;
    if (!surfaceSample(normalImage, depthImage, p, s, depth)) return vec4(0.0);
    vec2 dsdx, dsdy;
    const bool hasX = axisDerivative(normalImage, depthImage, p, ivec2(1, 0), s, depth, depthThreshold, dsdx);
    // +y is the row above.
    const bool hasY = axisDerivative(normalImage, depthImage, p, ivec2(0, -1), s, depth, depthThreshold, dsdy);
    if (!hasX && !hasY) return vec4(0.0);
    return vec4(dsdx.x, 0.5 * (dsdy.x + dsdx.y), dsdy.y, hasX && hasY ? depth : -depth);
}

// A full tensor texel (depth > 0) whose depth connects to centreDepth.
bool connectedFullTensor(vec4 texel, float centreDepth, float depthThreshold) {
    return texel.w > 0.0 && depthsConnected(texel.w, centreDepth, depthThreshold);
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

// The curvature of a tensor texel (full or partial), 0 where it holds none.
vec4 curvatureOf(vec4 texel) { return texel.w != 0.0 ? eigenDecompose(texel.xyz) : vec4(0.0); }

// Depth-guided bilinear upsampling of a tensor level (level >= 1) to full-resolution
// pixel p of depth pixelDepth: the 2x2 bilinear taps holding a full tensor whose depth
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
            if (!connectedFullTensor(texel, pixelDepth, depthThreshold)) continue;
            const float weight = (a == 1 ? fraction.x : 1.0 - fraction.x) * (b == 1 ? fraction.y : 1.0 - fraction.y);
            sum += texel.xyz * weight;
            weightSum += weight;
        }
    }
    tensor = weightSum > 0.0 ? sum / weightSum : vec3(0.0);
    return weightSum > 0.0;
}

#endif

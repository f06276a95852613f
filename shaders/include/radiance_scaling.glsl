// Radiance scaling as MeshLab's filter computes it, GLSL twin of
// passes/include/lightwarp/radiance_scaling.hpp (docs/techniques.md).
#ifndef LW_RADIANCE_SCALING_GLSL
#define LW_RADIANCE_SCALING_GLSL

// MeshLab's gradient buffer: -(n.x, n.y) (1 / max(n.z, 0.01))^0.4.
vec2 lw_radianceGradient(vec3 normal) {
    return -normal.xy * pow(1.0 / max(normal.z, 0.01), 0.4);
}

// c0 = -(hxx + hyy) / 2: up is the row above.
float lw_radianceCurvatureFromGradient(float rightX, float leftX, float upY, float downY) {
    return -((rightX - leftX) + (upY - downY)) / 2.0;
}

float lw_radianceCurvature(float c0, float enhancement) {
    return clamp(tanh(c0 * 15.0 * enhancement / 3.11622), -1.0, 1.0);
}

float lw_radianceSilhouetteTerm(float normalizedDepthDifference) {
    return smoothstep(0.96, 0.97, max(1.0 - abs(normalizedDepthDifference), 0.9));
}

float lw_radianceNormalizedDepthDifference(float neighbourDepth, float depth) {
    return (neighbourDepth - depth) / depth;
}

float lw_radianceWeightedCurvature(float c, float silhouetteWeight) {
    return c * max(silhouetteWeight - 0.5, 0.0);
}

float lw_radianceCurvatureFromAnalysis(float kappaU, float kappaV, float analysisScale) {
    return (kappaU + kappaV) * max(analysisScale, 1.0);
}

float lw_radianceDirectionalCurvatureFromAnalysis(vec4 tensor, vec2 t, float analysisScale) {
    const float along = dot(tensor.zw, t), across = tensor.z * t.y - tensor.w * t.x;
    return 2.0 * (tensor.x * along * along + tensor.y * across * across) * max(analysisScale, 1.0);
}

// 1 + (1 - e^-beta) (s - alpha) / (the denominator): exactly 1 at beta = 0; decay = e^-beta.
float lw_radianceScalingFunctionOfDecay(float s, float decay) {
    const float alpha = 0.1;
    return 1.0 + (1.0 - decay) * (s - alpha) / (alpha + s * (decay - alpha - alpha * decay));
}

float lw_radianceScalingFunction(float s, float beta) {
    return lw_radianceScalingFunctionOfDecay(s, exp(-beta));
}

float lw_radianceExposedShading(float luminance, float exposureScale) {
    return clamp(exposureScale * luminance, 0.0, 1.0);
}

vec3 lw_radianceClaySphere(vec2 uv, vec3 base, float highlight) {
    vec2 xy = 2.0 * uv - 1.0;
    const float radius2 = dot(xy, xy);
    if (radius2 > 1.0) xy /= sqrt(radius2);
    const vec3 m = vec3(xy, sqrt(max(1.0 - dot(xy, xy), 0.0)));
    const vec3 light = vec3(-0.48, 0.6, 0.64);
    const vec3 halfVector = normalize(light + vec3(0.0, 0.0, 1.0));
    const float diffuse = max(dot(m, light), 0.0);
    return base * (0.25 + 0.75 * diffuse) + vec3(highlight * pow(max(dot(m, halfVector), 0.0), 24.0));
}

vec3 lw_radianceConvexSphere(vec2 uv) {
    return lw_radianceClaySphere(uv, vec3(0.82, 0.56, 0.4), 0.3);
}

vec3 lw_radianceConcaveSphere(vec2 uv) {
    return lw_radianceClaySphere(uv, vec3(0.36, 0.46, 0.62), 0.1);
}

float lw_radianceSphereTransition(float transitionCurvature) {
    return smoothstep(0.3, 0.7, transitionCurvature / 2.0 + 0.5);
}

float lw_radianceGreyDescriptor(float c, float silhouetteWeight) {
    return clamp(c / 2.0 + 0.5 - (1.0 - silhouetteWeight), 0.0, 1.0);
}

vec3 lw_radianceColorDescriptor(float c) {
    const vec3 nearFlat = vec3(1.0, 0.95, 0.6), convex = vec3(0.1, 0.25, 1.0), concave = vec3(1.0, 0.15, 0.1);
    if (abs(c) < 0.02) return nearFlat;
    const float amount = min(4.0 * abs(c), 1.0);
    return nearFlat + ((c > 0.0 ? convex : concave) - nearFlat) * amount;
}
#endif

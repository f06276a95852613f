// The constants and enum values that the C++ host and the GLSL shaders must agree on, each
// defined once. Both languages include this file: the GLSL directly (LW_* as written here),
// the C++ headers through their own names (lw::kPoolGroups, lw::ShadingModel::Glossy, ...),
// defined from these. Plain macros because the preprocessor is the one syntax both share; a
// literal keeps each language's type (0.01 is a float in GLSL, a double in C++, as before).
// tests/test_shared_constants.cpp compares the GLSL values with the C++ names.
#ifndef LW_SHARED_CONSTANTS_H
#define LW_SHARED_CONSTANTS_H

// lw::ShadingModel: the `material` parameter's choices; lighting.comp's LW_MATERIAL.
#define LW_MATERIAL_LAMBERT 0
#define LW_MATERIAL_GLOSSY 1
#define LW_MATERIAL_MIRROR 2
#define LW_MATERIAL_TOON 3
#define LW_MATERIAL_LIT_SPHERE 4

// lw::LightType: LwLight::type.
#define LW_LIGHT_DIRECTIONAL 0
#define LW_LIGHT_POINT 1

// lw::EnvironmentForm: how the environment term is estimated; lighting.comp's LW_FORM.
#define LW_FORM_FORWARD 0
#define LW_FORM_JACOBIAN 1
#define LW_FORM_MIS 2

// lw::WarpProfile: how curvature becomes compression.
#define LW_PROFILE_COMPRESS 0
#define LW_PROFILE_SIGNED 1

// lw::WarpWeight: how a warped light is weighted.
#define LW_WARP_WEIGHT_BRIGHTNESS 0
#define LW_WARP_WEIGHT_JACOBIAN 1

// The environment sample pool (lw::kPoolGroups, lw::kPoolFrames): groups x frames blocks; the
// salt (lw::kPoolBlockSalt) keeps a pixel's block independent of its BRDF points.
#define LW_POOL_GROUPS 16u
#define LW_POOL_FRAMES 16u
#define LW_POOL_BLOCK_SALT 0x5bd1e995u

// The MIS form's control variate: the falloffs of its weight with the warp for the cosine lobe
// (lw::kCosineControlFalloff) and the Phong lobe (lw::kGlossyControlFalloff), and glossy's taps
// (lw::kControlTaps; lw::kControlTapWeights, the binomial (1, 4, 6, 4, 1) / 16, as an
// initializer list).
#define LW_COSINE_CONTROL_FALLOFF 0.25
#define LW_GLOSSY_CONTROL_FALLOFF 1.0
#define LW_CONTROL_TAPS 5
#define LW_CONTROL_TAP_WEIGHT_LIST 0.0625, 0.25, 0.375, 0.25, 0.0625

// Refined environment lights: the children per light (lw::kEnvironmentLightChildren) and the
// share of its widened lobe's peak above which a light is weighed as them (lw::kLightRefineShare).
#define LW_LIGHT_CHILDREN 4
#define LW_REFINE_SHARE 0.01

// lw::ToneOperator: the ToneMap node's `operator` choices.
#define LW_TONE_ACES 0
#define LW_TONE_REINHARD 1
#define LW_TONE_CLAMP 2

// The exposure meter's luminance range (lw::kMeteredLuminanceFloor, lw::kMeteredLuminanceCeiling).
#define LW_METERED_LUMINANCE_FLOOR 1e-4
#define LW_METERED_LUMINANCE_CEILING 1e8

// lw::ExposureSource: where an exposure record's EV came from.
#define LW_EXPOSURE_MANUAL 0u
#define LW_EXPOSURE_COVERED 1u     // metered over the covered (surface) pixels
#define LW_EXPOSURE_ALL_PIXELS 2u  // no pixel covered: metered over the whole image

#endif  // LW_SHARED_CONSTANTS_H

#include "lightwarp/reference/lighting.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/gtc/packing.hpp>

#include "lightwarp/error.hpp"
#include "lightwarp/radiance_scaling.hpp"
#include "lightwarp/resources.hpp"

namespace lw::reference {
namespace {
constexpr double kPi = std::numbers::pi;

glm::dvec3 texelOf(const ImageRGBA32F& image, uint32_t x, uint32_t y) {
    const float* t = &image.texels[(size_t(y) * image.width + x) * 4];
    return {t[0], t[1], t[2]};
}

// The most a bilinear lookup of `image` at footprint f moves per unit of movement of each of
// its fractions (SamplingSensitivity::perSubTexel).
glm::dvec3 footprintSlope(const ImageRGBA32F& image, const BilinearFootprint& f) {
    const glm::dvec3 a = texelOf(image, f.x0, f.y0), b = texelOf(image, f.x1, f.y0), c = texelOf(image, f.x0, f.y1),
                     d = texelOf(image, f.x1, f.y1);
    return glm::abs((1.0 - f.fy) * (b - a) + f.fy * (d - c)) + glm::abs((1.0 - f.fx) * (c - a) + f.fx * (d - b)) +
           glm::abs(a - b - c + d);
}

// The same for chain.sampleLod(uv, lod), over the levels it reads.
glm::dvec3 subTexelSlope(const MipChain& chain, glm::dvec2 uv, double lod) {
    const auto levelSlope = [&](uint32_t index) {
        const ImageRGBA32F& image = chain.level(index);
        return footprintSlope(image, bilinearFootprint(image.width, image.height, uv, true));
    };
    const double clamped = std::clamp(lod, 0.0, double(chain.levels() - 1));
    const auto base = static_cast<uint32_t>(std::floor(clamped));
    const double fraction = clamped - base;
    return fraction == 0.0 ? levelSlope(base) : (1.0 - fraction) * levelSlope(base) + fraction * levelSlope(base + 1);
}
}  // namespace

MipChain readBackMipChain(const Context& context, const Image& image) {
    if (image.format() != VK_FORMAT_R16G16B16A16_SFLOAT)
        throw Error("readBackMipChain: image '" + image.name() + "' is " + formatName(image.format()) + ", not RGBA16F");
    std::vector<ImageRGBA32F> levels;
    for (uint32_t level = 0; level < image.desc().mipLevels; ++level) {
        const auto halves = fromBytes<uint16_t>(readImage(context, image, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, level));
        ImageRGBA32F pixels{std::max(1u, image.width() >> level), std::max(1u, image.height() >> level), {}, 0};
        pixels.texels.resize(halves.size());
        std::transform(halves.begin(), halves.end(), pixels.texels.begin(), [](uint16_t h) { return glm::unpackHalf1x16(h); });
        levels.push_back(std::move(pixels));
    }
    return MipChain(std::move(levels));
}

Surface makeSurface(const ViewUniforms& view, glm::ivec2 pixel, float depth, glm::vec3 normal, glm::vec3 albedo,
                    const WarpParams& warp, glm::vec4 curvature) {
    Surface s;
    s.p = view.viewPosition(pixel, depth);
    s.e = view.toEye(pixel, depth);
    const glm::dvec3 n(normal);
    const double lengthSquared = glm::dot(n, n);
    s.n = lengthSquared > 0.0 ? n / std::sqrt(lengthSquared) : s.e;
    s.r = mirror(s.e, s.n);
    s.albedo = glm::dvec3(albedo);
    s.frame = LocalFrameD{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    if (warp.enabled) {
        s.lambda = warpLambdas(double(curvature.x), curvature.y, warp.sigma, warp.alpha, warp.c0, warp.profile);
        s.frame = LocalFrameD::fromDirection(glm::dvec2(curvature.z, curvature.w), s.e);
    }
    s.warped = s.lambda != glm::dvec2(1.0);
    s.weight = warp.weight;
    return s;
}

double scalingCurvature(const ScalingParams& scaling, glm::vec4 curvature, double sigma) {
    const double c0 = radianceCurvatureFromAnalysis(double(curvature.x), double(curvature.y), sigma);
    const double c = radianceWeightedCurvature(radianceCurvature(c0, scaling.enhancement), 1.0);
    return scaling.invert ? -c : c;
}

glm::dvec3 scaled(const Surface& s, const glm::dvec3& value, double shading) {
    return s.scaled ? value * radianceScalingFunctionOfDecay(shading, s.scalingDecay) : value;
}

glm::dvec3 reflectance(const Surface& s, const MaterialParams& m, const glm::dvec3& l) {
    const double cosTheta = glm::dot(s.n, l);
    if (m.kind == ShadingModel::Toon) {
        const double toon = toonResponse(cosTheta, m.bands);
        return scaled(s, lambertBrdf(s.albedo) * toon, toon);
    }
    if (m.kind == ShadingModel::Mirror) return glm::dvec3(0.0);
    const double response = std::max(cosTheta, 0.0);
    if (m.kind == ShadingModel::Glossy)
        return scaled(s, phongBrdf(s.albedo, m.exponent, s.r, l) * response, phongLobe(m.exponent, s.r, l));
    return scaled(s, lambertBrdf(s.albedo) * response, response);
}

double widenedExponent(double exponent, double spread) { return exponent / (1.0 + 0.5 * exponent * spread); }

glm::dvec3 warpedReflectance(const Surface& s, const MaterialParams& m, const glm::dvec3& l, double spread, double& share) {
    MaterialParams widened = m;
    const bool widen = m.kind == ShadingModel::Glossy && spread > 0.0;
    share = 0.0;
    glm::dvec3 seenFrom = l;
    double weight = 1.0;
    if (s.warped) {
        const glm::dvec3 local = s.frame.toLocal(l);
        const glm::dvec3 unwarped = unwarp(local, s.lambda);
        const double jacobian = widen || s.weight == WarpWeight::Jacobian ? warpJacobian(local, s.lambda) : 1.0;
        weight = s.weight == WarpWeight::Jacobian ? jacobian : brightnessWeight(local, unwarped);
        seenFrom = s.frame.toWorld(unwarped);
        spread *= jacobian;
    }
    if (widen) {
        widened.exponent = widenedExponent(m.exponent, spread);
        const double cosToMirror = glm::dot(s.r, seenFrom);
        share = cosToMirror > 0.0 ? std::pow(cosToMirror, widened.exponent) : 0.0;
    }
    return reflectance(s, widened, seenFrom) * weight;  // weight 1 unwarped: the same bits
}

glm::dvec3 warpedReflectance(const Surface& s, const MaterialParams& m, const glm::dvec3& l, double spread) {
    double share;
    return warpedReflectance(s, m, l, spread, share);
}

double forwardWeight(const Surface& s, const glm::dvec3& l, const glm::dvec3& lookup, double jacobian) {
    if (!s.warped || s.weight == WarpWeight::Jacobian) return 1.0;
    return brightnessWeight(s.frame.toLocal(lookup), s.frame.toLocal(l)) / jacobian;
}

glm::dvec3 lightIrradiance(const GpuLight& light, const glm::dvec3& p, glm::dvec3& l) {
    if (light.type == LightType::Point) {
        const glm::dvec3 d = glm::dvec3(light.vector) - p;
        const double distanceSquared = glm::dot(d, d);
        if (!(distanceSquared > 0.0)) {
            l = {0.0, 0.0, 1.0};
            return glm::dvec3(0.0);
        }
        l = d / std::sqrt(distanceSquared);
        return glm::dvec3(light.radiance) / distanceSquared;
    }
    l = glm::dvec3(light.vector);
    return glm::dvec3(light.radiance);
}

glm::dvec3 warpDirection(const Surface& s, const glm::dvec3& d, double& jacobian) {
    jacobian = 1.0;
    if (!s.warped) return d;
    const glm::dvec3 warped = warp(s.frame.toLocal(d), s.lambda);
    jacobian = warpJacobian(warped, s.lambda);
    return s.frame.toWorld(warped);
}

glm::dvec3 unwarpDirection(const Surface& s, const glm::dvec3& d, double& jacobian) {
    jacobian = 1.0;
    if (!s.warped) return d;
    const glm::dvec3 local = s.frame.toLocal(d);
    jacobian = warpJacobian(local, s.lambda);
    return s.frame.toWorld(unwarp(local, s.lambda));
}

DirectionSample<double> sampleBrdf(const Surface& s, const MaterialParams& m, glm::dvec2 xi) {
    if (m.kind == ShadingModel::Glossy) return samplePhongLobe(s.r, m.exponent, xi);
    return m.kind == ShadingModel::Toon ? samplePhongLobe(s.n, 0.0, xi) : sampleCosineHemisphere(s.n, xi);
}

double brdfPdf(const Surface& s, const MaterialParams& m, const glm::dvec3& l) {
    if (m.kind == ShadingModel::Glossy) return phongLobePdf(s.r, m.exponent, l);
    return m.kind == ShadingModel::Toon ? phongLobePdf(s.n, 0.0, l) : cosineHemispherePdf(s.n, l);
}

double environmentLod(uint32_t width, uint32_t height, int count, double pdf, double jacobian, uint32_t levels) {
    const double lodBase = std::log2(double(width) * double(height) / (4.0 * kPi * count));
    return std::clamp(0.5 * (lodBase - std::log2(pdf * jacobian)), 0.0, double(levels - 1));
}

glm::dvec3 deltaLighting(const Surface& s, const MaterialParams& m, const std::vector<GpuLight>& lights,
                         size_t environmentLightBegin, const std::vector<GpuLight>& children) {
    glm::dvec3 radiance(0.0);
    for (size_t i = 0; i < lights.size(); ++i) {
        glm::dvec3 l;
        const glm::dvec3 irradiance = lightIrradiance(lights[i], s.p, l);
        double share;
        const glm::dvec3 reflected = warpedReflectance(s, m, l, lights[i].spread, share) * irradiance;
        if (children.empty() || !(share > kLightRefineShare)) {
            radiance += reflected;
            continue;
        }
        const size_t first = kEnvironmentLightChildren * (i - environmentLightBegin);
        glm::dvec3 refined(0.0);
        for (size_t j = first; j < first + kEnvironmentLightChildren; ++j)
            refined +=
                warpedReflectance(s, m, glm::dvec3(children[j].vector), children[j].spread) * glm::dvec3(children[j].radiance);
        radiance += glm::mix(reflected, refined, std::min(share / kLightRefineShare - 1.0, 1.0));
    }
    return radiance;
}

glm::dvec3 forwardEnvironment(const Surface& s, const MaterialParams& m, const MipChain& environment,
                              const glm::dmat3& viewToWorld, int count, glm::uvec2 scramble, bool filtered,
                              uint32_t accumulationIndex, SamplingSensitivity* sensitivity) {
    if (sensitivity) *sensitivity = {};
    double jacobian;
    if (m.kind == ShadingModel::Mirror) {
        const glm::dvec2 uv = latLongUv(viewToWorld * warpDirection(s, s.r, jacobian));
        // Its one direction is the lobe's peak: shading value 1.
        const glm::dvec3 albedo = scaled(s, s.albedo, 1.0);
        if (sensitivity) sensitivity->perSubTexel = albedo * subTexelSlope(environment, uv, 0.0);
        return albedo * environment.sampleLod(uv, 0.0);
    }
    const ImageRGBA32F& top = environment.level(0);
    const uint32_t first = accumulationIndex * static_cast<uint32_t>(count);
    const int filterCount = count * static_cast<int>(accumulationIndex + 1);  // the samples the accumulated mean holds
    glm::dvec3 sum(0.0);
    for (int i = 0; i < count; ++i) {
        const glm::dvec2 xi(samplePoint(first + static_cast<uint32_t>(i), scramble));
        const DirectionSample<double> sample = sampleBrdf(s, m, xi);
        const glm::dvec3 lookup = warpDirection(s, sample.direction, jacobian);
        const glm::dvec3 weight =
            reflectance(s, m, sample.direction) * forwardWeight(s, sample.direction, lookup, jacobian) / sample.pdf;
        const double lod =
            filtered ? environmentLod(top.width, top.height, filterCount, sample.pdf, jacobian, environment.levels()) : 0.0;
        const glm::dvec2 uv = latLongUv(viewToWorld * lookup);
        sum += weight * environment.sampleLod(uv, lod);
        if (!sensitivity) continue;
        sensitivity->perSubTexel += glm::abs(weight) * subTexelSlope(environment, uv, lod) / double(count);
        if (m.kind == ShadingModel::Toon) {
            const double band = double(m.bands) * glm::dot(s.n, sample.direction);
            if (band > -double(m.bands) * kToonEdgeWidth && std::abs(band - std::round(band)) < double(m.bands) * kToonEdgeWidth)
                sensitivity->toonEdge +=
                    glm::abs(lambertBrdf(s.albedo) / double(m.bands) * forwardWeight(s, sample.direction, lookup, jacobian) /
                             sample.pdf * environment.sampleLod(uv, lod)) /
                    double(count);
        }
        // Between two levels the lookup is linear in the lod: the slope is their difference.
        if (lod > 0.0 && lod < double(environment.levels() - 1)) {
            const double lower = std::floor(lod);
            sensitivity->perLod +=
                glm::abs(weight * (environment.sampleLod(uv, lower + 1.0) - environment.sampleLod(uv, lower))) / double(count);
        }
    }
    return sum / double(count);
}

uint32_t environmentPoolBlock(glm::uvec2 scramble, uint32_t accumulationIndex) {
    const glm::uvec2 hash(pcgHash(scramble.x ^ kPoolBlockSalt), pcgHash(scramble.y));  // independent of the BRDF points
    return (hash.x % kPoolGroups) * kPoolFrames + (hash.y + accumulationIndex) % kPoolFrames;
}

glm::dvec3 jacobianEnvironment(const Surface& s, const MaterialParams& m, const MipChain& environment,
                               const EnvironmentDistribution& distribution, const glm::dmat3& viewToWorld, int count,
                               glm::uvec2 scramble, glm::uvec2 poolScramble, uint32_t accumulationIndex) {
    const glm::dmat3 worldToView = glm::transpose(viewToWorld);
    const auto levelZero = [&](glm::dvec2 uv) { return environment.sampleLod(uv, 0.0); };
    const uint32_t first = environmentPoolBlock(scramble, accumulationIndex) * static_cast<uint32_t>(count);
    glm::dvec3 sum(0.0);
    for (int i = 0; i < count; ++i) {
        const EnvironmentPoolSample sample =
            environmentPoolSample(distribution, first + static_cast<uint32_t>(i), poolScramble, levelZero);
        if (!(sample.pdf > 0.0)) continue;
        sum += warpedReflectance(s, m, worldToView * sample.direction) * sample.radiance / sample.pdf;
    }
    return sum / double(count);
}

double controlVariateWeight(const Surface& s, const MaterialParams& m) {
    if (controlExponent(m) == 0) return 0.0;
    const double warp = std::abs(std::log(s.lambda.x)) + std::abs(std::log(s.lambda.y));
    return std::exp(-(m.kind == ShadingModel::Glossy ? kGlossyControlFalloff : kCosineControlFalloff) * warp);
}

ControlVariate controlVariate(const Surface& s, const MaterialParams& m) {
    const double beta = controlVariateWeight(s, m);
    if (m.kind != ShadingModel::Glossy) return {beta * s.albedo, 1, {s.n}, 1.0};
    const double exponent = controlExponent(m);
    double jacobian;
    const glm::dvec3 axis = warpDirection(s, s.r, jacobian);
    // The lobe's image: the warp's secants one standard deviation (per axis 1 / sqrt(n + 3)) either
    // side of r. Their Gram matrix's eigenvalues are the squared stretches of its axes; the taps'
    // spread along the major one supplies its variance beyond the minor one's, (major - minor) /
    // (n + 3): continuous, 0 where the image is round and its axes are arbitrary. Five taps
    // (1, 4, 6, 4, 1) / 16 at -2t .. 2t have variance t^2.
    glm::dvec3 offset(0.0);
    if (s.warped) {
        const double delta = 1.0 / std::sqrt(m.exponent + 3.0);
        const glm::dvec3 t1 =
            glm::normalize(glm::cross(s.r, std::abs(s.r.z) < 0.9 ? glm::dvec3(0.0, 0.0, 1.0) : glm::dvec3(1.0, 0.0, 0.0)));
        const glm::dvec3 t2 = glm::cross(s.r, t1);
        double unused;
        const auto secant = [&](const glm::dvec3& t) {
            return (warpDirection(s, glm::normalize(s.r + delta * t), unused) -
                    warpDirection(s, glm::normalize(s.r - delta * t), unused)) /
                   (2.0 * delta);
        };
        const glm::dvec3 d1 = secant(t1), d2 = secant(t2);
        const double g11 = glm::dot(d1, d1), g22 = glm::dot(d2, d2), g12 = glm::dot(d1, d2);
        const double angle = 0.5 * std::atan2(2.0 * g12, g11 - g22);                       // of the major eigenvector
        const double difference = std::sqrt((g11 - g22) * (g11 - g22) + 4.0 * g12 * g12);  // major - minor
        glm::dvec3 majorAxis = std::cos(angle) * d1 + std::sin(angle) * d2;
        majorAxis -= glm::dot(majorAxis, axis) * axis;  // tangent at W(r): the taps lie symmetric about it
        if (glm::dot(majorAxis, majorAxis) > 0.0) offset = std::sqrt(difference / (m.exponent + 3.0)) * glm::normalize(majorAxis);
    }
    ControlVariate control{
        beta * std::max(glm::dot(s.n, s.r), 0.0) * forwardWeight(s, s.r, axis, jacobian) * s.albedo, kControlTaps, {}, exponent};
    for (int j = 0; j < kControlTaps; ++j) control.taps[j] = glm::normalize(axis + double(j - 2) * offset);
    return control;
}

namespace {
double tapWeight(const ControlVariate& control, int j) { return control.tapCount == 1 ? 1.0 : kControlTapWeights[j]; }
}  // namespace

glm::dvec3 controlIntegral(const ControlVariate& control, const MipChain& filtered, const glm::dmat3& viewToWorld) {
    glm::dvec3 sum(0.0);
    for (int j = 0; j < control.tapCount; ++j)
        sum += tapWeight(control, j) * filtered.bilinear(0, latLongUv(viewToWorld * control.taps[j]));
    return control.weight * sum;
}

glm::dvec3 misEnvironment(const Surface& s, const MaterialParams& m, const MipChain& environment,
                          const EnvironmentDistribution& distribution, const MipChain* filtered, const glm::dmat3& viewToWorld,
                          int count, glm::uvec2 scramble, glm::uvec2 poolScramble, uint32_t accumulationIndex,
                          glm::dvec3* magnitude, SamplingSensitivity* sensitivity) {
    if (sensitivity) *sensitivity = {};
    const MisSampleCounts counts = misSampleCounts(count, m);
    const double brdfCount = counts.brdf, environmentCount = counts.environment;
    // The control variate h: its integral, and its share of each sample (h(l') / J(l')).
    const ControlVariate control = controlVariate(s, m);
    if (controlExponent(m) > 0 && !filtered)
        throw Error("misEnvironment: the control variate needs its map (environmentCosinePower)");
    glm::dvec3 sum = filtered ? controlIntegral(control, *filtered, viewToWorld) : glm::dvec3(0.0);
    glm::dvec3 terms = glm::abs(sum);  // the magnitudes of what is summed, before the control variate cancels
    if (sensitivity && filtered)
        for (int j = 0; j < control.tapCount; ++j)
            sensitivity->perSubTexel += glm::abs(tapWeight(control, j) * control.weight) *
                                        subTexelSlope(*filtered, latLongUv(viewToWorld * control.taps[j]), 0.0);
    const auto add = [&](const glm::dvec3& weighted, const glm::dvec3& control, const glm::dvec3& radiance, double density) {
        sum += (weighted - control) * radiance / density;
        terms += (glm::abs(weighted) + glm::abs(control)) * radiance / density;
    };
    const auto controlLobe = [&](const glm::dvec3& lookup, double jacobian) {
        double lobe = 0.0;
        for (int j = 0; j < control.tapCount; ++j)
            lobe += tapWeight(control, j) * std::pow(std::max(glm::dot(control.taps[j], lookup), 0.0), control.exponent);
        return control.weight * ((control.exponent + 1.0) / (2.0 * kPi) * lobe / jacobian);
    };
    // BRDF samples: l from the lobe, looked up at l' = W(l).
    const uint32_t firstBrdf = accumulationIndex * static_cast<uint32_t>(counts.brdf);
    for (int i = 0; i < counts.brdf; ++i) {
        const DirectionSample<double> sample =
            sampleBrdf(s, m, glm::dvec2(samplePoint(firstBrdf + static_cast<uint32_t>(i), scramble)));
        double jacobian;
        const glm::dvec3 lookup = warpDirection(s, sample.direction, jacobian);
        const glm::dvec2 uv = latLongUv(viewToWorld * lookup);
        const double density = brdfCount * sample.pdf + environmentCount * distribution.pdf(uv) / jacobian;
        const glm::dvec3 weighted = reflectance(s, m, sample.direction) * forwardWeight(s, sample.direction, lookup, jacobian);
        const glm::dvec3 lobe = controlLobe(lookup, jacobian);
        add(weighted, lobe, environment.sampleLod(uv, 0.0), density);
        if (sensitivity) sensitivity->perSubTexel += glm::abs(weighted - lobe) / density * subTexelSlope(environment, uv, 0.0);
    }
    // Environment samples: l' from the pool, l = W^-1(l').
    const glm::dmat3 worldToView = glm::transpose(viewToWorld);
    const auto levelZero = [&](glm::dvec2 uv) { return environment.sampleLod(uv, 0.0); };
    const uint32_t firstEnvironment =
        environmentPoolBlock(scramble, accumulationIndex) * static_cast<uint32_t>(counts.environment);
    for (int i = 0; i < counts.environment; ++i) {
        const EnvironmentPoolSample sample =
            environmentPoolSample(distribution, firstEnvironment + static_cast<uint32_t>(i), poolScramble, levelZero);
        if (!(sample.pdf > 0.0)) continue;
        double jacobian;
        const glm::dvec3 lookup = worldToView * sample.direction;
        const glm::dvec3 l = unwarpDirection(s, lookup, jacobian);
        const double density = brdfCount * brdfPdf(s, m, l) + environmentCount * sample.pdf / jacobian;
        add(reflectance(s, m, l) * forwardWeight(s, l, lookup, jacobian), controlLobe(lookup, jacobian), sample.radiance,
            density);
    }
    if (magnitude) *magnitude = terms;
    return sum;
}

glm::dvec4 shadePixel(const LightingSettings& settings, const MipChain& environment, glm::ivec2 pixel, float depth,
                      glm::vec3 normal, glm::vec3 albedo, glm::vec4 curvature, glm::dvec3* magnitude,
                      SamplingSensitivity* sensitivity) {
    if (sensitivity) *sensitivity = {};
    if (!(depth > 0.0f)) {
        const glm::dvec3 ray = -glm::dvec3(settings.view.toEye(pixel, 1.0f));
        const glm::dvec2 uv = latLongUv(settings.viewToWorld * ray);
        const glm::dvec3 background = settings.environmentIntensity * environment.sampleLod(uv, 0.0);
        if (magnitude) *magnitude = background;
        if (sensitivity) sensitivity->perSubTexel = settings.environmentIntensity * subTexelSlope(environment, uv, 0.0);
        return {background, 0.0};
    }
    Surface s = makeSurface(settings.view, pixel, depth, normal, albedo, settings.warp, curvature);
    if (settings.scaling.enhancement > 0.0) {
        s.scaled = true;
        s.scalingDecay = std::exp(-scalingCurvature(settings.scaling, curvature, settings.warp.sigma));
    }
    if (settings.material.kind == ShadingModel::LitSphere) {
        if (!settings.litSphere) throw Error("shadePixel: the lit_sphere material needs its picture");
        double jacobian;
        const glm::dvec3 halfway = warpDirection(s, s.r, jacobian) + s.e;
        const glm::dvec3 m =
            glm::dot(halfway, halfway) > 1e-12 ? (glm::dot(s.n, s.e) < 0.0 ? -1.0 : 1.0) * glm::normalize(halfway) : s.n;
        const glm::dvec2 uv{0.5 + 0.5 * m.x, 0.5 - 0.5 * m.y};
        // A picture's colour at uv and how far the sampler's sub-texel rounding moves it.
        const auto lookup = [&](const ImageRGBA32F& picture, glm::dvec3& slope) {
            const BilinearFootprint f = bilinearFootprint(picture.width, picture.height, uv, /*repeatU=*/false);
            slope = footprintSlope(picture, f);
            return bilinearAt(f, [&](uint32_t x, uint32_t y) { return texelOf(picture, x, y); });
        };
        glm::dvec3 slope;
        glm::dvec3 colour = lookup(*settings.litSphere, slope);
        if (const ImageRGBA32F* concave = settings.litSphereConcave) {
            const double convexShare = radianceSphereTransition(
                scalingCurvature({settings.transition, settings.scaling.invert}, curvature, settings.warp.sigma));
            glm::dvec3 concaveSlope;
            colour = glm::mix(lookup(*concave, concaveSlope), colour, convexShare);
            slope = glm::mix(concaveSlope, slope, convexShare);
        }
        const glm::dvec3 value = scaled(s, s.albedo * colour, glm::length(colour));
        if (magnitude) *magnitude = value;
        if (sensitivity) {
            sensitivity->perSubTexel = glm::abs(s.albedo) * slope;
            if (s.scaled) {
                // sigma is at most e^|beta| and its slope in s at most e^|beta| / alpha (alpha = 0.1;
                // measured 0.94 of that for |beta| <= 1/2); |colour| moves at most by the channels' sum.
                const double bound = std::max(s.scalingDecay, 1.0 / s.scalingDecay);  // e^|beta|
                sensitivity->perSubTexel =
                    glm::abs(s.albedo) * (bound * slope + glm::length(colour) * bound / 0.1 * (slope.x + slope.y + slope.z));
            }
        }
        return {value, 1.0};
    }
    glm::dvec3 radiance =
        deltaLighting(s, settings.material, settings.lights, settings.environmentLightBegin, settings.lightChildren);
    // Every term but the control variate's is non-negative: their magnitudes sum to the value.
    glm::dvec3 terms = radiance;
    if (settings.environmentSamples > 0) {
        const glm::uvec2 scramble = pixelScramble(glm::uvec2(pixel), settings.seed);
        const bool sampled = settings.material.kind != ShadingModel::Mirror;
        if (sampled && settings.form != EnvironmentForm::Forward && !settings.distribution)
            throw Error("shadePixel: the Jacobian and MIS forms need an EnvironmentDistribution");
        const int count = settings.environmentSamples;
        const uint32_t block = settings.accumulationIndex;
        const glm::uvec2 poolScramble = environmentPoolScramble(settings.seedOffset, settings.seed - settings.seedOffset, block);
        const MipChain& integrated = settings.residual ? *settings.residual : environment;
        glm::dvec3 environmentTerm, misTerms(0.0);
        const bool cancels = sampled && settings.form == EnvironmentForm::Mis;
        if (!sampled) {
            environmentTerm = forwardEnvironment(s, settings.material, environment, settings.viewToWorld, count, scramble, true,
                                                 0, sensitivity);
        } else if (settings.form == EnvironmentForm::Jacobian) {
            environmentTerm = jacobianEnvironment(s, settings.material, integrated, *settings.distribution, settings.viewToWorld,
                                                  count, scramble, poolScramble, block);
        } else if (settings.form == EnvironmentForm::Mis) {
            environmentTerm = misEnvironment(s, settings.material, integrated, *settings.distribution, settings.filtered,
                                             settings.viewToWorld, count, scramble, poolScramble, block, &misTerms, sensitivity);
        } else {
            environmentTerm = forwardEnvironment(s, settings.material, integrated, settings.viewToWorld, count, scramble, true,
                                                 block, sensitivity);
        }
        if (sensitivity) {
            sensitivity->perLod *= settings.environmentIntensity;
            sensitivity->perSubTexel *= settings.environmentIntensity;
            sensitivity->toonEdge *= settings.environmentIntensity;
        }
        radiance += settings.environmentIntensity * environmentTerm;
        terms += settings.environmentIntensity * (cancels ? misTerms : environmentTerm);
    }
    if (magnitude) *magnitude = terms;
    return {radiance, 1.0};
}

}  // namespace lw::reference

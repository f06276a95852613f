#version 450
#extension GL_GOOGLE_include_directive : require
// ToneMap node, step 2 of 2 (docs/tone_map.md): one workgroup reduces the meter's partials
// (at most 16384) to the log-average luminance and writes the exposure record the
// tone-map pass applies.
// Auto: EV = log2(key / exp(mean ln L)) + compensation over the metered covered pixels, or
// over every metered pixel when none is covered, or at L = the floor when none is metered. Manual: EV = compensation, the partials unread.
#include "include/tone_map.glsl"

layout(local_size_x = 256) in;

layout(set = 0, binding = 0, std430) readonly buffer Partials {
    LwMeterPartial partials[];
} meter;
layout(set = 0, binding = 1, std430) writeonly buffer Exposure {
    LwExposureRecord record;
} exposure;

layout(push_constant) uniform Params {
    uint automatic;    // 0: manual
    float key;
    float compensation;  // the `exposure` parameter, EV
    uint partialCount;
} params;

const uint kInvocations = 256u;
shared float coveredSums[kInvocations];
shared float allSums[kInvocations];
shared uint coveredCounts[kInvocations];
shared uint allCounts[kInvocations];

void main() {
    const uint i = gl_LocalInvocationIndex;
    if (params.automatic == 0u) {  // uniform: no barrier below is skipped by some invocations only
        if (i == 0u) exposure.record = LwExposureRecord(params.compensation, 0.0, 0u, LW_EXPOSURE_MANUAL);
        return;
    }
    float coveredSum = 0.0, allSum = 0.0;
    uint coveredCount = 0u, allCount = 0u;
    for (uint p = i; p < params.partialCount; p += kInvocations) {
        coveredSum += meter.partials[p].coveredLogSum;
        allSum += meter.partials[p].allLogSum;
        coveredCount += meter.partials[p].coveredCount;
        allCount += meter.partials[p].allCount;
    }
    coveredSums[i] = coveredSum;
    allSums[i] = allSum;
    coveredCounts[i] = coveredCount;
    allCounts[i] = allCount;
    barrier();
    for (uint stride = kInvocations / 2u; stride > 0u; stride /= 2u) {
        if (i < stride) {
            coveredSums[i] += coveredSums[i + stride];
            allSums[i] += allSums[i + stride];
            coveredCounts[i] += coveredCounts[i + stride];
            allCounts[i] += allCounts[i + stride];
        }
        barrier();
    }
    if (i != 0u) return;
    const bool anyCovered = coveredCounts[0] > 0u;
    const uint count = anyCovered ? coveredCounts[0] : allCounts[0];
    const float meanLog = count > 0u ? (anyCovered ? coveredSums[0] : allSums[0]) / float(count) : log(LW_METERED_LUMINANCE_FLOOR);
    exposure.record = LwExposureRecord(lw_autoExposureEv(meanLog, params.key, params.compensation), exp(meanLog), count,
                              anyCovered ? LW_EXPOSURE_COVERED : LW_EXPOSURE_ALL_PIXELS);
}

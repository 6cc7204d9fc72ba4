#include "hm/renderer/settings.h"

#include <cstring>
#include <iterator>

namespace hm::renderer {

const char* to_string(DebugMode m) {
    switch (m) {
        case DebugMode::None: return "none";
        case DebugMode::Normals: return "normals";
        case DebugMode::BaseColor: return "base-color";
        case DebugMode::Metallic: return "metallic";
        case DebugMode::Roughness: return "roughness";
        case DebugMode::AO: return "ao";
        case DebugMode::ShadowCascades: return "shadow-cascades";
        case DebugMode::DiffuseOnly: return "diffuse-only";
        case DebugMode::SpecularOnly: return "specular-only";
        case DebugMode::Emissive: return "emissive";
        case DebugMode::UV: return "uv";
        case DebugMode::BentNormals: return "bent-normals";
        case DebugMode::SpecularOcclusion: return "specular-occlusion";
        case DebugMode::ContactShadows: return "contact-shadows";
        case DebugMode::ShadowVisibility: return "shadow-visibility";
        case DebugMode::ImageLight: return "image-light";
    }
    return "?";
}

bool parse_debug_mode(const char* name, DebugMode& out) {
    for (uint32_t i = 0; i <= uint32_t(DebugMode::ImageLight); ++i)
        if (std::strcmp(name, to_string(DebugMode(i))) == 0) {
            out = DebugMode(i);
            return true;
        }
    return false;
}

const char* to_string(Skinning s) { return s == Skinning::Cpu ? "cpu" : "gpu"; }

bool parse_skinning(const std::string& name, Skinning& out) {
    if (name != "gpu" && name != "cpu") return false;
    out = name == "cpu" ? Skinning::Cpu : Skinning::Gpu;
    return true;
}

bool debug_mode_skips_lighting(DebugMode m) {
    switch (m) {
        case DebugMode::None:
        case DebugMode::DiffuseOnly:
        case DebugMode::SpecularOnly:
        case DebugMode::ContactShadows:
        case DebugMode::ShadowVisibility:
        case DebugMode::ImageLight: return false;
        default: return true;
    }
}

const char* to_string(Quality q) {
    switch (q) {
        case Quality::Low: return "low";
        case Quality::Medium: return "medium";
        case Quality::High: return "high";
        case Quality::Reference: return "reference";
    }
    return "?";
}

bool parse_quality(const std::string& name, Quality& out) {
    for (auto q : {Quality::Low, Quality::Medium, Quality::High, Quality::Reference})
        if (name == to_string(q)) {
            out = q;
            return true;
        }
    return false;
}

namespace {

// One row per preset, in Quality order: every knob a preset owns.
struct Preset {
    uint32_t shadow_resolution, cascades;
    int pcf_radius;
    uint32_t ao_directions, ao_steps, contact_steps;
    IblSettings ibl;  // prefilter samples, prefilter size, LUT size, LUT samples
    uint32_t probes;  // irradiance probes along the scene's longest axis (0: off)
};

// The values come from the accuracy-versus-time sweep (bench/sweep_main.cpp,
// bench/results/sweep-*): each preset takes the knob values that sit on or near the Pareto front
// at its budget. PCF radius is the cheapest accuracy there is (the largest error drop per ms of
// any knob), so even "low" filters; cascades buy little in the small demo scene but keep large
// scenes sharp, so they only drop to 2. "reference" is every knob at the highest value the sweep
// tries (its supersampled reference renders with these).
constexpr Preset kPresets[] = {
    /* low       */ {512, 2, 1, 2, 3, 8, {64, 64, 32, 128}, 0},
    /* medium    */ {1024, 3, 2, 2, 6, 16, {128, 128, 64, 256}, 0},
    /* high      */ {2048, 4, 2, 4, 6, 16, {256, 128, 64, 512}, 0},
    /* reference */ {4096, 4, 3, 8, 12, 64, {1024, 256, 128, 1024}, 32},
};
static_assert(std::size(kPresets) == size_t(Quality::Reference) + 1, "one preset row per Quality");

}  // namespace

void apply_quality(RenderSettings& s, Quality q) {
    const Preset& p = kPresets[size_t(q)];
    s.shadow.resolution = p.shadow_resolution;
    s.shadow.cascades = p.cascades;
    s.shadow.pcf_radius = p.pcf_radius;
    s.ao.directions = p.ao_directions;
    s.ao.steps = p.ao_steps;
    s.contact.steps = p.contact_steps;
    s.ibl = p.ibl;
    s.probes.enabled = p.probes > 0;
    if (p.probes > 0) s.probes.resolution = p.probes;
}

bool same_environment_bake(const IblSettings& a, const IblSettings& b) {
    return a.prefilter_samples == b.prefilter_samples && a.prefilter_size == b.prefilter_size;
}

}  // namespace hm::renderer

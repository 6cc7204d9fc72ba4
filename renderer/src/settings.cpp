#include "hm/renderer/settings.h"

#include <cstring>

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
    }
    return "?";
}

bool parse_debug_mode(const char* name, DebugMode& out) {
    for (uint32_t i = 0; i <= uint32_t(DebugMode::ContactShadows); ++i)
        if (std::strcmp(name, to_string(DebugMode(i))) == 0) {
            out = DebugMode(i);
            return true;
        }
    return false;
}

bool debug_mode_skips_lighting(DebugMode m) {
    switch (m) {
        case DebugMode::None: case DebugMode::DiffuseOnly: case DebugMode::SpecularOnly: case DebugMode::ContactShadows: return false;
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

void apply_quality(RenderSettings& s, Quality q) {
    // Every knob the passes have. The values come from the accuracy-versus-time sweep
    // (bench/sweep_main.cpp, bench/results/sweep-*): each preset takes the knob values that sit on
    // or near the Pareto front at its budget. PCF radius is the cheapest accuracy there is (the
    // largest error drop per ms of any knob), so even "low" filters; cascades buy little in the
    // small demo scene but keep large scenes sharp, so they only drop to 2. "reference" is every
    // knob at the highest value the sweep tries (its supersampled reference renders with these).
    ShadowSettings& sh = s.shadow;
    AoSettings& ao = s.ao;
    ContactShadowSettings& cs = s.contact;
    IblSettings& ibl = s.ibl;
    switch (q) {
        case Quality::Low:
            sh.resolution = 512; sh.cascades = 2; sh.pcf_radius = 1;
            ao.directions = 2; ao.steps = 3;
            cs.steps = 8;
            ibl.prefilter_samples = 64; ibl.prefilter_size = 64; ibl.lut_size = 32; ibl.lut_samples = 128;
            break;
        case Quality::Medium:
            sh.resolution = 1024; sh.cascades = 3; sh.pcf_radius = 2;
            ao.directions = 2; ao.steps = 6;
            cs.steps = 16;
            ibl.prefilter_samples = 128; ibl.prefilter_size = 128; ibl.lut_size = 64; ibl.lut_samples = 256;
            break;
        case Quality::High:
            sh.resolution = 2048; sh.cascades = 4; sh.pcf_radius = 2;
            ao.directions = 4; ao.steps = 6;
            cs.steps = 16;
            ibl.prefilter_samples = 256; ibl.prefilter_size = 128; ibl.lut_size = 64; ibl.lut_samples = 512;
            break;
        case Quality::Reference:
            sh.resolution = 4096; sh.cascades = 4; sh.pcf_radius = 3;
            ao.directions = 8; ao.steps = 12;
            cs.steps = 64;
            ibl.prefilter_samples = 1024; ibl.prefilter_size = 256; ibl.lut_size = 128; ibl.lut_samples = 1024;
            break;
    }
}

}  // namespace hm::renderer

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
    switch (q) {
        case Quality::Low: s.shadow.resolution = 512; s.shadow.cascades = 2; s.shadow.pcf_radius = 0; break;
        case Quality::Medium: s.shadow.resolution = 1024; s.shadow.cascades = 3; s.shadow.pcf_radius = 1; break;
        case Quality::High: s.shadow.resolution = 2048; s.shadow.cascades = 4; s.shadow.pcf_radius = 1; break;
        case Quality::Reference: s.shadow.resolution = 4096; s.shadow.cascades = 4; s.shadow.pcf_radius = 3; break;
    }
}

}  // namespace hm::renderer

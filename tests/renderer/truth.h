// Truths shared by the image-correctness tests (correctness_test.cpp, path_trace_test.cpp):
// rays through pixel centres, analytic shapes, and the glTF 2.0 BRDF (Appendix B) in double
// precision, plus small scene-building helpers. Nothing here calls the renderer.
#pragma once

#include <cmath>
#include <string>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "hm/renderer/camera.h"
#include "hm/renderer/settings.h"
#include "hm/scene/builtin_scenes.h"
#include "hm/scene/scene.h"

namespace hm::test::truth {

inline constexpr double kPi = 3.14159265358979323846;

inline scene::Camera camera_at(glm::vec3 eye, glm::vec3 target, float yfov = 0.6f) {
    scene::Camera c;
    c.name = "test";
    c.yfov = yfov;
    c.znear = 0.05f;
    const glm::vec3 up = std::abs(glm::normalize(target - eye).y) > 0.99f ? glm::vec3(0, 0, -1) : glm::vec3(0, 1, 0);
    c.world = glm::inverse(glm::lookAt(eye, target, up));
    return c;
}

// ---- Truth: rays through pixel centres and the glTF BRDF in double precision ----

struct Ray {
    glm::dvec3 o, d;
};

// Vulkan framebuffer convention (row 0 at NDC y = -1); the GL backend renders the same rows.
inline Ray pixel_ray(const renderer::CameraView& cam, uint32_t x, uint32_t y, uint32_t w, uint32_t h) {
    const glm::dmat4 inv = glm::inverse(glm::dmat4(cam.projection) * glm::dmat4(cam.view));
    const double nx = 2.0 * (x + 0.5) / w - 1.0, ny = 2.0 * (y + 0.5) / h - 1.0;
    const glm::dvec4 a = inv * glm::dvec4(nx, ny, 1.0, 1.0), b = inv * glm::dvec4(nx, ny, 0.5, 1.0);
    const glm::dvec3 pa = glm::dvec3(a) / a.w, pb = glm::dvec3(b) / b.w;
    return {pa, glm::normalize(pb - pa)};
}

// Distance along the ray to a sphere, or -1.
inline double hit_sphere(const Ray& r, glm::dvec3 c, double radius) {
    const glm::dvec3 oc = r.o - c;
    const double b = glm::dot(oc, r.d), q = glm::dot(oc, oc) - radius * radius;
    const double disc = b * b - q;
    if (disc < 0.0) return -1.0;
    const double t = -b - std::sqrt(disc);
    return t > 0.0 ? t : -1.0;
}

inline double schlick(double f0, double VdotH) { return f0 + (1.0 - f0) * std::pow(1.0 - VdotH, 5.0); }

// glTF 2.0 Appendix B: material = mix(dielectric_brdf, metal_brdf, metallic), with
// dielectric_brdf = mix(diffuse, specular, F(0.04)) and metal_brdf = specular * F(baseColor);
// GGX with alpha = roughness^2, height-correlated Smith. Returns outgoing radiance for a
// directional light of illuminance `lux` (times NdotL).
inline glm::dvec3 gltf_radiance(glm::dvec3 base, double metallic, double roughness, glm::dvec3 N, glm::dvec3 V, glm::dvec3 L, double lux) {
    const double NdotL = glm::dot(N, L), NdotV = glm::dot(N, V);
    if (NdotL <= 0.0 || NdotV <= 0.0) return glm::dvec3(0.0);
    const glm::dvec3 H = glm::normalize(L + V);
    const double NdotH = glm::dot(N, H), VdotH = glm::dot(V, H);
    const double a = roughness * roughness, a2 = a * a;
    const double dd = NdotH * NdotH * (a2 - 1.0) + 1.0;
    const double D = a2 / (kPi * dd * dd);
    const double Vis = 0.5 / (NdotL * std::sqrt(NdotV * NdotV * (1.0 - a2) + a2) + NdotV * std::sqrt(NdotL * NdotL * (1.0 - a2) + a2));
    glm::dvec3 out;
    for (int c = 0; c < 3; ++c) {
        const double fd = schlick(0.04, VdotH);
        const double dielectric = (1.0 - fd) * base[c] / kPi + fd * D * Vis;
        const double metal = schlick(base[c], VdotH) * D * Vis;
        out[c] = ((1.0 - metallic) * dielectric + metallic * metal) * lux * NdotL;
    }
    return out;
}

// Only the direct light under test: no shadows, AO, contact shadows or ambient; a small LUT.
inline renderer::RenderSettings direct_light_only() {
    renderer::RenderSettings s;
    s.shadow.enabled = false;
    s.ao.enabled = false;
    s.contact.enabled = false;
    s.ambient = glm::vec3(0.0f);
    s.ibl.lut_size = 64;
    return s;
}

inline scene::Material material(glm::vec3 base, float metallic, float roughness) {
    scene::Material m;
    m.base_color_factor = glm::vec4(base, 1.0f);
    m.metallic = metallic;
    m.roughness = roughness;
    return m;
}

inline void add_instance(scene::Scene& s, scene::Primitive p, const scene::Material& m, const glm::mat4& world) {
    s.materials.push_back(m);
    p.material = int(s.materials.size() - 1);
    s.meshes.push_back({m.name, {std::move(p)}});
    s.instances.push_back({int(s.meshes.size() - 1), world});
}

inline scene::Environment uniform_environment(glm::vec3 radiance) {
    scene::Environment e = scene::make_synthetic_sky(1.0f);
    for (size_t i = 0; i < e.equirect.rgba32f.size(); i += 4)
        for (int c = 0; c < 3; ++c) e.equirect.rgba32f[i + c] = radiance[c];
    return e;
}

}  // namespace hm::test::truth

// Truths shared by the image-correctness tests (correctness_test.cpp, path_trace_test.cpp):
// rays through pixel centres, analytic shapes, and the glTF 2.0 BRDF (Appendix B) in double
// precision, plus small scene-building helpers. Nothing here calls the renderer.
#pragma once

#include <cmath>
#include <string>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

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

// The truths' own camera (issue 36): read from the glTF camera definition (scene::Camera: the
// camera-to-world transform, "the camera looks down its local -Z, +Y up", yfov and aspectRatio;
// glTF 2.0 section 3.10), never from renderer::CameraView or its projection matrix, so that a
// projection or field-of-view error in the renderer shows in every per-pixel truth. Image row 0
// is the top of the picture on every backend (docs/testing.md). No near plane: the scenes keep
// their geometry well past it.
struct Camera {
    glm::dvec3 eye{0.0}, right{1, 0, 0}, up{0, 1, 0}, forward{0, 0, -1};
    bool perspective = true;
    double tan_half_y = 0.0, aspect = 1.0;  // perspective
    double xmag = 1.0, ymag = 1.0;          // orthographic half extents
};

// `fov_scale` multiplies yfov (the permanent test that a 1 % error is seen uses it).
inline Camera camera_of(const scene::Camera& c, uint32_t w, uint32_t h, double fov_scale = 1.0) {
    const glm::dmat4 m(c.world);
    Camera t;
    t.eye = glm::dvec3(m[3]);
    t.right = glm::normalize(glm::dvec3(m[0]));
    t.up = glm::normalize(glm::dvec3(m[1]));
    t.forward = -glm::normalize(glm::dvec3(m[2]));
    t.perspective = c.perspective;
    t.tan_half_y = std::tan(double(c.yfov) * fov_scale * 0.5);
    // glTF: aspectRatio, when given, is the camera's; otherwise the viewport's.
    t.aspect = c.aspect > 0.0f ? double(c.aspect) : double(w) / double(h);
    t.xmag = c.xmag;
    t.ymag = c.ymag;
    return t;
}
// The scene's first camera (the one test::render_frame renders with).
inline Camera camera_of(const scene::Scene& s, uint32_t w, uint32_t h, double fov_scale = 1.0) {
    return camera_of(s.cameras.at(0), w, h, fov_scale);
}

// The ray through the point (px, py) of a w x h image, in pixels from its top-left corner.
inline Ray image_ray(const Camera& cam, double px, double py, uint32_t w, uint32_t h) {
    const double sx = 2.0 * px / w - 1.0, sy = 1.0 - 2.0 * py / h;  // -1 .. 1, +y up
    if (!cam.perspective) return {cam.eye + cam.right * (sx * cam.xmag) + cam.up * (sy * cam.ymag), cam.forward};
    const glm::dvec3 d = cam.forward + cam.right * (sx * cam.tan_half_y * cam.aspect) + cam.up * (sy * cam.tan_half_y);
    return {cam.eye, glm::normalize(d)};
}
// The ray through the centre of pixel (x, y).
inline Ray pixel_ray(const Camera& cam, uint32_t x, uint32_t y, uint32_t w, uint32_t h) { return image_ray(cam, x + 0.5, y + 0.5, w, h); }
// Where a world point lands in a w x h image, in pixels from the top-left corner (image_ray's
// inverse; perspective cameras).
inline glm::dvec2 image_point(const Camera& cam, glm::dvec3 p, uint32_t w, uint32_t h) {
    const glm::dvec3 v = p - cam.eye;
    const double z = glm::dot(v, cam.forward);
    const double sx = glm::dot(v, cam.right) / (z * cam.tan_half_y * cam.aspect), sy = glm::dot(v, cam.up) / (z * cam.tan_half_y);
    return {(sx + 1.0) * 0.5 * w, (1.0 - sy) * 0.5 * h};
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

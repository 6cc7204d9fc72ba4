// Issue 7, part 2: hard-case scenes through the whole renderer (renderer::Renderer) on every
// backend. Each asserts: no NaN / Inf in the HDR buffer, no pixel above its physical bound, and
// HDR parity with the other backend (test::render_parity, 0 differing pixels).
//
// The bound (docs/numerics.md): the scenes are emissive-free, ambient 0, background black, lit by
// directional lights of illuminance E (colour <= 1). Per light the forward pass adds
//   E * NdotL * (rho / pi + D * V * F)  with F <= 1, rho <= 1,
// and with NdotV >= HM_MIN_NDOTV, V * NdotL <= 0.5 / sv, sv = sqrt(NdotV^2 (1 - a^2) + a^2)
// >= max(a, NdotV sqrt(1 - a^2)). If every view ray is within 2 theta_h of the light, then
// with delta = angle(N, H): NdotV >= cos(delta + theta_h), and
//   radiance <= E * (1/pi + sup_delta D(cos delta) * 0.5 / max(a, cos(delta + theta_h) sqrt(1 - a^2)))
// (theta_h = pi/2 gives the general 1/pi + 1/(2 pi a^3)), capped at 65504 by hm_sanitize.
// Issue 36: that scene-wide bound is the clamp itself at 1e5 lux and has no lower side, so each
// scene also meets a coverage truth (its own triangles ray-cast from the camera's numbers):
// every pixel the truth sees covered must be drawn (base-colour view), every pixel it sees empty
// black, and every covered pixel within the bound of the one material it shows, with F and the
// multiple-scattering factor bounded per material (pixel_bound).
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "harness.h"
#include "render_scene.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/geometry.h"

using namespace hm;
using test::Image;

namespace {

constexpr uint32_t kW = 96, kH = 96;
constexpr double kPi = 3.14159265358979323846;

struct Hard {
    scene::Scene scene;
    renderer::CameraView camera;  // what the renderer is given
    // The same camera's numbers, for the coverage truth's own rays (never renderer::CameraView).
    glm::dvec3 eye{0.0}, target{0.0, 0.0, -1.0};
    double znear = 0.05;
    renderer::RenderSettings settings;
    // OPEN defects of one device that the coverage check names (docs/testing.md): instances the
    // device leaves undrawn, e.g. SwiftShader's grazing plane.
    std::vector<int> undrawn_on_swiftshader;
};

renderer::RenderSettings settings() {
    renderer::RenderSettings s;
    s.shadow.resolution = 256;
    s.shadow.cascades = 2;
    s.ambient = glm::vec3(0.0f);
    s.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    return s;
}

int add_material(scene::Scene& s, glm::vec3 base, float metallic, float roughness, bool double_sided = false, int normal_image = -1) {
    scene::Material m;
    m.name = "m" + std::to_string(s.materials.size());
    m.base_color_factor = glm::vec4(base, 1.0f);
    m.metallic = metallic;
    m.roughness = roughness;
    m.double_sided = double_sided;
    m.normal.image = normal_image;
    s.materials.push_back(m);
    return int(s.materials.size() - 1);
}

int add_mesh(scene::Scene& s, scene::Primitive p, int material) {
    p.material = material;
    scene::compute_primitive_bounds(p);
    s.meshes.push_back({"mesh" + std::to_string(s.meshes.size()), {std::move(p)}});
    return int(s.meshes.size() - 1);
}

void add_instance(scene::Scene& s, int mesh, const glm::mat4& world) { s.instances.push_back({mesh, world}); }

void add_sun(scene::Scene& s, glm::vec3 dir, float lux, bool shadows = true) {
    s.directional_lights.push_back({glm::normalize(dir), glm::vec3(1.0f), lux, shadows});
}

// A 32x32 field of tilted bumps, asymmetric in u (so a wrong tangent frame shows).
int add_normal_map(scene::Scene& s) {
    scene::Image img;
    img.width = img.height = 32;
    img.channels = 3;
    img.color_space = scene::ColorSpace::Linear;
    img.source = "numerics bumps";
    img.rgba8.resize(32 * 32 * 4);
    for (uint32_t y = 0; y < 32; ++y)
        for (uint32_t x = 0; x < 32; ++x) {
            const float u = float(x) / 32.0f * 6.2831853f, v = float(y) / 32.0f * 6.2831853f;
            glm::vec3 n = glm::normalize(glm::vec3(0.9f * std::sin(2.0f * u) + 0.4f, 0.7f * std::cos(3.0f * v), 1.0f));
            for (int c = 0; c < 3; ++c) img.rgba8[(y * 32 + x) * 4 + c] = uint8_t(std::lround((n[c] * 0.5f + 0.5f) * 255.0f));
            img.rgba8[(y * 32 + x) * 4 + 3] = 255;
        }
    s.images.push_back(std::move(img));
    return int(s.images.size() - 1);
}

scene::Primitive quad(glm::vec3 normal_dir = glm::vec3(0, 0, 1)) {
    // Unit quad in the XY plane facing +Z, counter-clockwise.
    scene::Primitive p;
    const glm::vec2 c[4] = {{-0.5f, -0.5f}, {0.5f, -0.5f}, {0.5f, 0.5f}, {-0.5f, 0.5f}};
    for (int i = 0; i < 4; ++i) {
        scene::Vertex v;
        v.position = glm::vec3(c[i], 0.0f);
        v.normal = normal_dir;
        v.tangent = glm::vec4(1, 0, 0, 1);
        v.uv0 = glm::vec2(c[i].x + 0.5f, 0.5f - c[i].y);
        p.vertices.push_back(v);
    }
    p.indices = {0, 1, 2, 0, 2, 3};
    return p;
}

struct Rendered {
    Image hdr;
    float lit_max = 0.0f;
};

Image render_hdr(rhi::Device& d, const Hard& h) {
    test::Frame f = test::render_frame(d, h.scene, h.camera, h.settings, kW, kH);
    REQUIRE(!f.hdr.bytes.empty());
    return std::move(f.hdr);
}

constexpr float kYfov = 0.8f;

void set_camera(Hard& h, glm::vec3 eye, glm::vec3 target, float znear = 0.05f, float zfar = 0.0f) {
    h.camera = renderer::look_at(eye, target, kYfov, float(kW) / kH, znear, zfar);
    h.eye = eye;
    h.target = target;
    h.znear = znear;
}

// ---- Coverage truth: the scene's own triangles, ray-cast in double --------------------------
// Rays through points of the image from the camera's numbers (eye, target, yfov 0.8, +Y up
// unless looking along it; image row 0 at the top), not from renderer::CameraView.
struct TruthRay {
    glm::dvec3 o, d;
};
TruthRay truth_ray(const Hard& h, double px, double py) {
    const glm::dvec3 f = glm::normalize(h.target - h.eye);
    const glm::dvec3 up0 = std::fabs(f.y) > 0.999 ? glm::dvec3(0, 0, 1) : glm::dvec3(0, 1, 0);
    const glm::dvec3 r = glm::normalize(glm::cross(f, up0)), u = glm::cross(r, f);
    const double t = std::tan(double(kYfov) * 0.5), sx = (2.0 * px / kW - 1.0) * t * double(kW) / kH, sy = (1.0 - 2.0 * py / kH) * t;
    return {h.eye, glm::normalize(f + r * sx + u * sy)};
}

struct TruthTri {
    glm::dvec3 a, b, c;
    int instance;
    bool double_sided;
};

// One instance's triangles (a range of TruthScene::tris) and a sphere holding all their vertices.
struct TruthGroup {
    size_t begin, end;
    glm::dvec3 centre;
    double radius;
};
struct TruthScene {
    std::vector<TruthTri> tris;
    std::vector<TruthGroup> groups;
};

// Every triangle in world space; a front face is counter-clockwise seen from outside in the
// object's space, which a mirroring transform turns clockwise in world space (glTF 3.7.4).
TruthScene world_triangles(const scene::Scene& s) {
    TruthScene ts;
    std::vector<TruthTri>& out = ts.tris;
    for (size_t i = 0; i < s.instances.size(); ++i) {
        const size_t begin = out.size();
        const glm::dmat4 m(s.instances[i].world);
        const bool mirror = glm::determinant(glm::dmat3(m)) < 0.0;
        for (const auto& p : s.meshes[size_t(s.instances[i].mesh)].primitives) {
            const bool ds = p.material >= 0 && s.materials[size_t(p.material)].double_sided;
            for (size_t k = 0; k + 2 < p.indices.size(); k += 3) {
                glm::dvec3 v[3];
                for (int j = 0; j < 3; ++j) v[j] = glm::dvec3(m * glm::dvec4(glm::dvec3(p.vertices[p.indices[k + j]].position), 1.0));
                out.push_back({v[0], mirror ? v[2] : v[1], mirror ? v[1] : v[2], int(i), ds});
            }
        }
        if (out.size() == begin) continue;
        // The vertices' box centre and the farthest vertex from it, widened by a relative 1e-9 and
        // an absolute 1e-12: a ray that misses this sphere misses every triangle in it.
        glm::dvec3 lo(1e300), hi(-1e300);
        for (size_t k = begin; k < out.size(); ++k)
            for (const glm::dvec3& p : {out[k].a, out[k].b, out[k].c}) lo = glm::min(lo, p), hi = glm::max(hi, p);
        const glm::dvec3 c = 0.5 * (lo + hi);
        double r = 0.0;
        for (size_t k = begin; k < out.size(); ++k)
            for (const glm::dvec3& p : {out[k].a, out[k].b, out[k].c}) r = std::max(r, glm::length(p - c));
        ts.groups.push_back({begin, out.size(), c, r * (1.0 + 1e-9) + 1e-12});
    }
    return ts;
}

// The instance the ray sees first (back faces of single-sided surfaces are culled, hits nearer
// than the near plane are clipped), or -1.
// Groups are skipped only where no triangle of theirs can be hit nearer than `best` (the ray
// misses their sphere, or the sphere lies wholly before near_t or after best), so the answer is
// the one a walk over every triangle gives, ties included (the first triangle in order wins).
int first_hit(const TruthScene& ts, const TruthRay& r, double near_t, double* mu = nullptr) {
    double best = 1e300;
    int inst = -1;
    for (const TruthGroup& g : ts.groups) {
        const glm::dvec3 oc = g.centre - r.o;
        const double b = glm::dot(oc, r.d), miss2 = glm::dot(oc, oc) - b * b;  // |d| = 1
        if (miss2 > g.radius * g.radius || b + g.radius <= near_t || b - g.radius >= best) continue;
        for (size_t k = g.begin; k < g.end; ++k) {
            const TruthTri& t = ts.tris[k];
            const glm::dvec3 e1 = t.b - t.a, e2 = t.c - t.a, pv = glm::cross(r.d, e2);
            const double det = glm::dot(e1, pv);
            if (std::fabs(det) < 1e-300 || (!t.double_sided && det < 0.0)) continue;  // det < 0: back face (seen clockwise)
            const glm::dvec3 tv = r.o - t.a;
            const double u = glm::dot(tv, pv) / det;
            if (u < 0.0 || u > 1.0) continue;
            const glm::dvec3 qv = glm::cross(tv, e1);
            const double v = glm::dot(r.d, qv) / det, d = glm::dot(e2, qv) / det;
            if (v < 0.0 || u + v > 1.0 || d <= near_t || d >= best) continue;
            best = d;
            inst = t.instance;
            if (mu) *mu = std::fabs(glm::dot(glm::normalize(glm::cross(e1, e2)), r.d));  // |NdotV| of the face
        }
    }
    return inst;
}

// Per pixel: the instance seen by its centre and four points 0.45 px from it when all five see
// the same one (covered), -1 when all five miss (empty), -2 otherwise (an edge: not classified);
// and the smallest |NdotV| of the faces the five rays meet.
struct PixelTruth {
    int instance = -2;
    double mu = 1.0;
};
std::vector<PixelTruth> coverage(const Hard& h) {
    const TruthScene tris = world_triangles(h.scene);
    const double off[5][2] = {{0.5, 0.5}, {0.05, 0.05}, {0.95, 0.05}, {0.05, 0.95}, {0.95, 0.95}};
    std::vector<PixelTruth> out(kW * kH);
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            int hits = 0, first = -1;
            bool same = true;
            double mu_min = 1.0;
            for (const auto& o : off) {
                const TruthRay r = truth_ray(h, x + o[0], y + o[1]);
                // The near plane is at view depth znear: along this ray, znear / cos(angle to the axis).
                const double cosang = glm::dot(r.d, glm::normalize(h.target - h.eye));
                double mu = 1.0;
                const int inst = first_hit(tris, r, h.znear / cosang * 1.01, &mu);
                if (inst >= 0) {
                    if (hits == 0) first = inst;
                    same = same && inst == first;
                    mu_min = std::min(mu_min, mu);
                    ++hits;
                }
            }
            out[y * kW + x] = {hits == 5 && same ? first : (hits == 0 ? -1 : -2), mu_min};
        }
    return out;
}

// The coverage lower bound (issue 36): rendered with the base-colour debug view on the device
// under test (every material here has a non-zero base colour, the background is black), each
// pixel the truth sees covered must be non-black and each it sees empty must be black. A device's
// named open defect (Hard::undrawn_on_swiftshader) is checked as what it is: those instances'
// pixels black, every other pixel as above.
void check_coverage(const std::string& name, const Hard& h, const std::vector<PixelTruth>& truth) {
    Hard base = h;
    base.settings.debug_mode = renderer::DebugMode::BaseColor;
    auto d = test::make_device(test::backend_under_test());
    test::Frame f = test::render_frame(*d, base.scene, base.camera, base.settings, kW, kH);
    test::require_no_messages(*d, "numerics scene coverage " + name);
    REQUIRE(!f.hdr.bytes.empty());
    // SwiftShader directly, or under Dawn (the webgpu device here; on NVIDIA it is not).
    const bool swiftshader =
        test::backend_under_test().family == "swiftshader" || d->info().device_name.find("SwiftShader") != std::string::npos;
    uint32_t covered = 0, empty = 0, missing = 0, extra = 0, defect = 0, defect_drawn = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const int t = truth[y * kW + x].instance;
            if (t == -2) continue;
            const bool drawn = f.hdr.channel(x, y, 0) + f.hdr.channel(x, y, 1) + f.hdr.channel(x, y, 2) > 0.0f;
            const bool open = swiftshader && std::find(h.undrawn_on_swiftshader.begin(), h.undrawn_on_swiftshader.end(), t) !=
                                                 h.undrawn_on_swiftshader.end();
            if (open) {
                ++defect;
                if (drawn) ++defect_drawn;
            } else if (t >= 0) {
                ++covered;
                if (!drawn) ++missing;
            } else {
                ++empty;
                if (drawn) ++extra;
            }
        }
    std::printf("[numerics] coverage %-22s %u covered (%u not drawn), %u empty (%u drawn), %u of a named open defect (%u drawn)\n",
                name.c_str(), covered, missing, empty, extra, defect, defect_drawn);
    INFO(name << ": pixels the truth sees covered but not drawn: " << missing << ", empty but drawn: " << extra);
    CHECK(covered + defect > 0);
    CHECK(missing == 0);
    CHECK(extra == 0);
    // When the defect is gone this fails: drop the exception (docs/testing.md).
    INFO(name << ": the named open defect's pixels drawn: " << defect_drawn << " of " << defect);
    CHECK(defect_drawn == 0);
}

// Largest half-angle between a view direction (towards the camera) and the direction towards
// the light, over every pixel.
double max_half_angle(const renderer::CameraView& cam, glm::vec3 light_dir) {
    const glm::mat4 inv = glm::inverse(cam.view);
    const glm::dvec3 L = -glm::normalize(glm::dvec3(light_dir));
    const double t = std::tan(cam.yfov * 0.5);
    double worst = 0.0;
    for (uint32_t y = 0; y <= kH; ++y)
        for (uint32_t x = 0; x <= kW; ++x) {
            const glm::vec3 dir_view(float((2.0 * x / kW - 1.0) * t * cam.aspect), float((1.0 - 2.0 * y / kH) * t), -1.0f);
            const glm::dvec3 V = -glm::normalize(glm::dvec3(glm::vec3(inv * glm::vec4(dir_view, 0.0f))));
            worst = std::max(worst, std::acos(std::clamp(glm::dot(V, L), -1.0, 1.0)) * 0.5);
        }
    return std::min(worst + 0.02, kPi / 2);  // pixel corners, plus margin
}

// sup over N of D * V * NdotL (F <= 1) for alpha a, view-light half angle <= theta_h.
double specular_bound(double a, double theta_h) {
    double best = 0.0;
    const double a2 = a * a;
    for (int k = 0; k <= 40000; ++k) {
        const double delta = kPi / 2 * k / 40000.0, cd = std::cos(delta);
        const double d = cd * cd * (a2 - 1.0) + 1.0, D = a2 / (kPi * d * d);
        const double nv = delta + theta_h < kPi / 2 ? std::cos(delta + theta_h) : 0.0;
        best = std::max(best, D * 0.5 / std::max(a, nv * std::sqrt(1.0 - a2)));
    }
    return best;
}

// The bound above for this scene: smallest roughness of its materials, every light.
double radiance_bound(const Hard& h) {
    double min_rough = 1.0;
    for (const auto& m : h.scene.materials) min_rough = std::min<double>(min_rough, m.roughness);
    const double r = std::clamp(min_rough, 0.045, 1.0), a = r * r;  // hm_alpha
    double bound = 0.0;
    for (const auto& l : h.scene.directional_lights)
        bound += l.intensity * std::max({l.color.r, l.color.g, l.color.b}) *
                 (1.0 / kPi + specular_bound(a, max_half_angle(h.camera, l.direction)));
    // Constant ambient: A * (diffuse_color + 0.25 f0) * ao <= 1.25 A.
    bound += 1.25 * std::max({h.settings.ambient.r, h.settings.ambient.g, h.settings.ambient.b});
    return std::min(bound * 1.01, 65504.0);  // 1%: half-float rounding of the output, interpolated normals
}

// E(mu, alpha): the single-scattering directional albedo of the glTF specification's specular
// lobe with F = 1 (Appendix B: D_GGX, height-correlated V), integrated in double over the
// half-vector hemisphere (dω_l = 4 VdotH dω_h). The renderer's energy compensation divides by
// its LUT's value of it (shaders/common/brdf.glsl, hm_energy_compensation).
double ggx_albedo(double mu, double a) {
    const glm::dvec3 v(std::sqrt(std::max(0.0, 1.0 - mu * mu)), 0.0, mu);
    const double a2 = a * a;
    constexpr int kT = 600, kP = 96;
    double sum = 0.0;
    static const auto phis = [] {  // cos and sin of each phi, the same values for every theta
        std::array<std::pair<double, double>, kP> a{};
        for (int j = 0; j < kP; ++j) a[size_t(j)] = {std::cos(kPi * (j + 0.5) / kP), std::sin(kPi * (j + 0.5) / kP)};
        return a;
    }();
    for (int i = 0; i < kT; ++i) {
        const double t = (i + 0.5) / kT, th = 0.5 * kPi * t * t, dth = kPi * t / kT, st = std::sin(th), ct = std::cos(th);
        for (int j = 0; j < kP; ++j) {
            const glm::dvec3 hv(st * phis[size_t(j)].first, st * phis[size_t(j)].second, ct);
            const double vh = glm::dot(v, hv);
            const glm::dvec3 l = 2.0 * vh * hv - v;
            if (l.z <= 0.0 || vh <= 0.0) continue;
            const double dd = hv.z * hv.z * (a2 - 1.0) + 1.0, D = a2 / (kPi * dd * dd);
            const double V = 0.5 / (l.z * std::sqrt(mu * mu * (1.0 - a2) + a2) + mu * std::sqrt(l.z * l.z * (1.0 - a2) + a2));
            sum += 2.0 * D * V * l.z * 4.0 * vh * st * dth * (kPi / kP);
        }
    }
    return sum;
}

// The smallest E over [mu, 1] (E need not be monotone), on a grid of 1/32 from below mu.
double ggx_albedo_min(double mu, double a) {
    static std::map<std::pair<double, int>, double> cache;
    double best = 1e300;
    for (int k = int(std::floor(mu * 32.0)); k <= 32; ++k) {
        const auto key = std::make_pair(a, k);
        auto it = cache.find(key);
        if (it == cache.end()) it = cache.emplace(key, ggx_albedo(std::max(k / 32.0, 1e-4), a)).first;
        best = std::min(best, it->second);
    }
    return best;
}

// The bound of the header for one pixel that shows one material with |NdotV| >= mu (issue 36:
// per surface, so that at 1e5 lux it lies below the half-float clamp where the surface allows).
// F <= F0 + (1 - F0)(1 - VdotH)^5 with VdotH = cos(half the view-light angle) >= cos(theta_h)
// (F0 = mix(0.04, base, metallic)); the multiple-scattering factor 1 + F0 (1 / E - 1) with E
// the LUT's albedo, at least the integral above at mu - 0.05 (interpolated against face
// normals) less 0.06 (the LUT test's bound of 0.03 on each of its terms, ibl_test.cpp).
double pixel_bound(const Hard& h, const scene::Material& m, double mu) {
    const double r = std::clamp<double>(m.roughness, 0.045, 1.0), a = r * r;
    const double base = std::max({m.base_color_factor.r, m.base_color_factor.g, m.base_color_factor.b});
    const double f0 = 0.04 + (base - 0.04) * m.metallic;
    const double E = std::max(ggx_albedo_min(std::max(mu - 0.05, 1e-4), a) - 0.06, 1e-3);
    const double K = h.settings.multiscatter ? 1.0 + f0 * (1.0 / E - 1.0) : 1.0;
    double bound = 0.0;
    for (const auto& l : h.scene.directional_lights) {
        const double th = max_half_angle(h.camera, l.direction);
        const double F = f0 + (1.0 - f0) * std::pow(1.0 - std::cos(th), 5.0);
        bound +=
            l.intensity * std::max({l.color.r, l.color.g, l.color.b}) * ((1.0 - m.metallic) * base / kPi + specular_bound(a, th) * F * K);
    }
    bound += 1.25 * std::max({h.settings.ambient.r, h.settings.ambient.g, h.settings.ambient.b});
    return std::min(bound * 1.01, 65504.0);
}

struct Stats {
    float max_value = 0.0f;
    uint32_t lit = 0;  // pixels with any channel > 0
    double mean_lit = 0.0;
};

Stats stats(const Image& img) {
    Stats s;
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x) {
            float m = 0.0f;
            for (uint32_t c = 0; c < 3; ++c) m = std::max(m, img.channel(x, y, c));
            s.max_value = std::max(s.max_value, m);
            if (m > 0.0f) {
                ++s.lit;
                s.mean_lit += m;
            }
        }
    if (s.lit) s.mean_lit /= s.lit;
    return s;
}

// Renders on both backends (HDR parity, 0 differing pixels), checks finiteness and the bound.
// `rule`: how closely an independent implementation (SwiftShader) must agree (harness.h).
// `below_clamp`: where given, the number of covered pixels whose bound lies below the half-float
// clamp (where the bound can fail).
Image check_scene(const std::string& name, Hard h, const test::ImageRule& rule = {}, uint32_t* below_clamp_out = nullptr) {
    scene::compute_bounds(h.scene);
    h.scene.name = name;
    // No stored reference: the radiances (up to 1e5 lux) are the result, checked against their
    // bound below; an 8-bit picture of them would saturate.
    const Image hdr = test::render_parity(
        "numerics-" + name, [&](rhi::Device& d) { return render_hdr(d, h); }, 0.0f, rule, test::StoredReference::None);
    CHECK(test::all_finite(hdr));
    const double bound = radiance_bound(h);
    const Stats s = stats(hdr);
    std::printf("[numerics] scene %-22s max radiance %.6g, bound %.6g, %u lit pixels, mean %.4g\n", name.c_str(), s.max_value, bound, s.lit,
                s.mean_lit);
    INFO(name << ": max radiance " << s.max_value << " bound " << bound);
    CHECK(s.max_value <= bound);
    // Per pixel (issue 36): the bound of the one material the pixel shows, 0 where the truth
    // sees nothing (black background, no environment), the scene's bound at edges.
    const std::vector<PixelTruth> truth = coverage(h);
    std::map<std::pair<int, int>, double> bounds;  // (material, mu bucket) -> bound
    uint32_t over = 0, below_clamp = 0, covered = 0;
    double worst = 0.0;
    std::string first_over;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const PixelTruth& t = truth[y * kW + x];
            double b = bound;
            if (t.instance == -1) b = 0.0;
            if (t.instance >= 0) {
                const int mat = h.scene.meshes[size_t(h.scene.instances[size_t(t.instance)].mesh)].primitives[0].material;
                const int bucket = int(std::floor(t.mu * 64.0));
                auto it = bounds.find({mat, bucket});
                if (it == bounds.end())
                    it = bounds.emplace(std::make_pair(mat, bucket), pixel_bound(h, h.scene.materials[size_t(mat)], bucket / 64.0)).first;
                b = it->second;
                ++covered;
                if (b < 65504.0) ++below_clamp;
            }
            float v = 0.0f;
            for (uint32_t c = 0; c < 3; ++c) v = std::max(v, hdr.channel(x, y, c));
            if (b > 0.0) worst = std::max(worst, double(v) / b);
            if (!(double(v) <= b)) {
                if (over++ == 0)
                    first_over =
                        "pixel (" + std::to_string(x) + ", " + std::to_string(y) + "): " + std::to_string(v) + " > " + std::to_string(b);
            }
        }
    std::printf(
        "[numerics] scene %-22s per-pixel bound: %u pixels over (first: %s), largest radiance / bound %.4g, %u of %u covered pixels "
        "bounded below the half-float clamp\n",
        name.c_str(), over, first_over.c_str(), worst, below_clamp, covered);
    INFO(name << ": per-pixel bound: " << over << " pixels over, first " << first_over);
    CHECK(over == 0);
    if (below_clamp_out) *below_clamp_out = below_clamp;
    check_coverage(name, h, truth);
    return hdr;
}

// Compares the image with its left-right mirror: pixels lit in both must agree within `rel`;
// pixels lit in one only (silhouette rasterisation is not mirror-exact) may number at most `edge`.
void check_mirror_symmetric(const Image& img, double rel, uint32_t edge) {
    uint32_t coverage = 0, shading = 0, both = 0;
    double worst = 0.0;
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width / 2; ++x) {
            const uint32_t xm = img.width - 1 - x;
            const bool a = img.channel(x, y, 0) + img.channel(x, y, 1) + img.channel(x, y, 2) > 0.0f;
            const bool b = img.channel(xm, y, 0) + img.channel(xm, y, 1) + img.channel(xm, y, 2) > 0.0f;
            if (a != b) {
                ++coverage;
                continue;
            }
            if (!a) continue;
            ++both;
            for (uint32_t c = 0; c < 3; ++c) {
                const double va = img.channel(x, y, c), vb = img.channel(xm, y, c);
                const double e = std::fabs(va - vb) / std::max({std::fabs(va), std::fabs(vb), 1e-3});
                worst = std::max(worst, e);
                if (e > rel) {
                    if (shading < 5) std::printf("[numerics]   mismatch at (%u, %u) / (%u, %u): %g vs %g\n", x, y, xm, y, va, vb);
                    ++shading;
                    break;
                }
            }
        }
    std::printf(
        "[numerics] mirror symmetry: %u pixel pairs lit in both, %u coverage mismatches (<= %u), %u shading mismatches, worst rel %.3g\n",
        both, coverage, edge, shading, worst);
    CHECK(both > 200);
    CHECK(coverage <= edge);
    // A few silhouette-adjacent pairs see a different triangle; the interior must agree.
    CHECK(shading <= edge);
}

scene::Scene spheres_on_plane(bool with_light, float lux, glm::vec3 sun = glm::vec3(-0.3f, -1.0f, -0.6f)) {
    scene::Scene s;
    const int plane_mat = add_material(s, glm::vec3(0.8f), 0.0f, 0.7f);
    const int plane = add_mesh(s, scene::make_plane(glm::vec2(12.0f)), plane_mat);
    add_instance(s, plane, glm::mat4(1.0f));
    const float roughness[3] = {0.0f, 0.3f, 1.0f};
    for (int i = 0; i < 3; ++i) {
        const int mat = add_material(s, glm::vec3(0.95f, 0.64f, 0.54f), i == 1 ? 0.0f : 1.0f, roughness[i]);
        const int mesh = add_mesh(s, scene::make_uv_sphere(0.8f, 32, 16), mat);
        add_instance(s, mesh, glm::translate(glm::mat4(1.0f), glm::vec3(-2.0f + 2.0f * i, 0.8f, 0.0f)));
    }
    if (with_light) add_sun(s, sun, lux);
    return s;
}

}  // namespace

TEST_CASE("numerics scene: mirror-smooth spheres under a sun", "[numerics]") {
    // Roughness 0 (clamped to HM_MIN_ROUGHNESS) metal and dielectric spheres, sun behind the
    // camera: the highlight must exist (not lost to a zero-width lobe), be finite and bounded.
    Hard h;
    const int metal = add_material(h.scene, glm::vec3(1.0f), 1.0f, 0.0f);
    const int glass = add_material(h.scene, glm::vec3(0.8f), 0.0f, 0.0f);
    const int tiny = add_material(h.scene, glm::vec3(1.0f), 1.0f, 1e-4f);
    const auto sphere = scene::make_uv_sphere(1.0f, 48, 24);
    add_instance(h.scene, add_mesh(h.scene, sphere, metal), glm::translate(glm::mat4(1.0f), glm::vec3(-1.1f, 0.0f, 0.0f)));
    add_instance(h.scene, add_mesh(h.scene, sphere, glass), glm::translate(glm::mat4(1.0f), glm::vec3(1.1f, 0.0f, 0.0f)));
    add_instance(h.scene, add_mesh(h.scene, sphere, tiny), glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 1.6f, -1.0f)));
    add_sun(h.scene, glm::vec3(0.15f, -0.25f, -1.0f), 1.0f);
    set_camera(h, glm::vec3(0.0f, 0.5f, 5.5f), glm::vec3(0.0f, 0.3f, 0.0f));
    h.settings = settings();
    const Image hdr = check_scene("mirror-spheres", h);
    // A white diffuser under 1 lux reaches 1/pi; the clamped mirror lobe must be far brighter.
    CHECK(stats(hdr).max_value > 1.0f);
}

TEST_CASE("numerics scene: camera grazing a normal-mapped plane, backlit", "[numerics]") {
    // Eye 1e-3 above a large plane, looking along it into a grazing sun: NdotV ~ 0 everywhere
    // and the normal map turns many shading normals away from the eye while NdotL > 0.
    Hard h;
    const int nm = add_normal_map(h.scene);
    const int mat = add_material(h.scene, glm::vec3(0.9f), 0.0f, 0.7f, false, nm);
    add_instance(h.scene, add_mesh(h.scene, scene::make_plane(glm::vec2(400.0f), 1, 200.0f), mat), glm::mat4(1.0f));
    add_sun(h.scene, glm::vec3(0.0f, -0.08f, -1.0f), 2.0f);
    set_camera(h, glm::vec3(0.0f, 1e-3f, 0.0f), glm::vec3(0.0f, 1e-3f, 100.0f), 1e-4f);
    h.settings = settings();
    h.undrawn_on_swiftshader = {0};  // OPEN, below
    // What differs is lavapipe's lit horizon row, which SwiftShader does not draw (the plane is
    // undrawn there: OPEN, below). Since the contact shadows' receiver-slope bias (issue 35) stopped
    // the plane shadowing itself at grazing incidence, all 96 pixels of that row are lit on
    // lavapipe (72 before), so the rule is that one row of the 96x96 image and nothing more.
    check_scene("grazing-plane", h,
                {.max_fraction = 0.0105, .why = "one row: the lit horizon row lavapipe draws and SwiftShader does not (OPEN, below)"});
    // The same plane lit from behind the camera.
    h.scene.directional_lights[0].direction = glm::normalize(glm::vec3(0.1f, -0.05f, 1.0f));
    // OPEN (docs/testing.md): SwiftShader leaves this plane undrawn where lavapipe and llvmpipe
    // shade it: black in every debug mode, base colour included, and with the forward depth test
    // relaxed from EQUAL, so its two 400-unit triangles, clipped by a near plane 1e-4 away at
    // grazing incidence, are not rasterized at all. The cause inside SwiftShader is not found.
    // The rule records the measured extent (49 % of the pixels: the whole plane) so that
    // anything worse fails; the backlit view above hides it (the plane is dark on both).
    check_scene("grazing-plane-frontlit", h, {.max_fraction = 0.5, .why = "OPEN: SwiftShader does not draw this plane (docs/testing.md)"});
}

TEST_CASE("numerics scene: back faces of double-sided surfaces", "[numerics]") {
    // Two double-sided quads mirrored about x = 0: the left shows its front face, the right
    // (turned 180 degrees) its back face. The back face's normal is flipped towards the eye, so
    // both must be lit the same: the image is left-right symmetric.
    Hard h;
    const int mat = add_material(h.scene, glm::vec3(0.7f), 0.0f, 0.5f, true);
    const int q = add_mesh(h.scene, quad(), mat);
    add_instance(h.scene, q, glm::translate(glm::mat4(1.0f), glm::vec3(-0.9f, 0.0f, 0.0f)) * glm::scale(glm::mat4(1.0f), glm::vec3(1.4f)));
    add_instance(h.scene, q,
                 glm::translate(glm::mat4(1.0f), glm::vec3(0.9f, 0.0f, 0.0f)) *
                     glm::rotate(glm::mat4(1.0f), 3.14159265f, glm::vec3(0, 1, 0)) * glm::scale(glm::mat4(1.0f), glm::vec3(1.4f)));
    add_sun(h.scene, glm::vec3(0.0f, -0.4f, -1.0f), 1.0f, false);
    set_camera(h, glm::vec3(0.0f, 0.0f, 3.0f), glm::vec3(0.0f));
    h.settings = settings();
    const Image hdr = check_scene("double-sided-back", h,
                                  {.max_fraction = 0.01, .why = "lit quads: per-pixel arithmetic lands a few pixels just past 5/255"});
    check_mirror_symmetric(hdr, 2e-3, 16);
}

TEST_CASE("numerics scene: degenerate and zero tangents with a normal map", "[numerics]") {
    // Quads whose tangents are zero, parallel to the normal, of handedness 0 or denormal: the
    // degenerate-tangent guard must fall back to the surface normal, so they render bit-identical
    // to the same quads without a normal map. A fifth quad with a valid tangent must differ.
    const glm::vec4 tangents[5] = {{0, 0, 0, 0}, {0, 0, 1, 1}, {1, 0, 0, 0}, {1e-30f, 0, 0, 1}, {1, 0, 0, 1}};
    auto build = [&](bool with_map) {
        Hard h;
        const int nm = add_normal_map(h.scene);
        const int mat = add_material(h.scene, glm::vec3(0.8f), 0.0f, 0.4f, false, with_map ? nm : -1);
        for (int i = 0; i < 5; ++i) {
            auto p = quad();
            for (auto& v : p.vertices) v.tangent = tangents[i];
            const float x = -1.6f + 0.8f * i;
            add_instance(h.scene, add_mesh(h.scene, p, mat),
                         glm::translate(glm::mat4(1.0f), glm::vec3(x, 0.0f, 0.0f)) * glm::scale(glm::mat4(1.0f), glm::vec3(0.75f)));
        }
        add_sun(h.scene, glm::vec3(0.3f, -0.5f, -1.0f), 1.0f);
        set_camera(h, glm::vec3(0.0f, 0.0f, 3.2f), glm::vec3(0.0f));
        h.settings = settings();
        return h;
    };
    const Image mapped = check_scene("degenerate-tangents", build(true));
    const Image plain = check_scene("degenerate-tangents-nomap", build(false));
    // Column ranges of the five quads (screen x of their centres -1.6 .. 1.6 at distance 3.2).
    uint32_t differ[5] = {};
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const float ndc = (x + 0.5f) / kW * 2.0f - 1.0f;
            const float wx = ndc * std::tan(0.4f) * 3.2f;
            const int q = int(std::floor((wx + 2.0f) / 0.8f));
            if (q < 0 || q > 4) continue;
            for (uint32_t c = 0; c < 4; ++c)
                if (mapped.channel(x, y, c) != plain.channel(x, y, c)) {
                    ++differ[q];
                    break;
                }
        }
    std::printf("[numerics] pixels changed by the normal map per quad: %u %u %u %u %u\n", differ[0], differ[1], differ[2], differ[3],
                differ[4]);
    for (int q = 0; q < 4; ++q) {
        INFO("quad " << q << " (degenerate tangent) differs from the unmapped render");
        CHECK(differ[q] == 0);
    }
    CHECK(differ[4] > 100);
}

TEST_CASE("numerics scene: zero-area and sliver triangles, zero normals", "[numerics]") {
    // A fan of 720 slivers (one degree wide at the rim, 1e-4 at the hub), triangles with all
    // three corners equal or collinear, and vertices with zero normals.
    Hard h;
    const int mat = add_material(h.scene, glm::vec3(0.8f), 0.0f, 0.5f);
    scene::Primitive p;
    auto vert = [&](glm::vec3 pos, glm::vec3 n) {
        scene::Vertex v;
        v.position = pos;
        v.normal = n;
        v.tangent = glm::vec4(1, 0, 0, 1);
        p.vertices.push_back(v);
        return uint32_t(p.vertices.size() - 1);
    };
    const uint32_t hub = vert(glm::vec3(0.0f), glm::vec3(0, 0, 1));
    const int n = 720;
    for (int i = 0; i < n; ++i) {
        const float a0 = 6.2831853f * i / n, a1 = 6.2831853f * (i + 1) / n;
        const glm::vec3 nrm = i % 7 == 0 ? glm::vec3(0.0f) : glm::vec3(0, 0, 1);  // some zero normals
        const uint32_t b = vert(glm::vec3(std::cos(a0), std::sin(a0), 0.0f) * 1.2f, nrm);
        const uint32_t c = vert(glm::vec3(std::cos(a1), std::sin(a1), 0.0f) * 1.2f, nrm);
        p.indices.insert(p.indices.end(), {hub, b, c});
        p.indices.insert(p.indices.end(), {b, b, b});      // zero area: one point
        p.indices.insert(p.indices.end(), {hub, b, hub});  // zero area: collinear
    }
    // Long slivers across the disc: 1e-4 wide, 2.4 long.
    for (int i = 0; i < 8; ++i) {
        const float y = -1.0f + 0.25f * i;
        const uint32_t a = vert(glm::vec3(-1.2f, y, 0.01f), glm::vec3(0, 0, 1)), b = vert(glm::vec3(1.2f, y, 0.01f), glm::vec3(0, 0, 1)),
                       c = vert(glm::vec3(1.2f, y + 1e-4f, 0.01f), glm::vec3(0, 0, 1));
        p.indices.insert(p.indices.end(), {a, b, c});
    }
    add_instance(h.scene, add_mesh(h.scene, p, mat), glm::rotate(glm::mat4(1.0f), -0.6f, glm::vec3(1, 0, 0)));
    add_sun(h.scene, glm::vec3(0.2f, -0.6f, -1.0f), 1.0f);
    set_camera(h, glm::vec3(0.0f, 0.0f, 3.5f), glm::vec3(0.0f));
    h.settings = settings();
    const Image hdr = check_scene("slivers", h);
    CHECK(stats(hdr).lit > 1000);
}

TEST_CASE("numerics scene: non-uniform and negative scale, mirrored twin", "[numerics]") {
    // An asymmetric, normal-mapped object with non-uniform scale at x = -1.6 and its mirror
    // image (scale x -1 of the whole transform) at x = +1.6. Camera and light are symmetric about
    // x = 0, so the image must be left-right symmetric: winding flips for the mirrored instance
    // (else its front faces are culled) and its normals and tangent frame stay right.
    Hard h;
    const int nm = add_normal_map(h.scene);
    const int mat = add_material(h.scene, glm::vec3(0.8f, 0.5f, 0.3f), 0.0f, 0.45f, false, nm);
    // Sample the normal map without mips: the level choice uses coarse (per 2x2 quad)
    // derivatives, which are not mirror-symmetric (a quad's left column mirrors to a right one).
    h.scene.samplers.push_back({.mip_filter = scene::MipFilter::None});
    h.scene.materials[mat].normal.sampler = int(h.scene.samplers.size() - 1);
    const int torus = add_mesh(h.scene, scene::make_torus(0.6f, 0.25f, 32, 16), mat);
    const int box = add_mesh(h.scene, scene::make_box(glm::vec3(0.3f, 0.5f, 0.2f)), mat);
    const glm::mat4 twin_torus = glm::translate(glm::mat4(1.0f), glm::vec3(-1.6f, 0.2f, 0.0f)) *
                                 glm::rotate(glm::mat4(1.0f), 0.7f, glm::vec3(1, 0.3f, 0.2f)) *
                                 glm::scale(glm::mat4(1.0f), glm::vec3(1.3f, 0.7f, 1.0f));
    const glm::mat4 twin_box = glm::translate(glm::mat4(1.0f), glm::vec3(-0.8f, -0.6f, 0.5f)) *
                               glm::rotate(glm::mat4(1.0f), 0.5f, glm::vec3(0.2f, 1, 0)) *
                               glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, 0.6f, 2.0f));
    const glm::mat4 mirror = glm::scale(glm::mat4(1.0f), glm::vec3(-1.0f, 1.0f, 1.0f));
    add_instance(h.scene, torus, twin_torus);
    add_instance(h.scene, torus, mirror * twin_torus);
    add_instance(h.scene, box, twin_box);
    add_instance(h.scene, box, mirror * twin_box);
    add_sun(h.scene, glm::vec3(0.0f, -0.7f, -1.0f), 1.0f, false);
    set_camera(h, glm::vec3(0.0f, 0.4f, 5.0f), glm::vec3(0.0f, 0.0f, 0.0f));
    h.settings = settings();
    const Image hdr = check_scene("mirrored-twin", h);
    check_mirror_symmetric(hdr, 2e-3, 16);
}

TEST_CASE("numerics scene: objects at 1e-3 and at 1e5 units from the origin", "[numerics]") {
    // The same lit sphere (seen from the same relative eye) near the origin, at 1e-3 scale, and
    // 1e5 units away: finite, bounded, and the same mean brightness within 5% (precision loss at
    // 1e5 -- float spacing 0.008 -- moves vertices, not shading).
    auto build = [](glm::vec3 center, float scale) {
        Hard h;
        const int mat = add_material(h.scene, glm::vec3(0.8f), 0.0f, 0.5f);
        add_instance(h.scene, add_mesh(h.scene, scene::make_uv_sphere(1.0f, 32, 16), mat),
                     glm::translate(glm::mat4(1.0f), center) * glm::scale(glm::mat4(1.0f), glm::vec3(scale)));
        // No shadows: the cascade fit quantises its radius to 1/16 unit (renderer.cpp), so at
        // 1e-3 scale one shadow texel is half the sphere and the terminator moves; that is a
        // shadow-resolution limit, not an arithmetic one (docs/numerics.md).
        add_sun(h.scene, glm::vec3(0.3f, -1.0f, -0.5f), 1.0f, false);
        set_camera(h, center + glm::vec3(0.0f, 0.5f, 4.0f) * scale, center, 0.05f * scale);
        h.settings = settings();
        return h;
    };
    const Stats origin = stats(check_scene("sphere-origin", build(glm::vec3(0.0f), 1.0f)));
    const Stats tiny = stats(check_scene("sphere-1e-3", build(glm::vec3(1e-3f, 0.0f, 0.0f), 1e-3f)));
    const Stats far = stats(check_scene("sphere-1e5", build(glm::vec3(1e5f, 0.0f, -1e5f), 1.0f)));
    CHECK(tiny.lit > 1000);
    CHECK(far.lit > 1000);
    CHECK(std::fabs(tiny.mean_lit - origin.mean_lit) <= 0.05 * origin.mean_lit);
    CHECK(std::fabs(far.mean_lit - origin.mean_lit) <= 0.05 * origin.mean_lit);
}

TEST_CASE("numerics scene: very near and very far geometry with reverse-Z", "[numerics]") {
    // Near plane 1e-3, infinite far: a red quad 2e-3 in front of the eye over the left half, a
    // green sphere of radius 1e5 at 1e6 behind it. Both must show and the near one must win.
    Hard h;
    const int red = add_material(h.scene, glm::vec3(1.0f, 0.0f, 0.0f), 0.0f, 0.6f);
    const int green = add_material(h.scene, glm::vec3(0.0f, 1.0f, 0.0f), 0.0f, 0.6f);
    add_instance(
        h.scene, add_mesh(h.scene, quad(), red),
        glm::translate(glm::mat4(1.0f), glm::vec3(-1.2e-3f, 0.0f, -2e-3f)) * glm::scale(glm::mat4(1.0f), glm::vec3(2.4e-3f, 4e-3f, 1.0f)));
    add_instance(h.scene, add_mesh(h.scene, scene::make_uv_sphere(1.0f, 32, 16), green),
                 glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, -1e6f)) * glm::scale(glm::mat4(1.0f), glm::vec3(1e5f)));
    add_sun(h.scene, glm::vec3(0.0f, -0.3f, -1.0f), 1.0f, false);
    set_camera(h, glm::vec3(0.0f), glm::vec3(0.0f, 0.0f, -1.0f), 1e-3f, 0.0f);
    h.settings = settings();
    const Image hdr = check_scene("near-far", h);
    uint32_t near_px = 0, far_px = 0, wrong = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            // Both are dielectric (f0 = 0.04, white specular): classify by the dominant channel.
            const float r = hdr.channel(x, y, 0), g = hdr.channel(x, y, 1);
            if (r > 2.0f * g) ++near_px;
            if (g > 2.0f * r) ++far_px;
            // Left of the centre column, inside the sphere's disc: the quad must cover the sphere.
            const float dx = x + 0.5f - kW / 2.0f, dy = y + 0.5f - kH / 2.0f;
            if (x < kW / 2 - 2 && dx * dx + dy * dy < 100.0f && g > r) ++wrong;
        }
    std::printf("[numerics] near-far: %u near pixels, %u far pixels, %u far pixels in front of the near quad\n", near_px, far_px, wrong);
    CHECK(near_px > 1000);
    CHECK(far_px > 50);
    CHECK(wrong == 0);
}

TEST_CASE("numerics scene: lights of 1e-4 and 1e5 lux", "[numerics]") {
    for (float lux : {1e-4f, 1e5f}) {
        Hard h;
        h.scene = spheres_on_plane(true, lux);
        set_camera(h, glm::vec3(0.0f, 2.5f, 6.5f), glm::vec3(0.0f, 0.5f, 0.0f));
        h.settings = settings();
        h.settings.exposure = 1.0f / lux;
        // At 1e5 lux a shadow-map texel that the two rasterizers cover differently is a large HDR
        // difference along every shadow edge.
        uint32_t bounded = 0;
        const Image hdr = check_scene(lux < 1.0f ? "sun-1e-4" : "sun-1e5", h,
                                      {.max_fraction = 0.025, .why = "1e5 lux: shadow-map edge rasterization"}, &bounded);
        CHECK(stats(hdr).lit > 1000);
        // The bound bites at 1e5 lux too (issue 36: the scene's bound is the clamp, 65504): the
        // rough plane and spheres are bounded per pixel below it.
        CHECK(bounded > 2000);
    }
}

TEST_CASE("numerics scene: a highlight past the half-float range is clamped to 65504, not overflowed", "[numerics]") {
    // A metal sphere of roughness 0.2 (alpha 0.04) at 1e5 lux, the sun almost behind the camera:
    // at the highlight the glTF BRDF (Appendix B) gives E D V F NdotL up to 1e5 / (pi alpha^2)
    // * 0.25 ~ 5e6, past the largest half float, so hm_sanitize's clamp must hold it at exactly
    // 65504 (an unclamped value becomes infinity in the RGBA16F target). The pixels past the range
    // come from the truth: the analytic sphere through each pixel centre, in double.
    Hard h;
    const int metal = add_material(h.scene, glm::vec3(1.0f), 1.0f, 0.2f);
    add_instance(h.scene, add_mesh(h.scene, scene::make_uv_sphere(1.0f, 64, 32), metal), glm::mat4(1.0f));
    const glm::vec3 sun = glm::normalize(glm::vec3(0.1f, -0.15f, -1.0f));
    add_sun(h.scene, sun, 1e5f, false);
    set_camera(h, glm::vec3(0.0f, 0.0f, 4.0f), glm::vec3(0.0f));
    h.settings = settings();
    h.settings.exposure = 1e-5f;
    const double a = 0.04, a2 = a * a;
    const glm::dvec3 L = -glm::dvec3(sun);
    uint32_t past = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const TruthRay r = truth_ray(h, x + 0.5, y + 0.5);
            const double b = glm::dot(r.o, r.d), q = glm::dot(r.o, r.o) - 1.0, disc = b * b - q;
            if (disc < 0.0) continue;
            const glm::dvec3 N = r.o + (-b - std::sqrt(disc)) * r.d, V = -r.d, H = glm::normalize(V + L);
            const double nl = glm::dot(N, L), nv = glm::dot(N, V), nh = glm::dot(N, H);
            if (nl <= 0.0 || nv <= 0.0) continue;
            const double dd = nh * nh * (a2 - 1.0) + 1.0, D = a2 / (kPi * dd * dd);
            const double Vis = 0.5 / (nl * std::sqrt(nv * nv * (1.0 - a2) + a2) + nv * std::sqrt(nl * nl * (1.0 - a2) + a2));
            if (1e5 * D * Vis * nl > 10.0 * 65504.0) ++past;  // F = 1 for a white metal
        }
    // SwiftShader: 18 of 9,216 pixels (0.195 %) past 5/255 relative, all on the highlight's steep
    // flanks, where a last-bit difference in the interpolated normal moves a value by up to 700.
    const Image hdr = check_scene(
        "highlight-1e5", h, {.max_fraction = 0.004, .why = "the steep flanks of a 1e5-lux highlight: interpolated normals (0.195 %)"});
    const Stats st = stats(hdr);
    std::printf("[numerics] highlight-1e5: %u pixels past 10 x 65504 in the truth, largest output %.6g\n", past, st.max_value);
    CHECK(past > 4);
    CHECK(st.max_value == 65504.0f);
}

TEST_CASE("numerics scene: no light at all", "[numerics]") {
    // No light and no ambient: every pixel is exactly the black background. With ambient A:
    // radiance <= A * (base + 0.25 f0) * ao <= 1.25 A.
    Hard h;
    h.scene = spheres_on_plane(false, 0.0f);
    set_camera(h, glm::vec3(0.0f, 2.5f, 6.5f), glm::vec3(0.0f, 0.5f, 0.0f));
    h.settings = settings();
    CHECK(stats(check_scene("no-light", h)).max_value == 0.0f);
    h.settings.ambient = glm::vec3(0.03f);
    const Stats s = stats(check_scene("no-light-ambient", h));
    CHECK(s.max_value <= 1.25f * 0.03f * 1.01f);
    CHECK(s.lit > 1000);
}

// Issue 17 (materials): KHR_materials_transmission, _volume and _dispersion in the forward pass,
// on every backend (parity rule), against the extension texts' equations in double precision
// (tests/support/material_ext_truth.h): a thin-walled quad and a volume of known thickness in
// front of a constant (unlit) background, per pixel; dispersion shifting the channels of a
// refracted edge the way the per-channel IORs say; MSAA; and a scene without transmission
// neither runs the transmission copy nor allocates it.
#include <catch2/catch.hpp>

#include <cstdio>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "harness.h"
#include "material_ext_truth.h"
#include "render_scene.h"
#include "truth.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/geometry.h"

using namespace hm;
using test::Image;
using namespace hm::test::truth;
namespace mx = hm::test::matext;
using X = scene::MaterialExtensions;

namespace {

renderer::RenderSettings settings_for(uint32_t msaa = 1) {
    renderer::RenderSettings s = direct_light_only();
    s.multiscatter = false;
    s.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    s.msaa = msaa;
    return s;
}

// A quad of `size` facing +Z (make_plane faces +Y) at `world`.
void add_quad(scene::Scene& s, glm::vec2 size, const scene::Material& m, const glm::mat4& world) {
    add_instance(s, scene::make_plane(size), m, world * glm::rotate(glm::mat4(1.0f), glm::half_pi<float>(), glm::vec3(1, 0, 0)));
}

scene::Material unlit(glm::vec3 c) {
    scene::Material m = material(c, 0.0f, 1.0f);
    m.ext.used = X::kUnlit;
    return m;
}

constexpr uint32_t kW = 96, kH = 48;
const glm::vec3 kBackground(0.2f, 0.6f, 0.9f);
constexpr float kLux = 2.0f;

struct Quad {
    const char* what;
    scene::Material m;
    glm::dvec3 center;
};

// Two transmissive quads at z = 0 (thin-walled; with a volume) before an unlit quad at z = -1
// that fills the view, one light from the camera's side.
struct TransmissionScene {
    scene::Scene scene;
    std::vector<Quad> quads;
};

TransmissionScene transmission_scene() {
    TransmissionScene t;
    t.scene.name = "transmissive quads";
    add_quad(t.scene, {6.0f, 4.0f}, unlit(kBackground), glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, -1.0f)));
    scene::Material thin = material(glm::vec3(0.9f, 0.7f, 0.5f), 0.0f, 0.5f);
    thin.ext = {.used = X::kTransmission, .transmission = 0.8f};
    scene::Material volume = material(glm::vec3(0.8f, 0.9f, 1.0f), 0.0f, 0.5f);
    volume.ext = {.used = X::kTransmission | X::kVolume,
                  .transmission = 1.0f,
                  .thickness = 0.5f,
                  .attenuation_distance = 0.8f,
                  .attenuation_color = glm::vec3(0.3f, 0.6f, 0.95f)};
    t.quads = {{"thin-walled", thin, {-0.6, 0.0, 0.0}}, {"volume", volume, {0.6, 0.0, 0.0}}};
    for (const Quad& q : t.quads) add_quad(t.scene, {0.9f, 0.9f}, q.m, glm::translate(glm::mat4(1.0f), glm::vec3(q.center)));
    t.scene.directional_lights.push_back({glm::vec3(0.0f, 0.0f, -1.0f), glm::vec3(1.0f), kLux, false});
    t.scene.cameras.push_back(camera_at({0.0f, 0.0f, 3.0f}, {0.0f, 0.0f, 0.0f}, 0.5f));
    scene::compute_bounds(t.scene);
    return t;
}

// The texts' answer for a pixel of a transmissive quad (N = +Z, the light along -Z):
// fresnel_mix(base = mix(diffuse, specular_btdf x baseColor, transmission), layer = specular)
// under the light, plus the opaque scene behind through the part the dielectric's specular does
// not reflect (1 - E, E = f0 A + B its directional albedo), tinted by the base colour, attenuated
// by the volume over its thickness.
glm::dvec3 expected(const scene::Material& m, glm::dvec3 V) {
    const glm::dvec3 N(0, 0, 1), L(0, 0, 1);
    const glm::dvec3 H = glm::normalize(V + L);
    const double NdotV = glm::dot(N, V), NdotH = glm::dot(N, H), VdotH = glm::dot(V, H);
    const double a = mx::ggx_alpha(m.roughness), f = 0.04 + 0.96 * mx::schlick_w(VdotH);
    double A, B;
    mx::ggx_dfg(NdotV, m.roughness, A, B);
    const double E = 0.04 * A + B, t = m.ext.transmission;
    glm::dvec3 out;
    for (int c = 0; c < 3; ++c) {
        const double base = m.base_color_factor[c];
        const double front = ((1.0 - t) * (1.0 - f) * base / mx::kPi + f * mx::ggx_D(NdotH, a) * mx::ggx_V(NdotV, 1.0, a)) * kLux;
        const double T = (m.ext.used & X::kVolume)
                             ? mx::volume_transmittance(m.ext.attenuation_color[c], m.ext.attenuation_distance, m.ext.thickness)
                             : 1.0;
        out[c] = front + t * base * (1.0 - E) * T * kBackground[c];
    }
    return out;
}

// Pixels whose ray meets a quad at least `margin` inside its edge, against expected().
void check_quads(const char* what, const TransmissionScene& t, const Image& hdr, const Camera& camera, double bound) {
    for (const Quad& q : t.quads) {
        uint64_t checked = 0, off = 0;
        double worst = 0.0;
        for (uint32_t y = 0; y < kH; ++y)
            for (uint32_t x = 0; x < kW; ++x) {
                const Ray r = pixel_ray(camera, x, y, kW, kH);
                const double s = -r.o.z / r.d.z;
                const glm::dvec3 p = r.o + s * r.d - q.center;
                if (std::fabs(p.x) > 0.4 || std::fabs(p.y) > 0.4) continue;
                const glm::dvec3 ex = expected(q.m, -r.d);
                for (uint32_t c = 0; c < 3; ++c) {
                    const double err = std::fabs(hdr.channel(x, y, c) - ex[c]) / std::max(ex[c], 0.05);
                    worst = std::max(worst, err);
                    if (err > bound) ++off;
                }
                ++checked;
            }
        std::printf("[transmission] %s %s %s: %llu pixels, %llu channels off by > %.0f %%, worst %.4f\n", what,
                    test::backend_under_test().name.c_str(), q.what, (unsigned long long)checked, (unsigned long long)off, bound * 100.0,
                    worst);
        CHECK(checked > 200);
        CHECK(off == 0);
    }
}

}  // namespace

TEST_CASE("transmission: a thin-walled quad and a volume before a constant background equal the texts' equations in double precision",
          "[correctness][material-ext][transmission]") {
    const TransmissionScene t = transmission_scene();
    test::Frame f;
    test::render_parity(
        "transmission-quads",
        [&](rhi::Device& d) {
            f = test::render_frame(d, t.scene, settings_for(), kW, kH, test::small_bake());
            return f.hdr;
        },
        0.0f, {}, test::StoredReference::None);  // numbers checked against their own truth below
    CHECK(test::pass_ran(f.result, "transmission_copy"));
    CHECK(test::pass_reason(f.result, "transmission_copy").find("KHR_materials_transmission") != std::string::npos);
    CHECK(test::pass_ran(f.result, "transparent"));
    CHECK(test::pass_reason(f.result, "forward").find("transmission") != std::string::npos);
    // The split-sum LUT (64 x 64, baked by Monte Carlo) sets the bound: E within ~1 %.
    check_quads("1x", t, f.hdr, camera_of(t.scene, kW, kH), 0.03);
}

TEST_CASE("transmission: a transmissionTexture multiplies the factor (the textured transmission variant)", "[material-ext][transmission]") {
    // The thin-walled quad again, its transmission 1 x a 1 x 1 texture of R = 204 / 255 = 0.8:
    // the same answer as the factor 0.8, drawn by forward_transmission_tex.frag (set 3).
    TransmissionScene t = transmission_scene();
    scene::Image texel;
    texel.width = texel.height = 1;
    texel.rgba8 = {204, 0, 0, 255};
    texel.source = "transmission texel";
    t.scene.images.push_back(texel);
    for (scene::Material& m : t.scene.materials)
        if (m.ext.used == X::kTransmission) {
            m.ext.transmission = 1.0f;
            m.ext.transmission_tex.image = 0;
        }
    auto d = test::make_device(test::backend_under_test());
    const test::Frame f = test::render_frame(*d, t.scene, settings_for(), kW, kH, test::small_bake());
    CHECK(test::pass_reason(f.result, "forward").find("material extension textures (set 3: transmissionTexture)") != std::string::npos);
    check_quads("textured", t, f.hdr, camera_of(t.scene, kW, kH), 0.03);  // t.quads keeps the factor-0.8 material as the truth
    test::require_no_messages(*d, "textured transmission");
}

TEST_CASE("transmission: under 4x MSAA the copy is a resolve of the opaque scene and the quads keep their values",
          "[material-ext][transmission]") {
    const TransmissionScene t = transmission_scene();
    auto d = test::make_device(test::backend_under_test());
    if (!(d->info().color_sample_counts & d->info().depth_sample_counts & 4u)) {
        // Every test device has 4x (PLATFORM.md); the renderer would refuse the setting with an error.
        FAIL("device '" << d->info().device_name << "' lacks 4x MSAA");
    }
    const test::Frame f = test::render_frame(*d, t.scene, settings_for(4), kW, kH, test::small_bake());
    CHECK(test::pass_ran(f.result, "transmission_resolve"));
    CHECK(test::pass_ran(f.result, "transmission_copy"));
    CHECK(test::pass_ran(f.result, "msaa_resolve"));
    check_quads("4x msaa", t, f.hdr, camera_of(t.scene, kW, kH), 0.03);
    test::require_no_messages(*d, "transmission: msaa");
}

TEST_CASE("transmission: dispersion shifts each channel of a refracted edge by its own IOR", "[material-ext][transmission]") {
    // A volume quad tilted 50 degrees about Y before a background white for x < 0 and black
    // beyond (the clear colour), the edge where the exit points fall: each channel shows the edge where its refracted ray's exit
    // point (thickness along the ray refracted by that channel's IOR) projects onto it.
    scene::Scene s;
    s.name = "dispersive slab";
    constexpr float kEdge = -0.425f;  // world x of the edge at z = -1
    add_quad(s, {3.0f, 4.0f}, unlit(glm::vec3(1.0f)), glm::translate(glm::mat4(1.0f), glm::vec3(kEdge - 1.5f, 0.0f, -1.0f)));
    // Roughness 0.25 blurs the edge over a few pixels (the copy's mips 1-2): a hard edge made
    // SwiftShader's and lavapipe's filtering differ on a pixel or two a row (parity rule).
    scene::Material slab = material(glm::vec3(1.0f), 0.0f, 0.25f);
    slab.ext = {.used = X::kTransmission | X::kVolume | X::kDispersion | X::kIor,
                .ior = 1.5f,
                .transmission = 1.0f,
                .thickness = 1.5f,
                .dispersion = 10.0f};  // exaggerated (V_d = 2), as the text allows, for a shift of pixels
    const double tilt = glm::radians(50.0);
    add_quad(s, {1.4f, 1.4f}, slab, glm::rotate(glm::mat4(1.0f), float(tilt), glm::vec3(0, 1, 0)));
    s.cameras.push_back(camera_at({0.0f, 0.0f, 3.0f}, {0.0f, 0.0f, 0.0f}, 0.5f));
    scene::compute_bounds(s);
    test::Frame f;
    test::render_parity(
        "transmission-dispersion",
        [&](rhi::Device& d) {
            f = test::render_frame(d, s, settings_for(), kW, kH);
            return f.hdr;
        },
        0.0f, {}, test::StoredReference::None);  // classified against the texts' geometry below

    const glm::dvec3 N(std::sin(tilt), 0.0, std::cos(tilt));
    const Camera cam = camera_of(s, kW, kH);  // the truth's own camera (truth.h)
    const double edge_px = image_point(cam, glm::dvec3(kEdge, 0.0, -1.0), kW, kH).x;
    const double lambda[3] = {656.27, 587.56, 486.13};  // the channels' wavelengths (docs/material-extensions.md)
    uint64_t checked[3] = {0, 0, 0}, off[3] = {0, 0, 0};
    double white_expected[3] = {0, 0, 0}, white_rendered[3] = {0, 0, 0};  // per channel, over the 16 rows
    for (uint32_t y = kH / 2 - 8; y < kH / 2 + 8; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const Ray r = pixel_ray(cam, x, y, kW, kH);
            const double t = -glm::dot(r.o, N) / glm::dot(r.d, N);
            const glm::dvec3 p = r.o + t * r.d;
            const glm::dvec3 along = p - N * glm::dot(p, N);  // in the slab's plane
            if (std::fabs(along.y) > 0.6 || glm::length(glm::dvec3(along.x, 0.0, along.z)) > 0.6) continue;
            for (int c = 0; c < 3; ++c) {
                const double n = mx::dispersion_ior(1.5, 10.0, lambda[c]), eta = 1.0 / n;
                const double cosi = -glm::dot(N, r.d), k = 1.0 - eta * eta * (1.0 - cosi * cosi);
                const glm::dvec3 dir = glm::normalize(eta * r.d + (eta * cosi - std::sqrt(k)) * N);
                const double px = image_point(cam, p + dir * 1.5, kW, kH).x;  // the column the copy is read at
                const bool white = px < edge_px;
                const double v = f.hdr.channel(x, y, uint32_t(c));
                if (white) white_expected[c] += 1.0;
                if (v > 0.45) white_rendered[c] += 1.0;
                if (std::fabs(px - edge_px) < 3.5) continue;  // on the blurred edge
                ++checked[c];
                if (white != (v > 0.45)) ++off[c];
            }
        }
    std::printf(
        "[transmission] dispersion %s: white pixels (r g b) expected %.0f %.0f %.0f, rendered %.0f %.0f %.0f; off %llu %llu %llu of %llu\n",
        test::backend_under_test().name.c_str(), white_expected[0], white_expected[1], white_expected[2], white_rendered[0],
        white_rendered[1], white_rendered[2], (unsigned long long)off[0], (unsigned long long)off[1], (unsigned long long)off[2],
        (unsigned long long)checked[0]);
    for (int c = 0; c < 3; ++c) {
        CHECK(checked[c] > 200);
        CHECK(off[c] == 0);
    }
    // Blue (the higher IOR) bends more, its exit point lies farther toward the white side: more
    // than a pixel a row more white than red, in the truth and in the render (16 rows), so the
    // test tells a dispersive render from one that refracts every channel alike.
    CHECK(white_expected[2] - white_expected[0] > 16.0);
    CHECK(white_rendered[2] - white_rendered[0] > 16.0);
    CHECK(white_rendered[1] > white_rendered[0]);
    CHECK(white_rendered[2] > white_rendered[1]);
}

TEST_CASE("transmission: a scene without it neither runs the transmission copy nor allocates it", "[material-ext][transmission]") {
    scene::Scene s;
    s.name = "clearcoat quad";
    scene::Material m = material(glm::vec3(0.5f), 0.0f, 0.5f);
    m.ext = {.used = X::kClearcoat, .clearcoat = 1.0f};
    add_quad(s, {1.0f, 1.0f}, m, glm::mat4(1.0f));
    s.directional_lights.push_back({glm::vec3(0.0f, 0.0f, -1.0f), glm::vec3(1.0f), 1.0f, false});
    s.cameras.push_back(camera_at({0.0f, 0.0f, 3.0f}, {0.0f, 0.0f, 0.0f}));
    scene::compute_bounds(s);
    auto d = test::make_device(test::backend_under_test());
    const auto has = [](const test::Frame& f, const std::string& name) {
        return std::find(f.allocated.begin(), f.allocated.end(), name) != f.allocated.end();
    };
    const test::Frame plain = test::render_frame(*d, s, settings_for(4), 32, 32);
    CHECK_FALSE(test::pass_ran(plain.result, "transmission_copy"));
    CHECK_FALSE(test::pass_ran(plain.result, "transmission_resolve"));
    CHECK_FALSE(test::pass_ran(plain.result, "transparent"));
    CHECK(test::pass_reason(plain.result, "transmission_copy") == "no drawn material uses KHR_materials_transmission");
    CHECK_FALSE(has(plain, "transmission_copy"));
    CHECK_FALSE(has(plain, "transmission_source"));
    // The same quad transmissive: both passes run and the copy exists.
    s.materials[0].ext = {.used = X::kTransmission, .transmission = 1.0f};
    const test::Frame glass = test::render_frame(*d, s, settings_for(4), 32, 32);
    CHECK(test::pass_ran(glass.result, "transmission_copy"));
    CHECK(test::pass_ran(glass.result, "transmission_resolve"));
    CHECK(has(glass, "transmission_copy"));
    CHECK(has(glass, "transmission_source"));
    test::require_no_messages(*d, "transmission: culled");
}

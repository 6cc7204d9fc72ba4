// The seven glTF primitive modes through the loader and the renderer (issue 32), each against
// the rasterization rules (support/raster_truth.h): expected pixels and colours computed here
// from the file's own numbers, never from the renderer. An orthographic camera maps one world
// unit to one pixel. Points and lines without NORMAL are unlit, "the sum of the base color value
// and the emissive value" (glTF 2.0, "Point and Line Materials"); with NORMAL they are lit, so
// with no light and no ambient only their emission shows; triangles without NORMAL get flat
// normals and are lit the same way.
#include <catch2/catch.hpp>

#include <array>
#include <cstring>
#include <string>
#include <vector>

#include "files.h"
#include "harness.h"
#include "raster_truth.h"
#include "render_scene.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/geometry.h"
#include "hm/scene/gltf.h"
#include "truth.h"

using namespace hm;
using test::raster::Px;

namespace {

constexpr uint32_t kSize = 48;

using hm::test::base64;  // tests/support/files.h

struct Prim {
    int mode;
    std::vector<Px> v;
    std::array<float, 3> base, emissive;
    bool normals = false;  // NORMAL (0, 0, 1) on every vertex
};

// One mesh of `prims` (each with its own double-sided material), one orthographic camera
// kSize world units wide at z = 10 looking down -Z.
std::string gltf_of(const std::vector<Prim>& prims) {
    std::vector<uint8_t> bin;
    std::string views, accessors, primitives, materials;
    auto add = [&](const std::vector<float>& f, const char* type, bool bounds) {
        const size_t offset = bin.size();
        bin.resize(offset + f.size() * 4);
        std::memcpy(bin.data() + offset, f.data(), f.size() * 4);
        const int index = int(std::count(views.begin(), views.end(), '{'));
        views += std::string(index ? "," : "") + R"({"buffer":0,"byteOffset":)" + std::to_string(offset) + R"(,"byteLength":)" +
                 std::to_string(f.size() * 4) + "}";
        const size_t count = f.size() / 3;
        std::string mm;
        if (bounds) {
            float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
            for (size_t i = 0; i < f.size(); ++i) lo[i % 3] = std::min(lo[i % 3], f[i]), hi[i % 3] = std::max(hi[i % 3], f[i]);
            mm = R"(,"min":[)" + std::to_string(lo[0]) + "," + std::to_string(lo[1]) + "," + std::to_string(lo[2]) + R"(],"max":[)" +
                 std::to_string(hi[0]) + "," + std::to_string(hi[1]) + "," + std::to_string(hi[2]) + "]";
        }
        accessors += std::string(index ? "," : "") + R"({"bufferView":)" + std::to_string(index) + R"(,"componentType":5126,"count":)" +
                     std::to_string(count) + R"(,"type":")" + type + "\"" + mm + "}";
        return index;
    };
    auto vec3 = [](const std::array<float, 3>& c) {
        return "[" + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) + "]";
    };
    for (size_t i = 0; i < prims.size(); ++i) {
        const Prim& p = prims[i];
        std::vector<float> pos, nrm;
        for (Px q : p.v) {
            pos.insert(pos.end(), {float(q.x - kSize / 2.0), float(kSize / 2.0 - q.y), 0.0f});
            nrm.insert(nrm.end(), {0.0f, 0.0f, 1.0f});
        }
        const int a = add(pos, "VEC3", true);
        std::string attrs = R"("POSITION":)" + std::to_string(a);
        if (p.normals) attrs += R"(,"NORMAL":)" + std::to_string(add(nrm, "VEC3", false));
        primitives += std::string(i ? "," : "") + R"({"attributes":{)" + attrs + R"(},"mode":)" + std::to_string(p.mode) +
                      R"(,"material":)" + std::to_string(i) + "}";
        materials += std::string(i ? "," : "") + R"({"doubleSided":true,"pbrMetallicRoughness":{"baseColorFactor":)" +
                     vec3(p.base).insert(vec3(p.base).size() - 1, ",1") + R"(,"metallicFactor":0,"roughnessFactor":1},"emissiveFactor":)" +
                     vec3(p.emissive) + "}";
    }
    return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1]}],)"
           R"("nodes":[{"mesh":0},{"camera":0,"translation":[0,0,10]}],)"
           R"("cameras":[{"type":"orthographic","orthographic":{"xmag":)" +
           std::to_string(kSize / 2) + R"(,"ymag":)" + std::to_string(kSize / 2) + R"(,"znear":0.1,"zfar":100}}],)" +
           R"("meshes":[{"primitives":[)" + primitives + R"(]}],"materials":[)" + materials + R"(],"buffers":[{"byteLength":)" +
           std::to_string(bin.size()) + R"(,"uri":"data:application/octet-stream;base64,)" + base64(bin) + R"("}],"bufferViews":[)" +
           views + R"(],"accessors":[)" + accessors + "]}";
}

// The pixels of a glTF mode's vertices (glTF 2.0, "Topology types").
void expected_cover(const Prim& p, const test::raster::Cover& cover) {
    const auto& v = p.v;
    const size_t n = v.size();
    switch (p.mode) {
        case 0:
            for (Px q : v) test::raster::point(q, cover);
            break;
        case 1:
            for (size_t i = 0; i + 1 < n; i += 2) test::raster::line(v[i], v[i + 1], cover);
            break;
        case 2:
        case 3:
            for (size_t i = 0; i + 1 < n; ++i) test::raster::line(v[i], v[i + 1], cover);
            if (p.mode == 2) test::raster::line(v[n - 1], v[0], cover);
            break;
        case 4:
            for (size_t i = 0; i + 2 < n; i += 3) test::raster::triangle(v[i], v[i + 1], v[i + 2], kSize, kSize, cover);
            break;
        case 5:
            for (size_t i = 0; i + 2 < n; ++i) test::raster::triangle(v[i], v[i + 1], v[i + 2], kSize, kSize, cover);
            break;
        case 6:
            for (size_t i = 1; i + 1 < n; ++i) test::raster::triangle(v[0], v[i], v[i + 1], kSize, kSize, cover);
            break;
    }
}

}  // namespace

TEST_CASE("the seven glTF primitive modes draw the pixels of the rasterization rules, points and lines without NORMAL unlit",
          "[primitive-modes]") {
    const std::array<float, 3> kBlack{0, 0, 0};
    const std::vector<Prim> prims = {
        {0, {{2.3, 2.6}, {6.7, 3.2}, {10.25, 1.75}, {14.6, 4.4}}, {0.5f, 0, 0}, {0, 0, 0.25f}},                 // POINTS
        {1, {{2.25, 8.5}, {14.25, 8.5}, {18.5, 2.25}, {18.5, 12.25}}, {0, 0.5f, 0}, kBlack},                    // LINES
        {2, {{24.4375, 3.6875}, {41.25, 3.3125}, {41.75, 14.4375}, {24.5625, 14.6875}}, {0, 0, 0.5f}, kBlack},  // LINE_LOOP
        {3, {{2.25, 16.5625}, {10.25, 16.5625}, {18.25, 18.5625}}, {0.5f, 0.5f, 0}, kBlack},                    // LINE_STRIP
        {4, {{2, 22}, {14, 22}, {14, 29}}, {1, 1, 1}, {0.25f, 0, 0}},                                           // TRIANGLES
        {5, {{18, 22}, {30, 22}, {18, 30}, {30, 30}}, {1, 1, 1}, {0, 0.25f, 0}},                                // TRIANGLE_STRIP
        {6, {{34, 22}, {46, 22}, {46, 31}, {34, 31}}, {1, 1, 1}, {0, 0, 0.25f}},                                // TRIANGLE_FAN
        {1, {{2.25, 40.5}, {30.25, 40.5}}, {1, 1, 1}, {0.25f, 0.25f, 0}, true},                                 // LINES with NORMAL: lit
    };
    std::vector<std::array<float, 3>> expected(kSize * kSize, kBlack);
    for (const Prim& p : prims) {
        // Lit primitives show their emission only (no light, no ambient, no environment).
        const bool unlit = p.mode <= 3 && !p.normals;
        std::array<float, 3> c = p.emissive;
        if (unlit)
            for (int k = 0; k < 3; ++k) c[k] += p.base[k];
        expected_cover(p, [&](int x, int y) {
            REQUIRE((x >= 0 && y >= 0 && x < int(kSize) && y < int(kSize)));
            REQUIRE(expected[size_t(y) * kSize + size_t(x)] == kBlack);  // the primitives do not overlap
            expected[size_t(y) * kSize + size_t(x)] = c;
        });
    }
    const std::string json = gltf_of(prims);
    const scene::Scene s =
        scene::load_gltf_from_memory(std::span(reinterpret_cast<const uint8_t*>(json.data()), json.size()), "modes.gltf");
    CHECK(s.warnings.empty());
    renderer::RenderSettings settings;
    settings.background = {0, 0, 0, 1};
    settings.ambient = glm::vec3(0.0f);
    settings.ao.enabled = false;
    settings.contact.enabled = false;
    test::Frame frame;
    // The pixels are the truth: no stored picture.
    const test::Image hdr = test::render_parity(
        "primitive-modes",
        [&](rhi::Device& d) {
            frame = test::render_frame(d, s, settings, kSize, kSize);
            return frame.hdr;
        },
        0.0f, {}, test::StoredReference::None);
    uint32_t wrong = 0, covered = 0;
    for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < kSize; ++x) {
            const auto& e = expected[size_t(y) * kSize + x];
            covered += e != kBlack;
            for (uint32_t c = 0; c < 3; ++c)
                if (hdr.channel(x, y, c) != e[c]) {
                    if (wrong < 12)
                        UNSCOPED_INFO("pixel " << x << "," << y << " channel " << c << ": " << hdr.channel(x, y, c) << ", expected "
                                               << e[c]);
                    ++wrong;
                }
        }
    INFO(covered << " covered pixels expected");
    CHECK(covered > 300);
    CHECK(wrong == 0);
}

// A lit plane seen from close above, and 64 lines (and as many points) out of the camera's view
// between it and the light: were they in the shadow map they would stripe the plane, so the
// image must equal the plane's alone. (The path-traced reference leaving them out is checked in
// path_trace_test.cpp, whose case already builds the tracer.)
TEST_CASE("points and lines cast no shadow", "[primitive-modes]") {
    using namespace test::truth;
    scene::Scene plane;
    plane.name = "plane under lines";
    add_instance(plane, scene::make_plane({20.0f, 20.0f}), material(glm::vec3(0.8f), 0.0f, 1.0f), glm::mat4(1.0f));
    // From the light toward the scene: down and toward -x, so what hangs at (x + 6, 6) shades (x, 0).
    plane.directional_lights.push_back({glm::normalize(glm::vec3(-1.0f, -1.0f, 0.0f)), glm::vec3(1.0f), 3.0f, true});
    plane.cameras.push_back(camera_at({0.0f, 2.0f, 0.0f}, {0.0f, 0.0f, 0.0f}, 0.6f));
    scene::Scene with = plane;
    with.name = "plane under lines and points";
    for (scene::Topology t : {scene::Topology::Lines, scene::Topology::Points}) {
        scene::Primitive p;
        p.topology = t;
        p.unlit = true;
        for (int i = 0; i < 64; ++i) {
            const float z = -4.0f + 0.125f * float(i);
            for (float x : {3.0f, 9.0f}) {
                scene::Vertex v;
                v.position = {x, 6.0f, z};
                v.normal = glm::vec3(0.0f);
                p.indices.push_back(uint32_t(p.vertices.size()));
                p.vertices.push_back(v);
            }
        }
        scene::compute_primitive_bounds(p);
        add_instance(with, p, material(glm::vec3(1.0f), 0.0f, 1.0f), glm::mat4(1.0f));
    }
    scene::compute_bounds(plane);
    scene::compute_bounds(with);
    auto d = test::make_device(test::backend_under_test());
    renderer::RenderSettings settings;
    settings.ao.enabled = false;
    settings.contact.enabled = false;
    constexpr uint32_t kW = 48, kH = 32;
    // One renderer for both scenes: the second frame reuses the first one's pipelines.
    renderer::Renderer r(*d);
    auto out = d->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = kW, .height = kH, .usage = rhi::kTextureRenderTarget, .name = "output"});
    const renderer::CameraView cam = test::scene_camera(plane, kW, kH);
    r.set_scene(plane);
    r.render(cam, settings, *out);
    const test::Image alone = test::read_image(*d, *out);
    r.set_scene(with);
    const auto raster = r.render(cam, settings, *out);
    CHECK(test::pass_ran(raster, "shadow"));
    const test::Image lit = test::read_image(*d, *out);
    CHECK(alone.bytes == lit.bytes);
    CHECK(alone.channel(kW / 2, kH / 2, 0) > 0.2f);  // the plane is lit where the lines would shade it
    CHECK(r.gpu_scene()->triangle_count() == 2);     // the plane's; points and lines are none
    test::require_no_messages(*d, "points and lines beside a shadow");
}

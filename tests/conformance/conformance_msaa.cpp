// Conformance: multisampled render targets and resolves (TextureDesc::samples,
// GraphicsPipelineDesc::samples, ColorAttachment::resolve, DepthAttachment::resolve). The truth is
// geometry: a straight edge covers each pixel by an area computed here exactly in double
// precision, and an N-sample resolve must land within one sample's worth (1/N) of it, with the
// mean error far below the single-sample one. Misuse cases name their message as
// conformance_misuse.cpp does and run on the null backend too ([contract]).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "../support/harness.h"
#include "../support/skip.h"
#include "conformance_common.h"

using namespace hm;
using Catch::Matchers::Contains;

namespace {

using test::ColorVertex;
using test::Push;

constexpr uint32_t kSize = 64;

// One white triangle whose long edge crosses the image at a shallow slope (every edge pixel has
// a different coverage), in clip space (y = -1 is the top row on every backend).
const std::vector<ColorVertex> kEdgeTriangle = {
    {-1.5f, -0.9f, 1, 1, 1},
    {1.5f, -0.1f, 1, 1, 1},
    {-1.5f, 1.5f, 1, 1, 1},
};

struct Target {
    std::unique_ptr<rhi::Texture> ms, resolved, ms_depth, resolved_depth;
};

rhi::GraphicsPipelineDesc pipeline_desc(const rhi::Shader& vs, const rhi::Shader& fs, uint32_t samples, bool depth) {
    rhi::GraphicsPipelineDesc p{.vertex = &vs, .fragment = &fs};
    p.vertex_buffers = {{.stride = sizeof(ColorVertex)}};
    p.attributes = {{.location = 0, .format = rhi::VertexFormat::Float2},
                    {.location = 1, .format = rhi::VertexFormat::Float3, .offset = 8}};
    p.layout.push_constant_size = sizeof(Push);
    p.color_formats = {rhi::Format::RGBA8};
    if (depth) {
        p.depth_format = rhi::Format::D32F;
        p.depth = {.test = true, .write = true, .compare = rhi::CompareOp::Greater};
    }
    p.samples = samples;
    p.name = "msaa " + std::to_string(samples);
    return p;
}

// Renders kEdgeTriangle (white on black, depth 0.5 over a far clear of 0) with `samples` samples
// and returns the resolved colour (or the single-sample target) and, with `depth`, the resolved
// depth.
std::pair<test::Image, std::vector<float>> render_edge(rhi::Device& d, uint32_t samples, bool depth) {
    auto vs = test::load_shader(d, "color.vert");
    auto fs = test::load_shader(d, "color.frag");
    auto pipeline = d.create_graphics_pipeline(pipeline_desc(*vs, *fs, samples, depth));
    auto vertices = d.create_buffer({.size = kEdgeTriangle.size() * sizeof(ColorVertex), .usage = rhi::kBufferVertex, .name = "edge"});
    d.write_buffer(*vertices, 0, test::as_bytes(kEdgeTriangle));
    const bool ms = samples > 1;
    Target t;
    t.resolved = d.create_texture(
        {.format = rhi::Format::RGBA8, .width = kSize, .height = kSize, .usage = rhi::kTextureRenderTarget, .name = "resolved"});
    if (ms)
        t.ms = d.create_texture({.format = rhi::Format::RGBA8,
                                 .width = kSize,
                                 .height = kSize,
                                 .usage = rhi::kTextureRenderTarget,
                                 .samples = samples,
                                 .name = "multisampled"});
    if (depth) {
        t.resolved_depth = d.create_texture(
            {.format = rhi::Format::D32F, .width = kSize, .height = kSize, .usage = rhi::kTextureRenderTarget, .name = "resolved depth"});
        if (ms)
            t.ms_depth = d.create_texture({.format = rhi::Format::D32F,
                                           .width = kSize,
                                           .height = kSize,
                                           .usage = rhi::kTextureRenderTarget,
                                           .samples = samples,
                                           .name = "multisampled depth"});
    }
    rhi::RenderPassDesc pass{.name = "edge"};
    pass.colors = {{.texture = ms ? t.ms.get() : t.resolved.get(), .clear = {0, 0, 0, 1}, .resolve = ms ? t.resolved.get() : nullptr}};
    if (depth)
        pass.depth = rhi::DepthAttachment{
            .texture = ms ? t.ms_depth.get() : t.resolved_depth.get(), .clear = 0.0f, .resolve = ms ? t.resolved_depth.get() : nullptr};
    auto cmd = d.begin_commands();
    cmd->begin_render_pass(pass);
    cmd->set_pipeline(*pipeline);
    const Push push;
    cmd->push_constants(&push, sizeof(push));
    cmd->set_vertex_buffer(0, *vertices);
    cmd->draw(3);
    cmd->end_render_pass();
    d.submit(*cmd);
    test::Image img = test::read_image(d, *t.resolved);
    std::vector<float> z;
    if (depth) {
        const auto bytes = d.read_texture(*t.resolved_depth);
        z.resize(bytes.size() / 4);
        std::memcpy(z.data(), bytes.data(), bytes.size());
    }
    test::require_no_messages(d, "msaa edge render");
    return {std::move(img), std::move(z)};
}

// Area of the pixel square [x, x+1] x [y, y+1] on the inside of the line through a and b (the
// side where c lies), in double precision: the square clipped against one half-plane.
double coverage(int x, int y, const double a[2], const double b[2], const double c[2]) {
    const double nx = a[1] - b[1], ny = b[0] - a[0];
    const double sign = (nx * (c[0] - a[0]) + ny * (c[1] - a[1])) > 0 ? 1.0 : -1.0;
    auto inside = [&](double px, double py) { return sign * (nx * (px - a[0]) + ny * (py - a[1])); };
    std::vector<std::array<double, 2>> poly = {{double(x), double(y)}, {x + 1.0, double(y)}, {x + 1.0, y + 1.0}, {double(x), y + 1.0}};
    std::vector<std::array<double, 2>> out;
    for (size_t i = 0; i < poly.size(); ++i) {
        const auto& p = poly[i];
        const auto& q = poly[(i + 1) % poly.size()];
        const double fp = inside(p[0], p[1]), fq = inside(q[0], q[1]);
        if (fp >= 0) out.push_back(p);
        if ((fp >= 0) != (fq >= 0)) {
            const double t = fp / (fp - fq);
            out.push_back({p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])});
        }
    }
    double area = 0;
    for (size_t i = 0; i < out.size(); ++i) {
        const auto& p = out[i];
        const auto& q = out[(i + 1) % out.size()];
        area += p[0] * q[1] - q[0] * p[1];
    }
    return std::abs(area) * 0.5;
}

// The edge of kEdgeTriangle from vertex 0 to vertex 1, in pixels (x right, y down from the top).
struct EdgeError {
    double mean = 0, max = 0;
    uint32_t pixels = 0;
};
EdgeError edge_error(const test::Image& img) {
    auto px = [](const ColorVertex& v) { return std::array<double, 2>{(v.x + 1.0) * 0.5 * kSize, (v.y + 1.0) * 0.5 * kSize}; };
    const auto a = px(kEdgeTriangle[0]), b = px(kEdgeTriangle[1]), c = px(kEdgeTriangle[2]);
    EdgeError e;
    for (int y = 0; y < int(kSize); ++y)
        for (int x = 0; x < int(kSize); ++x) {
            const double want = coverage(x, y, a.data(), b.data(), c.data());
            if (want <= 0.0 || want >= 1.0) continue;  // only pixels the edge crosses
            const double err = std::abs(img.channel(x, y, 0) - want);
            e.mean += err;
            e.max = std::max(e.max, err);
            ++e.pixels;
        }
    e.mean /= std::max(1u, e.pixels);
    return e;
}

std::vector<uint32_t> multisample_counts(const rhi::DeviceInfo& info) {
    std::vector<uint32_t> out;
    for (uint32_t n : {2u, 4u, 8u})
        if (info.color_sample_counts & info.depth_sample_counts & n) out.push_back(n);
    return out;
}

}  // namespace

TEST_CASE("msaa: the device reports sample counts", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    const rhi::DeviceInfo& info = d->info();
    INFO(info.device_name << ": colour " << rhi::sample_counts_string(info.color_sample_counts) << ", depth "
                          << rhi::sample_counts_string(info.depth_sample_counts));
    CHECK((info.color_sample_counts & 1u));
    CHECK((info.depth_sample_counts & 1u));
    CHECK((info.color_sample_counts & ~rhi::kKnownSampleCounts) == 0u);
    // Vulkan requires 4 for colour and depth; GL 4.5 requires GL_MAX_SAMPLES >= 4.
    CHECK((info.color_sample_counts & 4u));
    CHECK((info.depth_sample_counts & 4u));
}

TEST_CASE("msaa: a 4x edge resolves to the analytic coverage", "[conformance]") {
    // The 4x image also agrees with the live parity device: bit for bit inside one family; across
    // families an edge sample may fall on the other side (SwiftShader: 6 of 4096 pixels), so no
    // pixel may differ by more than one sample of four. No stored reference: the truth here is
    // the analytic coverage.
    constexpr test::ImageRule kOneSample{0.25f + 2.0f / 255.0f, 0.0, "4x edge: at most one of four samples differs per pixel"};
    const test::Image img4 = test::render_parity(
        "msaa-edge-4x", [](rhi::Device& dev) { return render_edge(dev, 4, false).first; }, 0.0f, kOneSample, test::StoredReference::None);
    auto d = test::make_device(test::backend_under_test());  // after render_parity's devices (one GL context at a time)
    const EdgeError e1 = edge_error(render_edge(*d, 1, false).first), e4 = edge_error(img4);
    INFO("edge pixels " << e4.pixels << "; 1x mean " << e1.mean << " max " << e1.max << "; 4x mean " << e4.mean << " max " << e4.max);
    REQUIRE(e4.pixels >= kSize);
    // One sample's worth (1/4) plus unorm rounding bounds every pixel; the mean of an unbiased
    // 4-sample estimate sits well below that and below the 1-sample error.
    CHECK(e4.max <= 0.25 + 1.0 / 255.0);
    CHECK(e4.mean <= 0.11);
    CHECK(e4.mean <= 0.5 * e1.mean);
}

TEST_CASE("msaa: colour and depth resolves of every supported count", "[conformance]") {
    auto d = test::make_device(test::backend_under_test());
    const auto counts = multisample_counts(d->info());
    REQUIRE(!counts.empty());
    // WebGPU resolves colour attachments only (GPURenderPassDepthStencilAttachment has no
    // resolveTarget): this case needs the depth resolve; the colour resolve is the 4x edge case.
    if (!d->info().depth_resolve && d->info().backend == rhi::Backend::WebGPU)
        return test::skip("WebGPU has no depth resolve (DeviceInfo::depth_resolve false)");
    REQUIRE(d->info().depth_resolve);
    // How far a resolve may sit from a multiple of 1/n, per device (issue 36): the rounding of the
    // mean to 8 bits, half a step, everywhere but SwiftShader, which rounds its average of RGBA8
    // samples by up to about 1.5/255, so it alone is allowed 2/255.
    const float resolve_tol =
        (test::backend_under_test().family == "swiftshader" || test::backend_under_test().family == "dawn" ? 2.0f : 0.5f) / 255.0f + 1e-6f;
    for (uint32_t n : counts) {
        INFO(n << " samples");
        const auto [img, z] = render_edge(*d, n, true);
        const EdgeError e = edge_error(img);
        INFO("edge mean " << e.mean << " max " << e.max);
        CHECK(e.max <= 1.0 / n + 1.0 / 255.0);
        uint32_t steps_off = 0, blends = 0, inside = 0, outside = 0;
        for (uint32_t y = 0; y < kSize; ++y)
            for (uint32_t x = 0; x < kSize; ++x) {
                // A colour resolve is the mean of n samples that are 0 or 1: a multiple of 1/n, up to
                // the resolve's rounding (resolve_tol above).
                const float v = img.channel(x, y, 0) * float(n);
                if (std::abs(v - std::round(v)) > float(n) * resolve_tol) ++steps_off;
                // The depth rule: one sample's depth (0.5 covered, 0 the clear), never a blend.
                const float depth = z[size_t(y) * kSize + x];
                if (depth == 0.5f)
                    ++inside;
                else if (depth == 0.0f)
                    ++outside;
                else
                    ++blends;
            }
        CHECK(steps_off == 0u);
        CHECK(blends == 0u);
        CHECK(inside > kSize * kSize / 4);
        CHECK(outside > kSize * kSize / 4);
        // The corners are inside (bottom left) and outside (top right) in every image.
        CHECK(img.channel(0, kSize - 1, 0) == 1.0f);
        CHECK(img.channel(kSize - 1, 0, 0) == 0.0f);
    }
}

TEST_CASE("misuse: multisampled textures, pipelines and resolves", "[conformance][contract]") {
    auto dev = test::make_device(test::backend_under_test());
    auto& d = *dev;
    const uint32_t rt = rhi::kTextureRenderTarget;
    MISUSE(d.create_texture({.usage = rt, .samples = 3, .name = "t"}), "rhi::create_texture('t'): samples 3 is not a sample count");
    MISUSE(d.create_texture({.usage = rt, .samples = 16, .name = "t"}), "samples 16 is not a sample count; use 1, 2, 4 or 8");
    MISUSE(d.create_texture({.usage = rt | rhi::kTextureSampled, .samples = 4, .name = "t"}),
           "a multisampled texture has usage kTextureRenderTarget alone");
    MISUSE(d.create_texture({.width = 4, .height = 4, .mips = 2, .usage = rt, .samples = 4, .name = "t"}),
           "a multisampled texture is a Tex2D with one mip and one layer");
    MISUSE(d.create_texture({.format = rhi::Format::R32UI, .usage = rt, .samples = 4, .name = "t"}),
           "R32UI is an integer format and cannot be multisampled");
    for (uint32_t n : {2u, 8u})
        if (!(d.info().color_sample_counts & n))
            REQUIRE_THROWS_MATCHES(
                d.create_texture({.usage = rt, .samples = n, .name = "t"}), rhi::Error,
                test::IsRhiError(rhi::ErrorCode::Unsupported,
                                 std::to_string(n) + " samples are not supported by '" + d.info().device_name +
                                     "' for colour targets; it has " + rhi::sample_counts_string(d.info().color_sample_counts) +
                                     " (DeviceInfo::color_sample_counts)",
                                 std::to_string(n) + "x MSAA colour targets"));

    auto vs = test::load_shader(d, "color.vert");
    auto fs = test::load_shader(d, "color.frag");
    MISUSE(d.create_graphics_pipeline(pipeline_desc(*vs, *fs, 5, false)), "rhi::create_graphics_pipeline('msaa 5'): samples 5");
    auto p4 = d.create_graphics_pipeline(pipeline_desc(*vs, *fs, 4, false));
    auto p1 = d.create_graphics_pipeline(pipeline_desc(*vs, *fs, 1, false));

    auto ms = d.create_texture({.width = 8, .height = 8, .usage = rt, .samples = 4, .name = "ms"});
    auto ms_b = d.create_texture({.width = 8, .height = 8, .usage = rt, .samples = 4, .name = "ms b"});
    auto ms_depth = d.create_texture({.format = rhi::Format::D32F, .width = 8, .height = 8, .usage = rt, .samples = 4, .name = "msd"});
    auto single = d.create_texture({.width = 8, .height = 8, .usage = rt | rhi::kTextureSampled, .name = "single"});
    auto single2 = d.create_texture({.width = 8, .height = 8, .usage = rt | rhi::kTextureSampled, .name = "single2"});
    auto small = d.create_texture({.width = 4, .height = 4, .usage = rt, .name = "small"});
    auto half = d.create_texture({.format = rhi::Format::RGBA16F, .width = 8, .height = 8, .usage = rt, .name = "half"});
    auto sampled_only = d.create_texture({.width = 8, .height = 8, .name = "sampled only"});
    auto depth1 = d.create_texture({.format = rhi::Format::D32F, .width = 8, .height = 8, .usage = rt, .name = "depth1"});

    MISUSE(d.read_texture(*ms), "rhi::read_texture('ms'): the texture has 4 samples; resolve it");
    MISUSE(d.write_texture(*ms, 0, 0, std::vector<std::byte>(8 * 8 * 4)),
           "rhi::write_texture('ms'): the texture has 4 samples; a multisampled texture is written only by rendering into it");

    auto begin = [&](rhi::RenderPassDesc pass) {
        auto cmd = d.begin_commands();
        pass.name = "p";
        cmd->begin_render_pass(pass);
        return cmd;
    };
    MISUSE(begin({.colors = {{.texture = ms.get()}}, .depth = rhi::DepthAttachment{.texture = depth1.get()}}),
           "the depth attachment 'depth1' has 1 samples but the first attachment has 4");
    MISUSE(begin({.colors = {{.texture = ms.get()}, {.texture = single.get()}}}),
           "colour attachment 1 'single' has 1 samples but the first attachment has 4; attachments must have the same sample count");
    MISUSE(begin({.colors = {{.texture = single.get(), .resolve = single2.get()}}}),
           "the resolve target of colour attachment 0 'single' is 'single2' but the attachment has 1 sample");
    MISUSE(begin({.colors = {{.texture = ms.get(), .resolve = ms_b.get()}}}), "'ms b', has 4 samples; it must have 1");
    MISUSE(begin({.colors = {{.texture = ms.get(), .resolve = half.get()}}}),
           "'half', is RGBA16F but the attachment is RGBA8; a resolve keeps the format");
    MISUSE(begin({.colors = {{.texture = ms.get(), .resolve = small.get()}}}),
           "'small', is 4x4 (2D) but the attachment is 8x8; it must be a Tex2D of the same size");
    MISUSE(begin({.colors = {{.texture = ms.get(), .resolve = sampled_only.get()}}}), "'sampled only', lacks kTextureRenderTarget");
    MISUSE(begin({.colors = {{.texture = ms.get(), .resolve = single.get()}}, .sampled = {single.get()}}),
           "'single', is used twice in the pass");

    {
        auto cmd = begin({.colors = {{.texture = ms.get(), .resolve = single.get()}}});
        MISUSE(cmd->set_pipeline(*p1),
               "rhi::set_pipeline('msaa 1') in pass 'p': the pipeline has 1 samples but the pass's attachments have 4; make "
               "GraphicsPipelineDesc::samples match");
        cmd->set_pipeline(*p4);
        cmd->end_render_pass();
        d.submit(*cmd);
    }
    if (d.info().depth_resolve) {
        // The depth resolve keeps sample 0 on every device that has it (DeviceInfo::depth_resolve).
        auto cmd = begin({.colors = {{.texture = ms.get(), .resolve = single.get()}},
                          .depth = rhi::DepthAttachment{.texture = ms_depth.get(), .resolve = depth1.get()}});
        cmd->end_render_pass();
        d.submit(*cmd);
    } else {
        // A device without it (WebGPU resolves colour only) refuses the depth resolve as
        // Unsupported, naming the device and the feature (a device limit, not a misuse).
        REQUIRE_THROWS_MATCHES(begin({.colors = {{.texture = ms.get(), .resolve = single.get()}},
                                      .depth = rhi::DepthAttachment{.texture = ms_depth.get(), .resolve = depth1.get()}}),
                               rhi::Error,
                               test::IsRhiError(rhi::ErrorCode::Unsupported,
                                                "rhi::begin_render_pass('p'): depth resolve is not supported by '" + d.info().device_name +
                                                    "' (DeviceInfo::depth_resolve is false)",
                                                "depth resolve"));
    }
    // After a resolve the target reads like any other texture.
    REQUIRE(d.read_texture(*single).size() == 8 * 8 * 4);
    test::require_no_messages(d, "after the msaa misuse cases");
}

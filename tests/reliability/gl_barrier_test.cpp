// What the GL backend asks of the driver between passes (issue 34, item 3): shader stores are
// incoherent in GL, so a pass that reads what an earlier shader stored needs glMemoryBarrier
// first, with the bits of the accesses that read it. The Vulkan backend's pass barrier covers
// device access only (ALL_COMMANDS, memory read and write); a pipeline that only reads storage
// (readonly buffers, as every raster pass of the renderer) makes no later barrier necessary.
// The calls are counted through the backend's stubs (hm/rhi_gl/gl_device.h); the expected bits
// are the GL specification's (section 7.13.2), not the backend's constants.
#include <catch2/catch.hpp>

#include <GL/glcorearb.h>

#include <algorithm>
#include <cstring>

#include "harness.h"
#include "hm/rhi_gl/gl_device.h"

using namespace hm;

namespace {

uint64_t barrier_calls() {
    for (const auto& [name, n] : gl::stubbed_calls())
        if (name == "glMemoryBarrier") return n;
    return 0;
}

}  // namespace

TEST_CASE("GL: a pass reading a dispatch's stores gets one device-side barrier, and a read-only pass causes none", "[gl][barrier]") {
    const auto& cfg = test::backend_under_test();
    REQUIRE(cfg.backend == rhi::Backend::GL);
    auto dev = test::make_device(cfg);
    rhi::Device& d = *dev;
    auto write = test::load_shader(d, "compute_write.comp");
    auto vs = test::load_shader(d, "storage_read.vert");
    auto fs = test::load_shader(d, "storage_read.frag");
    auto wl = d.create_bind_group_layout({.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute},
                                                      {.binding = 1,
                                                       .type = rhi::BindingType::StorageTexture,
                                                       .stages = rhi::kStageCompute,
                                                       .storage_format = rhi::Format::RGBA16F}},
                                          .name = "write"});
    auto rl = d.create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageFragment}}, .name = "read"});
    auto wp =
        d.create_compute_pipeline({.compute = write.get(), .layout = {.groups = {wl.get()}, .push_constant_size = 16}, .name = "write"});
    auto rp = d.create_graphics_pipeline({.vertex = vs.get(),
                                          .fragment = fs.get(),
                                          .layout = {.groups = {rl.get()}},
                                          .color_formats = {rhi::Format::RGBA8},
                                          .name = "read-only storage"});
    auto buf = d.create_buffer({.size = 256 * 4, .usage = rhi::kBufferStorage, .name = "data"});
    auto image =
        d.create_texture({.format = rhi::Format::RGBA16F, .width = 16, .height = 16, .usage = rhi::kTextureStorage, .name = "image"});
    auto target =
        d.create_texture({.format = rhi::Format::RGBA8, .width = 4, .height = 4, .usage = rhi::kTextureRenderTarget, .name = "target"});
    auto wg = d.create_bind_group(
        {.layout = wl.get(), .entries = {{.binding = 0, .buffer = buf.get()}, {.binding = 1, .texture = image.get()}}, .name = "write"});
    auto rg = d.create_bind_group({.layout = rl.get(), .entries = {{.binding = 0, .buffer = buf.get()}}, .name = "read"});

    // A dispatch stores data[i] = 2i + 1; two render passes read data[0..3] in their fragment
    // shader (the second loads the first's target).
    auto record = [&] {
        auto cmd = d.begin_commands();
        cmd->begin_compute_pass({.storage = {image.get()}, .name = "write"});
        cmd->set_pipeline(*wp);
        cmd->set_bind_group(0, *wg);
        const uint32_t size[4] = {16, 16, 0, 0};
        cmd->push_constants(size, sizeof(size));
        cmd->dispatch(2, 2);
        cmd->end_compute_pass();
        for (const rhi::LoadOp load : {rhi::LoadOp::Clear, rhi::LoadOp::Load}) {
            cmd->begin_render_pass({.colors = {{.texture = target.get(), .load = load}}, .name = "read"});
            cmd->set_pipeline(*rp);
            cmd->set_bind_group(0, *rg);
            cmd->draw(3);
            cmd->end_render_pass();
        }
        d.submit(*cmd);
    };

    // Really run: the passes see the dispatch's stores.
    record();
    const auto img = test::read_image(d, *target);
    for (uint32_t c = 0; c < 4; ++c) {
        INFO("channel " << c);
        CHECK(img.channel(1, 2, c) == Approx((2.0 * c + 1.0) / 255.0).margin(0.5 / 255.0));
    }
    test::require_no_messages(d, "after the passes");

    // Counted: the same list and a buffer readback, with the frame's entry points stubbed.
    gl::set_stubbed_frame_calls(d, true);
    record();
    const uint64_t after_passes = barrier_calls();
    const std::vector<uint32_t> pass_bits = gl::stubbed_barrier_bits();
    d.read_buffer(*buf, 0, 16);
    d.read_buffer(*buf, 0, 16);
    const uint64_t after_reads = barrier_calls();
    const std::vector<uint32_t> bits = gl::stubbed_barrier_bits();
    gl::set_stubbed_frame_calls(d, false);

    // One barrier, before the first render pass: the second follows a pipeline that stored nothing.
    CHECK(after_passes == 1);
    REQUIRE(!pass_bits.empty());
    CHECK((pass_bits[0] & GL_SHADER_STORAGE_BARRIER_BIT) != 0);
    // Device access only: no host-side kind (updates, pixel buffers, mapped buffers) in a pass.
    for (const uint32_t host :
         {GL_BUFFER_UPDATE_BARRIER_BIT, GL_TEXTURE_UPDATE_BARRIER_BIT, GL_PIXEL_BUFFER_BARRIER_BIT, GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT}) {
        INFO("host-side bit " << host);
        CHECK((pass_bits[0] & host) == 0);
    }
    // The readback gets its own barrier for a buffer read (glGetBufferSubData: BUFFER_UPDATE),
    // and the second readback none.
    CHECK(after_reads == 2);
    REQUIRE(bits.size() == 2);
    CHECK((bits[1] & GL_BUFFER_UPDATE_BARRIER_BIT) != 0);
}

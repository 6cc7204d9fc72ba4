// The grid micro benchmark: geometry, shaders and its form through the RHI.
#include "grid.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <GL/glcorearb.h>

#include "hm/rhi/device.h"
#include "hm/rhi/shader_compiler.h"
#include "hm/rhi_gl/gl_device.h"
#include "hm/scene/builtin_scenes.h"

namespace hm::bench {

const char* const kGridVertexVk = R"(#version 460
layout(location = 0) in vec3 a_pos;
layout(set = 0, binding = 0, std430) readonly buffer Instances { vec4 offsets[]; };
layout(push_constant, std140) uniform PC { mat4 view_proj; uvec4 draw; } pc;
layout(location = 0) out vec3 v_color;
void main() {
    vec4 o = offsets[pc.draw.x + uint(gl_InstanceIndex)];
    vec3 p = vec3(a_pos.xy * o.w + o.xy, o.z + a_pos.z * o.w * 0.25);
    gl_Position = pc.view_proj * vec4(p, 1.0);
    v_color = fract(o.xyz * 7.31 + a_pos * 0.5) * 0.8 + 0.2;
}
)";
const char* const kGridFragmentVk = R"(#version 460
layout(location = 0) in vec3 v_color;
layout(location = 0) out vec4 o_color;
void main() { o_color = vec4(v_color, 1.0); }
)";
const char* const kGridVertexGl = R"(#version 450 core
layout(location = 0) in vec3 a_pos;
layout(std430, binding = 0) readonly buffer Instances { vec4 offsets[]; };
uniform mat4 view_proj;
uniform uvec4 draw;
layout(location = 0) out vec3 v_color;
void main() {
    vec4 o = offsets[draw.x + uint(gl_InstanceID)];
    vec3 p = vec3(a_pos.xy * o.w + o.xy, o.z + a_pos.z * o.w * 0.25);
    gl_Position = view_proj * vec4(p, 1.0);
    v_color = fract(o.xyz * 7.31 + a_pos * 0.5) * 0.8 + 0.2;
}
)";
const char* const kGridFragmentGl = R"(#version 450 core
layout(location = 0) in vec3 v_color;
layout(location = 0) out vec4 o_color;
void main() { o_color = vec4(v_color, 1.0); }
)";

GridGeometry make_grid(uint32_t instances, uint32_t triangles_per_instance) {
    const scene::Scene s = scene::make_stress_scene(1, triangles_per_instance);
    const scene::Primitive& prim = s.meshes.at(0).primitives.at(0);
    GridGeometry g;
    float radius = 1e-6f;
    for (const auto& v : prim.vertices) {
        g.positions.insert(g.positions.end(), {v.position.x, v.position.y, v.position.z});
        radius = std::max(radius, std::sqrt(v.position.x * v.position.x + v.position.y * v.position.y + v.position.z * v.position.z));
    }
    g.indices = prim.indices;
    const uint32_t side = uint32_t(std::ceil(std::sqrt(double(instances))));
    const float cell = 2.0f / float(side);
    for (uint32_t i = 0; i < instances; ++i) {
        const float x = -1.0f + cell * (float(i % side) + 0.5f), y = -1.0f + cell * (float(i / side) + 0.5f);
        g.instance_data.insert(g.instance_data.end(), {x, y, 0.5f, 0.45f * cell / radius});
    }
    return g;
}

GridResult run_rhi_grid(const GridCase& c, rhi::Backend backend) {
    using namespace hm::rhi;
    using clock = std::chrono::steady_clock;
    const GridGeometry g = make_grid(c.instances, c.triangles);
    DeviceDesc dd = c.device;
    dd.backend = backend;
    auto dev = create_device(dd);
    GridResult r;
    r.device = dev->info().device_name;

    auto upload = [&](const void* data, size_t bytes, uint32_t usage, const char* name) {
        auto b = dev->create_buffer({.size = bytes, .usage = usage, .memory = Memory::GpuOnly, .name = name});
        dev->write_buffer(*b, 0, std::span(static_cast<const std::byte*>(data), bytes));
        return b;
    };
    auto vb = upload(g.positions.data(), g.positions.size() * 4, kBufferVertex, "grid vertices");
    auto ib = upload(g.indices.data(), g.indices.size() * 4, kBufferIndex, "grid indices");
    auto sb = upload(g.instance_data.data(), g.instance_data.size() * 4, kBufferStorage, "grid instances");
    auto color = dev->create_texture({.format = Format::RGBA8,
                                      .width = c.width,
                                      .height = c.height,
                                      .usage = kTextureRenderTarget | kTextureSampled,
                                      .name = "grid color"});
    auto depth = dev->create_texture(
        {.format = Format::D32F, .width = c.width, .height = c.height, .usage = kTextureRenderTarget, .name = "grid depth"});
    auto bgl = dev->create_bind_group_layout(
        {.entries = {{.binding = 0, .type = BindingType::StorageBuffer, .stages = kStageVertex}}, .name = "grid set 0"});
    auto bg = dev->create_bind_group({.layout = bgl.get(), .entries = {{.binding = 0, .buffer = sb.get()}}, .name = "grid"});
    auto compile = [&](const char* src, ShaderStage st, const char* name) {
        auto res = compile_glsl_source(src, st, name, {});
        if (!res.ok()) throw std::runtime_error(std::string(name) + ": " + res.error);
        return dev->create_shader({.stage = st, .spirv = res.spirv, .name = name});
    };
    auto vs = compile(kGridVertexVk, kStageVertex, "grid.vert");
    auto fs = compile(kGridFragmentVk, kStageFragment, "grid.frag");
    GraphicsPipelineDesc pd;
    pd.vertex = vs.get();
    pd.fragment = fs.get();
    pd.vertex_buffers = {{.stride = 12}};
    pd.attributes = {{.location = 0, .buffer = 0, .format = VertexFormat::Float3, .offset = 0}};
    pd.layout = {.groups = {bgl.get()}, .push_constant_size = 80};
    pd.depth = {.test = true, .write = true, .compare = CompareOp::Greater};
    pd.color_formats = {Format::RGBA8};
    pd.depth_format = Format::D32F;
    pd.name = "grid";
    auto pipe = dev->create_graphics_pipeline(pd);
    if (c.no_driver) {
        if (backend != Backend::GL) throw std::runtime_error("the no-driver grid is GL only");
        gl::set_stubbed_frame_calls(*dev, true);
    }

    const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    const uint32_t index_count = uint32_t(g.indices.size());
    r.draws = c.per_draw ? c.instances : 1;
    r.triangles = uint64_t(index_count / 3) * c.instances;
    for (uint32_t f = 0; f < c.warmup + c.frames; ++f) {
        const auto t0 = clock::now();
        auto cmd = dev->begin_commands();
        cmd->begin_timer("grid");
        cmd->begin_render_pass({.colors = {{.texture = color.get(), .clear = {0.1f, 0.1f, 0.1f, 1}}},
                                .depth = DepthAttachment{.texture = depth.get(), .clear = 0.0f},
                                .name = "grid"});
        cmd->set_pipeline(*pipe);
        cmd->set_bind_group(0, *bg);
        cmd->set_vertex_buffer(0, *vb);
        cmd->set_index_buffer(*ib, IndexType::U32);
        cmd->push_constants(identity, 64, 0);
        if (c.per_draw) {
            for (uint32_t i = 0; i < c.instances; ++i) {
                const uint32_t pc[4] = {i, 0, 0, 0};
                cmd->push_constants(pc, 16, 64);
                cmd->draw_indexed(index_count, 1, 0, 0, 0);
            }
        } else {
            const uint32_t pc[4] = {0, 0, 0, 0};
            cmd->push_constants(pc, 16, 64);
            cmd->draw_indexed(index_count, c.instances, 0, 0, 0);
        }
        cmd->end_render_pass();
        cmd->end_timer();
        const auto t_rec = clock::now();
        dev->submit(*cmd);
        const auto t1 = clock::now();
        dev->wait_idle();
        const auto timers = dev->timer_results();
        const auto t2 = clock::now();
        if (f < c.warmup) continue;
        r.cpu_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        r.record_ms.push_back(std::chrono::duration<double, std::milli>(t_rec - t0).count());
        r.frame_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
        r.gpu_ms.push_back(timers.empty() ? 0.0 : timers.front().ms);
        r.gpu_wall_clock = !timers.empty() && timers.front().source == TimerSource::WallClockFinish;
    }
    if (c.no_driver) {
        for (const auto& [name, n] : gl::stubbed_calls()) r.calls_per_frame.emplace_back(name, double(n) / (c.warmup + c.frames));
        gl::set_stubbed_frame_calls(*dev, false);
    }
    for (const auto& m : dev->take_messages()) std::fprintf(stderr, "rhi grid: message: %s\n", m.text.c_str());
    return r;
}

GridResult run_raw_stubs(const GridCase& c) {
    using clock = std::chrono::steady_clock;
    // The stubs are functions of the GL backend; no context is needed to call them.
    auto stub = [](const char* name) {
        void* p = gl::stub_proc_address(name);
        if (!p) throw std::runtime_error(std::string("the GL backend has no stub for ") + name);
        return p;
    };
    const auto bind_framebuffer = reinterpret_cast<PFNGLBINDFRAMEBUFFERPROC>(stub("glBindFramebuffer"));
    const auto clear = reinterpret_cast<PFNGLCLEARNAMEDFRAMEBUFFERFVPROC>(stub("glClearNamedFramebufferfv"));
    const auto use_program = reinterpret_cast<PFNGLUSEPROGRAMPROC>(stub("glUseProgram"));
    const auto bind_vao = reinterpret_cast<PFNGLBINDVERTEXARRAYPROC>(stub("glBindVertexArray"));
    const auto bind_range = reinterpret_cast<PFNGLBINDBUFFERRANGEPROC>(stub("glBindBufferRange"));
    const auto matrix = reinterpret_cast<PFNGLPROGRAMUNIFORMMATRIX4FVPROC>(stub("glProgramUniformMatrix4fv"));
    const auto uniform = reinterpret_cast<PFNGLPROGRAMUNIFORM4UIVPROC>(stub("glProgramUniform4uiv"));
    const auto draw =
        reinterpret_cast<PFNGLDRAWELEMENTSINSTANCEDBASEVERTEXBASEINSTANCEPROC>(stub("glDrawElementsInstancedBaseVertexBaseInstance"));
    const GridGeometry g = make_grid(1, c.triangles);
    const auto index_count = GLsizei(g.indices.size());
    const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, clear_color[4] = {0.1f, 0.1f, 0.1f, 1};
    GridResult r;
    r.device = "GL entry-point stubs (no driver)";
    r.draws = c.per_draw ? c.instances : 1;
    r.triangles = uint64_t(index_count / 3) * c.instances;
    const GLuint program = 1, fbo = 1;
    for (uint32_t f = 0; f < c.warmup + c.frames; ++f) {
        const auto t0 = clock::now();
        bind_framebuffer(GL_FRAMEBUFFER, fbo);
        clear(fbo, GL_COLOR, 0, clear_color);
        use_program(program);
        bind_vao(1);
        bind_range(GL_SHADER_STORAGE_BUFFER, 0, 1, 0, 16);
        matrix(program, 0, 1, GL_FALSE, identity);
        for (uint32_t i = 0; i < c.instances; ++i) {
            const GLuint pc[4] = {i, 0, 0, 0};
            uniform(program, 1, 1, pc);
            draw(GL_TRIANGLES, index_count, GL_UNSIGNED_INT, nullptr, 1, 0, 0);
        }
        const auto t1 = clock::now();
        if (f < c.warmup) continue;
        const double ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
        r.cpu_ms.push_back(ms);
        r.frame_ms.push_back(ms);
        r.gpu_ms.push_back(0.0);
    }
    return r;
}

}  // namespace hm::bench

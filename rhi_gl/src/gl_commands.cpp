#include "gl_commands.h"

#include <chrono>
#include <cstring>

#include "gl_device_impl.h"
#include "gl_resources.h"

namespace hm::gl {

namespace {

size_t bind_point(bool compute) { return compute ? 1 : 0; }

// Fixed-function state of a graphics pipeline. Applied lazily at the first draw after a
// pipeline change or a pass begin (clears change the colour and depth masks).
void apply_graphics_state(const GlApi& gl, const GlPipeline& p) {
    const rhi::GraphicsPipelineDesc& d = p.graphics();
    if (d.depth.test) gl.Enable(GL_DEPTH_TEST); else gl.Disable(GL_DEPTH_TEST);
    gl.DepthFunc(gl_compare(d.depth.compare));
    gl.DepthMask(d.depth.write ? GL_TRUE : GL_FALSE);
    if (d.depth.bias_constant != 0.0f || d.depth.bias_slope != 0.0f) {
        gl.Enable(GL_POLYGON_OFFSET_FILL);
        // Vulkan's depthBiasConstantFactor and GL's units both scale the depth format's
        // minimum resolvable difference; drivers may round differently.
        gl.PolygonOffset(d.depth.bias_slope, d.depth.bias_constant);
    } else {
        gl.Disable(GL_POLYGON_OFFSET_FILL);
    }
    if (d.depth.clamp) gl.Enable(GL_DEPTH_CLAMP); else gl.Disable(GL_DEPTH_CLAMP);
    if (d.cull == rhi::CullMode::None) {
        gl.Disable(GL_CULL_FACE);
    } else {
        gl.Enable(GL_CULL_FACE);
        gl.CullFace(d.cull == rhi::CullMode::Front ? GL_FRONT : GL_BACK);
    }
    // With the shared clip convention (Y flip in the projection, glClipControl LOWER_LEFT and
    // no readback flip) GL sees every triangle mirrored relative to Vulkan, so the winding
    // that Vulkan calls counter-clockwise is GL's clockwise (PLATFORM.md, parity rule 2).
    gl.FrontFace(d.front_face == rhi::FrontFace::CounterClockwise ? GL_CW : GL_CCW);
    for (uint32_t i = 0; i < d.color_formats.size(); ++i) {
        const rhi::BlendState b = d.blend.empty() ? rhi::BlendState{} : d.blend[i];
        if (b.enable) gl.Enablei(GL_BLEND, i); else gl.Disablei(GL_BLEND, i);
        gl.BlendFuncSeparatei(i, gl_blend_factor(b.src_color), gl_blend_factor(b.dst_color),
                              gl_blend_factor(b.src_alpha), gl_blend_factor(b.dst_alpha));
        gl.BlendEquationSeparatei(i, gl_blend_op(b.color_op), gl_blend_op(b.alpha_op));
        gl.ColorMaski(i, (b.write_mask & 1) != 0, (b.write_mask & 2) != 0, (b.write_mask & 4) != 0,
                      (b.write_mask & 8) != 0);
    }
    gl.BindVertexArray(p.vao());
}

}  // namespace

const GlPipeline& ReplayState::use(const GlApi& gl, bool compute) {
    pipeline = pipelines[bind_point(compute)];
    if (program != pipeline->program()) {
        gl.UseProgram(pipeline->program());
        program = pipeline->program();
    }
    return *pipeline;
}

void bind_resources(GlDevice& device, const GlApi& gl, ReplayState& s, uint32_t first_instance) {
    const GlPipeline& p = *s.pipeline;
    const auto& groups = s.groups[bind_point(p.is_compute())];
    for (uint32_t set = 0; set < p.layout().groups.size(); ++set) {
        const GlBindGroup* g = groups[set];
        if (!g || !p.layout().groups[set]) continue;
        const std::vector<uint32_t>& slots = p.set_slots(set);
        const auto& res = g->resolved();
        for (size_t j = 0; j < res.size() && j < slots.size(); ++j) {
            const GlBindGroup::Resolved& r = res[j];
            const GLuint slot = slots[j];
            switch (r.type) {
                case rhi::BindingType::UniformBuffer:
                    gl.BindBufferRange(GL_UNIFORM_BUFFER, slot, r.buffer, r.offset, r.size);
                    break;
                case rhi::BindingType::StorageBuffer:
                    gl.BindBufferRange(GL_SHADER_STORAGE_BUFFER, slot, r.buffer, r.offset, r.size);
                    break;
                case rhi::BindingType::SampledTexture:
                    gl.BindTextureUnit(slot, r.texture);
                    gl.BindSampler(slot, r.sampler);
                    break;
                case rhi::BindingType::StorageTexture:
                    gl.BindImageTexture(slot, r.texture, r.mip, r.layered, 0, GL_READ_WRITE, r.image_format);
                    break;
            }
        }
    }
    if (p.layout().push_constant_size > 0) {
        PushConstantRing& ring = device.push_ring();
        if (s.push_dirty) {
            s.push_offset = ring.push(s.push.data(), s.push.size());
            s.push_dirty = false;
        }
        gl.BindBufferRange(GL_UNIFORM_BUFFER, p.slots().push_constant_ubo, ring.buffer(), s.push_offset,
                           ring.slice_size());
    }
    if (p.base_instance_location() >= 0)
        gl.ProgramUniform1i(p.program(), p.base_instance_location(), static_cast<GLint>(first_instance));
    if (p.writes_storage()) device.note_storage_writes();
}

// ---- recording ----------------------------------------------------------------------------------
GlCommandList::GlCommandList(GlDevice& device) : rhi::CommandList(device), device_(device) {}

void GlCommandList::do_begin_render_pass(const rhi::RenderPassDesc& desc) {
    const rhi::Texture& first = desc.colors.empty() ? *desc.depth->texture : *desc.colors[0].texture;
    const uint32_t mip = desc.colors.empty() ? 0 : desc.colors[0].mip;
    const uint32_t w = first.width(mip), h = first.height(mip);
    compute_pass_ = false;
    record("begin_render_pass", [desc, w, h](GlDevice& device, const GlApi& gl, ReplayState& s) {
        // Earlier compute or storage writes must be visible to this pass (the RHI orders all
        // memory between passes).
        device.barrier_if_needed();
        std::vector<FramebufferAttachment> colors;
        for (const rhi::ColorAttachment& c : desc.colors)
            colors.push_back({static_cast<const GlTexture*>(c.texture), c.mip, c.layer});
        FramebufferAttachment depth;
        if (desc.depth) depth = {static_cast<const GlTexture*>(desc.depth->texture), 0, desc.depth->layer};
        s.fbo = device.framebuffer(colors, desc.depth ? &depth : nullptr);
        gl.BindFramebuffer(GL_FRAMEBUFFER, s.fbo);
        s.labelled_pass = !desc.name.empty();
        if (s.labelled_pass) gl.PushDebugGroup(GL_DEBUG_SOURCE_APPLICATION, 0, -1, desc.name.c_str());
        gl.ViewportIndexedf(0, 0.0f, 0.0f, static_cast<float>(w), static_cast<float>(h));
        gl.Scissor(0, 0, static_cast<GLsizei>(w), static_cast<GLsizei>(h));  // clears obey the scissor

        std::vector<GLenum> discard;
        s.invalidate_at_end.clear();
        for (uint32_t i = 0; i < desc.colors.size(); ++i) {
            const rhi::ColorAttachment& c = desc.colors[i];
            if (c.load == rhi::LoadOp::Clear) {
                gl.ColorMaski(i, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
                if (static_cast<const GlTexture*>(c.texture)->format().integer) {
                    const GLuint v[4] = {static_cast<GLuint>(c.clear[0]), static_cast<GLuint>(c.clear[1]),
                                         static_cast<GLuint>(c.clear[2]), static_cast<GLuint>(c.clear[3])};
                    gl.ClearNamedFramebufferuiv(s.fbo, GL_COLOR, static_cast<GLint>(i), v);
                } else {
                    gl.ClearNamedFramebufferfv(s.fbo, GL_COLOR, static_cast<GLint>(i), c.clear.data());
                }
            } else if (c.load == rhi::LoadOp::DontCare) {
                discard.push_back(GL_COLOR_ATTACHMENT0 + i);
            }
            if (c.store == rhi::StoreOp::DontCare) s.invalidate_at_end.push_back(GL_COLOR_ATTACHMENT0 + i);
        }
        if (desc.depth) {
            if (desc.depth->load == rhi::LoadOp::Clear) {
                gl.DepthMask(GL_TRUE);
                // Reverse-Z: the value is used as given (0 = far by default).
                gl.ClearNamedFramebufferfv(s.fbo, GL_DEPTH, 0, &desc.depth->clear);
            } else if (desc.depth->load == rhi::LoadOp::DontCare) {
                discard.push_back(GL_DEPTH_ATTACHMENT);
            }
            if (desc.depth->store == rhi::StoreOp::DontCare) s.invalidate_at_end.push_back(GL_DEPTH_ATTACHMENT);
        }
        if (!discard.empty())
            gl.InvalidateNamedFramebufferData(s.fbo, static_cast<GLsizei>(discard.size()), discard.data());
        s.applied = nullptr;  // the clears changed masks
    });
}

void GlCommandList::do_end_render_pass() {
    record("end_render_pass", [](GlDevice&, const GlApi& gl, ReplayState& s) {
        if (!s.invalidate_at_end.empty())
            gl.InvalidateNamedFramebufferData(s.fbo, static_cast<GLsizei>(s.invalidate_at_end.size()),
                                              s.invalidate_at_end.data());
        if (s.labelled_pass) gl.PopDebugGroup();
        s.labelled_pass = false;
    });
}

void GlCommandList::do_begin_compute_pass(const rhi::ComputePassDesc& desc) {
    compute_pass_ = true;
    record("begin_compute_pass", [name = desc.name](GlDevice& device, const GlApi& gl, ReplayState& s) {
        device.barrier_if_needed();
        s.labelled_pass = !name.empty();
        if (s.labelled_pass) gl.PushDebugGroup(GL_DEBUG_SOURCE_APPLICATION, 0, -1, name.c_str());
    });
}

void GlCommandList::do_end_compute_pass() {
    record("end_compute_pass", [](GlDevice&, const GlApi& gl, ReplayState& s) {
        if (s.labelled_pass) gl.PopDebugGroup();
        s.labelled_pass = false;
    });
}

void GlCommandList::do_set_viewport(float x, float y, float width, float height) {
    // Vulkan and GL rows coincide in this setup (row 0 = y 0), so the rectangle maps as is.
    record("set_viewport", [=](GlDevice&, const GlApi& gl, ReplayState&) { gl.ViewportIndexedf(0, x, y, width, height); });
}

void GlCommandList::do_set_scissor(int32_t x, int32_t y, uint32_t width, uint32_t height) {
    record("set_scissor", [=](GlDevice&, const GlApi& gl, ReplayState&) {
        gl.Scissor(x, y, static_cast<GLsizei>(width), static_cast<GLsizei>(height));
    });
}

void GlCommandList::do_set_pipeline(const rhi::Pipeline& pipeline) {
    const auto& p = static_cast<const GlPipeline&>(pipeline);
    record("set_pipeline", [&p](GlDevice&, const GlApi&, ReplayState& s) { s.pipelines[bind_point(p.is_compute())] = &p; });
}

void GlCommandList::do_set_bind_group(uint32_t index, const rhi::BindGroup& group) {
    const auto* g = static_cast<const GlBindGroup*>(&group);
    const size_t point = bind_point(compute_pass_);
    record("set_bind_group", [=](GlDevice&, const GlApi&, ReplayState& s) { s.groups[point][index] = g; });
}

void GlCommandList::do_push_constants(const void* data, uint32_t size, uint32_t offset) {
    std::array<std::byte, rhi::kMaxPushConstantBytes> bytes{};
    std::memcpy(bytes.data(), data, size);
    record("push_constants", [=](GlDevice&, const GlApi&, ReplayState& s) {
        std::memcpy(s.push.data() + offset, bytes.data(), size);
        s.push_dirty = true;
    });
}

void GlCommandList::do_set_vertex_buffer(uint32_t slot, const rhi::Buffer& buffer, uint64_t offset) {
    const GLuint id = static_cast<const GlBuffer&>(buffer).id();
    record("set_vertex_buffer", [=](GlDevice&, const GlApi&, ReplayState& s) {
        s.vertex_buffers[slot] = {id, static_cast<GLintptr>(offset)};
    });
}

void GlCommandList::do_set_index_buffer(const rhi::Buffer& buffer, rhi::IndexType type, uint64_t offset) {
    const GLuint id = static_cast<const GlBuffer&>(buffer).id();
    record("set_index_buffer", [=](GlDevice&, const GlApi&, ReplayState& s) {
        s.index_buffer = id;
        s.index_type = type == rhi::IndexType::U16 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_INT;
        s.index_offset = offset;
    });
}

namespace {

void prepare_draw(GlDevice& device, const GlApi& gl, ReplayState& s, bool indexed, uint32_t first_instance) {
    const GlPipeline& p = s.use(gl, false);
    if (s.applied != &p) {
        apply_graphics_state(gl, p);
        s.applied = &p;
    }
    const auto& layouts = p.graphics().vertex_buffers;
    for (uint32_t i = 0; i < layouts.size(); ++i)
        gl.VertexArrayVertexBuffer(p.vao(), i, s.vertex_buffers[i].buffer, s.vertex_buffers[i].offset,
                                   static_cast<GLsizei>(layouts[i].stride));
    if (indexed) gl.VertexArrayElementBuffer(p.vao(), s.index_buffer);
    bind_resources(device, gl, s, first_instance);
}

}  // namespace

void GlCommandList::do_draw(uint32_t vertex_count, uint32_t instance_count, uint32_t first_vertex, uint32_t first_instance) {
    record("draw", [=](GlDevice& device, const GlApi& gl, ReplayState& s) {
        prepare_draw(device, gl, s, false, first_instance);
        gl.DrawArraysInstancedBaseInstance(s.pipeline->topology(), static_cast<GLint>(first_vertex),
                                           static_cast<GLsizei>(vertex_count), static_cast<GLsizei>(instance_count),
                                           first_instance);
    });
}

void GlCommandList::do_draw_indexed(uint32_t index_count, uint32_t instance_count, uint32_t first_index,
                                 int32_t vertex_offset, uint32_t first_instance) {
    record("draw_indexed", [=](GlDevice& device, const GlApi& gl, ReplayState& s) {
        prepare_draw(device, gl, s, true, first_instance);
        const uint64_t index_size = s.index_type == GL_UNSIGNED_SHORT ? 2 : 4;
        const auto* offset = reinterpret_cast<const void*>(static_cast<uintptr_t>(s.index_offset + first_index * index_size));
        gl.DrawElementsInstancedBaseVertexBaseInstance(s.pipeline->topology(), static_cast<GLsizei>(index_count),
                                                       s.index_type, offset, static_cast<GLsizei>(instance_count),
                                                       vertex_offset, first_instance);
    });
}

void GlCommandList::do_dispatch(uint32_t x, uint32_t y, uint32_t z) {
    record("dispatch", [=](GlDevice& device, const GlApi& gl, ReplayState& s) {
        // Dispatches in one pass see each other's writes, as the Vulkan backend's do.
        device.barrier_if_needed();
        s.use(gl, true);
        bind_resources(device, gl, s, 0);
        gl.DispatchCompute(x, y, z);
    });
}

void GlCommandList::do_begin_timer(const std::string& name) {
    record("begin_timer", [name](GlDevice& device, const GlApi& gl, ReplayState& s) {
        auto& timers = device.pending_timers();
        timers.push_back({name});
        s.open_timer = static_cast<int>(timers.size()) - 1;
        if (device.info().software) {
            // llvmpipe's timer queries under-report badly (PLATFORM.md): time the real work.
            gl.Finish();
            timers.back().start = std::chrono::steady_clock::now();
        } else {
            gl.CreateQueries(GL_TIMESTAMP, 2, timers.back().queries);
            gl.QueryCounter(timers.back().queries[0], GL_TIMESTAMP);
        }
    });
}

void GlCommandList::do_end_timer() {
    record("end_timer", [](GlDevice& device, const GlApi& gl, ReplayState& s) {
        auto& t = device.pending_timers()[static_cast<size_t>(s.open_timer)];
        if (device.info().software) {
            gl.Finish();
            t.end = std::chrono::steady_clock::now();
        } else {
            gl.QueryCounter(t.queries[1], GL_TIMESTAMP);
        }
        s.open_timer = -1;
    });
}

void GlCommandList::do_push_label(const std::string& name) {
    record("push_label", [name](GlDevice&, const GlApi& gl, ReplayState&) {
        gl.PushDebugGroup(GL_DEBUG_SOURCE_APPLICATION, 0, -1, name.c_str());
    });
}

void GlCommandList::do_pop_label() {
    record("pop_label", [](GlDevice&, const GlApi& gl, ReplayState&) { gl.PopDebugGroup(); });
}

void GlCommandList::execute() {
    const GlApi& gl = device_.gl();
    ReplayState s;
    for (const Command& c : commands_) {
        c.run(device_, gl, s);
        device_.check_errors(c.what);
    }
    commands_.clear();
}

}  // namespace hm::gl

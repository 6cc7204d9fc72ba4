#include "gl_commands.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <span>

#include "gl_device_impl.h"
#include "gl_resources.h"

namespace hm::gl {

namespace {

size_t bind_point(bool compute) { return compute ? 1 : 0; }

// Fixed-function state of a graphics pipeline. Applied lazily at the first draw after a
// pipeline change; `prev` (null: unknown) is the pipeline whose state GL holds, and only what
// differs from it is set, as a Vulkan pipeline bind changes only what differs. `masks_dirty`:
// a pass's clears have set the colour and depth write masks since.
void apply_graphics_state(const GlApi& gl, const GlPipeline& p, const GlPipeline* prev, bool masks_dirty) {
    const rhi::GraphicsPipelineDesc& d = p.graphics();
    const rhi::GraphicsPipelineDesc* o = prev ? &prev->graphics() : nullptr;
    if (!o || o->depth.test != d.depth.test) {
        if (d.depth.test)
            gl.Enable(GL_DEPTH_TEST);
        else
            gl.Disable(GL_DEPTH_TEST);
    }
    if (!o || o->depth.compare != d.depth.compare) gl.DepthFunc(gl_compare(d.depth.compare));
    if (!o || masks_dirty || o->depth.write != d.depth.write) gl.DepthMask(d.depth.write ? GL_TRUE : GL_FALSE);
    const bool bias = d.depth.bias_constant != 0.0f || d.depth.bias_slope != 0.0f;
    const bool had_bias = o && (o->depth.bias_constant != 0.0f || o->depth.bias_slope != 0.0f);
    if (!o || bias != had_bias) {
        if (bias)
            gl.Enable(GL_POLYGON_OFFSET_FILL);
        else
            gl.Disable(GL_POLYGON_OFFSET_FILL);
    }
    // Vulkan's depthBiasConstantFactor and GL's units both scale the depth format's minimum
    // resolvable difference; drivers may round differently.
    if (bias && (!had_bias || o->depth.bias_slope != d.depth.bias_slope || o->depth.bias_constant != d.depth.bias_constant))
        gl.PolygonOffset(d.depth.bias_slope, d.depth.bias_constant);
    if (!o || o->depth.clamp != d.depth.clamp) {
        if (d.depth.clamp)
            gl.Enable(GL_DEPTH_CLAMP);
        else
            gl.Disable(GL_DEPTH_CLAMP);
    }
    const bool cull = d.cull != rhi::CullMode::None, had_cull = o && o->cull != rhi::CullMode::None;
    if (!o || cull != had_cull) {
        if (cull)
            gl.Enable(GL_CULL_FACE);
        else
            gl.Disable(GL_CULL_FACE);
    }
    if (cull && (!had_cull || o->cull != d.cull)) gl.CullFace(d.cull == rhi::CullMode::Front ? GL_FRONT : GL_BACK);
    // With the shared clip convention (Y flip in the projection, glClipControl LOWER_LEFT and
    // no readback flip) GL sees every triangle mirrored relative to Vulkan, so the winding
    // that Vulkan calls counter-clockwise is GL's clockwise (PLATFORM.md, parity rule 2).
    if (!o || o->front_face != d.front_face) gl.FrontFace(d.front_face == rhi::FrontFace::CounterClockwise ? GL_CW : GL_CCW);
    for (uint32_t i = 0; i < d.color_formats.size(); ++i) {
        const rhi::BlendState b = d.blend.empty() ? rhi::BlendState{} : d.blend[i];
        const bool known = o && i < o->color_formats.size();
        const rhi::BlendState a = known && !o->blend.empty() ? o->blend[i] : rhi::BlendState{};
        if (!known || a.enable != b.enable) {
            if (b.enable)
                gl.Enablei(GL_BLEND, i);
            else
                gl.Disablei(GL_BLEND, i);
        }
        if (!known || a.src_color != b.src_color || a.dst_color != b.dst_color || a.src_alpha != b.src_alpha || a.dst_alpha != b.dst_alpha)
            gl.BlendFuncSeparatei(i, gl_blend_factor(b.src_color), gl_blend_factor(b.dst_color), gl_blend_factor(b.src_alpha),
                                  gl_blend_factor(b.dst_alpha));
        if (!known || a.color_op != b.color_op || a.alpha_op != b.alpha_op)
            gl.BlendEquationSeparatei(i, gl_blend_op(b.color_op), gl_blend_op(b.alpha_op));
        if (!known || masks_dirty || a.write_mask != b.write_mask)
            gl.ColorMaski(i, (b.write_mask & 1) != 0, (b.write_mask & 2) != 0, (b.write_mask & 4) != 0, (b.write_mask & 8) != 0);
    }
    if (!prev || prev->vao() != p.vao()) gl.BindVertexArray(p.vao());
}

}  // namespace

const char* op_name(Op op) {
    switch (op) {
#define HM_GL_OP_NAME(ret, name, params) \
    case Op::name: return #name;
        HM_RHI_COMMAND_LIST_COMMANDS(HM_GL_OP_NAME)
#undef HM_GL_OP_NAME
    }
    return "command";
}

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
    if (s.groups_for != &p) {
        // Another slot table: every group goes to its new slots (the slots that already hold an
        // entry are skipped below).
        s.bound_groups = {};
        s.groups_for = &p;
        s.groups_dirty = true;
    }
    for (uint32_t set = 0; s.groups_dirty && set < p.layout().groups.size(); ++set) {
        const GlBindGroup* g = groups[set];
        if (!g || !p.layout().groups[set] || s.bound_groups[set] == g) continue;
        s.bound_groups[set] = g;
        const std::vector<uint32_t>& slots = p.set_slots(set);
        const auto& res = g->resolved();
        for (size_t j = 0; j < res.size() && j < slots.size(); ++j) {
            if (!p.slot_used(set, j)) continue;
            const GlBindGroup::Resolved& r = res[j];
            const GLuint slot = slots[j];
            // True when `held` (if the slot is tracked) already holds `want`; else records it.
            auto held = [slot](auto& table, const auto& want) {
                if (slot >= table.size()) return false;
                if (table[slot] == want) return true;
                table[slot] = want;
                return false;
            };
            switch (r.type) {
                case rhi::BindingType::UniformBuffer:
                    if (!held(s.ubo_bound, ReplayState::Range{r.buffer, r.offset, r.size}))
                        gl.BindBufferRange(GL_UNIFORM_BUFFER, slot, r.buffer, r.offset, r.size);
                    break;
                case rhi::BindingType::StorageBuffer:
                    if (!held(s.ssbo_bound, ReplayState::Range{r.buffer, r.offset, r.size}))
                        gl.BindBufferRange(GL_SHADER_STORAGE_BUFFER, slot, r.buffer, r.offset, r.size);
                    break;
                case rhi::BindingType::SampledTexture:
                    if (r.handles) {  // a texture array: its handle buffer at an SSBO point
                        if (!held(s.ssbo_bound, ReplayState::Range{r.buffer, 0, r.size}))
                            gl.BindBufferRange(GL_SHADER_STORAGE_BUFFER, slot, r.buffer, 0, r.size);
                        break;
                    }
                    if (!held(s.texture_bound, r.texture)) gl.BindTextureUnit(slot, r.texture);
                    if (!held(s.sampler_bound, r.sampler)) gl.BindSampler(slot, r.sampler);
                    break;
                case rhi::BindingType::StorageTexture:
                    if (!held(s.image_bound, ReplayState::Image{r.texture, r.mip, r.layered, r.image_format}))
                        gl.BindImageTexture(slot, r.texture, r.mip, r.layered, 0, GL_READ_WRITE, r.image_format);
                    break;
            }
        }
    }
    s.groups_dirty = false;
    if (p.has_push_constants() && (s.push_first < s.push_end || s.push_synced != &p)) {
        if (s.push_synced == &p)
            p.sync_push_constants(gl, s.push.data(), s.push_first, s.push_end);
        else
            p.sync_push_constants(gl, s.push.data());
        s.push_synced = &p;
        s.push_first = rhi::kMaxPushConstantBytes;
        s.push_end = 0;
    }
    if (p.base_instance_location() >= 0 && (s.base_instance_program != p.program() || s.base_instance != GLint(first_instance))) {
        gl.ProgramUniform1i(p.program(), p.base_instance_location(), static_cast<GLint>(first_instance));
        s.base_instance_program = p.program();
        s.base_instance = GLint(first_instance);
    }
    if (p.writes_storage()) device.note_storage_writes();
}

// ---- recording ----------------------------------------------------------------------------------
GlCommandList::GlCommandList(GlDevice& device) : rhi::CommandList(device), device_(device), stream_(device.take_stream()) {}

GlCommandList::~GlCommandList() { device_.recycle_stream(std::move(stream_)); }

void GlCommandList::do_begin_render_pass(const rhi::RenderPassDesc& desc) {
    const rhi::Texture& first = desc.colors.empty() ? *desc.depth->texture : *desc.colors[0].texture;
    const uint32_t mip = desc.colors.empty() ? 0 : desc.colors[0].mip;
    compute_pass_ = false;
    stream_.render_passes.push_back({desc, first.width(mip), first.height(mip)});
    record(Op::begin_render_pass).index = {uint32_t(stream_.render_passes.size() - 1)};
}

void GlCommandList::do_end_render_pass() { record(Op::end_render_pass); }

void GlCommandList::do_begin_compute_pass(const rhi::ComputePassDesc& desc) {
    compute_pass_ = true;
    record(Op::begin_compute_pass).index = {name(desc.name)};
}

void GlCommandList::do_end_compute_pass() { record(Op::end_compute_pass); }

void GlCommandList::do_set_viewport(float x, float y, float width, float height) {
    record(Op::set_viewport).viewport = {x, y, width, height};
}

void GlCommandList::do_set_scissor(int32_t x, int32_t y, uint32_t width, uint32_t height) {
    record(Op::set_scissor).scissor = {x, y, width, height};
}

void GlCommandList::do_set_pipeline(const rhi::Pipeline& pipeline) {
    record(Op::set_pipeline).pipeline = &static_cast<const GlPipeline&>(pipeline);
}

void GlCommandList::do_set_bind_group(uint32_t index, const rhi::BindGroup& group) {
    record(Op::set_bind_group).group = {static_cast<const GlBindGroup*>(&group), uint32_t(bind_point(compute_pass_)), index};
}

void GlCommandList::do_push_constants(const void* data, uint32_t size, uint32_t offset) {
    // The validation layer keeps offset + size within kMaxPushConstantBytes (128), so both fit 16 bits.
    Command::Push& push = record(Op::push_constants).push;
    push.offset = uint16_t(offset);
    push.size = uint16_t(size);
    if (size == kInlinePushBytes) {  // the usual size: a copy the compiler inlines
        std::memcpy(push.bytes, data, kInlinePushBytes);
        return;
    }
    if (size < kInlinePushBytes) {
        std::memcpy(push.bytes, data, size);
        return;
    }
    push.at = uint32_t(stream_.push_bytes.size());
    stream_.push_bytes.resize(stream_.push_bytes.size() + size);
    std::memcpy(stream_.push_bytes.data() + push.at, data, size);
}

void GlCommandList::do_set_vertex_buffer(uint32_t slot, const rhi::Buffer& buffer, uint64_t offset) {
    record(Op::set_vertex_buffer).vertex = {offset, static_cast<const GlBuffer&>(buffer).id(), slot};
}

void GlCommandList::do_set_index_buffer(const rhi::Buffer& buffer, rhi::IndexType type, uint64_t offset) {
    record(Op::set_index_buffer).index_buffer = {offset, static_cast<const GlBuffer&>(buffer).id(),
                                                 GLenum(type == rhi::IndexType::U16 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_INT)};
}

void GlCommandList::do_draw(uint32_t vertex_count, uint32_t instance_count, uint32_t first_vertex, uint32_t first_instance) {
    record(Op::draw).draw = {vertex_count, instance_count, first_vertex, first_instance, 0};
}

void GlCommandList::do_draw_indexed(uint32_t index_count, uint32_t instance_count, uint32_t first_index, int32_t vertex_offset,
                                    uint32_t first_instance) {
    record(Op::draw_indexed).draw = {index_count, instance_count, first_index, first_instance, vertex_offset};
}

void GlCommandList::do_dispatch(uint32_t x, uint32_t y, uint32_t z) { record(Op::dispatch).dispatch = {x, y, z}; }

void GlCommandList::do_draw_indirect(const rhi::Buffer& args, uint64_t offset, uint32_t draw_count, uint32_t stride) {
    record_indirect(Op::draw_indirect,
                    {.offset = offset, .buffer = static_cast<const GlBuffer&>(args).id(), .draw_count = draw_count, .stride = stride});
}

void GlCommandList::do_draw_indexed_indirect(const rhi::Buffer& args, uint64_t offset, uint32_t draw_count, uint32_t stride) {
    record_indirect(Op::draw_indexed_indirect,
                    {.offset = offset, .buffer = static_cast<const GlBuffer&>(args).id(), .draw_count = draw_count, .stride = stride});
}

void GlCommandList::do_draw_indexed_indirect_count(const rhi::Buffer& args, uint64_t offset, const rhi::Buffer& count,
                                                   uint64_t count_offset, uint32_t max_draws, uint32_t stride) {
    record_indirect(Op::draw_indexed_indirect_count, {.offset = offset,
                                                      .count_offset = count_offset,
                                                      .buffer = static_cast<const GlBuffer&>(args).id(),
                                                      .count_buffer = static_cast<const GlBuffer&>(count).id(),
                                                      .draw_count = max_draws,
                                                      .stride = stride});
}

void GlCommandList::do_dispatch_indirect(const rhi::Buffer& args, uint64_t offset) {
    record_indirect(Op::dispatch_indirect, {.offset = offset, .buffer = static_cast<const GlBuffer&>(args).id()});
}

void GlCommandList::do_begin_timer(const std::string& text) { record(Op::begin_timer).index = {name(text)}; }

void GlCommandList::do_end_timer() { record(Op::end_timer); }

void GlCommandList::do_push_label(const std::string& text) { record(Op::push_label).index = {name(text)}; }

void GlCommandList::do_pop_label() { record(Op::pop_label); }

void GlCommandList::do_read_texture(const rhi::Texture& texture, uint32_t mip, uint32_t layer) {
    record(Op::read_texture).read = {&static_cast<const GlTexture&>(texture), mip, layer};
}

// ---- replay -------------------------------------------------------------------------------------
namespace {

void replay_begin_render_pass(GlDevice& device, const GlApi& gl, ReplayState& s, const CommandStream::RenderPass& pass) {
    const rhi::RenderPassDesc& desc = pass.desc;
    // Earlier compute or storage writes must be visible to this pass (the RHI orders all
    // memory between passes).
    device.barrier_if_needed(kPassReads);
    std::array<FramebufferAttachment, rhi::kMaxColorAttachments> colors{};
    for (size_t i = 0; i < desc.colors.size(); ++i) {
        const rhi::ColorAttachment& c = desc.colors[i];
        colors[i] = {static_cast<const GlTexture*>(c.texture), c.mip, c.layer};
    }
    FramebufferAttachment depth;
    if (desc.depth) depth = {static_cast<const GlTexture*>(desc.depth->texture), 0, desc.depth->layer};
    s.fbo = device.framebuffer(std::span(colors.data(), desc.colors.size()), desc.depth ? &depth : nullptr);
    gl.BindFramebuffer(GL_FRAMEBUFFER, s.fbo);
    s.labelled_pass = !desc.name.empty() && !s.inside_label(desc.name);
    if (s.labelled_pass) gl.PushDebugGroup(GL_DEBUG_SOURCE_APPLICATION, 0, -1, desc.name.c_str());
    const auto w = static_cast<GLsizei>(pass.width), h = static_cast<GLsizei>(pass.height);
    gl.ViewportIndexedf(0, 0.0f, 0.0f, static_cast<float>(w), static_cast<float>(h));
    gl.Scissor(0, 0, w, h);  // clears obey the scissor

    std::array<GLenum, rhi::kMaxColorAttachments + 1> discard{};
    GLsizei discards = 0;
    s.invalidate_at_end.clear();
    for (uint32_t i = 0; i < desc.colors.size(); ++i) {
        const rhi::ColorAttachment& c = desc.colors[i];
        if (c.load == rhi::LoadOp::Clear) {
            gl.ColorMaski(i, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
            if (static_cast<const GlTexture*>(c.texture)->format().integer) {
                const GLuint v[4] = {static_cast<GLuint>(c.clear[0]), static_cast<GLuint>(c.clear[1]), static_cast<GLuint>(c.clear[2]),
                                     static_cast<GLuint>(c.clear[3])};
                gl.ClearNamedFramebufferuiv(s.fbo, GL_COLOR, static_cast<GLint>(i), v);
            } else {
                gl.ClearNamedFramebufferfv(s.fbo, GL_COLOR, static_cast<GLint>(i), c.clear.data());
            }
        } else if (c.load == rhi::LoadOp::DontCare) {
            discard[discards++] = GL_COLOR_ATTACHMENT0 + i;
        }
        if (c.store == rhi::StoreOp::DontCare) s.invalidate_at_end.push_back(GL_COLOR_ATTACHMENT0 + i);
    }
    if (desc.depth) {
        if (desc.depth->load == rhi::LoadOp::Clear) {
            gl.DepthMask(GL_TRUE);
            // Reverse-Z: the value is used as given (0 = far by default).
            gl.ClearNamedFramebufferfv(s.fbo, GL_DEPTH, 0, &desc.depth->clear);
        } else if (desc.depth->load == rhi::LoadOp::DontCare) {
            discard[discards++] = GL_DEPTH_ATTACHMENT;
        }
        if (desc.depth->store == rhi::StoreOp::DontCare) s.invalidate_at_end.push_back(GL_DEPTH_ATTACHMENT);
    }
    if (discards) gl.InvalidateNamedFramebufferData(s.fbo, discards, discard.data());
    s.masks_dirty = true;  // the clears set the write masks
    s.forget_bindings();
    s.pass = &pass;
}

// The pass's resolves (RenderPassDesc colour and depth resolve targets): one blit per target,
// from a framebuffer of the multisampled attachment alone. A multisampled-to-single-sample blit
// averages colour; for depth the GL spec leaves the choice to the driver (the conformance suite
// checks the RHI's sample-0 rule). The scissor would clip a blit; the whole area resolves.
void replay_resolves(GlDevice& device, const GlApi& gl, const CommandStream::RenderPass& pass) {
    const rhi::RenderPassDesc& desc = pass.desc;
    const bool depth_resolve = desc.depth && desc.depth->resolve;
    if (!depth_resolve && std::none_of(desc.colors.begin(), desc.colors.end(), [](const auto& c) { return c.resolve; })) return;
    const auto w = static_cast<GLint>(pass.width), h = static_cast<GLint>(pass.height);
    gl.Disable(GL_SCISSOR_TEST);
    for (const rhi::ColorAttachment& c : desc.colors) {
        if (!c.resolve) continue;
        const FramebufferAttachment src{static_cast<const GlTexture*>(c.texture), c.mip, c.layer};
        const FramebufferAttachment dst{static_cast<const GlTexture*>(c.resolve), 0, 0};
        const GLuint from = device.framebuffer(std::span(&src, 1), nullptr), to = device.framebuffer(std::span(&dst, 1), nullptr);
        gl.BlitNamedFramebuffer(from, to, 0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    if (depth_resolve) {
        const FramebufferAttachment src{static_cast<const GlTexture*>(desc.depth->texture), 0, desc.depth->layer};
        const FramebufferAttachment dst{static_cast<const GlTexture*>(desc.depth->resolve), 0, 0};
        const GLuint from = device.framebuffer({}, &src), to = device.framebuffer({}, &dst);
        gl.BlitNamedFramebuffer(from, to, 0, 0, w, h, 0, 0, w, h, GL_DEPTH_BUFFER_BIT, GL_NEAREST);
    }
    gl.Enable(GL_SCISSOR_TEST);
}

void prepare_draw(GlDevice& device, const GlApi& gl, ReplayState& s, uint32_t first_instance) {
    const GlPipeline& p = s.use(gl, false);
    if (s.applied != &p || s.masks_dirty) {
        apply_graphics_state(gl, p, s.applied, s.masks_dirty);
        s.applied = &p;
        s.masks_dirty = false;
    }
    if (s.vertex_dirty || s.vertex_for != &p) {
        const auto& layouts = p.graphics().vertex_buffers;
        for (uint32_t i = 0; i < layouts.size(); ++i)
            gl.VertexArrayVertexBuffer(p.vao(), i, s.vertex_buffers[i].buffer, s.vertex_buffers[i].offset,
                                       static_cast<GLsizei>(layouts[i].stride));
        // For non-indexed draws too, so that the VAO holds all of the recorded state.
        gl.VertexArrayElementBuffer(p.vao(), s.index_buffer);
        s.vertex_for = &p;
        s.vertex_dirty = false;
    }
    bind_resources(device, gl, s, first_instance);
}

}  // namespace

void GlCommandList::run(const Command& c, ReplayState& s) {
    GlDevice& device = device_;
    const GlApi& gl = device.gl();
    switch (c.op) {
        case Op::begin_render_pass: replay_begin_render_pass(device, gl, s, stream_.render_passes[c.index.at]); break;
        case Op::end_render_pass:
            if (s.pass) replay_resolves(device, gl, *s.pass);
            s.pass = nullptr;
            if (!s.invalidate_at_end.empty())
                gl.InvalidateNamedFramebufferData(s.fbo, static_cast<GLsizei>(s.invalidate_at_end.size()), s.invalidate_at_end.data());
            [[fallthrough]];
        case Op::end_compute_pass:
            if (s.labelled_pass) gl.PopDebugGroup();
            s.labelled_pass = false;
            break;
        case Op::begin_compute_pass: {
            device.barrier_if_needed(kPassReads);
            const std::string& name = stream_.names[c.index.at];
            s.labelled_pass = !name.empty() && !s.inside_label(name);
            if (s.labelled_pass) gl.PushDebugGroup(GL_DEBUG_SOURCE_APPLICATION, 0, -1, name.c_str());
            s.forget_bindings();
            break;
        }
        case Op::set_viewport:
            // Vulkan and GL rows coincide in this setup (row 0 = y 0), so the rectangle maps as is.
            gl.ViewportIndexedf(0, c.viewport.x, c.viewport.y, c.viewport.w, c.viewport.h);
            break;
        case Op::set_scissor:
            gl.Scissor(c.scissor.x, c.scissor.y, static_cast<GLsizei>(c.scissor.w), static_cast<GLsizei>(c.scissor.h));
            break;
        case Op::set_pipeline: s.pipelines[bind_point(c.pipeline->is_compute())] = c.pipeline; break;
        case Op::set_bind_group:
            s.groups[c.group.point][c.group.index] = c.group.group;
            s.groups_dirty = true;
            break;
        case Op::push_constants: {
            const Command::Push& p = c.push;
            if (p.size == kInlinePushBytes)  // the usual size: a copy the compiler inlines
                std::memcpy(s.push.data() + p.offset, p.bytes, kInlinePushBytes);
            else
                std::memcpy(s.push.data() + p.offset, p.data(stream_.push_bytes), p.size);
            s.push_first = std::min<uint32_t>(s.push_first, p.offset);
            s.push_end = std::max<uint32_t>(s.push_end, p.offset + p.size);
            break;
        }
        case Op::set_vertex_buffer:
            s.vertex_buffers[c.vertex.slot] = {c.vertex.buffer, static_cast<GLintptr>(c.vertex.offset)};
            s.vertex_dirty = true;
            break;
        case Op::set_index_buffer:
            s.index_buffer = c.index_buffer.buffer;
            s.index_type = c.index_buffer.type;
            s.index_offset = c.index_buffer.offset;
            s.vertex_dirty = true;
            break;
        case Op::draw: {
            const Command::Draw& d = c.draw;
            prepare_draw(device, gl, s, d.first_instance);
            gl.DrawArraysInstancedBaseInstance(s.pipeline->topology(), static_cast<GLint>(d.first), static_cast<GLsizei>(d.count),
                                               static_cast<GLsizei>(d.instances), d.first_instance);
            break;
        }
        case Op::draw_indexed: {
            const Command::Draw& d = c.draw;
            prepare_draw(device, gl, s, d.first_instance);
            const uint64_t index_size = s.index_type == GL_UNSIGNED_SHORT ? 2 : 4;
            const auto* offset = reinterpret_cast<const void*>(static_cast<uintptr_t>(s.index_offset + d.first * index_size));
            gl.DrawElementsInstancedBaseVertexBaseInstance(s.pipeline->topology(), static_cast<GLsizei>(d.count), s.index_type, offset,
                                                           static_cast<GLsizei>(d.instances), d.vertex_offset, d.first_instance);
            break;
        }
        case Op::dispatch:
            // Dispatches in one pass see each other's writes, as the Vulkan backend's do.
            device.barrier_if_needed(kPassReads);
            s.use(gl, true);
            bind_resources(device, gl, s, 0);
            gl.DispatchCompute(c.dispatch.x, c.dispatch.y, c.dispatch.z);
            break;
        case Op::draw_indirect:
        case Op::draw_indexed_indirect:
        case Op::draw_indexed_indirect_count: {
            const CommandStream::Indirect& d = stream_.indirect[c.index.at];
            // first_instance comes from the buffer (gl_BaseInstance); the uniform fallback of a
            // driver without draw parameters reads 0 (DeviceInfo::indirect_first_instance).
            prepare_draw(device, gl, s, 0);
            if (s.draw_indirect_buffer != d.buffer) {
                gl.BindBuffer(GL_DRAW_INDIRECT_BUFFER, d.buffer);
                s.draw_indirect_buffer = d.buffer;
            }
            const auto* at = reinterpret_cast<const void*>(static_cast<uintptr_t>(d.offset));
            const auto count = static_cast<GLsizei>(d.draw_count), stride = static_cast<GLsizei>(d.stride);
            if (c.op == Op::draw_indirect) {
                gl.MultiDrawArraysIndirect(s.pipeline->topology(), at, count, stride);
                break;
            }
            // GL reads first_index from the start of the element buffer: the validation layer
            // requires set_index_buffer's offset to be 0 for indexed indirect draws.
            if (c.op == Op::draw_indexed_indirect) {
                gl.MultiDrawElementsIndirect(s.pipeline->topology(), s.index_type, at, count, stride);
            } else {
                if (s.parameter_buffer != d.count_buffer) {
                    gl.BindBuffer(GL_PARAMETER_BUFFER, d.count_buffer);
                    s.parameter_buffer = d.count_buffer;
                }
                gl.MultiDrawElementsIndirectCount(s.pipeline->topology(), s.index_type, at, static_cast<GLintptr>(d.count_offset), count,
                                                  stride);
            }
            break;
        }
        case Op::dispatch_indirect: {
            const CommandStream::Indirect& d = stream_.indirect[c.index.at];
            device.barrier_if_needed(kPassReads);  // an earlier dispatch may have written the arguments
            s.use(gl, true);
            bind_resources(device, gl, s, 0);
            if (s.dispatch_indirect_buffer != d.buffer) {
                gl.BindBuffer(GL_DISPATCH_INDIRECT_BUFFER, d.buffer);
                s.dispatch_indirect_buffer = d.buffer;
            }
            gl.DispatchComputeIndirect(static_cast<GLintptr>(d.offset));
            break;
        }
        case Op::begin_timer: {
            auto& timers = device.pending_timers();
            timers.push_back({stream_.names[c.index.at]});
            s.open_timer = static_cast<int>(timers.size()) - 1;
            if (device.info().software) {
                // llvmpipe's timer queries under-report badly (PLATFORM.md): time the real work.
                gl.Finish();
                timers.back().start = std::chrono::steady_clock::now();
            } else {
                gl.CreateQueries(GL_TIMESTAMP, 2, timers.back().queries);
                gl.QueryCounter(timers.back().queries[0], GL_TIMESTAMP);
            }
            break;
        }
        case Op::end_timer: {
            auto& t = device.pending_timers()[static_cast<size_t>(s.open_timer)];
            if (device.info().software) {
                gl.Finish();
                t.end = std::chrono::steady_clock::now();
            } else {
                gl.QueryCounter(t.queries[1], GL_TIMESTAMP);
            }
            s.open_timer = -1;
            break;
        }
        case Op::push_label:
            if (s.label_depth < s.labels.size()) s.labels[s.label_depth] = &stream_.names[c.index.at];
            ++s.label_depth;
            gl.PushDebugGroup(GL_DEBUG_SOURCE_APPLICATION, 0, -1, stream_.names[c.index.at].c_str());
            break;
        case Op::pop_label:
            if (s.label_depth > 0) --s.label_depth;
            gl.PopDebugGroup();
            break;
        case Op::read_texture: device.read_into_buffer(*c.read.texture, c.read.mip, c.read.layer); break;
    }
}

void GlCommandList::execute() {
    ReplayState s;
    if (device_.validating()) {
        for (const Command& c : stream_.commands) {
            run(c, s);
            device_.check_errors(op_name(c.op));
        }
    } else {
        for (const Command& c : stream_.commands) run(c, s);
    }
    stream_.clear();
}

}  // namespace hm::gl

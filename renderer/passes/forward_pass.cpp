#include "forward_pass.h"

namespace hm::renderer {

ForwardPass::ForwardPass(PassServices s) : s_(s) {
    shadow_sampler_ = s_.device.create_sampler({.min_filter = rhi::Filter::Linear,
                                                .mag_filter = rhi::Filter::Linear,
                                                .mip_filter = rhi::Filter::Nearest,
                                                .wrap_u = rhi::Wrap::ClampToEdge,
                                                .wrap_v = rhi::Wrap::ClampToEdge,
                                                .wrap_w = rhi::Wrap::ClampToEdge,
                                                .max_lod = 0.0f,
                                                .compare = rhi::CompareOp::GreaterOrEqual,
                                                .name = "shadow compare"});
    no_shadow_ = s_.device.create_texture({.type = rhi::TextureType::Tex2DArray,
                                           .format = rhi::Format::D32F,
                                           .width = 1,
                                           .height = 1,
                                           .usage = rhi::kTextureSampled | rhi::kTextureRenderTarget,
                                           .name = "no shadow map"});
    no_env_ = s_.device.create_texture(
        {.type = rhi::TextureType::Cube, .format = rhi::Format::RGBA8, .width = 1, .height = 1, .layers = 6, .name = "no environment"});
    no_lut_ = s_.device.create_texture({.format = rhi::Format::RGBA8, .name = "no brdf lut"});
    no_ao_ = s_.device.create_texture({.format = rhi::Format::RGBA8, .name = "no ao"});
    no_contact_ = s_.device.create_texture({.format = rhi::Format::RGBA8, .name = "no contact shadows"});
    no_light_grid_ = s_.device.create_texture({.format = rhi::Format::R32UI, .name = "no light grid"});
    const uint32_t zero = 0;
    s_.device.write_texture(*no_light_grid_, 0, 0, std::as_bytes(std::span(&zero, 1)));
    const uint8_t white[4] = {255, 255, 255, 255};
    for (uint32_t f = 0; f < 6; ++f) s_.device.write_texture(*no_env_, 0, f, std::as_bytes(std::span(white)));
    for (auto* t : {no_lut_.get(), no_ao_.get(), no_contact_.get()}) s_.device.write_texture(*t, 0, 0, std::as_bytes(std::span(white)));
    const GPUProbeGridHeader none{};
    no_probes_ = s_.device.create_buffer({.size = sizeof(none) + 9 * 16, .usage = rhi::kBufferStorage, .name = "no probes"});
    s_.device.write_buffer(*no_probes_, 0, std::as_bytes(std::span(&none, 1)));
    linear_clamp_ = s_.device.create_sampler(
        {.wrap_u = rhi::Wrap::ClampToEdge, .wrap_v = rhi::Wrap::ClampToEdge, .wrap_w = rhi::Wrap::ClampToEdge, .name = "ibl"});
    nearest_clamp_ = s_.device.create_sampler(nearest_clamp("screen-space inputs"));
}

void ForwardPass::rebuild_pipelines() {
    for (PipelineVariants& v : opaque_) v.clear();
    for (PipelineVariants& v : blended_) v.clear();
    depth_round_.clear();
}

namespace {

struct VariantInfo {
    const char* fragment;
    const char* name;  // the pipeline name's suffix
    bool ext, tex, transmission;
};
constexpr VariantInfo kVariants[] = {
    {"forward.frag", "", false, false, false},
    {"forward_ext.frag", " (material extensions)", true, false, false},
    {"forward_ext_tex.frag", " (material extensions) (extension textures)", true, true, false},
    {"forward_transmission.frag", " (transmission)", true, false, true},
    {"forward_transmission_tex.frag", " (transmission) (extension textures)", true, true, true},
};

}  // namespace

ForwardPass::Variant ForwardPass::variant_of(const GpuScene& scene, const DrawBatch& batch, bool transmission) {
    const bool tex = scene.material_ext_textures(batch.material) != 0u;
    if (transmission) return tex ? kTransmissionTex : kTransmission;
    if (tex) return kExtTex;
    return scene.material_extensions(batch.material) != 0u ? kExt : kBase;
}

std::unique_ptr<rhi::Pipeline> ForwardPass::build(const DrawBatch& batch, bool blended, Variant variant, uint32_t lobes,
                                                  std::optional<rhi::CullMode> cull, BlendRound round, bool gpu) {
    static_assert(std::size(kVariants) == kVariantCount);
    const auto [fragment, suffix, ext, tex, transmission] = kVariants[variant];
    rhi::GraphicsPipelineDesc d;
    d.samples = samples_;
    d.vertex = &s_.shaders.get(gpu ? "forward_gpu_cull.vert" : "forward.vert");
    // Issue 34: one extension shader for every lobe cost a fixed 34-48 % of the pass on an H200
    // before it evaluated anything; specialised, a batch's pipeline holds only its lobes.
    d.fragment = ext ? &s_.shaders.get(fragment, {{0u, lobes}}) : &s_.shaders.get(fragment);
    set_scene_vertex_layout(d);
    const rhi::BindGroupLayout* inputs = s_.layouts.forward_inputs.get();
    if (ext) {
        if (!ext_layout_) {
            std::vector<rhi::BindingLayoutEntry> entries = inputs->desc().entries;
            entries.push_back({.binding = 9, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageFragment});
            ext_layout_ = s_.device.create_bind_group_layout({.entries = entries, .name = "forward inputs + material extensions (set 2)"});
        }
        inputs = ext_layout_.get();
    }
    if (transmission) {
        if (!transmission_layout_) {
            std::vector<rhi::BindingLayoutEntry> entries = ext_layout_->desc().entries;
            entries.push_back({.binding = 10, .type = rhi::BindingType::SampledTexture, .stages = rhi::kStageFragment});
            transmission_layout_ = s_.device.create_bind_group_layout(
                {.entries = entries, .name = "forward inputs + material extensions + transmission copy (set 2)"});
        }
        inputs = transmission_layout_.get();
    }
    d.layout = {.groups = {s_.layouts.frame.get(), s_.layouts.material.get(), inputs}};
    if (tex) {
        if (!ext_texture_layout_)
            ext_texture_layout_ = s_.device.create_bind_group_layout(material_ext_texture_layout_desc(s_.shaders.bindless()));
        d.layout.groups.push_back(ext_texture_layout_.get());
    }
    set_batch_raster_state(d, batch);
    if (cull) d.cull = *cull;
    d.color_formats = {rhi::Format::RGBA16F};
    d.depth_format = rhi::Format::D32F;
    if (blended) {
        d.depth = {
            .test = true, .write = false, .compare = round == BlendRound::Equal ? rhi::CompareOp::Equal : rhi::CompareOp::GreaterOrEqual};
        d.blend = {{.enable = true,
                    .src_color = rhi::BlendFactor::SrcAlpha,
                    .dst_color = rhi::BlendFactor::OneMinusSrcAlpha,
                    .src_alpha = rhi::BlendFactor::One,
                    .dst_alpha = rhi::BlendFactor::OneMinusSrcAlpha}};
    } else {
        d.depth = {.test = true, .write = false, .compare = rhi::CompareOp::Equal};
    }
    d.name = std::string(blended ? "forward blended" : "forward") + suffix + (gpu ? " (GPU-culled)" : "");
    return s_.device.create_graphics_pipeline(d);
}

std::unique_ptr<rhi::Pipeline> ForwardPass::build_depth_round(const DrawBatch& batch, bool masked) {
    // The round only writes the instance's depth for the Equal round after it. Running the
    // forward shader here with its colour masked shaded every covered pixel twice (the NVIDIA run
    // of 2026-12-23: the transparent pass 1.33x on Vulkan, 2.06x on GL).
    rhi::GraphicsPipelineDesc d;
    d.samples = samples_;
    d.vertex = &s_.shaders.get("depth_prepass.vert");
    d.fragment = &s_.shaders.get(masked ? "shadow_masked.frag" : "blend_depth.frag");
    set_scene_vertex_layout(d);
    d.layout = masked ? rhi::PipelineLayoutDesc{.groups = {s_.layouts.frame.get(), s_.layouts.material.get()}}
                      : rhi::PipelineLayoutDesc{.groups = {s_.layouts.frame.get()}};
    set_batch_raster_state(d, batch);
    // The pass's HDR target is bound: the pipeline names it, and writes none of it.
    d.color_formats = {rhi::Format::RGBA16F};
    d.blend = {{.enable = false, .write_mask = 0}};
    d.depth_format = rhi::Format::D32F;
    d.depth = {.test = true, .write = true, .compare = rhi::CompareOp::GreaterOrEqual};
    d.name = std::string("transparent depth round") + (masked ? " (alpha test)" : "");
    return s_.device.create_graphics_pipeline(d);
}

const rhi::BindGroup& ForwardPass::inputs_group(const PassContext& ctx, const ForwardInputs& in, CachedBindGroup& cache,
                                                const rhi::Buffer* ext, FgTexture copy) {
    // Kept across frames, made again when a texture in it was re-created (resize, quality
    // change, a new scene or LUT) or a stand-in takes or gives up its place.
    std::vector<uint64_t> key;
    for (FgTexture t : {in.shadow_map, in.prefiltered, in.lut, in.ao, in.contact, in.light_grid, in.punctual_shadow_map})
        key.push_back(ctx.generation(t));
    key.push_back(uint64_t(reinterpret_cast<uintptr_t>(ext)));  // a new scene's buffer makes the group again
    key.push_back(uint64_t(reinterpret_cast<uintptr_t>(in.probes)));
    if (copy.valid()) key.push_back(ctx.generation(copy));
    return cache.get(std::move(key), [&] {
        const auto or_stand_in = [&](FgTexture t, const std::unique_ptr<rhi::Texture>& stand_in) {
            const rhi::Texture* tex = ctx.texture(t);
            return tex ? tex : stand_in.get();
        };
        rhi::BindGroupDesc desc{
            .layout = copy.valid() ? transmission_layout_.get()
                      : ext        ? ext_layout_.get()
                                   : s_.layouts.forward_inputs.get(),
            .entries = {{.binding = 0, .texture = or_stand_in(in.shadow_map, no_shadow_), .sampler = shadow_sampler_.get()},
                        {.binding = 3, .texture = or_stand_in(in.prefiltered, no_env_), .sampler = linear_clamp_.get()},
                        {.binding = 4, .texture = or_stand_in(in.lut, no_lut_), .sampler = linear_clamp_.get()},
                        {.binding = 5, .texture = or_stand_in(in.ao, no_ao_), .sampler = nearest_clamp_.get()},
                        {.binding = 6, .texture = or_stand_in(in.contact, no_contact_), .sampler = nearest_clamp_.get()},
                        {.binding = 7, .texture = or_stand_in(in.light_grid, no_light_grid_), .sampler = nearest_clamp_.get()},
                        {.binding = 8, .texture = or_stand_in(in.punctual_shadow_map, no_shadow_), .sampler = shadow_sampler_.get()},
                        {.binding = 11, .buffer = in.probes ? in.probes : no_probes_.get()}},
            .name = ext ? "forward inputs + material extensions" : "forward inputs"};
        if (ext) desc.entries.push_back({.binding = 9, .buffer = ext});
        if (copy.valid()) desc.entries.push_back({.binding = 10, .texture = ctx.texture(copy), .sampler = linear_clamp_.get()});
        return s_.device.create_bind_group(desc);
    });
}

void ForwardPass::declare_inputs(PassBuilder& b, const ForwardInputs& in) {
    for (FgTexture t : {in.shadow_map, in.punctual_shadow_map})
        if (t.valid()) b.sample(t, /*optional=*/true);
    b.sample(in.stand_in);
    for (FgTexture t : {in.prefiltered, in.lut})
        if (t.valid()) b.sample(t);
    for (FgTexture t : {in.ao, in.contact, in.light_grid})
        if (t.valid()) b.sample(t, /*optional=*/true);
    if (in.transmission_copy.valid()) b.sample(in.transmission_copy);
}

const rhi::BindGroup& ForwardPass::group_for(bool ext, const PassContext& ctx, const ForwardInputs& in, CachedBindGroup& base,
                                             CachedBindGroup& with_ext, const GpuScene& scene) {
    return ext ? inputs_group(ctx, in, with_ext, scene.material_ext_buffer()) : inputs_group(ctx, in, base);
}

void ForwardPass::draw_opaque(rhi::CommandList& cmd, const FrameInputs& in, const PassContext& ctx, const ForwardInputs& inputs) {
    const GpuScene& scene = *in.scene;
    if (samples_ != in.settings.msaa) {
        rebuild_pipelines();
        samples_ = in.settings.msaa;
    }
    cmd.set_vertex_buffer(0, scene.vertex_buffer());
    cmd.set_index_buffer(scene.index_buffer(), rhi::IndexType::U32);
    bool ext = false;  // the variant of the pipeline pipeline_for returned last (draw_batches binds right after)
    // The prepass's view and vertex-shader path: the EQUAL test sees the same geometry.
    const bool gpu = in.draws->camera.gpu != nullptr;
    draw_batches(
        cmd, scene, in.draws->camera, 1, [&](const DrawBatch& batch) { return !batch.sorted(); },
        [&](const DrawBatch& batch) -> const rhi::Pipeline& {
            const Variant v = variant_of(scene, batch, false);
            ext = kVariants[v].ext;
            const uint32_t lobes = ext ? scene.material_extensions(batch.material) : 0u;  // 12 bits (MATEXT_*)
            return opaque_[v].get(PipelineVariants::key(batch, {{gpu ? 1u : 0u, 1}, {lobes, 12}}),
                                  [&] { return build(batch, false, v, lobes, std::nullopt, BlendRound::Over, gpu); });
        },
        [&] {
            cmd.set_bind_group(0, *in.frame_group);
            cmd.set_bind_group(2, group_for(ext, ctx, inputs, group_, ext_group_, scene));
        },
        [&](const DrawBatch& batch) { return scene.material_ext_texture_group(batch.material); });
}

void ForwardPass::draw_sorted(rhi::CommandList& cmd, const FrameInputs& in, const PassContext& ctx, const ForwardInputs& inputs) {
    const GpuScene& scene = *in.scene;
    cmd.set_vertex_buffer(0, scene.vertex_buffer());
    cmd.set_index_buffer(scene.index_buffer(), rhi::IndexType::U32);
    const rhi::Pipeline* bound = nullptr;
    uint32_t bound_material = UINT32_MAX;
    // Without transparent_depth, a double-sided surface draws its back faces first, then its
    // front faces, so a closed convex shape composites its far side under its near side.
    // With transparent_depth: the instance's depth first, then its nearest surface, each with the
    // batch's own cull mode (a double-sided surface: both faces, the nearer wins).
    struct Round {
        std::optional<rhi::CullMode> cull;
        BlendRound blend;
    };
    static constexpr Round kDepthThenEqual[] = {{std::nullopt, BlendRound::Depth}, {std::nullopt, BlendRound::Equal}};
    static constexpr Round kOver[] = {{rhi::CullMode::Front, BlendRound::Over}, {rhi::CullMode::Back, BlendRound::Over}};
    const bool depth_first = in.settings.transparent_depth;
    for (const BlendDraw& item : scene.blend_order(in.camera.view)) {
        const DrawBatch& batch = scene.batches()[item.batch];
        const DrawCall& d = batch.draws[item.draw];
        // Points and lines have no back faces: one round.
        const bool two_faces = batch.double_sided && batch.topology == scene::Topology::Triangles;
        const std::span<const Round> rounds = depth_first ? std::span(kDepthThenEqual)
                                              : two_faces ? std::span(kOver)
                                                          : std::span(kOver).subspan(1);
        for (const Round& round : rounds) {
            // A transmissive surface reads the copy of the opaque scene (never this pass's target).
            const bool transmission = batch.transmission && inputs.transmission_copy.valid();
            const Variant v = variant_of(scene, batch, transmission);
            const bool ext = kVariants[v].ext;
            const uint32_t lobes = ext ? scene.material_extensions(batch.material) : 0u;
            // The Depth round shades nothing; a MASK material (a transmissive one: BLEND has no
            // cutoff) keeps its alpha test there, so the Equal round finds no depth where it cuts out.
            const bool depth_round = round.blend == BlendRound::Depth;
            const bool masked = depth_round && batch.alpha == scene::AlphaMode::Mask;
            // The blended key: the round's cull (none, or a rhi::CullMode + 1) and blend, and the lobes.
            const uint32_t cull = round.cull ? uint32_t(*round.cull) + 1 : 0u;
            const rhi::Pipeline& p =
                depth_round ? depth_round_.get(PipelineVariants::key(batch, {{masked ? 1u : 0u, 1}}),
                                               [&] { return build_depth_round(batch, masked); })
                            : blended_[v].get(PipelineVariants::key(batch, {{cull, 2}, {uint32_t(round.blend), 2}, {lobes, 12}}),
                                              [&] { return build(batch, true, v, lobes, round.cull, round.blend); });
            if (&p != bound) {
                cmd.set_pipeline(p);
                cmd.set_bind_group(0, *in.frame_group);
                if (!depth_round)
                    cmd.set_bind_group(2, transmission ? inputs_group(ctx, inputs, transmission_group_, scene.material_ext_buffer(),
                                                                      inputs.transmission_copy)
                                                       : group_for(ext, ctx, inputs, transparent_group_, transparent_ext_group_, scene));
                bound = &p;
                bound_material = UINT32_MAX;
            }
            if ((!depth_round || masked) && batch.material != bound_material) {
                cmd.set_bind_group(1, scene.material_group(batch.material));
                if (!depth_round)
                    if (const rhi::BindGroup* g = scene.material_ext_texture_group(batch.material)) cmd.set_bind_group(3, *g);
                bound_material = batch.material;
            }
            cmd.draw_indexed(d.index_count, d.instance_count, d.first_index, d.vertex_offset, d.first_instance);
        }
    }
}

FgPass<ForwardData> ForwardPass::add(FrameGraph& graph, const FrameInputs& in, FgTexture depth, FgTexture shadow_map, FgTexture ao,
                                     FgTexture contact, FgTexture light_grid, FgTexture punctual_shadow_map) {
    // The stand-in is declared like any input so the backend puts it in a sampled layout.
    // Imported once per frame; add_transparent declares the same handles.
    ForwardInputs inputs{
        .shadow_map = shadow_map, .ao = ao, .contact = contact, .light_grid = light_grid, .punctual_shadow_map = punctual_shadow_map};
    inputs.stand_in = graph.import("no_shadow_map", *no_shadow_);
    inputs.probes = in.probes;
    if (in.prefiltered) inputs.prefiltered = graph.import("prefiltered_env", *in.prefiltered, in.environment_generation);
    if (in.brdf_lut) inputs.lut = graph.import("brdf_lut", *in.brdf_lut, in.lut_generation);
    // The variants this scene's materials call for (the extension variant only when one uses a
    // KHR_materials extension), named in the pass report.
    const uint32_t ext = in.scene ? in.scene->material_extensions() : 0u;
    const bool transmission = in.scene && in.scene->has_transmission();
    const uint32_t tex = in.scene ? in.scene->material_ext_textures() : 0u;
    std::string reason =
        ext ? "shades every visible surface; variants: base, material extensions (" + material_ext_names(ext) + ")" +
                  (transmission ? ", transmission (transmissive surfaces draw in the transparent node, after the transmission copy)" : "")
            : std::string("shades every visible surface");
    if (tex)
        reason += ", material extension textures (set 3: " + material_ext_texture_names(tex) + ")" +
                  (in.scene->bindless() ? ", sampled from the bindless texture array (set 3 holds their transforms)" : "");
    return graph.add_pass<ForwardData>(
        "forward", PassKind::Render, PassNeed::yes(reason),
        [&](PassBuilder& b, ForwardData& data) {
            // Under MSAA the multisampled "hdr_msaa", resolved into "hdr" by the msaa_resolve pass.
            const uint32_t n = in.settings.msaa;
            data.hdr =
                b.create_color(n == 1 ? "hdr" : "hdr_msaa", frame_target(in, rhi::Format::RGBA16F, n),
                               {in.settings.background.r, in.settings.background.g, in.settings.background.b, in.settings.background.a});
            b.read_depth_attachment(depth);
            data.depth = depth;
            data.inputs = inputs;
            declare_inputs(b, inputs);
        },
        [this, in](rhi::CommandList& cmd, const PassContext& ctx, const ForwardData& data) {
            if (!in.scene || in.scene->empty()) return;
            draw_opaque(cmd, in, ctx, data.inputs);
        });
}

FgPass<ForwardData> ForwardPass::add_transparent(FrameGraph& graph, const FrameInputs& in, FgTexture hdr, const ForwardData& opaque,
                                                 FgTexture transmission_copy) {
    const bool has_blend = in.scene && in.scene->has(scene::AlphaMode::Blend);
    const bool has_transmission = in.scene && in.scene->has_transmission();
    const std::string what = has_blend && has_transmission ? "blended (BLEND) and transmissive surfaces"
                             : has_blend                   ? "blended (BLEND) surfaces"
                                                           : "transmissive (KHR_materials_transmission) surfaces";
    return graph.add_pass<ForwardData>(
        "transparent", PassKind::Render,
        has_blend || has_transmission ? PassNeed::yes(what + " over the opaque scene and the sky, back to front")
                                      : PassNeed::no("no BLEND or transmissive materials in the scene"),
        [&](PassBuilder& b, ForwardData& data) {
            data.hdr = b.write_color(hdr);
            // transparent_depth: each instance writes its own depth (issue 33), over the opaque scene's.
            if (in.settings.transparent_depth) {
                data.depth = b.write_depth(opaque.depth);
            } else {
                b.read_depth_attachment(opaque.depth);
                data.depth = opaque.depth;
            }
            data.inputs = opaque.inputs;
            data.inputs.transmission_copy = transmission_copy;
            declare_inputs(b, data.inputs);
        },
        [this, in](rhi::CommandList& cmd, const PassContext& ctx, const ForwardData& data) {
            if (!in.scene || in.scene->empty()) return;
            draw_sorted(cmd, in, ctx, data.inputs);
        });
}

}  // namespace hm::renderer

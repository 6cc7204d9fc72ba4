// Forward PBR: every opaque and masked surface shaded once (depth EQUAL against the prepass,
// no depth write) into the HDR target (pass "forward"); blended surfaces are a second graph
// node ("transparent", GREATER_OR_EQUAL, no depth write) that the renderer adds after the
// skybox, so the sky never overwrites them (issue 14, defect 2). The transparent node draws
// each BLEND instance on its own, back to front by the view depth of its bounds' centre
// (GpuScene::blend_order): its depth first (a depth-only round that shades nothing), then its
// nearest surface blended (depth EQUAL; with RenderSettings::transparent_depth off, every face,
// a double-sided one back faces first).
// Transmissive
// instances (KHR_materials_transmission) draw there too, after the transmission copy, with the
// transmission variant that samples it (docs/material-extensions.md). Samples the
// shadow map, the IBL textures, GTAO and contact shadows when those ran; stand-ins (never read:
// their feature flag is off) otherwise.
#pragma once

#include <array>
#include <optional>

#include "pass_common.h"

namespace hm::renderer {

// What both forward nodes sample: the shadow map, GTAO and contact shadows when those ran
// (optional reads: invalid or culled means a stand-in), the IBL textures (invalid without an
// environment), and the stand-in shadow map.
struct ForwardInputs {
    FgTexture shadow_map, stand_in, prefiltered, lut, ao, contact, light_grid, punctual_shadow_map;
    FgTexture transmission_copy;          // the transparent node's only: the opaque scene behind (invalid without transmission)
    const rhi::Buffer* probes = nullptr;  // the irradiance probe grid (FrameInputs::probes), or null
};

struct ForwardData {
    FgTexture hdr;    // the version this node wrote
    FgTexture depth;  // the prepass depth, tested, not written
    ForwardInputs inputs;
};

class ForwardPass {
public:
    explicit ForwardPass(PassServices s);
    // ao / contact / light_grid: outputs of the GTAO, contact-shadow and light-cull passes, or invalid.
    FgPass<ForwardData> add(FrameGraph& graph, const FrameInputs& in, FgTexture depth, FgTexture shadow_map, FgTexture ao,
                            FgTexture contact, FgTexture light_grid, FgTexture punctual_shadow_map);
    // Blended and transmissive surfaces over `hdr` (the newest version: after the sky and the
    // transmission copy) with the inputs of the opaque node; runs only when the scene has BLEND
    // or transmissive materials. `transmission_copy`: TransmissionCopyPass's, or invalid.
    FgPass<ForwardData> add_transparent(FrameGraph& graph, const FrameInputs& in, FgTexture hdr, const ForwardData& opaque,
                                        FgTexture transmission_copy = {});
    void rebuild_pipelines();

private:
    // The fragment shader a batch draws with: forward.frag or one of its compiled variants.
    // Ext: forward_ext.frag (set 2 adds the extension buffer); ExtTex: forward_ext_tex.frag (and
    // set 3, the extension textures); Transmission: forward_transmission.frag (set 2 also adds
    // the copy of the opaque scene); TransmissionTex: forward_transmission_tex.frag (both).
    enum Variant { kBase, kExt, kExtTex, kTransmission, kTransmissionTex, kVariantCount };
    // `transmission`: the batch transmits and the copy exists (the transparent node only).
    static Variant variant_of(const GpuScene& scene, const DrawBatch& batch, bool transmission);
    // cull: the batch's own (opaque) or the face the transparent node draws in this round.
    // Blended rounds (RenderSettings::transparent_depth): Depth writes the instance's depth and
    // no colour; Equal then blends its nearest surface only; Over blends every face.
    enum class BlendRound { Over, Depth, Equal };
    // gpu: forward_gpu_cull.vert, which reads the instance-cull pass's visible list (opaque only).
    // lobes: the batch's material flags (GPUMaterialExt.flags), which an extension variant's
    // fragment shader is specialised to (hm_ext_lobes), so it holds only the lobes they name.
    std::unique_ptr<rhi::Pipeline> build(const DrawBatch& batch, bool blended, Variant variant, uint32_t lobes,
                                         std::optional<rhi::CullMode> cull = {}, BlendRound round = BlendRound::Over, bool gpu = false);
    // The Depth round's pipeline: depth_prepass.vert (the same position as forward.vert, bit
    // for bit) and no shading: blend_depth.frag, or the alpha test of shadow_masked.frag for a
    // MASK material. Set 0 only, or sets 0 and 1 when masked.
    std::unique_ptr<rhi::Pipeline> build_depth_round(const DrawBatch& batch, bool masked);
    // The set-2 group of a batch: the extension variant's adds the scene's extension buffer.
    const rhi::BindGroup& group_for(bool ext, const PassContext& ctx, const ForwardInputs& in, CachedBindGroup& base,
                                    CachedBindGroup& with_ext, const GpuScene& scene);
    // One group per graph node: both are recorded into one command list, so neither may
    // replace the other's. `copy`: binding 10 of the transmission variant.
    const rhi::BindGroup& inputs_group(const PassContext& ctx, const ForwardInputs& inputs, CachedBindGroup& cache,
                                       const rhi::Buffer* ext = nullptr, FgTexture copy = {});
    void declare_inputs(PassBuilder& b, const ForwardInputs& inputs);
    void draw_opaque(rhi::CommandList& cmd, const FrameInputs& in, const PassContext& ctx, const ForwardInputs& inputs);
    void draw_sorted(rhi::CommandList& cmd, const FrameInputs& in, const PassContext& ctx, const ForwardInputs& inputs);
    PassServices s_;
    std::array<PipelineVariants, kVariantCount> opaque_, blended_;  // indexed by Variant
    PipelineVariants depth_round_;                                  // build_depth_round's
    uint32_t samples_ = 1;                                          // of the pipelines in the variants (RenderSettings::msaa)
    // Set 2 of the extension variant: the forward inputs and binding 7, the extension buffer.
    // Made on first use, so a scene without extensions never has it.
    std::unique_ptr<rhi::BindGroupLayout> ext_layout_;
    // The transmission variant's: the extension layout and binding 10, the copy (first use).
    std::unique_ptr<rhi::BindGroupLayout> transmission_layout_;
    // Set 3 of forward_ext_tex.frag (material_ext_texture_layout_desc, as GpuScene's groups),
    // made on first use: only a scene whose materials sample an extension texture has it.
    std::unique_ptr<rhi::BindGroupLayout> ext_texture_layout_;
    std::unique_ptr<rhi::Sampler> shadow_sampler_;
    // Stand-in when the shadow pass is culled: 1x1, one layer, never sampled (the shader's
    // FEATURE_SHADOWS flag is off) but the binding must hold a texture of the right type.
    std::unique_ptr<rhi::Texture> no_shadow_, no_env_, no_lut_, no_ao_, no_contact_, no_light_grid_;
    std::unique_ptr<rhi::Buffer> no_probes_;  // binding 11 without probes: a header of no probes
    std::unique_ptr<rhi::Sampler> linear_clamp_, nearest_clamp_;
    CachedBindGroup group_, transparent_group_, ext_group_, transparent_ext_group_, transmission_group_;
};

}  // namespace hm::renderer

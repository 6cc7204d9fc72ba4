// RasterFrame (raster_frame.h): one rasterised frame's graph.
#include "raster_frame.h"

#include "frame_context.h"
#include "scene_residency.h"

namespace hm::renderer {

FrameResult RasterFrame::render(std::chrono::steady_clock::time_point cpu_start, const CameraView& camera, const RenderSettings& settings,
                                const rhi::Texture& output, bool read_output) {
    ResidentScene& scene = scenes_.require("Renderer::render");
    FrameInputs in = frame_.frame_inputs(scene, scenes_.environment_generation(), camera, settings, output,
                                         !debug_mode_skips_lighting(settings.debug_mode));
    in.probes = frame_.probe_grid;

    FrameGraph graph(frame_.pool);
    Passes& p = *frame_.passes;
    const FgTexture out = graph.import("output", output);
    const auto skinning = p.skinning.add(graph, in, skinning_need(scene, settings));
    p.instance_cull.add(graph, in);
    const auto shadow = p.shadow.add(graph, in);
    const auto punctual_shadow = p.shadow.add_punctual(graph, in);
    // Under MSAA the screen-space passes and the light culling read the prepass's single-sample
    // resolves (depth: one sample of each pixel; normals averaged) and the forward, sky and
    // transparent passes test against its multisampled depth (target_depth); docs/anti-aliasing.md.
    const bool gtao = GtaoPass::need(in).needed;
    const bool screen_space = gtao || ContactShadowPass::need(in).needed || LightCullPass::need(in).needed;
    const auto pre = p.prepass.add(graph, in, settings.prepass_normals || gtao, screen_space || settings.prepass_normals);
    if (settings.prepass_normals) {
        graph.mark_output(pre->normal);
        graph.mark_output(pre->roughness);
    }
    const GtaoOutputs ao = p.gtao.add(graph, in, pre->depth, pre->normal);
    const auto contact = p.contact.add(graph, in, pre->depth);
    const auto cull = p.light_cull.add(graph, in, pre->depth);
    const auto opaque = p.forward.add(graph, in, pre->target_depth, shadow->map, ao.ao, contact->out, cull->grid, punctual_shadow->map);
    const auto sky = p.skybox.add(graph, in, pre->target_depth, opaque->hdr);
    // Transmissive surfaces see the opaque scene and the sky as this copy (made only when a drawn
    // material uses transmission); they draw after it, with the blended ones, into the target.
    const TransmissionCopyOutputs behind = p.transmission_copy.add(graph, in, sky->hdr);
    const auto transparent = p.forward.add_transparent(graph, in, behind.hdr, opaque.data(), behind.copy);
    const FgTexture hdr = p.msaa_resolve.add(graph, in, transparent->hdr);
    const rhi::Format format = output.desc().format;
    if (settings.fxaa) {
        const auto tonemap = p.tonemap.add(graph, in, hdr, FgTexture{}, FxaaPass::input_desc(in, format).format);
        graph.mark_output(p.fxaa.add(graph, in, tonemap->output, out, format)->output);
    } else {
        graph.mark_output(p.tonemap.add(graph, in, hdr, out, format)->output);
    }
    if (frame_.graph_hook) frame_.graph_hook(graph);
    graph.compile();
    if (skinning.ran()) {
        scene.posed_serial = scene.gpu->pose_serial();
        scene.posed_by = Skinning::Gpu;
    }
    frame_.write_globals(scene, in,
                         (shadow.ran() && in.shadow_light >= 0 ? kFeatureShadows : 0u) | (in.prefiltered ? kFeatureIbl : 0u) |
                             (ao.gtao.ran() ? kFeatureAo : 0u) | (contact.ran() ? kFeatureContactShadows : 0u) |
                             (punctual_shadow.ran() ? kFeaturePunctualShadows : 0u) | (in.probes ? kFeatureProbes : 0u),
                         cull.ran());

    FrameResult result = frame_.execute(graph, cpu_start, settings.frames_in_flight == 1, read_output ? &output : nullptr);
    result.passes = raster_report(result.passes, in);
    return result;
}

PassNeed RasterFrame::skinning_need(ResidentScene& scene, const RenderSettings& settings) {
    GpuScene& g = *scene.gpu;
    GpuDeformation* d = g.deformation();
    if (!d)
        return PassNeed::no(
            "no skinned or morphed instances left to pose (none in the scene, or posed on the CPU before upload); "
            "nothing of it is allocated");
    const uint64_t serial = g.pose_serial();
    const std::string what = std::to_string(d->posed_count()) + " vertices of " + std::to_string(d->jobs().size()) + " deformed primitives";
    Skinning mode = settings.skinning;
    std::string why;
    if (mode == Skinning::Gpu && g.vertex_buffer().desc().size > kMaxSkinnedVertexBufferBytes) {
        mode = Skinning::Cpu;
        why = "the vertex buffer (" + std::to_string(g.vertex_buffer().desc().size >> 20) + " MiB) is larger than the " +
              std::to_string(kMaxSkinnedVertexBufferBytes >> 20) + " MiB storage buffer every backend binds: " + what + " posed on the CPU";
    }
    if (mode == Skinning::Cpu) {
        if (scene.posed_serial != serial || scene.posed_by != Skinning::Cpu) {
            g.pose_on_cpu(frame_.device, *scene.cpu);
            scene.posed_serial = serial;
            scene.posed_by = Skinning::Cpu;
        }
        return PassNeed::no(why.empty() ? "skinning = cpu: " + what + " posed on the CPU and uploaded" : why);
    }
    if (scene.posed_serial == serial && scene.posed_by == Skinning::Gpu)
        return PassNeed::no("the vertex buffer already holds this pose (" + what + "; nothing moved since the pass last ran)");
    if (!d->has_gpu_buffers()) d->create_gpu_buffers(frame_.device, *scene.cpu);
    d->upload_pose(frame_.device, *scene.cpu);
    return PassNeed::yes(what + " posed on the GPU (per pose only joint matrices and morph weights are uploaded)");
}

}  // namespace hm::renderer

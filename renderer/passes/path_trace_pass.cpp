#include "path_trace_pass.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "hm/renderer/ibl.h"
#include "hm/scene/image.h"

namespace hm::renderer {
namespace {

// Triangle flags (shaders/common/pt_scene.glsl).
constexpr uint32_t kTriCullBack = 1u << 0;
constexpr uint32_t kTriMirrored = 1u << 1;
constexpr uint32_t kTriAlphaMask = 1u << 2;
constexpr uint32_t kTriAlphaBlend = 1u << 3;

// Sampler bits of a material texture slot: mag linear, min linear, mip mode (0 none, 1
// nearest, 2 linear), wrap s, wrap t (0 repeat, 1 mirrored repeat, 2 clamp).
uint32_t sampler_bits(const scene::SamplerInfo& s) {
    auto wrap = [](scene::Wrap w) { return w == scene::Wrap::Repeat ? 0u : w == scene::Wrap::MirroredRepeat ? 1u : 2u; };
    const uint32_t mip = s.mip_filter == scene::MipFilter::None ? 0u : s.mip_filter == scene::MipFilter::Nearest ? 1u : 2u;
    return (s.mag_filter == scene::Filter::Linear ? 1u : 0u) | (s.min_filter == scene::Filter::Linear ? 2u : 0u) | (mip << 2) |
           (wrap(s.wrap_s) << 4) | (wrap(s.wrap_t) << 6);
}

// The largest storage buffer every backend binds (lavapipe and llvmpipe: 2^27 bytes).
constexpr uint64_t kMaxStorageBytes = uint64_t(1) << 27;
// The accumulation's r32f layers (path_trace.comp's pt_accum): the sum's four, the second sum's four.
constexpr uint32_t kSumLayers = 8;

float luminance(const float* c) { return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2]; }

}  // namespace

struct PathTracePass::SceneData {
    // pt_scene.glsl's four merged buffers (two tables each; `bases` locates the second) and the instances.
    std::unique_ptr<rhi::Buffer> geometry, floats, words, tables, instances;
    uint32_t bases[4] = {};                     // triangles in geometry, env CDF in floats, texels in words, images in tables
    std::unique_ptr<rhi::Buffer> material_ext;  // KHR_materials_* records; null when no material uses one
    std::unique_ptr<rhi::Texture> black_cube;
    const rhi::Texture* env = nullptr;
    uint32_t env_face = 0, env_texels = 0;
    ReferenceInfo info;
};

PathTracePass::PathTracePass(PassServices s) : s_(s) {
    using rhi::BindingType;
    std::vector<rhi::BindingLayoutEntry> e;
    for (uint32_t b = 0; b <= 4; ++b) e.push_back({.binding = b, .type = BindingType::StorageBuffer, .stages = rhi::kStageCompute});
    e.push_back({.binding = 9, .type = BindingType::SampledTexture, .stages = rhi::kStageCompute, .texture_type = rhi::TextureType::Cube});
    e.push_back({.binding = 10, .type = BindingType::SampledTexture, .stages = rhi::kStageCompute});
    e.push_back({.binding = 11,
                 .type = BindingType::StorageTexture,
                 .stages = rhi::kStageCompute,
                 .texture_type = rhi::TextureType::Tex2DArray,
                 .storage_format = rhi::Format::R32F});
    e.push_back({.binding = 13, .type = BindingType::StorageTexture, .stages = rhi::kStageCompute, .storage_format = rhi::Format::RGBA32F});
    e.push_back({.binding = 14, .type = BindingType::StorageBuffer, .stages = rhi::kStageCompute});
    layout_ = s_.device.create_bind_group_layout({.entries = e, .name = "path trace inputs (set 3)"});
    e.push_back({.binding = 15, .type = BindingType::StorageBuffer, .stages = rhi::kStageCompute});
    ext_layout_ = s_.device.create_bind_group_layout({.entries = e, .name = "path trace inputs + material extensions (set 3)"});
    linear_ = s_.device.create_sampler({.mip_filter = rhi::Filter::Nearest,
                                        .wrap_u = rhi::Wrap::ClampToEdge,
                                        .wrap_v = rhi::Wrap::ClampToEdge,
                                        .max_lod = 0.0f,
                                        .name = "path trace LUT"});
    cube_sampler_ = s_.device.create_sampler({.mip_filter = rhi::Filter::Nearest,
                                              .wrap_u = rhi::Wrap::ClampToEdge,
                                              .wrap_v = rhi::Wrap::ClampToEdge,
                                              .wrap_w = rhi::Wrap::ClampToEdge,
                                              .max_lod = 0.0f,
                                              .name = "path trace environment"});
}

PathTracePass::~PathTracePass() = default;

void PathTracePass::begin(const ReferenceSettings& ref, bool restart) {
    if (restart) samples_ = 0;
    restart_ = restart;
    lowest_ = samples_;
    target_ = samples_ + std::max(1u, ref.samples);
    rays_ = 0;
}

bool PathTracePass::advance() {
    if (!stats_) throw rhi::Error("path_trace: advance() without a dispatch");
    const auto b = s_.device.read_buffer(*stats_, 0, 8);
    uint32_t stats[2];
    std::memcpy(stats, b.data(), 8);
    rays_ += stats[0];
    if (stats[1] > 0) {
        if (dispatched_ <= 1)
            throw rhi::Error(
                "path-traced reference: " + std::to_string(stats[1]) +
                " invocations need more than 65535 loop iterations for a single sample, and this driver (Mesa's gallivm: lavapipe, "
                "llvmpipe) silently ends every loop of an invocation after 65535 in all; those pixels hold fewer samples. "
                "Lower --bounces, or render the reference on another device");
        chunk_ = std::max(1u, dispatched_ / 2);
        return false;
    }
    lowest_ = std::min(target_, lowest_ + dispatched_);
    if (lowest_ < target_) return false;
    samples_ = target_;
    return true;
}

void PathTracePass::release() {
    group_.reset();
    stats_.reset();
    scene_.reset();
    chunk_ = kNoDispatchLimit;
    accum_.reset();
    samples_ = 0;
}

ReferenceInfo PathTracePass::info() const { return scene_ ? scene_->info : ReferenceInfo{}; }

void PathTracePass::prepare(const scene::Scene& s, const rhi::Texture* environment_cube, uint64_t generation) {
    if (scene_ && scene_generation_ == generation) return;
    const auto t0 = std::chrono::steady_clock::now();
    auto data = std::make_unique<SceneData>();
    rhi::Device& dev = s_.device;
    // `least`: the smallest binding WebGPU accepts for the shader's array (one element of it).
    auto upload = [&](const void* bytes, size_t size, const std::string& what, size_t least = 16) {
        if (size > kMaxStorageBytes)
            throw rhi::Error("path-traced reference: scene '" + s.name + "' needs " + std::to_string(size >> 20) + " MiB of " + what +
                             ", more than the " + std::to_string(kMaxStorageBytes >> 20) + " MiB storage buffer every backend binds");
        auto b = dev.create_buffer({.size = std::max(size, least), .usage = rhi::kBufferStorage, .name = "path trace " + what});
        if (size) dev.write_buffer(*b, 0, std::span(static_cast<const std::byte*>(bytes), size));
        data->info.gpu_bytes += std::max(size, least);
        return b;
    };
    // Two tables in one buffer (pt_scene.glsl): the second starts at element `first_bytes / element`.
    auto upload_two = [&](const void* first, size_t first_bytes, const void* second, size_t second_bytes, size_t element,
                          const std::string& what, uint32_t& base) {
        std::vector<std::byte> both(first_bytes + second_bytes);
        if (first_bytes) std::memcpy(both.data(), first, first_bytes);
        if (second_bytes) std::memcpy(both.data() + first_bytes, second, second_bytes);
        base = uint32_t(first_bytes / element);
        return upload(both.data(), both.size(), what);
    };

    // Geometry: every primitive's vertices once (object space), indices rebased to them.
    std::vector<std::vector<std::pair<uint32_t, uint32_t>>> prim_base(s.meshes.size());  // (first vertex, first index)
    std::vector<scene::Vertex> vertices;
    std::vector<uint32_t> indices;
    for (size_t m = 0; m < s.meshes.size(); ++m)
        for (const auto& p : s.meshes[m].primitives) {
            prim_base[m].push_back({uint32_t(vertices.size()), uint32_t(indices.size())});
            for (uint32_t i : p.indices) indices.push_back(i + uint32_t(vertices.size()));
            vertices.insert(vertices.end(), p.vertices.begin(), p.vertices.end());
        }
    // The default material is the last (materials_with_default).
    const uint32_t default_material = uint32_t(s.materials.size());
    std::vector<GPUInstanceData> instances;
    struct Tri {
        glm::vec3 p[3];
        uint32_t instance, first_index, flags;
    };
    std::vector<Tri> tris;
    std::vector<glm::vec3> tmin, tmax;
    for (const auto& inst : s.instances) {
        // A hidden instance (KHR_node_visibility, animated) is not in the BVH, as if absent.
        if (inst.mesh < 0 || size_t(inst.mesh) >= s.meshes.size() || !inst.visible) continue;
        const auto& mesh = s.meshes[inst.mesh];
        for (size_t p = 0; p < mesh.primitives.size(); ++p) {
            const auto& prim = mesh.primitives[p];
            if (prim.topology != scene::Topology::Triangles) {
                ++data->info.skipped_points_lines;
                continue;
            }
            const uint32_t mat =
                prim.material >= 0 && size_t(prim.material) < s.materials.size() ? uint32_t(prim.material) : default_material;
            const uint32_t instance = uint32_t(instances.size());
            instances.push_back(instance_data(inst.world, mat));
            uint32_t flags = instances.back().det_sign < 0.0f ? kTriMirrored : 0u;
            if (mat < s.materials.size()) {
                const auto& mm = s.materials[mat];
                // A volume's boundary (KHR_materials_volume) is hit from inside too: doubleSided
                // "has no effect on volume boundaries".
                const bool volume =
                    (mm.ext.used & (scene::MaterialExtensions::kTransmission | scene::MaterialExtensions::kDiffuseTransmission)) &&
                    (mm.ext.used & scene::MaterialExtensions::kVolume) && mm.ext.thickness > 0.0f;
                if (!mm.double_sided && !volume) flags |= kTriCullBack;
                if (mm.alpha_mode == scene::AlphaMode::Mask) flags |= kTriAlphaMask;
                if (mm.alpha_mode == scene::AlphaMode::Blend) flags |= kTriAlphaBlend;
            } else {
                flags |= kTriCullBack;
            }
            const auto [vbase, ibase] = prim_base[inst.mesh][p];
            for (size_t t = 0; t + 2 < prim.indices.size(); t += 3) {
                Tri tri{};
                bool finite = true;
                for (int k = 0; k < 3; ++k) {
                    const uint32_t vi = prim.indices[t + k];
                    if (vi >= prim.vertices.size()) {
                        finite = false;
                        break;
                    }
                    tri.p[k] = glm::vec3(inst.world * glm::vec4(prim.vertices[vi].position, 1.0f));
                    finite = finite && std::isfinite(tri.p[k].x) && std::isfinite(tri.p[k].y) && std::isfinite(tri.p[k].z);
                }
                if (!finite) continue;  // never traced (the raster path clips such triangles too)
                tri.instance = instance;
                tri.first_index = ibase + uint32_t(t);
                tri.flags = flags;
                tris.push_back(tri);
                tmin.push_back(glm::min(tri.p[0], glm::min(tri.p[1], tri.p[2])));
                tmax.push_back(glm::max(tri.p[0], glm::max(tri.p[1], tri.p[2])));
            }
        }
    }
    const Bvh bvh = build_bvh(tmin, tmax);
    std::vector<glm::vec4> packed;
    packed.reserve(tris.size() * 3);
    for (uint32_t i : bvh.order) {
        const Tri& t = tris[i];
        auto bits = [](uint32_t u) {
            float f;
            std::memcpy(&f, &u, 4);
            return f;
        };
        packed.push_back(glm::vec4(t.p[0], bits(t.instance)));
        packed.push_back(glm::vec4(t.p[1], bits(t.first_index)));
        packed.push_back(glm::vec4(t.p[2], bits(t.flags)));
    }
    data->info.triangles = tris.size();
    if (const uint64_t n = data->info.skipped_points_lines)
        data->info.note = "the path-traced reference leaves out " + std::to_string(n) + " point and line primitive" + (n == 1 ? "" : "s") +
                          " (no area for a path to hit); the raster view draws them";
    data->info.bvh_nodes = bvh.nodes.size();
    data->info.bvh_depth = bvh.depth;
    data->info.bvh_build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    static_assert(sizeof(BvhNode) % sizeof(glm::vec4) == 0 && sizeof(scene::Vertex) == 18 * sizeof(float));
    data->geometry = upload_two(bvh.nodes.data(), bvh.nodes.size() * sizeof(BvhNode), packed.data(), packed.size() * sizeof(glm::vec4),
                                sizeof(glm::vec4), "BVH nodes and triangles", data->bases[0]);
    data->instances = upload(instances.data(), instances.size() * sizeof(GPUInstanceData), "instances", sizeof(GPUInstanceData));

    // Material texels for software filtering (the tracer indexes any material's texture at any
    // hit; no descriptor indexing is needed). The same mip chain as the raster's textures.
    std::vector<uint32_t> texels;
    std::vector<glm::uvec4> images;
    for (const auto& img : s.images) {
        const auto mips = scene::generate_mips(img, img.srgb());
        images.push_back(glm::uvec4(uint32_t(texels.size()), img.width, img.height, uint32_t(mips.size()) | (img.srgb() ? 1u << 16 : 0u)));
        for (const auto& level : mips) {
            const size_t n = size_t(level.width) * level.height;
            for (size_t i = 0; i < n; ++i) {
                uint8_t c[4];
                for (int k = 0; k < 4; ++k)
                    c[k] = level.hdr ? uint8_t(std::clamp(level.rgba32f[i * 4 + k], 0.0f, 1.0f) * 255.0f + 0.5f) : level.rgba8[i * 4 + k];
                texels.push_back(uint32_t(c[0]) | uint32_t(c[1]) << 8 | uint32_t(c[2]) << 16 | uint32_t(c[3]) << 24);
            }
        }
        if (texels.size() * 4 > kMaxStorageBytes) break;  // upload() below reports it
    }
    // Per material (pt_scene.glsl, PT_TEX_STRIDE): the five core textures' (image, sampler bits);
    // with the extension variant also the fifteen extension textures' (the same slots as the
    // forward pass's set 3, PT_EXT_SLOT) and their transform rows as float bits (PT_EXT_ROW), so
    // the tracer samples every texture the raster samples from the one texel buffer.
    const std::vector<scene::Material> mats = materials_with_default(s);
    uint32_t used = 0;
    for (const auto& m : mats) used |= m.ext.used;
    auto slot_of = [&](const scene::TextureRef& t, bool sampled) {
        const bool ok = sampled && t.valid() && size_t(t.image) < s.images.size();
        const scene::SamplerInfo si =
            t.sampler >= 0 && size_t(t.sampler) < s.samplers.size() ? s.samplers[t.sampler] : scene::SamplerInfo{};
        return glm::uvec4(ok ? uint32_t(t.image) : 0xFFFFFFFFu, sampler_bits(si), 0, 0);
    };
    const std::vector<GPUExtTextureTransforms> ext_rows = used ? ext_texture_transforms(mats) : std::vector<GPUExtTextureTransforms>{};
    std::vector<glm::uvec4> slots;
    for (size_t i = 0; i < mats.size(); ++i) {
        const scene::Material& m = mats[i];
        for (const scene::TextureRef* t : {&m.base_color, &m.normal, &m.metallic_roughness, &m.occlusion, &m.emissive_tex})
            slots.push_back(slot_of(*t, true));
        if (!used) continue;
        const uint32_t bits = ext_texture_bits(m.ext);
        const auto refs = ext_texture_refs(m.ext);
        for (uint32_t k = 0; k < kMaterialExtTextureCount; ++k) slots.push_back(slot_of(*refs[k], (bits >> k) & 1u));
        for (const glm::vec4& row : ext_rows[i].rows) {
            glm::uvec4 u;
            std::memcpy(&u, &row, sizeof(u));
            slots.push_back(u);
        }
    }
    static_assert(5 + kMaterialExtTextureCount + 2 * kMaterialExtTextureCount == 50, "PT_TEX_STRIDE of pt_scene.glsl");
    if (used) {
        const std::vector<std::byte> ext = material_ext_buffer_data(mats);
        data->material_ext = upload(ext.data(), ext.size(), "material extensions");
    }
    data->tables = upload_two(slots.data(), slots.size() * sizeof(glm::uvec4), images.data(), images.size() * sizeof(glm::uvec4),
                              sizeof(glm::uvec4), "material textures and image table", data->bases[3]);
    data->words = upload_two(indices.data(), indices.size() * 4, texels.data(), texels.size() * 4, 4, "indices and texels", data->bases[2]);

    // Environment: a two-level CDF over the cube's texels (6n rows of n texels), weighted by
    // luminance x solid angle, with a floor so every direction keeps a positive density (the
    // cube is sampled bilinearly). Two levels keep each step's float precision.
    std::vector<float> cdf;
    if (environment_cube && s.environment && s.environment->equirect.width > 0) {
        const uint32_t n = std::clamp(s.environment->equirect.height / 2, 16u, 512u);  // as bake_environment
        const auto faces = equirect_to_cube(s.environment->equirect, n);
        const size_t rows = size_t(6) * n;
        std::vector<double> w(rows * n);
        double total = 0.0;
        for (uint32_t f = 0; f < 6; ++f)
            for (uint32_t y = 0; y < n; ++y)
                for (uint32_t x = 0; x < n; ++x) {
                    const double ss = 2.0 * (x + 0.5) / n - 1.0, tt = 2.0 * (y + 0.5) / n - 1.0;
                    const double solid = 1.0 / std::pow(1.0 + ss * ss + tt * tt, 1.5);
                    const double l = std::max(0.0, double(luminance(&faces[f][(size_t(y) * n + x) * 4])));
                    w[(size_t(f) * n + y) * n + x] = l * solid;
                    total += l * solid;
                }
        const double floor = std::max(total, 1e-12) * 1e-3 / double(w.size());
        for (double& v : w) v += floor;
        cdf.resize(rows + rows * n);
        std::vector<double> row_sum(rows, 0.0);
        double all = 0.0;
        for (size_t r = 0; r < rows; ++r) {
            for (uint32_t x = 0; x < n; ++x) row_sum[r] += w[r * n + x];
            all += row_sum[r];
        }
        double acc = 0.0;
        for (size_t r = 0; r < rows; ++r) {
            acc += row_sum[r] / all;
            cdf[r] = float(acc);
            double racc = 0.0;
            for (uint32_t x = 0; x < n; ++x) {
                racc += w[r * n + x] / row_sum[r];
                cdf[rows + r * n + x] = float(racc);
            }
            cdf[rows + r * n + n - 1] = 1.0f;
        }
        cdf[rows - 1] = 1.0f;
        data->env = environment_cube;
        data->env_face = n;
        data->env_texels = uint32_t(rows * n);
    } else {
        cdf = {1.0f};
        data->black_cube = dev.create_texture({.type = rhi::TextureType::Cube,
                                               .format = rhi::Format::RGBA32F,
                                               .width = 1,
                                               .height = 1,
                                               .layers = 6,
                                               .name = "path trace no environment"});
        const float black[4] = {0, 0, 0, 0};
        for (uint32_t f = 0; f < 6; ++f) dev.write_texture(*data->black_cube, 0, f, std::as_bytes(std::span(black)));
        data->env = data->black_cube.get();
    }
    data->floats = upload_two(vertices.data(), vertices.size() * sizeof(scene::Vertex), cdf.data(), cdf.size() * 4, 4,
                              "vertices and environment CDF", data->bases[1]);

    group_.reset();
    scene_ = std::move(data);
    scene_generation_ = generation;
    chunk_ = kNoDispatchLimit;  // what the limiter allows depends on the scene
    samples_ = 0;
}

FgPass<PathTraceData> PathTracePass::add(FrameGraph& graph, const FrameInputs& in, const ReferenceSettings& ref) {
    if (!scene_) throw rhi::Error("path_trace: prepare() was not called for this scene");
    if (!in.brdf_lut) throw rhi::Error("path_trace: the BRDF LUT (energy compensation) is missing");
    if (target_ <= lowest_) throw rhi::Error("path_trace: add() without begin()");
    const rhi::TextureDesc desc{
        .format = rhi::Format::RGBA32F, .width = in.width, .height = in.height, .usage = rhi::kTextureStorage | rhi::kTextureSampled};
    if (!accum_ || accum_->width() != in.width || accum_->height() != in.height) {
        // Checked before the old sums are freed, so a refusal leaves them as they were.
        if (lowest_ > 0) throw rhi::Error("path_trace: the accumulation changed size without a restart");
        group_.reset();
        accum_ = s_.device.create_texture({.type = rhi::TextureType::Tex2DArray,
                                           .format = rhi::Format::R32F,
                                           .width = in.width,
                                           .height = in.height,
                                           .layers = kSumLayers,
                                           .usage = rhi::kTextureStorage,
                                           .name = "path trace sums"});
        restart_ = true;
    }
    if (!stats_) stats_ = s_.device.create_buffer({.size = 16, .usage = rhi::kBufferStorage, .name = "path trace ray count"});
    const uint32_t zero[4] = {0, 0, 0, 0};
    s_.device.write_buffer(*stats_, 0, std::as_bytes(std::span(zero)));
    const bool restart = restart_;
    restart_ = false;
    const uint32_t target = target_;
    const uint32_t count = std::min({chunk_, std::max(1u, ref.dispatch_samples), target_ - lowest_});
    dispatched_ = count;
    const uint32_t first = lowest_;
    const FgTexture sums = graph.import("path trace sums", *accum_);
    const std::string why = std::string("path-traced reference (") + to_string(ref.view) + ", samples " + std::to_string(first + 1) + ".." +
                            std::to_string(first + count) + (scene_->material_ext ? "; variant: material extensions" : "") + ")";
    return graph.add_pass<PathTraceData>(
        "path_trace", PassKind::Compute, PassNeed::yes(why),
        [&](PassBuilder& b, PathTraceData& data) {
            data.lut = graph.import("brdf lut", *in.brdf_lut, in.lut_generation);
            b.sample(data.lut);
            b.sample(graph.import("path trace environment", *scene_->env));
            b.storage(sums);
            data.hdr = b.storage(b.create_color("hdr", desc));
        },
        [this, in, ref, target, count, restart, desc](rhi::CommandList& cmd, const PassContext& ctx, const PathTraceData& data) {
            SceneData& d = *scene_;
            // Kept while the scene data and the sums stay (prepare() and a new size reset it)
            // and the LUT and the "hdr" target keep their generations.
            // The material-extension variant (path_trace_ext.comp, binding 15) only for a scene
            // whose materials use one.
            const bool ext = d.material_ext != nullptr;
            const rhi::BindGroup& group = group_.get({ctx.generation(data.lut), ctx.generation(data.hdr)}, [&] {
                rhi::BindGroupDesc desc{.layout = ext ? ext_layout_.get() : layout_.get(),
                                        .entries = {{.binding = 0, .buffer = d.geometry.get()},
                                                    {.binding = 1, .buffer = d.floats.get()},
                                                    {.binding = 2, .buffer = d.words.get()},
                                                    {.binding = 3, .buffer = d.tables.get()},
                                                    {.binding = 4, .buffer = d.instances.get()},
                                                    {.binding = 9, .texture = d.env, .sampler = cube_sampler_.get()},
                                                    {.binding = 10, .texture = ctx.texture(data.lut), .sampler = linear_.get()},
                                                    {.binding = 11, .texture = accum_.get()},
                                                    {.binding = 13, .texture = ctx.texture(data.hdr)},
                                                    {.binding = 14, .buffer = stats_.get()}},
                                        .name = "path trace"};
                if (ext) desc.entries.push_back({.binding = 15, .buffer = d.material_ext.get()});
                return s_.device.create_bind_group(desc);
            });
            if (!pipeline_ || pipeline_ext_ != ext) {
                pipeline_ext_ = ext;
                pipeline_ = s_.device.create_compute_pipeline(
                    {.compute = &s_.shaders.get(ext ? "path_trace_ext.comp" : "path_trace.comp"),
                     .layout = {.groups = {s_.layouts.frame.get(), nullptr, nullptr, ext ? ext_layout_.get() : layout_.get()},
                                .push_constant_size = sizeof(PathTracePush)},
                     .name = ext ? "path trace (material extensions)" : "path trace"});
            }
            const CameraView& cam = in.camera;
            PathTracePush push{};
            const float pixel_angle = cam.perspective ? 2.0f * std::tan(cam.yfov * 0.5f) / float(in.height) : 0.0f;
            const float ortho_pixel = cam.perspective ? 0.0f : 2.0f / (std::abs(cam.projection[1][1]) * float(in.height));
            push.camera = glm::vec4(pixel_angle, ortho_pixel, cam.znear, cam.perspective ? 1.0f : 0.0f);
            if (ref.probes.dims[0] > 0) {
                // The probe atlas: the cone's spread is a cell's angular size (4 pi / 256 sr).
                push.camera = glm::vec4(std::sqrt(4.0f * 3.14159265f / float(kProbeTile * kProbeTile)), 0.0f, 0.0f, 2.0f);
                push.probe_origin = glm::vec4(ref.probes.origin[0], ref.probes.origin[1], ref.probes.origin[2], float(ref.probes.dims[1]));
                push.probe_step = glm::vec4(ref.probes.step[0], ref.probes.step[1], ref.probes.step[2], 0.0f);
            }
            // a: 0 no environment, 1 an environment the camera sees, 2 one that only lights.
            push.background =
                glm::vec4(glm::vec3(in.settings.background), d.env_texels == 0 ? 0.0f : (in.environment_visible ? 1.0f : 2.0f));
            push.counts[0] = target;
            push.counts[1] = count;
            push.counts[2] = uint32_t(ref.view);
            push.counts[3] = std::min(ref.max_bounces, 64u);
            push.env[0] = d.env_face;
            push.env[1] = d.env_texels;
            push.env[2] = ref.seed;
            push.env[3] = restart ? 1u : 0u;
            push.params = glm::vec4(std::max(ref.ao_radius, 1e-4f), 2.0f, ref.pixel == PixelFilter::Centre ? 1.0f : 0.0f, 0.0f);
            std::copy(std::begin(d.bases), std::end(d.bases), push.bases);
            cmd.set_pipeline(*pipeline_);
            cmd.set_bind_group(0, *in.frame_group);
            cmd.set_bind_group(3, group);
            cmd.push_constants(&push, sizeof(push));
            cmd.dispatch((desc.width + 7) / 8, (desc.height + 7) / 8);
        });
}

std::vector<std::vector<float>> PathTracePass::read_sums() {
    std::vector<std::vector<float>> layers;
    if (!accum_ || samples_ == 0) return layers;
    layers.resize(kSumLayers);
    for (uint32_t k = 0; k < kSumLayers; ++k) {
        const auto bytes = s_.device.read_texture(*accum_, 0, k);
        layers[k].resize(bytes.size() / 4);
        std::memcpy(layers[k].data(), bytes.data(), bytes.size());
    }
    return layers;
}

ReferenceNoise PathTracePass::noise() {
    ReferenceNoise r;
    r.samples = samples_;
    if (!accum_ || samples_ == 0) return r;
    // Layer k of pixel i (path_trace.comp's pt_accum): 0-3 the sum of (r, g, b, luminance); 4
    // the sum of luminance^2, 5 the pixel's samples, 7 the rejected samples.
    const std::vector<std::vector<float>> layers = read_sums();
    const size_t px = layers[0].size();
    auto plane = [&](size_t i, size_t k) { return layers[k][i]; };
    std::vector<double> errors(px);
    double lum = 0.0, err = 0.0;
    for (size_t i = 0; i < px; ++i) {
        const double n = std::max(1.0f, plane(i, 5));
        const double mean = plane(i, 3) / n;
        const double var = n > 1 ? std::max(0.0, (plane(i, 4) / n - mean * mean) * n / (n - 1.0)) : 0.0;
        errors[i] = std::sqrt(var / n);
        lum += mean;
        err += errors[i];
        r.rejected += uint64_t(plane(i, 7));
    }
    r.mean_luminance = lum / double(px);
    r.mean_std_error = err / double(px);
    r.relative_std_error = r.mean_luminance > 0 ? r.mean_std_error / r.mean_luminance : 0.0;
    std::nth_element(errors.begin(), errors.begin() + std::ptrdiff_t(px * 99 / 100), errors.end());
    r.p99_std_error = errors[px * 99 / 100];
    return r;
}

const char* to_string(ReferenceView v) {
    switch (v) {
        case ReferenceView::Full: return "full";
        case ReferenceView::ShadowVisibility: return "shadow-visibility";
        case ReferenceView::AmbientOcclusion: return "ao";
        case ReferenceView::IblOneBounce: return "ibl-one-bounce";
    }
    return "?";
}

bool parse_reference_view(const std::string& name, ReferenceView& out) {
    for (auto v : {ReferenceView::Full, ReferenceView::ShadowVisibility, ReferenceView::AmbientOcclusion, ReferenceView::IblOneBounce})
        if (name == to_string(v)) return out = v, true;
    return false;
}

}  // namespace hm::renderer

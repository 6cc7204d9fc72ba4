#include "hm/renderer/ibl.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <span>

#include "hm/rhi/pipeline_cache.h"

namespace hm::renderer {

std::vector<std::vector<float>> equirect_to_cube(const scene::Image& img, uint32_t n) {
    std::vector<std::vector<float>> faces(6, std::vector<float>(size_t(n) * n * 4));
    auto fetch = [&](int x, int y, int c) {
        x = (x % int(img.width) + int(img.width)) % int(img.width);
        y = std::clamp(y, 0, int(img.height) - 1);
        const size_t i = (size_t(y) * img.width + x) * 4 + c;
        return img.hdr ? img.rgba32f[i] : float(img.rgba8[i]) / 255.0f;
    };
    for (uint32_t f = 0; f < 6; ++f)
        for (uint32_t y = 0; y < n; ++y)
            for (uint32_t x = 0; x < n; ++x) {
                // Vulkan/GL cube face orientation (s, t in [-1, 1], t down the rows).
                const float s = 2.0f * (x + 0.5f) / n - 1.0f, t = 2.0f * (y + 0.5f) / n - 1.0f;
                glm::vec3 d = cube_face_direction<glm::vec3>(f, s, t);
                d = glm::normalize(d);
                const float u = 0.5f + std::atan2(d.x, -d.z) / (2.0f * float(M_PI));
                const float v = std::acos(std::clamp(d.y, -1.0f, 1.0f)) / float(M_PI);
                const float px = u * img.width - 0.5f, py = v * img.height - 0.5f;
                const int x0 = int(std::floor(px)), y0 = int(std::floor(py));
                const float fx = px - x0, fy = py - y0;
                float* out = &faces[f][(size_t(y) * n + x) * 4];
                for (int c = 0; c < 3; ++c)
                    out[c] = (fetch(x0, y0, c) * (1 - fx) + fetch(x0 + 1, y0, c) * fx) * (1 - fy) +
                             (fetch(x0, y0 + 1, c) * (1 - fx) + fetch(x0 + 1, y0 + 1, c) * fx) * fy;
                out[3] = 1.0f;
            }
    return faces;
}
namespace {

constexpr uint32_t kCacheMagic = 0x4C424948;  // "HIBL"
constexpr uint32_t kCacheVersion = 1;

uint32_t mip_levels(uint32_t size) {
    uint32_t n = 1;
    while ((size >> n) > 0) ++n;
    return n;
}

}  // namespace

std::vector<std::vector<float>> downsample_cube(const std::vector<std::vector<float>>& faces, uint32_t n) {
    const uint32_t h = std::max(1u, n / 2);
    std::vector<std::vector<float>> out(6, std::vector<float>(size_t(h) * h * 4));
    for (uint32_t f = 0; f < 6; ++f)
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < h; ++x)
                for (uint32_t c = 0; c < 4; ++c) {
                    float s = 0;
                    for (uint32_t dy = 0; dy < 2; ++dy)
                        for (uint32_t dx = 0; dx < 2; ++dx)
                            s += faces[f][((std::min(2 * y + dy, n - 1)) * size_t(n) + std::min(2 * x + dx, n - 1)) * 4 + c];
                    out[f][(size_t(y) * h + x) * 4 + c] = s * 0.25f;
                }
    return out;
}

std::array<glm::vec4, 9> project_sh_irradiance(const std::vector<std::vector<float>>& faces, uint32_t n) {
    std::array<glm::dvec3, 9> sh{};
    double total = 0;
    for (uint32_t f = 0; f < 6; ++f)
        for (uint32_t y = 0; y < n; ++y)
            for (uint32_t x = 0; x < n; ++x) {
                const double s = 2.0 * (x + 0.5) / n - 1.0, t = 2.0 * (y + 0.5) / n - 1.0;
                glm::dvec3 d = cube_face_direction<glm::dvec3>(f, s, t);
                const double len2 = glm::dot(d, d);
                d /= std::sqrt(len2);
                const double dw = (4.0 / (n * double(n))) / (len2 * std::sqrt(len2));  // texel solid angle
                total += dw;
                const float* px = &faces[f][(size_t(y) * n + x) * 4];
                const glm::dvec3 L(px[0], px[1], px[2]);
                const std::array<double, 9> Y = sh9_basis(d);
                for (int i = 0; i < 9; ++i) sh[i] += L * Y[i] * dw;
            }
    // Normalise the texel solid angles to exactly 4 pi, then fold in the clamped-cosine
    // convolution (A0 = pi, A1 = 2pi/3, A2 = pi/4, Ramamoorthi & Hanrahan) and 1/pi.
    const double norm = 4.0 * M_PI / total;
    std::array<glm::vec4, 9> out{};
    for (int i = 0; i < 9; ++i) out[i] = glm::vec4(glm::vec3(sh[i] * norm * kShIrradianceBand[i]), 0.0f);
    return out;
}

std::array<double, 9> sh9_basis(const glm::dvec3& d) {
    return {0.282095,
            0.488603 * d.y,
            0.488603 * d.z,
            0.488603 * d.x,
            1.092548 * d.x * d.y,
            1.092548 * d.y * d.z,
            0.315392 * (3 * d.z * d.z - 1),
            1.092548 * d.x * d.z,
            0.546274 * (d.x * d.x - d.y * d.y)};
}

std::unique_ptr<rhi::Texture> bake_brdf_lut(rhi::Device& device, ShaderLibrary& shaders, const IblSettings& s) {
    auto lut = device.create_texture({.format = rhi::Format::RG16F,
                                      .width = s.lut_size,
                                      .height = s.lut_size,
                                      .usage = rhi::kTextureStorage | rhi::kTextureSampled,
                                      .name = "brdf lut"});
    auto layout = device.create_bind_group_layout(
        {.entries =
             {{.binding = 0, .type = rhi::BindingType::StorageTexture, .stages = rhi::kStageCompute, .storage_format = rhi::Format::RG16F}},
         .name = "brdf lut bake"});
    auto pipeline = device.create_compute_pipeline(
        {.compute = &shaders.get("ibl_brdf_lut.comp"), .layout = {.groups = {layout.get()}, .push_constant_size = 16}, .name = "brdf lut"});
    auto group = device.create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .texture = lut.get()}}, .name = "brdf lut"});
    auto cmd = device.begin_commands();
    cmd->begin_compute_pass({.storage = {lut.get()}, .name = "brdf lut"});
    cmd->set_pipeline(*pipeline);
    cmd->set_bind_group(0, *group);
    const uint32_t push[4] = {s.lut_size, s.lut_samples, 0, 0};
    cmd->push_constants(push, sizeof(push));
    cmd->dispatch((s.lut_size + 7) / 8, (s.lut_size + 7) / 8);
    cmd->end_compute_pass();
    device.submit(*cmd);
    device.wait_idle();
    return lut;
}

IblEnvironment bake_environment(rhi::Device& device, ShaderLibrary& shaders, const scene::Environment& env, const IblSettings& s,
                                const std::filesystem::path& cache_dir, const ProgressFn& progress) {
    const auto t0 = std::chrono::steady_clock::now();
    IblEnvironment out;
    const uint32_t face = std::clamp(env.equirect.height / 2, 16u, 512u);
    // Source cube with a box-filtered mip chain (the prefilter picks source mips by PDF).
    std::vector<std::vector<std::vector<float>>> mips{equirect_to_cube(env.equirect, face)};
    for (uint32_t n = face; n > 1; n /= 2) mips.push_back(downsample_cube(mips.back(), n));
    out.cube = device.create_texture({.type = rhi::TextureType::Cube,
                                      .format = rhi::Format::RGBA32F,
                                      .width = face,
                                      .height = face,
                                      .layers = 6,
                                      .mips = uint32_t(mips.size()),
                                      .name = "environment " + env.path});
    for (uint32_t m = 0; m < mips.size(); ++m)
        for (uint32_t f = 0; f < 6; ++f) device.write_texture(*out.cube, m, f, std::as_bytes(std::span(mips[m][f])));
    out.sh = project_sh_irradiance(mips[0], face);

    const uint32_t size = std::min(s.prefilter_size, face);
    out.prefiltered_mips = std::max(1u, std::min(mip_levels(size), 6u));  // roughness steps; 4 px at the last
    out.prefiltered = device.create_texture({.type = rhi::TextureType::Cube,
                                             .format = rhi::Format::RGBA16F,
                                             .width = size,
                                             .height = size,
                                             .layers = 6,
                                             .mips = out.prefiltered_mips,
                                             .usage = rhi::kTextureStorage | rhi::kTextureSampled,
                                             .name = "prefiltered " + env.path});

    // Disk cache: content hash of the pixels and every setting that changes the result.
    // The seed the bake cache has always used (not FNV's offset basis), so existing cache files
    // keep their names.
    uint64_t key = rhi::fnv1a64(std::as_bytes(std::span(env.equirect.rgba32f)), 1469598103934665603ull);
    const uint32_t params[5] = {env.equirect.width, env.equirect.height, size, s.prefilter_samples, kCacheVersion};
    key = rhi::fnv1a64(std::as_bytes(std::span(params)), key);
    std::filesystem::path cache_file;
    if (!cache_dir.empty()) {
        char name[64];
        std::snprintf(name, sizeof(name), "ibl-%016llx.bin", (unsigned long long)key);
        cache_file = cache_dir / name;
        std::ifstream in(cache_file, std::ios::binary);
        uint32_t header[3] = {};
        if (in.read(reinterpret_cast<char*>(header), sizeof(header)) && header[0] == kCacheMagic && header[1] == kCacheVersion &&
            header[2] == out.prefiltered_mips) {
            bool ok = true;
            for (uint32_t m = 0; m < out.prefiltered_mips && ok; ++m)
                for (uint32_t f = 0; f < 6 && ok; ++f) {
                    std::vector<std::byte> bytes(size_t(out.prefiltered->width(m)) * out.prefiltered->height(m) * 8);
                    ok = bool(in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size())));
                    if (ok) device.write_texture(*out.prefiltered, m, f, bytes);
                }
            if (ok) {
                out.from_cache = true;
                out.bake_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
                return out;
            }
        }
    }

    auto layout = device.create_bind_group_layout({.entries = {{.binding = 0,
                                                                .type = rhi::BindingType::SampledTexture,
                                                                .stages = rhi::kStageCompute,
                                                                .texture_type = rhi::TextureType::Cube},
                                                               {.binding = 1,
                                                                .type = rhi::BindingType::StorageTexture,
                                                                .stages = rhi::kStageCompute,
                                                                .texture_type = rhi::TextureType::Cube,
                                                                .storage_format = rhi::Format::RGBA16F}},
                                                   .name = "prefilter"});
    auto pipeline = device.create_compute_pipeline({.compute = &shaders.get("ibl_prefilter.comp"),
                                                    .layout = {.groups = {layout.get()}, .push_constant_size = 32},
                                                    .name = "prefilter"});
    auto sampler = device.create_sampler(
        {.wrap_u = rhi::Wrap::ClampToEdge, .wrap_v = rhi::Wrap::ClampToEdge, .wrap_w = rhi::Wrap::ClampToEdge, .name = "prefilter source"});
    for (uint32_t m = 0; m < out.prefiltered_mips; ++m) {
        if (progress) progress("prefilter mip " + std::to_string(m + 1) + "/" + std::to_string(out.prefiltered_mips));
        auto group = device.create_bind_group({.layout = layout.get(),
                                               .entries = {{.binding = 0, .texture = out.cube.get(), .sampler = sampler.get()},
                                                           {.binding = 1, .texture = out.prefiltered.get(), .mip = m}},
                                               .name = "prefilter mip " + std::to_string(m)});
        struct {
            uint32_t params[4];
            float roughness[4];
        } push{{out.prefiltered->width(m), s.prefilter_samples, face, uint32_t(mips.size())},
               {out.prefiltered_mips > 1 ? float(m) / float(out.prefiltered_mips - 1) : 0.0f, 0, 0, 0}};
        auto cmd = device.begin_commands();
        cmd->begin_compute_pass({.sampled = {out.cube.get()}, .storage = {out.prefiltered.get()}, .name = "prefilter"});
        cmd->set_pipeline(*pipeline);
        cmd->set_bind_group(0, *group);
        cmd->push_constants(&push, sizeof(push));
        const uint32_t g = (out.prefiltered->width(m) + 7) / 8;
        cmd->dispatch(g, g, 6);
        cmd->end_compute_pass();
        device.submit(*cmd);
        device.wait_idle();
    }
    if (!cache_file.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(cache_dir, ec);
        const auto tmp = cache_file.string() + ".tmp";
        std::ofstream o(tmp, std::ios::binary);
        const uint32_t header[3] = {kCacheMagic, kCacheVersion, out.prefiltered_mips};
        o.write(reinterpret_cast<const char*>(header), sizeof(header));
        for (uint32_t m = 0; m < out.prefiltered_mips; ++m)
            for (uint32_t f = 0; f < 6; ++f) {
                const auto bytes = device.read_texture(*out.prefiltered, m, f);
                o.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
            }
        o.close();
        if (o) std::filesystem::rename(tmp, cache_file, ec);  // atomic: a crash never leaves half a cache
    }
    out.bake_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace hm::renderer

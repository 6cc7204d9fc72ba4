// hm_sweep (issue 6, "Show what accuracy costs in time"): renders the demo scene with the
// synthetic sky at a supersampled reference (every knob at its highest), then one series per
// knob (that knob varied, the others at the "high" preset) and the four presets; per
// configuration: median per-pass GPU times and the error of the HDR buffer against the
// reference. Writes PREFIX.csv, PREFIX.md and (with gnuplot) PREFIX.png (+ PREFIX.gp/.dat).
//
// Error definitions (all over the RGB channels of the HDR buffer, alpha ignored):
//   rmse_display  root mean square error of the display image: exposure (1), ACES (Narkowicz,
//                 the renderer's default curve, clamped to [0, 1]) then sRGB encoding
//   psnr_db       PSNR of the same display image, peak 1
//   rmse_hdr      root mean square error in linear HDR radiance (dominated by a few specular
//                 fireflies of the sun and the 3-lux light on the smooth spheres: read with care)
//   psnr_hdr_db   PSNR in linear HDR relative to the reference's peak channel value
//   max_abs_err   the largest absolute channel error in linear HDR
//   frac_visible  fraction of pixels where some channel of the display image (as for psnr_db)
//                 differs from the reference's by more than 1/255 (one 8-bit code)
//   rmse_display_1x, frac_visible_1x
//                 the same against the reference preset rendered at 1x (no supersampling): the
//                 error the knob causes, without the 1x aliasing floor no knob changes; the
//                 Pareto front, the presets table and the plot use rmse_display_1x
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "hm/renderer/renderer.h"
#include "hm/rhi/device.h"
#include "hm/scene/builtin_scenes.h"
#include "stats.h"

using namespace hm;

namespace {

struct Options {
    std::string backend = "vulkan";
    bool egl = true;
    std::string adapter;
    uint32_t w = 320, h = 180;
    uint32_t frames = 3;
    std::string out = "bench/results/sweep";
};



struct Config {
    std::string knob, value;
    renderer::RenderSettings rs;  // rs.ibl's prefilter settings also drive the environment bake
};

struct Result {
    Config cfg;
    std::map<std::string, double> pass_ms;  // median per pass
    double total_ms = 0, bake_ms = 0, first_frame_ms = 0;
    double rmse = 0, rmse_hdr = 0, psnr = 0, psnr_hdr = 0, max_err = 0, frac = 0;
    // Against the reference preset rendered at the same (1x) resolution: the error the knobs
    // cause, without the aliasing of a 1x render that no knob changes. Front and plot use it.
    double rmse_knob = 0, frac_knob = 0;
    bool pareto = false;
};


class Sweep {
public:
    Sweep(const Options& o) : o_(o) {
        rhi::DeviceDesc d;
        d.backend = o.backend == "vulkan" ? rhi::Backend::Vulkan : rhi::Backend::GL;
        d.gl_context = o.egl ? rhi::GlContext::Egl : rhi::GlContext::Osmesa;
        d.adapter = o.adapter;
        device_ = rhi::create_device(d);
        const auto& i = device_->info();
        device_name_ = i.device_name + " / " + i.api_version + " / " + i.driver;
        renderer_ = std::make_unique<renderer::Renderer>(*device_);
        scene_ = scene::make_demo_scene();
        scene_.environment = scene::make_synthetic_sky();
    }
    const std::string& device_name() const { return device_name_; }
    std::vector<std::string> pass_order;

    // Renders `cfg` at `scale` x the output size; returns the HDR (RGB floats) box-downsampled
    // to the output size, and fills the timings of `r`.
    std::vector<float> run(const Config& cfg, uint32_t scale, Result& r) {
        using clock = std::chrono::steady_clock;
        if (!baked_ || !renderer::same_environment_bake(cfg.rs.ibl, bake_)) {
            const auto t0 = clock::now();
            renderer::SceneOptions so;
            so.ibl = cfg.rs.ibl;
            renderer_->set_scene(scene_, so);
            r.bake_ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
            bake_ = cfg.rs.ibl;
            baked_ = true;
        }
        const uint32_t W = o_.w * scale, H = o_.h * scale;
        auto output = device_->create_texture({.format = rhi::Format::RGBA8_SRGB, .width = W, .height = H,
                                               .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled, .name = "output"});
        const float aspect = float(W) / float(H);
        const auto cam = renderer::from_scene_camera(scene_.cameras.at(0), aspect, scene_.bounds_min, scene_.bounds_max);
        std::map<std::string, std::vector<double>> ms;
        std::vector<double> total;
        for (uint32_t f = 0; f < 1 + o_.frames; ++f) {
            const auto t0 = clock::now();
            const auto fr = renderer_->render(cam, cfg.rs, *output);
            if (f == 0) {
                r.first_frame_ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
                continue;  // warm-up (absorbs the BRDF LUT bake and pipeline creation)
            }
            double sum = 0;
            for (const auto& t : fr.timers) {
                if (std::find(pass_order.begin(), pass_order.end(), t.name) == pass_order.end()) pass_order.push_back(t.name);
                ms[t.name].push_back(t.ms);
                sum += t.ms;
            }
            total.push_back(sum);
        }
        for (auto& [k, v] : ms) r.pass_ms[k] = bench::summarize(v).median;
        r.total_ms = bench::summarize(total).median;
        for (const auto& m : device_->take_messages()) std::fprintf(stderr, "message: %s\n", m.text.c_str());

        const rhi::Texture* hdr = renderer_->hdr();
        if (!hdr) throw std::runtime_error("no HDR buffer (forward pass did not run)");
        const auto bytes = device_->read_texture(*hdr);
        if (bytes.size() != size_t(W) * H * 8) throw std::runtime_error("unexpected HDR size/format (want RGBA16F)");
        std::vector<float> out(size_t(o_.w) * o_.h * 3, 0.0f);
        const float inv = 1.0f / float(scale * scale);
        for (uint32_t y = 0; y < H; ++y)
            for (uint32_t x = 0; x < W; ++x) {
                uint16_t px[4];
                std::memcpy(px, bytes.data() + (size_t(y) * W + x) * 8, 8);
                float* o = &out[(size_t(y / scale) * o_.w + x / scale) * 3];
                for (int c = 0; c < 3; ++c) o[c] += rhi::half_to_float(px[c]) * inv;
            }
        return out;
    }

private:
    Options o_;
    std::unique_ptr<rhi::Device> device_;
    std::unique_ptr<renderer::Renderer> renderer_;
    scene::Scene scene_;
    std::string device_name_;
    renderer::IblSettings bake_;
    bool baked_ = false;
};

float aces(float x) {
    x = std::clamp(std::isfinite(x) ? x : 0.0f, 0.0f, 65504.0f);
    return std::clamp(x * (2.51f * x + 0.03f) / (x * (2.43f * x + 0.59f) + 0.14f), 0.0f, 1.0f);
}
float srgb(float c) { return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f; }
float display(float hdr, float exposure) { return srgb(aces(hdr * exposure)); }

void compare(const std::vector<float>& ref, const std::vector<float>& img, float exposure, Result& r) {
    double se = 0, se_d = 0, peak = 0, worst = 0;
    size_t over = 0;
    const size_t n = ref.size() / 3;
    for (size_t i = 0; i < n; ++i) {
        bool vis = false;
        for (int c = 0; c < 3; ++c) {
            const double a = ref[i * 3 + c], b = img[i * 3 + c];
            const double e = std::isfinite(b) ? b - a : 1e30;
            se += e * e;
            worst = std::max(worst, std::abs(e));
            peak = std::max(peak, a);
            const double d = double(display(float(b), exposure)) - display(float(a), exposure);
            se_d += d * d;
            if (std::abs(d) > 1.0 / 255.0) vis = true;
        }
        if (vis) ++over;
    }
    const double mse = se / double(ref.size()), mse_d = se_d / double(ref.size());
    r.rmse_hdr = std::sqrt(mse);
    r.rmse = std::sqrt(mse_d);
    r.psnr = mse_d > 0 ? 10.0 * std::log10(1.0 / mse_d) : 999.0;
    r.psnr_hdr = mse > 0 ? 10.0 * std::log10(peak * peak / mse) : 999.0;
    r.max_err = worst;
    r.frac = double(over) / double(n);
}

std::vector<Config> configs() {
    using namespace renderer;
    Config high;
    apply_quality(high.rs, Quality::High);
    std::vector<Config> v;
    auto add = [&](const std::string& knob, const std::string& value, auto&& edit) {
        Config c = high;
        c.knob = knob;
        c.value = value;
        edit(c);
        v.push_back(c);
    };
    for (uint32_t r : {512u, 1024u, 2048u, 4096u})
        add("shadow_resolution", std::to_string(r), [&](Config& c) { c.rs.shadow.resolution = r; });
    for (uint32_t n : {1u, 2u, 3u, 4u})
        add("shadow_cascades", std::to_string(n), [&](Config& c) { c.rs.shadow.cascades = n; });
    for (int p : {0, 1, 2, 3}) add("pcf_radius", std::to_string(p), [&](Config& c) { c.rs.shadow.pcf_radius = p; });
    add("ao_directions", "off", [&](Config& c) { c.rs.ao.enabled = false; });
    for (uint32_t d : {1u, 2u, 4u, 8u})
        add("ao_directions", std::to_string(d), [&](Config& c) { c.rs.ao.directions = d; });
    for (uint32_t s : {2u, 3u, 6u, 12u}) add("ao_steps", std::to_string(s), [&](Config& c) { c.rs.ao.steps = s; });
    add("contact_steps", "off", [&](Config& c) { c.rs.contact.enabled = false; });
    for (uint32_t s : {4u, 8u, 16u, 32u, 64u})
        add("contact_steps", std::to_string(s), [&](Config& c) { c.rs.contact.steps = s; });
    for (uint32_t s : {32u, 64u, 128u, 256u, 512u, 1024u})
        add("prefilter_samples", std::to_string(s), [&](Config& c) { c.rs.ibl.prefilter_samples = s; });
    for (uint32_t s : {32u, 64u, 128u, 256u})
        add("prefilter_size", std::to_string(s), [&](Config& c) { c.rs.ibl.prefilter_size = s; });
    for (uint32_t s : {16u, 32u, 64u, 128u}) add("lut_size", std::to_string(s), [&](Config& c) { c.rs.ibl.lut_size = s; });
    for (uint32_t s : {64u, 128u, 256u, 512u, 1024u})
        add("lut_samples", std::to_string(s), [&](Config& c) { c.rs.ibl.lut_samples = s; });
    for (auto q : {Quality::Low, Quality::Medium, Quality::High, Quality::Reference}) {
        Config c;  // the preset alone, on default settings (as the viewer's --quality does)
        c.knob = "preset";
        c.value = to_string(q);
        apply_quality(c.rs, q);
        v.push_back(c);
    }
    return v;
}

// The reference: the "reference" preset (every knob at the highest value the sweep tries),
// rendered at 2x2 supersampling and box-downsampled.
Config reference_config() {
    Config c;
    c.knob = "reference";
    c.value = "ss2x";
    renderer::apply_quality(c.rs, renderer::Quality::Reference);
    return c;
}

void usage() {
    std::puts(R"(hm_sweep: accuracy against time, per quality knob (issue 6)
  --backend vulkan|gl      (default vulkan)
  --gl-context egl|osmesa  GL context provider (default egl)
  --adapter TEXT           GPU / EGL device name substring
  --size WxH               output size (default 320x180; the reference renders at 2x and is box-downsampled)
  --frames N               timed frames per configuration after 1 warm-up frame (default 3)
  --out PREFIX             writes PREFIX.csv, PREFIX.md, PREFIX.gp, PREFIX.dat, PREFIX.png (default bench/results/sweep))");
}

std::string fmt(double v, const char* f = "%.3f") {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto v = [&]() -> std::string {
            if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
            return argv[++i];
        };
        if (a == "--backend") o.backend = v();
        else if (a == "--gl-context") o.egl = v() == "egl";
        else if (a == "--adapter") o.adapter = v();
        else if (a == "--size") {
            const auto s = v();
            if (std::sscanf(s.c_str(), "%ux%u", &o.w, &o.h) != 2) throw std::runtime_error("--size WxH");
        } else if (a == "--frames") o.frames = uint32_t(std::stoul(v()));
        else if (a == "--out") o.out = v();
        else if (a == "-h" || a == "--help") {
            usage();
            return 0;
        } else {
            usage();
            return 2;
        }
    }
    if (o.backend != "vulkan" && o.backend != "gl") throw std::runtime_error("--backend vulkan|gl");
    const auto t_start = std::chrono::steady_clock::now();
    Sweep sweep(o);
    std::printf("device: %s (%s)\n", sweep.device_name().c_str(), o.backend.c_str());
    const float exposure = 1.0f;

    Result ref;
    ref.cfg = reference_config();
    const auto ref_img = sweep.run(ref.cfg, 2, ref);
    std::printf("%-18s %-9s total %8.3f ms (2x2 supersampled, %ux%u)\n", "reference", "ss2x", ref.total_ms, o.w * 2, o.h * 2);

    Result ref1;
    ref1.cfg = reference_config();
    ref1.cfg.value = "1x";
    const auto ref1_img = sweep.run(ref1.cfg, 1, ref1);
    compare(ref_img, ref1_img, exposure, ref1);
    std::printf("%-18s %-9s total %8.3f ms | rmse(display) vs ss2x %.5f: the floor of every 1x render\n", "reference", "1x", ref1.total_ms, ref1.rmse);

    std::vector<Result> results;
    for (const auto& c : configs()) {
        Result r;
        r.cfg = c;
        const auto img = sweep.run(c, 1, r);
        compare(ref_img, img, exposure, r);
        {
            Result k;
            compare(ref1_img, img, exposure, k);
            r.rmse_knob = k.rmse;
            r.frac_knob = k.frac;
        }
        std::printf("%-18s %-9s total %8.3f ms | rmse(display) %.5f psnr %6.2f dB | max %.4f | visible %.4f | 1x: rmse %.5f visible %.4f%s\n",
                    c.knob.c_str(), c.value.c_str(), r.total_ms, r.rmse, r.psnr, r.max_err, r.frac, r.rmse_knob, r.frac_knob,
                    r.bake_ms > 0 ? (" | bake " + fmt(r.bake_ms, "%.0f") + " ms").c_str() : "");
        std::fflush(stdout);
        results.push_back(r);
    }
    // Pareto front over (total GPU ms, RMSE against the 1x reference preset), both minimised.
    for (auto& a : results) {
        a.pareto = true;
        for (const auto& b : results)
            if (&a != &b && b.total_ms <= a.total_ms && b.rmse_knob <= a.rmse_knob && (b.total_ms < a.total_ms || b.rmse_knob < a.rmse_knob)) {
                a.pareto = false;
                break;
            }
    }

    const auto& passes = sweep.pass_order;
    std::filesystem::path prefix(o.out);
    if (prefix.has_parent_path()) std::filesystem::create_directories(prefix.parent_path());
    {
        std::ofstream f(o.out + ".csv");
        f << "knob,value,backend,width,height,frames";
        for (const auto& p : passes) f << "," << p << "_ms";
        f << ",total_ms,bake_ms,first_frame_ms,rmse_display,psnr_db,rmse_hdr,psnr_hdr_db,max_abs_err,frac_visible,rmse_display_1x,frac_visible_1x,pareto,device\n";
        auto row = [&](const Result& r) {
            f << r.cfg.knob << "," << r.cfg.value << "," << o.backend << "," << (r.cfg.value == "ss2x" ? 2 * o.w : o.w) << ","
              << (r.cfg.value == "ss2x" ? 2 * o.h : o.h) << "," << o.frames;
            for (const auto& p : passes) f << "," << (r.pass_ms.count(p) ? fmt(r.pass_ms.at(p), "%.4f") : "");
            f << "," << fmt(r.total_ms, "%.4f") << "," << fmt(r.bake_ms, "%.1f") << "," << fmt(r.first_frame_ms, "%.1f") << ","
              << fmt(r.rmse, "%.6g") << "," << fmt(r.psnr, "%.3f") << "," << fmt(r.rmse_hdr, "%.6g") << "," << fmt(r.psnr_hdr, "%.3f") << ","
              << fmt(r.max_err, "%.6g") << "," << fmt(r.frac, "%.6f") << "," << fmt(r.rmse_knob, "%.6g") << "," << fmt(r.frac_knob, "%.6f") << ","
              << (r.pareto ? 1 : 0) << ",\""
              << sweep.device_name() << "\"\n";
        };
        row(ref);
        row(ref1);
        for (const auto& r : results) row(r);
    }
    {
        std::ofstream f(o.out + ".md");
        f << "# hm_sweep: accuracy against time\n\n";
        f << "Device: " << sweep.device_name() << " (`--backend " << o.backend << "`), " << o.w << "x" << o.h << ", median of "
          << o.frames << " frames after 1 warm-up. Reference: every knob at its highest, rendered at " << 2 * o.w << "x"
          << 2 * o.h << " and box-downsampled (its own GPU time: " << fmt(ref.total_ms, "%.2f") << " ms at 4x the pixels).\n\n";
        f << "Errors against the reference: `RMSE` and `PSNR` on the display image (exposure 1, ACES "
             "Narkowicz clamped to [0, 1], sRGB encoded, peak 1); `RMSE HDR`, `max HDR` = in linear HDR radiance (dominated by specular fireflies); `visible` = fraction of pixels with a display-channel difference > 1/255. "
             "`RMSE 1x`, `visible 1x` = the same against the reference preset rendered at " << o.w << "x" << o.h
          << " (no supersampling): the error the knob itself causes. Against the supersampled reference every 1x render "
             "keeps a floor of RMSE " << fmt(ref1.rmse, "%.5f") << " (the reference preset at 1x: its aliasing, which no knob changes), "
             "which hides the knobs' differences; so the Pareto front `P`, the presets table and the plot use `RMSE 1x`. "
             "`bake` = environment prefilter bake (CPU wall clock of set_scene), paid once per scene, not per frame.\n\n";
        f << "| knob | value |";
        for (const auto& p : passes) f << " " << p << " |";
        f << " total ms | bake ms | RMSE 1x | visible 1x | RMSE | PSNR dB | RMSE HDR | max HDR | visible | P |\n|---|---|";
        for (size_t i = 0; i < passes.size(); ++i) f << "---:|";
        f << "---:|---:|---:|---:|---:|---:|---:|---:|---:|:-:|\n";
        for (const auto& r : results) {
            f << "| " << r.cfg.knob << " | " << r.cfg.value << " |";
            for (const auto& p : passes) f << " " << (r.pass_ms.count(p) ? fmt(r.pass_ms.at(p), "%.2f") : "-") << " |";
            f << " " << fmt(r.total_ms, "%.2f") << " | " << (r.bake_ms > 0 ? fmt(r.bake_ms, "%.0f") : "") << " | "
              << fmt(r.rmse_knob, "%.5f") << " | " << fmt(100.0 * r.frac_knob, "%.2f") << "% | "
              << fmt(r.rmse, "%.5f") << " | " << fmt(r.psnr, "%.2f") << " | " << fmt(r.rmse_hdr, "%.2f") << " | " << fmt(r.max_err, "%.3f") << " | "
              << fmt(100.0 * r.frac, "%.2f") << "% | " << (r.pareto ? "P" : "") << " |\n";
        }
        // Where each preset sits against the front: the front's best error at no more time, and
        // the front's fastest time at no more error.
        f << "\n## Presets against the Pareto front\n\n| preset | total ms | RMSE 1x | front's best RMSE at <= its time | "
             "front's least ms at <= its RMSE | reading |\n|---|---:|---:|---:|---:|---|\n";
        for (const auto& r : results) {
            if (r.cfg.knob != "preset") continue;
            double best_rmse = r.rmse_knob, least_ms = r.total_ms;
            for (const auto& b : results) {
                if (!b.pareto) continue;
                if (b.total_ms <= r.total_ms) best_rmse = std::min(best_rmse, b.rmse_knob);
                if (b.rmse_knob <= r.rmse_knob) least_ms = std::min(least_ms, b.total_ms);
            }
            std::string reading = r.pareto ? "on the front"
                                            : "RMSE +" + fmt(100.0 * (r.rmse_knob - best_rmse) / std::max(best_rmse, 1e-12), "%.1f") + "% over the front, or " +
                                                  fmt(r.total_ms - least_ms, "%.2f") + " ms slower than it";
            f << "| " << r.cfg.value << " | " << fmt(r.total_ms, "%.2f") << " | " << fmt(r.rmse_knob, "%.5f") << " | " << fmt(best_rmse, "%.5f")
              << " | " << fmt(least_ms, "%.2f") << " | " << reading << " |\n";
            std::printf("preset %-9s %s\n", r.cfg.value.c_str(), reading.c_str());
        }
    }
    {
        // Plot data: one block per knob (gnuplot index), then the Pareto front, then the presets.
        std::vector<std::string> knobs;
        for (const auto& r : results)
            if (r.cfg.knob != "preset" && std::find(knobs.begin(), knobs.end(), r.cfg.knob) == knobs.end()) knobs.push_back(r.cfg.knob);
        std::ofstream d(o.out + ".dat");
        for (const auto& k : knobs) {
            d << "# " << k << "\n";
            for (const auto& r : results)
                if (r.cfg.knob == k) d << fmt(r.total_ms, "%.4f") << " " << fmt(r.rmse_knob, "%.6g") << " " << r.cfg.value << "\n";
            d << "\n\n";
        }
        std::vector<const Result*> front;
        for (const auto& r : results)
            if (r.pareto) front.push_back(&r);
        std::sort(front.begin(), front.end(), [](auto* a, auto* b) { return a->total_ms < b->total_ms; });
        d << "# pareto\n";
        for (auto* r : front) d << fmt(r->total_ms, "%.4f") << " " << fmt(r->rmse_knob, "%.6g") << " " << r->cfg.knob << "=" << r->cfg.value << "\n";
        d << "\n\n# presets\n";
        for (const auto& r : results)
            if (r.cfg.knob == "preset") d << fmt(r.total_ms, "%.4f") << " " << fmt(r.rmse_knob, "%.6g") << " " << r.cfg.value << "\n";
        d.close();
        const std::string dat = std::filesystem::path(o.out + ".dat").filename().string();
        const std::string png = std::filesystem::path(o.out + ".png").filename().string();
        std::ofstream g(o.out + ".gp");
        g << "# gnuplot script written by hm_sweep; run from its directory: gnuplot " << prefix.filename().string() << ".gp\n";
        g << "set terminal pngcairo size 1100,700 noenhanced\nset output '" << png << "'\n";
        g << "set title \"hm_sweep: error vs GPU time per frame, demo scene " << o.w << "x" << o.h << ", " << o.backend << "\\n"
          << sweep.device_name() << "\"\n";
        g << "set xlabel 'total GPU time per frame (ms, median)'\nset ylabel 'display RMSE (ACES+sRGB, 0..1) vs the reference preset at 1x'\n";
        g << "set grid\nset key outside right top\n";
        g << "plot ";
        for (size_t i = 0; i < knobs.size(); ++i)
            g << "'" << dat << "' index " << i << " using 1:2 with linespoints pt 7 ps 1.2 title '" << knobs[i] << "', ";
        g << "'" << dat << "' index " << knobs.size() << " using 1:2 with steps lw 2 lc rgb 'black' dt 2 title 'Pareto front', ";
        g << "'" << dat << "' index " << knobs.size() << " using 1:2 with points pt 6 ps 2.2 lc rgb 'black' notitle, ";
        g << "'" << dat << "' index " << knobs.size() + 1 << " using 1:2 with points pt 5 ps 1.8 lc rgb 'red' title 'presets', ";
        g << "'" << dat << "' index " << knobs.size() + 1 << " using 1:2:3 with labels offset 0,1.2 tc rgb 'red' notitle\n";
    }
    std::printf("wrote %s.csv, %s.md, %s.gp, %s.dat\n", o.out.c_str(), o.out.c_str(), o.out.c_str(), o.out.c_str());
    if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
        const std::string dir = prefix.has_parent_path() ? prefix.parent_path().string() : ".";
        const std::string cmd = "cd '" + dir + "' && gnuplot '" + prefix.filename().string() + ".gp'";
        if (std::system(cmd.c_str()) == 0) std::printf("wrote %s.png\n", o.out.c_str());
        else std::fprintf(stderr, "gnuplot failed; the plot was not written\n");
    } else {
        std::printf("gnuplot not found: skipping the plot (%s.gp is the script)\n", o.out.c_str());
    }
    std::printf("sweep took %.0f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());
    return 0;
}

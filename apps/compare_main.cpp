// hm_compare: agreement with the Khronos glTF Sample Viewer (issue 33). Renders glTF files with
// Himalaya (an hm_render process) and with the Sample Viewer's engine (apps/compare/, headless
// Chromium on SwiftShader, everything served from 127.0.0.1) at matched settings: Himalaya's
// camera on both sides, the same size, no tonemapper unless --tonemap names one, no shadows, no
// AO, no MSAA, the same environment or none (punctual light only), the file's lights. Writes both
// images, a heat map and model-viewer's fidelity metrics (hm/frontend/image_compare.h) as Markdown and
// JSON. Exit 0 when every comparison was made, 1 when a render failed (the report says which and
// why), 2 on bad arguments. The browser is shut down on every path, within --viewer-timeout.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>

#include "hm/frontend/atomic_output.h"
#include "hm/frontend/image_compare.h"
#include "hm/frontend/options.h"

extern char** environ;

using namespace hm;
namespace fs = std::filesystem;

namespace {

// The settings of the two renderers that differ by design, named in every report.
const char* const kByDesign[] = {
    "Output transfer: the Sample Viewer encodes with pow(x, 1/2.2), Himalaya with the sRGB curve; hm_compare decodes the viewer's "
    "image with 2.2 and re-encodes it with the sRGB curve before comparing (8-bit rounding: up to 1/255 more).",
    "Tonemapper: both sides use the one --tonemap names (default none: linear x exposure, clamped); the Sample Viewer's own default "
    "is Khronos PBR Neutral, Himalaya's ACES (Narkowicz).",
    "Image light: the Sample Viewer prefilters by importance sampling on the GPU (a 256-texel cube, GGX 1024 samples, Lambertian "
    "2048, with its own GGX LUT); Himalaya bakes SH irradiance on the CPU and a GGX prefilter with PDF-based source mips. The "
    "Sample Viewer applies multiple-scattering energy compensation to image light only (Himalaya: --multiscatter).",
    "Multiple-scattering term: the Sample Viewer adds Fdez-Aguera's E_ms F_avg / (1 - F_avg E_ms) share of the single-scattering "
    "split sum, Himalaya scales it by Filament's 1 + f0 (1 / E - 1); the two agree for a white metal and differ for a coloured "
    "rough one (--multiscatter-model fdez-aguera takes the Sample Viewer's choice).",
    "Image-light Fresnel: the Sample Viewer puts Fdez-Aguera's roughness-dependent Schlick term f0 + (max(1 - roughness, f0) - f0) "
    "(1 - N.V)^5 in place of f0 in its split sum, which brightens grazing angles; Himalaya uses the split sum f0 A + B as it is "
    "(--ibl-fresnel roughness takes the Sample Viewer's choice).",
    "Thin film (KHR_materials_iridescence) under direct light: the Sample Viewer evaluates it once per pixel at N.V for every "
    "light, Himalaya per light at V.H (--iridescence-angle view takes the Sample Viewer's choice).",
    "Image-light sheen: the Sample Viewer's Charlie LUT integrates Ashikhmin's visibility (its direct sheen, like Himalaya's, the "
    "Conty-Kulla fit of the extension's text) and sums its Charlie-distributed half vectors as if uniformly drawn; at sheen "
    "roughness 0.5 and N.V 0.5 it holds 0.320 where the Conty-Kulla albedo is 0.188, so its image-light sheen is brighter. Not "
    "switchable.",
    "Direct light through a transmissive surface: the Sample Viewer's punctual transmission lobe is not zero for a light on the "
    "viewer's side (its V_GGX at N.L = 0 is 0.5 / (N.V alpha), and the lobe has no cosine), so a glass in front of black shows a "
    "grey glow where Himalaya shows the black behind it (a defect of the Sample Viewer 1.1.0).",
    "Sheen albedo scaling: the Sample Viewer's lut_sheen_E.png is not in its npm package; it is served Himalaya's table "
    "(renderer/foundations/src/sheen_albedo_table.h), but the Sample Viewer 1.1.0 never uploads it (its texture is marked "
    "initialized, as the generated LUTs are, so texImage2D never runs): the table samples as 0 and the base under a sheen is "
    "never darkened, for image and punctual light (a defect of the Sample Viewer; bench/fidelity/checks/sheen_layers.py).",
    "Punctual light only (--env none): the Sample Viewer needs an environment even with image light off; it gets a black one.",
    "Environment orientation: the Sample Viewer's environmentRotation is 90 degrees (its default); checked only on uniform "
    "environments here.",
};

struct Spawned {
    int status = -1;  // exit status, 128 + signal, or -1 when it was killed at the deadline
    bool timed_out = false;
};

// Runs argv (PATH lookup) in a process group of its own, stdout to `out` and stderr to `err`;
// at the deadline the whole group (a browser and its helpers included) is killed.
Spawned run_bounded(const std::vector<std::string>& argv, const fs::path& out, const fs::path& err, double seconds) {
    std::vector<std::string> copy = argv;
    std::vector<char*> args;
    for (auto& s : copy) args.push_back(s.data());
    args.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);
    pid_t pid = 0;
    const int e = posix_spawnp(&pid, args[0], &fa, &attr, args.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
    if (e != 0) throw std::runtime_error(argv[0] + ": cannot start: " + std::strerror(e));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    Spawned r;
    for (;;) {
        int st = 0;
        const pid_t w = waitpid(pid, &st, WNOHANG);
        if (w == pid) {
            r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
            break;
        }
        if (w < 0 && errno != EINTR) throw std::runtime_error(argv[0] + ": waitpid failed");
        if (std::chrono::steady_clock::now() > deadline) {
            r.timed_out = true;
            kill(-pid, SIGKILL);
            waitpid(pid, &st, 0);
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    // Whatever the driver left behind in its group (it kills its browser itself; this is the
    // guarantee when it could not).
    kill(-pid, SIGKILL);
    return r;
}

std::string self_dir() {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    return (ec ? fs::path(".") : self.parent_path()).string();
}

// The viewer's pow(1/2.2) encoding, re-encoded with the sRGB curve.
void gamma22_to_srgb(frontend::Image& img) {
    uint8_t lut[256];
    for (int i = 0; i < 256; ++i) {
        const double lin = std::pow(i / 255.0, 2.2);
        const double s = lin <= 0.0031308 ? 12.92 * lin : 1.055 * std::pow(lin, 1.0 / 2.4) - 0.055;
        lut[i] = uint8_t(std::lround(std::clamp(s, 0.0, 1.0) * 255.0));
    }
    auto* p = reinterpret_cast<uint8_t*>(img.bytes.data());
    for (size_t k = 0; k < img.bytes.size(); k += 4)
        for (int c = 0; c < 3; ++c) p[k + c] = lut[p[k + c]];
}

// True where a pixel shows the clear colour in both renders (black, then magenta): background.
std::vector<bool> background(const frontend::Image& black, const frontend::Image& magenta) {
    std::vector<bool> bg(size_t(black.width) * black.height);
    const auto* a = reinterpret_cast<const uint8_t*>(black.bytes.data());
    const auto* b = reinterpret_cast<const uint8_t*>(magenta.bytes.data());
    for (size_t k = 0; k < bg.size(); ++k)
        bg[k] = a[4 * k] == 0 && a[4 * k + 1] == 0 && a[4 * k + 2] == 0 && b[4 * k] == 255 && b[4 * k + 1] == 0 && b[4 * k + 2] == 255;
    return bg;
}

// "--multiscatter image-only --no-ao" as a job object's keys.
nlohmann::json variant_keys(const std::string& words_text) {
    std::istringstream in(words_text);
    std::vector<std::string> words;
    for (std::string w; in >> w;) words.push_back(w);
    nlohmann::json j = nlohmann::json::object();
    for (size_t i = 0; i < words.size(); ++i) {
        if (words[i].rfind("--", 0) != 0) throw frontend::UsageError("--variants: expected an option, got '" + words[i] + "'");
        const std::string key = words[i].substr(2);
        if (i + 1 < words.size() && words[i + 1].rfind("--", 0) != 0)
            j[key] = words[++i];
        else
            j[key] = true;
    }
    return j;
}

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

std::string db_text(double db) {
    if (std::isnan(db)) return "n/a";
    if (std::isinf(db)) return "-inf (identical)";
    return fmt("%.1f", db);
}

nlohmann::json db_json(double db) { return std::isfinite(db) ? nlohmann::json(db) : nlohmann::json(nullptr); }

const char* viewer_tonemap(renderer::Tonemap t) {
    switch (t) {
        case renderer::Tonemap::None: return "none";
        case renderer::Tonemap::AcesHill: return "aces-hill";
        default: return "aces-narkowicz";
    }
}

}  // namespace

int main(int argc, char** argv) {
    frontend::Options opt;
    frontend::CommandLine cl("hm_compare",
                             "Renders glTF files with Himalaya and with the Khronos glTF Sample Viewer at matched settings and reports\n"
                             "their agreement (model-viewer's YIQ dB, RMSE, pixels past 5/255 and 20/255).\n"
                             "usage: hm_compare SCENE.gltf [SCENE...] [--env FILE.hdr|none] [--out DIR] [hm_render options]");
    std::string out_text = "compare", variants_text, chromium = "/usr/bin/chromium";
    if (const char* c = std::getenv("HM_CHROMIUM")) chromium = c;
    bool reuse_viewer = false;
    double viewer_timeout = 3600.0, load_timeout = 60.0, env_timeout = 1800.0;
    cl.note("Comparison (the options below are hm_compare's; every other one is an hm_render option for Himalaya's side):\n")
        .text("--out", "DIR", "where the images, heat maps and summary go (default compare/)", out_text)
        .text("--variants", "LIST",
              "more Himalaya renders compared with the same Sample Viewer image, ';'-separated\n"
              "hm_render options (e.g. \"--multiscatter image-only;--multiscatter off\")",
              variants_text)
        .real("--viewer-timeout", "S", "the whole Sample Viewer run, browser start to shutdown (default 3600)", viewer_timeout, 1.0,
              86400.0)
        .real("--load-timeout", "S", "one model's load or frame in the Sample Viewer (default 60)", load_timeout, 1.0, 3600.0)
        .real("--env-timeout", "S",
              "one environment's prefilter in the Sample Viewer (default 1800: 90-180 s on an\nidle 2-core CPU, ten minutes and more on a "
              "busy one)",
              env_timeout, 1.0, 86400.0)
        .text("--chromium", "PATH", "the browser (default /usr/bin/chromium, or $HM_CHROMIUM)", chromium)
        .flag("--reuse-viewer",
              "keep the Sample Viewer's images of an earlier run into the same --out when its\n"
              "jobs (files, camera, size, environment, tonemap) are the same: no browser, no prefilter",
              reuse_viewer);
    frontend::add_options(cl, opt);
    cl.note(
        "\nForced on Himalaya's side: --no-sky --no-shadows --no-ao --no-contact-shadows --msaa 1, --tonemap none unless given, --env "
        "none\n"
        "unless given (the built-in neutral environment has no counterpart in the Sample Viewer).\n"
        "Needs node and the packages of apps/compare (scripts/setup.sh: npm ci there) and Debian's chromium.\n"
        "Exit status: 0 every comparison made, 1 a render failed, 2 bad arguments.\n");
    // The leading words that are no options are the scenes.
    std::vector<std::string> words(argv, argv + argc), scenes;
    size_t first_option = 1;
    while (first_option < words.size() && !words[first_option].empty() && words[first_option][0] != '-')
        scenes.push_back(words[first_option++]);
    std::vector<std::string> rest{words[0]};
    rest.insert(rest.end(), words.begin() + long(first_option), words.end());
    std::vector<char*> rargv;
    for (auto& w : rest) rargv.push_back(w.data());
    if (const auto status = cl.parse_for_main(int(rargv.size()), rargv.data(), opt.help)) return *status;
    const auto given = [&](const std::string& name) { return std::find(rest.begin(), rest.end(), name) != rest.end(); };

    std::vector<std::pair<std::string, nlohmann::json>> variants{{"himalaya", nlohmann::json::object()}};
    try {
        if (scenes.empty()) throw frontend::UsageError("name at least one glTF file (hm_compare SCENE.gltf ...)");
        if (given("--scene")) throw frontend::UsageError("--scene: give the files as the first words instead");
        for (const char* w : {"--jobs", "--reference", "--debug-mode", "--frames"})
            if (given(w)) throw frontend::UsageError(std::string(w) + ": not available in hm_compare");
        if (!variants_text.empty()) {
            std::stringstream ss(variants_text);
            for (std::string v; std::getline(ss, v, ';');) {
                if (v.find_first_not_of(' ') == std::string::npos) continue;
                std::string name;
                for (char c : v) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '-';
                while (name.find("--") != std::string::npos) name.replace(name.find("--"), 2, "-");
                while (!name.empty() && name.front() == '-') name.erase(0, 1);
                variants.push_back({"himalaya-" + name, variant_keys(v)});
            }
        }
    } catch (const frontend::UsageError& e) {
        return frontend::usage_error(cl.program(), e);
    }
    if (!given("--tonemap")) opt.tonemap = renderer::Tonemap::None;
    const bool punctual_only = opt.env.empty() || opt.env == "none";
    if (punctual_only) opt.env = "none";

    try {
        const fs::path out = out_text;
        fs::create_directories(out / "work");
        if (!punctual_only) {
            if (!fs::exists(opt.env)) throw std::runtime_error(opt.env + ": environment file not found");
            if (fs::path(opt.env).extension() != ".hdr")
                throw std::runtime_error(opt.env + ": the Sample Viewer loads Radiance .hdr environments only (convert the file to .hdr)");
        }
        // The viewer's environment for punctual light only: black (IBL stays off anyway).
        const fs::path viewer_env = punctual_only ? out / "work" / "black.hdr" : fs::absolute(opt.env);
        if (punctual_only) {
            std::string hdr = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 8 +X 16\n";
            hdr.append(16 * 8 * 4, '\0');
            frontend::write_outputs({{viewer_env, std::vector<uint8_t>(hdr.begin(), hdr.end())}});
        }

        struct Row {
            std::string id, scene, error;
            nlohmann::json camera;
        };
        std::vector<Row> rows;
        std::map<std::string, int> stems;
        for (const auto& s : scenes) {
            Row r;
            r.scene = s;
            r.id = fs::path(s).stem().string();
            if (stems[r.id]++) r.id += "-" + std::to_string(stems[r.id]);
            try {
                if (!fs::exists(s)) throw std::runtime_error(s + ": file not found");
                frontend::Options so = opt;
                so.scene = s;
                const scene::Scene sc = frontend::load_scene(so);
                const renderer::CameraView cam = frontend::pick_camera(so, sc);
                if (!cam.perspective)
                    throw std::runtime_error(s +
                                             ": the camera is orthographic; hm_compare gives the Sample Viewer perspective cameras only");
                const glm::mat4 to_world = glm::inverse(cam.view);
                r.camera = {{"camera_to_world", std::vector<float>(glm::value_ptr(to_world), glm::value_ptr(to_world) + 16)},
                            {"yfov", cam.yfov},
                            {"znear", cam.znear},
                            {"zfar", cam.zfar}};
            } catch (const std::exception& e) {
                r.error = std::string("Himalaya: ") + e.what();
            }
            rows.push_back(std::move(r));
        }

        // Himalaya: every scene, variant and clear colour in one hm_render --jobs process.
        const fs::path work = out / "work";
        {
            std::ofstream jl(work / "himalaya.jsonl", std::ios::trunc);
            for (const auto& r : rows) {
                if (!r.error.empty()) continue;
                for (const auto& [vname, keys] : variants)
                    for (const char* bg : {"black", "magenta"}) {
                        nlohmann::json j = keys;
                        j["id"] = r.id + "/" + vname + "/" + bg;
                        j["scene"] = fs::absolute(r.scene).string();
                        j["output"] = (work / r.id / (vname + "-" + bg + ".png")).string();
                        j["background"] = std::string(bg) == "black" ? "0,0,0" : "1,0,1";
                        jl << j.dump() << '\n';
                    }
            }
        }
        std::vector<std::string> render_args{self_dir() + "/hm_render", "--jobs", (work / "himalaya.jsonl").string(), "--manifest",
                                             (work / "himalaya-manifest.jsonl").string()};
        for (size_t i = 1; i < rest.size(); ++i) {
            const std::string& w = rest[i];
            if (w == "--out" || w == "--variants" || w == "--viewer-timeout" || w == "--load-timeout" || w == "--env-timeout" ||
                w == "--chromium" || w == "--tonemap" || w == "--env" || w == "--reuse-viewer") {
                if (w == "--reuse-viewer") continue;
                ++i;
                continue;
            }
            render_args.push_back(w);
        }
        render_args.insert(render_args.end(),
                           {"--tonemap",
                            opt.tonemap == renderer::Tonemap::None       ? "none"
                            : opt.tonemap == renderer::Tonemap::AcesHill ? "hill"
                                                                         : "aces",
                            "--env", opt.env, "--no-sky", "--no-shadows", "--no-ao", "--no-contact-shadows", "--msaa", "1"});
        if (const char* r = std::getenv("HM_RENDER")) render_args[0] = r;
        std::fprintf(stderr, "[compare] Himalaya: %zu scene(s) x %zu variant(s)\n", rows.size(), variants.size());
        const Spawned hr = run_bounded(render_args, work / "himalaya.log", work / "himalaya.err", 3600.0);
        std::map<std::string, nlohmann::json> records;
        {
            std::ifstream man(work / "himalaya-manifest.jsonl");
            for (std::string line; std::getline(man, line);) {
                const auto rec = nlohmann::json::parse(line);
                records[rec["id"].get<std::string>()] = rec;
            }
        }
        if (hr.status != 0 && hr.status != 1) {
            std::ifstream err(work / "himalaya.err");
            throw std::runtime_error("hm_render exited " + std::to_string(hr.status) + ": " +
                                     std::string(std::istreambuf_iterator<char>(err), {}).substr(0, 2000));
        }

        // The Sample Viewer: every scene in one browser, the environment prefiltered once.
        const char* driver_env = std::getenv("HM_SAMPLE_VIEWER_DIR");
        const fs::path driver_dir = driver_env ? fs::path(driver_env) : fs::path(HM_COMPARE_DRIVER_DIR);
        nlohmann::json spec{{"width", opt.width},
                            {"height", opt.height},
                            {"chromium", chromium},
                            {"timeout_s", viewer_timeout},
                            {"load_timeout_s", load_timeout},
                            {"environment_timeout_s", env_timeout},
                            {"jobs", nlohmann::json::array()}};
        for (const auto& r : rows) {
            if (!r.error.empty()) continue;
            nlohmann::json renders = nlohmann::json::array();
            for (const char* bg : {"black", "magenta"})
                renders.push_back({{"output", fs::absolute(work / r.id / (std::string("viewer-") + bg + ".png")).string()},
                                   {"clear", std::string(bg) == "black" ? std::vector<float>{0, 0, 0} : std::vector<float>{1, 0, 1}}});
            spec["jobs"].push_back({{"id", r.id},
                                    {"model", fs::absolute(r.scene).string()},
                                    {"environment", viewer_env.string()},
                                    {"ibl", !punctual_only},
                                    {"tonemap", viewer_tonemap(opt.tonemap)},
                                    {"environment_rotation", 90.0},
                                    {"camera", r.camera},
                                    {"renders", renders}});
        }
        const std::string spec_text = spec.dump(1);
        bool reused = false;
        if (reuse_viewer) {
            std::ifstream old(work / "viewer-jobs.json");
            const std::string old_text(std::istreambuf_iterator<char>(old), {});
            reused = old_text == spec_text && fs::exists(work / "viewer.log");
            std::fprintf(stderr, "[compare] Sample Viewer: %s\n",
                         reused ? "the earlier run's images are kept (--reuse-viewer)" : "no earlier run of the same jobs to reuse");
        }
        if (!reused) frontend::write_outputs({{work / "viewer-jobs.json", std::vector<uint8_t>(spec_text.begin(), spec_text.end())}});
        std::map<std::string, nlohmann::json> viewer_records;
        std::string viewer_failure;
        if (reused) {
            std::ifstream vl(work / "viewer.log");
            for (std::string line; std::getline(vl, line);) {
                try {
                    const auto rec = nlohmann::json::parse(line);
                    viewer_records[rec.at("id").get<std::string>()] = rec;
                } catch (const std::exception&) {}
            }
        } else if (!spec["jobs"].empty()) {
            std::fprintf(stderr, "[compare] Sample Viewer: %zu scene(s) in one headless Chromium (at most %.0f s)\n", spec["jobs"].size(),
                         viewer_timeout);
            // The driver keeps its own limits; this one (a margin later) holds even if it hangs.
            const Spawned vr = run_bounded({"node", (driver_dir / "sample_viewer.mjs").string(), (work / "viewer-jobs.json").string()},
                                           work / "viewer.log", work / "viewer.err", viewer_timeout + 30.0);
            std::ifstream vl(work / "viewer.log");
            for (std::string line; std::getline(vl, line);) {
                try {
                    const auto rec = nlohmann::json::parse(line);
                    viewer_records[rec.at("id").get<std::string>()] = rec;
                } catch (const std::exception&) {}
            }
            std::ifstream ve(work / "viewer.err");
            std::string last, line;
            while (std::getline(ve, line))
                if (line.find("error:") != std::string::npos || line.find("took longer") != std::string::npos) last = line;
            if (vr.timed_out)
                viewer_failure = "the Sample Viewer run passed its limit of " + fmt("%.0f", viewer_timeout + 30.0) + " s and was killed";
            else if (vr.status == 127 || (vr.status != 0 && vr.status != 1 && vr.status != 3))
                viewer_failure = "the Sample Viewer driver exited " + std::to_string(vr.status) + " (is node installed? " +
                                 (work / "viewer.err").string() + ")";
            else if (vr.status == 3)
                viewer_failure = last.empty() ? "the Sample Viewer run failed (" + (work / "viewer.err").string() + ")" : last;
        }

        // Compare.
        nlohmann::ordered_json summary;
        summary["size"] = {opt.width, opt.height};
        summary["environment"] = punctual_only ? "none (punctual light only)" : opt.env;
        summary["tonemap"] = viewer_tonemap(opt.tonemap);
        summary["by_design"] = nlohmann::json::array();
        for (const char* d : kByDesign) summary["by_design"].push_back(d);
        summary["rows"] = nlohmann::ordered_json::array();
        std::ostringstream md;
        md << "# Agreement with the Khronos glTF Sample Viewer\n\n"
           << "Size " << opt.width << "x" << opt.height << ", environment " << summary["environment"].get<std::string>() << ", tonemap "
           << viewer_tonemap(opt.tonemap)
           << ", no shadows, no AO, no MSAA, Himalaya's camera on both sides. dB: model-viewer's render-fidelity score "
              "(10 log10 of the YIQ RMS distance ratio; lower is closer; their CI fails above -22 dB). Model pixels: where either "
              "renderer drew the model.\n\n"
           << "| scene | Himalaya | dB model | dB all | RMSE model (/255) | model px past 5/255 | past 20/255 | model px | heat map |\n"
           << "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |\n";
        std::vector<std::string> failures;
        for (const auto& r : rows) {
            const auto fail = [&](const std::string& variant, const std::string& why) {
                failures.push_back(r.id + (variant.empty() ? "" : " (" + variant + ")") + ": " + why);
                summary["rows"].push_back({{"scene", r.scene}, {"id", r.id}, {"variant", variant}, {"error", why}});
                md << "| " << r.id << " | " << variant << " | | | | | | | failed: " << why << " |\n";
            };
            if (!r.error.empty()) {
                fail("", r.error);
                continue;
            }
            const auto vrec = viewer_records.find(r.id);
            if (vrec == viewer_records.end() || vrec->second.value("status", "") != "ok") {
                fail("", "Sample Viewer: " + (vrec != viewer_records.end() ? vrec->second.value("error", std::string("failed"))
                                              : viewer_failure.empty()     ? std::string("no result")
                                                                           : viewer_failure));
                continue;
            }
            auto vb = frontend::load_png(work / r.id / "viewer-black.png"), vm = frontend::load_png(work / r.id / "viewer-magenta.png");
            if (!vb || !vm) {
                fail("", "Sample Viewer: its image cannot be read");
                continue;
            }
            gamma22_to_srgb(*vb);
            gamma22_to_srgb(*vm);
            const std::vector<bool> vbg = background(*vb, *vm);
            const fs::path dir = out / r.id;
            frontend::write_outputs(
                {{dir / "viewer.png", frontend::encode_png(reinterpret_cast<const uint8_t*>(vb->bytes.data()), vb->width, vb->height)}});
            for (const auto& [vname, keys] : variants) {
                const auto& rb = records[r.id + "/" + vname + "/black"];
                const auto& rm = records[r.id + "/" + vname + "/magenta"];
                if (rb.is_null() || rb.value("status", "") != "ok" || rm.is_null() || rm.value("status", "") != "ok") {
                    const auto& bad = (rb.is_null() || rb.value("status", "") != "ok") ? rb : rm;
                    fail(vname, "Himalaya: " + (bad.is_null() ? std::string("no record") : bad.value("error", std::string("failed"))));
                    continue;
                }
                auto hb = frontend::load_png(work / r.id / (vname + "-black.png")),
                     hm = frontend::load_png(work / r.id / (vname + "-magenta.png"));
                if (!hb || !hm) {
                    fail(vname, "Himalaya: its image cannot be read");
                    continue;
                }
                const std::vector<bool> hbg = background(*hb, *hm);
                std::vector<bool> model(hbg.size());
                for (size_t k = 0; k < model.size(); ++k) model[k] = !hbg[k] || !vbg[k];
                const frontend::Fidelity f = frontend::fidelity(*hb, *vb, model);
                const frontend::Image heat = frontend::heat_map(*hb, *vb);
                const fs::path heat_path = dir / ("heat-" + vname + ".png");
                frontend::write_outputs(
                    {{dir / (vname + ".png"),
                      frontend::encode_png(reinterpret_cast<const uint8_t*>(hb->bytes.data()), hb->width, hb->height)},
                     {heat_path, frontend::encode_png(reinterpret_cast<const uint8_t*>(heat.bytes.data()), heat.width, heat.height)}});
                summary["rows"].push_back({{"scene", r.scene},
                                           {"id", r.id},
                                           {"variant", vname},
                                           {"options", keys},
                                           {"db_model", db_json(f.db_model)},
                                           {"db_all", db_json(f.db_all)},
                                           {"rmse_model", f.rmse_model},
                                           {"past5_model", f.past5_model},
                                           {"past20_model", f.past20_model},
                                           {"model_pixels", f.model_pixels},
                                           {"pixels", f.pixels},
                                           {"himalaya", (dir / (vname + ".png")).string()},
                                           {"viewer", (dir / "viewer.png").string()},
                                           {"heat_map", heat_path.string()}});
                md << "| " << r.id << " | " << (vname == "himalaya" ? "as given" : keys.dump()) << " | " << db_text(f.db_model) << " | "
                   << db_text(f.db_all) << " | " << fmt("%.2f", f.rmse_model) << " | " << fmt("%.1f %%", 100.0 * f.past5_model) << " | "
                   << fmt("%.1f %%", 100.0 * f.past20_model) << " | " << f.model_pixels << " | " << fs::relative(heat_path, out).string()
                   << " |\n";
                std::fprintf(stderr, "[compare] %s %s: %s dB on model pixels, %s dB on all, %.1f %% of model pixels past 5/255\n",
                             r.id.c_str(), vname.c_str(), db_text(f.db_model).c_str(), db_text(f.db_all).c_str(), 100.0 * f.past5_model);
            }
        }
        md << "\n## Settings that differ by design\n\n";
        for (const char* d : kByDesign) md << "- " << d << "\n";
        if (!failures.empty()) {
            md << "\n## Failures\n\n";
            for (const auto& f : failures) md << "- " << f << "\n";
        }
        summary["failures"] = failures;
        const std::string json = summary.dump(2) + "\n", text = md.str();
        frontend::write_outputs({{out / "summary.json", std::vector<uint8_t>(json.begin(), json.end())},
                                 {out / "summary.md", std::vector<uint8_t>(text.begin(), text.end())}});
        std::printf("compare: %zu comparison(s), %zu failure(s); summary in %s\n", summary["rows"].size() - failures.size(),
                    failures.size(), (out / "summary.md").string().c_str());
        for (const auto& f : failures) std::fprintf(stderr, "hm_compare: error: %s\n", f.c_str());
        return failures.empty() ? 0 : 1;
    } catch (const frontend::UsageError& e) {
        return frontend::usage_error(cl.program(), e);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hm_compare: error: %s\n", e.what());
        return 1;
    }
}

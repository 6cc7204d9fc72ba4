// hm_parity: the parity report for any scene (issue 21). Renders the same job (or every job of
// a --jobs list) on each device of --devices, each device in its own `hm_render --jobs`
// process (a device may need its own Vulkan ICD list), then compares every pair of devices with
// the parity tests' statistics (hm/frontend/image_compare.h): pixels that differ, pixels past the
// tolerance, the largest difference, a heat map per pair, and a Markdown and JSON summary.
// Exit 0 when every pair keeps the rule, 1 when one breaks it or a render failed, 2 on bad
// arguments.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hm/frontend/atomic_output.h"
#include "hm/frontend/batch.h"
#include "hm/frontend/image_compare.h"
#include "hm/frontend/options.h"

extern char** environ;

using namespace hm;
namespace fs = std::filesystem;

namespace {

// One device word of --devices: the hm_render options that open it, and the environment it needs.
struct DeviceSpec {
    std::string name;
    std::vector<std::string> args;
    std::vector<std::string> env;  // "NAME=VALUE" set for its process
    fs::path stored;               // stored:NAME=DIR: the images of an earlier run, not rendered
};

DeviceSpec device_spec(const std::string& word) {
    if (word.rfind("stored:", 0) == 0) {
        // A device that is not on this machine (lavapipe's images carried to the GPU machine):
        // DIR is an earlier hm_parity --out's device folder, <job id>.png each, of the same jobs.
        const size_t eq = word.find('=');
        if (eq == std::string::npos || eq == 7 || eq + 1 == word.size())
            throw frontend::UsageError("--devices: '" + word +
                                       "': write stored:NAME=DIR (the images of an earlier hm_parity run's device folder)");
        const std::string name = word.substr(7, eq - 7), dir = word.substr(eq + 1);
        if (!fs::is_directory(dir)) throw frontend::UsageError("--devices: " + word + ": " + dir + " is not a directory");
        return {name, {}, {}, dir};
    }
    if (word == "vulkan") return {word, {"--backend", "vulkan"}, {}};
    if (word == "gl" || word == "gl-osmesa") return {word, {"--backend", "gl", "--gl-context", "osmesa"}, {}};
    if (word == "gl-egl") return {word, {"--backend", "gl", "--gl-context", "egl"}, {}};
    if (word == "vulkan-swiftshader") {
        // SwiftShader's ICD alone, so the loader cannot hand out another device (HM_SWIFTSHADER_ICD
        // overrides where Debian's chromium-common puts it).
        const char* icd = std::getenv("HM_SWIFTSHADER_ICD");
        return {word,
                {"--backend", "vulkan", "--adapter", "SwiftShader"},
                // VK_DRIVER_FILES too: newer loaders prefer it, and the GPU machine sets it to NVIDIA's.
                {std::string("VK_ICD_FILENAMES=") + (icd ? icd : "/usr/lib/chromium/vk_swiftshader_icd.json"),
                 std::string("VK_DRIVER_FILES=") + (icd ? icd : "/usr/lib/chromium/vk_swiftshader_icd.json")}};
    }
    throw frontend::UsageError("--devices: unknown device '" + word +
                               "' (expected vulkan, gl, gl-osmesa, gl-egl, vulkan-swiftshader or stored:NAME=DIR)");
}

// Runs `argv` with `extra_env` added, stdout and stderr to `log`; returns its exit status.
int run_process(const std::vector<std::string>& argv, const std::vector<std::string>& extra_env, const fs::path& log) {
    std::vector<std::string> env_strings;
    for (char** e = environ; *e; ++e) {
        const std::string kv = *e;
        bool replaced = false;
        for (const auto& x : extra_env)
            if (kv.substr(0, kv.find('=') + 1) == x.substr(0, x.find('=') + 1)) replaced = true;
        if (!replaced) env_strings.push_back(kv);
    }
    env_strings.insert(env_strings.end(), extra_env.begin(), extra_env.end());
    std::vector<char*> envp, args;
    for (auto& s : env_strings) envp.push_back(s.data());
    envp.push_back(nullptr);
    std::vector<std::string> argv_copy = argv;
    for (auto& s : argv_copy) args.push_back(s.data());
    args.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    pid_t pid = 0;
    const int err = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), envp.data());
    posix_spawn_file_actions_destroy(&fa);
    if (err != 0) throw std::runtime_error(argv[0] + ": cannot start: " + std::strerror(err));
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) throw std::runtime_error(argv[0] + ": waitpid failed");
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// hm_render beside this program (HM_RENDER overrides).
std::string hm_render_path() {
    if (const char* env = std::getenv("HM_RENDER")) return env;
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    return (ec ? fs::path(".") : self.parent_path()) / "hm_render";
}

std::string first_line_starting(const fs::path& file, const std::string& prefix) {
    std::ifstream in(file);
    for (std::string line; std::getline(in, line);)
        if (line.rfind(prefix, 0) == 0) return line.substr(prefix.size());
    return "";
}

// A Markdown table cell: '|' would end it.
std::string md_cell(std::string s) {
    for (size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2) s.insert(i, "\\");
    return s;
}

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

}  // namespace

int main(int argc, char** argv) {
    // The job's options are hm_render's (every job of --jobs gets them as defaults), so that a
    // job is "the same options as the command line".
    frontend::Options opt;
    frontend::CommandLine cl("hm_parity",
                             "Renders one scene (or every job of --jobs) on several devices and reports their parity.\n"
                             "usage: hm_parity [SCENE] --devices vulkan,gl,vulkan-swiftshader [hm_render options]");
    std::string devices_text = "vulkan,gl", jobs_file, out_text = "parity";
    double channel_steps = 5.0, max_percent = 0.1;
    cl.note("Parity (the options below are hm_parity's; every other one is a job option of hm_render):\n")
        .text("--devices", "LIST",
              "devices to compare: vulkan gl gl-osmesa gl-egl vulkan-swiftshader, or\nstored:NAME=DIR (the images of an earlier run's "
              "device folder, read, not\nrendered); comma-separated; default vulkan,gl",
              devices_text)
        .text("--jobs", "FILE", "a job list (hm_render --jobs's format) instead of one scene", jobs_file)
        .text("--out", "DIR", "where the images, heat maps and summary go (default parity/)", out_text)
        .real("--tolerance", "STEPS", "a pixel is off when a channel differs by more than STEPS/255 (default 5)", channel_steps, 0.0, 255.0)
        .real("--max-percent", "P", "a pair fails when more than P % of its pixels are off (default 0.1)", max_percent, 0.0, 100.0);
    frontend::add_options(cl, opt);
    cl.note("\nExit status: 0 when every pair keeps the rule, 1 when one breaks it or a render failed, 2 on bad arguments.\n");
    // A first word that is no option is the scene.
    std::vector<std::string> words(argv, argv + argc);
    if (words.size() > 1 && !words[1].empty() && words[1][0] != '-') words.insert(words.begin() + 1, "--scene");
    std::vector<char*> wargv;
    for (auto& w : words) wargv.push_back(w.data());
    if (const auto status = cl.parse_for_main(int(wargv.size()), wargv.data(), opt.help)) return *status;

    std::vector<DeviceSpec> devices;
    try {
        std::stringstream ss(devices_text);
        for (std::string d; std::getline(ss, d, ',');) devices.push_back(device_spec(d));
        if (devices.size() < 2) throw frontend::UsageError("--devices: name at least two devices, got '" + devices_text + "'");
        for (const std::string& w : frontend::kProcessOptions)
            for (const auto& word : words)
                if (word == "--" + w && w != "help")
                    throw frontend::UsageError("--" + w + ": the device is chosen by --devices, not given to hm_parity");
    } catch (const frontend::UsageError& e) {
        return frontend::usage_error(cl.program(), e);
    }

    try {
        const fs::path out = out_text;
        fs::create_directories(out);
        // The job list every device renders: one line a job, its output replaced per device.
        std::vector<nlohmann::json> jobs;
        if (!jobs_file.empty()) {
            std::ifstream in(jobs_file);
            if (!in) throw std::runtime_error(jobs_file + ": cannot read the job list");
            size_t n = 0;
            for (std::string line; std::getline(in, line);) {
                ++n;
                if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
                const std::string where = jobs_file + ":" + std::to_string(n);
                std::string id = "job-" + std::to_string(n);
                frontend::job_options(frontend::job_words(line, where, &id), opt);  // refuses a malformed line, naming it
                nlohmann::json j = nlohmann::json::parse(line);
                j["id"] = id;
                jobs.push_back(j);
            }
        } else {
            if (opt.scene != "demo" && !frontend::is_stress_scene(opt.scene) && !fs::exists(opt.scene))
                throw std::runtime_error(opt.scene + ": file not found");
            const std::string stem =
                opt.scene == "demo" || frontend::is_stress_scene(opt.scene) ? "demo" : fs::path(opt.scene).stem().string();
            jobs.push_back({{"id", stem}});
        }
        // The command line's job options go to hm_render as every job's defaults.
        std::vector<std::string> job_defaults;
        for (size_t i = 1; i < words.size(); ++i) {
            const std::string& w = words[i];
            if (w == "--devices" || w == "--jobs" || w == "--out" || w == "--tolerance" || w == "--max-percent")
                ++i;  // hm_parity's own, with its value
            else
                job_defaults.push_back(w);
        }
        const std::string render = hm_render_path();
        std::map<std::string, std::map<std::string, nlohmann::json>> records;  // device -> id -> manifest record
        std::map<std::string, std::string> device_lines;
        for (const auto& dev : devices) {
            if (!dev.stored.empty()) {
                // Read, not rendered: the folder's log names the device that made the images.
                const std::string made_by = first_line_starting(dev.stored / "log.txt", "device: ");
                device_lines[dev.name] = "stored images of " + dev.stored.string() + (made_by.empty() ? "" : " (" + made_by + ")");
                for (const auto& j : jobs) {
                    const std::string id = j["id"].get<std::string>();
                    const fs::path png = dev.stored / (id + ".png");
                    records[dev.name][id] = fs::exists(png) ? nlohmann::json{{"status", "ok"}}
                                                            : nlohmann::json{{"status", "failed"}, {"error", png.string() + " not found"}};
                }
                std::fprintf(stderr, "[parity] %s: %s\n", dev.name.c_str(), device_lines[dev.name].c_str());
                continue;
            }
            const fs::path dir = out / dev.name;
            fs::create_directories(dir);
            std::ofstream jl(dir / "jobs.jsonl", std::ios::trunc);
            for (auto j : jobs) {
                j["output"] = (dir / (j["id"].get<std::string>() + ".png")).string();
                j.erase("exr");
                jl << j.dump() << '\n';
            }
            jl.close();
            std::vector<std::string> args{render, "--jobs", (dir / "jobs.jsonl").string(), "--manifest", (dir / "manifest.jsonl").string()};
            args.insert(args.end(), job_defaults.begin(), job_defaults.end());
            args.insert(args.end(), dev.args.begin(), dev.args.end());
            std::fprintf(stderr, "[parity] %s: rendering %zu job(s)\n", dev.name.c_str(), jobs.size());
            const int rc = run_process(args, dev.env, dir / "log.txt");
            device_lines[dev.name] = first_line_starting(dir / "log.txt", "device: ");
            std::ifstream man(dir / "manifest.jsonl");
            for (std::string line; std::getline(man, line);) {
                const auto rec = nlohmann::json::parse(line);
                records[dev.name][rec["id"].get<std::string>()] = rec;
            }
            if (rc != 0 && rc != 1) {
                std::ifstream log(dir / "log.txt");
                std::fprintf(stderr, "%s", std::string(std::istreambuf_iterator<char>(log), {}).c_str());
                throw std::runtime_error(dev.name + ": hm_render exited " + std::to_string(rc) + " (log: " + (dir / "log.txt").string() +
                                         ")");
            }
            if (device_lines[dev.name].empty() && rc != 0) {
                std::ifstream log(dir / "log.txt");
                std::fprintf(stderr, "%s", std::string(std::istreambuf_iterator<char>(log), {}).c_str());
                throw std::runtime_error(dev.name + ": the device did not start (log: " + (dir / "log.txt").string() + ")");
            }
        }

        const float tolerance = float(channel_steps / 255.0);
        bool all_pass = true;
        nlohmann::ordered_json summary;
        summary["rule"] = {{"channel_steps", channel_steps}, {"max_percent", max_percent}};
        summary["devices"] = nlohmann::ordered_json::array();
        for (const auto& d : devices) summary["devices"].push_back({{"name", d.name}, {"device", device_lines[d.name]}});
        summary["jobs"] = nlohmann::ordered_json::array();
        std::ostringstream md;
        md << "# Parity report\n\nRule: a pixel is off when a channel differs by more than " << channel_steps
           << "/255; a pair fails when more than " << max_percent << " % of its pixels are off.\n\n";
        md << "| device | what opened |\n| --- | --- |\n";
        for (const auto& d : devices) md << "| " << d.name << " | " << md_cell(device_lines[d.name]) << " |\n";
        md << "\n| job | pair | differing pixels | past tolerance | % past | max diff (/255) | result | heat map |\n"
              "| --- | --- | ---: | ---: | ---: | ---: | --- | --- |\n";
        std::vector<std::string> failures;
        for (const auto& j : jobs) {
            const std::string id = j["id"].get<std::string>();
            nlohmann::ordered_json jr{{"id", id}, {"pairs", nlohmann::ordered_json::array()}, {"errors", nlohmann::ordered_json::array()}};
            std::map<std::string, frontend::Image> images;
            for (const auto& d : devices) {
                const auto& rec = records[d.name][id];
                if (rec.is_null() || rec["status"] != "ok") {
                    const std::string err =
                        d.name + ": " + (rec.is_null() ? std::string("no record") : rec.value("error", std::string("failed")));
                    jr["errors"].push_back(err);
                    failures.push_back(id + ": " + err);
                    md << "| " << id << " | " << d.name << " | | | | | render failed: " << err << " | |\n";
                    continue;
                }
                const fs::path png = (d.stored.empty() ? out / d.name : d.stored) / (id + ".png");
                if (auto img = frontend::load_png(png))
                    images[d.name] = std::move(*img);
                else
                    throw std::runtime_error(png.string() + ": cannot read the image");
            }
            for (size_t a = 0; a < devices.size(); ++a)
                for (size_t b = a + 1; b < devices.size(); ++b) {
                    const auto &na = devices[a].name, &nb = devices[b].name;
                    if (!images.count(na) || !images.count(nb)) continue;
                    const frontend::Comparison c = frontend::compare(images[na], images[nb], tolerance);
                    const bool pass = c.fraction() * 100.0 <= max_percent;
                    const fs::path heat = out / "diff" / id / (na + "-vs-" + nb + ".png");
                    const frontend::Image hm = frontend::heat_map(images[na], images[nb]);
                    frontend::write_outputs(
                        {{heat, frontend::encode_png(reinterpret_cast<const uint8_t*>(hm.bytes.data()), hm.width, hm.height)}});
                    jr["pairs"].push_back({{"a", na},
                                           {"b", nb},
                                           {"pixels", c.pixels},
                                           {"differing_pixels", c.changed_pixels},
                                           {"past_tolerance", c.differing_pixels},
                                           {"percent_past", c.fraction() * 100.0},
                                           {"max_difference", c.max_channel_difference * 255.0},
                                           {"pass", pass},
                                           {"heat_map", heat.string()}});
                    md << "| " << id << " | " << na << " vs " << nb << " | " << c.changed_pixels << " | " << c.differing_pixels << " | "
                       << fmt("%.3f", c.fraction() * 100.0) << " | " << fmt("%.0f", c.max_channel_difference * 255.0) << " | "
                       << (pass ? "pass" : "**FAIL**") << " | " << fs::relative(heat, out).string() << " |\n";
                    std::fprintf(stderr, "[parity] %s %s vs %s: %llu differing, %llu past %g/255 (%.3f %%), max %.0f/255: %s\n", id.c_str(),
                                 na.c_str(), nb.c_str(), (unsigned long long)c.changed_pixels, (unsigned long long)c.differing_pixels,
                                 channel_steps, c.fraction() * 100.0, c.max_channel_difference * 255.0, pass ? "pass" : "FAIL");
                    if (!pass)
                        failures.push_back(id + ": " + na + " vs " + nb + " breaks the rule (" + fmt("%.3f", c.fraction() * 100.0) +
                                           " % of pixels past " + fmt("%g", channel_steps) + "/255)");
                }
            summary["jobs"].push_back(jr);
        }
        all_pass = failures.empty();
        summary["pass"] = all_pass;
        summary["failures"] = failures;
        md << "\n" << (all_pass ? "**All pairs keep the rule.**\n" : "**Failures:**\n\n");
        for (const auto& f : failures) md << "- " << f << "\n";
        const std::string json = summary.dump(2) + "\n", text = md.str();
        frontend::write_outputs({{out / "summary.json", std::vector<uint8_t>(json.begin(), json.end())},
                                 {out / "summary.md", std::vector<uint8_t>(text.begin(), text.end())}});
        std::printf("parity: %s; summary in %s\n", all_pass ? "every pair keeps the rule" : "FAILED",
                    (out / "summary.md").string().c_str());
        for (const auto& f : failures) std::printf("  %s\n", f.c_str());
        return all_pass ? 0 : 1;
    } catch (const frontend::UsageError& e) {
        return frontend::usage_error(cl.program(), e);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hm_parity: error: %s\n", e.what());
        return 1;
    }
}

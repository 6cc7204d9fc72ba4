// Scripted mode (hm_viewer --script FILE): runs viewer steps one per line and exits with their
// status, so a test drives the real window, swapchain and panel without input injection.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <stb/stb_image.h>

#include "cli_parse.h"

#include "viewer.h"

namespace hm::viewer {
namespace {

// Splits a line into words; "double quotes" group words, \" and \\ escape inside them.
std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
        if (i >= line.size() || line[i] == '#') break;
        std::string w;
        if (line[i] == '"') {
            ++i;
            while (i < line.size() && line[i] != '"') {
                if (line[i] == '\\' && i + 1 < line.size()) ++i;
                w += line[i++];
            }
            if (i >= line.size()) throw std::runtime_error("unterminated quote");
            ++i;
        } else {
            while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) w += line[i++];
        }
        out.push_back(std::move(w));
    }
    return out;
}

std::string read_file(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    if (!f) throw std::runtime_error(p.string() + ": cannot read");
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

void write_file(const std::filesystem::path& p, const std::string& text) {
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error(p.string() + ": cannot write");
    f << text;
}

struct Png {
    int w = 0, h = 0;
    std::vector<uint8_t> rgba;
};

Png load_png(const std::filesystem::path& p) {
    Png img;
    int n = 0;
    unsigned char* data = stbi_load(p.string().c_str(), &img.w, &img.h, &n, 4);
    if (!data) throw std::runtime_error(p.string() + ": cannot load PNG (" + (stbi_failure_reason() ? stbi_failure_reason() : "?") + ")");
    img.rgba.assign(data, data + size_t(img.w) * img.h * 4);
    stbi_image_free(data);
    return img;
}

uint32_t parse_u(const std::string& s) { return hm::apps::parse_integer<uint32_t>(s, "script", 0, 0xFFFFFFFFu); }

float parse_f(const std::string& s) { return float(hm::apps::parse_real(s, "script", -1e30, 1e30)); }

}  // namespace

int run_script(Viewer& v, const std::filesystem::path& script) {
    std::ifstream in(script);
    if (!in) {
        std::fprintf(stderr, "hm_viewer: %s: cannot read the script\n", script.string().c_str());
        return 1;
    }
    std::map<std::string, std::string> originals;  // shader files edited by the script
    int failures = 0;
    std::string line;
    int lineno = 0;
    auto fail = [&](const std::string& what) {
        std::fprintf(stderr, "%s:%d: FAIL: %s\n", script.string().c_str(), lineno, what.c_str());
        ++failures;
    };
    uint64_t live_marked = v.live_objects();
    bool quit = false;
    while (!quit && std::getline(in, line)) {
        ++lineno;
        std::vector<std::string> a;
        try {
            a = split(line);
        } catch (const std::exception& e) {
            fail(e.what());
            continue;
        }
        if (a.empty()) continue;
        const std::string& c = a[0];
        auto need = [&](size_t n) {
            if (a.size() < n + 1) throw std::runtime_error(c + " needs " + std::to_string(n) + " argument(s)");
        };
        std::printf("[script] %s\n", line.c_str());
        std::fflush(stdout);
        try {
            if (c == "frames") {  // frames N: render and present N frames
                need(1);
                const uint32_t n = parse_u(a[1]);
                uint32_t shown = 0;
                for (uint32_t i = 0; i < n; ++i) shown += v.frame() ? 1 : 0;
                std::printf("  %u of %u frame(s) presented at %ux%u\n", shown, n, v.width(), v.height());
            } else if (c == "expect-presented") {  // expect-presented N: the next N frames all present
                need(1);
                const uint32_t n = parse_u(a[1]);
                for (uint32_t i = 0; i < n; ++i)
                    if (!v.frame()) fail("frame " + std::to_string(i) + " was not presented");
            } else if (c == "expect-skipped") {  // the next N frames are skipped (minimised)
                need(1);
                const uint32_t n = parse_u(a[1]);
                for (uint32_t i = 0; i < n; ++i)
                    if (v.frame()) fail("frame " + std::to_string(i) + " was presented while minimised");
            } else if (c == "screenshot") {
                need(1);
                v.screenshot(a[1]);
            } else if (c == "screenshot-window") {
                need(1);
                v.screenshot_window(a[1]);
            } else if (c == "compare") {  // compare A.png B.png [max differing pixels]
                need(2);
                const Png x = load_png(a[1]), y = load_png(a[2]);
                const uint32_t allowed = a.size() > 3 ? parse_u(a[3]) : 0;
                if (x.w != y.w || x.h != y.h) {
                    fail(a[1] + " is " + std::to_string(x.w) + "x" + std::to_string(x.h) + ", " + a[2] + " is " + std::to_string(y.w) + "x" +
                         std::to_string(y.h));
                } else {
                    uint32_t diff = 0, max_delta = 0;
                    for (size_t p = 0; p < x.rgba.size(); p += 4) {
                        uint32_t d = 0;
                        for (int k = 0; k < 4; ++k) d = std::max<uint32_t>(d, uint32_t(std::abs(int(x.rgba[p + k]) - int(y.rgba[p + k]))));
                        if (d) ++diff;
                        max_delta = std::max(max_delta, d);
                    }
                    std::printf("  %s vs %s: %u differing pixel(s) of %d, max channel delta %u\n", a[1].c_str(), a[2].c_str(), diff, x.w * x.h,
                                max_delta);
                    if (diff > allowed) fail(a[1] + " and " + a[2] + " differ in " + std::to_string(diff) + " pixel(s)");
                }
            } else if (c == "expect-differs") {  // expect-differs A.png B.png: not identical
                need(2);
                const Png x = load_png(a[1]), y = load_png(a[2]);
                if (x.w == y.w && x.h == y.h && x.rgba == y.rgba) fail(a[1] + " and " + a[2] + " are identical");
            } else if (c == "expect-pixel") {  // expect-pixel X Y R G B [tolerance]: last scene image
                need(5);
                const auto& px = v.last_pixels();
                const uint32_t x = parse_u(a[1]), y = parse_u(a[2]), tol = a.size() > 6 ? parse_u(a[6]) : 0;
                if (x >= v.width() || y >= v.height()) throw std::runtime_error("pixel outside the image");
                const uint8_t* p = &px[(size_t(y) * v.width() + x) * 4];
                for (int k = 0; k < 3; ++k)
                    if (std::abs(int(p[k]) - int(parse_u(a[3 + k]))) > int(tol))
                        fail("pixel " + a[1] + "," + a[2] + " is " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]));
            } else if (c == "resize") {  // resize WxH
                need(1);
                const auto x = a[1].find('x');
                if (x == std::string::npos) throw std::runtime_error("resize: expected WxH");
                const uint32_t w = parse_u(a[1].substr(0, x)), h = parse_u(a[1].substr(x + 1));
                if (!v.resize_window(w, h)) fail("the window did not reach " + a[1]);
                v.frame();
                if (v.width() != w || v.height() != h)
                    fail("after resize the frame is " + std::to_string(v.width()) + "x" + std::to_string(v.height()));
            } else if (c == "minimize") {
                v.minimize();
            } else if (c == "restore") {
                v.restore();
            } else if (c == "shader-replace") {  // shader-replace FILE "old text" "new text"
                need(3);
                const auto path = v.shader_dir() / a[1];
                std::string text = read_file(path);
                if (!originals.count(a[1])) originals[a[1]] = text;
                const auto at = text.find(a[2]);
                if (at == std::string::npos) throw std::runtime_error(a[1] + ": text '" + a[2] + "' not found");
                text.replace(at, a[2].size(), a[3]);
                write_file(path, text);
            } else if (c == "shader-restore") {  // shader-restore FILE: the text before the script edited it
                need(1);
                if (!originals.count(a[1])) throw std::runtime_error(a[1] + " was not edited");
                write_file(v.shader_dir() / a[1], originals[a[1]]);
            } else if (c == "reload") {  // reload [ok|error]
                const auto errors = v.reload_shaders();
                if (a.size() > 1 && a[1] == "ok" && !errors.empty()) fail("reload reported " + std::to_string(errors.size()) + " error(s)");
                if (a.size() > 1 && a[1] == "error" && errors.empty()) fail("reload reported no error");
            } else if (c == "set") {  // set debug-mode|exposure|quality|env-rotation VALUE
                need(2);
                if (a[1] == "debug-mode") {
                    if (!renderer::parse_debug_mode(a[2].c_str(), v.settings().debug_mode)) throw std::runtime_error("unknown debug mode");
                } else if (a[1] == "exposure") v.settings().exposure = parse_f(a[2]);
                else if (a[1] == "env-rotation") v.settings().env_rotation = parse_f(a[2]);
                else if (a[1] == "quality") {
                    renderer::Quality q;
                    if (!renderer::parse_quality(a[2], q)) throw std::runtime_error("unknown quality");
                    v.set_quality(q);
                } else throw std::runtime_error("set: unknown setting '" + a[1] + "'");
            } else if (c == "orbit") {  // orbit DYAW DPITCH (degrees)
                need(2);
                v.camera().orbit(parse_f(a[1]), parse_f(a[2]));
            } else if (c == "zoom") {
                need(1);
                v.camera().zoom(parse_f(a[1]));
            } else if (c == "fly") {  // fly RIGHT UP FORWARD (world units, fly mode)
                need(3);
                v.camera().set_mode(CameraMode::Fly);
                v.camera().move({parse_f(a[1]), parse_f(a[2]), parse_f(a[3])});
            } else if (c == "camera") {  // camera start|frame|INDEX
                need(1);
                if (a[1] == "start") v.select_camera(-1);
                else if (a[1] == "frame") v.select_camera(-2);
                else v.select_camera(int(parse_u(a[1])));
            } else if (c == "key") {  // key NAME: a one-shot key as the keyboard would press it
                need(1);
                static const std::map<std::string, int> keys = {{"F", 70}, {"C", 67}, {"R", 82}, {"TAB", 258}, {"HOME", 268},
                                                                {"F12", 301}, {"H", 72}, {"M", 77}, {"T", 84}};
                if (!keys.count(a[1])) throw std::runtime_error("key: unknown key '" + a[1] + "'");
                v.on_key(keys.at(a[1]), 0);
            } else if (c == "expect-no-messages") {
                const auto m = v.take_messages();
                if (!m.empty()) fail(std::to_string(m.size()) + " validation message(s), first: " + m.front());
            } else if (c == "mark-live-objects") {  // remember the RHI object count
                v.device().wait_idle();
                live_marked = v.live_objects();
                std::printf("  live RHI objects: %llu\n", (unsigned long long)live_marked);
            } else if (c == "expect-live-objects-stable") {  // the RHI object count is back to the mark
                v.device().wait_idle();
                const uint64_t now = v.live_objects();
                std::printf("  live RHI objects: %llu (marked %llu)\n", (unsigned long long)now, (unsigned long long)live_marked);
                if (now != live_marked) fail("live RHI objects " + std::to_string(now) + ", marked " + std::to_string(live_marked));
            } else if (c == "exec") {  // exec "SHELL COMMAND": e.g. an X screenshot while the window is up
                need(1);
                const int rc = std::system(a[1].c_str());
                if (rc != 0) fail("exec '" + a[1] + "' exited with " + std::to_string(rc));
            } else if (c == "print-passes") {
                for (const auto& p : v.last_frame().passes) std::printf("  %-14s %-4s %s\n", p.name.c_str(), p.ran ? "ran" : "cut", p.reason.c_str());
                for (const auto& t : v.last_frame().timers) std::printf("  %-14s %8.3f ms (%s)\n", t.name.c_str(), t.ms, rhi::to_string(t.source));
            } else if (c == "watch") {  // watch on|off: reload when shader files change
                need(1);
                v.set_watch_shaders(a[1] == "on");
            } else if (c == "sleep") {  // sleep MS (wall clock; e.g. for the file watcher)
                need(1);
                std::this_thread::sleep_for(std::chrono::milliseconds(parse_u(a[1])));
            } else if (c == "quit") {
                quit = true;
            } else {
                throw std::runtime_error("unknown step '" + c + "'");
            }
        } catch (const std::exception& e) {
            fail(e.what());
        }
    }
    // Leave the shader folder as it was.
    for (const auto& [file, text] : originals) write_file(v.shader_dir() / file, text);
    const auto leftover = v.take_messages();
    if (!leftover.empty()) fail(std::to_string(leftover.size()) + " validation message(s) during the script");
    if (v.message_count() > 0) fail(std::to_string(v.message_count()) + " validation message(s) in total");
    std::printf("script %s: %s (%d failure(s))\n", script.string().c_str(), failures ? "FAILED" : "passed", failures);
    return failures ? 1 : 0;
}

}  // namespace hm::viewer

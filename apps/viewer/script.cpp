// Scripted mode (hm_viewer --script FILE): runs viewer steps one per line and exits with their
// status, so a test drives the real window, swapchain and panel without input injection.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <stb/stb_image.h>

#include "hm/frontend/cli_parse.h"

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

uint32_t parse_u(const std::string& s) { return hm::frontend::parse_integer<uint32_t>(s, "script", 0, 0xFFFFFFFFu); }

float parse_f(const std::string& s) { return float(hm::frontend::parse_real(s, "script", -1e30, 1e30)); }

// One script's run: the steps by name, each a method, and what they share (the failure count,
// the line being run, the shader files the script edited, the marked RHI object count).
class ScriptRunner {
public:
    ScriptRunner(Viewer& v, std::string script) : v_(v), script_(std::move(script)), live_marked_(v.live_objects()) {}

    // Runs every line of `in` (until quit); returns the exit status.
    int run(std::istream& in) {
        std::string line;
        while (!quit_ && std::getline(in, line)) {
            ++lineno_;
            Args a;
            try {
                a = split(line);
            } catch (const std::exception& e) {
                fail(e.what());
                continue;
            }
            if (a.empty()) continue;
            std::printf("[script] %s\n", line.c_str());
            std::fflush(stdout);
            try {
                step(a);
            } catch (const std::exception& e) {
                fail(e.what());
            }
        }
        return finish();
    }

private:
    using Args = std::vector<std::string>;
    using Step = std::function<void(ScriptRunner&, const Args&)>;

    void fail(const std::string& what) {
        std::fprintf(stderr, "%s:%d: FAIL: %s\n", script_.c_str(), lineno_, what.c_str());
        ++failures_;
    }
    static void need(const Args& a, size_t n) {
        if (a.size() < n + 1) throw std::runtime_error(a[0] + " needs " + std::to_string(n) + " argument(s)");
    }

    void step(const Args& a) {
        static const std::map<std::string, std::pair<size_t, Step>> steps = {
            {"frames", {1, &ScriptRunner::frames}},
            {"expect-presented", {1, [](ScriptRunner& r, const Args& a) { r.expect_frames(a, true); }}},
            {"expect-skipped", {1, [](ScriptRunner& r, const Args& a) { r.expect_frames(a, false); }}},
            {"screenshot", {1, [](ScriptRunner& r, const Args& a) { r.v_.screenshot(a[1]); }}},
            {"screenshot-window", {1, [](ScriptRunner& r, const Args& a) { r.v_.screenshot_window(a[1]); }}},
            {"compare", {2, &ScriptRunner::compare}},
            {"expect-differs", {2, &ScriptRunner::expect_differs}},
            {"expect-pixel", {5, &ScriptRunner::expect_pixel}},
            {"resize", {1, &ScriptRunner::resize}},
            {"minimize", {0, [](ScriptRunner& r, const Args&) { r.v_.minimize(); }}},
            {"restore", {0, [](ScriptRunner& r, const Args&) { r.v_.restore(); }}},
            {"shader-replace", {3, &ScriptRunner::shader_replace}},
            {"shader-restore", {1, &ScriptRunner::shader_restore}},
            {"reload", {0, &ScriptRunner::reload}},
            {"set", {2, &ScriptRunner::set}},
            {"orbit", {2, [](ScriptRunner& r, const Args& a) { r.v_.camera().orbit(parse_f(a[1]), parse_f(a[2])); }}},  // degrees
            {"zoom", {1, [](ScriptRunner& r, const Args& a) { r.v_.camera().zoom(parse_f(a[1])); }}},
            {"fly", {3, &ScriptRunner::fly}},
            {"camera", {1, &ScriptRunner::camera}},
            {"key", {1, &ScriptRunner::key}},
            {"expect-no-messages", {0, &ScriptRunner::expect_no_messages}},
            {"mark-live-objects", {0, &ScriptRunner::mark_live_objects}},
            {"expect-live-objects-stable", {0, &ScriptRunner::expect_live_objects_stable}},
            {"exec", {1, &ScriptRunner::exec}},
            {"print-passes", {0, &ScriptRunner::print_passes}},
            {"watch", {1, [](ScriptRunner& r, const Args& a) { r.v_.set_watch_shaders(a[1] == "on"); }}},  // reload on file changes
            {"animation",
             {2, [](ScriptRunner& r, const Args& a) { r.v_.set_animation(int(parse_f(a[1])), parse_f(a[2])); }}},       // N|-1 SECONDS
            {"variant", {1, [](ScriptRunner& r, const Args& a) { r.v_.select_variant(a[1] == "none" ? "" : a[1]); }}},  // NAME|none
            {"play", {1, [](ScriptRunner& r, const Args& a) { r.v_.set_playing(a[1] == "on"); }}},
            {"sleep", {1, [](ScriptRunner&, const Args& a) { std::this_thread::sleep_for(std::chrono::milliseconds(parse_u(a[1]))); }}},
            {"quit", {0, [](ScriptRunner& r, const Args&) { r.quit_ = true; }}},
        };
        const auto it = steps.find(a[0]);
        if (it == steps.end()) throw std::runtime_error("unknown step '" + a[0] + "'");
        need(a, it->second.first);
        it->second.second(*this, a);
    }

    // frames N: render and present N frames.
    void frames(const Args& a) {
        const uint32_t n = parse_u(a[1]);
        uint32_t shown = 0;
        for (uint32_t i = 0; i < n; ++i) shown += v_.frame() ? 1 : 0;
        std::printf("  %u of %u frame(s) presented at %ux%u\n", shown, n, v_.width(), v_.height());
    }

    // expect-presented N: the next N frames all present; expect-skipped N: none does (minimised).
    void expect_frames(const Args& a, bool presented) {
        const uint32_t n = parse_u(a[1]);
        for (uint32_t i = 0; i < n; ++i)
            if (v_.frame() != presented)
                fail("frame " + std::to_string(i) + (presented ? " was not presented" : " was presented while minimised"));
    }

    // compare A.png B.png [max differing pixels]
    void compare(const Args& a) {
        const Png x = load_png(a[1]), y = load_png(a[2]);
        const uint32_t allowed = a.size() > 3 ? parse_u(a[3]) : 0;
        if (x.w != y.w || x.h != y.h) {
            fail(a[1] + " is " + std::to_string(x.w) + "x" + std::to_string(x.h) + ", " + a[2] + " is " + std::to_string(y.w) + "x" +
                 std::to_string(y.h));
            return;
        }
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

    // expect-differs A.png B.png: not identical
    void expect_differs(const Args& a) {
        const Png x = load_png(a[1]), y = load_png(a[2]);
        if (x.w == y.w && x.h == y.h && x.rgba == y.rgba) fail(a[1] + " and " + a[2] + " are identical");
    }

    // expect-pixel X Y R G B [tolerance]: of the last scene image
    void expect_pixel(const Args& a) {
        const auto& px = v_.last_pixels();
        const uint32_t x = parse_u(a[1]), y = parse_u(a[2]), tol = a.size() > 6 ? parse_u(a[6]) : 0;
        if (x >= v_.width() || y >= v_.height()) throw std::runtime_error("pixel outside the image");
        const uint8_t* p = &px[(size_t(y) * v_.width() + x) * 4];
        for (int k = 0; k < 3; ++k)
            if (std::abs(int(p[k]) - int(parse_u(a[3 + k]))) > int(tol))
                fail("pixel " + a[1] + "," + a[2] + " is " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " +
                     std::to_string(p[2]));
    }

    // resize WxH
    void resize(const Args& a) {
        const auto x = a[1].find('x');
        if (x == std::string::npos) throw std::runtime_error("resize: expected WxH");
        const uint32_t w = parse_u(a[1].substr(0, x)), h = parse_u(a[1].substr(x + 1));
        if (!v_.resize_window(w, h)) fail("the window did not reach " + a[1]);
        v_.frame();
        if (v_.width() != w || v_.height() != h)
            fail("after resize the frame is " + std::to_string(v_.width()) + "x" + std::to_string(v_.height()));
    }

    // shader-replace FILE "old text" "new text"
    void shader_replace(const Args& a) {
        const auto path = v_.shader_dir() / a[1];
        std::string text = read_file(path);
        if (!originals_.count(a[1])) originals_[a[1]] = text;
        const auto at = text.find(a[2]);
        if (at == std::string::npos) throw std::runtime_error(a[1] + ": text '" + a[2] + "' not found");
        text.replace(at, a[2].size(), a[3]);
        write_file(path, text);
    }

    // shader-restore FILE: the text before the script edited it
    void shader_restore(const Args& a) {
        if (!originals_.count(a[1])) throw std::runtime_error(a[1] + " was not edited");
        write_file(v_.shader_dir() / a[1], originals_[a[1]]);
    }

    // reload [ok|error]
    void reload(const Args& a) {
        const auto errors = v_.reload_shaders();
        if (a.size() > 1 && a[1] == "ok" && !errors.empty()) fail("reload reported " + std::to_string(errors.size()) + " error(s)");
        if (a.size() > 1 && a[1] == "error" && errors.empty()) fail("reload reported no error");
    }

    // set debug-mode|exposure|quality|env-rotation VALUE
    void set(const Args& a) {
        if (a[1] == "debug-mode") {
            if (!renderer::parse_debug_mode(a[2].c_str(), v_.settings().debug_mode)) throw std::runtime_error("unknown debug mode");
        } else if (a[1] == "exposure")
            v_.settings().exposure = parse_f(a[2]);
        else if (a[1] == "env-rotation")
            v_.settings().env_rotation = parse_f(a[2]);
        else if (a[1] == "quality") {
            renderer::Quality q;
            if (!renderer::parse_quality(a[2], q)) throw std::runtime_error("unknown quality");
            v_.set_quality(q);
        } else
            throw std::runtime_error("set: unknown setting '" + a[1] + "'");
    }

    // fly RIGHT UP FORWARD (world units, fly mode)
    void fly(const Args& a) {
        v_.camera().set_mode(CameraMode::Fly);
        v_.camera().move({parse_f(a[1]), parse_f(a[2]), parse_f(a[3])});
    }

    // camera start|frame|INDEX
    void camera(const Args& a) {
        if (a[1] == "start")
            v_.select_camera(-1);
        else if (a[1] == "frame")
            v_.select_camera(-2);
        else
            v_.select_camera(int(parse_u(a[1])));
    }

    // key NAME: a one-shot key as the keyboard would press it
    void key(const Args& a) {
        static const std::map<std::string, int> keys = {{"F", 70},    {"C", 67}, {"R", 82}, {"TAB", 258}, {"HOME", 268},
                                                        {"F12", 301}, {"H", 72}, {"M", 77}, {"T", 84}};
        if (!keys.count(a[1])) throw std::runtime_error("key: unknown key '" + a[1] + "'");
        v_.on_key(keys.at(a[1]), 0);
    }

    void expect_no_messages(const Args&) {
        const auto m = v_.take_messages();
        if (!m.empty()) fail(std::to_string(m.size()) + " validation message(s), first: " + m.front());
    }

    // mark-live-objects: remember the RHI object count
    void mark_live_objects(const Args&) {
        v_.device().wait_idle();
        live_marked_ = v_.live_objects();
        std::printf("  live RHI objects: %llu\n", (unsigned long long)live_marked_);
    }

    // expect-live-objects-stable: the RHI object count is back to the mark
    void expect_live_objects_stable(const Args&) {
        v_.device().wait_idle();
        const uint64_t now = v_.live_objects();
        std::printf("  live RHI objects: %llu (marked %llu)\n", (unsigned long long)now, (unsigned long long)live_marked_);
        if (now != live_marked_) fail("live RHI objects " + std::to_string(now) + ", marked " + std::to_string(live_marked_));
    }

    // exec "SHELL COMMAND": e.g. an X screenshot while the window is up
    void exec(const Args& a) {
        const int rc = std::system(a[1].c_str());
        if (rc != 0) fail("exec '" + a[1] + "' exited with " + std::to_string(rc));
    }

    void print_passes(const Args&) {
        for (const auto& p : v_.last_frame().passes)
            std::printf("  %-14s %-4s %s\n", p.name.c_str(), p.ran ? "ran" : "cut", p.reason.c_str());
        for (const auto& t : v_.last_frame().timers) std::printf("  %-14s %8.3f ms (%s)\n", t.name.c_str(), t.ms, rhi::to_string(t.source));
    }

    // Leaves the shader folder as it was, counts the validation messages left; the exit status.
    int finish() {
        for (const auto& [file, text] : originals_) write_file(v_.shader_dir() / file, text);
        const auto leftover = v_.take_messages();
        if (!leftover.empty()) fail(std::to_string(leftover.size()) + " validation message(s) during the script");
        if (v_.message_count() > 0) fail(std::to_string(v_.message_count()) + " validation message(s) in total");
        std::printf("script %s: %s (%d failure(s))\n", script_.c_str(), failures_ ? "FAILED" : "passed", failures_);
        return failures_ ? 1 : 0;
    }

    Viewer& v_;
    std::string script_;
    std::map<std::string, std::string> originals_;  // shader files edited by the script
    int failures_ = 0;
    int lineno_ = 0;
    uint64_t live_marked_;
    bool quit_ = false;
};

}  // namespace

int run_script(Viewer& v, const std::filesystem::path& script) {
    std::ifstream in(script);
    if (!in) {
        std::fprintf(stderr, "hm_viewer: %s: cannot read the script\n", script.string().c_str());
        return 1;
    }
    return ScriptRunner(v, script.string()).run(in);
}

}  // namespace hm::viewer

// hm_viewer: the desktop viewer. Opens a GLFW window and renders a glTF scene or a built-in
// scene on the backend chosen at launch, with an orbit/fly camera, a panel (debug modes,
// exposure, quality, per-pass GPU times, the frame graph's passes) and shader hot reload.
// Takes the same scene / camera / size / environment options as hm_render.
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "viewer.h"

#ifndef HM_VIEWER_SHADER_DIR
#define HM_VIEWER_SHADER_DIR "shaders"
#endif

using namespace hm;

namespace {

const char* kViewerHelp = R"(
Viewer options (besides the ones above; --size is the window's start size, --output's folder
receives screenshots, --frames/--timings/--explain-passes/--exr are for hm_render only):
  --script FILE         run the steps in FILE (one per line, see below), exit 0 if all passed
  --shader-dir DIR      shader sources for hot reload (default: the source tree's shaders/)
  --watch-shaders       reload when a file in the shader dir changes (else press R)
  --no-vsync            present without waiting for vertical sync
  --hide-panel          start with the panel hidden (H toggles it)
--gl-context is ignored: with --backend gl the window's own GL 4.5 context is used.

Keys: left drag orbit, right/middle drag pan, wheel zoom; Tab orbit/fly (fly: WASD QE, drag
to look, Shift faster); F frame the scene; Home the start view; C next glTF camera; M next
debug mode; R or F5 reload shaders; F12 (or P) screenshot of the scene image, Shift+F12 of the
window with the panel; T the path-traced reference of the same camera (accumulates while the
camera is still); H hide the panel; Esc quit.

Script steps: frames N | expect-presented N | expect-skipped N | screenshot FILE |
  screenshot-window FILE | compare A B [PIXELS] | expect-differs A B | expect-pixel X Y R G B [TOL] |
  resize WxH | minimize | restore | shader-replace FILE "OLD" "NEW" | shader-restore FILE |
  reload [ok|error] | set debug-mode|exposure|quality|env-rotation V | orbit DYAW DPITCH |
  zoom F | fly R U F | camera start|frame|INDEX | key F|C|R|TAB|HOME|F12|H|M|T |
  expect-no-messages | mark-live-objects | expect-live-objects-stable | exec "CMD" |
  print-passes | quit
Exit status: 0 on success, 1 on any failure (the backend cannot start, no display, a failed
script step), 2 on bad arguments.
)";

}  // namespace

int main(int argc, char** argv) {
    viewer::ViewerOptions vo;
    vo.shader_dir = HM_VIEWER_SHADER_DIR;
    std::vector<char*> rest{argv[0]};
    try {
        for (int i = 1; i < argc; ++i) {
            const std::string a = argv[i];
            auto value = [&]() -> std::string {
                if (i + 1 >= argc) throw apps::UsageError(a + " needs a value");
                return argv[++i];
            };
            if (a == "--script") vo.script = value();
            else if (a == "--shader-dir") vo.shader_dir = value();
            else if (a == "--watch-shaders") vo.watch_shaders = true;
            else if (a == "--no-vsync") vo.vsync = false;
            else if (a == "--hide-panel") vo.hide_panel = true;
            else rest.push_back(argv[i]);
        }
        vo.common = apps::parse_options(int(rest.size()), rest.data(), "hm_viewer");
    } catch (const apps::UsageError& e) {
        std::fprintf(stderr, "hm_viewer: %s\n(see hm_viewer --help)\n", e.what());
        return 2;
    }
    if (vo.common.help) {
        std::string help = apps::help_text("hm_viewer");
        const auto pos = help.find("Renders a glTF");
        if (pos != std::string::npos) help.replace(pos, std::strlen("Renders a glTF"), "Shows a glTF");
        const auto exit_pos = help.find("\nExit status:");
        if (exit_pos != std::string::npos) help.erase(exit_pos);
        std::fputs(help.c_str(), stdout);
        std::fputs(kViewerHelp, stdout);
        return 0;
    }
    if (vo.common.gl_context_given) std::fprintf(stderr, "hm_viewer: --gl-context ignored: the window provides the GL context\n");
    try {
        viewer::Viewer v(std::move(vo));
        if (!v.shader_dir().empty() && !std::filesystem::is_directory(v.shader_dir()))
            std::fprintf(stderr, "hm_viewer: warning: shader dir %s does not exist (hot reload will fail)\n", v.shader_dir().string().c_str());
        const std::string script = v.script();
        if (!script.empty()) return viewer::run_script(v, script);
        v.run();
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hm_viewer: error: %s\n", e.what());
        return 1;
    }
}

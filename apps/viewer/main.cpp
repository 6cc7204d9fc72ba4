// hm_viewer: the desktop viewer. Opens a GLFW window and renders a glTF scene or a built-in
// scene on the backend chosen at launch, with an orbit/fly camera, a panel (debug modes,
// exposure, quality, per-pass GPU times, the frame graph's passes) and shader hot reload.
// Takes the same scene / camera / size / environment options as hm_render.
#include <cstdio>
#include <string>
#include <vector>

#include "viewer.h"

#ifndef HM_VIEWER_SHADER_DIR
#define HM_VIEWER_SHADER_DIR "shaders"
#endif

using namespace hm;

namespace {

const char* kViewerOptionsHeading = R"(
Viewer options (besides the ones above; --size is the window's start size, --output's folder
receives screenshots, --frames/--timings/--explain-passes/--exr are for hm_render only):
)";

const char* kViewerNotes = R"(--gl-context is ignored: with --backend gl the window's own GL 4.5 context is used.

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
  print-passes | animation N|-1 SECONDS | play on|off | quit
Exit status: 0 on success, 1 on any failure (the backend cannot start, no display, a failed
script step), 2 on bad arguments.
)";

// hm_render's options, then the viewer's own.
void add_viewer_options(frontend::CommandLine& cl, viewer::ViewerOptions& vo) {
    frontend::add_options(cl, vo.common);
    cl.note(kViewerOptionsHeading)
        .text("--script", "FILE", "run the steps in FILE (one per line, see below), exit 0 if all passed", vo.script)
        .custom("--shader-dir", "DIR", "shader sources for hot reload (default: the source tree's shaders/)",
                [&vo](const std::string&, const std::string& v) { vo.shader_dir = v; })
        .flag("--watch-shaders", "reload when a file in the shader dir changes (else press R)", vo.watch_shaders)
        .flag("--no-vsync", "present without waiting for vertical sync", vo.vsync, false)
        .flag("--hide-panel", "start with the panel hidden (H toggles it)", vo.hide_panel)
        .note(kViewerNotes);
}

}  // namespace

int main(int argc, char** argv) {
    viewer::ViewerOptions vo;
    vo.shader_dir = HM_VIEWER_SHADER_DIR;
    frontend::CommandLine cl("hm_viewer", "Shows a glTF 2.0 scene or a built-in scene with Himalaya.");
    add_viewer_options(cl, vo);
    if (const auto status = cl.parse_for_main(argc, argv, vo.common.help)) return *status;
    if (vo.common.gl_context_given) std::fprintf(stderr, "hm_viewer: --gl-context ignored: the window provides the GL context\n");
    try {
        viewer::Viewer v(std::move(vo));
        if (!v.shader_dir().empty() && !std::filesystem::is_directory(v.shader_dir()))
            std::fprintf(stderr, "hm_viewer: warning: shader dir %s does not exist (hot reload will fail)\n",
                         v.shader_dir().string().c_str());
        const std::string script = v.script();
        if (!script.empty()) return viewer::run_script(v, script);
        v.run();
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hm_viewer: error: %s\n", e.what());
        return 1;
    }
}

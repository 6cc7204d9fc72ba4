// Draws a UI's triangle lists (Dear ImGui's ImDrawData, converted by the app) through the RHI,
// so the viewer's panel looks the same on every backend and no backend type reaches the app.
// The types below mirror ImDrawVert / ImDrawCmd but do not include ImGui: the renderer does
// not depend on it. Shaders: shaders/imgui.vert, shaders/imgui.frag.
#pragma once

#include <cstdint>
#include <filesystem>
#include <array>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hm/renderer/shader_library.h"
#include "hm/rhi/device.h"

namespace hm::renderer {

// Same layout as ImDrawVert (pos, uv, col as RGBA8 sRGB-encoded): 20 bytes.
struct UiVertex {
    float x, y;
    float u, v;
    uint32_t rgba;
};
static_assert(sizeof(UiVertex) == 20);

struct UiDrawCmd {
    float clip[4];                          // x0, y0, x1, y1 in display pixels (top-left origin)
    const rhi::Texture* texture = nullptr;  // sampled; null: the font texture given to record()
    uint32_t first_index = 0;
    uint32_t index_count = 0;
    int32_t vertex_offset = 0;
};

struct UiDrawList {
    std::vector<UiVertex> vertices;
    std::vector<uint16_t> indices;
    std::vector<UiDrawCmd> commands;
};

class ImguiPass {
public:
    explicit ImguiPass(rhi::Device& device);
    ~ImguiPass();

    // Records one render pass into `target` (a colour render target): first `background`
    // copied texel for texel when given (it must be at least the target's size; else the
    // target is cleared to black), then the lists in order, alpha-blended, scissored by their
    // clip rectangles. `display_w/h`: the UI's coordinate space (usually the target's size).
    // Buffers are written in place, one pair per frame in flight (kCopies): record waits for
    // the submission that used this frame's pair, which the caller names with submitted().
    void record(rhi::CommandList& cmd, const rhi::Texture& target, const rhi::Texture* background, std::span<const UiDrawList> lists,
                const rhi::Texture& font, float display_w, float display_h);

    // The submission of the list record() last recorded into.
    void submitted(rhi::SubmissionId id) { ring_.submitted(id); }
    static constexpr uint32_t kCopies = 3;

    // Recompiles imgui.vert/.frag from source_dir; a failure keeps the old pipeline.
    std::vector<std::string> reload_shaders(const std::filesystem::path& source_dir);

private:
    const rhi::Pipeline& pipeline(rhi::Format format);
    const rhi::BindGroup& group_for(const rhi::Texture& texture);

    rhi::Device& device_;
    ShaderLibrary shaders_;
    std::unique_ptr<rhi::BindGroupLayout> layout_;
    std::unique_ptr<rhi::Sampler> sampler_;
    std::map<rhi::Format, std::unique_ptr<rhi::Pipeline>> pipelines_;
    uint64_t generation_ = 0;
    // Per frame: groups made this frame (textures may be reallocated at the same address).
    std::map<const rhi::Texture*, std::unique_ptr<rhi::BindGroup>> groups_;
    struct Copy {
        std::unique_ptr<rhi::Buffer> vertices, indices;
    };
    std::array<Copy, kCopies> copies_;
    rhi::FrameRing ring_{kCopies};
};

}  // namespace hm::renderer

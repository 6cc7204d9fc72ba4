// The frame graph: each pass declares the textures it creates, writes and reads, and whether
// the scene needs it. compile() walks back from the outputs and keeps only passes whose effect
// reaches an output and whose condition holds; textures are allocated only for kept passes
// (from a pool that persists across frames), and the render/compute pass descriptions handed
// to the RHI (attachments, load ops, sampled textures) are derived from the declarations, so
// barriers and layouts follow from them. Passes never see a backend type.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hm/rhi/device.h"

namespace hm::renderer {

struct FgTexture {
    uint32_t index = UINT32_MAX;
    bool valid() const { return index != UINT32_MAX; }
};

// Whether the scene calls for a pass, and why (shown by --explain-passes).
struct PassNeed {
    bool needed = true;
    std::string reason;
    static PassNeed yes(std::string why = {}) { return {true, std::move(why)}; }
    static PassNeed no(std::string why) { return {false, std::move(why)}; }
};

enum class PassKind { Render, Compute };

class PassBuilder;
class PassContext;

struct PassReport {
    std::string name;
    bool ran = false;
    std::string reason;  // why it ran, or why it was culled
};

// Textures that outlive a frame: allocated on first use, reused while the desc is unchanged,
// freed when a compiled frame no longer uses them.
class TexturePool {
public:
    explicit TexturePool(rhi::Device& device) : device_(device) {}
    const rhi::Texture* acquire(const std::string& name, const rhi::TextureDesc& desc);
    void release_unused(const std::vector<std::string>& used_names);
    size_t size() const { return textures_.size(); }
    const rhi::Texture* find(const std::string& name) const;
    std::vector<std::string> names() const;

private:
    rhi::Device& device_;
    std::map<std::string, std::unique_ptr<rhi::Texture>> textures_;
};

class FrameGraph {
public:
    using SetupFn = std::function<void(PassBuilder&)>;
    using RecordFn = std::function<void(rhi::CommandList&, const PassContext&)>;

    explicit FrameGraph(TexturePool& pool) : pool_(pool) {}

    // A texture from outside the graph (the output image, a swapchain image).
    FgTexture import(const std::string& name, const rhi::Texture& texture);
    void mark_output(FgTexture t);

    // Adds a pass. `setup` declares its resources; `record` runs only if the pass is kept.
    // `forced` keeps it even when its condition is false (used by the culling tests).
    void add_pass(const std::string& name, PassKind kind, PassNeed need, const SetupFn& setup, RecordFn record,
                  bool forced = false);

    // Culls, allocates, and returns the report (in declaration order).
    const std::vector<PassReport>& compile();
    // Records every kept pass, each wrapped in a GPU timer and a debug label of its name.
    void execute(rhi::CommandList& cmd);

    const std::vector<PassReport>& report() const { return report_; }

private:
    friend class PassBuilder;
    friend class PassContext;

    struct Use {
        FgTexture texture;
        enum Kind { Create, Write, Read } kind;
        enum Access { Color, Depth, DepthReadOnly, Sampled, Storage } access;
        bool optional = false;
        std::array<float, 4> clear{0, 0, 0, 0};
        uint32_t layer = 0;
    };
    struct Pass {
        std::string name;
        PassKind kind;
        PassNeed need;
        bool forced = false;
        std::vector<Use> uses;
        RecordFn record;
        bool live = false;
    };
    struct Resource {
        std::string name;
        std::optional<rhi::TextureDesc> desc;  // created in the graph
        const rhi::Texture* texture = nullptr; // imported, or allocated by compile()
        bool output = false;
        bool produced = false;  // a live pass writes it
    };

    TexturePool& pool_;
    std::vector<Pass> passes_;
    std::vector<Resource> resources_;
    std::vector<PassReport> report_;
};

// What a pass's setup function declares. Creating a texture makes this pass its first writer
// (cleared); writing an existing texture loads its contents; reads are sampled in shaders.
class PassBuilder {
public:
    FgTexture create_color(const std::string& name, const rhi::TextureDesc& desc, std::array<float, 4> clear = {0, 0, 0, 0});
    FgTexture create_depth(const std::string& name, const rhi::TextureDesc& desc, float clear = 0.0f);
    // A depth array rendered one layer per sub-pass (shadow cascades): declared once here.
    FgTexture create_layered_depth(const std::string& name, const rhi::TextureDesc& desc);
    void write_color(FgTexture t);
    void read_depth_attachment(FgTexture t);  // depth test only, no depth write
    void write_depth(FgTexture t);            // depth test and write, loads the contents
    // Sampled in a shader. Optional reads do not keep their producer alive; if the producer
    // is culled, PassContext::texture() returns null and the pass binds a stand-in.
    void sample(FgTexture t, bool optional = false);
    void storage(FgTexture t);

private:
    friend class FrameGraph;
    PassBuilder(FrameGraph& g, size_t pass) : graph_(g), pass_(pass) {}
    FrameGraph& graph_;
    size_t pass_;
};

class PassContext {
public:
    // Null for an optional read whose producer did not run.
    const rhi::Texture* texture(FgTexture t) const;
    // The layered-depth helper: begins a depth-only render pass into one layer.
    void begin_depth_layer(rhi::CommandList& cmd, FgTexture t, uint32_t layer, const std::string& label) const;

private:
    friend class FrameGraph;
    PassContext(const FrameGraph& g, size_t pass) : graph_(g), pass_(pass) {}
    const FrameGraph& graph_;
    size_t pass_;
};

}  // namespace hm::renderer

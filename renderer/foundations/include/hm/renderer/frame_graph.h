// The frame graph: each pass declares, in its setup function, the textures it creates, writes
// and reads, into a struct of its own (its data), and whether the scene needs it; its record
// function receives that struct. compile() walks back from the outputs and keeps only passes
// whose effect reaches an output and whose condition holds; textures are allocated only for
// kept passes (from a pool that persists across frames), and the render/compute pass
// descriptions handed to the RHI (attachments, load ops, sampled textures) are derived from
// the declarations, so barriers and layouts follow from them. Passes never see a backend type.
//
// Writes are versioned: creating a texture makes version 0, and each later pass that writes it
// makes the next version, whose handle the write returns. Reading (or writing) a version older
// than the newest is an error, and culling follows versions: a pass is kept when a version it
// makes is needed. add_pass returns a handle that says, after compile(), whether the pass ran.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "hm/rhi/device.h"

namespace hm::renderer {

// One version of a graph texture (see the file comment).
struct FgTexture {
    uint32_t index = UINT32_MAX;
    uint32_t version = 0;
    bool valid() const { return index != UINT32_MAX; }
};

// One version of a buffer that lives outside the graph (imported), written by a pass in place
// (the skinning pass's posed vertices): versioned and culled like a texture; the RHI orders
// all memory between passes, so a later pass sees the write.
struct FgBuffer {
    uint32_t index = UINT32_MAX;
    uint32_t version = 0;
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

class FrameGraph;
class PassBuilder;
class PassContext;
struct TestAccess;  // hm/renderer/test_access.h: hooks for tests only

struct PassReport {
    std::string name;
    bool ran = false;
    std::string reason;  // why it ran, or why it was culled
};

// A pass added to a graph. Valid while its graph lives.
class FgPassHandle {
public:
    FgPassHandle() = default;
    // Whether compile() kept the pass; throws before compile() (culling decides it).
    bool ran() const;
    const std::string& name() const;

protected:
    friend class FrameGraph;
    FgPassHandle(const FrameGraph* graph, uint32_t index) : graph_(graph), index_(index) {}
    const FrameGraph* graph_ = nullptr;
    uint32_t index_ = 0;
};

// The same, with the data its setup declared (the handles it created and the versions it wrote).
template <class Data>
class FgPass : public FgPassHandle {
public:
    FgPass() = default;
    const Data& data() const { return *data_; }
    const Data* operator->() const { return data_; }

private:
    friend class FrameGraph;
    FgPass(const FrameGraph* graph, uint32_t index, const Data* data) : FgPassHandle(graph, index), data_(data) {}
    const Data* data_ = nullptr;
};

// Data of a pass that declares nothing.
struct FgNoData {};

// A texture the pool holds, and its generation: a number that changes whenever the pool
// creates the texture anew (first use, a changed desc, reuse after it was freed) and is never
// given to another texture, so a bind group made from it can be kept until the generation
// changes (a re-created texture may come back at the same address).
struct PooledTexture {
    const rhi::Texture* texture = nullptr;
    uint64_t generation = 0;
};

// Textures that outlive a frame: allocated on first use, reused while the desc is unchanged,
// freed when a compiled frame no longer uses them.
class TexturePool {
public:
    explicit TexturePool(rhi::Device& device) : device_(device) {}
    PooledTexture acquire(const std::string& name, const rhi::TextureDesc& desc);
    void release_unused(const std::vector<std::string>& used_names);
    size_t size() const { return textures_.size(); }
    const rhi::Texture* find(const std::string& name) const;
    std::vector<std::string> names() const;
    // A generation for a texture the pool does not hold (FrameGraph::import), from the same
    // counter, so one number never names two textures.
    uint64_t new_generation() { return ++last_generation_; }

private:
    struct Entry {
        std::unique_ptr<rhi::Texture> texture;
        uint64_t generation = 0;
    };
    rhi::Device& device_;
    std::map<std::string, Entry> textures_;
    uint64_t last_generation_ = 0;
};

class FrameGraph {
public:
    // The generation of an import whose owner does not track one: PassContext::generation()
    // refuses it, so no bind group is kept on it by mistake.
    static constexpr uint64_t kUntracked = 0;

    explicit FrameGraph(TexturePool& pool) : pool_(pool) {}
    FrameGraph(const FrameGraph&) = delete;  // pass handles point at it
    FrameGraph& operator=(const FrameGraph&) = delete;

    // A texture from outside the graph (the output image, an environment). `generation`
    // (TexturePool::new_generation) changes whenever the owner replaces the texture.
    FgTexture import(const std::string& name, const rhi::Texture& texture, uint64_t generation = kUntracked);
    // This version must reach the end of the frame; compile() checks it is still the newest.
    void mark_output(FgTexture t);
    // A buffer from outside the graph, and the version of it that must reach the end of the frame.
    FgBuffer import_buffer(const std::string& name, const rhi::Buffer& buffer);
    void mark_output(FgBuffer b) { mark_output(FgTexture{b.index, b.version}); }

    // Adds a pass with data of type Data: `setup(PassBuilder&, Data&)` runs now and declares its
    // resources into the data; `record(rhi::CommandList&, const PassContext&, const Data&)`
    // runs in execute() only if the pass is kept.
    template <class Data = FgNoData, class Setup, class Record>
    FgPass<Data> add_pass(const std::string& name, PassKind kind, PassNeed need, Setup&& setup, Record&& record);

    // Culls, allocates, and returns the report (in declaration order).
    const std::vector<PassReport>& compile();
    // Records every kept pass, each wrapped in a GPU timer and a debug label of its name.
    void execute(rhi::CommandList& cmd);

    const std::vector<PassReport>& report() const { return report_; }

private:
    friend class FgPassHandle;
    friend class PassBuilder;
    friend class PassContext;
    friend struct TestAccess;

    using RecordFn = std::function<void(rhi::CommandList&, const PassContext&)>;
    struct Use {
        FgTexture texture;  // the version read, or the version this pass makes
        enum Kind { Create, Write, Read } kind;
        enum Access { Color, Depth, DepthReadOnly, Sampled, Storage, Resolve, Buffer } access;
        bool optional = false;
        std::array<float, 4> clear{0, 0, 0, 0};
        uint32_t layer = 0;
        uint32_t source = UINT32_MAX;  // Resolve: the resource of the multisampled attachment
    };
    struct Pass {
        std::string name;
        PassKind kind;
        PassNeed need;
        std::shared_ptr<void> data;  // the Data of add_pass; record points into it
        RecordFn record;
        std::vector<Use> uses;
        bool live = false;
    };
    struct Resource {
        std::string name;
        std::optional<rhi::TextureDesc> desc;   // created in the graph
        const rhi::Texture* texture = nullptr;  // imported, or allocated by compile()
        uint64_t generation = kUntracked;
        // writers[v]: the pass that made version v (UINT32_MAX: imported).
        std::vector<uint32_t> writers;
        bool produced = false;  // a kept pass created it (or it is imported)
    };

    uint32_t new_pass(const std::string& name, PassKind kind, PassNeed need, std::shared_ptr<void> data, RecordFn record);
    // The declaration helpers of PassBuilder.
    FgTexture create(uint32_t pass, const std::string& name, const rhi::TextureDesc& desc, Use use);
    FgTexture write(uint32_t pass, FgTexture t, Use::Access access);
    void read(uint32_t pass, FgTexture t, Use::Access access, bool optional);
    // Throws when t is not the newest version of its texture (what `what` does with it).
    void require_newest(FgTexture t, uint32_t pass, const char* what) const;
    bool ran(uint32_t pass) const;

    TexturePool& pool_;
    std::vector<Pass> passes_;
    std::vector<Resource> resources_;
    std::vector<FgTexture> outputs_;
    std::vector<PassReport> report_;
    bool compiled_ = false;
    std::set<std::string> forced_;  // TestAccess::force_pass: kept even when not needed
};

// What a pass's setup function declares. Creating a texture makes this pass its first writer
// (cleared); writing an existing texture loads its contents and returns the next version;
// reads are sampled in shaders. A pass that declares the same texture twice (a target it
// creates and binds as storage) makes one version of it.
class PassBuilder {
public:
    FgTexture create_color(const std::string& name, const rhi::TextureDesc& desc, std::array<float, 4> clear = {0, 0, 0, 0});
    FgTexture create_depth(const std::string& name, const rhi::TextureDesc& desc, float clear = 0.0f);
    // A depth array rendered one layer per sub-pass (shadow cascades): declared once here.
    FgTexture create_layered_depth(const std::string& name, const rhi::TextureDesc& desc);
    [[nodiscard]] FgTexture write_color(FgTexture t);
    [[nodiscard]] FgTexture write_depth(FgTexture t);  // depth test and write, loads the contents
    void read_depth_attachment(FgTexture t);           // depth test only, no depth write
    // A single-sample texture this pass creates by resolving `attachment` (a multisampled
    // colour or depth attachment of this pass) at its end: rhi::ColorAttachment::resolve /
    // DepthAttachment::resolve (colour averaged, depth one sample's value).
    FgTexture create_resolve(FgTexture attachment, const std::string& name, const rhi::TextureDesc& desc);
    // Sampled in a shader. Optional reads do not keep their producer alive; if the producer
    // is culled, PassContext::texture() returns null and the pass binds a stand-in.
    void sample(FgTexture t, bool optional = false);
    // Written (or read) as a storage image.
    FgTexture storage(FgTexture t);
    // An imported buffer written in place by this pass (storage), and one read (by any stage).
    [[nodiscard]] FgBuffer write_buffer(FgBuffer b);
    void read_buffer(FgBuffer b);

private:
    friend class FrameGraph;
    PassBuilder(FrameGraph& g, uint32_t pass) : graph_(g), pass_(pass) {}
    FrameGraph& graph_;
    uint32_t pass_;
};

class PassContext {
public:
    // Null for an optional read whose producer did not run, or an invalid handle.
    const rhi::Texture* texture(FgTexture t) const;
    // The generation of the texture behind t (PooledTexture; the one given to import()), 0 when
    // texture(t) is null. Throws for an import without one (kUntracked).
    uint64_t generation(FgTexture t) const;
    // The layered-depth helper: begins a depth-only render pass into one layer.
    void begin_depth_layer(rhi::CommandList& cmd, FgTexture t, uint32_t layer, const std::string& label) const;

private:
    friend class FrameGraph;
    PassContext(const FrameGraph& g, uint32_t pass) : graph_(g), pass_(pass) {}
    const FrameGraph& graph_;
    uint32_t pass_;
};

template <class Data, class Setup, class Record>
FgPass<Data> FrameGraph::add_pass(const std::string& name, PassKind kind, PassNeed need, Setup&& setup, Record&& record) {
    auto data = std::make_shared<Data>();
    Data* raw = data.get();
    const uint32_t index = new_pass(name, kind, std::move(need), data,
                                    [raw, record = std::forward<Record>(record)](rhi::CommandList& cmd, const PassContext& ctx) {
                                        record(cmd, ctx, std::as_const(*raw));
                                    });
    PassBuilder builder(*this, index);
    setup(builder, *raw);
    return FgPass<Data>(this, index, raw);
}

}  // namespace hm::renderer

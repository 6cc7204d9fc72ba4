// Command recording. GL executes immediately, but the RHI contract is Vulkan's: effects in
// submission order, nothing at record time. So a GlCommandList records a compact stream of
// plain commands (no closures, no heap allocation per draw: variable-size data goes to side
// arrays, and the arrays' capacity is recycled through the device) and Device::submit replays
// it, skipping GL calls whose state is already current. Misuse was checked by the validation
// layer (rhi/src/validation.cpp).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "gl_api.h"
#include "hm/rhi/device.h"

namespace hm::gl {

class GlDevice;
class GlPipeline;
class GlBindGroup;
class GlBuffer;
class GlTexture;

// One op per RHI command, named as the command (Op::draw records CommandList::draw): made from
// the list in hm/rhi/commands.h, so a new command is a new op, and run()'s switch says so.
enum class Op : uint8_t {
#define HM_GL_OP(ret, name, params) name,
    HM_RHI_COMMAND_LIST_COMMANDS(HM_GL_OP)
#undef HM_GL_OP
};
// The RHI call of each op (its name), named in glGetError messages.
const char* op_name(Op op);

// Push-constant writes up to this size travel inside their Command (the per-draw constants of
// a renderer are a few words); larger ones in CommandStream::push_bytes.
constexpr uint32_t kInlinePushBytes = 16;

// One recorded command: an op and its arguments (32 bytes). Names, render-pass descs and
// large push-constant writes live in the stream's side arrays; `Index::at` points there.
struct Command {
    struct Index {
        uint32_t at;
    };
    struct Rect {
        float x, y, w, h;
    };
    struct Scissor {
        int32_t x, y;
        uint32_t w, h;
    };
    struct Group {
        const GlBindGroup* group;
        uint32_t point, index;
    };
    struct Push {
        uint16_t offset, size;
        uint32_t at;                        // in push_bytes, when size > kInlinePushBytes
        std::byte bytes[kInlinePushBytes];  // else here
        const std::byte* data(const std::vector<std::byte>& side) const { return size > kInlinePushBytes ? side.data() + at : bytes; }
    };
    struct Vertex {
        uint64_t offset;
        GLuint buffer;
        uint32_t slot;
    };
    struct IndexBuf {
        uint64_t offset;
        GLuint buffer;
        GLenum type;
    };
    struct Draw {
        uint32_t count, instances, first, first_instance;
        int32_t vertex_offset;
    };
    struct Dispatch {
        uint32_t x, y, z;
    };
    struct Read {
        const GlTexture* texture;
        uint32_t mip, layer;
    };
    Op op;
    union {
        Index index;
        Rect viewport;
        Scissor scissor;
        const GlPipeline* pipeline;
        Group group;
        Push push;
        Vertex vertex;
        IndexBuf index_buffer;
        Draw draw;
        Dispatch dispatch;
        Read read;
    };
};
static_assert(sizeof(Command) == 32, "a Command is two to a cache line");

// What a command list records into. The device keeps spare streams so that their arrays'
// capacity is reused frame after frame.
struct CommandStream {
    struct RenderPass {
        rhi::RenderPassDesc desc;
        uint32_t width = 0, height = 0;
    };
    std::vector<Command> commands;
    std::vector<RenderPass> render_passes;
    std::vector<std::string> names;  // compute passes, timers, labels
    std::vector<std::byte> push_bytes;
    // The arguments of indirect draws and dispatches (too large for a Command).
    struct Indirect {
        uint64_t offset = 0, count_offset = 0;
        GLuint buffer = 0, count_buffer = 0;
        uint32_t draw_count = 1, stride = 0;
    };
    std::vector<Indirect> indirect;
    void clear() {
        commands.clear();
        render_passes.clear();
        names.clear();
        push_bytes.clear();
        indirect.clear();
    }
};

// State while replaying one command list; reset for every submission, like a Vulkan command
// buffer's state. The `bound_*` / `*_for` members remember what GL holds already, so that a
// draw repeats no binding that has not changed.
template <size_t N>
constexpr std::array<GLuint, N> filled(GLuint v) {
    std::array<GLuint, N> a{};
    a.fill(v);
    return a;
}

struct ReplayState {
    std::array<const GlPipeline*, 2> pipelines{};  // per bind point, see groups
    const GlPipeline* pipeline = nullptr;          // of the draw/dispatch being executed
    GLuint program = 0;                            // in glUseProgram
    const GlPipeline* applied = nullptr;           // whose fixed-function state GL currently holds
    bool masks_dirty = false;                      // clears have set the write masks since `applied`
    // [0] graphics, [1] compute: separate bind points, as in Vulkan.
    std::array<std::array<const GlBindGroup*, rhi::kMaxBindGroups>, 2> groups{};
    // GL's binding points are one table for every program: the groups bound there, valid
    // while groups_for (whose slot table placed them) stays the pipeline in use.
    const GlPipeline* groups_for = nullptr;
    std::array<const GlBindGroup*, rhi::kMaxBindGroups> bound_groups{};
    // False while bound_groups holds every group of groups_for's bind point (no set_bind_group
    // since): a draw then walks no group.
    bool groups_dirty = true;
    // What GL's binding points hold, as far as this replay set them (slots past the arrays are
    // always set): an entry equal to it is not bound again. Materials share textures, and
    // every pipeline change rebinds its groups, so most rebinds repeat what is there.
    struct Range {
        GLuint buffer = ~0u;
        GLintptr offset = -1;
        GLsizeiptr size = -1;
        bool operator==(const Range&) const = default;
    };
    struct Image {
        GLuint texture = ~0u;
        GLint mip = -1;
        GLboolean layered = GL_FALSE;
        GLenum format = 0;
        bool operator==(const Image&) const = default;
    };
    std::array<Range, 32> ubo_bound, ssbo_bound;
    std::array<GLuint, 64> texture_bound = filled<64>(~0u), sampler_bound = filled<64>(~0u);
    std::array<Image, 16> image_bound;
    struct VertexBuffer {
        GLuint buffer = 0;
        GLintptr offset = 0;
    };
    std::array<VertexBuffer, 16> vertex_buffers{};
    GLuint index_buffer = 0;
    GLenum index_type = GL_UNSIGNED_INT;
    uint64_t index_offset = 0;
    // The VAO of vertex_for holds vertex_buffers / index_buffer unless vertex_dirty.
    const GlPipeline* vertex_for = nullptr;
    bool vertex_dirty = true;
    std::array<std::byte, rhi::kMaxPushConstantBytes> push{};
    // The bytes of `push` written since the last sync, [push_first, push_end) (empty when
    // push_first >= push_end): only members overlapping them are compared at the next draw.
    uint32_t push_first = 0, push_end = rhi::kMaxPushConstantBytes;
    const GlPipeline* push_synced = nullptr;  // whose uniforms hold `push` outside that range
    GLuint draw_indirect_buffer = 0;          // in GL_DRAW_INDIRECT_BUFFER
    GLuint dispatch_indirect_buffer = 0;      // in GL_DISPATCH_INDIRECT_BUFFER
    GLuint parameter_buffer = 0;              // in GL_PARAMETER_BUFFER
    GLuint base_instance_program = 0;         // whose base-instance uniform holds base_instance
    GLint base_instance = 0;
    // The pass being replayed: attachments to invalidate at its end (StoreOp::DontCare).
    GLuint fbo = 0;
    const CommandStream::RenderPass* pass = nullptr;  // its resolves run at its end
    std::vector<GLenum> invalidate_at_end;
    bool labelled_pass = false;
    // The debug labels open (push_label), innermost last, up to their capacity: a pass whose
    // name is the innermost label's (the frame graph labels each pass with its name) opens no
    // second group of the same name.
    std::array<const std::string*, 8> labels{};
    uint32_t label_depth = 0;
    bool inside_label(const std::string& name) const {
        return label_depth > 0 && label_depth <= labels.size() && *labels[label_depth - 1] == name;
    }
    int open_timer = -1;
    // Makes the bind point's pipeline current for a draw (compute = false) or dispatch.
    const GlPipeline& use(const GlApi& gl, bool compute);
    // A pass begins: bindings made in an earlier pass are not relied on.
    void forget_bindings() {
        groups_for = nullptr;
        groups_dirty = true;
        vertex_for = nullptr;
        vertex_dirty = true;
    }
};

class GlCommandList final : public rhi::CommandList {
public:
    explicit GlCommandList(GlDevice& device);
    ~GlCommandList() override;

    HM_RHI_COMMAND_LIST_OVERRIDES  // every do_ hook of rhi/include/hm/rhi/commands.h

    // Replays every command; called by GlDevice::submit (the validation layer checked the list).
    void execute();

private:
    Command& record(Op op) {
        Command& c = stream_.commands.emplace_back();
        c.op = op;
        return c;
    }
    void record_indirect(Op op, const CommandStream::Indirect& args) {
        stream_.indirect.push_back(args);
        record(op).index = {uint32_t(stream_.indirect.size() - 1)};
    }
    uint32_t name(const std::string& text) {
        stream_.names.push_back(text);
        return uint32_t(stream_.names.size() - 1);
    }
    void run(const Command& c, ReplayState& s);

    GlDevice& device_;
    CommandStream stream_;
    bool compute_pass_ = false;  // which bind point set_bind_group records into
};

// Binds every group of the current pipeline and the push constants that GL does not hold
// yet; used by draw and dispatch.
void bind_resources(GlDevice& device, const GlApi& gl, ReplayState& s, uint32_t first_instance);

}  // namespace hm::gl

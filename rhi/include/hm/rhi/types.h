// Plain description structs and enums of the RHI. Every field has a usable zero/default value,
// so a desc reads like `TextureDesc{.format = Format::RGBA8, .width = 64, .height = 64}`.
// Nothing here knows about Vulkan or OpenGL.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace hm::rhi {

// What kind of failure an rhi::Error is. Callers and tests match the code (and, for
// Unsupported, the feature), never the message text.
enum class ErrorCode : uint8_t {
    Misuse,       // a call broke a rule of the validation layer (device.h); the message names the fix
    Unsupported,  // the device lacks a feature or limit the call needs; Error::feature() names it
    Driver,       // the API, driver or shader compiler refused: out of memory, compile error, device lost
    Timeout,      // a bounded wait passed its bound
    Failed,       // anything else: bad input above the RHI (a file, an option), a renderer rule
};
inline const char* to_string(ErrorCode c) {
    switch (c) {
        case ErrorCode::Misuse: return "Misuse";
        case ErrorCode::Unsupported: return "Unsupported";
        case ErrorCode::Driver: return "Driver";
        case ErrorCode::Timeout: return "Timeout";
        case ErrorCode::Failed: return "Failed";
    }
    return "?";
}

// Every RHI failure is thrown as this: a code, and a message that names the object and, where
// there is one, the fix. An Unsupported error also names the feature the device lacks.
struct Error : std::runtime_error {
    explicit Error(const std::string& message) : std::runtime_error(message) {}
    Error(ErrorCode code, const std::string& message, std::string feature = {})
        : std::runtime_error(message), code_(code), feature_(std::move(feature)) {}
    // The device lacks `feature` (e.g. "depth clamp", "8x MSAA colour targets").
    static Error unsupported(std::string feature, const std::string& message) {
        return Error(ErrorCode::Unsupported, message, std::move(feature));
    }
    ErrorCode code() const { return code_; }
    const std::string& feature() const { return feature_; }

private:
    ErrorCode code_ = ErrorCode::Failed;
    std::string feature_;
};

// One value per line of backends.def, the one registration of a backend (Null: no GPU; it
// validates and records every call and draws nothing, for CI of the contract and a porter's
// first build).
enum class Backend : uint8_t {
#define HM_BACKEND(Enum, name, ns, build, programs) Enum,
#include "hm/rhi/backends.def"
#undef HM_BACKEND
};
const char* to_string(Backend b);  // backends.def's name: "vulkan", "gl", "null", "webgpu"

// How the GL backend obtains its context. Chosen at run time so one binary serves a CPU box
// (OSMesa/EGL on llvmpipe), the GPU machine (EGL device platform) and a desktop (GLFW window).
enum class GlContext : uint8_t { Osmesa, Egl, External };
const char* to_string(GlContext c);

enum class Format : uint8_t {
    Undefined,
    RGBA8,  // unorm
    RGBA8_SRGB,
    BGRA8,       // unorm; swapchains only
    BGRA8_SRGB,  // swapchains only
    RGBA16F,
    RGBA32F,
    R11G11B10F,
    RGB10A2,  // unorm
    R8,       // unorm
    RG8,      // unorm
    RG16F,
    R16F,
    R32F,
    RG32F,
    R32UI,
    BC5,  // two-channel block-compressed (normal maps); optional, see DeviceInfo
    D32F,
};
const char* to_string(Format f);
bool is_depth(Format f);
bool is_compressed(Format f);
bool is_srgb(Format f);
// Bytes of one texel (or of one 4x4 block for compressed formats).
uint32_t texel_size(Format f);
// Bytes of one tightly packed w x h level (block-rounded for compressed formats).
uint64_t image_bytes(Format f, uint32_t width, uint32_t height);
// IEEE half -> float, for reading back RGBA16F / RG16F targets.
float half_to_float(uint16_t h);

enum class TextureType : uint8_t { Tex2D, Tex2DArray, Cube };
const char* to_string(TextureType t);

// Bit flags; combine with |.
enum TextureUsage : uint32_t {
    kTextureSampled = 1u << 0,
    kTextureRenderTarget = 1u << 1,  // colour or depth attachment, by format
    kTextureStorage = 1u << 2,       // image load/store in compute
};

struct TextureDesc {
    TextureType type = TextureType::Tex2D;
    Format format = Format::RGBA8;
    uint32_t width = 1;
    uint32_t height = 1;
    uint32_t layers = 1;  // array layers; must be 6 for Cube
    uint32_t mips = 1;
    uint32_t usage = kTextureSampled;
    // Samples per texel: 1, 2, 4 or 8 (DeviceInfo::color_sample_counts / depth_sample_counts say
    // which this device has). A multisampled texture is a render target only: Tex2D, one mip,
    // one layer, usage exactly kTextureRenderTarget, a non-integer format. Shaders never read it
    // (the RHI has no per-sample path); a pass resolves it into a single-sample texture
    // (ColorAttachment::resolve, DepthAttachment::resolve), which is then sampled or read.
    uint32_t samples = 1;
    std::string name;
};

enum BufferUsage : uint32_t {
    kBufferVertex = 1u << 0,
    kBufferIndex = 1u << 1,
    kBufferUniform = 1u << 2,
    kBufferStorage = 1u << 3,
    // The arguments of draw_indirect / draw_indexed_indirect / dispatch_indirect and the count
    // of draw_indexed_indirect_count (CommandList).
    kBufferIndirect = 1u << 4,
};

// The records an indirect buffer holds, laid out as Vulkan's VkDraw*IndirectCommand,
// GL's Draw*IndirectCommand and WebGPU's indirect buffers (tightly packed 32-bit words).
struct DrawIndirectArgs {
    uint32_t vertex_count = 0;
    uint32_t instance_count = 0;
    uint32_t first_vertex = 0;
    uint32_t first_instance = 0;  // non-zero only where DeviceInfo::indirect_first_instance
};
struct DrawIndexedIndirectArgs {
    uint32_t index_count = 0;
    uint32_t instance_count = 0;
    uint32_t first_index = 0;
    int32_t vertex_offset = 0;
    uint32_t first_instance = 0;  // non-zero only where DeviceInfo::indirect_first_instance
};
struct DispatchIndirectArgs {
    uint32_t x = 0, y = 0, z = 0;
};
static_assert(sizeof(DrawIndirectArgs) == 16 && sizeof(DrawIndexedIndirectArgs) == 20 && sizeof(DispatchIndirectArgs) == 12);
// Offsets into an indirect buffer (arguments and count) are multiples of this.
inline constexpr uint64_t kIndirectOffsetAlignment = 4;

// Where a buffer lives. GpuOnly is written through Device::write_buffer (staged); Upload is
// host-visible and written in place (per-frame uniforms); Readback is host-visible for results.
enum class Memory : uint8_t { GpuOnly, Upload, Readback };

struct BufferDesc {
    uint64_t size = 0;
    uint32_t usage = kBufferStorage;
    Memory memory = Memory::GpuOnly;
    std::string name;
};

enum class Filter : uint8_t { Nearest, Linear };
enum class Wrap : uint8_t { Repeat, MirroredRepeat, ClampToEdge, ClampToBorder };
enum class CompareOp : uint8_t { Never, Less, Equal, LessOrEqual, Greater, NotEqual, GreaterOrEqual, Always };
const char* to_string(CompareOp op);

struct SamplerDesc {
    Filter min_filter = Filter::Linear;
    Filter mag_filter = Filter::Linear;
    Filter mip_filter = Filter::Linear;
    Wrap wrap_u = Wrap::Repeat;
    Wrap wrap_v = Wrap::Repeat;
    Wrap wrap_w = Wrap::Repeat;
    float min_lod = 0.0f;
    float max_lod = 1000.0f;
    float max_anisotropy = 1.0f;  // 1 = off
    // Set for shadow-map samplers (sampler2DShadow / sampler2DArrayShadow in GLSL).
    std::optional<CompareOp> compare;
    // ClampToBorder colour: opaque white when true, transparent black otherwise. White suits
    // shadow maps (outside the map = lit).
    bool border_white = false;
    std::string name;
};

enum ShaderStage : uint32_t {
    kStageVertex = 1u << 0,
    kStageFragment = 1u << 1,
    kStageCompute = 1u << 2,
    kStageAllGraphics = kStageVertex | kStageFragment,
    kStageAll = kStageVertex | kStageFragment | kStageCompute,
};
const char* to_string(ShaderStage s);

struct ShaderDesc {
    ShaderStage stage = kStageVertex;
    std::vector<uint32_t> spirv;  // entry point "main"
    std::string name;             // source file name, used in every message about this shader
};

// ---- Binding model -----------------------------------------------------------------------
// Shaders use GLSL `layout(set = S, binding = B)`. A pipeline layout is a list of bind group
// layouts (set 0, 1, 2, ...) plus one push-constant block. Vulkan maps a group to a descriptor
// set; GL flattens (set, binding) into its per-kind namespaces (UBO points, texture units,
// image units, SSBO points) in set order, from this same description. See docs/binding-model.md.
enum class BindingType : uint8_t {
    UniformBuffer,
    StorageBuffer,   // read-write or readonly in GLSL
    SampledTexture,  // combined image sampler: sampler2D, sampler2DArray, samplerCube, *Shadow
    StorageTexture,  // image2D etc. in compute
};
const char* to_string(BindingType t);

struct BindingLayoutEntry {
    uint32_t binding = 0;
    BindingType type = BindingType::UniformBuffer;
    uint32_t stages = kStageAll;
    // For SampledTexture / StorageTexture: what the shader declares (2D, 2D array, cube).
    TextureType texture_type = TextureType::Tex2D;
    // For StorageTexture: the image format the shader declares.
    Format storage_format = Format::RGBA16F;
    // For SampledTexture only: 0 = one texture; n > 0 = a runtime-sized array of at most n
    // (GLSL `uniform sampler2D t[]`, indexed with nonuniformEXT), partially bound: an element no
    // entry writes must never be read. Needs DeviceInfo::bindless and n <= max_bindless_textures.
    uint32_t array_count = 0;
};

struct BindGroupLayoutDesc {
    std::vector<BindingLayoutEntry> entries;
    std::string name;
};

class Buffer;
class Texture;
class Sampler;
class Shader;
class BindGroupLayout;

struct BindGroupEntry {
    uint32_t binding = 0;
    const Buffer* buffer = nullptr;  // UniformBuffer / StorageBuffer
    uint64_t offset = 0;
    uint64_t size = 0;                 // 0 = to the end of the buffer
    const Texture* texture = nullptr;  // SampledTexture / StorageTexture
    const Sampler* sampler = nullptr;  // SampledTexture
    uint32_t mip = 0;                  // StorageTexture: the level bound as an image
    uint32_t array_element = 0;        // an array binding (array_count > 0): the element written
};

// Immutable once created, like every RHI object: to change what is bound, create another group.
struct BindGroupDesc {
    const BindGroupLayout* layout = nullptr;
    std::vector<BindGroupEntry> entries;
    std::string name;
};

// The largest push-constant block every backend supports (lavapipe: 128 bytes).
inline constexpr uint32_t kMaxPushConstantBytes = 128;
// Sets a pipeline layout may have.
inline constexpr uint32_t kMaxBindGroups = 4;
// Colour attachments of one pass, and vertex buffer slots (GL 4.5 and Vulkan minimums).
inline constexpr uint32_t kMaxColorAttachments = 8;
inline constexpr uint32_t kMaxVertexBuffers = 16;
// Bind-group buffer offsets (uniform and storage) are multiples of this: the largest
// minUniformBufferOffsetAlignment / GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT of any supported device.
inline constexpr uint64_t kBufferOffsetAlignment = 256;
// GPU timers one command list may hold.
inline constexpr uint32_t kMaxTimersPerList = 64;
// Texture readbacks (CommandList::read_texture) one command list may hold.
inline constexpr uint32_t kMaxReadbacksPerList = 16;

struct PipelineLayoutDesc {
    std::vector<const BindGroupLayout*> groups;  // index = set number
    uint32_t push_constant_size = 0;             // bytes, <= kMaxPushConstantBytes
};

// ---- Graphics pipeline state ----------------------------------------------------------------
enum class VertexFormat : uint8_t { Float, Float2, Float3, Float4, UByte4Norm, UShort2Norm, Uint };
uint32_t vertex_format_size(VertexFormat f);

struct VertexAttribute {
    uint32_t location = 0;
    uint32_t buffer = 0;  // which vertex buffer slot
    VertexFormat format = VertexFormat::Float3;
    uint32_t offset = 0;
};

struct VertexBufferLayout {
    uint32_t stride = 0;
    bool per_instance = false;
};

// What the vertices of a draw make (LineStrip last so the values of the others stay as they
// were). Lines are one pixel wide on every backend. A PointList pipeline's vertex shader must
// write gl_PointSize (create_graphics_pipeline refuses one that does not: Vulkan leaves the size
// undefined); the renderer's points are one pixel. Loops and fans are for the caller to convert.
enum class Topology : uint8_t { TriangleList, TriangleStrip, LineList, PointList, LineStrip };
const char* to_string(Topology t);
enum class CullMode : uint8_t { None, Front, Back };
// Winding as seen in framebuffer space with the RHI's clip convention (Y flip in the
// projection, docs/binding-model.md): identical meaning on every backend.
enum class FrontFace : uint8_t { CounterClockwise, Clockwise };

struct DepthState {
    bool test = false;
    bool write = false;
    CompareOp compare = CompareOp::Greater;  // reverse-Z by default
    float bias_constant = 0.0f;
    float bias_slope = 0.0f;
    bool clamp = false;  // depth clamp (shadow casters behind the near plane)
};

enum class BlendFactor : uint8_t {
    Zero,
    One,
    SrcColor,
    OneMinusSrcColor,
    SrcAlpha,
    OneMinusSrcAlpha,
    DstColor,
    OneMinusDstColor,
    DstAlpha,
    OneMinusDstAlpha
};
enum class BlendOp : uint8_t { Add, Subtract, ReverseSubtract, Min, Max };

struct BlendState {
    bool enable = false;
    BlendFactor src_color = BlendFactor::One;
    BlendFactor dst_color = BlendFactor::Zero;
    BlendOp color_op = BlendOp::Add;
    BlendFactor src_alpha = BlendFactor::One;
    BlendFactor dst_alpha = BlendFactor::Zero;
    BlendOp alpha_op = BlendOp::Add;
    uint8_t write_mask = 0xF;  // RGBA bits
};

struct GraphicsPipelineDesc {
    const Shader* vertex = nullptr;
    const Shader* fragment = nullptr;  // null: depth-only pipeline
    std::vector<VertexBufferLayout> vertex_buffers;
    std::vector<VertexAttribute> attributes;
    PipelineLayoutDesc layout;
    Topology topology = Topology::TriangleList;
    CullMode cull = CullMode::None;
    FrontFace front_face = FrontFace::CounterClockwise;
    DepthState depth;
    std::vector<Format> color_formats;
    std::vector<BlendState> blend;  // one per colour target, or empty for all disabled
    Format depth_format = Format::Undefined;
    // Rasterization samples: equal to the sample count of the pass's attachments.
    uint32_t samples = 1;
    std::string name;
};

struct ComputePipelineDesc {
    const Shader* compute = nullptr;
    PipelineLayoutDesc layout;
    std::string name;
};

// ---- Passes -----------------------------------------------------------------------------------
enum class LoadOp : uint8_t { Load, Clear, DontCare };
enum class StoreOp : uint8_t { Store, DontCare };

struct ColorAttachment {
    const Texture* texture = nullptr;
    uint32_t mip = 0;
    uint32_t layer = 0;  // array layer or cube face
    LoadOp load = LoadOp::Clear;
    StoreOp store = StoreOp::Store;
    std::array<float, 4> clear{0, 0, 0, 0};
    // A multisampled attachment may name a single-sample texture of the same format and size
    // (its mip 0, layer 0) that receives, at the end of the pass, the average of each pixel's
    // samples (Vulkan VK_RESOLVE_MODE_AVERAGE_BIT, GL glBlitFramebuffer).
    const Texture* resolve = nullptr;
};

struct DepthAttachment {
    const Texture* texture = nullptr;
    uint32_t layer = 0;
    LoadOp load = LoadOp::Clear;
    StoreOp store = StoreOp::Store;
    float clear = 0.0f;  // reverse-Z: 0 is the far plane
    // As ColorAttachment::resolve, for depth, where DeviceInfo::depth_resolve is true. The rule
    // is sample 0: each pixel gets the depth of its sample 0, never a blend of two surfaces
    // (Vulkan VK_RESOLVE_MODE_SAMPLE_ZERO_BIT; GL glBlitFramebuffer, whose depth resolve the GL
    // spec leaves to the implementation: the conformance suite checks the rule on each device).
    const Texture* resolve = nullptr;
};

// A pass declares everything it touches; the backend derives layouts and barriers from it.
// Textures sampled in the pass go in `sampled`; buffers written by an earlier pass need no
// declaration (the backend orders all memory between passes).
struct RenderPassDesc {
    std::vector<ColorAttachment> colors;
    std::optional<DepthAttachment> depth;
    std::vector<const Texture*> sampled;
    std::string name;
};

struct ComputePassDesc {
    std::vector<const Texture*> sampled;
    std::vector<const Texture*> storage;  // written (or read) as images
    std::string name;
};

enum class IndexType : uint8_t { U16, U32 };

// ---- Timers -----------------------------------------------------------------------------------
// How a timer was measured. llvmpipe GL timer queries under-report, so the GL backend on a
// software driver times with the wall clock around glFinish and says so.
// NotMeasured: the null backend, which runs nothing (ms is 0). PassBoundary: GPU timestamps
// written only where a pass begins or ends (WebGPU core): a timer point inside a pass counts at
// that pass's end.
enum class TimerSource : uint8_t { GpuTimestamp, WallClockFinish, NotMeasured, PassBoundary };
const char* to_string(TimerSource s);

struct TimerResult {
    std::string name;
    double ms = 0.0;
    TimerSource source = TimerSource::GpuTimestamp;
};

// ---- Device --------------------------------------------------------------------------------
enum class MessageSeverity : uint8_t { Info, Warning, Error };
// What a message is about, as the backend's debug channel classifies it (VK_EXT_debug_utils
// message types, KHR_debug GL_DEBUG_TYPE_*): misuse (the RHI's own warnings, the Khronos layer,
// GL errors and undefined behaviour), a performance note (a driver saying, say, that it moved a
// buffer to host memory), or anything else (driver and loader notes). Tests fail on errors and
// warnings of Validation and Other, and report Performance notes without failing.
enum class MessageType : uint8_t { Validation, Performance, Other };
const char* to_string(MessageType t);

struct Message {
    MessageSeverity severity = MessageSeverity::Error;
    std::string text;
    MessageType type = MessageType::Validation;
};

// What a desktop window gives a backend, filled by the app for the backend it starts (GLFW lives
// there, never in rhi/): the native handles every backend may read, and the window library's
// calls for the two APIs whose surfaces GLFW makes itself. A new backend that makes its surface
// from the native window adds nothing here.
struct VulkanWindow {
    // Instance extensions the window needs, and a function that makes a VkSurfaceKHR (returned
    // as uint64_t) for a VkInstance (passed as void*).
    std::vector<std::string> instance_extensions;
    std::function<uint64_t(void* vk_instance)> create_surface;
};
struct GlWindow {
    // GlContext::External: the window's context is current on this thread.
    std::function<void*(const char* name)> get_proc_address;
    std::function<void()> swap_buffers;
};
// The native window itself, for an API that makes its surface from one (WebGPU:
// WGPUSurfaceSourceXlibWindow): an X11 Display* and Window. It belongs to the window system, not
// to a backend: a new backend that presents on X11 reads it as it is; other window systems
// (Wayland, Win32, Metal layers) add their handles here.
struct NativeWindow {
    void* x11_display = nullptr;
    uint64_t x11_window = 0;
};
struct WindowSystem {
    std::function<void(uint32_t& w, uint32_t& h)> framebuffer_size;  // every backend
    std::optional<VulkanWindow> vulkan;                              // GLFW's Vulkan surface calls
    std::optional<GlWindow> gl;                                      // GLFW's context calls
    std::optional<NativeWindow> native;                              // the raw handles (rhi_webgpu)
};

struct DeviceDesc {
    Backend backend = Backend::Vulkan;
    GlContext gl_context = GlContext::Osmesa;
    // Vulkan: Khronos validation layer (incl. synchronization validation when available).
    // GL: KHR_debug output, plus glGetError after every call.
    bool validation = false;
    // Vulkan, with validation: also the layer's synchronization validation (on by default). It
    // keeps an access history that grows with every submission (Khronos layer 1.3.239: about
    // 30-45 KiB of heap per frame, docs/reliability.md), so long runs that measure memory turn it
    // off and keep the rest of the layer. Ignored on GL.
    bool sync_validation = true;
    // Pick a device whose name contains this (empty: first discrete GPU, else first).
    std::string adapter;
    // Set for a windowed device (viewer); null-equivalent for headless.
    std::optional<WindowSystem> window;
    // Largest anisotropy any sampler of this device gets (the device's own limit may be lower;
    // DeviceInfo::max_anisotropy is the result). Parity runs cap it to what the other device has.
    float max_anisotropy = 16.0f;
    // The on-disk pipeline cache (docs/pipeline-cache.md): the directory whose cache file the
    // backend reads at creation and replaces at destruction (VkPipelineCache data; GL program
    // binaries where the driver offers a format). Empty: off, the default, so that a library
    // user or a test never writes into a user's cache unasked; hm_render and the viewer pass
    // rhi::default_pipeline_cache_dir() unless --no-pipeline-cache.
    std::string pipeline_cache_dir;
};

// What became of DeviceDesc::pipeline_cache_dir.
struct PipelineCacheStatus {
    std::string path;     // the device's cache file; empty when the cache is off
    bool loaded = false;  // a valid file was found and handed to the driver (warm)
    uint64_t loaded_bytes = 0;
    std::string note;  // why the cache is off or was not loaded ("" when loaded or cold)
};

struct DeviceInfo {
    Backend backend = Backend::Vulkan;
    std::string api_version;   // e.g. "Vulkan 1.3.230" or "OpenGL 4.5 (Core Profile) Mesa 22.3.6"
    std::string device_name;   // e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
    std::string driver;        // driver name and version
    std::string context;       // GL: "osmesa" / "egl" / "external"; Vulkan: "headless"/"window"
    bool software = false;     // CPU rasterizer (lavapipe / llvmpipe)
    bool presentable = false;  // made with DeviceDesc::window: create_swapchain works
    bool depth_clamp = false;  // DepthState::clamp supported
    bool bc_compression = false;
    // Texture-array bindings (BindingLayoutEntry::array_count) work: Vulkan descriptor indexing
    // (runtime arrays, partially bound, non-uniform sampled-image indexing), GL with
    // GL_ARB_bindless_texture (resident handles in a storage buffer). The renderer's bindless
    // material path needs it (docs/binding-model.md); the group path runs everywhere.
    bool bindless = false;
    uint32_t max_bindless_textures = 0;  // the largest array_count (0 without bindless)
    // What gives the texture arrays, or what the device lacks for them, as words that follow
    // "the device has" (--explain-passes): "descriptor indexing", "no GL_ARB_bindless_texture".
    // Empty where the backend has no texture arrays at all (WebGPU).
    std::string bindless_note;
    uint32_t max_texture_units = 0;  // per stage
    uint32_t max_texture_size = 0;
    // Bits of sub-pixel precision the rasterizer snaps vertex positions to (Vulkan
    // subPixelPrecisionBits, GL_SUBPIXEL_BITS): a vertex moves by at most half of 2^-bits of a
    // pixel. 4, the least Vulkan and GL allow, where the API does not say (null, WebGPU). The
    // renderer's sample-coverage culling widens its test by it (culling.h).
    uint32_t subpixel_bits = 4;
    // Largest anisotropy samplers get (1 = none): the device limit, unless a known driver
    // defect turns it off (apply_known_driver_defects).
    float max_anisotropy = 1.0f;
    // Sample counts a render target may have, as a mask whose bit values are the counts
    // (1 | 2 | 4 | 8 = 15): colour formats and depth formats. 1 is always present.
    uint32_t color_sample_counts = 1;
    uint32_t depth_sample_counts = 1;
    // DepthAttachment::resolve works (Vulkan 1.2 depth-stencil resolve with SAMPLE_ZERO; GL blit).
    bool depth_resolve = false;
    // CommandList::draw_indexed_indirect_count works (Vulkan 1.2 drawIndirectCount, GL
    // ARB_indirect_parameters); elsewhere it throws Unsupported ("indirect draw count").
    bool draw_indirect_count = false;
    // An indirect draw's first_instance may be non-zero (Vulkan drawIndirectFirstInstance, GL
    // ARB_shader_draw_parameters, WebGPU "indirect-first-instance"). Where false the GPU
    // ignores it (reads 0) or skips the draw: write 0 there.
    bool indirect_first_instance = false;
    // Driver defects this device is known to have and what the RHI does about each, with the
    // evidence (shown by hm_render / the viewer).
    std::vector<std::string> driver_notes;
    PipelineCacheStatus pipeline_cache;
};

// The counts of a sample-count mask, for messages: "1, 2, 4, 8".
std::string sample_counts_string(uint32_t mask);
// The one check of a sample count (the validation layer's, and any caller's that wants to ask
// before it makes targets): throws a Misuse rhi::Error unless `samples` is 1, 2, 4 or 8, and an
// Unsupported one (feature "<n>x MSAA <kind> targets") unless the device has it for colour
// and/or depth targets. `who` starts the message.
void check_sample_count(const DeviceInfo& info, uint32_t samples, bool color, bool depth, const std::string& who);
// The sample counts the RHI knows: 1, 2, 4 and 8.
inline constexpr uint32_t kKnownSampleCounts = 1u | 2u | 4u | 8u;

// Called once by every backend after it fills DeviceInfo: applies the caps the DeviceDesc asks
// for and turns off features that a driver is known to get wrong, measured against a truth
// (docs/testing.md), saying so in driver_notes.
void apply_known_driver_defects(DeviceInfo& info, const DeviceDesc& desc);

}  // namespace hm::rhi

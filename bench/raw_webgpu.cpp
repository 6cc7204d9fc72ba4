// The grid drawn by a minimal direct WebGPU loop (no RHI): the baseline for the RHI's own cost
// on WebGPU, beside raw_vulkan.cpp and raw_gl.cpp. Only Dawn's instance, adapter and device come
// from the WebGPU backend, through its public seam hm/rhi_webgpu/raw.h (as raw_gl.cpp takes its
// context from the GL backend's); every wgpu call below is made here, directly, through entry
// points this file resolves itself, with WGSL shaders. Same geometry, attachments and draws as
// run_rhi_grid; the per-draw push constant becomes a dynamic offset into one uniform buffer
// written once per frame (WebGPU's natural equivalent).
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>

#include "grid.h"
#include "hm/rhi_webgpu/raw.h"  // the WebGPU backend's device, its public seam
#include "hm/rhi_webgpu/webgpu_device.h"

namespace hm::bench {
namespace {

// The wgpu functions this loop calls, resolved from the backend's library.
// clang-format off
#define HM_RAW_WGPU_FUNCTIONS(X)                                                                                    \
    X(DeviceCreateBuffer) X(DeviceCreateTexture) X(DeviceCreateShaderModule) X(DeviceCreateBindGroupLayout)          \
    X(DeviceCreateBindGroup) X(DeviceCreatePipelineLayout) X(DeviceCreateRenderPipeline) X(DeviceCreateQuerySet)     \
    X(DeviceCreateCommandEncoder) X(QueueWriteBuffer) X(QueueSubmit) X(TextureCreateView)                            \
    X(CommandEncoderBeginRenderPass) X(CommandEncoderResolveQuerySet) X(CommandEncoderCopyBufferToBuffer)            \
    X(CommandEncoderFinish) X(CommandEncoderRelease) X(CommandBufferRelease) X(RenderPassEncoderSetPipeline)         \
    X(RenderPassEncoderSetVertexBuffer) X(RenderPassEncoderSetIndexBuffer) X(RenderPassEncoderSetBindGroup)          \
    X(RenderPassEncoderDrawIndexed) X(RenderPassEncoderEnd) X(RenderPassEncoderRelease) X(BufferMapAsync)            \
    X(BufferGetConstMappedRange) X(BufferUnmap) X(BufferRelease) X(QuerySetRelease) X(TextureViewRelease)            \
    X(TextureRelease) X(RenderPipelineRelease) X(PipelineLayoutRelease) X(BindGroupRelease) X(BindGroupLayoutRelease) \
    X(ShaderModuleRelease)
// clang-format on

struct RawApi {
#define HM_RAW_WGPU_MEMBER(name) WGPUProc##name name = nullptr;
    HM_RAW_WGPU_FUNCTIONS(HM_RAW_WGPU_MEMBER)
#undef HM_RAW_WGPU_MEMBER
};

RawApi load_raw_api() {
    RawApi a;
#define HM_RAW_WGPU_RESOLVE(name)                                                      \
    a.name = reinterpret_cast<WGPUProc##name>(webgpu::get_proc_address("wgpu" #name)); \
    if (!a.name) throw std::runtime_error("raw WebGPU: the library lacks wgpu" #name);
    HM_RAW_WGPU_FUNCTIONS(HM_RAW_WGPU_RESOLVE)
#undef HM_RAW_WGPU_RESOLVE
    return a;
}

// `make` inside a validation error scope: throws rhi::Error "WebGPU: <what>: <Dawn's message>".
template <class F>
auto checked(rhi::Device& device, const std::string& what, F&& make) {
    webgpu::push_error_scope(device);
    auto result = make();
    webgpu::pop_error_scope(device, what);
    return result;
}

const char* const kGridWgsl = R"(
struct Draw { view_proj: mat4x4f, draw: vec4u };
@group(0) @binding(0) var<storage, read> offsets: array<vec4f>;
@group(0) @binding(1) var<uniform> pc: Draw;
struct Out { @builtin(position) pos: vec4f, @location(0) color: vec3f };
@vertex fn vs(@location(0) a_pos: vec3f, @builtin(instance_index) inst: u32) -> Out {
    let o = offsets[pc.draw.x + inst];
    let p = vec3f(a_pos.xy * o.w + o.xy, o.z + a_pos.z * o.w * 0.25);
    var out: Out;
    out.pos = pc.view_proj * vec4f(p, 1.0);
    out.pos.y = -out.pos.y;  // the RHI's clip space is Vulkan's (y down)
    out.color = fract(o.xyz * 7.31 + a_pos * 0.5) * 0.8 + 0.2;
    return out;
}
@fragment fn fs(@location(0) color: vec3f) -> @location(0) vec4f { return vec4f(color, 1.0); }
)";

constexpr uint32_t kSlot = 256;  // minUniformBufferOffsetAlignment

}  // namespace

GridResult run_raw_webgpu(const GridCase& c) {
    using clock = std::chrono::steady_clock;
    const GridGeometry g = make_grid(c.instances, c.triangles);
    rhi::DeviceDesc dd = c.device;
    dd.backend = rhi::Backend::WebGPU;
    auto owner = webgpu::create_device(dd);
    rhi::Device& d = *owner;
    const webgpu::RawDevice raw = webgpu::raw_device(d);
    const RawApi a = load_raw_api();
    WGPUDevice dev = raw.device;
    WGPUQueue queue = raw.queue;
    GridResult r;
    r.device = d.info().device_name;

    auto buffer = [&](const void* data, uint64_t size, WGPUBufferUsage usage) {
        WGPUBufferDescriptor bd = WGPU_BUFFER_DESCRIPTOR_INIT;
        bd.size = (size + 3) & ~uint64_t(3);
        bd.usage = usage | WGPUBufferUsage_CopyDst;
        WGPUBuffer b = a.DeviceCreateBuffer(dev, &bd);
        if (data) a.QueueWriteBuffer(queue, b, 0, data, size);
        return b;
    };
    WGPUBuffer vb = buffer(g.positions.data(), g.positions.size() * 4, WGPUBufferUsage_Vertex);
    WGPUBuffer ib = buffer(g.indices.data(), g.indices.size() * 4, WGPUBufferUsage_Index);
    WGPUBuffer sb = buffer(g.instance_data.data(), g.instance_data.size() * 4, WGPUBufferUsage_Storage);
    const uint32_t slots = c.per_draw ? c.instances : 1;
    WGPUBuffer ub = buffer(nullptr, uint64_t(slots) * kSlot, WGPUBufferUsage_Uniform);

    auto texture = [&](WGPUTextureFormat f) {
        WGPUTextureDescriptor td = WGPU_TEXTURE_DESCRIPTOR_INIT;
        td.size = {c.width, c.height, 1};
        td.format = f;
        td.usage = WGPUTextureUsage_RenderAttachment;
        return a.DeviceCreateTexture(dev, &td);
    };
    WGPUTexture color = texture(webgpu::texture_format(rhi::Format::RGBA8)), depth = texture(webgpu::texture_format(rhi::Format::D32F));
    WGPUTextureView color_view = a.TextureCreateView(color, nullptr), depth_view = a.TextureCreateView(depth, nullptr);

    WGPUShaderSourceWGSL wgsl = WGPU_SHADER_SOURCE_WGSL_INIT;
    wgsl.code = {kGridWgsl, WGPU_STRLEN};
    WGPUShaderModuleDescriptor md = WGPU_SHADER_MODULE_DESCRIPTOR_INIT;
    md.nextInChain = &wgsl.chain;
    WGPUShaderModule module = checked(d, "raw WebGPU: grid shader", [&] { return a.DeviceCreateShaderModule(dev, &md); });

    WGPUBindGroupLayoutEntry le[2] = {WGPU_BIND_GROUP_LAYOUT_ENTRY_INIT, WGPU_BIND_GROUP_LAYOUT_ENTRY_INIT};
    le[0].binding = 0;
    le[0].visibility = WGPUShaderStage_Vertex;
    le[0].buffer.type = WGPUBufferBindingType_ReadOnlyStorage;
    le[1].binding = 1;
    le[1].visibility = WGPUShaderStage_Vertex;
    le[1].buffer.type = WGPUBufferBindingType_Uniform;
    le[1].buffer.hasDynamicOffset = true;
    WGPUBindGroupLayoutDescriptor ld = WGPU_BIND_GROUP_LAYOUT_DESCRIPTOR_INIT;
    ld.entryCount = 2;
    ld.entries = le;
    WGPUBindGroupLayout bgl = a.DeviceCreateBindGroupLayout(dev, &ld);
    WGPUBindGroupEntry ge[2] = {WGPU_BIND_GROUP_ENTRY_INIT, WGPU_BIND_GROUP_ENTRY_INIT};
    ge[0].binding = 0;
    ge[0].buffer = sb;
    ge[0].size = g.instance_data.size() * 4;
    ge[1].binding = 1;
    ge[1].buffer = ub;
    ge[1].size = 80;
    WGPUBindGroupDescriptor gd = WGPU_BIND_GROUP_DESCRIPTOR_INIT;
    gd.layout = bgl;
    gd.entryCount = 2;
    gd.entries = ge;
    WGPUBindGroup group = a.DeviceCreateBindGroup(dev, &gd);
    WGPUPipelineLayoutDescriptor pld = WGPU_PIPELINE_LAYOUT_DESCRIPTOR_INIT;
    pld.bindGroupLayoutCount = 1;
    pld.bindGroupLayouts = &bgl;
    WGPUPipelineLayout layout = a.DeviceCreatePipelineLayout(dev, &pld);

    WGPUVertexAttribute attr = WGPU_VERTEX_ATTRIBUTE_INIT;
    attr.format = WGPUVertexFormat_Float32x3;
    WGPUVertexBufferLayout vbl = WGPU_VERTEX_BUFFER_LAYOUT_INIT;
    vbl.arrayStride = 12;
    vbl.attributeCount = 1;
    vbl.attributes = &attr;
    WGPUColorTargetState target = WGPU_COLOR_TARGET_STATE_INIT;
    target.format = webgpu::texture_format(rhi::Format::RGBA8);
    WGPUFragmentState fs = WGPU_FRAGMENT_STATE_INIT;
    fs.module = module;
    fs.entryPoint = {"fs", 2};
    fs.targetCount = 1;
    fs.targets = &target;
    WGPUDepthStencilState ds = WGPU_DEPTH_STENCIL_STATE_INIT;
    ds.format = webgpu::texture_format(rhi::Format::D32F);
    ds.depthWriteEnabled = WGPUOptionalBool_True;
    ds.depthCompare = WGPUCompareFunction_Greater;
    WGPURenderPipelineDescriptor rd = WGPU_RENDER_PIPELINE_DESCRIPTOR_INIT;
    rd.layout = layout;
    rd.vertex.module = module;
    rd.vertex.entryPoint = {"vs", 2};
    rd.vertex.bufferCount = 1;
    rd.vertex.buffers = &vbl;
    rd.depthStencil = &ds;
    rd.fragment = &fs;
    WGPURenderPipeline pipeline = checked(d, "raw WebGPU: grid pipeline", [&] { return a.DeviceCreateRenderPipeline(dev, &rd); });

    WGPUQuerySet queries = nullptr;
    WGPUBuffer resolve = nullptr, readback = nullptr;
    if (raw.timestamps) {
        WGPUQuerySetDescriptor qd = WGPU_QUERY_SET_DESCRIPTOR_INIT;
        qd.type = WGPUQueryType_Timestamp;
        qd.count = 2;
        queries = a.DeviceCreateQuerySet(dev, &qd);
        resolve = buffer(nullptr, 16, WGPUBufferUsage_QueryResolve | WGPUBufferUsage_CopySrc);
        WGPUBufferDescriptor bd = WGPU_BUFFER_DESCRIPTOR_INIT;
        bd.size = 16;
        bd.usage = WGPUBufferUsage_MapRead | WGPUBufferUsage_CopyDst;
        readback = a.DeviceCreateBuffer(dev, &bd);
    }

    // Every per-draw slot: identity view_proj, draw.x = the instance index.
    std::vector<std::byte> slots_data(size_t(slots) * kSlot);
    const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    for (uint32_t i = 0; i < slots; ++i) {
        std::memcpy(slots_data.data() + size_t(i) * kSlot, identity, sizeof identity);
        std::memcpy(slots_data.data() + size_t(i) * kSlot + 64, &i, 4);
    }
    const uint32_t index_count = uint32_t(g.indices.size());
    r.draws = c.per_draw ? c.instances : 1;
    r.triangles = uint64_t(index_count / 3) * c.instances;
    for (uint32_t f = 0; f < c.warmup + c.frames; ++f) {
        const auto t0 = clock::now();
        a.QueueWriteBuffer(queue, ub, 0, slots_data.data(), slots_data.size());
        WGPUCommandEncoder enc = a.DeviceCreateCommandEncoder(dev, nullptr);
        WGPURenderPassColorAttachment ca = WGPU_RENDER_PASS_COLOR_ATTACHMENT_INIT;
        ca.view = color_view;
        ca.loadOp = WGPULoadOp_Clear;
        ca.storeOp = WGPUStoreOp_Store;
        ca.clearValue = {0.1, 0.1, 0.1, 1.0};
        WGPURenderPassDepthStencilAttachment da = WGPU_RENDER_PASS_DEPTH_STENCIL_ATTACHMENT_INIT;
        da.view = depth_view;
        da.depthLoadOp = WGPULoadOp_Clear;
        da.depthStoreOp = WGPUStoreOp_Store;
        da.depthClearValue = 0.0f;
        WGPUPassTimestampWrites tw = WGPU_PASS_TIMESTAMP_WRITES_INIT;
        tw.querySet = queries;
        tw.beginningOfPassWriteIndex = 0;
        tw.endOfPassWriteIndex = 1;
        WGPURenderPassDescriptor rp = WGPU_RENDER_PASS_DESCRIPTOR_INIT;
        rp.colorAttachmentCount = 1;
        rp.colorAttachments = &ca;
        rp.depthStencilAttachment = &da;
        if (queries) rp.timestampWrites = &tw;
        WGPURenderPassEncoder pass = a.CommandEncoderBeginRenderPass(enc, &rp);
        a.RenderPassEncoderSetPipeline(pass, pipeline);
        a.RenderPassEncoderSetVertexBuffer(pass, 0, vb, 0, g.positions.size() * 4);
        a.RenderPassEncoderSetIndexBuffer(pass, ib, WGPUIndexFormat_Uint32, 0, g.indices.size() * 4);
        if (c.per_draw) {
            for (uint32_t i = 0; i < c.instances; ++i) {
                const uint32_t offset = i * kSlot;
                a.RenderPassEncoderSetBindGroup(pass, 0, group, 1, &offset);
                a.RenderPassEncoderDrawIndexed(pass, index_count, 1, 0, 0, 0);
            }
        } else {
            const uint32_t offset = 0;
            a.RenderPassEncoderSetBindGroup(pass, 0, group, 1, &offset);
            a.RenderPassEncoderDrawIndexed(pass, index_count, c.instances, 0, 0, 0);
        }
        a.RenderPassEncoderEnd(pass);
        a.RenderPassEncoderRelease(pass);
        if (queries) {
            a.CommandEncoderResolveQuerySet(enc, queries, 0, 2, resolve, 0);
            a.CommandEncoderCopyBufferToBuffer(enc, resolve, 0, readback, 0, 16);
        }
        WGPUCommandBuffer cb = a.CommandEncoderFinish(enc, nullptr);
        a.QueueSubmit(queue, 1, &cb);
        a.CommandBufferRelease(cb);
        a.CommandEncoderRelease(enc);
        const auto t1 = clock::now();
        double gpu = 0;
        if (queries) {
            // Mapping waits for the submission: the frame's end.
            struct Done {
                bool done = false;
            } done;
            WGPUBufferMapCallbackInfo mc = WGPU_BUFFER_MAP_CALLBACK_INFO_INIT;
            mc.mode = WGPUCallbackMode_AllowProcessEvents;
            mc.callback = [](WGPUMapAsyncStatus, WGPUStringView, void* u, void*) { static_cast<Done*>(u)->done = true; };
            mc.userdata1 = &done;
            a.BufferMapAsync(readback, WGPUMapMode_Read, 0, 16, mc);
            webgpu::wait_for(d, done.done, "raw WebGPU: timestamp readback");
            uint64_t stamps[2];
            std::memcpy(stamps, a.BufferGetConstMappedRange(readback, 0, 16), 16);
            a.BufferUnmap(readback);
            gpu = stamps[1] >= stamps[0] ? double(stamps[1] - stamps[0]) * 1e-6 : 0.0;
        } else {
            owner->wait_idle();
        }
        const auto t2 = clock::now();
        if (f < c.warmup) continue;
        r.cpu_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        r.frame_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
        r.gpu_ms.push_back(gpu);
    }
    for (const auto& m : owner->take_messages()) std::fprintf(stderr, "raw WebGPU: %s\n", m.text.c_str());
    if (queries) a.QuerySetRelease(queries);
    for (WGPUBuffer b : {vb, ib, sb, ub, resolve, readback})
        if (b) a.BufferRelease(b);
    a.TextureViewRelease(color_view);
    a.TextureViewRelease(depth_view);
    a.TextureRelease(color);
    a.TextureRelease(depth);
    a.RenderPipelineRelease(pipeline);
    a.PipelineLayoutRelease(layout);
    a.BindGroupRelease(group);
    a.BindGroupLayoutRelease(bgl);
    a.ShaderModuleRelease(module);
    return r;
}

}  // namespace hm::bench

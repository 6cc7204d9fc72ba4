// No-op stand-ins for the entry points a submission's replay calls (hm/rhi_gl/gl_device.h): with
// them the backend's record-and-replay cost is timed alone, and a raw loop over the same stubs
// gives the floor that cost is compared with (bench/, issue 34).
#include <array>
#include <cstring>
#include <type_traits>
#include <vector>

#include "gl_device_impl.h"
#include "hm/rhi_gl/gl_device.h"

namespace hm::gl {

namespace {

// What the replay calls per pass, binding, draw and dispatch (gl_commands.cpp, GlPipeline's
// push-constant uniforms). Everything else (creation, fences, queries, flush) stays real.
// clang-format off
#define HM_GL_STUBBED(X)                                                                            \
    X(Enable) X(Disable) X(Enablei) X(Disablei) X(ViewportIndexedf) X(Scissor) X(FrontFace)          \
    X(CullFace) X(DepthFunc) X(DepthMask) X(ColorMaski) X(BlendFuncSeparatei)                       \
    X(BlendEquationSeparatei) X(PolygonOffset) X(MemoryBarrier) X(PushDebugGroup) X(PopDebugGroup)   \
    X(BindBufferRange) X(BindBuffer) X(BindTextureUnit) X(BindImageTexture) X(BindSampler)           \
    X(BindFramebuffer) X(ClearNamedFramebufferfv) X(ClearNamedFramebufferuiv)                        \
    X(InvalidateNamedFramebufferData) X(BlitNamedFramebuffer) X(UseProgram) X(ProgramUniform1i)      \
    X(ProgramUniform1fv) X(ProgramUniform2fv) X(ProgramUniform3fv) X(ProgramUniform4fv)              \
    X(ProgramUniform1iv) X(ProgramUniform2iv) X(ProgramUniform3iv) X(ProgramUniform4iv)              \
    X(ProgramUniform1uiv) X(ProgramUniform2uiv) X(ProgramUniform3uiv) X(ProgramUniform4uiv)          \
    X(ProgramUniformMatrix2fv) X(ProgramUniformMatrix3fv) X(ProgramUniformMatrix4fv)                 \
    X(ProgramUniformMatrix2x3fv) X(ProgramUniformMatrix3x2fv) X(ProgramUniformMatrix2x4fv)           \
    X(ProgramUniformMatrix4x2fv) X(ProgramUniformMatrix3x4fv) X(ProgramUniformMatrix4x3fv)           \
    X(BindVertexArray) X(VertexArrayVertexBuffer) X(VertexArrayElementBuffer)                        \
    X(DrawArraysInstancedBaseInstance) X(DrawElementsInstancedBaseVertexBaseInstance)                \
    X(DispatchCompute) X(MultiDrawArraysIndirect) X(MultiDrawElementsIndirect)                       \
    X(DispatchComputeIndirect) X(MultiDrawElementsIndirectCount)
// clang-format on

enum class Fn : size_t {
#define HM_GL_FN(name) name,
    HM_GL_STUBBED(HM_GL_FN)
#undef HM_GL_FN
        count
};
constexpr const char* kNames[] = {
#define HM_GL_FN(name) "gl" #name,
    HM_GL_STUBBED(HM_GL_FN)
#undef HM_GL_FN
};
std::array<uint64_t, size_t(Fn::count)> g_calls{};
std::vector<uint32_t> g_barrier_bits;  // each stubbed glMemoryBarrier's bits, in order

template <Fn I, class F>
struct Stub;
template <Fn I, class R, class... A>
struct Stub<I, R (*)(A...)> {
    static R call(A...) {
        ++g_calls[size_t(I)];
        if constexpr (!std::is_void_v<R>) return R{};
    }
};

}  // namespace

void set_stubbed_frame_calls(rhi::Device& device, bool on) {
    auto* gl = dynamic_cast<GlDevice*>(&device);
    if (!gl)
        throw rhi::Error(rhi::ErrorCode::Misuse,
                         "gl::set_stubbed_frame_calls: device '" + device.info().device_name + "' is not a GL device");
    if (on == bool(gl->unstubbed_gl_)) return;
    if (!on) {
        gl->gl_ = *gl->unstubbed_gl_;
        gl->unstubbed_gl_.reset();
        return;
    }
    gl->unstubbed_gl_ = std::make_unique<GlApi>(gl->gl_);
    g_calls.fill(0);
    g_barrier_bits.clear();
#define HM_GL_FN(name) gl->gl_.name = &Stub<Fn::name, decltype(GlApi::name)>::call;
    HM_GL_STUBBED(HM_GL_FN)
#undef HM_GL_FN
    gl->gl_.MemoryBarrier = [](GLbitfield bits) {
        ++g_calls[size_t(Fn::MemoryBarrier)];
        g_barrier_bits.push_back(bits);
    };
    // Optional: stays absent where the driver lacks it.
    if (!gl->unstubbed_gl_->MultiDrawElementsIndirectCount) gl->gl_.MultiDrawElementsIndirectCount = nullptr;
}

std::vector<std::pair<std::string, uint64_t>> stubbed_calls() {
    std::vector<std::pair<std::string, uint64_t>> out;
    for (size_t i = 0; i < g_calls.size(); ++i)
        if (g_calls[i]) out.emplace_back(kNames[i], g_calls[i]);
    return out;
}

std::vector<uint32_t> stubbed_barrier_bits() { return g_barrier_bits; }

void* stub_proc_address(const char* name) {
#define HM_GL_FN(fn) \
    if (std::strcmp(name, "gl" #fn) == 0) return reinterpret_cast<void*>(&Stub<Fn::fn, decltype(GlApi::fn)>::call);
    HM_GL_STUBBED(HM_GL_FN)
#undef HM_GL_FN
    return nullptr;
}

}  // namespace hm::gl

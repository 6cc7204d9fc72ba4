// The grid drawn by a minimal direct OpenGL 4.5 loop (no RHI): the baseline for the RHI's own
// cost on GL. Only the context comes from the GL backend's providers (hm/rhi_gl/context.h: EGL device /
// surfaceless or OSMesa); every GL call below is made here, directly. Same geometry, attachments
// and draws as run_rhi_grid; push constants become glUniform4ui (GL's natural equivalent). With
// GridCase::rhi_calls the loop makes the GL backend's own per-draw calls instead, so the RHI's
// record-and-replay cost separates from the driver's cost of those entry points.
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <GL/glcorearb.h>

#include "grid.h"
#include "hm/rhi_gl/context.h"  // the GL backend's context providers, its public seam

namespace hm::bench {
namespace {

// An X-macro list, kept by hand: clang-format would re-indent each line after the first.
// clang-format off
#define HM_RAW_GL(X)                                                                                 \
    X(GetString, GETSTRING) X(Enable, ENABLE) X(Disable, DISABLE) X(DepthFunc, DEPTHFUNC)             \
    X(DepthMask, DEPTHMASK) X(ClipControl, CLIPCONTROL) X(Viewport, VIEWPORT) X(Finish, FINISH)     \
    X(Flush, FLUSH) X(CreateShader, CREATESHADER) X(ShaderSource, SHADERSOURCE)                      \
    X(CompileShader, COMPILESHADER) X(GetShaderiv, GETSHADERIV) X(GetShaderInfoLog, GETSHADERINFOLOG) \
    X(CreateProgram, CREATEPROGRAM) X(AttachShader, ATTACHSHADER) X(LinkProgram, LINKPROGRAM)        \
    X(GetProgramiv, GETPROGRAMIV) X(GetProgramInfoLog, GETPROGRAMINFOLOG) X(UseProgram, USEPROGRAM)  \
    X(DeleteProgram, DELETEPROGRAM) X(DeleteShader, DELETESHADER)                                    \
    X(GetUniformLocation, GETUNIFORMLOCATION) X(UniformMatrix4fv, UNIFORMMATRIX4FV)                  \
    X(Uniform4ui, UNIFORM4UI) X(CreateBuffers, CREATEBUFFERS) X(NamedBufferStorage, NAMEDBUFFERSTORAGE) \
    X(DeleteBuffers, DELETEBUFFERS) X(BindBufferBase, BINDBUFFERBASE)                                \
    X(CreateVertexArrays, CREATEVERTEXARRAYS) X(DeleteVertexArrays, DELETEVERTEXARRAYS)              \
    X(VertexArrayVertexBuffer, VERTEXARRAYVERTEXBUFFER) X(VertexArrayElementBuffer, VERTEXARRAYELEMENTBUFFER) \
    X(VertexArrayAttribFormat, VERTEXARRAYATTRIBFORMAT) X(VertexArrayAttribBinding, VERTEXARRAYATTRIBBINDING) \
    X(EnableVertexArrayAttrib, ENABLEVERTEXARRAYATTRIB) X(BindVertexArray, BINDVERTEXARRAY)          \
    X(CreateTextures, CREATETEXTURES) X(TextureStorage2D, TEXTURESTORAGE2D) X(DeleteTextures, DELETETEXTURES) \
    X(CreateFramebuffers, CREATEFRAMEBUFFERS) X(NamedFramebufferTexture, NAMEDFRAMEBUFFERTEXTURE)    \
    X(BindFramebuffer, BINDFRAMEBUFFER) X(DeleteFramebuffers, DELETEFRAMEBUFFERS)                    \
    X(ClearNamedFramebufferfv, CLEARNAMEDFRAMEBUFFERFV) X(DrawElementsInstanced, DRAWELEMENTSINSTANCED) \
    X(DrawElements, DRAWELEMENTS) X(CreateQueries, CREATEQUERIES) X(DeleteQueries, DELETEQUERIES)    \
    X(ProgramUniform4uiv, PROGRAMUNIFORM4UIV)                                                        \
    X(DrawElementsInstancedBaseVertexBaseInstance, DRAWELEMENTSINSTANCEDBASEVERTEXBASEINSTANCE)      \
    X(QueryCounter, QUERYCOUNTER) X(GetQueryObjectui64v, GETQUERYOBJECTUI64V) X(GetError, GETERROR)
// clang-format on

struct Gl {
#define HM_M(n, u) PFNGL##u##PROC n = nullptr;
    HM_RAW_GL(HM_M)
#undef HM_M
};

GLuint program(const Gl& gl, const char* vs_src, const char* fs_src) {
    auto stage = [&](GLenum type, const char* src) {
        GLuint s = gl.CreateShader(type);
        gl.ShaderSource(s, 1, &src, nullptr);
        gl.CompileShader(s);
        GLint ok = 0;
        gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
        if (!ok) {
            char log[2048];
            gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
            throw std::runtime_error(std::string("raw GL: shader: ") + log);
        }
        return s;
    };
    GLuint v = stage(GL_VERTEX_SHADER, vs_src), f = stage(GL_FRAGMENT_SHADER, fs_src);
    GLuint p = gl.CreateProgram();
    gl.AttachShader(p, v);
    gl.AttachShader(p, f);
    gl.LinkProgram(p);
    GLint ok = 0;
    gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048];
        gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
        throw std::runtime_error(std::string("raw GL: link: ") + log);
    }
    gl.DeleteShader(v);
    gl.DeleteShader(f);
    return p;
}

// kGridVertexGl with the features of SPIRV-Cross's translation of kGridVertexVk (GridCase::rhi_shader).
const char* const kGridVertexGlRhiFeatures = R"(#version 450 core
#extension GL_ARB_shader_draw_parameters : require
layout(location = 0) in vec3 a_pos;
layout(std430, binding = 0) restrict readonly buffer Instances { vec4 offsets[]; };
struct Push { mat4 view_proj; uvec4 draw; };
uniform Push pc;
layout(location = 0) out vec3 v_color;
void main() {
    vec4 o = offsets[pc.draw.x + uint(gl_InstanceID + gl_BaseInstanceARB)];
    vec3 p = vec3(a_pos.xy * o.w + o.xy, o.z + a_pos.z * o.w * 0.25);
    gl_Position = pc.view_proj * vec4(p, 1.0);
    v_color = fract(o.xyz * 7.31 + a_pos * 0.5) * 0.8 + 0.2;
}
)";

}  // namespace

GridResult run_raw_gl(const GridCase& c) {
    using clock = std::chrono::steady_clock;
    const GridGeometry g = make_grid(c.instances, c.triangles);
    rhi::DeviceDesc dd = c.device;
    dd.backend = rhi::Backend::GL;
    auto ctx = gl::create_context(dd);
    Gl gl;
#define HM_L(n, u)                                                           \
    gl.n = reinterpret_cast<PFNGL##u##PROC>(ctx->get_proc_address("gl" #n)); \
    if (!gl.n) throw std::runtime_error("raw GL: no gl" #n);
    HM_RAW_GL(HM_L)
#undef HM_L
    GridResult r;
    r.device = reinterpret_cast<const char*>(gl.GetString(GL_RENDERER));
    // Same rule as the GL backend: on a software rasterizer timer queries under-report.
    const bool software = r.device.find("llvmpipe") != std::string::npos || r.device.find("softpipe") != std::string::npos;
    r.gpu_wall_clock = software;

    auto buffer = [&](const void* data, size_t size) {
        GLuint b;
        gl.CreateBuffers(1, &b);
        gl.NamedBufferStorage(b, GLsizeiptr(size), data, 0);
        return b;
    };
    const GLuint vb = buffer(g.positions.data(), g.positions.size() * 4);
    const GLuint ib = buffer(g.indices.data(), g.indices.size() * 4);
    const GLuint sb = buffer(g.instance_data.data(), g.instance_data.size() * 4);
    GLuint vao;
    gl.CreateVertexArrays(1, &vao);
    gl.VertexArrayVertexBuffer(vao, 0, vb, 0, 12);
    gl.VertexArrayElementBuffer(vao, ib);
    gl.VertexArrayAttribFormat(vao, 0, 3, GL_FLOAT, GL_FALSE, 0);
    gl.VertexArrayAttribBinding(vao, 0, 0);
    gl.EnableVertexArrayAttrib(vao, 0);
    GLuint tex[2];
    gl.CreateTextures(GL_TEXTURE_2D, 2, tex);
    gl.TextureStorage2D(tex[0], 1, GL_RGBA8, GLsizei(c.width), GLsizei(c.height));
    gl.TextureStorage2D(tex[1], 1, GL_DEPTH_COMPONENT32F, GLsizei(c.width), GLsizei(c.height));
    GLuint fbo;
    gl.CreateFramebuffers(1, &fbo);
    gl.NamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, tex[0], 0);
    gl.NamedFramebufferTexture(fbo, GL_DEPTH_ATTACHMENT, tex[1], 0);
    const GLuint prog = program(gl, c.rhi_shader ? kGridVertexGlRhiFeatures : kGridVertexGl, kGridFragmentGl);
    const GLint loc_vp = gl.GetUniformLocation(prog, c.rhi_shader ? "pc.view_proj" : "view_proj"),
                loc_draw = gl.GetUniformLocation(prog, c.rhi_shader ? "pc.draw" : "draw");
    if (loc_vp < 0 || loc_draw < 0) throw std::runtime_error("raw GL: the grid program has no view_proj / draw uniform");
    GLuint queries[2];
    gl.CreateQueries(GL_TIMESTAMP, 2, queries);
    gl.ClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);

    const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    const GLsizei index_count = GLsizei(g.indices.size());
    r.draws = c.per_draw ? c.instances : 1;
    r.triangles = uint64_t(index_count / 3) * c.instances;
    const float clear_color[4] = {0.1f, 0.1f, 0.1f, 1}, clear_depth = 0.0f;
    for (uint32_t f = 0; f < c.warmup + c.frames; ++f) {
        const auto t0 = clock::now();
        if (!software) gl.QueryCounter(queries[0], GL_TIMESTAMP);
        gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
        gl.Viewport(0, 0, GLsizei(c.width), GLsizei(c.height));
        gl.Enable(GL_DEPTH_TEST);
        gl.DepthMask(GL_TRUE);
        gl.DepthFunc(GL_GREATER);
        gl.ClearNamedFramebufferfv(fbo, GL_COLOR, 0, clear_color);
        gl.ClearNamedFramebufferfv(fbo, GL_DEPTH, 0, &clear_depth);
        gl.UseProgram(prog);
        gl.BindVertexArray(vao);
        gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, sb);
        gl.UniformMatrix4fv(loc_vp, 1, GL_FALSE, identity);
        if (c.per_draw && c.rhi_calls) {
            // The GL backend's replay of the same frame: the same two calls a draw, through the
            // entry points it uses (GlPipeline::sync_push_constants, the draw of CommandList).
            for (uint32_t i = 0; i < c.instances; ++i) {
                const GLuint pc[4] = {i, 0, 0, 0};
                gl.ProgramUniform4uiv(prog, loc_draw, 1, pc);
                gl.DrawElementsInstancedBaseVertexBaseInstance(GL_TRIANGLES, index_count, GL_UNSIGNED_INT, nullptr, 1, 0, 0);
            }
        } else if (c.per_draw) {
            for (uint32_t i = 0; i < c.instances; ++i) {
                gl.Uniform4ui(loc_draw, i, 0, 0, 0);
                gl.DrawElements(GL_TRIANGLES, index_count, GL_UNSIGNED_INT, nullptr);
            }
        } else {
            gl.Uniform4ui(loc_draw, 0, 0, 0, 0);
            gl.DrawElementsInstanced(GL_TRIANGLES, index_count, GL_UNSIGNED_INT, nullptr, GLsizei(c.instances));
        }
        if (!software) gl.QueryCounter(queries[1], GL_TIMESTAMP);
        gl.Flush();
        const auto t1 = clock::now();
        gl.Finish();
        double gpu = 0;
        if (!software) {
            GLuint64 a = 0, b = 0;
            gl.GetQueryObjectui64v(queries[0], GL_QUERY_RESULT, &a);
            gl.GetQueryObjectui64v(queries[1], GL_QUERY_RESULT, &b);
            gpu = double(b - a) * 1e-6;
        }
        const auto t2 = clock::now();
        if (software) gpu = std::chrono::duration<double, std::milli>(t2 - t0).count();
        if (f < c.warmup) continue;
        r.cpu_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        r.frame_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
        r.gpu_ms.push_back(gpu);
    }
    if (GLenum e = gl.GetError()) std::fprintf(stderr, "raw GL: glGetError 0x%x\n", e);
    gl.DeleteQueries(2, queries);
    gl.DeleteProgram(prog);
    gl.DeleteFramebuffers(1, &fbo);
    gl.DeleteTextures(2, tex);
    gl.DeleteVertexArrays(1, &vao);
    const GLuint bufs[3] = {vb, ib, sb};
    gl.DeleteBuffers(3, bufs);
    return r;
}

}  // namespace hm::bench

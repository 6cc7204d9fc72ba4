// The GL entry points this backend calls, loaded at run time from whichever context provider is
// active (OSMesa, EGL, a window). Nothing links libGL: on OSMesa that would bind a second,
// different GL, and on the GPU machine the only GL is behind EGL.
#pragma once

#ifdef GL_GLEXT_PROTOTYPES
#undef GL_GLEXT_PROTOTYPES
#endif
#include <GL/glcorearb.h>

#include <functional>
#include <string>

namespace hm::gl {

// X(Name, UPPERNAME): member `Name` of type PFNGL<UPPERNAME>PROC, loaded as "gl<Name>".
// Keep this list to exactly what the backend calls, so a missing entry point is reported by
// name at device creation instead of crashing mid-frame.
#define HM_GL_FUNCTIONS(X)                                                                      \
    /* state and queries */                                                                     \
    X(GetError, GETERROR)                                                                       \
    X(GetString, GETSTRING)                                                                     \
    X(GetStringi, GETSTRINGI)                                                                   \
    X(GetIntegerv, GETINTEGERV)                                                                 \
    X(GetInternalformativ, GETINTERNALFORMATIV)                                                 \
    X(GetFloatv, GETFLOATV)                                                                     \
    X(Enable, ENABLE)                                                                           \
    X(Disable, DISABLE)                                                                         \
    X(Enablei, ENABLEI)                                                                         \
    X(Disablei, DISABLEI)                                                                       \
    X(ClipControl, CLIPCONTROL)                                                                 \
    X(ProvokingVertex, PROVOKINGVERTEX)                                                         \
    X(PixelStorei, PIXELSTOREI)                                                                 \
    X(ViewportIndexedf, VIEWPORTINDEXEDF)                                                       \
    X(Scissor, SCISSOR)                                                                         \
    X(FrontFace, FRONTFACE)                                                                     \
    X(CullFace, CULLFACE)                                                                       \
    X(DepthFunc, DEPTHFUNC)                                                                     \
    X(DepthMask, DEPTHMASK)                                                                     \
    X(ColorMaski, COLORMASKI)                                                                   \
    X(BlendFuncSeparatei, BLENDFUNCSEPARATEI)                                                   \
    X(BlendEquationSeparatei, BLENDEQUATIONSEPARATEI)                                           \
    X(PolygonOffset, POLYGONOFFSET)                                                             \
    X(Finish, FINISH)                                                                           \
    X(Flush, FLUSH)                                                                             \
    X(MemoryBarrier, MEMORYBARRIER)                                                             \
    /* KHR_debug (core in 4.3) */                                                               \
    X(DebugMessageCallback, DEBUGMESSAGECALLBACK)                                               \
    X(DebugMessageControl, DEBUGMESSAGECONTROL)                                                 \
    X(PushDebugGroup, PUSHDEBUGGROUP)                                                           \
    X(PopDebugGroup, POPDEBUGGROUP)                                                             \
    X(ObjectLabel, OBJECTLABEL)                                                                 \
    /* buffers */                                                                               \
    X(CreateBuffers, CREATEBUFFERS)                                                             \
    X(DeleteBuffers, DELETEBUFFERS)                                                             \
    X(NamedBufferStorage, NAMEDBUFFERSTORAGE)                                                   \
    X(NamedBufferSubData, NAMEDBUFFERSUBDATA)                                                   \
    X(GetNamedBufferSubData, GETNAMEDBUFFERSUBDATA)                                             \
    X(MapNamedBufferRange, MAPNAMEDBUFFERRANGE)                                                 \
    X(UnmapNamedBuffer, UNMAPNAMEDBUFFER)                                                       \
    X(BindBufferRange, BINDBUFFERRANGE)                                                         \
    X(BindBuffer, BINDBUFFER)                                                                   \
    /* textures and samplers */                                                                 \
    X(CreateTextures, CREATETEXTURES)                                                           \
    X(DeleteTextures, DELETETEXTURES)                                                           \
    X(TextureStorage2D, TEXTURESTORAGE2D)                                                       \
    X(TextureStorage3D, TEXTURESTORAGE3D)                                                       \
    X(TextureStorage2DMultisample, TEXTURESTORAGE2DMULTISAMPLE)                                 \
    X(TextureSubImage2D, TEXTURESUBIMAGE2D)                                                     \
    X(TextureSubImage3D, TEXTURESUBIMAGE3D)                                                     \
    X(CompressedTextureSubImage2D, COMPRESSEDTEXTURESUBIMAGE2D)                                 \
    X(CompressedTextureSubImage3D, COMPRESSEDTEXTURESUBIMAGE3D)                                 \
    X(GetTextureSubImage, GETTEXTURESUBIMAGE)                                                   \
    X(GetCompressedTextureSubImage, GETCOMPRESSEDTEXTURESUBIMAGE)                               \
    X(BindTextureUnit, BINDTEXTUREUNIT)                                                         \
    X(BindImageTexture, BINDIMAGETEXTURE)                                                       \
    X(CreateSamplers, CREATESAMPLERS)                                                           \
    X(DeleteSamplers, DELETESAMPLERS)                                                           \
    X(SamplerParameteri, SAMPLERPARAMETERI)                                                     \
    X(SamplerParameterf, SAMPLERPARAMETERF)                                                     \
    X(SamplerParameterfv, SAMPLERPARAMETERFV)                                                   \
    X(BindSampler, BINDSAMPLER)                                                                 \
    /* framebuffers */                                                                          \
    X(CreateFramebuffers, CREATEFRAMEBUFFERS)                                                   \
    X(DeleteFramebuffers, DELETEFRAMEBUFFERS)                                                   \
    X(NamedFramebufferTexture, NAMEDFRAMEBUFFERTEXTURE)                                         \
    X(NamedFramebufferTextureLayer, NAMEDFRAMEBUFFERTEXTURELAYER)                               \
    X(NamedFramebufferDrawBuffers, NAMEDFRAMEBUFFERDRAWBUFFERS)                                 \
    X(NamedFramebufferReadBuffer, NAMEDFRAMEBUFFERREADBUFFER)                                   \
    X(CheckNamedFramebufferStatus, CHECKNAMEDFRAMEBUFFERSTATUS)                                 \
    X(BindFramebuffer, BINDFRAMEBUFFER)                                                         \
    X(ClearNamedFramebufferfv, CLEARNAMEDFRAMEBUFFERFV)                                         \
    X(ClearNamedFramebufferuiv, CLEARNAMEDFRAMEBUFFERUIV)                                       \
    X(InvalidateNamedFramebufferData, INVALIDATENAMEDFRAMEBUFFERDATA)                           \
    X(BlitNamedFramebuffer, BLITNAMEDFRAMEBUFFER)                                               \
    /* programs */                                                                              \
    X(CreateShader, CREATESHADER)                                                               \
    X(DeleteShader, DELETESHADER)                                                               \
    X(ShaderSource, SHADERSOURCE)                                                               \
    X(CompileShader, COMPILESHADER)                                                             \
    X(GetShaderiv, GETSHADERIV)                                                                 \
    X(GetShaderInfoLog, GETSHADERINFOLOG)                                                       \
    X(CreateProgram, CREATEPROGRAM)                                                             \
    X(DeleteProgram, DELETEPROGRAM)                                                             \
    X(AttachShader, ATTACHSHADER)                                                               \
    X(DetachShader, DETACHSHADER)                                                               \
    X(LinkProgram, LINKPROGRAM)                                                                 \
    X(GetProgramiv, GETPROGRAMIV)                                                               \
    X(GetProgramInfoLog, GETPROGRAMINFOLOG)                                                     \
    X(ProgramParameteri, PROGRAMPARAMETERI)                                                     \
    X(GetProgramBinary, GETPROGRAMBINARY)                                                       \
    X(ProgramBinary, PROGRAMBINARY)                                                             \
    X(UseProgram, USEPROGRAM)                                                                   \
    X(GetUniformLocation, GETUNIFORMLOCATION)                                                   \
    X(ProgramUniform1i, PROGRAMUNIFORM1I)                                                       \
    X(ProgramUniform1fv, PROGRAMUNIFORM1FV)                                                     \
    X(ProgramUniform2fv, PROGRAMUNIFORM2FV)                                                     \
    X(ProgramUniform3fv, PROGRAMUNIFORM3FV)                                                     \
    X(ProgramUniform4fv, PROGRAMUNIFORM4FV)                                                     \
    X(ProgramUniform1iv, PROGRAMUNIFORM1IV)                                                     \
    X(ProgramUniform2iv, PROGRAMUNIFORM2IV)                                                     \
    X(ProgramUniform3iv, PROGRAMUNIFORM3IV)                                                     \
    X(ProgramUniform4iv, PROGRAMUNIFORM4IV)                                                     \
    X(ProgramUniform1uiv, PROGRAMUNIFORM1UIV)                                                   \
    X(ProgramUniform2uiv, PROGRAMUNIFORM2UIV)                                                   \
    X(ProgramUniform3uiv, PROGRAMUNIFORM3UIV)                                                   \
    X(ProgramUniform4uiv, PROGRAMUNIFORM4UIV)                                                   \
    X(ProgramUniformMatrix2fv, PROGRAMUNIFORMMATRIX2FV)                                         \
    X(ProgramUniformMatrix3fv, PROGRAMUNIFORMMATRIX3FV)                                         \
    X(ProgramUniformMatrix4fv, PROGRAMUNIFORMMATRIX4FV)                                         \
    X(ProgramUniformMatrix2x3fv, PROGRAMUNIFORMMATRIX2X3FV)                                     \
    X(ProgramUniformMatrix3x2fv, PROGRAMUNIFORMMATRIX3X2FV)                                     \
    X(ProgramUniformMatrix2x4fv, PROGRAMUNIFORMMATRIX2X4FV)                                     \
    X(ProgramUniformMatrix4x2fv, PROGRAMUNIFORMMATRIX4X2FV)                                     \
    X(ProgramUniformMatrix3x4fv, PROGRAMUNIFORMMATRIX3X4FV)                                     \
    X(ProgramUniformMatrix4x3fv, PROGRAMUNIFORMMATRIX4X3FV)                                     \
    /* vertex input */                                                                          \
    X(CreateVertexArrays, CREATEVERTEXARRAYS)                                                   \
    X(DeleteVertexArrays, DELETEVERTEXARRAYS)                                                   \
    X(BindVertexArray, BINDVERTEXARRAY)                                                         \
    X(EnableVertexArrayAttrib, ENABLEVERTEXARRAYATTRIB)                                         \
    X(VertexArrayAttribFormat, VERTEXARRAYATTRIBFORMAT)                                         \
    X(VertexArrayAttribIFormat, VERTEXARRAYATTRIBIFORMAT)                                       \
    X(VertexArrayAttribBinding, VERTEXARRAYATTRIBBINDING)                                       \
    X(VertexArrayBindingDivisor, VERTEXARRAYBINDINGDIVISOR)                                     \
    X(VertexArrayVertexBuffer, VERTEXARRAYVERTEXBUFFER)                                         \
    X(VertexArrayElementBuffer, VERTEXARRAYELEMENTBUFFER)                                       \
    /* work */                                                                                  \
    X(DrawArraysInstancedBaseInstance, DRAWARRAYSINSTANCEDBASEINSTANCE)                         \
    X(DrawElementsInstancedBaseVertexBaseInstance, DRAWELEMENTSINSTANCEDBASEVERTEXBASEINSTANCE) \
    X(DispatchCompute, DISPATCHCOMPUTE)                                                         \
    X(MultiDrawArraysIndirect, MULTIDRAWARRAYSINDIRECT)                                         \
    X(MultiDrawElementsIndirect, MULTIDRAWELEMENTSINDIRECT)                                     \
    X(DispatchComputeIndirect, DISPATCHCOMPUTEINDIRECT)                                         \
    /* sync and timers */                                                                       \
    X(FenceSync, FENCESYNC)                                                                     \
    X(ClientWaitSync, CLIENTWAITSYNC)                                                           \
    X(DeleteSync, DELETESYNC)                                                                   \
    X(CreateQueries, CREATEQUERIES)                                                             \
    X(DeleteQueries, DELETEQUERIES)                                                             \
    X(QueryCounter, QUERYCOUNTER)                                                               \
    X(GetQueryObjectui64v, GETQUERYOBJECTUI64V)

struct GlApi {
#define HM_GL_MEMBER(name, upper) PFNGL##upper##PROC name = nullptr;
    HM_GL_FUNCTIONS(HM_GL_MEMBER)
#undef HM_GL_MEMBER
    // Optional (GL 4.6 or ARB_indirect_parameters): null where the driver has neither; the
    // device reports it as DeviceInfo::draw_indirect_count.
    PFNGLMULTIDRAWELEMENTSINDIRECTCOUNTPROC MultiDrawElementsIndirectCount = nullptr;
    // Optional (GL_ARB_bindless_texture): null where the driver lacks them; the device uses them
    // only where the extension string names it (DeviceInfo::bindless, docs/binding-model.md).
    PFNGLGETTEXTURESAMPLERHANDLEARBPROC GetTextureSamplerHandleARB = nullptr;
    PFNGLMAKETEXTUREHANDLERESIDENTARBPROC MakeTextureHandleResidentARB = nullptr;
    PFNGLMAKETEXTUREHANDLENONRESIDENTARBPROC MakeTextureHandleNonResidentARB = nullptr;
};

using GetProcAddress = std::function<void*(const char* name)>;

// Loads every function of HM_GL_FUNCTIONS. Throws rhi::Error naming the first missing one and
// the provider (`provider` is only used in that message).
GlApi load_gl_api(const GetProcAddress& get_proc, const std::string& provider);

}  // namespace hm::gl

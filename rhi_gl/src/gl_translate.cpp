#include "gl_translate.h"

#include <spirv_glsl.hpp>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "hm/rhi/device.h"

namespace hm::gl {

const SlotAssignment* SlotTable::find(uint32_t set, uint32_t binding) const {
    for (const SlotAssignment& a : entries)
        if (a.set == set && a.binding == binding) return &a;
    return nullptr;
}

SlotTable build_slot_table(const rhi::PipelineLayoutDesc& layout) {
    SlotTable t;
    for (uint32_t set = 0; set < layout.groups.size(); ++set) {
        if (!layout.groups[set]) continue;
        std::vector<rhi::BindingLayoutEntry> entries = layout.groups[set]->desc().entries;
        std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.binding < b.binding; });
        for (const rhi::BindingLayoutEntry& e : entries) {
            uint32_t* counter = nullptr;
            switch (e.type) {
                case rhi::BindingType::UniformBuffer: counter = &t.ubo_count; break;
                case rhi::BindingType::StorageBuffer: counter = &t.ssbo_count; break;
                case rhi::BindingType::SampledTexture: counter = &t.texture_count; break;
                case rhi::BindingType::StorageTexture: counter = &t.image_count; break;
            }
            t.entries.push_back({set, e.binding, e.type, (*counter)++});
        }
    }
    t.push_constant_ubo = t.ubo_count;
    return t;
}

namespace {

const char* stage_name(rhi::ShaderStage s) { return s == rhi::kStageVertex ? "vertex" : s == rhi::kStageFragment ? "fragment" : "compute"; }

void rebind(spirv_cross::CompilerGLSL& c, const std::string& shader_name, const spirv_cross::SmallVector<spirv_cross::Resource>& resources,
            rhi::BindingType type, const SlotTable& slots) {
    for (const spirv_cross::Resource& r : resources) {
        const uint32_t set = c.get_decoration(r.id, spv::DecorationDescriptorSet);
        const uint32_t binding = c.get_decoration(r.id, spv::DecorationBinding);
        const SlotAssignment* a = slots.find(set, binding);
        if (!a)
            throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: shader '" + shader_name + "' uses set " + std::to_string(set) +
                                                         " binding " + std::to_string(binding) + " ('" + r.name +
                                                         "'), which the pipeline layout does not declare: add it to bind group layout " +
                                                         std::to_string(set));
        if (a->type != type)
            throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: shader '" + shader_name + "' declares set " + std::to_string(set) +
                                                         " binding " + std::to_string(binding) + " ('" + r.name + "') as " +
                                                         rhi::to_string(type) + " but the layout says " + rhi::to_string(a->type));
        c.unset_decoration(r.id, spv::DecorationDescriptorSet);
        c.set_decoration(r.id, spv::DecorationBinding, a->slot);
    }
}

}  // namespace

std::string translate_to_glsl(const std::string& shader_name, rhi::ShaderStage stage, const std::vector<uint32_t>& spirv,
                              const SlotTable& slots) {
    try {
        spirv_cross::CompilerGLSL c(spirv);
        spirv_cross::CompilerGLSL::Options o;
        o.version = 450;
        o.es = false;
        o.vulkan_semantics = false;
        o.emit_push_constant_as_uniform_buffer = true;
        // gl_InstanceIndex -> gl_InstanceID + gl_BaseInstanceARB, so first_instance works.
        o.vertex.support_nonzero_base_instance = true;
        // The clip-space conventions already agree (glClipControl(LOWER_LEFT, ZERO_TO_ONE) and
        // the Y flip in the projection): any fixup here would break parity with Vulkan.
        o.vertex.fixup_clipspace = false;
        o.vertex.flip_vert_y = false;
        c.set_common_options(o);

        // Only what the entry point uses: shaders include the shared bindings.glsl and declare
        // more than they touch, and the layout need not provide those (rhi::validate_layout
        // checks the same active set). The rest is not emitted at all.
        const auto active = c.get_active_interface_variables();
        c.set_enabled_interface_variables(active);
        const spirv_cross::ShaderResources res = c.get_shader_resources(active);
        if (!res.separate_images.empty() || !res.separate_samplers.empty())
            throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: shader '" + shader_name +
                                                         "' uses separate texture/sampler objects; the RHI binds combined image samplers "
                                                         "(sampler2D etc.) only");
        if (!res.subpass_inputs.empty())
            throw rhi::Error(rhi::ErrorCode::Driver,
                             "GL backend: shader '" + shader_name + "' uses subpass inputs, which the RHI does not have");
        rebind(c, shader_name, res.uniform_buffers, rhi::BindingType::UniformBuffer, slots);
        rebind(c, shader_name, res.storage_buffers, rhi::BindingType::StorageBuffer, slots);
        rebind(c, shader_name, res.sampled_images, rhi::BindingType::SampledTexture, slots);
        rebind(c, shader_name, res.storage_images, rhi::BindingType::StorageTexture, slots);
        for (const spirv_cross::Resource& r : res.push_constant_buffers)
            c.set_decoration(r.id, spv::DecorationBinding, slots.push_constant_ubo);
        return c.compile();
    } catch (const spirv_cross::CompilerError& e) {
        throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: SPIRV-Cross cannot translate " + std::string(stage_name(stage)) +
                                                     " shader '" + shader_name + "': " + e.what() +
                                                     " (push constants become a std140 UBO: use vec4/mat4 members or declare "
                                                     "layout(push_constant, std140))");
    }
}

namespace {

// Info logs name lines as "0:12(5):" (Mesa) or "0(12) :" (NVIDIA); quote those lines of the
// generated GLSL, since the porter never wrote that GLSL and cannot look it up otherwise.
std::string offending_lines(const std::string& log, const std::string& source) {
    std::vector<std::string> lines;
    std::istringstream in(source);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    std::set<int> wanted;
    static const std::regex kLineRef(R"((?:^|\n)\s*\d+[:(](\d+)[):])");
    for (auto it = std::sregex_iterator(log.begin(), log.end(), kLineRef); it != std::sregex_iterator(); ++it)
        wanted.insert(std::stoi((*it)[1].str()));
    std::string out;
    for (int n : wanted) {
        for (int k = std::max(1, n - 1); k <= std::min<int>(static_cast<int>(lines.size()), n + 1); ++k)
            out += "    " + std::to_string(k) + (k == n ? " > " : " | ") + lines[k - 1] + "\n";
        out += "    ...\n";
    }
    return out;
}

}  // namespace

GLuint build_program(const GlApi& gl, const std::string& pipeline_name, const std::vector<GlslStage>& stages, bool retrievable) {
    std::vector<GLuint> shaders;
    auto cleanup = [&] {
        for (GLuint s : shaders) gl.DeleteShader(s);
    };
    for (const GlslStage& st : stages) {
        GLuint s = gl.CreateShader(st.type);
        shaders.push_back(s);
        const char* src = st.source.c_str();
        gl.ShaderSource(s, 1, &src, nullptr);
        gl.CompileShader(s);
        GLint ok = 0;
        gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
        if (!ok) {
            GLint len = 0;
            gl.GetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
            std::string log(static_cast<size_t>(std::max(len, 1)), '\0');
            gl.GetShaderInfoLog(s, len, nullptr, log.data());
            log.resize(std::strlen(log.c_str()));
            cleanup();
            throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: pipeline '" + pipeline_name +
                                                         "': GL cannot compile the GLSL generated from '" + st.shader_name + "':\n" + log +
                                                         "\n  generated GLSL:\n" + offending_lines(log, st.source) +
                                                         "  (set HM_GL_DUMP_SHADERS=<dir> to get the whole file)");
        }
    }
    GLuint program = gl.CreateProgram();
    if (retrievable) gl.ProgramParameteri(program, GL_PROGRAM_BINARY_RETRIEVABLE_HINT, GL_TRUE);
    for (GLuint s : shaders) gl.AttachShader(program, s);
    gl.LinkProgram(program);
    for (GLuint s : shaders) gl.DetachShader(program, s);
    cleanup();
    GLint ok = 0;
    gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        gl.GetProgramiv(program, GL_INFO_LOG_LENGTH, &len);
        std::string log(static_cast<size_t>(std::max(len, 1)), '\0');
        gl.GetProgramInfoLog(program, len, nullptr, log.data());
        log.resize(std::strlen(log.c_str()));
        gl.DeleteProgram(program);
        std::string names;
        for (const GlslStage& st : stages) names += (names.empty() ? "'" : ", '") + st.shader_name + "'";
        throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: pipeline '" + pipeline_name + "': GL cannot link " + names + ":\n" + log +
                                                     "\n  (stages must agree on block declarations of the same name, including the "
                                                     "push-constant block; set HM_GL_DUMP_SHADERS=<dir> to see the GLSL)");
    }
    return program;
}

void dump_glsl_if_requested(const std::string& pipeline_name, const GlslStage& stage) {
    const char* dir = std::getenv("HM_GL_DUMP_SHADERS");
    if (!dir || !*dir) return;
    auto clean = [](std::string s) {
        for (char& ch : s)
            if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '-' && ch != '_') ch = '_';
        return s.empty() ? std::string("unnamed") : s;
    };
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    std::ofstream(std::filesystem::path(dir) / (clean(pipeline_name) + "." + clean(stage.shader_name) + ".glsl")) << stage.source;
}

}  // namespace hm::gl

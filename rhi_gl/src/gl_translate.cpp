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
#include <unordered_set>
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
            const bool handles = e.type == rhi::BindingType::SampledTexture && e.array_count > 0;
            switch (e.type) {
                case rhi::BindingType::UniformBuffer: counter = &t.ubo_count; break;
                case rhi::BindingType::StorageBuffer: counter = &t.ssbo_count; break;
                case rhi::BindingType::SampledTexture: counter = handles ? &t.ssbo_count : &t.texture_count; break;
                case rhi::BindingType::StorageTexture: counter = &t.image_count; break;
            }
            t.entries.push_back({set, e.binding, e.type, (*counter)++, handles});
        }
    }
    return t;
}

namespace {

const char* stage_name(rhi::ShaderStage s) { return s == rhi::kStageVertex ? "vertex" : s == rhi::kStageFragment ? "fragment" : "compute"; }

// The GLSL name of a combined image sampler type (the element of a texture array).
std::string sampler_type_name(const spirv_cross::CompilerGLSL& c, const spirv_cross::SPIRType& t, const std::string& shader_name,
                              const std::string& variable) {
    const spirv_cross::SPIRType& texel = c.get_type(t.image.type);
    std::string name = texel.basetype == spirv_cross::SPIRType::Int    ? "isampler"
                       : texel.basetype == spirv_cross::SPIRType::UInt ? "usampler"
                                                                       : "sampler";
    switch (t.image.dim) {
        case spv::Dim2D: name += "2D"; break;
        case spv::Dim3D: name += "3D"; break;
        case spv::DimCube: name += "Cube"; break;
        default:
            throw rhi::Error(rhi::ErrorCode::Driver,
                             "GL backend: shader '" + shader_name + "': texture array '" + variable +
                                 "' has a texture dimension the bindless path does not declare (2D, 3D and cube only)");
    }
    if (t.image.ms) name += "MS";
    if (t.image.arrayed) name += "Array";
    if (t.image.depth) name += "Shadow";
    return name;
}

void rebind(spirv_cross::CompilerGLSL& c, const std::string& shader_name, const spirv_cross::SmallVector<spirv_cross::Resource>& resources,
            rhi::BindingType type, const SlotTable& slots, std::vector<std::pair<uint32_t, uint32_t>>& used,
            std::unordered_set<spirv_cross::VariableID>* hidden = nullptr) {
    for (const spirv_cross::Resource& r : resources) {
        const uint32_t set = c.get_decoration(r.id, spv::DecorationDescriptorSet);
        const uint32_t binding = c.get_decoration(r.id, spv::DecorationBinding);
        used.emplace_back(set, binding);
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
        const spirv_cross::SPIRType& t = c.get_type(r.type_id);
        if (type == rhi::BindingType::SampledTexture && a->handles != !t.array.empty())
            throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: shader '" + shader_name + "' declares set " + std::to_string(set) +
                                                         " binding " + std::to_string(binding) + " ('" + r.name + "') as " +
                                                         (t.array.empty() ? "one texture" : "a texture array") + " but the layout says " +
                                                         (a->handles ? "a texture array (array_count)" : "one texture"));
        if (a->handles && hidden) {
            // GL_ARB_bindless_texture: the array is a storage buffer of resident handles (samplers
            // are allowed in interface blocks there), declared in place of SPIRV-Cross's uniform
            // array, which is hidden; every access `name[i]` stays as SPIRV-Cross writes it. The
            // block name is per (set, binding), so stages that share it declare the same block.
            const std::string block = "HmTextureHandles_" + std::to_string(set) + "_" + std::to_string(binding);
            c.add_header_line("layout(std430, binding = " + std::to_string(a->slot) + ") readonly buffer " + block + " { " +
                              sampler_type_name(c, c.get_type(r.base_type_id), shader_name, r.name) + " " + r.name + "[]; };");
            hidden->insert(r.id);
            continue;
        }
        c.unset_decoration(r.id, spv::DecorationDescriptorSet);
        c.set_decoration(r.id, spv::DecorationBinding, a->slot);
    }
}

// SPIRV-Cross refuses RuntimeDescriptorArray (and, in the Debian 12 version, ShaderNonUniform)
// outside Vulkan GLSL: "GL_EXT_nonuniform_qualifier is only supported in Vulkan GLSL". On the GL
// path a runtime texture array becomes a handle block (rebind), which GLSL 4.50 with
// ARB_bindless_texture declares without either, so the two capabilities are dropped from the
// words SPIRV-Cross reads (the NonUniform decorations go in translate_to_glsl). Shaders without
// them come back unchanged.
std::vector<uint32_t> without_descriptor_indexing(const std::vector<uint32_t>& spirv) {
    constexpr uint32_t kOpCapability = 17;
    if (spirv.size() < 5) return spirv;
    std::vector<uint32_t> out(spirv.begin(), spirv.begin() + 5);
    out.reserve(spirv.size());
    for (size_t i = 5; i < spirv.size();) {
        const uint32_t words = spirv[i] >> 16;
        if (words == 0 || i + words > spirv.size()) return spirv;  // malformed: SPIRV-Cross reports it
        const bool drop = (spirv[i] & 0xffffu) == kOpCapability && words == 2 &&
                          (spirv[i + 1] == spv::CapabilityRuntimeDescriptorArray || spirv[i + 1] == spv::CapabilityShaderNonUniform);
        if (!drop) out.insert(out.end(), spirv.begin() + long(i), spirv.begin() + long(i + words));
        i += words;
    }
    return out;
}

// The push-constant block as a uniform struct with names of our own (members "m<i>_<name>": never a
// GLSL keyword, the same in every stage that declares the block), and what each member holds.
std::vector<PushMember> prepare_push_block(spirv_cross::CompilerGLSL& c, const std::string& shader_name, const spirv_cross::Resource& r) {
    const spirv_cross::SPIRType& block = c.get_type(r.base_type_id);
    c.set_name(r.id, "hm_push");
    c.set_name(block.self, "HmPush");
    std::vector<PushMember> out;
    for (uint32_t i = 0; i < block.member_types.size(); ++i) {
        const spirv_cross::SPIRType& t = c.get_type(block.member_types[i]);
        const std::string original = c.get_member_name(block.self, i);
        const std::string member = "m" + std::to_string(i) + (original.empty() ? "" : "_" + original);
        c.set_member_name(block.self, i, member);
        auto refuse = [&](const std::string& why) {
            throw rhi::Error(rhi::ErrorCode::Driver,
                             "GL backend: shader '" + shader_name + "': push-constant member " + std::to_string(i) + " ('" + original +
                                 "') is " + why +
                                 "; GL uniforms hold 32-bit scalars, vectors and matrices and one-dimensional arrays of them");
        };
        PushMember m;
        m.offset = c.type_struct_member_offset(block, i);
        switch (t.basetype) {
            case spirv_cross::SPIRType::Float: m.kind = PushMember::Kind::Float; break;
            case spirv_cross::SPIRType::Int: m.kind = PushMember::Kind::Int; break;
            case spirv_cross::SPIRType::UInt: m.kind = PushMember::Kind::Uint; break;
            case spirv_cross::SPIRType::Struct: refuse("a struct"); break;
            default: refuse("not a 32-bit float, int or uint type"); break;
        }
        if (t.array.size() > 1) refuse("a multi-dimensional array");
        m.columns = t.columns;
        m.rows = t.vecsize;
        if (t.columns > 1) {
            m.row_major = c.has_member_decoration(block.self, i, spv::DecorationRowMajor);
            m.matrix_stride = c.type_struct_member_matrix_stride(block, i);
        }
        m.name = "hm_push." + member;
        if (!t.array.empty()) {
            if (!t.array_size_literal[0] || t.array[0] == 0) refuse("an array without a literal size");
            m.array_size = t.array[0];
            m.array_stride = c.type_struct_member_array_stride(block, i);
            m.name += "[0]";
        }
        out.push_back(std::move(m));
    }
    return out;
}

// HM_GL_PRAGMAS="a;b": "#pragma a" and "#pragma b" after the #version line of every generated
// shader, for experiments with a driver's compiler options (bench/run_device.sh stage glmath,
// e.g. "optionNV(fastmath off)"). Unset: the GLSL is SPIRV-Cross's as it is.
std::string with_pragmas(std::string glsl) {
    const char* env = std::getenv("HM_GL_PRAGMAS");
    if (!env || !*env) return glsl;
    std::string lines;
    std::istringstream in(env);
    for (std::string p; std::getline(in, p, ';');)
        if (!p.empty()) lines += "#pragma " + p + "\n";
    const size_t eol = glsl.find('\n');
    return eol == std::string::npos ? glsl : glsl.insert(eol + 1, lines);
}

// HM_GL_STRIP_PRECISE=1: every `precise` qualifier removed from the generated GLSL, an
// experiment (bench/run_device.sh stage pathtrace, issue 34) on what a GLSL compiler pays for the
// NoContraction operations SPIRV-Cross spells as precise temporaries. It changes rounding:
// never for images that are compared. Unset: the GLSL as SPIRV-Cross wrote it.
std::string without_precise_if_requested(std::string glsl) {
    const char* env = std::getenv("HM_GL_STRIP_PRECISE");
    if (!env || std::strcmp(env, "1") != 0) return glsl;
    static const std::regex kPrecise(R"(\bprecise\s+)");
    return std::regex_replace(glsl, kPrecise, "");
}

}  // namespace

uint32_t PushMember::extent() const {
    const uint32_t vectors = row_major ? rows : columns, width = row_major ? columns : rows;
    const uint32_t element = columns > 1 ? (vectors - 1) * matrix_stride + width * 4 : rows * 4;
    return (array_size - 1) * array_stride + element;
}

TranslatedShader translate_to_glsl(const std::string& shader_name, rhi::ShaderStage stage, const std::vector<uint32_t>& spirv,
                                   const SlotTable& slots) {
    try {
        const bool any_handles = std::any_of(slots.entries.begin(), slots.entries.end(), [](const SlotAssignment& a) { return a.handles; });
        spirv_cross::CompilerGLSL c(any_handles ? without_descriptor_indexing(spirv) : spirv);
        spirv_cross::CompilerGLSL::Options o;
        o.version = 450;
        o.es = false;
        o.vulkan_semantics = false;
        // A uniform struct set with glProgramUniform*, not a UBO: a UBO slice needs a buffer write
        // and a glBindBufferRange per change, which cost the GL backend more than twice a direct
        // GL loop per draw (bench/results/gl-per-draw-cpu.md).
        o.emit_push_constant_as_uniform_buffer = false;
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
        auto active = c.get_active_interface_variables();
        const spirv_cross::ShaderResources res = c.get_shader_resources(active);
        if (!res.separate_images.empty() || !res.separate_samplers.empty())
            throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: shader '" + shader_name +
                                                         "' uses separate texture/sampler objects; the RHI binds combined image samplers "
                                                         "(sampler2D etc.) only");
        if (!res.subpass_inputs.empty())
            throw rhi::Error(rhi::ErrorCode::Driver,
                             "GL backend: shader '" + shader_name + "' uses subpass inputs, which the RHI does not have");
        // SPIR-V assumes memory objects do not alias unless decorated Aliased; GLSL assumes they may
        // unless declared restrict. Without `restrict` a GL compiler must reload every storage buffer
        // and image after any store, and may not use a read-only cache for them.
        for (const auto* list : {&res.storage_buffers, &res.storage_images})
            for (const spirv_cross::Resource& r : *list)
                if (!c.has_decoration(r.id, spv::DecorationAliased)) c.set_decoration(r.id, spv::DecorationRestrict);
        TranslatedShader out;
        for (const spirv_cross::Resource& r : res.storage_buffers)
            if (!c.get_buffer_block_flags(r.id).get(spv::DecorationNonWritable)) out.writes_storage = true;
        for (const spirv_cross::Resource& r : res.storage_images)
            if (!c.has_decoration(r.id, spv::DecorationNonWritable)) out.writes_storage = true;
        rebind(c, shader_name, res.uniform_buffers, rhi::BindingType::UniformBuffer, slots, out.used);
        rebind(c, shader_name, res.storage_buffers, rhi::BindingType::StorageBuffer, slots, out.used);
        std::unordered_set<spirv_cross::VariableID> hidden;  // texture arrays, declared as handle blocks instead
        rebind(c, shader_name, res.sampled_images, rhi::BindingType::SampledTexture, slots, out.used, &hidden);
        rebind(c, shader_name, res.storage_images, rhi::BindingType::StorageTexture, slots, out.used);
        if (any_handles) {
            // nonuniformEXT has no GLSL 4.50 spelling (its capability went above); with
            // ARB_bindless_texture and NV_gpu_shader5 (both required for DeviceInfo::bindless) a
            // sampler array may be indexed by any expression.
            for (uint32_t id = 1; id < c.get_current_id_bound(); ++id)
                if (c.has_decoration(id, spv::DecorationNonUniform)) c.unset_decoration(id, spv::DecorationNonUniform);
        }
        if (!hidden.empty()) c.require_extension("GL_ARB_bindless_texture");
        for (spirv_cross::VariableID id : hidden) active.erase(id);
        c.set_enabled_interface_variables(std::move(active));
        for (const spirv_cross::Resource& r : res.push_constant_buffers) out.push = prepare_push_block(c, shader_name, r);
        out.glsl = with_pragmas(without_precise_if_requested(c.compile()));
        return out;
    } catch (const spirv_cross::CompilerError& e) {
        throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: SPIRV-Cross cannot translate " + std::string(stage_name(stage)) +
                                                     " shader '" + shader_name + "': " + e.what());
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

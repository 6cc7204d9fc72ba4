// Validated accessor reads: every byte range is checked against its bufferView and buffer
// before anything is dereferenced, so a malformed file produces a LoadError, never a crash.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "gltf_internal.h"

namespace hm::scene::gltf_detail {
namespace {

constexpr int kByte = TINYGLTF_COMPONENT_TYPE_BYTE;
constexpr int kUnsignedByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
constexpr int kShort = TINYGLTF_COMPONENT_TYPE_SHORT;
constexpr int kUnsignedShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
constexpr int kUnsignedInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

size_t component_size(int type) {
    switch (type) {
        case kByte:
        case kUnsignedByte: return 1;
        case kShort:
        case kUnsignedShort: return 2;
        case kUnsignedInt:
        case kFloat: return 4;
        default: return 0;
    }
}

const char* component_name(int type) {
    switch (type) {
        case kByte: return "BYTE";
        case kUnsignedByte: return "UNSIGNED_BYTE";
        case kShort: return "SHORT";
        case kUnsignedShort: return "UNSIGNED_SHORT";
        case kUnsignedInt: return "UNSIGNED_INT";
        case kFloat: return "FLOAT";
        default: return "an unknown component type";
    }
}

int type_components(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR: return 1;
        case TINYGLTF_TYPE_VEC2: return 2;
        case TINYGLTF_TYPE_VEC3: return 3;
        case TINYGLTF_TYPE_VEC4: return 4;
        default: return 0;  // matrices are never vertex attributes or indices
    }
}

// Reads one component as a double (exact for every glTF component type), then normalises.
double read_component(const uint8_t* p, int type, bool normalized) {
    switch (type) {
        case kByte: {
            int8_t v;
            std::memcpy(&v, p, 1);
            return normalized ? std::max(v / 127.0, -1.0) : v;
        }
        case kUnsignedByte: return normalized ? p[0] / 255.0 : p[0];
        case kShort: {
            int16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? std::max(v / 32767.0, -1.0) : v;
        }
        case kUnsignedShort: {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? v / 65535.0 : v;
        }
        case kUnsignedInt: {
            uint32_t v;
            std::memcpy(&v, p, 4);
            return normalized ? v / 4294967295.0 : v;
        }
        case kFloat: {
            float v;
            std::memcpy(&v, p, 4);
            return v;
        }
        default: return 0.0;
    }
}

// A checked view of `count` elements of `elem_size` bytes starting at `base` with `stride`.
struct ElementRange {
    const uint8_t* base = nullptr;  // null: no bufferView, elements read as zero
    size_t stride = 0;
};

const tinygltf::Accessor& get_accessor(const Context& ctx, int index, const std::string& what) {
    const auto& accessors = ctx.model->accessors;
    if (index < 0 || size_t(index) >= accessors.size()) {
        ctx.fail(what + " refers to accessor " + std::to_string(index) + " but the file has " + std::to_string(accessors.size()) +
                 " accessors (index out of range)");
    }
    return accessors[size_t(index)];
}

// Checks [offset, offset + stride * (count - 1) + elem_size) lies inside bufferView `view`.
ElementRange checked_range(const Context& ctx, int view, size_t offset, size_t count, size_t elem_size, size_t stride_override,
                           const std::string& who) {
    const std::span<const uint8_t> bytes = buffer_view_bytes(ctx, view, who);
    const auto& bv = ctx.model->bufferViews[size_t(view)];
    size_t stride = stride_override;
    if (stride == 0) stride = bv.byteStride != 0 ? bv.byteStride : elem_size;
    if (stride < elem_size) {
        ctx.fail(who + ": bufferView " + std::to_string(view) + " has byteStride " + std::to_string(stride) + ", smaller than the " +
                 std::to_string(elem_size) + "-byte element");
    }
    if (offset > bytes.size()) {
        ctx.fail(who + " starts at byte " + std::to_string(offset) + " of a " + std::to_string(bytes.size()) + "-byte bufferView (" +
                 std::to_string(view) + "): out of range");
    }
    // 64-bit math: count and offsets come from the file and may be chosen to overflow.
    const uint64_t end = count == 0 ? offset : uint64_t(offset) + uint64_t(stride) * (count - 1) + elem_size;
    if (count > 0 && (uint64_t(stride) * (count - 1) / stride != count - 1 || end > bytes.size())) {
        ctx.fail(who + " reads bytes " + std::to_string(offset) + ".." + std::to_string(end) + " of a " + std::to_string(bytes.size()) +
                 "-byte bufferView (" + std::to_string(view) + "): out of range");
    }
    return {bytes.data() + offset, stride};
}

struct Decoded {
    std::vector<double> values;  // count * components
    int components = 0;
};

Decoded decode_accessor(const Context& ctx, int index, const std::string& what, bool allow_u32) {
    const tinygltf::Accessor& acc = get_accessor(ctx, index, what);
    const std::string who = "accessor " + std::to_string(index) + " (" + what + ")";
    const int comps = type_components(acc.type);
    const size_t csize = component_size(acc.componentType);
    if (comps == 0) ctx.fail(who + " has a matrix or unknown type; a SCALAR or VECn is required");
    if (csize == 0) ctx.fail(who + " has unknown componentType " + std::to_string(acc.componentType));
    if (acc.componentType == kUnsignedInt && !allow_u32) {
        ctx.fail(who + " uses UNSIGNED_INT, which glTF allows only for indices");
    }
    if (acc.count == 0) ctx.fail(who + " has count 0");
    // Refuse counts whose decoded size could not be allocated before trying to.
    constexpr size_t kMaxElements = size_t(1) << 28;
    if (acc.count > kMaxElements) {
        ctx.fail(who + " has count " + std::to_string(acc.count) + ", more than the supported " + std::to_string(kMaxElements));
    }
    const size_t elem = csize * size_t(comps);
    Decoded out;
    out.components = comps;
    // The byte range is checked before anything is allocated: a 4 KB file claiming 2^28
    // elements must fail at once, not after decoding gigabytes of zeros.
    ElementRange r{};
    if (acc.bufferView >= 0) r = checked_range(ctx, acc.bufferView, acc.byteOffset, acc.count, elem, 0, who);
    ctx.fits(uint64_t(acc.count) * uint64_t(comps) * (sizeof(double) + sizeof(float)), who);
    out.values.assign(acc.count * size_t(comps), 0.0);
    if (acc.bufferView >= 0) {
        for (size_t i = 0; i < acc.count; ++i) {
            const uint8_t* p = r.base + i * r.stride;
            for (int c = 0; c < comps; ++c) {
                out.values[i * size_t(comps) + size_t(c)] = read_component(p + size_t(c) * csize, acc.componentType, acc.normalized);
            }
        }
    }
    if (acc.sparse.isSparse) {
        const size_t n = size_t(std::max(acc.sparse.count, 0));
        if (acc.sparse.count <= 0 || n > acc.count) {
            ctx.fail(who + " has sparse count " + std::to_string(acc.sparse.count) + " outside 1.." + std::to_string(acc.count));
        }
        const int itype = acc.sparse.indices.componentType;
        if (itype != kUnsignedByte && itype != kUnsignedShort && itype != kUnsignedInt) {
            ctx.fail(who + " has sparse indices of type " + component_name(itype) + "; UNSIGNED_BYTE/SHORT/INT are required");
        }
        const size_t isize = component_size(itype);
        const ElementRange ir = checked_range(ctx, acc.sparse.indices.bufferView, size_t(std::max(acc.sparse.indices.byteOffset, 0)), n,
                                              isize, isize, who + " sparse indices");
        const ElementRange vr = checked_range(ctx, acc.sparse.values.bufferView, size_t(std::max(acc.sparse.values.byteOffset, 0)), n, elem,
                                              elem, who + " sparse values");
        for (size_t s = 0; s < n; ++s) {
            const double target = read_component(ir.base + s * isize, itype, false);
            if (target >= double(acc.count)) {
                ctx.fail(who + " sparse index " + std::to_string(size_t(target)) + " is out of range for count " +
                         std::to_string(acc.count));
            }
            for (int c = 0; c < comps; ++c) {
                out.values[size_t(target) * size_t(comps) + size_t(c)] =
                    read_component(vr.base + s * elem + size_t(c) * csize, acc.componentType, acc.normalized);
            }
        }
    }
    return out;
}

}  // namespace

std::string label(const char* kind, int index, std::string_view name) {
    return name.empty() ? std::string(kind) + " " + std::to_string(index) : std::string(kind) + " '" + std::string(name) + "'";
}

std::span<const uint8_t> buffer_view_bytes(const Context& ctx, int view, const std::string& what) {
    const auto& views = ctx.model->bufferViews;
    if (view < 0 || size_t(view) >= views.size()) {
        ctx.fail(what + " refers to bufferView " + std::to_string(view) + " but the file has " + std::to_string(views.size()) +
                 " bufferViews (index out of range)");
    }
    const tinygltf::BufferView& bv = views[size_t(view)];
    const char* meshopt = nullptr;
    if (meshopt_extension(bv, &meshopt)) return meshopt_view_bytes(ctx, view, what);
    const auto& buffers = ctx.model->buffers;
    if (bv.buffer < 0 || size_t(bv.buffer) >= buffers.size()) {
        ctx.fail("bufferView " + std::to_string(view) + " (used by " + what + ") refers to buffer " + std::to_string(bv.buffer) +
                 " but the file has " + std::to_string(buffers.size()) + " buffers (index out of range)");
    }
    const auto& data = buffers[size_t(bv.buffer)].data;
    const uint64_t end = uint64_t(bv.byteOffset) + uint64_t(bv.byteLength);
    if (end > data.size()) {
        ctx.fail("bufferView " + std::to_string(view) + " (used by " + what + ") spans bytes " + std::to_string(bv.byteOffset) + ".." +
                 std::to_string(end) + " of a " + std::to_string(data.size()) + "-byte buffer " + std::to_string(bv.buffer) +
                 ": out of range");
    }
    return {data.data() + bv.byteOffset, bv.byteLength};
}

std::vector<glm::mat4> read_mat4_accessor(const Context& ctx, int index, const std::string& what) {
    const tinygltf::Accessor& acc = get_accessor(ctx, index, what);
    const std::string who = "accessor " + std::to_string(index) + " (" + what + ")";
    if (acc.type != TINYGLTF_TYPE_MAT4 || acc.componentType != kFloat) ctx.fail(who + " must be MAT4 of FLOAT");
    if (acc.sparse.isSparse) ctx.fail(who + " is sparse, which is not supported for matrices");
    if (acc.count == 0) ctx.fail(who + " has count 0");
    constexpr size_t kMat4Bytes = 64;
    ctx.fits(uint64_t(acc.count) * kMat4Bytes, who);
    std::vector<glm::mat4> out(acc.count, glm::mat4(1.0f));
    if (acc.bufferView < 0) return std::vector<glm::mat4>(acc.count, glm::mat4(0.0f));  // no view: zeros, as the spec says
    const ElementRange r = checked_range(ctx, acc.bufferView, acc.byteOffset, acc.count, kMat4Bytes, 0, who);
    for (size_t i = 0; i < acc.count; ++i) {
        std::memcpy(&out[i], r.base + i * r.stride, kMat4Bytes);
        for (int c = 0; c < 4; ++c) {
            for (int k = 0; k < 4; ++k) {
                if (!std::isfinite(out[i][c][k])) ctx.fail(who + ": matrix " + std::to_string(i) + " has a NaN or Inf");
            }
        }
    }
    return out;
}

int accessor_components(const Context& ctx, int index, const std::string& what) {
    return type_components(get_accessor(ctx, index, what).type);
}

size_t accessor_count(const Context& ctx, int index, const std::string& what) { return get_accessor(ctx, index, what).count; }

std::vector<float> read_float_accessor(const Context& ctx, int index, int components, AttributeRules rules, const std::string& what) {
    const tinygltf::Accessor& acc = get_accessor(ctx, index, what);
    const std::string who = "accessor " + std::to_string(index) + " (" + what + ")";
    if (type_components(acc.type) != components) {
        ctx.fail(who + " has " + std::to_string(type_components(acc.type)) + " components per element; " + std::to_string(components) +
                 " are required");
    }
    const int t = acc.componentType;
    const bool is_int = t != kFloat;
    bool ok = true;
    switch (rules) {
        case AttributeRules::Position:
        case AttributeRules::Texcoord: ok = t != kUnsignedInt; break;
        case AttributeRules::Direction: ok = !is_int || ((t == kByte || t == kShort) && acc.normalized); break;
        case AttributeRules::Color: ok = !is_int || ((t == kUnsignedByte || t == kUnsignedShort) && acc.normalized); break;
        case AttributeRules::Joints: ok = (t == kUnsignedByte || t == kUnsignedShort) && !acc.normalized; break;
        case AttributeRules::Float: ok = !is_int; break;
        case AttributeRules::Normalized: ok = !is_int || (t != kUnsignedInt && acc.normalized); break;
        case AttributeRules::Boolean: ok = t == kUnsignedByte && !acc.normalized; break;
    }
    if (!ok) {
        ctx.fail(who + " uses " + (acc.normalized ? "normalized " : "") + component_name(t) +
                 ", which glTF (with KHR_mesh_quantization) does not allow for this use");
    }
    const Decoded d = decode_accessor(ctx, index, what, false);
    std::vector<float> out(d.values.size());
    for (size_t i = 0; i < out.size(); ++i) {
        out[i] = float(d.values[i]);
        if (!std::isfinite(out[i])) {
            // Attribute accessors are indexed by vertex, so name it that way.
            ctx.fail(what + ": vertex " + std::to_string(i / size_t(components)) + " is NaN or Inf (not finite)");
        }
    }
    return out;
}

std::vector<uint32_t> read_index_accessor(const Context& ctx, int index, size_t vertex_count, const std::string& what) {
    const tinygltf::Accessor& acc = get_accessor(ctx, index, what);
    const std::string who = "accessor " + std::to_string(index) + " (" + what + ")";
    if (acc.type != TINYGLTF_TYPE_SCALAR) ctx.fail(who + " must be SCALAR");
    const int t = acc.componentType;
    if (t != kUnsignedByte && t != kUnsignedShort && t != kUnsignedInt) {
        ctx.fail(who + " uses " + component_name(t) + "; indices must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
    }
    if (acc.normalized) ctx.fail(who + " is normalized; indices must not be");
    const Decoded d = decode_accessor(ctx, index, what, true);
    std::vector<uint32_t> out(d.values.size());
    for (size_t i = 0; i < out.size(); ++i) {
        const double v = d.values[i];
        if (v >= double(vertex_count)) {
            ctx.fail(who + ": index " + std::to_string(i) + " has value " + std::to_string(uint64_t(v)) + ", out of range for " +
                     std::to_string(vertex_count) + " vertices");
        }
        out[i] = uint32_t(v);
    }
    return out;
}

}  // namespace hm::scene::gltf_detail

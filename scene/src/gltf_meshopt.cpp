// EXT_meshopt_compression / KHR_meshopt_compression: a bufferView whose bytes are decoded from a
// compressed range of another buffer with Debian's libmeshoptimizer (0.18). Every declared size
// is checked against the text's rules and the buffers before the decoder sees a byte; the
// decoders themselves are bounds-checked on their input and report a malformed stream.
#include <cmath>

#include <meshoptimizer.h>

#include "gltf_internal.h"

namespace hm::scene::gltf_detail {
namespace {

constexpr size_t kMaxAttributeStride = 256;  // the texts' limit for ATTRIBUTES

// A required (or defaulted) non-negative integer of the extension object.
uint64_t ext_integer(const Context& ctx, const tinygltf::Value& ext, const char* key, const std::string& who,
                     std::optional<uint64_t> fallback) {
    if (!ext.Has(key)) {
        if (!fallback) ctx.fail(who + " has no " + key + " (required)");
        return *fallback;
    }
    const tinygltf::Value& v = ext.Get(key);
    const double d = v.IsNumber() ? v.GetNumberAsDouble() : -1.0;
    if (!(d >= 0.0 && d <= 9.0e15 && d == std::floor(d))) ctx.fail(who + " " + key + " is not a non-negative integer");
    return uint64_t(d);
}

std::string ext_string(const Context& ctx, const tinygltf::Value& ext, const char* key, const std::string& who, const char* fallback) {
    if (!ext.Has(key)) {
        if (!fallback) ctx.fail(who + " has no " + key + " (required)");
        return fallback;
    }
    if (!ext.Get(key).IsString()) ctx.fail(who + " " + key + " is not a string");
    return ext.Get(key).Get<std::string>();
}

}  // namespace

const tinygltf::Value* meshopt_extension(const tinygltf::BufferView& bv, const char** name) {
    for (const char* n : {"KHR_meshopt_compression", "EXT_meshopt_compression"}) {
        if (auto it = bv.extensions.find(n); it != bv.extensions.end()) {
            *name = n;
            return &it->second;
        }
    }
    return nullptr;
}

std::span<const uint8_t> meshopt_view_bytes(const Context& ctx, int view, const std::string& what) {
    if (auto it = ctx.decoded_views.find(view); it != ctx.decoded_views.end()) return it->second;
    const tinygltf::BufferView& bv = ctx.model->bufferViews[size_t(view)];
    const char* name = nullptr;
    const tinygltf::Value& ext = *meshopt_extension(bv, &name);
    const std::string who = "bufferView " + std::to_string(view) + " (used by " + what + ") " + name;
    if (!ext.IsObject()) ctx.fail(who + " is not a JSON object");
    const uint64_t buffer = ext_integer(ctx, ext, "buffer", who, std::nullopt);
    const uint64_t offset = ext_integer(ctx, ext, "byteOffset", who, 0);
    const uint64_t length = ext_integer(ctx, ext, "byteLength", who, std::nullopt);
    const uint64_t stride = ext_integer(ctx, ext, "byteStride", who, std::nullopt);
    const uint64_t count = ext_integer(ctx, ext, "count", who, std::nullopt);
    const std::string mode = ext_string(ctx, ext, "mode", who, nullptr);
    const std::string filter = ext_string(ctx, ext, "filter", who, "NONE");

    const auto& buffers = ctx.model->buffers;
    if (buffer >= buffers.size()) {
        ctx.fail(who + " refers to buffer " + std::to_string(buffer) + " but the file has " + std::to_string(buffers.size()) +
                 " buffers (index out of range)");
    }
    const auto& data = buffers[size_t(buffer)].data;
    if (offset > data.size() || length > data.size() - offset) {
        ctx.fail(who + " declares compressed bytes " + std::to_string(offset) + ".." + std::to_string(offset + length) + " of buffer " +
                 std::to_string(buffer) + ", which has " + std::to_string(data.size()) + " bytes: out of range");
    }
    // The texts' rules, in their order.
    if (stride == 0 || count > bv.byteLength / stride || count * stride != bv.byteLength) {
        ctx.fail(who + " declares count " + std::to_string(count) + " x byteStride " + std::to_string(stride) +
                 ", but the bufferView's byteLength is " + std::to_string(bv.byteLength) + " (they must be equal)");
    }
    if (mode == "ATTRIBUTES") {
        if (stride % 4 != 0 || stride > kMaxAttributeStride)
            ctx.fail(who + " mode ATTRIBUTES needs a byteStride divisible by 4 and at most 256, not " + std::to_string(stride));
    } else if (mode == "TRIANGLES" || mode == "INDICES") {
        if (mode == "TRIANGLES" && count % 3 != 0)
            ctx.fail(who + " mode TRIANGLES needs a count divisible by 3, not " + std::to_string(count));
        if (stride != 2 && stride != 4) ctx.fail(who + " mode " + mode + " needs a byteStride of 2 or 4, not " + std::to_string(stride));
        if (filter != "NONE") ctx.fail(who + " mode " + mode + " allows no filter (got " + filter + ")");
    } else {
        ctx.fail(who + " has mode '" + mode + "'; ATTRIBUTES, TRIANGLES or INDICES is required");
    }
    if (filter == "OCTAHEDRAL" && stride != 4 && stride != 8) ctx.fail(who + " filter OCTAHEDRAL needs a byteStride of 4 or 8");
    if (filter == "QUATERNION" && stride != 8) ctx.fail(who + " filter QUATERNION needs a byteStride of 8");
    if (filter == "EXPONENTIAL" && stride % 4 != 0) ctx.fail(who + " filter EXPONENTIAL needs a byteStride divisible by 4");
    if (filter == "COLOR") ctx.fail(who + " filter COLOR is not supported (libmeshoptimizer 0.18 has no decoder for it)");
    if (filter != "NONE" && filter != "OCTAHEDRAL" && filter != "QUATERNION" && filter != "EXPONENTIAL")
        ctx.fail(who + " has filter '" + filter + "'; NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL is required");

    // Kept for the rest of the load (every accessor over the view reads it).
    ctx.charge(count * stride, who + " (decoded)");
    std::vector<uint8_t> out(size_t(count * stride));
    const uint8_t* src = data.data() + offset;
    int rc = 0;
    if (mode == "ATTRIBUTES")
        rc = meshopt_decodeVertexBuffer(out.data(), size_t(count), size_t(stride), src, size_t(length));
    else if (mode == "TRIANGLES")
        rc = meshopt_decodeIndexBuffer(out.data(), size_t(count), size_t(stride), src, size_t(length));
    else
        rc = meshopt_decodeIndexSequence(out.data(), size_t(count), size_t(stride), src, size_t(length));
    if (rc != 0) {
        ctx.fail(who + ": the " + mode + " stream does not decode (error " + std::to_string(rc) +
                 "): malformed or truncated, or a bitstream version newer than libmeshoptimizer 0.18 reads");
    }
    if (filter == "OCTAHEDRAL") meshopt_decodeFilterOct(out.data(), size_t(count), size_t(stride));
    if (filter == "QUATERNION") meshopt_decodeFilterQuat(out.data(), size_t(count), size_t(stride));
    if (filter == "EXPONENTIAL") meshopt_decodeFilterExp(out.data(), size_t(count), size_t(stride));
    return ctx.decoded_views.emplace(view, std::move(out)).first->second;
}

}  // namespace hm::scene::gltf_detail

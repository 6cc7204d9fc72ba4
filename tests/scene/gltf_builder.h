// Test-only helpers that write small glTF / GLB assets at run time, so every test owns its
// input and can corrupt exactly one thing.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "files.h"

namespace hm::scene::test {

// Temporary directories and whole-file reads and writes: tests/support/files.h.
using hm::test::base64;
using hm::test::read_bytes;
using hm::test::TempDir;
using hm::test::write_bytes;
using hm::test::write_text;

// A quad (two triangles) with positions and uvs, encoded with libdraco (positions quantized to
// 14 bits, uvs to 12); returns the bytes and sets the attribute ids. Throws if encoding fails.
std::vector<uint8_t> encode_draco_quad(int& position_id, int& uv_id);

// A 2x2 RGBA PNG (red, green / blue, white) encoded with stb_image_write.
std::vector<uint8_t> tiny_png();
// 33 bytes: PNG signature + an IHDR chunk claiming width x height. Enough for a header probe.
std::vector<uint8_t> png_header_claiming(uint32_t width, uint32_t height);

enum class Component : int {
    Byte = 5120,
    UnsignedByte = 5121,
    Short = 5122,
    UnsignedShort = 5123,
    UnsignedInt = 5125,
    Float = 5126,
};

// Accumulates one binary buffer with its bufferViews and accessors, then emits a complete
// glTF JSON document around caller-supplied "meshes"/"nodes"/... members.
class GltfBuilder {
public:
    // Appends raw bytes (4-byte aligned) as a new bufferView; returns its index.
    int add_view(const void* data, size_t bytes, int byte_stride = 0);
    template <typename T>
    int add_view(const std::vector<T>& v, int byte_stride = 0) {
        return add_view(v.data(), v.size() * sizeof(T), byte_stride);
    }
    // An accessor over an existing view. `type` is "SCALAR", "VEC2", ...
    int add_accessor(int view, Component component, size_t count, const std::string& type, bool normalized = false, size_t byte_offset = 0,
                     const std::string& extra = "");
    // View + accessor in one go; count is derived from the vector size and the type.
    template <typename T>
    int add(const std::vector<T>& v, Component component, const std::string& type, bool normalized = false) {
        const int view = add_view(v);
        const size_t n = size_t(type.back() - '0');
        const size_t comps = type == "SCALAR" ? 1 : type.rfind("MAT", 0) == 0 ? n * n : n;
        const size_t csize = component == Component::Byte || component == Component::UnsignedByte     ? 1
                             : component == Component::Short || component == Component::UnsignedShort ? 2
                                                                                                      : 4;
        return add_accessor(view, component, v.size() * sizeof(T) / (comps * csize), type, normalized);
    }
    // Appends raw JSON text to the bufferViews / accessors arrays (for deliberately broken ones).
    void add_raw_view(const std::string& json) { views_.push_back(json); }
    void add_raw_accessor(const std::string& json) { accessors_.push_back(json); }

    enum class BufferMode { Embedded, External, Glb };
    // `members` are extra top-level members without braces, e.g. R"("meshes":[...])".
    std::string json(const std::string& members, BufferMode mode, const std::string& bin_name = "model.bin") const;
    const std::vector<uint8_t>& bin() const { return bin_; }
    // Writes name (.gltf or .glb) and, for External, the .bin next to it; returns the path.
    std::filesystem::path write(const TempDir& dir, const std::string& name, const std::string& members, BufferMode mode) const;

private:
    std::vector<uint8_t> bin_;
    std::vector<std::string> views_;
    std::vector<std::string> accessors_;
};

std::vector<uint8_t> make_glb(const std::string& json, const std::vector<uint8_t>& bin);

// A single triangle (positions only or with normals) ready to wrap: returns the "meshes",
// "nodes" and "scenes" members for one mesh named `mesh_name`.
std::string single_mesh_members(const std::string& primitive_json, const std::string& mesh_name = "Tri", const std::string& more = "");

}  // namespace hm::scene::test

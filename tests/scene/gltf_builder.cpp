#include "gltf_builder.h"

#include <fstream>
#include <stdexcept>

#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <stb_image_write.h>

namespace hm::scene::test {

std::vector<uint8_t> encode_draco_quad(int& position_id, int& uv_id) {
    draco::Mesh mesh;
    const float positions[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    const float uvs[4][2] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
    mesh.set_num_points(4);
    draco::GeometryAttribute pos;
    pos.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, sizeof(float) * 3, 0);
    const int pos_att = mesh.AddAttribute(pos, true, 4);
    draco::GeometryAttribute tex;
    tex.Init(draco::GeometryAttribute::TEX_COORD, nullptr, 2, draco::DT_FLOAT32, false, sizeof(float) * 2, 0);
    const int uv_att = mesh.AddAttribute(tex, true, 4);
    for (uint32_t i = 0; i < 4; ++i) {
        mesh.attribute(pos_att)->SetAttributeValue(draco::AttributeValueIndex(i), positions[i]);
        mesh.attribute(uv_att)->SetAttributeValue(draco::AttributeValueIndex(i), uvs[i]);
    }
    mesh.AddFace({draco::PointIndex(0), draco::PointIndex(1), draco::PointIndex(2)});
    mesh.AddFace({draco::PointIndex(0), draco::PointIndex(2), draco::PointIndex(3)});
    position_id = int(mesh.attribute(pos_att)->unique_id());
    uv_id = int(mesh.attribute(uv_att)->unique_id());
    draco::Encoder encoder;
    encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
    encoder.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, 12);
    draco::EncoderBuffer buffer;
    if (!encoder.EncodeMeshToBuffer(mesh, &buffer).ok()) throw std::runtime_error("draco encode failed");
    const auto* p = reinterpret_cast<const uint8_t*>(buffer.data());
    return {p, p + buffer.size()};
}

std::vector<uint8_t> tiny_png() {
    const uint8_t pixels[16] = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
    std::vector<uint8_t> out;
    stbi_write_png_to_func(
        [](void* ctx, void* data, int size) {
            auto* v = static_cast<std::vector<uint8_t>*>(ctx);
            v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
        },
        &out, 2, 2, 4, pixels, 8);
    return out;
}

std::vector<uint8_t> png_header_claiming(uint32_t width, uint32_t height) {
    std::vector<uint8_t> b = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n',  // signature
                              0,    0,   0,   13,  'I',  'H',  'D',  'R'};
    auto be32 = [&](uint32_t v) {
        for (int s = 24; s >= 0; s -= 8) b.push_back(uint8_t(v >> s));
    };
    be32(width);
    be32(height);
    b.insert(b.end(), {8, 6, 0, 0, 0});  // 8-bit RGBA, deflate, no filter, no interlace
    be32(0);                             // CRC: stb_image does not check it
    return b;
}

int GltfBuilder::add_view(const void* data, size_t bytes, int byte_stride) {
    while (bin_.size() % 4) bin_.push_back(0);
    const size_t offset = bin_.size();
    bin_.insert(bin_.end(), static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + bytes);
    std::string v = R"({"buffer":0,"byteOffset":)" + std::to_string(offset) + R"(,"byteLength":)" + std::to_string(bytes);
    if (byte_stride) v += R"(,"byteStride":)" + std::to_string(byte_stride);
    views_.push_back(v + "}");
    return int(views_.size()) - 1;
}

int GltfBuilder::add_accessor(int view, Component component, size_t count, const std::string& type, bool normalized, size_t byte_offset,
                              const std::string& extra) {
    std::string a = R"({"bufferView":)" + std::to_string(view) + R"(,"componentType":)" + std::to_string(int(component)) + R"(,"count":)" +
                    std::to_string(count) + R"(,"type":")" + type + "\"";
    if (normalized) a += R"(,"normalized":true)";
    if (byte_offset) a += R"(,"byteOffset":)" + std::to_string(byte_offset);
    if (!extra.empty()) a += "," + extra;
    accessors_.push_back(a + "}");
    return int(accessors_.size()) - 1;
}

std::string GltfBuilder::json(const std::string& members, BufferMode mode, const std::string& bin_name) const {
    std::string buffer = R"({"byteLength":)" + std::to_string(bin_.size());
    if (mode == BufferMode::Embedded) {
        buffer += R"(,"uri":"data:application/octet-stream;base64,)" + base64(bin_) + "\"";
    } else if (mode == BufferMode::External) {
        buffer += R"(,"uri":")" + bin_name + "\"";
    }
    buffer += "}";
    auto join = [](const std::vector<std::string>& v) {
        std::string s;
        for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
        return s;
    };
    std::string out = R"({"asset":{"version":"2.0"})";
    if (!bin_.empty() || !views_.empty()) out += R"(,"buffers":[)" + buffer + "]";
    if (!views_.empty()) out += R"(,"bufferViews":[)" + join(views_) + "]";
    if (!accessors_.empty()) out += R"(,"accessors":[)" + join(accessors_) + "]";
    if (!members.empty()) out += "," + members;
    return out + "}";
}

std::filesystem::path GltfBuilder::write(const TempDir& dir, const std::string& name, const std::string& members, BufferMode mode) const {
    const std::filesystem::path path = dir / name;
    const std::string bin_name = std::filesystem::path(name).stem().string() + ".bin";
    if (mode == BufferMode::Glb) {
        write_bytes(path, make_glb(json(members, mode), bin_));
    } else {
        write_text(path, json(members, mode, bin_name));
        if (mode == BufferMode::External) write_bytes(dir / bin_name, bin_);
    }
    return path;
}

std::vector<uint8_t> make_glb(const std::string& json, const std::vector<uint8_t>& bin) {
    std::string j = json;
    while (j.size() % 4) j += ' ';  // JSON chunk padding is spaces
    std::vector<uint8_t> b = bin;
    while (b.size() % 4) b.push_back(0);
    std::vector<uint8_t> out;
    auto u32 = [&](uint32_t v) {
        for (int s = 0; s < 32; s += 8) out.push_back(uint8_t(v >> s));
    };
    const uint32_t total = uint32_t(12 + 8 + j.size() + (b.empty() ? 0 : 8 + b.size()));
    u32(0x46546C67);
    u32(2);
    u32(total);
    u32(uint32_t(j.size()));
    u32(0x4E4F534A);
    out.insert(out.end(), j.begin(), j.end());
    if (!b.empty()) {
        u32(uint32_t(b.size()));
        u32(0x004E4942);
        out.insert(out.end(), b.begin(), b.end());
    }
    return out;
}

std::string single_mesh_members(const std::string& primitive_json, const std::string& mesh_name, const std::string& more) {
    std::string s = R"("meshes":[{"name":")" + mesh_name + R"(","primitives":[)" + primitive_json +
                    R"(]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0)";
    if (!more.empty()) s += "," + more;
    return s;
}

}  // namespace hm::scene::test

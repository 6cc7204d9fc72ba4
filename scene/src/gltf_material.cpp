// glTF materials, textures, samplers and images to hm::scene. Images are decoded here (not by
// tinygltf) so size limits apply before allocation and failures name the image.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "gltf_internal.h"
#include "hm/scene/image.h"

namespace hm::scene::gltf_detail {
namespace {

constexpr int kMaxTexcoordSets = 2;  // Vertex carries uv0 and uv1

Filter to_filter(int f) {
    return (f == TINYGLTF_TEXTURE_FILTER_NEAREST || f == TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST ||
            f == TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR)
               ? Filter::Nearest
               : Filter::Linear;
}

SamplerInfo convert_sampler(const Context& ctx, const tinygltf::Sampler& s, int index) {
    const std::string who = label("sampler", index, s.name);
    SamplerInfo out;
    auto check_filter = [&](int f, bool min, const char* field) {
        const bool valid =
            f == -1 || f == TINYGLTF_TEXTURE_FILTER_NEAREST || f == TINYGLTF_TEXTURE_FILTER_LINEAR ||
            (min && f >= TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST && f <= TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR);
        if (!valid) ctx.fail(who + ": invalid " + field + " " + std::to_string(f));
    };
    check_filter(s.magFilter, false, "magFilter");
    check_filter(s.minFilter, true, "minFilter");
    out.mag_filter = s.magFilter == -1 ? Filter::Linear : to_filter(s.magFilter);
    out.min_filter = s.minFilter == -1 ? Filter::Linear : to_filter(s.minFilter);
    switch (s.minFilter) {
        case TINYGLTF_TEXTURE_FILTER_NEAREST:
        case TINYGLTF_TEXTURE_FILTER_LINEAR: out.mip_filter = MipFilter::None; break;
        case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST:
        case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST: out.mip_filter = MipFilter::Nearest; break;
        default: out.mip_filter = MipFilter::Linear; break;  // undefined: trilinear
    }
    auto wrap = [&](int w, const char* field) {
        switch (w) {
            case TINYGLTF_TEXTURE_WRAP_REPEAT: return Wrap::Repeat;
            case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return Wrap::MirroredRepeat;
            case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return Wrap::ClampToEdge;
            default: ctx.fail(who + ": invalid " + field + " " + std::to_string(w));
        }
    };
    out.wrap_s = wrap(s.wrapS, "wrapS");
    out.wrap_t = wrap(s.wrapT, "wrapT");
    return out;
}

bool is_data_uri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }
constexpr std::string_view kWebpDataUri = "data:image/webp;base64,";

// RFC 4648 base64 (padding optional); a character outside the alphabet is an error.
std::vector<uint8_t> decode_base64(const Context& ctx, std::string_view text, const std::string& who) {
    auto value = [](char c) -> int {
        if (c >= 'A' && c <= 'Z') return c - 'A';
        if (c >= 'a' && c <= 'z') return c - 'a' + 26;
        if (c >= '0' && c <= '9') return c - '0' + 52;
        if (c == '+') return 62;
        if (c == '/') return 63;
        return -1;
    };
    while (!text.empty() && text.back() == '=') text.remove_suffix(1);
    std::vector<uint8_t> out;
    out.reserve(text.size() / 4 * 3 + 3);
    uint32_t bits = 0;
    int count = 0;
    for (size_t i = 0; i < text.size(); ++i) {
        const int v = value(text[i]);
        if (v < 0) ctx.fail(who + ": data URI has a character that is not base64 at offset " + std::to_string(i));
        bits = (bits << 6) | uint32_t(v);
        count += 6;
        if (count >= 8) {
            count -= 8;
            out.push_back(uint8_t(bits >> count));
        }
    }
    return out;
}

// Decodes glTF images on first use and hands out one scene image per (image, colour space).
class ImageTable {
public:
    explicit ImageTable(const Context& ctx) : ctx_(ctx) {}

    int get(int gltf_image, ColorSpace space) {
        const auto key = std::make_pair(gltf_image, space);
        if (auto it = scene_index_.find(key); it != scene_index_.end()) return it->second;
        auto& decoded = decoded_[gltf_image];
        if (!decoded) decoded = decode(gltf_image);  // charged once for the decode
        charge(*decoded, label("image", gltf_image, ctx_.model->images[size_t(gltf_image)].name) + " (a copy per colour space)");
        Image copy = *decoded;
        copy.color_space = space;
        const int index = int(ctx_.scene->images.size());
        ctx_.scene->images.push_back(std::move(copy));
        scene_index_[key] = index;
        return index;
    }

    bool used(int gltf_image) const { return decoded_.count(gltf_image) != 0; }

    // KHR_materials_pbrSpecularGlossiness: a metallic-roughness image made from a
    // specularGlossinessTexture, G = roughness = 1 - glossinessFactor * A (the factor folded in,
    // because roughness is not a product of a factor and the glossiness texel), B = metallic = 0,
    // R = 255 (unused occlusion), A = 255. A new linear image per (glTF image, factor), charged.
    int roughness_from_glossiness(int gltf_image, float glossiness) {
        const auto key = std::make_pair(gltf_image, glossiness);
        if (auto it = roughness_index_.find(key); it != roughness_index_.end()) return it->second;
        const std::string who = label("image", gltf_image, ctx_.model->images[size_t(gltf_image)].name);
        auto& decoded = decoded_[gltf_image];
        if (!decoded) decoded = decode(gltf_image);
        if (decoded->hdr) ctx_.fail(who + " is a float image; a specularGlossinessTexture must be 8-bit");
        charge(*decoded, who + " (roughness converted from glossiness)");
        Image out;
        out.width = decoded->width;
        out.height = decoded->height;
        out.channels = 4;
        out.color_space = ColorSpace::Linear;
        out.source = decoded->source + " (roughness = 1 - glossiness)";
        out.rgba8.resize(decoded->rgba8.size());
        for (size_t t = 0; t + 3 < out.rgba8.size(); t += 4) {
            const float roughness = 1.0f - glossiness * (float(decoded->rgba8[t + 3]) / 255.0f);
            out.rgba8[t + 0] = 255;
            out.rgba8[t + 1] = uint8_t(std::lround(std::clamp(roughness, 0.0f, 1.0f) * 255.0f));
            out.rgba8[t + 2] = 0;
            out.rgba8[t + 3] = 255;
        }
        const int index = int(ctx_.scene->images.size());
        ctx_.scene->images.push_back(std::move(out));
        roughness_index_[key] = index;
        return index;
    }

private:
    Image decode(int index) const {
        const tinygltf::Image& img = ctx_.model->images[size_t(index)];
        const std::string who = label("image", index, img.name);
        if (img.bufferView >= 0) {
            const std::span<const uint8_t> bytes = buffer_view_bytes(ctx_, img.bufferView, who);
            Image out = decode_image(bytes, ctx_.file + ": " + who);
            charge(out, who);
            out.source = "embedded image " + std::to_string(index);
            return out;
        }
        if (img.image.empty() && img.uri.rfind(kWebpDataUri, 0) == 0) {
            // tinygltf decodes data URIs of the MIME types it knows only, and WebP is not one.
            const size_t encoded = img.uri.size() - kWebpDataUri.size();
            ctx_.fits(encoded, who + " (its base64 WebP data)");
            const std::vector<uint8_t> raw = decode_base64(ctx_, std::string_view(img.uri).substr(kWebpDataUri.size()), who);
            Image out = decode_image(raw, ctx_.file + ": " + who);
            charge(out, who);
            out.source = "embedded image " + std::to_string(index);
            return out;
        }
        if (img.image.empty()) {
            if (is_data_uri(img.uri)) ctx_.fail(who + ": data URI holds no image data");
            const std::filesystem::path resolved = ctx_.base_dir / img.uri;
            ctx_.fail(who + ": missing image file '" + img.uri + "' (not found at " + resolved.string() + ")");
        }
        const bool embedded = img.uri.empty() || is_data_uri(img.uri);
        Image out = decode_image(img.image, ctx_.file + ": " + who + (embedded ? "" : " ('" + img.uri + "')"));
        charge(out, who);
        out.source = embedded ? "embedded image " + std::to_string(index) : (ctx_.base_dir / img.uri).string();
        return out;
    }

    // Decoded texels and their mip chain (a third more) against the budget. decode_image's
    // own limits (kMaxImageBytes) bound the one image decoded before this check.
    void charge(const Image& img, const std::string& who) const {
        const uint64_t texels = uint64_t(img.width) * img.height;
        ctx_.charge(texels * (img.hdr ? 16u : 4u) * 4 / 3, who);
    }

    const Context& ctx_;
    std::map<int, std::optional<Image>> decoded_;
    std::map<std::pair<int, ColorSpace>, int> scene_index_;
    std::map<std::pair<int, float>, int> roughness_index_;
};

float number_or(const Context& ctx, const tinygltf::Value& obj, const char* key, float fallback, const std::string& who) {
    if (!obj.IsObject() || !obj.Has(key)) return fallback;
    const tinygltf::Value& v = obj.Get(key);
    return v.IsNumber() ? ctx.to_float(v.GetNumberAsDouble(), who + " " + key) : fallback;
}

// The image a texture samples: EXT_texture_webp's source where the texture has one (the text: a
// client that supports it uses the WebP image, `source` is then only the fallback), else its
// own. -1 when it has neither (an image format behind an extension not supported, KTX2).
int texture_source(const Context& ctx, const tinygltf::Texture& tex, int texture, const std::string& who) {
    auto it = tex.extensions.find("EXT_texture_webp");
    if (it == tex.extensions.end()) return tex.source;
    const std::string w = who + ": texture " + std::to_string(texture) + " EXT_texture_webp";
    if (!it->second.IsObject() || !it->second.Has("source")) ctx.fail(w + " has no source");
    return ctx.to_index(it->second.Get("source"), w + " source");
}

TextureRef convert_texture(const Context& ctx, ImageTable& images, int texture, int texcoord, const tinygltf::ExtensionMap& extensions,
                           ColorSpace space, const std::string& who) {
    TextureRef ref;
    if (texture < 0) return ref;
    const auto& textures = ctx.model->textures;
    if (size_t(texture) >= textures.size()) {
        ctx.fail(who + " refers to texture " + std::to_string(texture) + " but the file has " + std::to_string(textures.size()) +
                 " textures (index out of range)");
    }
    const tinygltf::Texture& tex = textures[size_t(texture)];
    const int source = texture_source(ctx, tex, texture, who);
    if (source < 0) {
        // Only image formats behind extensions we do not support (KTX2) lack a source.
        ctx.warn(who + ": texture " + std::to_string(texture) + " has no PNG/JPEG/WebP source; the texture is ignored");
        return ref;
    }
    if (size_t(source) >= ctx.model->images.size()) {
        ctx.fail(who + ": texture " + std::to_string(texture) + " refers to image " + std::to_string(source) + " but the file has " +
                 std::to_string(ctx.model->images.size()) + " images (index out of range)");
    }
    if (tex.sampler >= 0 && size_t(tex.sampler) >= ctx.model->samplers.size()) {
        ctx.fail(who + ": texture " + std::to_string(texture) + " refers to sampler " + std::to_string(tex.sampler) + " but the file has " +
                 std::to_string(ctx.model->samplers.size()) + " samplers (index out of range)");
    }
    ref.sampler = tex.sampler;
    ref.texcoord = texcoord;
    if (auto it = extensions.find("KHR_texture_transform"); it != extensions.end()) {
        const tinygltf::Value& t = it->second;
        if (t.Has("offset") && t.Get("offset").IsArray() && t.Get("offset").ArrayLen() == 2) {
            ref.transform.offset = {ctx.to_float(t.Get("offset").Get(0).GetNumberAsDouble(), "KHR_texture_transform offset"),
                                    ctx.to_float(t.Get("offset").Get(1).GetNumberAsDouble(), "KHR_texture_transform offset")};
        }
        if (t.Has("scale") && t.Get("scale").IsArray() && t.Get("scale").ArrayLen() == 2) {
            ref.transform.scale = {ctx.to_float(t.Get("scale").Get(0).GetNumberAsDouble(), "KHR_texture_transform scale"),
                                   ctx.to_float(t.Get("scale").Get(1).GetNumberAsDouble(), "KHR_texture_transform scale")};
        }
        ref.transform.rotation = number_or(ctx, t, "rotation", 0.0f, "KHR_texture_transform");
        if (t.Has("texCoord") && t.Get("texCoord").IsNumber()) {
            ref.transform.texcoord = ctx.to_index(t.Get("texCoord"), "KHR_texture_transform texCoord");
            ref.texcoord = *ref.transform.texcoord;
        }
    }
    if (ref.texcoord < 0 || ref.texcoord >= kMaxTexcoordSets) {
        ctx.fail(who + " uses TEXCOORD_" + std::to_string(ref.texcoord) + "; only TEXCOORD_0 and TEXCOORD_1 are supported");
    }
    ref.image = images.get(source, space);
    return ref;
}

glm::vec4 vec_or(const Context& ctx, const std::vector<double>& v, size_t n, glm::vec4 fallback, const std::string& who) {
    if (v.empty()) return fallback;
    if (v.size() != n) {
        ctx.fail(who + " has " + std::to_string(v.size()) + " components; " + std::to_string(n) + " are required");
    }
    glm::vec4 out = fallback;
    for (size_t i = 0; i < n; ++i) out[int(i)] = ctx.to_float(v[i], who);
    return out;
}

// A number of an extension object in [lo, hi] (or its default when absent); a value of the
// wrong type or out of range is an error naming the material, the extension and the field.
float ext_number(const Context& ctx, const tinygltf::Value& obj, const char* key, float fallback, float lo, float hi,
                 const std::string& who) {
    if (!obj.Has(key)) return fallback;
    const tinygltf::Value& v = obj.Get(key);
    if (!v.IsNumber()) ctx.fail(who + " " + key + " is not a number");
    const float f = ctx.to_float(v.GetNumberAsDouble(), who + " " + key);
    if (f < lo || f > hi) {
        ctx.fail(who + " " + key + " is " + std::to_string(f) + "; the extension requires [" + std::to_string(lo) + ", " +
                 (std::isinf(hi) ? std::string("inf") : std::to_string(hi)) + "]");
    }
    return f;
}

glm::vec3 ext_color(const Context& ctx, const tinygltf::Value& obj, const char* key, glm::vec3 fallback, float hi, const std::string& who) {
    if (!obj.Has(key)) return fallback;
    const tinygltf::Value& v = obj.Get(key);
    if (!v.IsArray() || v.ArrayLen() != 3) ctx.fail(who + " " + key + " must be an array of 3 numbers");
    glm::vec3 out;
    for (int c = 0; c < 3; ++c) {
        const tinygltf::Value& e = v.Get(c);
        if (!e.IsNumber()) ctx.fail(who + " " + key + "[" + std::to_string(c) + "] is not a number");
        out[c] = ctx.to_float(e.GetNumberAsDouble(), who + " " + key);
        if (out[c] < 0.0f || out[c] > hi) {
            ctx.fail(who + " " + key + "[" + std::to_string(c) + "] is " + std::to_string(out[c]) + "; the extension requires [0, " +
                     (std::isinf(hi) ? std::string("inf") : std::to_string(hi)) + "]");
        }
    }
    return out;
}

// A textureInfo object of an extension (`{"index", "texCoord", "extensions"}`, and `scale` for a
// normal texture) as a TextureRef; absent: an empty one. Malformed: an error naming the field.
TextureRef ext_texture(const Context& ctx, ImageTable& images, const tinygltf::Value& obj, const char* key, ColorSpace space,
                       const std::string& who, float* scale = nullptr) {
    if (!obj.Has(key)) return {};
    const tinygltf::Value& t = obj.Get(key);
    const std::string w = who + " " + key;
    if (!t.IsObject()) ctx.fail(w + " is not a JSON object");
    if (!t.Has("index") || !t.Get("index").IsNumber()) ctx.fail(w + " has no texture index");
    const int index = ctx.to_index(t.Get("index"), w + " index");
    int texcoord = 0;
    if (t.Has("texCoord")) {
        if (!t.Get("texCoord").IsNumber()) ctx.fail(w + " texCoord is not a number");
        texcoord = ctx.to_index(t.Get("texCoord"), w + " texCoord");
    }
    if (scale) *scale = number_or(ctx, t, "scale", 1.0f, w);
    tinygltf::ExtensionMap exts;
    if (t.Has("extensions") && t.Get("extensions").IsObject()) {
        const tinygltf::Value& e = t.Get("extensions");
        for (const std::string& k : e.Keys()) exts[k] = e.Get(k);
    }
    return convert_texture(ctx, images, index, texcoord, exts, space, w);
}

// The KHR_materials_* extensions of one material (docs/material-extensions.md). Ranges are the
// extensions' schemas: ior 0 or >= 1, factors in [0, 1], specularColorFactor >= 0 (it may
// exceed 1; the product with f0 is clamped in the shader), thickness >= 0, attenuationDistance
// > 0, dispersion >= 0, the film's IOR >= 1 and its thicknesses >= 0, diffuseTransmissionFactor and
// diffuseTransmissionColorFactor in [0, 1] (the schema's bounds; a colour above 1 would transmit more
// light than arrives).
MaterialExtensions convert_extensions(const Context& ctx, ImageTable& images, const tinygltf::ExtensionMap& exts, const std::string& who) {
    MaterialExtensions e;
    constexpr float kInf = std::numeric_limits<float>::infinity();
    using enum ColorSpace;
    auto find = [&](const char* name) -> const tinygltf::Value* {
        auto it = exts.find(name);
        if (it == exts.end()) return nullptr;
        if (!it->second.IsObject()) ctx.fail(who + " " + name + " is not a JSON object");
        return &it->second;
    };
    if (const auto* v = find("KHR_materials_ior")) {
        const std::string w = who + " KHR_materials_ior";
        e.ior = ext_number(ctx, *v, "ior", 1.5f, 0.0f, kInf, w);
        if (e.ior > 0.0f && e.ior < 1.0f) ctx.fail(w + " ior is " + std::to_string(e.ior) + "; the extension requires 0 or a value >= 1");
        e.used |= MaterialExtensions::kIor;
    }
    if (const auto* v = find("KHR_materials_specular")) {
        const std::string w = who + " KHR_materials_specular";
        e.specular = ext_number(ctx, *v, "specularFactor", 1.0f, 0.0f, 1.0f, w);
        e.specular_color = ext_color(ctx, *v, "specularColorFactor", glm::vec3(1.0f), kInf, w);
        e.specular_tex = ext_texture(ctx, images, *v, "specularTexture", Linear, w);
        e.specular_color_tex = ext_texture(ctx, images, *v, "specularColorTexture", Srgb, w);
        e.used |= MaterialExtensions::kSpecular;
    }
    if (find("KHR_materials_unlit")) e.used |= MaterialExtensions::kUnlit;
    if (const auto* v = find("KHR_materials_clearcoat")) {
        const std::string w = who + " KHR_materials_clearcoat";
        e.clearcoat = ext_number(ctx, *v, "clearcoatFactor", 0.0f, 0.0f, 1.0f, w);
        e.clearcoat_roughness = ext_number(ctx, *v, "clearcoatRoughnessFactor", 0.0f, 0.0f, 1.0f, w);
        e.clearcoat_tex = ext_texture(ctx, images, *v, "clearcoatTexture", Linear, w);
        e.clearcoat_roughness_tex = ext_texture(ctx, images, *v, "clearcoatRoughnessTexture", Linear, w);
        e.clearcoat_normal_tex = ext_texture(ctx, images, *v, "clearcoatNormalTexture", Linear, w, &e.clearcoat_normal_scale);
        if (e.clearcoat > 0.0f) e.used |= MaterialExtensions::kClearcoat;  // factor 0 disables the layer
    }
    if (const auto* v = find("KHR_materials_sheen")) {
        const std::string w = who + " KHR_materials_sheen";
        e.sheen_color = ext_color(ctx, *v, "sheenColorFactor", glm::vec3(0.0f), 1.0f, w);
        e.sheen_roughness = ext_number(ctx, *v, "sheenRoughnessFactor", 0.0f, 0.0f, 1.0f, w);
        e.sheen_color_tex = ext_texture(ctx, images, *v, "sheenColorTexture", Srgb, w);
        e.sheen_roughness_tex = ext_texture(ctx, images, *v, "sheenRoughnessTexture", Linear, w);
        if (e.sheen_color != glm::vec3(0.0f)) e.used |= MaterialExtensions::kSheen;  // colour 0 disables the layer
    }
    if (const auto* v = find("KHR_materials_transmission")) {
        const std::string w = who + " KHR_materials_transmission";
        e.transmission = ext_number(ctx, *v, "transmissionFactor", 0.0f, 0.0f, 1.0f, w);
        e.transmission_tex = ext_texture(ctx, images, *v, "transmissionTexture", Linear, w);
        if (e.transmission > 0.0f) e.used |= MaterialExtensions::kTransmission;  // factor 0: opaque
    }
    if (const auto* v = find("KHR_materials_volume")) {
        const std::string w = who + " KHR_materials_volume";
        e.thickness = ext_number(ctx, *v, "thicknessFactor", 0.0f, 0.0f, kInf, w);
        e.thickness_tex = ext_texture(ctx, images, *v, "thicknessTexture", Linear, w);
        if (v->Has("attenuationDistance")) {
            e.attenuation_distance = ext_number(ctx, *v, "attenuationDistance", 0.0f, 0.0f, kInf, w);
            if (e.attenuation_distance <= 0.0f) ctx.fail(w + " attenuationDistance must be greater than 0");
            if (std::isinf(e.attenuation_distance)) e.attenuation_distance = 0.0f;  // the default: no attenuation
        }
        e.attenuation_color = ext_color(ctx, *v, "attenuationColor", glm::vec3(1.0f), 1.0f, w);
        // The volume is entered through KHR_materials_transmission or, as the diffuse
        // transmission text pairs them, through KHR_materials_diffuse_transmission's BTDF.
        const tinygltf::Value* dt = find("KHR_materials_diffuse_transmission");
        const bool diffuse_entry = dt && dt->IsObject() && dt->Has("diffuseTransmissionFactor") &&
                                   dt->Get("diffuseTransmissionFactor").IsNumber() &&
                                   dt->Get("diffuseTransmissionFactor").GetNumberAsDouble() > 0.0;
        if (!(e.used & MaterialExtensions::kTransmission) && !diffuse_entry) {
            ctx.warn(w + " has no effect without KHR_materials_transmission or KHR_materials_diffuse_transmission; ignored");
        } else if (e.thickness > 0.0f) {
            e.used |= MaterialExtensions::kVolume;  // thickness 0: thin-walled
        }
    }
    if (const auto* v = find("KHR_materials_dispersion")) {
        const std::string w = who + " KHR_materials_dispersion";
        e.dispersion = ext_number(ctx, *v, "dispersion", 0.0f, 0.0f, kInf, w);
        if (e.dispersion > 0.0f && (!(e.used & MaterialExtensions::kVolume) || !(e.used & MaterialExtensions::kTransmission))) {
            ctx.warn(w + " needs KHR_materials_volume with a thickness above 0 (a refracting volume); ignored");
        } else if (e.dispersion > 0.0f) {
            e.used |= MaterialExtensions::kDispersion;
        }
    }
    if (const auto* v = find("KHR_materials_iridescence")) {
        const std::string w = who + " KHR_materials_iridescence";
        e.iridescence = ext_number(ctx, *v, "iridescenceFactor", 0.0f, 0.0f, 1.0f, w);
        e.iridescence_tex = ext_texture(ctx, images, *v, "iridescenceTexture", Linear, w);
        e.iridescence_ior = ext_number(ctx, *v, "iridescenceIor", 1.3f, 1.0f, kInf, w);
        e.iridescence_thickness_min = ext_number(ctx, *v, "iridescenceThicknessMinimum", 100.0f, 0.0f, kInf, w);
        e.iridescence_thickness_max = ext_number(ctx, *v, "iridescenceThicknessMaximum", 400.0f, 0.0f, kInf, w);
        e.iridescence_thickness_tex = ext_texture(ctx, images, *v, "iridescenceThicknessTexture", Linear, w);
        if (e.iridescence > 0.0f) e.used |= MaterialExtensions::kIridescence;
    }
    if (const auto* v = find("KHR_materials_anisotropy")) {
        const std::string w = who + " KHR_materials_anisotropy";
        e.anisotropy = ext_number(ctx, *v, "anisotropyStrength", 0.0f, 0.0f, 1.0f, w);
        e.anisotropy_rotation = ext_number(ctx, *v, "anisotropyRotation", 0.0f, -kInf, kInf, w);
        e.anisotropy_tex = ext_texture(ctx, images, *v, "anisotropyTexture", Linear, w);
        if (e.anisotropy > 0.0f) e.used |= MaterialExtensions::kAnisotropy;
    }
    if (const auto* v = find("KHR_materials_diffuse_transmission")) {
        const std::string w = who + " KHR_materials_diffuse_transmission";
        e.diffuse_transmission = ext_number(ctx, *v, "diffuseTransmissionFactor", 0.0f, 0.0f, 1.0f, w);
        e.diffuse_transmission_tex = ext_texture(ctx, images, *v, "diffuseTransmissionTexture", Linear, w);
        e.diffuse_transmission_color = ext_color(ctx, *v, "diffuseTransmissionColorFactor", glm::vec3(1.0f), 1.0f, w);
        e.diffuse_transmission_color_tex = ext_texture(ctx, images, *v, "diffuseTransmissionColorTexture", Srgb, w);
        // Factor 0 is the core material (the text's mix with weight 0): no bit, no cost.
        if (e.diffuse_transmission > 0.0f) e.used |= MaterialExtensions::kDiffuseTransmission;
    }
    if (const auto* v = find("KHR_materials_volume_scatter")) {
        const std::string w = who + " KHR_materials_volume_scatter";
        // The text renamed the schema's `multiscatterColor` to `multiscatterColorFactor`;
        // files (and gltf-transform) use both, so both are read, but not together.
        const bool factor = v->Has("multiscatterColorFactor"), old_name = v->Has("multiscatterColor");
        if (factor && old_name) ctx.fail(w + " has both multiscatterColorFactor and multiscatterColor (the older name of the same field)");
        e.multiscatter_color = ext_color(ctx, *v, old_name ? "multiscatterColor" : "multiscatterColorFactor", glm::vec3(0.0f), 1.0f, w);
        e.multiscatter_color_tex = ext_texture(ctx, images, *v, "multiscatterColorTexture", Srgb, w);
        // The schema's closed range; the text's (-1, 1) excludes the delta phase functions at
        // +-1, which the sampler handles (every direction forward or backward).
        e.scatter_anisotropy = ext_number(ctx, *v, "scatterAnisotropy", 0.0f, -1.0f, 1.0f, w);
        if (!(e.used & MaterialExtensions::kVolume) || !(e.used & MaterialExtensions::kTransmission)) {
            // A volume entered through diffuse transmission only absorbs (not yet scattering).
            ctx.warn(w + " has no effect without KHR_materials_volume (a thickness above 0, with KHR_materials_transmission); ignored");
        } else if (e.multiscatter_color != glm::vec3(0.0f)) {
            // Multi-scatter albedo 0 maps to single-scatter albedo 0: the absorbing volume it extends.
            e.used |= MaterialExtensions::kVolumeScatter;
        }
    }
    if ((e.used & MaterialExtensions::kUnlit) && (e.used & ~MaterialExtensions::kUnlit)) {
        ctx.warn(who + " is KHR_materials_unlit and also uses a lit material extension; unlit wins, the others are ignored");
        e.used = MaterialExtensions::kUnlit;
    }
    return e;
}

// KHR_materials_pbrSpecularGlossiness as metallic-roughness, the lossless mapping the text of
// KHR_materials_specular gives ("Specular-glossiness materials"): every material is a dielectric
// (metallic 0) with ior 0, so f0 = 1 and F0 = specularColor = the specular colour; base colour =
// diffuse (factor, texture and its alpha unchanged); roughness = 1 - glossiness. The diffuse
// lobe of KHR_materials_specular is scaled by 1 - max(F), at normal incidence the extension's
// c_diff = diffuse * (1 - max(specular)). specularGlossinessTexture is sRGB RGB like
// specularColorTexture and is used as one; its A (glossiness) becomes a new roughness image.
void convert_specular_glossiness(const Context& ctx, ImageTable& images, const tinygltf::Value& v, Material& mat, const std::string& who) {
    const std::string w = who + " KHR_materials_pbrSpecularGlossiness";
    if (!v.IsObject()) ctx.fail(w + " is not a JSON object");
    glm::vec4 diffuse(1.0f);
    if (v.Has("diffuseFactor")) {
        const tinygltf::Value& d = v.Get("diffuseFactor");
        if (!d.IsArray() || d.ArrayLen() != 4) ctx.fail(w + " diffuseFactor must be an array of 4 numbers");
        for (int c = 0; c < 4; ++c) {
            if (!d.Get(c).IsNumber()) ctx.fail(w + " diffuseFactor[" + std::to_string(c) + "] is not a number");
            diffuse[c] = ctx.to_float(d.Get(c).GetNumberAsDouble(), w + " diffuseFactor");
            if (diffuse[c] < 0.0f || diffuse[c] > 1.0f) {
                ctx.fail(w + " diffuseFactor[" + std::to_string(c) + "] is " + std::to_string(diffuse[c]) +
                         "; the extension requires [0, 1]");
            }
        }
    }
    const glm::vec3 specular = ext_color(ctx, v, "specularFactor", glm::vec3(1.0f), 1.0f, w);
    const float glossiness = ext_number(ctx, v, "glossinessFactor", 1.0f, 0.0f, 1.0f, w);
    mat.base_color_factor = diffuse;
    mat.base_color = ext_texture(ctx, images, v, "diffuseTexture", ColorSpace::Srgb, w);
    mat.metallic = 0.0f;
    mat.roughness = 1.0f - glossiness;
    mat.metallic_roughness = {};
    MaterialExtensions& e = mat.ext;
    if (e.used & (MaterialExtensions::kSpecular | MaterialExtensions::kIor)) {
        ctx.warn(w + " replaces the material's KHR_materials_specular / KHR_materials_ior (the texts exclude using both)");
    }
    e.ior = 0.0f;
    e.specular = 1.0f;
    e.specular_tex = {};
    e.specular_color = specular;
    e.specular_color_tex = ext_texture(ctx, images, v, "specularGlossinessTexture", ColorSpace::Srgb, w);
    if (e.specular_color_tex.valid()) {
        const int texture = ctx.to_index(v.Get("specularGlossinessTexture").Get("index"), w);
        const int source = texture_source(ctx, ctx.model->textures[size_t(texture)], texture, w + " specularGlossinessTexture");
        mat.metallic_roughness = e.specular_color_tex;
        mat.metallic_roughness.image = images.roughness_from_glossiness(source, glossiness);
        mat.roughness = 1.0f;  // folded into the image
    }
    if (!(e.used & MaterialExtensions::kUnlit)) e.used |= MaterialExtensions::kIor | MaterialExtensions::kSpecular;
}

}  // namespace

void convert_materials(const Context& ctx) {
    const tinygltf::Model& m = *ctx.model;
    Scene& scene = *ctx.scene;
    for (size_t i = 0; i < m.samplers.size(); ++i) {
        scene.samplers.push_back(convert_sampler(ctx, m.samplers[i], int(i)));
    }
    ImageTable images(ctx);
    // One allocation (a Material is about 1 KiB with its extension slots): growing the vector
    // copied 100,000 of them about 17 times over. Charged first with what the renderer makes of
    // each (render_cost in scene.h), the default material included.
    namespace rc = render_cost;
    const uint64_t per = sizeof(Material) + rc::kMaterialRecords + rc::kMaterialTextureSlots * rc::kTextureDescriptor;
    ctx.charge((m.materials.size() + 1) * per, "the materials: " + std::to_string(m.materials.size() + 1) +
                                                   " (the default one included) of " + std::to_string(per) +
                                                   " bytes (the scene's, the renderer's records and texture descriptors)");
    scene.materials.reserve(m.materials.size());
    for (size_t i = 0; i < m.materials.size(); ++i) {
        const tinygltf::Material& src = m.materials[i];
        const std::string who = label("material", int(i), src.name);
        const auto& pbr = src.pbrMetallicRoughness;
        Material mat;
        mat.name = src.name;
        mat.base_color_factor = vec_or(ctx, pbr.baseColorFactor, 4, glm::vec4(1.0f), who + " baseColorFactor");
        mat.metallic = ctx.to_float(pbr.metallicFactor, who + " metallicFactor");
        mat.roughness = ctx.to_float(pbr.roughnessFactor, who + " roughnessFactor");
        mat.emissive = glm::vec3(vec_or(ctx, src.emissiveFactor, 3, glm::vec4(0.0f), who + " emissiveFactor"));
        mat.normal_scale = ctx.to_float(src.normalTexture.scale, who + " normalTexture.scale");
        mat.occlusion_strength = ctx.to_float(src.occlusionTexture.strength, who + " occlusionTexture.strength");
        mat.alpha_cutoff = ctx.to_float(src.alphaCutoff, who + " alphaCutoff");
        mat.double_sided = src.doubleSided;
        if (src.alphaMode.empty() || src.alphaMode == "OPAQUE") {
            mat.alpha_mode = AlphaMode::Opaque;
        } else if (src.alphaMode == "MASK") {
            mat.alpha_mode = AlphaMode::Mask;
        } else if (src.alphaMode == "BLEND") {
            mat.alpha_mode = AlphaMode::Blend;
        } else {
            ctx.fail(who + " has alphaMode '" + src.alphaMode + "'; OPAQUE, MASK or BLEND are required");
        }
        if (auto it = src.extensions.find("KHR_materials_emissive_strength"); it != src.extensions.end()) {
            mat.emissive_strength = number_or(ctx, it->second, "emissiveStrength", 1.0f, who + " KHR_materials_emissive_strength");
            if (mat.emissive_strength < 0.0f) ctx.fail(who + " has a negative emissiveStrength");
        }
        mat.ext = convert_extensions(ctx, images, src.extensions, who);
        if (auto sg = src.extensions.find("KHR_materials_pbrSpecularGlossiness"); sg != src.extensions.end()) {
            // The text: a client that supports it renders it, not the metallic-roughness fallback.
            convert_specular_glossiness(ctx, images, sg->second, mat, who);
        } else {
            mat.base_color = convert_texture(ctx, images, pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord,
                                             pbr.baseColorTexture.extensions, ColorSpace::Srgb, who + " baseColorTexture");
            mat.metallic_roughness =
                convert_texture(ctx, images, pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord,
                                pbr.metallicRoughnessTexture.extensions, ColorSpace::Linear, who + " metallicRoughnessTexture");
        }
        mat.normal = convert_texture(ctx, images, src.normalTexture.index, src.normalTexture.texCoord, src.normalTexture.extensions,
                                     ColorSpace::Linear, who + " normalTexture");
        mat.occlusion = convert_texture(ctx, images, src.occlusionTexture.index, src.occlusionTexture.texCoord,
                                        src.occlusionTexture.extensions, ColorSpace::Linear, who + " occlusionTexture");
        mat.emissive_tex = convert_texture(ctx, images, src.emissiveTexture.index, src.emissiveTexture.texCoord,
                                           src.emissiveTexture.extensions, ColorSpace::Srgb, who + " emissiveTexture");
        scene.materials.push_back(std::move(mat));
    }
    for (size_t i = 0; i < m.images.size(); ++i) {
        if (!images.used(int(i))) {
            ctx.warn(label("image", int(i), m.images[i].name) + " is not used by any material and was not loaded");
        }
    }
}

}  // namespace hm::scene::gltf_detail

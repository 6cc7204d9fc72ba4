// The demo and stress scenes, with their procedural textures.
#include "hm/scene/builtin_scenes.h"

#include "hm/scene/animation.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "hm/scene/animation.h"
#include "hm/scene/geometry.h"

namespace hm::scene {
namespace {

constexpr uint32_t kTextureSize = 256;
constexpr uint32_t kCheckerCells = 8;
constexpr float kSunIlluminanceLux = 3.0f;  // the renderer's exposure is tuned for ~3 lux
constexpr float kSphereRadius = 0.8f;
constexpr float kSphereSpacing = 2.2f;

Image make_rgba8(uint32_t w, uint32_t h, ColorSpace space, const char* source) {
    Image img;
    img.width = w;
    img.height = h;
    img.color_space = space;
    img.source = source;
    img.rgba8.resize(size_t(w) * h * 4);
    return img;
}

void put(Image& img, uint32_t x, uint32_t y, glm::vec4 v) {
    const size_t i = (size_t(y) * img.width + x) * 4;
    for (int c = 0; c < 4; ++c) {
        img.rgba8[i + size_t(c)] = uint8_t(std::lround(std::clamp(v[c], 0.0f, 1.0f) * 255.0f));
    }
}

Image checker_image() {
    Image img = make_rgba8(kTextureSize, kTextureSize, ColorSpace::Srgb, "procedural checker");
    img.channels = 3;
    const uint32_t cell = kTextureSize / kCheckerCells;
    for (uint32_t y = 0; y < kTextureSize; ++y) {
        for (uint32_t x = 0; x < kTextureSize; ++x) {
            const bool light = ((x / cell) + (y / cell)) % 2 == 0;
            put(img, x, y, light ? glm::vec4(0.9f, 0.9f, 0.85f, 1.0f) : glm::vec4(0.15f, 0.3f, 0.6f, 1.0f));
        }
    }
    return img;
}

// Tangent-space normals of a field of round bumps, one per checker cell. The height gradient
// is analytic; tangent-space +Y points up the image, i.e. against glTF's v, hence the sign.
Image bump_normal_image() {
    Image img = make_rgba8(kTextureSize, kTextureSize, ColorSpace::Linear, "procedural bump normals");
    img.channels = 3;
    const float cell = float(kTextureSize) / float(kCheckerCells);
    constexpr float kBumpStrength = 2.0f;
    for (uint32_t y = 0; y < kTextureSize; ++y) {
        for (uint32_t x = 0; x < kTextureSize; ++x) {
            // Position inside the cell in [-1, 1]; height = cos^2 of the radius inside the disc.
            const float cx = std::fmod(float(x) + 0.5f, cell) / cell * 2.0f - 1.0f;
            const float cy = std::fmod(float(y) + 0.5f, cell) / cell * 2.0f - 1.0f;
            const float r = std::sqrt(cx * cx + cy * cy);
            float dh_du = 0.0f, dh_dv = 0.0f;
            if (r < 1.0f && r > 0.0f) {
                const float dh_dr = -glm::pi<float>() * std::sin(glm::pi<float>() * r) * 0.5f;
                dh_du = dh_dr * cx / r;
                dh_dv = dh_dr * cy / r;
            }
            const glm::vec3 n = glm::normalize(
                glm::vec3(-dh_du * kBumpStrength / kCheckerCells * 4.0f, dh_dv * kBumpStrength / kCheckerCells * 4.0f, 1.0f));
            put(img, x, y, glm::vec4(n * 0.5f + 0.5f, 1.0f));
        }
    }
    return img;
}

// A grille of round holes: alpha 0 inside the holes, 1 elsewhere; colour a warm orange.
Image cutout_image() {
    Image img = make_rgba8(kTextureSize, kTextureSize, ColorSpace::Srgb, "procedural cut-out");
    const float cell = float(kTextureSize) / 4.0f;
    for (uint32_t y = 0; y < kTextureSize; ++y) {
        for (uint32_t x = 0; x < kTextureSize; ++x) {
            const float cx = std::fmod(float(x) + 0.5f, cell) / cell - 0.5f;
            const float cy = std::fmod(float(y) + 0.5f, cell) / cell - 0.5f;
            const bool hole = cx * cx + cy * cy < 0.35f * 0.35f;
            put(img, x, y, glm::vec4(0.95f, 0.55f, 0.2f, hole ? 0.0f : 1.0f));
        }
    }
    return img;
}

Camera look_at_camera(const char* name, glm::vec3 eye, glm::vec3 target, float zfar) {
    Camera cam;
    cam.name = name;
    cam.perspective = true;
    cam.yfov = glm::radians(45.0f);
    cam.znear = 0.1f;
    cam.zfar = zfar;
    cam.world = glm::inverse(glm::lookAt(eye, target, glm::vec3(0.0f, 1.0f, 0.0f)));
    return cam;
}

int add_mesh(Scene& scene, std::string name, Primitive primitive, int material) {
    primitive.material = material;
    Mesh mesh;
    mesh.name = std::move(name);
    mesh.primitives.push_back(std::move(primitive));
    scene.meshes.push_back(std::move(mesh));
    return int(scene.meshes.size()) - 1;
}

int add_material(Scene& scene, Material material) {
    scene.materials.push_back(std::move(material));
    return int(scene.materials.size()) - 1;
}

}  // namespace

Scene make_skinned_scene(uint32_t instance_count, uint32_t rings, uint32_t segments) {
    Scene scene;
    scene.name = "skinned";
    constexpr float kRadius = 0.2f, kLength = 2.0f, kSpacing = 1.5f;
    Material tube;
    tube.name = "tube";
    tube.base_color_factor = {0.8f, 0.35f, 0.2f, 1.0f};
    tube.metallic = 0.0f;
    tube.roughness = 0.5f;
    const int tube_mat = add_material(scene, tube);
    Primitive p;
    for (uint32_t r = 0; r <= rings; ++r) {
        const float y = kLength * float(r) / float(rings);
        // Elbow weight: 0 below 3/8 of the length, 1 above 5/8, linear between.
        const float w1 = std::clamp((y / kLength - 0.375f) / 0.25f, 0.0f, 1.0f);
        for (uint32_t a = 0; a <= segments; ++a) {
            const float phi = 2.0f * glm::pi<float>() * float(a) / float(segments);
            Vertex v;
            v.normal = {std::cos(phi), 0.0f, std::sin(phi)};
            v.position = {kRadius * v.normal.x, y, kRadius * v.normal.z};
            v.uv0 = {float(a) / float(segments), float(r) / float(rings)};
            p.vertices.push_back(v);
            p.joints0.push_back({0, 1, 0, 0});
            p.weights0.push_back({1.0f - w1, w1, 0.0f, 0.0f});
        }
    }
    for (uint32_t r = 0; r < rings; ++r)
        for (uint32_t a = 0; a < segments; ++a) {
            const uint32_t i = r * (segments + 1) + a, up = i + segments + 1;
            p.indices.insert(p.indices.end(), {i, up, i + 1, i + 1, up, up + 1});
        }
    compute_primitive_bounds(p);
    const int mesh = add_mesh(scene, "tube", std::move(p), tube_mat);

    Animation bend;
    bend.name = "bend";
    AnimationSampler sampler;
    sampler.input = {0.0f, 1.0f, 2.0f};
    const float h = std::sqrt(0.5f);
    sampler.output = {0, 0, 0, 1, 0, 0, h, h, 0, 0, 0, 1};  // x, y, z, w: identity, 90 degrees about +Z, identity
    sampler.components = 4;
    bend.samplers.push_back(sampler);
    bend.end = 2.0f;
    const uint32_t columns = std::max(1u, uint32_t(std::ceil(std::sqrt(double(instance_count)))));
    const float half = float(columns - 1) * kSpacing * 0.5f;
    for (uint32_t i = 0; i < instance_count; ++i) {
        const int base = int(scene.nodes.size());
        Node body, root, elbow;
        body.mesh = mesh;
        body.skin = int(scene.skins.size());
        root.translation = {float(i % columns) * kSpacing - half, 0.0f, float(i / columns) * kSpacing - half};
        root.children = {base + 2};
        elbow.parent = base + 1;
        elbow.translation = {0.0f, kLength * 0.5f, 0.0f};
        scene.nodes.insert(scene.nodes.end(), {body, root, elbow});
        Skin skin;
        skin.joints = {base + 1, base + 2};
        // The tube is modelled at the origin: the bind pose's joints sit at the origin and at the
        // elbow, so at rest each tube stands at its root's place on the grid.
        skin.inverse_bind = {glm::mat4(1.0f), glm::translate(glm::mat4(1.0f), -elbow.translation)};
        scene.skins.push_back(skin);
        scene.instances.push_back(Instance{mesh, glm::mat4(1.0f), base, body.skin, {}});
        bend.channels.push_back({0, base + 2, AnimationPath::Rotation});
    }
    scene.animations.push_back(std::move(bend));
    Material ground;
    ground.name = "ground";
    ground.base_color_factor = {0.5f, 0.5f, 0.5f, 1.0f};
    ground.metallic = 0.0f;
    const float extent = float(columns) * kSpacing + 2.0f;
    const int plane = add_mesh(scene, "ground", make_plane(glm::vec2(extent, extent)), add_material(scene, ground));
    scene.instances.push_back(Instance{plane, glm::mat4(1.0f)});
    scene.directional_lights.push_back({.direction = glm::normalize(glm::vec3(-0.4f, -1.0f, -0.3f)), .intensity = 3.0f});
    evaluate(scene, -1, 0.0f);
    compute_bounds(scene);
    return scene;
}

Scene make_demo_scene() {
    Scene scene;
    scene.name = "demo";

    // Sphere grid: roughness along +x, metallic along +z, both 0..1 inclusive. Each sphere gets
    // its own material, so each needs its own mesh (materials live on primitives); they share
    // one tessellation.
    const Primitive sphere = make_uv_sphere(kSphereRadius, 48, 24);
    const float half = (kDemoSphereGrid - 1) * kSphereSpacing * 0.5f;
    for (int mi = 0; mi < kDemoSphereGrid; ++mi) {
        for (int ri = 0; ri < kDemoSphereGrid; ++ri) {
            Material m;
            const float roughness = float(ri) / float(kDemoSphereGrid - 1);
            const float metallic = float(mi) / float(kDemoSphereGrid - 1);
            m.name = "sphere roughness " + std::to_string(roughness).substr(0, 4) + " metallic " + std::to_string(metallic).substr(0, 4);
            m.base_color_factor = glm::vec4(0.9f, 0.35f, 0.25f, 1.0f);
            m.roughness = roughness;
            m.metallic = metallic;
            const int mat = add_material(scene, m);
            const int mesh = add_mesh(scene, m.name, sphere, mat);
            const glm::vec3 pos(float(ri) * kSphereSpacing - half, kSphereRadius, float(mi) * kSphereSpacing - half - 2.0f);
            scene.instances.push_back({mesh, glm::translate(glm::mat4(1.0f), pos)});
        }
    }

    // Textured, normal-mapped torus: exercises sRGB decoding, tangents and the normal map path.
    scene.images.push_back(checker_image());
    scene.images.push_back(bump_normal_image());
    scene.samplers.push_back(SamplerInfo{});
    {
        Material m;
        m.name = "checker torus";
        m.roughness = 0.45f;
        m.metallic = 0.0f;
        m.base_color = TextureRef{.image = 0, .sampler = 0, .texcoord = 0, .transform = {}};
        m.base_color.transform.scale = glm::vec2(4.0f, 1.0f);  // the torus is 4x longer than round
        m.normal = m.base_color;
        m.normal.image = 1;
        const int mat = add_material(scene, m);
        const int mesh = add_mesh(scene, m.name, make_torus(1.2f, 0.45f, 96, 48), mat);
        const glm::mat4 world =
            glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(-8.0f, 1.65f, 3.0f)), glm::radians(70.0f), glm::vec3(1.0f, 0.0f, 0.0f));
        scene.instances.push_back({mesh, world});
    }

    // Alpha-masked cut-out: double-sided so the holes read from both sides and in shadows.
    scene.images.push_back(cutout_image());
    {
        Material m;
        m.name = "cut-out grille";
        m.roughness = 0.6f;
        m.metallic = 0.0f;
        m.alpha_mode = AlphaMode::Mask;
        m.alpha_cutoff = 0.5f;
        m.double_sided = true;
        m.base_color = TextureRef{.image = 2, .sampler = 0, .texcoord = 0, .transform = {}};
        const int mat = add_material(scene, m);
        const int mesh = add_mesh(scene, m.name, make_plane(glm::vec2(3.0f, 3.0f)), mat);
        // The plane faces +Y; +90 degrees about X stands it up facing +Z with v running down.
        const glm::mat4 world =
            glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(8.0f, 1.6f, 3.0f)), glm::radians(90.0f), glm::vec3(1.0f, 0.0f, 0.0f));
        scene.instances.push_back({mesh, world});
    }

    {
        Material m;
        m.name = "ground";
        m.base_color_factor = glm::vec4(0.5f, 0.5f, 0.5f, 1.0f);
        m.roughness = 0.85f;
        m.metallic = 0.0f;
        const int mat = add_material(scene, m);
        const int mesh = add_mesh(scene, m.name, make_plane(glm::vec2(40.0f, 40.0f), 4, 10.0f), mat);
        scene.instances.push_back({mesh, glm::mat4(1.0f)});
    }

    // Tilted so shadows fall visibly across the ground and the grid.
    scene.directional_lights.push_back(DirectionalLight{.direction = glm::normalize(glm::vec3(-0.45f, -1.0f, -0.35f)),
                                                        .color = glm::vec3(1.0f, 0.96f, 0.9f),
                                                        .intensity = kSunIlluminanceLux,
                                                        .casts_shadows = true});
    scene.cameras.push_back(look_at_camera("demo camera", glm::vec3(0.0f, 8.0f, 17.0f), glm::vec3(0.0f, 0.5f, 0.0f), 200.0f));
    compute_bounds(scene);
    return scene;
}

Scene make_punctual_demo_scene() {
    Scene scene = make_demo_scene();
    scene.name = "demo-lights";
    scene.directional_lights.clear();
    const auto point = [&](glm::vec3 p, glm::vec3 color, float candela, float range) {
        PunctualLight l;
        l.name = "point " + std::to_string(scene.punctual_lights.size());
        l.position = p;
        l.color = color;
        l.intensity = candela;
        l.range = range;
        scene.punctual_lights.push_back(l);
    };
    point({-3.5f, 2.5f, -2.0f}, {1.0f, 0.55f, 0.3f}, 25.0f, 12.0f);
    point({0.0f, 3.0f, -4.0f}, {0.4f, 0.7f, 1.0f}, 25.0f, 12.0f);
    point({3.5f, 2.5f, -1.0f}, {0.9f, 1.0f, 0.6f}, 25.0f, 0.0f);
    const auto spot = [&](glm::vec3 p, glm::vec3 target, glm::vec3 color, float candela) {
        PunctualLight l;
        l.name = "spot " + std::to_string(scene.punctual_lights.size());
        l.type = PunctualLightType::Spot;
        l.position = p;
        l.direction = glm::normalize(target - p);
        l.color = color;
        l.intensity = candela;
        l.range = 20.0f;
        l.inner_cone = 0.25f;
        l.outer_cone = 0.45f;
        scene.punctual_lights.push_back(l);
    };
    spot({-8.0f, 7.0f, 7.0f}, {-8.0f, 1.65f, 3.0f}, {1.0f, 0.9f, 0.8f}, 150.0f);
    spot({8.0f, 6.0f, 8.0f}, {8.0f, 1.0f, 3.0f}, {0.8f, 0.9f, 1.0f}, 150.0f);
    return scene;
}

void add_light_grid(Scene& scene, uint32_t count) {
    if (count == 0) return;
    const glm::vec3 lo = scene.bounds_min, hi = scene.bounds_max;
    const uint32_t side = std::max<uint32_t>(1, uint32_t(std::ceil(std::sqrt(double(count)))));
    const glm::vec2 extent = glm::max(glm::vec2(hi.x - lo.x, hi.z - lo.z), glm::vec2(1e-3f));
    const float spacing = std::max(extent.x, extent.y) / float(side);
    const glm::vec3 palette[4] = {{1.0f, 0.6f, 0.35f}, {0.45f, 0.7f, 1.0f}, {1.0f, 0.95f, 0.8f}, {0.6f, 1.0f, 0.6f}};
    // Height h over the ground: where lights are closer together than h, each point of the
    // ground sees about (h / spacing)^2 of them, so the intensity scales by (spacing / h)^2.
    const float height = 2.4f * kSphereRadius;
    const float candela = 8.0f * std::min(1.0f, (spacing * spacing) / (height * height));
    for (uint32_t i = 0; i < count; ++i) {
        PunctualLight l;
        l.name = "grid light " + std::to_string(i);
        l.position = glm::vec3(lo.x + (float(i % side) + 0.5f) * spacing, lo.y + height, lo.z + (float(i / side) + 0.5f) * spacing);
        l.color = palette[i % 4];
        l.intensity = candela;
        l.range = 2.0f * spacing;
        if (i % 4 == 3) {
            l.type = PunctualLightType::Spot;
            l.direction = glm::vec3(0.0f, -1.0f, 0.0f);
            l.inner_cone = 0.4f;
            l.outer_cone = 0.7f;
        }
        scene.punctual_lights.push_back(l);
    }
}

Scene make_stress_scene(uint32_t instance_count, uint32_t triangles_per_instance) {
    Scene scene;
    scene.name = "stress " + std::to_string(instance_count) + " x " + std::to_string(triangles_per_instance);
    uint32_t segments = 0, rings = 0;
    uv_sphere_resolution_for(triangles_per_instance, segments, rings);
    const Primitive sphere = make_uv_sphere(kSphereRadius, segments, rings);

    Material a;
    a.name = "stress dielectric";
    a.base_color_factor = glm::vec4(0.2f, 0.5f, 0.9f, 1.0f);
    a.metallic = 0.0f;
    a.roughness = 0.5f;
    Material b;
    b.name = "stress metal";
    b.base_color_factor = glm::vec4(0.95f, 0.8f, 0.4f, 1.0f);
    b.metallic = 1.0f;
    b.roughness = 0.3f;
    const int mesh_a = add_mesh(scene, a.name, sphere, add_material(scene, a));
    const int mesh_b = add_mesh(scene, b.name, sphere, add_material(scene, b));

    const uint32_t side = std::max<uint32_t>(1, uint32_t(std::ceil(std::sqrt(double(instance_count)))));
    const float spacing = kSphereRadius * 2.5f;
    const float half = float(side - 1) * spacing * 0.5f;
    scene.instances.reserve(instance_count);
    for (uint32_t i = 0; i < instance_count; ++i) {
        const glm::vec3 pos(float(i % side) * spacing - half, kSphereRadius, float(i / side) * spacing - half);
        scene.instances.push_back({(i % 2) ? mesh_b : mesh_a, glm::translate(glm::mat4(1.0f), pos)});
    }
    scene.directional_lights.push_back(DirectionalLight{.direction = glm::normalize(glm::vec3(-0.3f, -1.0f, -0.5f)),
                                                        .color = glm::vec3(1.0f),
                                                        .intensity = kSunIlluminanceLux,
                                                        .casts_shadows = true});
    const float extent = std::max(half, 2.0f);
    scene.cameras.push_back(
        look_at_camera("stress camera", glm::vec3(0.0f, extent * 1.2f, extent * 2.0f), glm::vec3(0.0f), extent * 10.0f));
    compute_bounds(scene);
    return scene;
}

namespace {

// An environment of w x h RGBA32F texels, all zero, named `name`.
Environment blank_environment(const std::string& name, uint32_t w, uint32_t h) {
    Environment env;
    env.path = name;
    env.equirect.width = w;
    env.equirect.height = h;
    env.equirect.hdr = true;
    env.equirect.source = name;
    env.equirect.rgba32f.resize(size_t(w) * h * 4);
    return env;
}

}  // namespace

Environment make_synthetic_sky(float uniform) {
    Environment env = blank_environment(uniform >= 0 ? "uniform" : "synthetic sky", 64, 32);
    auto& img = env.equirect;
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x) {
            float* p = &img.rgba32f[(size_t(y) * img.width + x) * 4];
            if (uniform >= 0) {
                p[0] = p[1] = p[2] = uniform;
            } else {
                const float up = 1.0f - float(y) / img.height;  // row 0 = up
                const bool sun = (x == 40 || x == 41) && (y == 8 || y == 9);
                p[0] = 0.2f + 0.6f * up + (sun ? 40.0f : 0.0f);
                p[1] = 0.25f + 0.7f * up + (sun ? 38.0f : 0.0f);
                p[2] = 0.3f + 1.2f * up + (sun ? 30.0f : 0.0f);
            }
            p[3] = 1.0f;
        }
    return env;
}

Environment make_neutral_environment() {
    Environment env = blank_environment("built-in neutral environment", 256, 128);
    env.visible = false;
    auto& img = env.equirect;
    // A panel: a rectangle in (azimuth, elevation), degrees, with its radiance. Azimuth 0 is the
    // equirect's centre column; elevation 90 is straight up.
    struct Panel {
        float az0, az1, el0, el1, radiance;
    };
    constexpr Panel kPanels[] = {
        {20.0f, 60.0f, 35.0f, 65.0f, 12.0f},    // key, above front-right
        {-70.0f, -35.0f, 10.0f, 40.0f, 6.0f},   // fill, front-left
        {160.0f, 200.0f, 25.0f, 55.0f, 8.0f},   // rim, behind
        {95.0f, 105.0f, -5.0f, 45.0f, 4.0f},    // strip, right
        {-105.0f, -95.0f, -5.0f, 45.0f, 4.0f},  // strip, left
    };
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x) {
            const float el = 90.0f - 180.0f * (float(y) + 0.5f) / float(img.height);  // row 0 = up
            const float az = 360.0f * (float(x) + 0.5f) / float(img.width) - 180.0f;
            // Floor below the horizon, walls brightening toward the ceiling above it.
            float L = el < -10.0f ? 0.2f : (el < 60.0f ? 0.5f + 0.1f * std::max(el, 0.0f) / 60.0f : 0.8f);
            for (const Panel& p : kPanels) {
                const float a = az < p.az0 - 180.0f ? az + 360.0f : az;  // the rim panel straddles +-180
                if (a >= p.az0 && a <= p.az1 && el >= p.el0 && el <= p.el1) L = p.radiance;
            }
            float* t = &img.rgba32f[(size_t(y) * img.width + x) * 4];
            t[0] = t[1] = t[2] = L;
            t[3] = 1.0f;
        }
    return env;
}

}  // namespace hm::scene

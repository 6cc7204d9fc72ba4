// The on-disk pipeline cache (rhi::DeviceDesc::pipeline_cache_dir, docs/pipeline-cache.md) on
// every device: a warm cache gives the image of a cold one; corrupt, truncated and foreign
// files, and driver data the driver would refuse, are each ignored with a warning (or, for a
// GL binary the driver itself refuses, compiled from source) and the results stay right;
// concurrent writers leave a valid file. Every device here caches into a TempDir: the suite
// never touches the user's cache (the harness's devices have the cache off).
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "gl_program_cache.h"
#ifdef HM_HAVE_WEBGPU
#include "webgpu_pipeline_cache.h"
#endif
#include "harness.h"
#include "hm/rhi/pipeline_cache.h"
#include "hm/rhi/shader_compiler.h"
#include "hm/scene/builtin_scenes.h"
#include "render_scene.h"

namespace {
using namespace hm;

// As test::make_device, with the cache in `dir`.
std::unique_ptr<rhi::Device> cached_device(const std::filesystem::path& dir) {
    const test::BackendConfig& cfg = test::backend_under_test();
    rhi::DeviceDesc desc;
    desc.backend = cfg.backend;
    desc.gl_context = cfg.gl_context;
    desc.adapter = cfg.adapter;
    const char* env = std::getenv("HM_TEST_VALIDATION");
    const std::string mode = env ? env : "1";
    desc.validation = mode == "1" || (mode == "gl-only" && cfg.backend == rhi::Backend::GL);
    desc.pipeline_cache_dir = dir.string();
    return rhi::create_device(desc);
}

constexpr uint32_t kCount = 256;

// A compute pipeline per `k` (its SPIR-V, and so its GLSL, differ with k): v[i] = i * k + 7.
std::vector<uint32_t> run_probe(rhi::Device& d, uint32_t k) {
    const std::string source =
        "#version 460\nlayout(local_size_x = 64) in;\nlayout(set = 0, binding = 0, std430) buffer Out { uint v[]; } o;\n"
        "void main() { uint i = gl_GlobalInvocationID.x; o.v[i] = i * " +
        std::to_string(k) + "u + 7u; }\n";
    const std::string name = "cache_probe_" + std::to_string(k) + ".comp";
    const rhi::CompileResult spirv = rhi::compile_glsl_source(source, rhi::kStageCompute, name, {});
    REQUIRE(spirv.ok());
    auto shader = d.create_shader({.stage = rhi::kStageCompute, .spirv = spirv.spirv, .name = name});
    auto layout = d.create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute}}, .name = "probe"});
    auto pipeline = d.create_compute_pipeline({.compute = shader.get(), .layout = {.groups = {layout.get()}}, .name = name});
    auto buffer = d.create_buffer({.size = kCount * sizeof(uint32_t), .usage = rhi::kBufferStorage, .name = "probe out"});
    auto group = d.create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .buffer = buffer.get()}}, .name = "probe"});
    auto cmd = d.begin_commands();
    cmd->begin_compute_pass({.name = "probe"});
    cmd->set_pipeline(*pipeline);
    cmd->set_bind_group(0, *group);
    cmd->dispatch(kCount / 64);
    cmd->end_compute_pass();
    d.submit(*cmd);
    const std::vector<std::byte> bytes = d.read_buffer(*buffer);
    std::vector<uint32_t> out(kCount);
    std::memcpy(out.data(), bytes.data(), kCount * sizeof(uint32_t));
    return out;
}

void require_probe(rhi::Device& d, uint32_t k) {
    const std::vector<uint32_t> v = run_probe(d, k);
    for (uint32_t i = 0; i < kCount; ++i) REQUIRE(v[i] == i * k + 7u);
}

std::vector<std::byte> read_file(const std::string& path) {
    const std::vector<uint8_t> b = test::read_bytes(path);
    return {reinterpret_cast<const std::byte*>(b.data()), reinterpret_cast<const std::byte*>(b.data()) + b.size()};
}

void write_file(const std::string& path, const std::vector<std::byte>& bytes) {
    const auto* p = reinterpret_cast<const uint8_t*>(bytes.data());
    test::write_bytes(path, std::vector<uint8_t>(p, p + bytes.size()));
}

// The identity a cache file's header names (the file's own claim, checked by the device).
std::string stored_identity(const std::vector<std::byte>& file) {
    REQUIRE(file.size() >= rhi::kPipelineCacheHeaderBytes);
    uint32_t length = 0;
    std::memcpy(&length, file.data() + 12, sizeof length);
    REQUIRE(file.size() >= rhi::kPipelineCacheHeaderBytes + length);
    return std::string(reinterpret_cast<const char*>(file.data()) + rhi::kPipelineCacheHeaderBytes, length);
}

// Makes a cold cache with probe 3 in `dir`; returns its path.
std::string make_cache(const std::filesystem::path& dir) {
    auto d = cached_device(dir);
    const rhi::PipelineCacheStatus status = d->info().pipeline_cache;
    INFO(status.note);
    REQUIRE_FALSE(status.path.empty());  // the cache is on for this device (a driver without it fails here, saying why)
    CHECK_FALSE(status.loaded);
    require_probe(*d, 3);
    test::require_no_messages(*d, "cold cache");
    d.reset();
    REQUIRE(std::filesystem::exists(status.path));
    return status.path;
}

// A device over the damaged file at `path`: exactly one warning, naming the file and `what`,
// the cache not loaded, the probe right; the file is replaced by a valid one at exit.
void require_ignored(const std::filesystem::path& dir, const std::string& path, const std::string& what) {
    {
        auto d = cached_device(dir);
        CHECK_FALSE(d->info().pipeline_cache.loaded);
        const test::SortedMessages m = test::sort_messages(d->take_messages());
        REQUIRE(m.failures.size() == 1);
        CHECK(m.failures[0].severity == rhi::MessageSeverity::Warning);
        CHECK_THAT(m.failures[0].text, Catch::Contains(path) && Catch::Contains(what));
        require_probe(*d, 3);
        test::require_no_messages(*d, "after the ignored cache");
    }
    auto d = cached_device(dir);
    CHECK(d->info().pipeline_cache.loaded);
    test::require_no_messages(*d, "the replaced cache");
}

}  // namespace

TEST_CASE("pipeline cache: a warm cache renders the cold cache's image, and the file is this device's", "[pipeline-cache]") {
    test::TempDir dir("pcache-warm");
    const scene::Scene s = scene::make_demo_scene();
    renderer::RenderSettings settings;
    settings.ao.enabled = false;
    test::Image cold, warm;
    std::string path;
    {
        auto d = cached_device(dir.path());
        path = d->info().pipeline_cache.path;
        INFO(d->info().pipeline_cache.note);
        REQUIRE_FALSE(path.empty());
        CHECK(std::filesystem::path(path).parent_path() == dir.path());
        CHECK_FALSE(d->info().pipeline_cache.loaded);
        cold = test::render_frame(*d, s, settings, 96, 64, test::small_bake()).ldr;
        test::require_no_messages(*d, "cold");
    }
    const std::vector<std::byte> file = read_file(path);
    std::string problem;
    REQUIRE(rhi::decode_pipeline_cache(file, stored_identity(file), problem));
    {
        auto d = cached_device(dir.path());
        CHECK(d->info().pipeline_cache.path == path);
        CHECK(d->info().pipeline_cache.loaded);
        warm = test::render_frame(*d, s, settings, 96, 64, test::small_bake()).ldr;
        test::require_no_messages(*d, "warm");
    }
    const test::Comparison c = test::compare(cold, warm, 0.0f);
    INFO(c.summary());
    if (c.changed_pixels) test::write_failure_images("pipeline-cache-warm", cold, warm);
    CHECK(c.changed_pixels == 0);
    CHECK(c.pixels == 96u * 64u);
}

TEST_CASE("pipeline cache: corrupt, truncated and foreign files are each ignored with a warning naming the file", "[pipeline-cache]") {
    test::TempDir dir("pcache-damage");
    const std::string path = make_cache(dir.path());
    const std::vector<std::byte> good = read_file(path);
    const std::string identity = stored_identity(good);
    REQUIRE(good.size() > rhi::kPipelineCacheHeaderBytes + identity.size());

    SECTION("corrupt: one payload byte flipped") {
        std::vector<std::byte> bad = good;
        bad.back() ^= std::byte{0x5a};
        write_file(path, bad);
        require_ignored(dir.path(), path, "checksum mismatch");
    }
    SECTION("truncated: the last byte cut") {
        write_file(path, std::vector<std::byte>(good.begin(), good.end() - 1));
        require_ignored(dir.path(), path, "truncated");
    }
    SECTION("truncated: inside the header") {
        write_file(path, std::vector<std::byte>(good.begin(), good.begin() + 20));
        require_ignored(dir.path(), path, "truncated");
    }
    SECTION("foreign: a whole, valid file of another device") {
        std::string problem;
        const auto payload = rhi::decode_pipeline_cache(good, identity, problem);
        REQUIRE(payload);
        write_file(path, rhi::encode_pipeline_cache("Vulkan | another GPU | vendor 0x10de", *payload));
        require_ignored(dir.path(), path, "written for another device");
    }
    SECTION("not a cache at all") {
        const std::string text = "#!/bin/sh\necho this is not a pipeline cache\n";
        write_file(path, std::vector<std::byte>(reinterpret_cast<const std::byte*>(text.data()),
                                                reinterpret_cast<const std::byte*>(text.data()) + text.size()));
        require_ignored(dir.path(), path, "not a Himalaya pipeline cache");
    }
}

// The envelope is intact but what is inside would be refused by the driver: Vulkan data whose
// own header names another device is stopped before the driver sees it (a warning); a GL binary
// the driver rejects (GL_LINK_STATUS false after glProgramBinary) is compiled from source.
TEST_CASE("pipeline cache: driver data of another device, or a binary the driver refuses, never breaks a pipeline", "[pipeline-cache]") {
    test::TempDir dir("pcache-driver");
    const std::string path = make_cache(dir.path());
    const std::vector<std::byte> good = read_file(path);
    const std::string identity = stored_identity(good);
    std::string problem;
    std::vector<std::byte> payload = *rhi::decode_pipeline_cache(good, identity, problem);
    if (test::backend_under_test().backend == rhi::Backend::WebGPU) {
#ifdef HM_HAVE_WEBGPU
        // Dawn's blob cache: every key is Dawn's own (adapter, toggles, shader, isolation key).
        // Keys of another device or Dawn build are entries that never match: with each key's
        // last byte changed, every pipeline builds from source and the probe stays right.
        std::optional<webgpu::BlobCache::Table> table = webgpu::BlobCache::decode(payload, problem);
        REQUIRE(table);
        REQUIRE(!table->empty());
        webgpu::BlobCache::Table foreign;
        for (auto& [key, value] : *table) {
            std::string k = key;
            k.back() = char(k.back() ^ 0x5a);
            foreign[k] = value;
        }
        write_file(path, rhi::encode_pipeline_cache(identity, webgpu::BlobCache::encode(foreign)));
        auto d = cached_device(dir.path());
        CHECK(d->info().pipeline_cache.loaded);
        require_probe(*d, 3);
        test::require_no_messages(*d, "foreign Dawn blobs");
#endif
    } else if (test::backend_under_test().backend == rhi::Backend::Vulkan) {
        REQUIRE(payload.size() >= 32);
        payload[16] ^= std::byte{0xff};  // VkPipelineCacheHeaderVersionOne::pipelineCacheUUID[0]
        write_file(path, rhi::encode_pipeline_cache(identity, payload));
        require_ignored(dir.path(), path, "names another device");
    } else {
        gl::ProgramCache::Table table = gl::ProgramCache::decode(payload);
        REQUIRE(table.size() == 1);
        std::vector<std::byte>& binary = table.begin()->second.binary;
        REQUIRE(binary.size() > 8);
        for (size_t i = binary.size() / 2; i < binary.size(); ++i) binary[i] ^= std::byte{0xa5};
        write_file(path, rhi::encode_pipeline_cache(identity, gl::ProgramCache::encode(table)));
        auto d = cached_device(dir.path());
        CHECK(d->info().pipeline_cache.loaded);
        require_probe(*d, 3);
        const test::SortedMessages m = test::sort_messages(d->take_messages());
        CHECK(m.failures.empty());
        bool refused = false;
        for (const rhi::Message& n : m.notes) refused = refused || n.text.find("refused the cached binary") != std::string::npos;
        CHECK(refused);
    }
}

// Two processes create pipelines and write the same file over and over while this one reads
// it: every read is a whole, valid file (the writers rename a complete temporary over it).
TEST_CASE("pipeline cache: concurrent writers never leave a torn file", "[pipeline-cache]") {
    test::TempDir dir("pcache-race");
    constexpr int kWriters = 2, kRounds = 4;
    std::vector<pid_t> children;
    for (int w = 0; w < kWriters; ++w) {
        const pid_t pid = fork();
        REQUIRE(pid >= 0);
        if (pid == 0) {
            int rc = 0;
            try {
                for (int r = 0; r < kRounds; ++r) {
                    auto d = cached_device(dir.path());
                    // New pipelines each round, so each device's cache differs and is written.
                    const auto v = run_probe(*d, 100 + uint32_t(w * kRounds + r));
                    if (v[1] != 100u + uint32_t(w * kRounds + r) + 7u) rc = 3;
                }
            } catch (...) {
                rc = 2;
            }
            _exit(rc);
        }
        children.push_back(pid);
    }
    int reads = 0, torn = 0;
    std::string first_problem;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(4);
    auto running = [&] {
        for (pid_t p : children)
            if (p > 0) return true;
        return false;
    };
    std::vector<int> statuses(children.size(), 0);
    while (running() && std::chrono::steady_clock::now() < deadline) {
        for (size_t i = 0; i < children.size(); ++i)
            if (children[i] > 0 && waitpid(children[i], &statuses[i], WNOHANG) == children[i]) children[i] = 0;
        for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
            if (entry.path().extension() != ".hmpc") continue;
            const std::vector<std::byte> file = read_file(entry.path().string());
            if (file.empty()) continue;  // renamed away between listing and reading
            ++reads;
            std::string problem;
            uint32_t length = 0;
            if (file.size() >= rhi::kPipelineCacheHeaderBytes) std::memcpy(&length, file.data() + 12, sizeof length);
            const bool whole_header = file.size() >= rhi::kPipelineCacheHeaderBytes + size_t(length);
            if (!whole_header) problem = "a file of " + std::to_string(file.size()) + " bytes ends inside its header";
            if (!whole_header || !rhi::decode_pipeline_cache(file, stored_identity(file), problem)) {
                ++torn;
                if (first_problem.empty()) first_problem = problem;
            }
        }
    }
    REQUIRE_FALSE(running());
    for (int s : statuses) CHECK((WIFEXITED(s) && WEXITSTATUS(s) == 0));
    INFO(first_problem);
    CHECK(torn == 0);
    CHECK(reads > 0);
    // No temporary is left behind, and a device loads the survivor without a warning.
    for (const auto& entry : std::filesystem::directory_iterator(dir.path())) CHECK(entry.path().extension() == ".hmpc");
    auto d = cached_device(dir.path());
    CHECK(d->info().pipeline_cache.loaded);
    require_probe(*d, 100);
    test::require_no_messages(*d, "after the race");
}

TEST_CASE("pipeline cache: an unwritable directory is a warning and the device works", "[pipeline-cache]") {
    test::TempDir dir("pcache-unwritable");
    // A directory under a regular file can be created by nobody, root included.
    test::write_text(dir / "file", "x");
    const std::filesystem::path bad = dir / "file" / "himalaya";
    {
        auto d = cached_device(bad);
        CHECK_FALSE(d->info().pipeline_cache.loaded);
        require_probe(*d, 5);
        test::require_no_messages(*d, "unwritable cache directory");
    }  // the store at destruction fails: a warning on stderr (tests/apps/hm_render_pipeline_cache_test.sh), no throw
    CHECK_FALSE(std::filesystem::exists(bad));
}

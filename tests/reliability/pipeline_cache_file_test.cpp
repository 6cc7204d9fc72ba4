// The pipeline cache's file (rhi::PipelineCacheFile, hm/rhi/pipeline_cache.h) without a device:
// the envelope's round trip and each way a file is refused, the atomic replace under writers
// racing a reader, an unwritable directory, and where the cache lives by default (XDG).
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "files.h"
#include "hm/rhi/pipeline_cache.h"

namespace {
using namespace hm;

std::vector<std::byte> bytes_of(const std::string& s) {
    return {reinterpret_cast<const std::byte*>(s.data()), reinterpret_cast<const std::byte*>(s.data()) + s.size()};
}

std::vector<std::byte> read_file(const std::filesystem::path& path) {
    const std::vector<uint8_t> b = test::read_bytes(path);
    return {reinterpret_cast<const std::byte*>(b.data()), reinterpret_cast<const std::byte*>(b.data()) + b.size()};
}

// A payload that differs with `seed` in every byte, so a mix of two writes fails its checksum.
std::vector<std::byte> payload_of(uint32_t seed, size_t size) {
    std::vector<std::byte> p(size);
    uint32_t x = seed * 2654435761u + 1;
    for (auto& b : p) {
        x = x * 1664525u + 1013904223u;
        b = std::byte(x >> 24);
    }
    return p;
}

}  // namespace

TEST_CASE("pipeline cache file: the envelope round-trips and refuses each damaged or foreign file, saying why") {
    const std::vector<std::byte> payload = payload_of(1, 1000);
    const std::vector<std::byte> file = rhi::encode_pipeline_cache("device A", payload);
    REQUIRE(file.size() == rhi::kPipelineCacheHeaderBytes + 8 + payload.size());
    std::string problem;
    const auto back = rhi::decode_pipeline_cache(file, "device A", problem);
    REQUIRE(back);
    CHECK(*back == payload);
    CHECK(problem.empty());

    auto refused = [](const std::vector<std::byte>& f, const std::string& identity) {
        std::string why;
        CHECK_FALSE(rhi::decode_pipeline_cache(f, identity, why));
        return why;
    };
    CHECK_THAT(refused(file, "device B"), Catch::Contains("written for another device: 'device A', this device is 'device B'"));
    CHECK_THAT(refused({}, "device A"), Catch::Contains("truncated"));
    CHECK_THAT(refused(std::vector<std::byte>(file.begin(), file.begin() + 20), "device A"), Catch::Contains("truncated"));
    CHECK_THAT(refused(std::vector<std::byte>(file.begin(), file.begin() + 50), "device A"), Catch::Contains("truncated"));
    CHECK_THAT(refused(std::vector<std::byte>(file.begin(), file.end() - 1), "device A"), Catch::Contains("truncated"));
    std::vector<std::byte> longer = file;
    longer.push_back(std::byte{0});
    CHECK_THAT(refused(longer, "device A"), Catch::Contains("trailing bytes"));
    for (size_t at : {rhi::kPipelineCacheHeaderBytes + 8, file.size() / 2, file.size() - 1}) {
        std::vector<std::byte> bad = file;
        bad[at] ^= std::byte{1};
        CHECK_THAT(refused(bad, "device A"), Catch::Contains("corrupt: payload checksum mismatch"));
    }
    for (size_t at : {size_t(16), size_t(24), size_t(40)}) {  // payload length, identity hash, header checksum
        std::vector<std::byte> bad = file;
        bad[at] ^= std::byte{1};
        CHECK_THAT(refused(bad, "device A"), Catch::Contains("damaged header"));
    }
    std::vector<std::byte> version = file;
    version[8] = std::byte{2};
    CHECK_THAT(refused(version, "device A"), Catch::Contains("format version 2"));
    CHECK_THAT(refused(bytes_of("GIF89a, not a cache but long enough to hold a header of ours......"), "device A"),
               Catch::Contains("not a Himalaya pipeline cache"));
}

TEST_CASE("pipeline cache file: stored, loaded, and an unchanged payload is not rewritten") {
    test::TempDir dir("pcache-file");
    rhi::PipelineCacheFile a((dir / "sub").string(), "vulkan", "device A");
    CHECK(a.path().rfind((dir / "sub").string() + "/vulkan-", 0) == 0);
    std::string problem;
    CHECK_FALSE(a.load(problem));  // no file yet: cold, and no problem
    CHECK(problem.empty());
    REQUIRE(a.store(payload_of(2, 100), problem));
    REQUIRE(std::filesystem::exists(a.path()));

    rhi::PipelineCacheFile b((dir / "sub").string(), "vulkan", "device A");
    const auto loaded = b.load(problem);
    REQUIRE(loaded);
    CHECK(*loaded == payload_of(2, 100));
    const auto before = std::filesystem::last_write_time(a.path());
    std::filesystem::last_write_time(a.path(), before - std::chrono::hours(1));
    REQUIRE(b.store(payload_of(2, 100), problem));  // unchanged: left alone
    CHECK(std::filesystem::last_write_time(a.path()) == before - std::chrono::hours(1));
    REQUIRE(b.store(payload_of(3, 100), problem));
    CHECK(std::filesystem::last_write_time(a.path()) != before - std::chrono::hours(1));

    // A temporary left by a writer killed mid-write is removed once stale; a young one (a live
    // writer's) is left alone.
    const std::string stale = a.path() + ".tmp-999999-0", young = a.path() + ".tmp-999998-0";
    test::write_text(stale, "half a file");
    test::write_text(young, "half a file");
    std::filesystem::last_write_time(stale, std::filesystem::file_time_type::clock::now() - std::chrono::hours(1));
    REQUIRE(b.store(payload_of(6, 100), problem));
    CHECK_FALSE(std::filesystem::exists(stale));
    CHECK(std::filesystem::exists(young));
    std::filesystem::remove(young);

    // Another identity gets another file, and refuses this one if it is copied over its own.
    rhi::PipelineCacheFile c((dir / "sub").string(), "vulkan", "device C");
    CHECK(c.path() != a.path());
    std::filesystem::copy_file(a.path(), c.path());
    CHECK_FALSE(c.load(problem));
    CHECK_THAT(problem, Catch::Contains(c.path()) && Catch::Contains("written for another device"));

    // An unwritable directory: false and a message naming it, never a throw.
    test::write_text(dir / "file", "x");
    rhi::PipelineCacheFile d((dir / "file" / "cache").string(), "gl-egl", "device D");
    problem.clear();
    CHECK_FALSE(d.store(payload_of(4, 10), problem));
    CHECK_THAT(problem, Catch::Contains((dir / "file" / "cache").string()));

    // Off: nothing read, nothing written.
    rhi::PipelineCacheFile off("", "vulkan", "device A");
    CHECK_FALSE(off.enabled());
    CHECK(off.path().empty());
    CHECK_FALSE(off.load(problem));
    CHECK(off.store(payload_of(5, 10), problem));
}

// Writers replace a 4 MiB file over and over while this process reads it: each read is one
// writer's whole file (a writer that wrote in place would be caught mid-write), and no
// temporary is left behind.
TEST_CASE("pipeline cache file: racing writers and a reader never see a torn file") {
    test::TempDir dir("pcache-file-race");
    constexpr int kWriters = 3, kRounds = 40;
    constexpr size_t kSize = 4u << 20;
    const std::string path = rhi::PipelineCacheFile(dir.path().string(), "vulkan", "race").path();
    std::vector<pid_t> children;
    for (int w = 0; w < kWriters; ++w) {
        const pid_t pid = fork();
        REQUIRE(pid >= 0);
        if (pid == 0) {
            int rc = 0;
            for (int r = 0; r < kRounds && rc == 0; ++r) {
                rhi::PipelineCacheFile f(dir.path().string(), "vulkan", "race");
                std::string problem;
                if (!f.store(payload_of(uint32_t(w * kRounds + r + 10), kSize), problem)) rc = 1;
            }
            _exit(rc);
        }
        children.push_back(pid);
    }
    int reads = 0, torn = 0;
    std::string first_problem;
    std::vector<int> status(children.size(), 0);
    auto running = [&] {
        bool any = false;
        for (size_t i = 0; i < children.size(); ++i) {
            if (children[i] > 0 && waitpid(children[i], &status[i], WNOHANG) == children[i]) children[i] = 0;
            any = any || children[i] > 0;
        }
        return any;
    };
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
    while (running() && std::chrono::steady_clock::now() < deadline) {
        const std::vector<std::byte> file = read_file(path);
        if (file.empty()) continue;  // not written yet
        ++reads;
        std::string problem;
        if (!rhi::decode_pipeline_cache(file, "race", problem)) {
            ++torn;
            if (first_problem.empty()) first_problem = problem;
        }
    }
    REQUIRE_FALSE(running());
    for (int s : status) CHECK((WIFEXITED(s) && WEXITSTATUS(s) == 0));
    INFO(first_problem);
    CHECK(torn == 0);
    CHECK(reads > 0);
    for (const auto& entry : std::filesystem::directory_iterator(dir.path())) CHECK(entry.path().string() == path);
    std::string problem;
    CHECK(rhi::decode_pipeline_cache(read_file(path), "race", problem));
}

TEST_CASE("pipeline cache file: the default directory is $XDG_CACHE_HOME/himalaya, else $HOME/.cache/himalaya") {
    auto saved = [](const char* name) { return std::getenv(name) ? std::optional<std::string>(std::getenv(name)) : std::nullopt; };
    const std::optional<std::string> xdg = saved("XDG_CACHE_HOME"), home = saved("HOME");
    setenv("HOME", "/h", 1);
    setenv("XDG_CACHE_HOME", "/x/cache", 1);
    CHECK(rhi::default_pipeline_cache_dir() == "/x/cache/himalaya");
    setenv("XDG_CACHE_HOME", "relative/cache", 1);  // not absolute: ignored (XDG base directory rule)
    CHECK(rhi::default_pipeline_cache_dir() == "/h/.cache/himalaya");
    setenv("XDG_CACHE_HOME", "", 1);
    CHECK(rhi::default_pipeline_cache_dir() == "/h/.cache/himalaya");
    unsetenv("XDG_CACHE_HOME");
    CHECK(rhi::default_pipeline_cache_dir() == "/h/.cache/himalaya");
    unsetenv("HOME");
    CHECK(rhi::default_pipeline_cache_dir().empty());
    for (const auto& [name, value] : {std::pair{"XDG_CACHE_HOME", xdg}, std::pair{"HOME", home}}) {
        if (value)
            setenv(name, value->c_str(), 1);
        else
            unsetenv(name);
    }
}

// Files for tests: a temporary directory of a test's own, and whole-file reads and writes. The
// one copy of these that the device tests, the scene tests and the fuzz regressions share.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hm::test {

// A fresh, empty directory under the system temp folder, named for `tag`, the process and a
// counter (ctest runs test processes in parallel), removed with everything in it on destruction.
class TempDir {
public:
    explicit TempDir(const std::string& tag = "test");
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

private:
    std::filesystem::path path_;
};

// Whole-file reads ("" / empty if the file cannot be read) and writes (throw, naming the file).
std::string read_text(const std::filesystem::path& path);
std::vector<uint8_t> read_bytes(const std::filesystem::path& path);
void write_text(const std::filesystem::path& path, const std::string& text);
void write_bytes(const std::filesystem::path& path, const std::vector<uint8_t>& bytes);

// Standard base64 with padding (RFC 4648), for data: URIs in generated glTF files.
std::string base64(const std::vector<uint8_t>& bytes);

}  // namespace hm::test

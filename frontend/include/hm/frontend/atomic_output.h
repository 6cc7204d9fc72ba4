// Every output of a run is written, or none is: the bytes are encoded first, each file is
// written to a new temporary beside its target (O_EXCL; flushed, synced, every write checked),
// and only when all of them succeeded are they renamed onto their targets. Symlinks are
// followed, never replaced. A target that is not a regular file (/dev/null, /dev/full, a pipe)
// is written in place, with the same checks, after every temporary was written (a device cannot
// be renamed onto, and what it received cannot be taken back). On failure the temporaries and
// any directory this call created are removed, and the error names the file and the reason.
// Each rename is atomic; the set of them is not (a failing second rename, after the first
// succeeded, leaves the first target replaced).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hm/frontend/image_compare.h"

namespace hm::frontend {

struct OutputFile {
    std::filesystem::path path;
    std::vector<uint8_t> bytes;
};

void write_outputs(const std::vector<OutputFile>& files);

// PNG (RGBA8) and EXR (RGBA, half floats) encoded in memory.
std::vector<uint8_t> encode_png(const uint8_t* rgba8, uint32_t width, uint32_t height);
std::vector<uint8_t> encode_exr(const float* rgba32f, uint32_t width, uint32_t height);
// A PNG file as RGBA8 (hm_parity and hm_compare read back their devices' and the viewer's images);
// nullopt when it cannot be read or decoded.
std::optional<Image> load_png(const std::filesystem::path& path);

}  // namespace hm::frontend

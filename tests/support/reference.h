// Stored reference images (issue 19): every picture a parity test makes is also compared with
// tests/reference/<name>.png under the tolerance tests/reference/tolerances.txt gives that name,
// so a backend can be checked on a machine that has only itself (HM_TEST_PARITY_BACKEND=none).
// References are regression baselines written from lavapipe, not truths: the truths stay in the
// tests that compute them (correctness_test.cpp, path_trace_test.cpp, numerics). A missing
// reference or tolerance fails the test and names the regeneration command; HM_UPDATE_REFERENCES=1
// (scripts/update_references.sh) writes the references instead. docs/testing.md has the rules.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "harness.h"

namespace hm::test {

// The backend whose images are stored (Mesa's lavapipe: bit-identical with llvmpipe, so one
// reference serves both Mesa devices exactly).
inline constexpr const char* kReferenceBackend = "vulkan";

// How far an image may be from its stored reference, in the stored 8-bit encoding: a pixel is
// off when one of its channels differs by more than `channel` steps of 1/255; at most
// `max_fraction` of the pixels may be off.
struct ReferenceTolerance {
    int channel = 0;
    double max_fraction = 0.0;
    std::string why;
};

// The image as it is stored: RGBA8, row 0 first. Unorm and sRGB formats keep their values
// (8-bit formats their bytes); float colour formats are mapped v -> v / (1 + v) so the HDR range
// shows (1.0 is 128; negative is 0; NaN and Inf are 255); depth is stored as it is, in [0, 1].
// One-channel images are grey; two-channel ones have blue 0. Alpha is kept.
std::vector<uint8_t> encode_rgba8(const Image& image);

// tests/reference in the source tree (HM_REFERENCE_DIR at build time).
std::string reference_dir();
// The tolerance that tests/reference/tolerances.txt names for `name`, if any. Throws on a
// malformed line, naming the file and line.
std::optional<ReferenceTolerance> reference_tolerance(const std::string& name);

// With HM_UPDATE_REFERENCES=1 (backend kReferenceBackend only): writes <reference_dir>/<name>.png.
// Otherwise: CHECKs `image` of the backend under test against it under its tolerance, prints the
// figures ("[reference] ..."), and on a difference writes <test output>/<name>-<backend>-stored/
// {reference,result,diff}.png. A name used twice in one process fails.
void check_stored_reference(const std::string& name, const Image& image);

}  // namespace hm::test

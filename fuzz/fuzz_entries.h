// The fuzz harnesses' bodies, shared by the libFuzzer binaries (fuzz/*.cpp,
// -DSDFCLOTH_BUILD_FUZZERS=ON) and by the plain GoogleTest that replays fuzz/regressions/ and
// fuzz/corpus/ in every build (tests/fuzz/), so a crash once found stays fixed without libFuzzer.
//
// Each takes one input and returns 0. The library's typed errors (sdfcloth::Error) are the
// expected outcome of bad input and are swallowed; anything else (another exception, a crash,
// a sanitizer report, a hang) is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace sdfcloth::fuzz {

/// Inputs larger than these are skipped (libFuzzer's -max_len is set lower by tools/fuzz.sh).
constexpr std::size_t kMaxMeshBytes = 1u << 20;
constexpr std::size_t kMaxSceneBytes = 256u << 10;
constexpr std::size_t kMaxVdbBytes = 4u << 20;

/// Writes the input to "<temp dir>/input.<ext>" and calls loadMesh() on it (then
/// validateMesh() on what it returns). ext: "obj", "ply", "stl", "off".
int meshInput(const std::uint8_t* data, std::size_t size, const char* ext);

/// parseScene() on the text (relative paths against an empty temp folder); a scene that
/// parses, has a small generated cloth (<= 4096 vertices), references no file and asks for at
/// most 64 substeps is also built and stepped once.
int sceneJsonInput(const std::uint8_t* data, std::size_t size);

/// Writes the input to "<temp dir>/input.vdb" and calls readVdb(); every level-set float grid
/// it returns is also wrapped in a VdbSdf (NanoVDB conversion) and sampled at a few points.
int vdbInput(const std::uint8_t* data, std::size_t size);

/// The entry for a harness name ("fuzz_mesh_obj", ..., "fuzz_vdb"); nullptr for another name.
using Entry = int (*)(const std::uint8_t*, std::size_t);
Entry entryFor(const std::string& harness);

} // namespace sdfcloth::fuzz

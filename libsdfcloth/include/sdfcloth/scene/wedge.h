// Wedges: one scene per combination of varied keys, for a render farm's queue (or
// `xargs -P`). makeWedges() builds and validates the scenes; writeWedges() writes them with a
// manifest of one `sdfcloth simulate` command per line and a CSV of the values. No scheduler:
// the farm runs the manifest's lines.
#pragma once

#include <sdfcloth/scene/json_reader.h>

#include <cstddef>
#include <string>
#include <vector>

namespace sdfcloth {

/// Combinations makeWedges() builds at most.
constexpr std::size_t kMaxWedges = 10000;

/// One varied key: a key path as the scene's messages write it ("material.friction",
/// "effects.colliders[0].response") and its values, each a JSON value.
struct WedgeAxis {
    std::string key;
    std::vector<Json> values;
};

/// Parses a --vary argument "key=v1,v2,...". The values are split at commas outside brackets,
/// braces and quotes ("[0, 1, 0]" is one value); each is read as JSON, or as a string where it
/// is not JSON (pbd,split). Throws ValueError ("\"<arg>\": <what>"): no "=", an empty value, a
/// key that is not a key path, the same value twice.
WedgeAxis parseWedgeAxis(const std::string& arg);

/// One combination: the values (one per axis, in axis order) and its scene document.
struct Wedge {
    std::vector<Json> values;
    Json scene;
};

/// Every combination of the axes' values (the first axis varies slowest), each the document of
/// the scene file `scenePath` with the axes' keys set (objects on the way created where
/// missing; an array index must exist). Each is validated as loadScene() would read it (a
/// varied file path is relative to the scene's folder, as in the scene itself), then every
/// file it references is rewritten relative to `outDir` (absolute where no relative path
/// exists), so the scene written there reads the same files. Throws what loadScene throws for
/// the base scene; ValueError naming the key for an axis that cannot be set or repeats a key,
/// and for more than kMaxWedges combinations; the error of an invalid combination prefixed
/// with its values ("wedge 3 (material.friction = 0.8): ...").
std::vector<Wedge> makeWedges(const std::string& scenePath, const std::vector<WedgeAxis>& axes,
                              const std::string& outDir);

/// What writeWedges() wrote: the scene files and the run folders the manifest names, in
/// wedge order (absolute paths).
struct WedgeFiles {
    std::vector<std::string> scenes, outputs;
    std::string manifest, csv;
};

/// Writes each wedge as outDir/wedge.NNNN.json (atomically), outDir/manifest.txt (per wedge:
/// `<command> simulate '<scene>' -o '<outDir>/wedge.NNNN'`, then `simulateFlags` if any, shell
/// quoted) and outDir/wedges.csv (wedge, scene, output, then one column per axis key: a string
/// value as its text, any other as compact JSON). Creates outDir. Throws IoError where outDir already holds a manifest.txt
/// or wedge scenes, unless `overwrite` (which removes exactly those files first, not the run
/// folders).
WedgeFiles writeWedges(const std::vector<Wedge>& wedges, const std::vector<WedgeAxis>& axes,
                       const std::string& outDir, const std::string& command, const std::string& simulateFlags,
                       bool overwrite);

} // namespace sdfcloth

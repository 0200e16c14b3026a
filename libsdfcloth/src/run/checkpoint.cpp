#include <sdfcloth/run/checkpoint.h>

#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sim/solver.h>
#include <sdfcloth/util/atomic_file.h>
#include <sdfcloth/util/hash.h>

#include "util/bytes.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <variant>

namespace sdfcloth {
namespace {

constexpr char kMagic[8] = {'S', 'D', 'F', 'C', 'K', 'P', 'T', '\n'};
constexpr std::uint32_t kByteOrder = 0x01020304u;
constexpr std::size_t kHeaderSize = 8 + 4 + 4 + 8;
constexpr std::size_t kHashSize = 41; // "xxh3-128:" + 32 hex digits

void putPairs(bytes::Writer& w, const std::vector<std::pair<std::string, std::string>>& pairs)
{
    w.pod(std::uint64_t(pairs.size()));
    for (const auto& [a, b] : pairs) {
        w.str(a);
        w.str(b);
    }
}

std::vector<std::pair<std::string, std::string>> getPairs(bytes::Reader& r)
{
    const std::uint64_t n = r.pod<std::uint64_t>();
    std::vector<std::pair<std::string, std::string>> out;
    for (std::uint64_t i = 0; i < n; ++i) {
        std::string a = r.str();
        std::string b = r.str();
        out.emplace_back(std::move(a), std::move(b));
    }
    return out;
}

std::string describePairs(const std::vector<std::pair<std::string, std::string>>& pairs)
{
    if (pairs.empty()) return "none";
    std::string s;
    for (const auto& [a, b] : pairs) s += (s.empty() ? "" : ", ") + a + " " + b;
    return s;
}

} // namespace

std::string encodeCheckpoint(const Checkpoint& c)
{
    bytes::Writer w;
    w.str(c.scenePath);
    w.str(c.key.sceneHash);
    putPairs(w, c.key.inputs);
    putPairs(w, c.key.overrides);
    w.pod(std::int32_t(c.frames));
    w.pod(std::int32_t(c.frame));
    w.pod(std::int32_t(c.framesWritten));
    w.vec(c.state.x);
    w.vec(c.state.v);
    w.vec(c.state.xPrev);
    w.pod(c.state.time);
    w.pod(std::uint64_t(c.effects.size()));
    for (const EffectState& e : c.effects) {
        w.str(e.name);
        w.str(e.data);
    }
    w.str(c.metricsCsv);
    w.pod(c.metricsRows);
    w.str(c.jitter);
    return w.take();
}

Checkpoint decodeCheckpoint(std::string_view payload, const std::string& what)
{
    try {
        bytes::Reader r(payload, what);
        Checkpoint c;
        c.scenePath = r.str();
        c.key.sceneHash = r.str();
        c.key.inputs = getPairs(r);
        c.key.overrides = getPairs(r);
        c.frames = r.pod<std::int32_t>();
        c.frame = r.pod<std::int32_t>();
        c.framesWritten = r.pod<std::int32_t>();
        c.state.x = r.vec<Vec3f>();
        c.state.v = r.vec<Vec3f>();
        c.state.xPrev = r.vec<Vec3f>();
        c.state.time = r.pod<double>();
        const std::uint64_t ne = r.pod<std::uint64_t>();
        for (std::uint64_t i = 0; i < ne; ++i) {
            EffectState e;
            e.name = r.str();
            e.data = r.str();
            c.effects.push_back(std::move(e));
        }
        c.metricsCsv = r.str();
        c.metricsRows = r.pod<std::uint64_t>();
        c.jitter = r.str();
        r.finish();
        const std::size_t n = c.state.x.size();
        if (c.state.v.size() != n || c.state.xPrev.size() != n) r.fail("state arrays of different lengths");
        if (c.frames < 1 || c.frame < 0 || c.frame > c.frames || c.framesWritten < 0) {
            r.fail("frame " + std::to_string(c.frame) + " of " + std::to_string(c.frames) + " is out of range");
        }
        return c;
    } catch (const CheckpointError&) {
        throw;
    } catch (const FormatError& e) {
        throw CheckpointError(CheckpointError::Kind::Corrupt, e.what());
    }
}

std::string checkpointFileBytes(const Checkpoint& c)
{
    const std::string payload = encodeCheckpoint(c);
    bytes::Writer w;
    for (char ch : kMagic) w.pod(ch);
    w.pod(kCheckpointVersion);
    w.pod(kByteOrder);
    w.pod(std::uint64_t(payload.size()));
    std::string out = w.take();
    out += payload;
    out += contentHash(payload.data(), payload.size());
    return out;
}

Checkpoint parseCheckpointFile(std::string_view bytes, const std::string& what)
{
    using Kind = CheckpointError::Kind;
    if (bytes.size() < kHeaderSize) {
        if (bytes.substr(0, std::min(bytes.size(), sizeof kMagic)) != std::string_view(kMagic, std::min(bytes.size(), sizeof kMagic))) {
            throw CheckpointError(Kind::Corrupt, what + ": not an sdfcloth checkpoint (bad magic)");
        }
        throw CheckpointError(Kind::Truncated, what + ": truncated: " + std::to_string(bytes.size()) +
                                                   " bytes, shorter than the " + std::to_string(kHeaderSize) +
                                                   "-byte header");
    }
    if (bytes.substr(0, sizeof kMagic) != std::string_view(kMagic, sizeof kMagic)) {
        throw CheckpointError(Kind::Corrupt, what + ": not an sdfcloth checkpoint (bad magic)");
    }
    bytes::Reader h(bytes.substr(sizeof kMagic, kHeaderSize - sizeof kMagic), what);
    const auto version = h.pod<std::uint32_t>();
    const auto order = h.pod<std::uint32_t>();
    const auto size = h.pod<std::uint64_t>();
    if (order != kByteOrder) {
        throw CheckpointError(Kind::Version, what + ": written on a machine of another byte order");
    }
    if (version != kCheckpointVersion) {
        throw CheckpointError(Kind::Version, what + ": checkpoint format version " + std::to_string(version) +
                                                 ", this build reads version " + std::to_string(kCheckpointVersion));
    }
    const std::size_t have = bytes.size() - kHeaderSize;
    if (size > have || have - size < kHashSize) {
        throw CheckpointError(Kind::Truncated, what + ": truncated: the header promises " + std::to_string(size) +
                                                   " payload bytes and a " + std::to_string(kHashSize) +
                                                   "-byte hash, the file has " + std::to_string(have) +
                                                   " bytes after the header");
    }
    if (have - size > kHashSize) {
        throw CheckpointError(Kind::Corrupt, what + ": " + std::to_string(have - size - kHashSize) +
                                                 " unexpected bytes after the hash");
    }
    const std::string_view payload = bytes.substr(kHeaderSize, std::size_t(size));
    const std::string_view stored = bytes.substr(kHeaderSize + std::size_t(size), kHashSize);
    if (contentHash(payload.data(), payload.size()) != stored) {
        throw CheckpointError(Kind::Corrupt, what + ": corrupt: the payload does not match its hash");
    }
    return decodeCheckpoint(payload, what);
}

void writeCheckpoint(const std::string& path, const Checkpoint& c)
{
    writeFileAtomically(path, checkpointFileBytes(c));
}

Checkpoint readCheckpoint(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path + ": cannot open the checkpoint: " + std::strerror(errno));
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw IoError(path + ": cannot read the checkpoint");
    return parseCheckpointFile(ss.str(), path);
}

CheckpointKey makeCheckpointKey(const std::string& scenePath, const SceneDesc& scene,
                                std::vector<std::pair<std::string, std::string>> overrides)
{
    CheckpointKey k;
    k.sceneHash = fileContentHash(scenePath);
    if (scene.cloth.mesh) k.inputs.emplace_back(scene.cloth.mesh->path, fileContentHash(scene.cloth.mesh->path));
    for (const ColliderDesc& c : scene.effects.colliders) {
        if (const auto* vdb = std::get_if<VdbColliderDesc>(&c.shape)) {
            k.inputs.emplace_back(vdb->path, fileContentHash(vdb->path));
        }
    }
    k.overrides = std::move(overrides);
    return k;
}

void checkCheckpointKey(const CheckpointKey& saved, const CheckpointKey& now, const std::string& what)
{
    using Kind = CheckpointError::Kind;
    if (saved.sceneHash != now.sceneHash) {
        throw CheckpointError(Kind::Mismatch, what + ": the scene file changed since the checkpoint was written (" +
                                                  saved.sceneHash + ", now " + now.sceneHash + ")");
    }
    if (saved.inputs.size() != now.inputs.size()) {
        throw CheckpointError(Kind::Mismatch, what + ": the scene references other files than when the checkpoint "
                                                  "was written");
    }
    for (std::size_t i = 0; i < saved.inputs.size(); ++i) {
        if (saved.inputs[i].second != now.inputs[i].second) {
            throw CheckpointError(Kind::Mismatch, what + ": '" + now.inputs[i].first +
                                                      "' changed since the checkpoint was written (" +
                                                      saved.inputs[i].second + ", now " + now.inputs[i].second + ")");
        }
    }
    if (saved.overrides != now.overrides) {
        throw CheckpointError(Kind::Mismatch, what + ": the run was started with overrides: " +
                                                  describePairs(saved.overrides) + "; now: " +
                                                  describePairs(now.overrides));
    }
}

std::vector<EffectState> saveEffectStates(const Solver& solver)
{
    std::vector<EffectState> out;
    for (const auto& e : solver.effects()) out.push_back({e->name(), e->saveState()});
    return out;
}

void restoreEffectStates(const Solver& solver, const std::vector<EffectState>& states, const std::string& what)
{
    const auto& effects = solver.effects();
    if (effects.size() != states.size()) {
        throw CheckpointError(CheckpointError::Kind::Mismatch,
                              what + ": the checkpoint has " + std::to_string(states.size()) +
                                  " effects, the scene builds " + std::to_string(effects.size()));
    }
    for (std::size_t i = 0; i < effects.size(); ++i) {
        if (effects[i]->name() != states[i].name) {
            throw CheckpointError(CheckpointError::Kind::Mismatch, what + ": effect " + std::to_string(i + 1) +
                                                                       " is '" + effects[i]->name() +
                                                                       "', the checkpoint has '" + states[i].name + "'");
        }
    }
    for (std::size_t i = 0; i < effects.size(); ++i) effects[i]->restoreState(states[i].data);
}

} // namespace sdfcloth

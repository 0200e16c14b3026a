#include "fuzz_entries.h"

#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/mesh/validate.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sdf/vdb_sdf.h>
#include <sdfcloth/scene/build.h>
#include <sdfcloth/util/errors.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace fs = std::filesystem;

namespace sdfcloth::fuzz {
namespace {

/// One temp folder per process, removed at exit: /dev/shm when there is one (fast), else TMPDIR.
const std::string& tempDir()
{
    static const std::string dir = [] {
        std::string base = fs::is_directory("/dev/shm") ? "/dev/shm" : fs::temp_directory_path().string();
        std::string tmpl = base + "/sdfcloth-fuzz-XXXXXX";
        if (!::mkdtemp(tmpl.data())) std::abort();
        static std::string keep = tmpl;
        std::atexit([] {
            std::error_code ec;
            fs::remove_all(keep, ec);
        });
        return tmpl;
    }();
    return dir;
}

std::string writeInput(const std::uint8_t* data, std::size_t size, const std::string& name)
{
    const std::string path = tempDir() + "/" + name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    out.close();
    if (!out) std::abort(); // the harness itself failed, not the code under test
    return path;
}

int meshObj(const std::uint8_t* d, std::size_t n) { return meshInput(d, n, "obj"); }
int meshPly(const std::uint8_t* d, std::size_t n) { return meshInput(d, n, "ply"); }
int meshStl(const std::uint8_t* d, std::size_t n) { return meshInput(d, n, "stl"); }
int meshOff(const std::uint8_t* d, std::size_t n) { return meshInput(d, n, "off"); }

} // namespace

int meshInput(const std::uint8_t* data, std::size_t size, const char* ext)
{
    if (size > kMaxMeshBytes) return 0;
    const std::string path = writeInput(data, size, std::string("input.") + ext);
    try {
        const TriMesh mesh = loadMesh(path);
        (void)validateMesh(mesh);
    } catch (const Error&) {
    }
    return 0;
}

int sceneJsonInput(const std::uint8_t* data, std::size_t size)
{
    if (size > kMaxSceneBytes) return 0;
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const SceneDesc scene = parseScene(text, tempDir(), "fuzz.json");
        bool referencesFiles = scene.cloth.mesh.has_value();
        for (const ColliderDesc& c : scene.effects.colliders) {
            referencesFiles = referencesFiles || std::holds_alternative<VdbColliderDesc>(c.shape);
        }
        const std::size_t v = scene.cloth.knownVertexCount();
        if (!referencesFiles && v > 0 && v <= 4096 && scene.substeps <= 64) {
            Simulation sim = buildSimulation(scene);
            sim.solver->step(sim.state, sim.frameDt);
        }
    } catch (const Error&) {
    }
    return 0;
}

int vdbInput(const std::uint8_t* data, std::size_t size)
{
    if (size > kMaxVdbBytes) return 0;
    const std::string path = writeInput(data, size, "input.vdb");
    try {
        const openvdb::GridPtrVec grids = readVdb(path);
        for (const openvdb::GridBase::Ptr& g : grids) {
            auto fg = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
            if (!fg || fg->getGridClass() != openvdb::GRID_LEVEL_SET) continue;
            if (fg->activeVoxelCount() > (std::uint64_t(1) << 22)) continue; // a bomb, not a bug
            VdbSdf sdf(fg);
            const Vec3f p[4] = {{0.f, 0.f, 0.f}, {0.1f, -0.2f, 0.3f}, {1e6f, 0.f, 0.f}, {-1.f, 2.f, -3.f}};
            float phi[4];
            Vec3f grad[4];
            sdf.wsSample(p, 4, phi, grad);
        }
    } catch (const Error&) {
    }
    return 0;
}

Entry entryFor(const std::string& harness)
{
    if (harness == "fuzz_mesh_obj") return meshObj;
    if (harness == "fuzz_mesh_ply") return meshPly;
    if (harness == "fuzz_mesh_stl") return meshStl;
    if (harness == "fuzz_mesh_off") return meshOff;
    if (harness == "fuzz_scene_json") return sceneJsonInput;
    if (harness == "fuzz_vdb") return vdbInput;
    return nullptr;
}

} // namespace sdfcloth::fuzz

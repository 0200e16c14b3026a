#include "util/test_paths.h"

#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>

namespace fs = std::filesystem;
using namespace sdfcloth;

// ASan brings its own operator new/delete and checks that they pair up; a replacement here
// would sit between its allocator and libstdc++'s (alloc-dealloc-mismatch). Under ASan the heap
// is not counted: the bounds below are checked by the Release build, and the fuzz harness
// (fuzz_vdb) bounds every allocation with libFuzzer's -malloc_limit_mb.
#if defined(__SANITIZE_ADDRESS__)
#define SDFCLOTH_TEST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SDFCLOTH_TEST_UNDER_ASAN 1
#endif
#endif
#ifdef SDFCLOTH_TEST_UNDER_ASAN
constexpr bool kHeapCounted = false;
#else
constexpr bool kHeapCounted = true;
#endif

// Heap use of this test binary (OpenVDB's included: the replaced operators serve every
// library in the process), so the tests can bound what reading a file allocates.
namespace {
std::atomic<std::int64_t> gLiveBytes{0}, gPeakBytes{0};
} // namespace

#ifndef SDFCLOTH_TEST_UNDER_ASAN
namespace {

void* countedAlloc(std::size_t n)
{
    void* p = std::malloc(n ? n : 1);
    if (!p) throw std::bad_alloc();
    const std::int64_t live = gLiveBytes += std::int64_t(malloc_usable_size(p));
    std::int64_t peak = gPeakBytes.load();
    while (live > peak && !gPeakBytes.compare_exchange_weak(peak, live)) {
    }
    return p;
}
void countedFree(void* p) noexcept
{
    if (!p) return;
    gLiveBytes -= std::int64_t(malloc_usable_size(p));
    std::free(p);
}
} // namespace

void* operator new(std::size_t n) { return countedAlloc(n); }
void* operator new[](std::size_t n) { return countedAlloc(n); }
void operator delete(void* p) noexcept { countedFree(p); }
void operator delete[](void* p) noexcept { countedFree(p); }
void operator delete(void* p, std::size_t) noexcept { countedFree(p); }
void operator delete[](void* p, std::size_t) noexcept { countedFree(p); }
#endif

namespace {

/// The most heap (bytes above what was live before) that f() held at once.
template <typename F>
std::int64_t peakHeapOf(F&& f)
{
    const std::int64_t before = gLiveBytes.load();
    gPeakBytes = before;
    f();
    return gPeakBytes.load() - before;
}

openvdb::FloatGrid::Ptr smallSphere(const char* name)
{
    initializeOpenVdb();
    auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.f, openvdb::Vec3f(0), 0.1f, 3.f);
    g->setName(name);
    return g;
}

template <typename E>
void expectThrowNaming(const std::string& path, const std::string& needle)
{
    try {
        readFloatGrid(path);
        ADD_FAILURE() << "expected an exception for " << path;
    } catch (const E& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(path), std::string::npos) << what;
        EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
}

} // namespace

TEST(VdbIo, WritesAtomicallyAndReadsBack)
{
    const std::string dir = test::scratchDir("vdb_io_rw");
    const std::string path = dir + "/two.vdb";
    auto a = smallSphere("a");
    auto b = smallSphere("surface");
    auto vec = openvdb::Vec3SGrid::create();
    vec->setName("velocity");
    writeVdb(path, openvdb::GridCPtrVec{vec, a, b});
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1); // no temp left
    EXPECT_EQ(readVdb(path).size(), 3u);
    EXPECT_EQ(readFloatGrid(path)->getName(), "a"); // first level set
    EXPECT_EQ(readFloatGrid(path, "surface")->activeVoxelCount(), b->activeVoxelCount());
    try {
        readFloatGrid(path, "missing");
        ADD_FAILURE();
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("no float grid named 'missing'"), std::string::npos) << e.what();
    }
}

TEST(VdbIo, BadFilesGiveTypedErrorsNamingTheFile)
{
    const std::string dir = test::scratchDir("vdb_io_bad");
    expectThrowNaming<IoError>(dir + "/missing.vdb", "cannot open");

    std::ofstream(dir + "/empty.vdb").close();
    expectThrowNaming<FormatError>(dir + "/empty.vdb", "empty");

    std::ofstream(dir + "/junk.vdb") << "this is not a vdb file at all, just text\n";
    expectThrowNaming<FormatError>(dir + "/junk.vdb", "not a VDB file");

    const std::string good = dir + "/good.vdb";
    writeVdb(good, openvdb::GridCPtrVec{smallSphere("surface")});
    const auto size = fs::file_size(good);
    for (const double frac : {0.1, 0.5, 0.9, 0.99}) {
        const std::string cut = dir + "/cut" + std::to_string(int(frac * 100)) + ".vdb";
        fs::copy_file(good, cut);
        fs::resize_file(cut, std::uintmax_t(double(size) * frac));
        expectThrowNaming<FormatError>(cut, "cannot read VDB file");
    }

    auto vec = openvdb::Vec3SGrid::create();
    vec->setName("velocity");
    writeVdb(dir + "/novec.vdb", openvdb::GridCPtrVec{vec});
    expectThrowNaming<FormatError>(dir + "/novec.vdb", "no float grid");
}

namespace {

/// One grid of each value type OpenVDB registers with a standard tree, float ones also saved as
/// half, an instance (a grid sharing another's tree), root tiles, an empty grid and a frustum
/// transform: what the pre-check must let through.
openvdb::GridPtrVec everyKindOfGrid()
{
    initializeOpenVdb();
    openvdb::GridPtrVec grids;
    auto ls = smallSphere("ls");
    grids.push_back(ls);
    auto half = ls->deepCopy();
    half->setName("ls_half");
    half->setSaveFloatAsHalf(true);
    grids.push_back(half);
    auto instance = ls->copy(); // shares ls's tree: written as an instance
    instance->setName("ls_instance");
    grids.push_back(instance);

    auto d = openvdb::DoubleGrid::create(2.0);
    d->setName("double");
    auto i32 = openvdb::Int32Grid::create(-1);
    i32->setName("int32");
    auto i64 = openvdb::Int64Grid::create(7);
    i64->setName("int64");
    auto v3s = openvdb::Vec3SGrid::create();
    v3s->setName("vec3s_half");
    v3s->setSaveFloatAsHalf(true);
    auto v3d = openvdb::Vec3DGrid::create();
    v3d->setName("vec3d");
    auto v3i = openvdb::Vec3IGrid::create();
    v3i->setName("vec3i");
    auto b = openvdb::BoolGrid::create(false);
    b->setName("bool");
    for (int x = -20; x < 20; x += 3) {
        for (int y = -5; y < 30; y += 2) {
            const openvdb::Coord c(x, y, x * y % 17);
            d->tree().setValue(c, 0.5 * x);
            i32->tree().setValue(c, x * y);
            i64->tree().setValue(c, std::int64_t(x) * (std::int64_t(1) << 40)); // x < 0: a shift would be UB
            v3s->tree().setValue(c, openvdb::Vec3s(float(x), 0.25f, -float(y)));
            v3d->tree().setValue(c, openvdb::Vec3d(x, y, 1e-9));
            v3i->tree().setValue(c, openvdb::Vec3i(x, y, 3));
            b->tree().setValue(c, (x + y) % 2 == 0);
        }
    }
    // Root-level tiles (4096^3 each) and a lower-level tile.
    d->tree().addTile(3, openvdb::Coord(8192, 0, 0), 3.0, true);
    i32->tree().addTile(3, openvdb::Coord(-4096, 4096, 0), 5, false);
    b->tree().addTile(1, openvdb::Coord(256, 256, 256), true, true);
    auto mask = openvdb::MaskGrid::create();
    mask->setName("mask");
    mask->topologyUnion(*d);
    auto empty = openvdb::FloatGrid::create(0.5f);
    empty->setName("empty");
    auto frustum = ls->deepCopy();
    frustum->setName("frustum");
    frustum->setTransform(openvdb::math::Transform::createFrustumTransform(
        openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(10)), 0.5, 2.0, 0.1));
    for (openvdb::GridBase::Ptr g : {openvdb::GridBase::Ptr(d), openvdb::GridBase::Ptr(i32), openvdb::GridBase::Ptr(i64),
                                     openvdb::GridBase::Ptr(v3s), openvdb::GridBase::Ptr(v3d), openvdb::GridBase::Ptr(v3i),
                                     openvdb::GridBase::Ptr(b), openvdb::GridBase::Ptr(mask),
                                     openvdb::GridBase::Ptr(empty), openvdb::GridBase::Ptr(frustum)}) {
        grids.push_back(g);
    }
    return grids;
}

openvdb::MetaMap everyKindOfMetadata()
{
    openvdb::MetaMap m;
    m.insertMeta("creator", openvdb::StringMetadata("test_vdb_io"));
    m.insertMeta("empty string", openvdb::StringMetadata(""));
    m.insertMeta("frame", openvdb::Int32Metadata(12));
    m.insertMeta("big", openvdb::Int64Metadata(std::int64_t(1) << 50));
    m.insertMeta("scale", openvdb::FloatMetadata(0.5f));
    m.insertMeta("time", openvdb::DoubleMetadata(1.25));
    m.insertMeta("flag", openvdb::BoolMetadata(true));
    m.insertMeta("offset", openvdb::Vec3DMetadata(openvdb::Vec3d(1, 2, 3)));
    m.insertMeta("matrix", openvdb::Mat4DMetadata(openvdb::Mat4d::identity()));
    return m;
}

/// Same grids (by name), same active voxels, same sum of values (as doubles).
void expectSameGrids(const openvdb::GridPtrVec& got, const openvdb::GridPtrVec& want, const std::string& what)
{
    ASSERT_EQ(got.size(), want.size()) << what;
    for (const auto& w : want) {
        const auto it = std::find_if(got.begin(), got.end(), [&](const auto& g) { return g->getName() == w->getName(); });
        ASSERT_NE(it, got.end()) << what << ": no grid " << w->getName();
        EXPECT_EQ((*it)->type(), w->type()) << what << " " << w->getName();
        EXPECT_EQ((*it)->activeVoxelCount(), w->activeVoxelCount()) << what << " " << w->getName();
        EXPECT_EQ((*it)->saveFloatAsHalf(), w->saveFloatAsHalf()) << what << " " << w->getName();
    }
    const auto sum = [](const openvdb::GridPtrVec& gs, const std::string& name) {
        for (const auto& g : gs) {
            if (g->getName() != name) continue;
            double s = 0;
            const auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
            for (auto v = f->cbeginValueOn(); v; ++v) s += double(*v);
            return s;
        }
        return -1.0;
    };
    EXPECT_DOUBLE_EQ(sum(got, "ls"), sum(want, "ls")) << what;
    EXPECT_NEAR(sum(got, "ls_half"), sum(want, "ls"), 1e-3 * std::abs(sum(want, "ls")) + 1e-3) << what;
}

std::uint32_t u32At(const std::string& path, std::uint64_t at)
{
    std::ifstream in(path, std::ios::binary);
    in.seekg(std::streamoff(at));
    std::uint32_t v = 0;
    in.read(reinterpret_cast<char*>(&v), 4);
    return v;
}

template <typename T>
void patch(const std::string& path, std::uint64_t at, T value)
{
    std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(std::streamoff(at));
    f.write(reinterpret_cast<const char*>(&value), sizeof value);
}

void expectRefused(const std::string& path, const std::string& needle, const std::string& offset)
{
    try {
        readVdb(path);
        ADD_FAILURE() << "read " << path;
    } catch (const FormatError& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
        EXPECT_NE(what.find(needle), std::string::npos) << what;
        EXPECT_NE(what.find("(offset " + offset + ")"), std::string::npos) << what;
    }
}

// writeVdb's layout with no file metadata and one grid called "surface" (Archive::writeHeader,
// GridDescriptor::writeHeader): the tests check it before patching it.
constexpr std::uint64_t kFileMetaCountAt = 8 + 4 + 8 + 1 + 36; // magic, version, library, offsets flag, UUID
constexpr std::uint64_t kGridNameAt = kFileMetaCountAt + 4 + 4; // after the metadata and grid counts
constexpr std::uint64_t kGridEndPosAt = kGridNameAt + 4 + 7 + 4 + 16 + 4 + 16; // name, type, parent, grid and block offsets

} // namespace

TEST(VdbIo, EveryKindOfValidFilePassesThePrecheck)
{
    const std::string dir = test::scratchDir("vdb_io_valid");
    const openvdb::GridPtrVec grids = everyKindOfGrid();
    const openvdb::MetaMap meta = everyKindOfMetadata();
    using namespace openvdb::io;
    const std::uint32_t compressions[] = {COMPRESS_NONE,         COMPRESS_ACTIVE_MASK, COMPRESS_ZIP,
                                          COMPRESS_ZIP | COMPRESS_ACTIVE_MASK, COMPRESS_BLOSC,
                                          COMPRESS_BLOSC | COMPRESS_ACTIVE_MASK};
    for (const std::uint32_t c : compressions) {
        // Plain openvdb::io::File, as any other OpenVDB-based tool writes.
        const std::string path = dir + "/file-" + compressionToString(c).substr(0, 12) + std::to_string(c) + ".vdb";
        openvdb::io::File file(path);
        file.setCompression(c);
        file.write(grids, meta);
        file.close();
        openvdb::GridPtrVec got;
        ASSERT_NO_THROW(got = readVdb(path)) << path;
        expectSameGrids(got, grids, path);
    }
    // A stream (no grid offsets), and writeVdb itself.
    const std::string streamed = dir + "/stream.vdb";
    {
        std::ofstream os(streamed, std::ios::binary);
        openvdb::io::Stream(os).write(grids, meta);
    }
    openvdb::GridPtrVec got;
    ASSERT_NO_THROW(got = readVdb(streamed));
    expectSameGrids(got, grids, streamed);
    const std::string ours = dir + "/writeVdb.vdb";
    writeVdb(ours, openvdb::GridCPtrVec(grids.begin(), grids.end()), meta);
    ASSERT_NO_THROW(got = readVdb(ours));
    expectSameGrids(got, grids, ours);

    // What sdfbake writes (a bake with its metadata: data/scenes/box.vdb is made by the quick
    // start, not shipped, so bake the same mesh here) and the fuzz seeds.
    BakeSettings bs;
    bs.resolution = 64;
    const std::string bakedBox = dir + "/baked-box.vdb";
    writeVdb(bakedBox, {bakeMesh(loadMesh(test::sourceDir() + "/data/meshes/box.obj"), bs).grid});
    std::vector<std::string> baked = {bakedBox};
    for (const auto& e : fs::directory_iterator(test::sourceDir() + "/fuzz/corpus/fuzz_vdb")) baked.push_back(e.path());
    for (const std::string& p : baked) {
        EXPECT_NO_THROW(EXPECT_FALSE(readVdb(p).empty())) << p;
        // The same voxels as OpenVDB reads without the pre-check.
        openvdb::io::File file(p);
        file.open(false);
        const auto direct = file.getGrids();
        EXPECT_EQ(readFloatGrid(p)->activeVoxelCount(), openvdb::gridPtrCast<openvdb::FloatGrid>(direct->front())->activeVoxelCount()) << p;
    }
}

TEST(VdbIo, CorruptLengthsAndOffsetsAreRefusedNamingTheOffset)
{
    const std::string dir = test::scratchDir("vdb_io_corrupt");
    const std::string good = dir + "/good.vdb";
    writeVdb(good, openvdb::GridCPtrVec{smallSphere("surface")});
    ASSERT_EQ(u32At(good, kFileMetaCountAt), 0u);
    ASSERT_EQ(u32At(good, kGridNameAt), 7u); // "surface"
    ASSERT_EQ(u32At(good, kGridNameAt + 4 + 7), 16u); // "Tree_float_5_4_3"
    const auto size = fs::file_size(good);
    const auto copy = [&](const std::string& name) {
        const std::string p = dir + "/" + name + ".vdb";
        fs::copy_file(good, p, fs::copy_options::overwrite_existing);
        return p;
    };

    // A grid name of 1 GiB (what the fuzzed file did to OpenVDB: a 1.1 GB std::string).
    const std::string hugeName = copy("huge-name");
    patch(hugeName, kGridNameAt, std::uint32_t(1) << 30);
    expectRefused(hugeName, "name declares 1073741824 bytes", std::to_string(kGridNameAt));

    // The grid's end offset past the end of the file.
    const std::string pastEof = copy("end-past-eof");
    patch(pastEof, kGridEndPosAt, std::int64_t(size + 100));
    expectRefused(pastEof, "not in order inside the file of " + std::to_string(size) + " bytes",
                  std::to_string(kGridEndPosAt - 16));

    // A grid count no file of this size can hold.
    const std::string manyGrids = copy("many-grids");
    patch(manyGrids, kFileMetaCountAt + 4, std::int32_t(1) << 28);
    expectRefused(manyGrids, "grid count 268435456 does not fit", std::to_string(kFileMetaCountAt + 4));

    // File metadata cut short, and metadata with a value larger than the file.
    const std::string withMeta = dir + "/with-meta.vdb";
    openvdb::MetaMap meta;
    meta.insertMeta("creator", openvdb::StringMetadata("a tool with a long name"));
    writeVdb(withMeta, openvdb::GridCPtrVec{smallSphere("surface")}, meta);
    ASSERT_EQ(u32At(withMeta, kFileMetaCountAt), 1u);
    const std::uint64_t valueSizeAt = kFileMetaCountAt + 4 + 4 + 7 + 4 + 6; // "creator", "string"
    ASSERT_EQ(u32At(withMeta, valueSizeAt), 23u);
    const std::string cut = dir + "/meta-cut.vdb";
    fs::copy_file(withMeta, cut);
    fs::resize_file(cut, valueSizeAt + 4 + 10);
    expectRefused(cut, "file metadata 'creator' ('string') declares 23 bytes, the file has 10 left",
                  std::to_string(valueSizeAt));
    const std::string hugeValue = dir + "/meta-huge.vdb";
    fs::copy_file(withMeta, hugeValue);
    patch(hugeValue, valueSizeAt, std::uint32_t(0xfffffff0u));
    expectRefused(hugeValue, "declares 4294967280 bytes", std::to_string(valueSizeAt));
    const std::string hugeCount = dir + "/meta-count.vdb";
    fs::copy_file(withMeta, hugeCount);
    patch(hugeCount, kFileMetaCountAt, std::uint32_t(0x7fffffffu));
    expectRefused(hugeCount, "file metadata declares 2147483647 items", std::to_string(kFileMetaCountAt));
}

TEST(VdbIo, TheFuzzedFileIsRefusedWithoutAllocatingGigabytes)
{
    // fuzz/regressions/fuzz_vdb/oom-3fc5...: without the pre-check OpenVDB 10 allocates
    // 2.3 GB on it (a 1.1 GB std::string first).
    const std::string src = test::sourceDir() + "/fuzz/regressions/fuzz_vdb/oom-3fc598e18a0d492dcc3069716bc89f84ff6dfcb0";
    ASSERT_TRUE(fs::exists(src));
    const std::string path = test::scratchDir("vdb_io_oom") + "/oom.vdb";
    fs::copy_file(src, path);
    const auto refusal = [&](const std::string& needle) {
        std::string what;
        const std::int64_t peak = peakHeapOf([&] {
            try {
                readVdb(path);
            } catch (const FormatError& e) {
                what = e.what();
            }
        });
        EXPECT_NE(what.find(needle), std::string::npos) << what;
        if (kHeapCounted) EXPECT_LT(peak, std::int64_t(4) << 20) << "bytes";
    };
    // The file is cut short: its grid's end offset is past the end.
    refusal("end 78247: not in order inside the file of 18554 bytes");
    // With the offsets flag cleared (as if streamed), the walk goes on into the grid's
    // metadata and refuses the length OpenVDB sized its 1.1 GB string by.
    patch(path, 20, std::uint8_t(0));
    refusal("bytes, the file has");

    // Found by a fuzz run on a build without the pre-check: an internal node's chunk
    // size that bloscFromStream allocated (64 GB) before reading.
    fs::copy_file(test::sourceDir() + "/fuzz/regressions/fuzz_vdb/crash-8ed02537c424aaca88de45af61d2e92b7256de42", path,
                  fs::copy_options::overwrite_existing);
    refusal("internal node values are a chunk of 64676957196 bytes, the file has 2077 left");
}

TEST(VdbIo, NoCorruptFileMakesTheReaderHoldMoreThanTheFileBounds)
{
    // Every 4-byte field of a small file's structure set to a huge or a negative value, and the
    // file cut at every structure offset: each read either succeeds or throws FormatError, and
    // never holds more heap than a bound tied to the file size (64 bytes per file byte, the
    // worst case of tree nodes over the masks that declare them, plus 4 MB).
    const std::string dir = test::scratchDir("vdb_io_sweep");
    const std::string good = dir + "/good.vdb";
    auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.5f, openvdb::Vec3f(0), 0.1f, 3.f);
    g->setName("surface");
    openvdb::MetaMap meta;
    meta.insertMeta("creator", openvdb::StringMetadata("sweep"));
    writeVdb(good, openvdb::GridCPtrVec{g}, meta);
    const std::string bytes = test::readFile(good);
    const std::int64_t bound = std::int64_t(64 * bytes.size()) + (std::int64_t(4) << 20);
    const std::string path = dir + "/bad.vdb";
    int reads = 0, refused = 0;
    std::int64_t worst = 0;
    const auto tryRead = [&](const std::string& content, const std::string& what) {
        {
            std::ofstream(path, std::ios::binary | std::ios::trunc).write(content.data(), std::streamsize(content.size()));
        }
        ++reads;
        const std::int64_t peak = peakHeapOf([&] {
            try {
                readVdb(path);
            } catch (const FormatError& e) {
                ++refused;
                EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
            } catch (const std::exception& e) {
                ADD_FAILURE() << what << ": " << e.what();
            }
        });
        worst = std::max(worst, peak);
        if (kHeapCounted) EXPECT_LE(peak, bound) << what;
    };
    const std::size_t structure = std::min<std::size_t>(bytes.size(), 900); // header, metadata, descriptor, topology start
    for (std::size_t at = 0; at + 4 <= bytes.size(); at += (at < structure ? 1 : 331)) {
        for (const std::uint32_t v : {0x7fffffffu, 0xfffffff0u}) {
            std::string bad = bytes;
            std::memcpy(&bad[at], &v, 4);
            tryRead(bad, "value " + std::to_string(v) + " at offset " + std::to_string(at));
        }
    }
    for (std::size_t cut = 1; cut < bytes.size(); cut += (cut < structure ? 7 : 499)) {
        tryRead(bytes.substr(0, cut), "cut at " + std::to_string(cut));
    }
    EXPECT_GT(refused, reads / 2);
    std::cout << reads << " corrupt files, " << refused << " refused, worst heap " << worst << " bytes (bound " << bound
              << ")\n";
}

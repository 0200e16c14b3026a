#include <sdfcloth/io/vdb_io.h>
#include "io/vdb_precheck.h"

#include <sdfcloth/util/atomic_file.h>
#include <sdfcloth/util/errors.h>

#include <openvdb/io/File.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>

namespace sdfcloth {

namespace fs = std::filesystem;

void initializeOpenVdb()
{
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

namespace {
/// Exposes Archive's stream writer so the .vdb goes through a stream we own: io::File::write
/// never checks its ofstream, so a full disk would otherwise "succeed" with a truncated file.
/// The seekable layout (grid offsets) is the one io::File writes.
struct SeekableArchiveWriter : openvdb::io::Archive {
    using Archive::write;
};
} // namespace

void writeVdb(const std::string& path, const openvdb::GridCPtrVec& grids, const openvdb::MetaMap& fileMetadata)
{
    initializeOpenVdb();
    writeFileAtomically(path, [&](const std::string& temp) {
        try {
            std::ofstream os(temp, std::ios::binary | std::ios::trunc);
            if (!os) throw IoError(path + ": cannot create '" + temp + "': " + std::strerror(errno));
            os.exceptions(std::ios::failbit | std::ios::badbit);
            SeekableArchiveWriter().write(os, grids, /*seekable=*/true, fileMetadata);
            os.close();
        } catch (const Error&) {
            throw;
        } catch (const openvdb::Exception& e) {
            throw IoError(path + ": cannot write VDB file: " + e.what());
        } catch (const std::ios_base::failure&) {
            throw IoError(path + ": cannot write VDB file: " + std::strerror(errno) + " (disk full?)");
        }
    });
}

openvdb::GridPtrVec readVdb(const std::string& path)
{
    initializeOpenVdb();
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec) throw IoError(path + ": cannot open: " + ec.message());
    // OpenVDB trusts the file's lengths and counts (a fuzzed 18 kB file made it allocate
    // 2.3 GB): the pre-check refuses any that the file's size cannot back.
    precheckVdb(path, size);
    try {
        openvdb::io::File file(path);
        // No delayed loading: a memory-mapped truncated file would fault inside a later query.
        file.open(/*delayLoad=*/false);
        openvdb::GridPtrVec grids;
        for (auto it = file.beginName(); it != file.endName(); ++it) {
            grids.push_back(file.readGrid(it.gridName()));
        }
        file.close();
        if (grids.empty()) throw FormatError(path + ": VDB file holds no grids");
        return grids;
    } catch (const Error&) {
        throw;
    } catch (const openvdb::KeyError& e) {
        throw FormatError(path + ": holds a grid type this build of OpenVDB does not know: " + e.what());
    } catch (const openvdb::IoError& e) {
        throw FormatError(path + ": cannot read VDB file (truncated or corrupt?): " + e.what());
    } catch (const std::exception& e) {
        throw FormatError(path + ": cannot read VDB file (truncated or corrupt?): " + e.what());
    }
}

openvdb::FloatGrid::Ptr readFloatGrid(const std::string& path, const std::string& gridName)
{
    const openvdb::GridPtrVec grids = readVdb(path);
    openvdb::FloatGrid::Ptr first;
    for (const auto& g : grids) {
        auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
        if (!f) continue;
        if (!gridName.empty()) {
            if (f->getName() == gridName) return f;
            continue;
        }
        if (f->getGridClass() == openvdb::GRID_LEVEL_SET) return f;
        if (!first) first = f;
    }
    if (first) return first;
    std::string names;
    for (const auto& g : grids) names += (names.empty() ? "" : ", ") + g->getName() + " (" + g->valueType() + ")";
    if (!gridName.empty()) throw FormatError(path + ": no float grid named '" + gridName + "' (grids: " + names + ")");
    throw FormatError(path + ": no float grid (grids: " + names + ")");
}

} // namespace sdfcloth

#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/util/atomic_file.h>
#include <sdfcloth/util/errors.h>

#include <openvdb/io/File.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>

namespace sdfcloth {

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
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) throw IoError(path + ": cannot open: " + std::strerror(errno));
        // OpenVDB files start with the 64-bit magic number 0x56444220 ("VDB ").
        unsigned char magic[8] = {};
        probe.read(reinterpret_cast<char*>(magic), 8);
        if (probe.gcount() == 0) throw FormatError(path + ": empty file, not a VDB file");
        if (probe.gcount() < 8 || !(magic[0] == 0x20 && magic[1] == 0x42 && magic[2] == 0x44 && magic[3] == 0x56)) {
            throw FormatError(path + ": not a VDB file (bad magic number)");
        }
    }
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

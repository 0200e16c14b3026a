// Structural pre-check of .vdb files, run before OpenVDB 10's reader sees them. That reader
// trusts every length and count in the file: a fuzzed 18 kB file made it allocate 2.3 GB
// (fuzz/README.md). This walks the same bytes in the same order as io::File::open() and
// File::readGrid() do (Archive::readHeader, MetaMap::readMeta, GridDescriptor::read,
// Archive::readGrid, math::Transform::read, RootNode/InternalNode/LeafNode readTopology and
// readBuffers, io::readCompressedValues, bloscFromStream/unzipFromStream), skipping payloads,
// and refuses every length that does not fit in the bytes left, every count that cannot be
// met by the file's size, and every flag the reader would misread. What OpenVDB then allocates
// is bounded by the file: strings, metadata and compressed chunks by their bytes in the file,
// and tree nodes by the node masks the file holds (each leaf costs at least 129 bytes of file).
#include "io/vdb_precheck.h"

#include <sdfcloth/util/errors.h>

#include <openvdb/io/Compression.h>
#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/math/Maps.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <string_view>
#include <vector>

namespace sdfcloth {
namespace {

constexpr std::uint64_t kWindowBytes = 1 << 20;
/// Strings longer than this are skipped, not read: no type or map name is that long.
constexpr std::uint32_t kMaxKeptString = 4096;
/// The oldest format checked: 222 (OpenVDB 3.0, 2014) made compression per grid and added
/// node-mask compression; older files take other code paths in OpenVDB.
constexpr std::uint32_t kOldestFileVersion = openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION;

std::string quote(const std::string& s)
{
    std::string q = s.substr(0, 60);
    for (char& c : q) {
        if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
    }
    return "'" + q + (s.size() > 60 ? "...'" : "'");
}

std::uint32_t le32(const unsigned char* p)
{
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

std::uint64_t popcount(const unsigned char* bits, std::size_t bytes)
{
    std::uint64_t n = 0;
    for (std::size_t i = 0; i < bytes; ++i) n += std::uint64_t(__builtin_popcount(bits[i]));
    return n;
}

/// The file through a window of kWindowBytes: most of the walk is small headers between
/// payloads it skips, and a skip inside the window costs nothing. Failures name the offset and
/// what was being read, after the context (the grid being walked).
class Reader {
public:
    Reader(const std::string& path, std::uint64_t size) : path_(path), size_(size), in_(path, std::ios::binary)
    {
        if (!in_) throw IoError(path + ": cannot open: " + std::strerror(errno));
    }

    const std::string& path() const { return path_; }
    std::uint64_t pos() const { return pos_; }
    std::uint64_t size() const { return size_; }
    std::uint64_t left() const { return size_ - pos_; }
    void setContext(std::string c) { context_ = std::move(c); }
    void seek(std::uint64_t at) { pos_ = at; } // callers check at <= size()

    [[noreturn]] void fail(std::string_view what) const { fail(what, pos_); }
    [[noreturn]] void fail(std::string_view what, std::uint64_t at) const
    {
        throw FormatError(path_ + ": cannot read VDB file: " + context_ + (context_.empty() ? "" : " ") +
                          std::string(what) + " (offset " + std::to_string(at) + ")");
    }

    void need(std::uint64_t n, std::string_view what) const
    {
        if (n > left()) {
            fail(std::string(what) + " needs " + std::to_string(n) + " bytes, the file has " + std::to_string(left()) +
                 " left (truncated or corrupt)");
        }
    }
    void skip(std::uint64_t n, std::string_view what)
    {
        need(n, what);
        pos_ += n;
    }
    /// n (<= kWindowBytes) bytes at pos(), valid until the next call; does not advance.
    const unsigned char* peek(std::size_t n, std::string_view what)
    {
        need(n, what);
        if (pos_ < winStart_ || pos_ + n > winStart_ + win_.size()) {
            const std::uint64_t len = std::min<std::uint64_t>(kWindowBytes, size_ - pos_);
            win_.resize(std::size_t(len));
            in_.clear();
            in_.seekg(std::streamoff(pos_));
            in_.read(reinterpret_cast<char*>(win_.data()), std::streamsize(len));
            if (std::uint64_t(in_.gcount()) != len) {
                throw IoError(path_ + ": read failed at offset " + std::to_string(pos_) + " (file shrank?)");
            }
            winStart_ = pos_;
        }
        return win_.data() + (pos_ - winStart_);
    }
    const unsigned char* take(std::size_t n, std::string_view what)
    {
        const unsigned char* p = peek(n, what);
        pos_ += n;
        return p;
    }
    template <typename T>
    T get(std::string_view what)
    {
        T v;
        std::memcpy(&v, take(sizeof(T), what), sizeof(T));
        return v;
    }
    /// openvdb::readString(): a uint32 length, then that many bytes. One longer than
    /// kMaxKeptString is skipped, and `whole` says so.
    std::string string(std::string_view what, bool* whole = nullptr)
    {
        const std::uint64_t at = pos_;
        const auto n = get<std::uint32_t>(what);
        if (n > left()) {
            fail(std::string(what) + " declares " + std::to_string(n) + " bytes, the file has " +
                     std::to_string(left()) + " left (corrupt length)",
                 at);
        }
        if (whole) *whole = n <= kMaxKeptString;
        if (n > kMaxKeptString) {
            pos_ += n;
            return {};
        }
        const unsigned char* p = take(n, what);
        return std::string(reinterpret_cast<const char*>(p), n);
    }

private:
    std::string path_;
    std::uint64_t size_;
    std::ifstream in_;
    std::uint64_t pos_ = 0;
    std::uint64_t winStart_ = 0;
    std::vector<unsigned char> win_;
    std::string context_;
};

/// How a tree's values are stored (every grid type checked is a Tree4<T, 5, 4, 3>).
struct ValueLayout {
    std::size_t bytes = 0;     // sizeof(ValueType)
    std::size_t halfBytes = 0; // as saved with saveFloatAsHalf (== bytes for non-real types)
    bool real = false;         // io::RealToHalf<ValueType>::isReal
    bool isBool = false;       // C++ bools: a byte other than 0 or 1 is undefined behaviour
    enum class Leaf { Values, Bool, Mask } leaf = Leaf::Values;
};

bool layoutOf(const std::string& type, ValueLayout& out)
{
    using L = ValueLayout::Leaf;
    const struct {
        std::string type;
        ValueLayout layout;
    } known[] = {
        {openvdb::FloatGrid::gridType(), {4, 2, true, false, L::Values}},
        {openvdb::DoubleGrid::gridType(), {8, 2, true, false, L::Values}},
        {openvdb::Int32Grid::gridType(), {4, 4, false, false, L::Values}},
        {openvdb::Int64Grid::gridType(), {8, 8, false, false, L::Values}},
        {openvdb::Vec3IGrid::gridType(), {12, 12, false, false, L::Values}},
        {openvdb::Vec3SGrid::gridType(), {12, 6, true, false, L::Values}},
        {openvdb::Vec3DGrid::gridType(), {24, 6, true, false, L::Values}},
        {openvdb::BoolGrid::gridType(), {1, 1, false, true, L::Bool}},
        {openvdb::MaskGrid::gridType(), {1, 1, false, true, L::Mask}},
    };
    for (const auto& k : known) {
        if (k.type == type) {
            out = k.layout;
            return true;
        }
    }
    return false;
}

// Node sizes of Tree4<T, 5, 4, 3>.
constexpr std::size_t kUpperValues = 32768, kLowerValues = 4096, kLeafValues = 512;
constexpr std::size_t kLeafMaskBytes = kLeafValues / 8;
constexpr std::int32_t kRootChildDim = 4096; // 1 << (5 + 4 + 3)

class Walker {
public:
    Walker(const std::string& path, std::uint64_t size) : r_(path, size) {}

    void run()
    {
        header();
        metaMap("file metadata");
        grids();
    }

private:
    Reader r_;
    bool hasOffsets_ = false;
    std::map<std::string, std::size_t> typedMetaBytes_; // registered fixed-size metadata types
    // The grid being walked:
    std::string grid_; // "grid 'name'", for messages
    std::uint32_t compression_ = 0;
    bool half_ = false;
    ValueLayout layout_;

    /// Archive::readHeader.
    void header()
    {
        if (r_.size() == 0) throw FormatError(r_.path() + ": empty file, not a VDB file");
        static const unsigned char kMagic[8] = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0}; // OPENVDB_MAGIC, int64 LE
        if (r_.size() < 8 || std::memcmp(r_.peek(8, "magic number"), kMagic, 8) != 0) {
            throw FormatError(r_.path() + ": not a VDB file (bad magic number at offset 0)");
        }
        r_.skip(8, "magic number");
        const std::uint64_t at = r_.pos();
        const auto version = r_.get<std::uint32_t>("file format version");
        if (version < kOldestFileVersion || version > openvdb::OPENVDB_FILE_VERSION) {
            r_.fail("file format version " + std::to_string(version) + " is not one this reader checks (" +
                        std::to_string(kOldestFileVersion) + " to " + std::to_string(openvdb::OPENVDB_FILE_VERSION) +
                        ", written by OpenVDB 3.0 and later)",
                    at);
        }
        r_.skip(8, "library version");
        const auto offsets = r_.get<std::uint8_t>("grid offsets flag");
        if (offsets > 1) r_.fail("grid offsets flag is " + std::to_string(offsets) + ", not 0 or 1", r_.pos() - 1);
        hasOffsets_ = offsets == 1;
        r_.skip(36, "UUID"); // 36 ASCII characters, not checked by OpenVDB either
    }

    std::size_t typedMetaBytes(const std::string& type)
    {
        auto it = typedMetaBytes_.find(type);
        if (it != typedMetaBytes_.end()) return it->second;
        const std::size_t bytes = openvdb::Metadata::createMetadata(type)->size();
        typedMetaBytes_[type] = bytes;
        return bytes;
    }

    /// MetaMap::readMeta: a uint32 count, then per item a name, a type name and the value
    /// (Metadata::read: a uint32 byte count, then the value). OpenVDB's loop checks nothing.
    void metaMap(const std::string& what)
    {
        const std::uint64_t at = r_.pos();
        const auto count = r_.get<std::uint32_t>(what + " count");
        constexpr std::uint64_t kMinItemBytes = 12; // two empty strings and a zero size
        if (count > r_.left() / kMinItemBytes) {
            r_.fail(what + " declares " + std::to_string(count) + " items, more than the " + std::to_string(r_.left()) +
                        " bytes left can hold",
                    at);
        }
        for (std::uint32_t i = 0; i < count; ++i) {
            const std::string name = r_.string(what + " item name");
            bool wholeType = true;
            const std::string type = r_.string(what + " " + quote(name) + " type name", &wholeType);
            const std::string item = what + " " + quote(name) + " (" + quote(type) + ")";
            const std::uint64_t sizeAt = r_.pos();
            const auto bytes = r_.get<std::uint32_t>(item + " size");
            if (bytes > r_.left()) {
                r_.fail(item + " declares " + std::to_string(bytes) + " bytes, the file has " +
                            std::to_string(r_.left()) + " left (corrupt size)",
                        sizeAt);
            }
            const bool registered = wholeType && openvdb::Metadata::isRegisteredType(type);
            if (!registered || type == openvdb::StringMetadata::staticTypeName()) {
                r_.skip(bytes, item); // UnknownMetadata and StringMetadata read exactly `bytes`
            } else if (type == openvdb::io::DelayedLoadMetadata::staticTypeName()) {
                delayedLoadMeta(item, bytes);
            } else {
                // TypedMetadata<T>::readValue reads sizeof(T), whatever the size field says.
                const std::size_t expect = typedMetaBytes(type);
                if (bytes != expect) {
                    r_.fail(item + " has size " + std::to_string(bytes) + ", not " + std::to_string(expect), sizeAt);
                }
                const unsigned char* v = r_.take(bytes, item);
                if (type == openvdb::BoolMetadata::staticTypeName() && v[0] > 1) {
                    r_.fail(item + " is a bool stored as " + std::to_string(v[0]), r_.pos() - 1);
                }
            }
        }
    }

    /// DelayedLoadMetadata::readValue: a leaf count, one mask byte per leaf, then one
    /// compressed size (int64) per leaf or none (a size field of 0xffffffff); each array raw
    /// (size field 0) or as a blosc chunk of that many bytes; what is left of the item is
    /// skipped. OpenVDB sizes both arrays by the count alone, so the count is held to what the
    /// file could hold in leaves (each at least a 64-byte mask).
    void delayedLoadMeta(const std::string& item, std::uint32_t bytes)
    {
        if (bytes == 0) return;
        const std::uint64_t start = r_.pos(), end = start + bytes;
        const auto inside = [&](std::uint64_t n, const std::string& what) {
            if (r_.pos() + n > end) r_.fail(what + " runs past the item's " + std::to_string(bytes) + " bytes");
        };
        inside(4, item + " leaf count");
        const std::uint64_t countAt = r_.pos();
        const auto count = r_.get<std::uint32_t>(item + " leaf count");
        if (count > r_.size() / kLeafMaskBytes) {
            r_.fail(item + " declares " + std::to_string(count) + " leaves, more than a file of " +
                        std::to_string(r_.size()) + " bytes can hold",
                    countAt);
        }
        for (const std::uint64_t elementBytes : {std::uint64_t(1), std::uint64_t(8)}) {
            const std::string what = item + (elementBytes == 1 ? " mask array" : " compressed-size array");
            inside(4, what + " size");
            const auto packed = r_.get<std::uint32_t>(what + " size");
            if (elementBytes == 8 && packed == std::numeric_limits<std::uint32_t>::max()) break; // none stored
            const std::uint64_t raw = std::uint64_t(count) * elementBytes;
            inside(packed == 0 ? raw : packed, what);
            // compression::bloscCompress pads arrays under 128 bytes to 128.
            if (packed != 0) bloscHeader(packed, raw, what, /*padTo=*/128);
            r_.skip(packed == 0 ? raw : packed, what);
        }
        r_.seek(end); // inside end, checked above
    }

    /// A blosc chunk of `packed` bytes must say that it is `packed` bytes long and holds `raw`
    /// bytes (or padTo, when raw is less): blosc_decompress_ctx() trusts its header, not the
    /// size of the buffer it gets, and DelayedLoadMetadata sizes its arrays by the header.
    void bloscHeader(std::uint64_t packed, std::uint64_t raw, std::string_view what, std::uint64_t padTo = 0)
    {
        constexpr std::size_t kHeader = 16; // BLOSC_MIN_HEADER_LENGTH
        if (packed < kHeader) {
            r_.fail(std::string(what) + ": a blosc chunk of " + std::to_string(packed) + " bytes, shorter than its header");
        }
        const unsigned char* h = r_.peek(kHeader, what);
        const std::uint32_t nbytes = le32(h + 4), cbytes = le32(h + 12);
        if (nbytes != raw && !(raw < padTo && nbytes == padTo)) {
            r_.fail(std::string(what) + ": a blosc chunk of " + std::to_string(nbytes) + " bytes decompressed, " +
                    std::to_string(raw) + " expected");
        }
        if (cbytes != packed) {
            r_.fail(std::string(what) + ": a blosc chunk that says it is " + std::to_string(cbytes) +
                    " bytes long, its size field says " + std::to_string(packed));
        }
    }

    void grids()
    {
        const std::uint64_t at = r_.pos();
        const auto count = r_.get<std::int32_t>("grid count");
        constexpr std::uint64_t kMinDescriptorBytes = 12 + 24; // three strings, three offsets
        if (count < 0 || std::uint64_t(count) > r_.left() / kMinDescriptorBytes) {
            r_.fail("grid count " + std::to_string(count) + " does not fit in the " + std::to_string(r_.left()) +
                        " bytes left",
                    at);
        }
        for (std::int32_t i = 0; i < count; ++i) grid(i);
        r_.setContext("");
    }

    /// GridDescriptor::read, then Archive::readGrid.
    void grid(std::int32_t index)
    {
        r_.setContext("grid " + std::to_string(index));
        const std::string name = r_.string("name");
        grid_ = "grid " + quote(name);
        r_.setContext(grid_);
        bool wholeType = true;
        std::string type = r_.string("type name", &wholeType);
        static const std::string kHalf = "_HalfFloat"; // GridDescriptor's suffix for saveFloatAsHalf
        half_ = type.size() >= kHalf.size() && type.compare(type.size() - kHalf.size(), kHalf.size(), kHalf) == 0;
        if (half_) type.resize(type.size() - kHalf.size());
        const std::string parent = r_.string("instance parent name");
        if (!wholeType || !openvdb::GridBase::isRegistered(type)) {
            r_.fail("holds a grid type this build of OpenVDB does not know: " + quote(type));
        }
        const std::uint64_t offsetsAt = r_.pos();
        const auto gridPos = r_.get<std::int64_t>("grid offset");
        const auto blockPos = r_.get<std::int64_t>("block offset");
        const auto endPos = r_.get<std::int64_t>("end offset");
        const bool instance = !parent.empty();
        if (hasOffsets_) {
            // File::readGrid() seeks to gridPos and File::open() to endPos for the next
            // descriptor: both must be where this walk is, or OpenVDB reads other bytes.
            const auto sz = std::int64_t(r_.size());
            if (gridPos != std::int64_t(r_.pos()) || endPos < gridPos || endPos > sz ||
                (!instance && (blockPos < gridPos || blockPos > endPos))) {
                r_.fail("has offsets grid " + std::to_string(gridPos) + ", block " + std::to_string(blockPos) +
                            ", end " + std::to_string(endPos) + ": not in order inside the file of " +
                            std::to_string(sz) + " bytes, from the descriptor's end at " + std::to_string(r_.pos()),
                        offsetsAt);
            }
        }

        // Archive::readGrid: compression flags, metadata, transform, then the tree.
        const std::uint64_t compressionAt = r_.pos();
        compression_ = r_.get<std::uint32_t>("compression flags");
        using namespace openvdb::io;
        if ((compression_ & ~std::uint32_t(COMPRESS_ZIP | COMPRESS_ACTIVE_MASK | COMPRESS_BLOSC)) != 0 ||
            ((compression_ & COMPRESS_ZIP) && (compression_ & COMPRESS_BLOSC))) {
            r_.fail("has unknown compression flags " + std::to_string(compression_), compressionAt);
        }
        metaMap("metadata");
        transform(0);
        if (!instance) {
            if (!layoutOf(type, layout_)) {
                r_.fail("is of type " + quote(type) + ", which sdfcloth does not read (scalar, vector, bool " +
                        "and mask grids only)");
            }
            tree(blockPos);
        }
        if (hasOffsets_ && std::int64_t(r_.pos()) != endPos) {
            r_.fail("ends here, its descriptor says at " + std::to_string(endPos));
        }
    }

    /// math::Transform::read (file version >= 219): a map type name, then the map.
    void transform(int depth)
    {
        const std::uint64_t at = r_.pos();
        const std::string type = r_.string("transform map type");
        namespace m = openvdb::math;
        if (type == m::AffineMap::mapType() || type == m::UnitaryMap::mapType()) {
            r_.skip(16 * 8, "transform (4x4 matrix)");
        } else if (type == m::ScaleMap::mapType() || type == m::UniformScaleMap::mapType()) {
            r_.skip(5 * 24, "transform (scale)");
        } else if (type == m::TranslationMap::mapType()) {
            r_.skip(24, "transform (translation)");
        } else if (type == m::ScaleTranslateMap::mapType() || type == m::UniformScaleTranslateMap::mapType()) {
            r_.skip(6 * 24, "transform (scale and translation)");
        } else if (type == m::NonlinearFrustumMap::mapType() && depth < 4) {
            r_.skip(48 + 16, "transform (frustum box, taper and depth)");
            transform(depth + 1); // the frustum's second, linear map
        } else {
            r_.fail("has unknown transform map type " + quote(type), at);
        }
    }

    struct RootChild {
        std::array<std::int32_t, 3> origin;
        std::vector<std::uint16_t> leafActive; // active voxels of each leaf, in file order
    };

    /// Tree::readTopology, then Tree::readBuffers.
    void tree(std::int64_t blockPos)
    {
        const std::uint64_t at = r_.pos();
        const auto buffers = r_.get<std::int32_t>("tree buffer count");
        if (buffers != 1) r_.fail("has " + std::to_string(buffers) + " tree buffers, not 1", at);

        // RootNode::readTopology: background, tile and child counts, tiles, children.
        value("background value");
        const std::uint64_t countsAt = r_.pos();
        const auto numTiles = r_.get<std::uint32_t>("root tile count");
        const auto numChildren = r_.get<std::uint32_t>("root child count");
        const std::uint64_t tileBytes = 12 + layout_.bytes + 1;
        const std::uint64_t minChildBytes = 12 + 2 * kUpperValues / 8 + 1;
        if (numTiles > r_.left() / tileBytes ||
            numChildren > (r_.left() - std::uint64_t(numTiles) * tileBytes) / minChildBytes) {
            r_.fail("root declares " + std::to_string(numTiles) + " tiles and " + std::to_string(numChildren) +
                        " children, more than the " + std::to_string(r_.left()) + " bytes left can hold",
                    countsAt);
        }
        std::set<std::array<std::int32_t, 3>> keys;
        const auto key = [&](const char* what) {
            const std::uint64_t keyAt = r_.pos();
            std::array<std::int32_t, 3> k;
            std::memcpy(k.data(), r_.take(12, what), 12);
            for (const std::int32_t c : k) {
                if (c % kRootChildDim != 0) r_.fail(std::string(what) + " is not a multiple of 4096", keyAt);
            }
            // RootNode keeps one entry per origin: a repeat would leak the first and put the
            // buffers out of step with the topology.
            if (!keys.insert(k).second) r_.fail(std::string(what) + " repeats an earlier one", keyAt);
            return k;
        };
        for (std::uint32_t i = 0; i < numTiles; ++i) {
            key("root tile origin");
            value("root tile value");
            const auto active = r_.get<std::uint8_t>("root tile active flag");
            if (active > 1) r_.fail("root tile active flag is " + std::to_string(active), r_.pos() - 1);
        }
        std::vector<RootChild> children(numChildren);
        for (RootChild& c : children) {
            c.origin = key("root child origin");
            internalTopology(kUpperValues, c.leafActive);
        }
        if (hasOffsets_ && std::int64_t(r_.pos()) != blockPos) {
            r_.fail("topology ends here, its descriptor says the buffers start at " + std::to_string(blockPos));
        }

        // RootNode::readBuffers visits its table, a std::map ordered by Coord, in key order.
        std::sort(children.begin(), children.end(),
                  [](const RootChild& a, const RootChild& b) { return a.origin < b.origin; });
        for (const RootChild& c : children) {
            for (const std::uint16_t active : c.leafActive) leafBuffers(active);
        }
    }

    /// One value of the tree's type, stored whole (not as half).
    void value(const char* what)
    {
        const unsigned char* v = r_.take(layout_.bytes, what);
        if (layout_.isBool && v[0] > 1) {
            r_.fail(std::string(what) + " is a bool stored as " + std::to_string(v[0]), r_.pos() - 1);
        }
    }

    /// InternalNode::readTopology: child mask, value mask, the node's values, then each child
    /// in child-mask order.
    void internalTopology(std::size_t numValues, std::vector<std::uint16_t>& leafActive)
    {
        const std::size_t maskBytes = numValues / 8;
        const unsigned char* c = r_.take(maskBytes, "internal node child mask");
        const std::vector<unsigned char> childMask(c, c + maskBytes);
        const std::uint64_t active = popcount(r_.take(maskBytes, "internal node value mask"), maskBytes);
        compressedValues(numValues, active, "internal node values");
        for (std::size_t byte = 0; byte < maskBytes; ++byte) {
            for (unsigned bit = 0; bit < 8; ++bit) {
                if (!(childMask[byte] & (1u << bit))) continue;
                if (numValues == kUpperValues) {
                    internalTopology(kLowerValues, leafActive);
                } else {
                    // LeafNode::readTopology: the value mask (ValueMask leaves: the values).
                    leafActive.push_back(std::uint16_t(popcount(r_.take(kLeafMaskBytes, "leaf mask"), kLeafMaskBytes)));
                }
            }
        }
    }

    /// LeafNode::readBuffers. The value mask is skipped, not read, because io::File's stream is
    /// seekable: the number of values saved comes from the mask read with the topology.
    void leafBuffers(std::uint16_t active)
    {
        using L = ValueLayout::Leaf;
        switch (layout_.leaf) {
        case L::Values:
            r_.skip(kLeafMaskBytes, "leaf value mask");
            compressedValues(kLeafValues, active, "leaf values");
            break;
        case L::Bool: // LeafNode<bool>: value mask, origin, value bits
            r_.skip(kLeafMaskBytes + 12 + kLeafMaskBytes, "bool leaf");
            break;
        case L::Mask: // LeafNode<ValueMask>: value bits, origin
            r_.skip(kLeafMaskBytes + 12, "mask leaf");
            break;
        }
    }

    /// io::readCompressedValues: a flag saying which inactive values are implied, those values,
    /// a selection mask, then the saved values as one chunk (io::readData: blosc, else zip,
    /// else raw), a compressed chunk after an int64 size that is negative for data kept raw.
    void compressedValues(std::size_t numValues, std::uint64_t active, const char* what)
    {
        using namespace openvdb::io;
        const std::uint64_t flagAt = r_.pos();
        const auto flag = r_.get<std::int8_t>(what);
        if (flag < NO_MASK_OR_INACTIVE_VALS || flag > NO_MASK_AND_ALL_VALS) {
            r_.fail(std::string(what) + " have compression flag " + std::to_string(flag) + ", not 0 to 6", flagAt);
        }
        if (flag == NO_MASK_AND_ONE_INACTIVE_VAL || flag == MASK_AND_ONE_INACTIVE_VAL || flag == MASK_AND_TWO_INACTIVE_VALS) {
            value("inactive value");
            if (flag == MASK_AND_TWO_INACTIVE_VALS) value("second inactive value");
        }
        if (flag == MASK_AND_NO_INACTIVE_VALS || flag == MASK_AND_ONE_INACTIVE_VAL || flag == MASK_AND_TWO_INACTIVE_VALS) {
            r_.skip(numValues / 8, "selection mask");
        }
        const bool maskCompressed = (compression_ & COMPRESS_ACTIVE_MASK) != 0;
        const std::uint64_t count = (maskCompressed && flag != NO_MASK_AND_ALL_VALS) ? active : numValues;
        const bool asHalf = half_ && layout_.real;
        if (asHalf && count == 0) return; // HalfReader reads nothing at all for no values
        const std::uint64_t bytes = count * (asHalf ? layout_.halfBytes : layout_.bytes);

        if (!(compression_ & (COMPRESS_BLOSC | COMPRESS_ZIP))) {
            rawValues(bytes, what);
            return;
        }
        const std::uint64_t sizeAt = r_.pos();
        const auto n = r_.get<std::int64_t>(what);
        if (n <= 0) {
            if (n == std::numeric_limits<std::int64_t>::min() || std::uint64_t(-n) != bytes) {
                r_.fail(std::string(what) + " are a raw chunk of " + std::to_string(n) + " bytes (negated), -" +
                            std::to_string(bytes) + " expected",
                        sizeAt);
            }
            rawValues(bytes, what);
            return;
        }
        if (std::uint64_t(n) > r_.left()) {
            r_.fail(std::string(what) + " are a chunk of " + std::to_string(n) + " bytes, the file has " +
                        std::to_string(r_.left()) + " left (corrupt size)",
                    sizeAt);
        }
        if (compression_ & COMPRESS_BLOSC) bloscHeader(std::uint64_t(n), bytes, what);
        r_.skip(std::uint64_t(n), what);
    }

    void rawValues(std::uint64_t bytes, const char* what)
    {
        if (!layout_.isBool) {
            r_.skip(bytes, what);
            return;
        }
        r_.need(bytes, what);
        while (bytes > 0) {
            const std::size_t n = std::size_t(std::min<std::uint64_t>(bytes, kWindowBytes));
            const unsigned char* v = r_.peek(n, what);
            for (std::size_t i = 0; i < n; ++i) {
                if (v[i] > 1) r_.fail(std::string(what) + " hold a bool stored as " + std::to_string(v[i]), r_.pos() + i);
            }
            r_.skip(n, what);
            bytes -= n;
        }
    }
};

} // namespace

void precheckVdb(const std::string& path, std::uintmax_t fileSize)
{
    Walker(path, fileSize).run();
}

} // namespace sdfcloth

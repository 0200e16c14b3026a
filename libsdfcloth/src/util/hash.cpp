#include <sdfcloth/util/errors.h>
#include <sdfcloth/util/hash.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>
#include <xxhash.h>

namespace sdfcloth {
namespace {

std::string format(XXH128_hash_t h)
{
    char buf[48];
    std::snprintf(buf, sizeof buf, "xxh3-128:%016llx%016llx", (unsigned long long)h.high64,
                  (unsigned long long)h.low64);
    return buf;
}

} // namespace

std::string contentHash(const void* data, std::size_t size)
{
    return format(XXH3_128bits(data, size));
}

std::string fileContentHash(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        const int err = errno;
        throw IoError(path + (err == ENOENT ? std::string(": file not found") : ": cannot read: " + std::string(std::strerror(err))));
    }
    XXH3_state_t* state = XXH3_createState();
    XXH3_128bits_reset(state);
    std::vector<char> buf(1 << 20);
    while (in) {
        in.read(buf.data(), std::streamsize(buf.size()));
        XXH3_128bits_update(state, buf.data(), std::size_t(in.gcount()));
    }
    const bool ok = in.eof();
    const XXH128_hash_t h = XXH3_128bits_digest(state);
    XXH3_freeState(state);
    if (!ok) throw IoError(path + ": read error while hashing");
    return format(h);
}

} // namespace sdfcloth

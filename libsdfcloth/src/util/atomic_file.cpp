#include <sdfcloth/util/atomic_file.h>
#include <sdfcloth/util/errors.h>

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

namespace sdfcloth {
namespace {

std::string tempPathFor(const std::string& path)
{
    namespace fs = std::filesystem;
    const fs::path target(path);
    // Hidden, unique, and recognisable as ours if a SIGKILL ever strands one.
    std::random_device rd;
    char suffix[32];
    std::snprintf(suffix, sizeof suffix, ".%08x.tmp", rd());
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    return (dir / ("." + target.filename().string() + suffix)).string();
}

/// Flushes a file (or folder) to disk; throws IoError naming `what` when that fails, since
/// a rename over the old file is only safe once the new bytes are durable.
void fsyncPath(const std::string& path, const std::string& what)
{
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0) throw IoError(what + ": cannot open '" + path + "' to flush it: " + std::strerror(errno));
    const int rc = ::fsync(fd);
    const int err = errno;
    ::close(fd);
    if (rc != 0 && err != EINVAL) { // EINVAL: the file system cannot fsync (e.g. some FUSE)
        throw IoError(what + ": cannot flush '" + path + "' to disk: " + std::strerror(err));
    }
}

} // namespace

void writeFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tempPath)>& write)
{
    namespace fs = std::filesystem;
    const fs::path target(path);
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
        throw IoError(path + ": output folder '" + dir.string() + "' does not exist");
    }
    const std::string temp = tempPathFor(path);
    try {
        write(temp);
        if (!fs::exists(temp, ec)) {
            throw IoError(path + ": nothing was written");
        }
        fsyncPath(temp, path);
        if (std::rename(temp.c_str(), path.c_str()) != 0) {
            throw IoError(path + ": cannot rename temp file into place: " + std::strerror(errno));
        }
        // The rename itself is durable once the folder is flushed; a failure here leaves the
        // complete new file in place, so it is not worth failing the write for.
        try {
            fsyncPath(dir.string(), path);
        } catch (const IoError&) {
        }
    } catch (...) {
        fs::remove(temp, ec);
        throw;
    }
}

void writeFileAtomically(const std::string& path, const std::string& content)
{
    writeFileAtomically(path, [&](const std::string& temp) {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        if (!out) throw IoError(path + ": cannot create '" + temp + "': " + std::strerror(errno));
        out.write(content.data(), std::streamsize(content.size()));
        out.flush();
        if (!out) throw IoError(path + ": write failed: " + std::strerror(errno));
    });
}

} // namespace sdfcloth

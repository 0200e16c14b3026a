#include "report_util.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace fs = std::filesystem;

namespace sdfcloth::cli {

std::string sci(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3e", v);
    return buf;
}

std::string plotScript(const std::string& name)
{
    std::error_code ec;
#ifdef SDFCLOTH_PLOT_DIR
    const fs::path source = fs::path(SDFCLOTH_PLOT_DIR) / name;
    if (fs::is_regular_file(source, ec)) return source.string();
#endif
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path installed = exe.parent_path().parent_path() / "share" / "sdfcloth" / name;
        if (fs::is_regular_file(installed, ec)) return installed.string();
    }
    return "";
}

int runProgram(const std::vector<std::string>& args)
{
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) return -1;
    int status = 0;
    while (waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR) return -1;
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string drawWithPython(const std::string& script, const std::vector<std::string>& args, const std::string& what)
{
    const std::string path = plotScript(script);
    const char* pyEnv = std::getenv("SDFCLOTH_PYTHON");
    const std::string python = pyEnv && *pyEnv ? pyEnv : "/usr/bin/python3";
    if (path.empty()) return what + " not drawn: tools/plot/" + script + " not found";
    if (::access(python.c_str(), X_OK) != 0)
        return what + " not drawn: " + python + " not found (install python3 and python3-matplotlib)";
    std::vector<std::string> argv{python, path};
    argv.insert(argv.end(), args.begin(), args.end());
    const int rc = runProgram(argv);
    if (rc != 0) {
        return what + " not drawn: " + python + " " + path + " failed (exit " + std::to_string(rc) +
               "; is python3-matplotlib installed?)";
    }
    return "";
}

} // namespace sdfcloth::cli

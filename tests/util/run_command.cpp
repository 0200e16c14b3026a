#include "util/run_command.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <fcntl.h>
#include <fstream>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char** environ;

namespace sdfcloth::test {
namespace {
std::string slurpAndRemove(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    std::remove(path.c_str());
    return ss.str();
}
} // namespace

ChildProcess::ChildProcess(const std::vector<std::string>& argv, int outFd, int errFd)
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    if (outFd >= 0) posix_spawn_file_actions_adddup2(&fa, outFd, 1);
    else posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    if (errFd >= 0) posix_spawn_file_actions_adddup2(&fa, errFd, 2);
    else posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_t pid = -1;
    mStarted = !argv.empty() && posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ) == 0;
    if (mStarted) mPid = pid;
    posix_spawn_file_actions_destroy(&fa);
}

ChildProcess::~ChildProcess() { kill(); }

bool ChildProcess::running()
{
    if (mPid < 0) return false;
    if (::waitpid(mPid, &mStatus, WNOHANG) == mPid) {
        mPid = -1;
        return false;
    }
    return true;
}

bool ChildProcess::signal(int sig)
{
    if (!running()) return false;
    ::kill(mPid, sig);
    return true;
}

int ChildProcess::wait(double timeoutSeconds, bool* timedOut)
{
    if (timedOut) *timedOut = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutSeconds);
    while (running()) {
        if (std::chrono::steady_clock::now() > deadline) {
            if (timedOut) *timedOut = true;
            kill();
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return mStatus;
}

bool ChildProcess::kill()
{
    if (!running()) return false;
    ::kill(mPid, SIGKILL);
    ::waitpid(mPid, &mStatus, 0);
    mPid = -1;
    return true;
}

CommandResult runCommand(const std::vector<std::string>& argv, double timeoutSeconds)
{
    CommandResult r;
    char outPath[] = "/tmp/sdfcloth-test-out-XXXXXX";
    char errPath[] = "/tmp/sdfcloth-test-err-XXXXXX";
    const int outFd = ::mkstemp(outPath), errFd = ::mkstemp(errPath);
    int status = 0;
    bool started;
    {
        ChildProcess child(argv, outFd, errFd);
        ::close(outFd);
        ::close(errFd);
        started = child.started();
        if (started) status = child.wait(timeoutSeconds, &r.timedOut);
    }
    if (!started) {
        r.err = "cannot start " + (argv.empty() ? std::string("(no program)") : argv[0]);
        slurpAndRemove(outPath);
        slurpAndRemove(errPath);
        return r;
    }
    if (WIFEXITED(status)) r.exitCode = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    r.out = slurpAndRemove(outPath);
    r.err = slurpAndRemove(errPath);
    return r;
}

} // namespace sdfcloth::test

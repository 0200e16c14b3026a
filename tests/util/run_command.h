// Runs a program the way a user would (for CLI tests): argv in, exit code and output out; or
// starts one in the background to interrupt or kill it (ChildProcess).
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace sdfcloth::test {

struct CommandResult {
    int exitCode = -1;     ///< the program's exit status; -1 when killed (timeout, signal)
    bool timedOut = false;
    int signal = 0;        ///< the signal that ended it, if any (a crash shows up here)
    std::string out, err;  ///< everything written to stdout / stderr
};

/// Runs argv[0] with argv (no shell), stdin from /dev/null, killing it after timeoutSeconds.
CommandResult runCommand(const std::vector<std::string>& argv, double timeoutSeconds = 300.0);

/// argv[0] started with argv (no shell, stdin from /dev/null) and left running; SIGKILLed and
/// reaped on destruction if it still runs.
class ChildProcess {
public:
    /// stdout and stderr go to outFd and errFd (duplicated; -1: /dev/null).
    explicit ChildProcess(const std::vector<std::string>& argv, int outFd = -1, int errFd = -1);
    ~ChildProcess();
    ChildProcess(const ChildProcess&) = delete;
    ChildProcess& operator=(const ChildProcess&) = delete;

    bool started() const { return mStarted; }
    /// True while it runs; once it has ended, reaps it and keeps its wait status.
    bool running();
    /// Sends `sig` if it still runs; false if it had ended.
    bool signal(int sig);
    /// Waits for it to end (at most timeoutSeconds, then SIGKILL); its waitpid status.
    int wait(double timeoutSeconds = 1e9, bool* timedOut = nullptr);
    /// SIGKILL and reap; true when it was still running.
    bool kill();
    /// waitpid status once ended (after running() returned false, wait() or kill()).
    int status() const { return mStatus; }

private:
    pid_t mPid = -1; ///< -1: never started, or reaped
    bool mStarted = false;
    int mStatus = 0;
};

} // namespace sdfcloth::test

// Runs a program the way a user would (for CLI tests): argv in, exit code and output out.
#pragma once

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

} // namespace sdfcloth::test

// Helpers the report-writing subcommands share (compare, bench accuracy): number formatting and
// drawing a report's pictures with a matplotlib script from tools/plot/.
#pragma once

#include <string>
#include <vector>

namespace sdfcloth::cli {

/// "%.3e".
std::string sci(double v);

/// Where tools/plot/<name> is: next to the sources this executable was built from, else
/// installed beside it (<prefix>/share/sdfcloth/<name>). "" when neither exists.
std::string plotScript(const std::string& name);

/// Runs argv[0] with argv, stdout to /dev/null (stderr kept); returns the exit status, or -1
/// when it could not be started.
int runProgram(const std::vector<std::string>& args);

/// Runs `python3 tools/plot/<script> args...` (python from $SDFCLOTH_PYTHON, else
/// /usr/bin/python3). Returns "" when it drew, else why not (script or python missing, the
/// script failed: matplotlib missing); `what` names the pictures in that message.
std::string drawWithPython(const std::string& script, const std::vector<std::string>& args, const std::string& what);

} // namespace sdfcloth::cli

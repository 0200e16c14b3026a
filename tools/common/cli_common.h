// What every sdfcloth command line shares: a terminal progress bar, number formatting, and
// the mapping of library exceptions to exit codes (0 ok, 1 bad input, 2 bad usage,
// 130 interrupted).
#pragma once

#include <sdfcloth/util/progress.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

namespace sdfcloth::cli {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 1;
constexpr int kExitUsage = 2;
constexpr int kExitInterrupted = 130;

/// A one-line progress bar on stderr, redrawn in place; silent when stderr is not a terminal
/// or when disabled. Also watches SIGINT: the callback it hands out returns false after Ctrl-C,
/// so long work stops cleanly (and leaves no half-written output).
class ProgressBar {
public:
    ProgressBar(std::string label, bool enabled);
    ~ProgressBar();
    /// The ProgressCallback to pass to the library.
    ProgressCallback callback();
    /// Clears the bar line (call before printing the summary).
    void finish();

private:
    void draw(std::string_view stage, float fraction);
    std::string mLabel;
    bool mEnabled;
    bool mDrawn = false;
    std::chrono::steady_clock::time_point mStart;
};

/// True once SIGINT was received (after installInterruptHandler()).
bool interrupted();
void installInterruptHandler();

/// "1.23 M", "456 k", "789".
std::string humanCount(double n);
/// "12.3 MB" (powers of 1000, like du -h --si).
std::string humanBytes(double bytes);

/// Runs body(), catching sdfcloth::Error and other std::exceptions once: prints
/// "<program>: error: <message>" to stderr and returns the exit code.
int runGuarded(const char* program, const std::function<int()>& body);

/// What a long-running tool's main does once its arguments are parsed: limit TBB to `threads`
/// workers (0: all cores), install the SIGINT handler, then runGuarded(program, body).
int runTool(const char* program, int threads, const std::function<int()>& body);

} // namespace sdfcloth::cli

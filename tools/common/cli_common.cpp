#include "cli_common.h"

#include <sdfcloth/util/errors.h>

#include <openvdb/Exceptions.h>
#include <tbb/global_control.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <unistd.h>

namespace sdfcloth::cli {
namespace {
std::atomic<bool> gInterrupted{false};
extern "C" void onSigint(int) { gInterrupted.store(true); }
} // namespace

bool interrupted() { return gInterrupted.load(); }

void installInterruptHandler()
{
    struct sigaction sa = {};
    sa.sa_handler = onSigint;
    // The first Ctrl-C asks the work to stop at its next check; a second one (e.g. during a
    // mesh import that has no check) gets the default action and ends the process.
    sa.sa_flags = SA_RESETHAND | SA_RESTART;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
}

ProgressBar::ProgressBar(std::string label, bool enabled)
    : mLabel(std::move(label)), mEnabled(enabled && ::isatty(STDERR_FILENO)), mStart(std::chrono::steady_clock::now())
{
}

ProgressBar::~ProgressBar() { finish(); }

ProgressCallback ProgressBar::callback()
{
    return [this](std::string_view stage, float fraction) {
        if (mEnabled) draw(stage, fraction);
        return !interrupted();
    };
}

void ProgressBar::draw(std::string_view stage, float fraction)
{
    constexpr int kWidth = 30;
    const int filled = int(fraction * kWidth + 0.5f);
    std::string bar(std::size_t(std::max(0, std::min(kWidth, filled))), '#');
    bar.resize(kWidth, '.');
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - mStart).count();
    std::fprintf(stderr, "\r%s [%s] %3d%%  %-9.*s %6.1fs", mLabel.c_str(), bar.c_str(), int(fraction * 100.f + 0.5f),
                 int(stage.size()), stage.data(), elapsed);
    std::fflush(stderr);
    mDrawn = true;
}

void ProgressBar::finish()
{
    if (mDrawn) {
        std::fprintf(stderr, "\r\033[K");
        std::fflush(stderr);
        mDrawn = false;
    }
}

std::string humanCount(double n)
{
    char buf[32];
    if (n >= 1e9) std::snprintf(buf, sizeof buf, "%.2f G", n / 1e9);
    else if (n >= 1e6) std::snprintf(buf, sizeof buf, "%.2f M", n / 1e6);
    else if (n >= 1e4) std::snprintf(buf, sizeof buf, "%.1f k", n / 1e3);
    else std::snprintf(buf, sizeof buf, "%.0f", n);
    return buf;
}

std::string humanBytes(double b)
{
    char buf[32];
    if (b >= 1e9) std::snprintf(buf, sizeof buf, "%.2f GB", b / 1e9);
    else if (b >= 1e6) std::snprintf(buf, sizeof buf, "%.1f MB", b / 1e6);
    else if (b >= 1e3) std::snprintf(buf, sizeof buf, "%.1f kB", b / 1e3);
    else std::snprintf(buf, sizeof buf, "%.0f B", b);
    return buf;
}

int runGuarded(const char* program, const std::function<int()>& body)
{
    try {
        return body();
    } catch (const InterruptedError& e) {
        std::cerr << program << ": interrupted: " << e.what() << " (nothing written)\n";
        return kExitInterrupted;
    } catch (const Error& e) {
        std::cerr << program << ": error: " << e.what() << "\n";
        return kExitBadInput;
    } catch (const openvdb::Exception& e) {
        std::cerr << program << ": error: " << e.what() << "\n";
        return kExitBadInput;
    } catch (const std::bad_alloc&) {
        std::cerr << program << ": error: out of memory\n";
        return kExitBadInput;
    } catch (const std::exception& e) {
        std::cerr << program << ": error: " << e.what() << "\n";
        return kExitBadInput;
    }
}

int runTool(const char* program, int threads, const std::function<int()>& body)
{
    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0) {
        limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
    }
    installInterruptHandler();
    return runGuarded(program, body);
}

} // namespace sdfcloth::cli

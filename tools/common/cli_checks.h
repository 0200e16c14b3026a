// Option checks for the CLIs whose messages say what is wrong in one line: CLI11's own
// PositiveNumber prints its range as "0.000000 to 1797693134862315708...000000" (309 digits).
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <string>

namespace sdfcloth::cli {

/// A number > 0 ("--voxel-size: must be a number > 0, got 0"; CLI11 names the option).
inline CLI::Validator positiveNumber()
{
    return CLI::Validator(
        [](std::string& s) {
            std::size_t used = 0;
            double v = 0.0;
            try {
                v = std::stod(s, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used != s.size() || !(v > 0.0) || !std::isfinite(v)) return "must be a number > 0, got '" + s + "'";
            return std::string();
        },
        "> 0", "positive");
}

/// A whole number, > 0 or >= 0 (zeroAllowed): digits only, so a sign, a fraction or an
/// exponent is refused in one line ("--frames: must be a whole number > 0, got '2.5'").
inline CLI::Validator wholeNumber(bool zeroAllowed)
{
    const std::string bound = zeroAllowed ? ">= 0" : "> 0";
    return CLI::Validator(
        [zeroAllowed, bound](std::string& s) {
            const bool digits = !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
            const bool zero = digits && s.find_first_not_of('0') == std::string::npos;
            if (!digits || (zero && !zeroAllowed)) return "must be a whole number " + bound + ", got '" + s + "'";
            return std::string();
        },
        bound, zeroAllowed ? "non-negative" : "positive integer");
}

/// A whole number in [lo, hi] (--resolution: "--resolution: must be a whole number in [4, 65536],
/// got '0'"), the same range its library setting checks.
inline CLI::Validator wholeNumberIn(long long lo, long long hi)
{
    const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    return CLI::Validator(
        [lo, hi, range](std::string& s) {
            const bool digits = !s.empty() && s.size() <= 18 && s.find_first_not_of("0123456789") == std::string::npos;
            const long long v = digits ? std::stoll(s) : -1;
            if (!digits || v < lo || v > hi) return "must be a whole number in " + range + ", got '" + s + "'";
            return std::string();
        },
        range, "in range");
}

/// A whole number > 0 (--frames, --repeats).
inline CLI::Validator positiveInteger() { return wholeNumber(false); }

/// A whole number >= 0 (--threads: "--threads: must be a whole number >= 0, got '-1'").
inline CLI::Validator nonNegativeInteger() { return wholeNumber(true); }

} // namespace sdfcloth::cli

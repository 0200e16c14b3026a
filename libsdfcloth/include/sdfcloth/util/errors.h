// Typed exceptions thrown by libsdfcloth. Tools catch them once in main() and map them to
// exit codes (1: bad input); bindings map them to their language's exception classes.
//
// Every message names what it is about (a file path, a settings field) and what is wrong.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

namespace sdfcloth {

/// Base of everything libsdfcloth throws on purpose.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A file could not be opened, read or written (missing, permissions, disk full).
class IoError : public Error {
public:
    using Error::Error;
};

/// A file was read but its contents are not what they claim to be: truncated, garbage,
/// unsupported format, no triangles, non-finite coordinates, out-of-range indices.
class FormatError : public Error {
public:
    using Error::Error;
};

/// A settings value or argument is out of range or inconsistent (voxel size <= 0, NaN,
/// a request over the voxel budget, ...).
class ValueError : public Error {
public:
    using Error::Error;
};

/// Long work was stopped by its progress/interrupt callback.
class InterruptedError : public Error {
public:
    using Error::Error;
};

/// A setting out of its range, as a settings type's check() reports it: `key` names the field
/// as scene files do ("margin", "search.iterations"), `problem` says what is wrong ("must be
/// >= 0, got -0.001"). Each settings type checks its own fields once, in check(); its
/// validate() throws the issue as a ValueError, and the scene parser reports it at the key's
/// path in the file.
struct SettingIssue {
    std::string key;
    std::string problem;
};
using SettingCheck = std::optional<SettingIssue>;

/// A value as issues quote it: 7 significant digits (a float's: 0.005, not 0.00499999989).
std::string settingValue(double v);
/// {key, "must be >= 0, got v"} unless v is finite and >= 0 (and likewise below).
SettingCheck checkNonNegative(const char* key, float v);
/// {key, "must be > 0, got v"} unless v > 0 (infinity allowed where `allowInfinity`).
SettingCheck checkPositive(const char* key, float v, bool allowInfinity = false);
/// {key, "must be in [lo, hi), got v"} unless lo <= v < hi.
SettingCheck checkHalfOpen(const char* key, float v, float lo, float hi, const char* range);
/// The first issue of `checks` that has one, with `prefix` put before its key ("search.").
SettingCheck firstIssue(std::initializer_list<SettingCheck> checks, const std::string& prefix = "");

} // namespace sdfcloth

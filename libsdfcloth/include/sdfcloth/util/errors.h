// Typed exceptions thrown by libsdfcloth. Tools catch them once in main() and map them to
// exit codes (1: bad input); bindings map them to their language's exception classes.
//
// Every message names what it is about (a file path, a settings field) and what is wrong.
#pragma once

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

} // namespace sdfcloth

// Strict reading of a JSON document: every error names the document, the key path and what is
// wrong ("scene.json: effects.colliders[1].thickness: must be >= 0, got -0.01"). FormatError
// for structure and types (an unknown key, a string where a number goes), ValueError for a
// value out of its range. The scene parser and the robustness runner's case files read
// through it, so both say the same thing about the same mistake.
#pragma once

#include <sdfcloth/util/vec.h>

#include <nlohmann/json.hpp>

#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

namespace sdfcloth {

using Json = nlohmann::json;

/// The key path of a member ("a.b"; "b" under the root, path "") or an element ("a[3]").
std::string jsonChild(const std::string& path, const std::string& key);
std::string jsonChild(const std::string& path, std::size_t index);

/// What a value is, for messages: "a string", "an integer", "a number", "null", ...
const char* jsonTypeName(const Json& v);

/// v with a float's 7 significant digits: "0.005", not "0.00499999989".
std::string formatNumber(double v);

/// Parses `text` as one JSON document: refuses a duplicate key (nlohmann would keep the last)
/// and nesting deeper than maxDepth levels, naming the key path; a syntax error or a number
/// that overflows names the line and column. FormatError ("<source>: ...") for each.
Json parseJsonDocument(const std::string& text, const std::string& source, int maxDepth);

/// Reads values of one document. Every reader throws (FormatError or ValueError, util/errors.h)
/// with "<source>: <path>: <what>" ("(root)" for the empty path); none returns a bad value.
class JsonReader {
public:
    /// source: what every message starts with (the file's name); baseDir: the folder that
    /// relative file paths (filePath) resolve against ("" = the working directory).
    JsonReader(std::string source, std::string baseDir);

    const std::string& source() const { return mSource; }
    const std::string& baseDir() const { return mBase; }

    [[noreturn]] void formatError(const std::string& path, const std::string& what) const;
    [[noreturn]] void valueError(const std::string& path, const std::string& what) const;

    // ---- structure ------------------------------------------------------------------------
    void requireObject(const Json& v, const std::string& path) const;
    /// An object whose keys are all in `allowed` (the message lists them).
    void checkKeys(const Json& v, const std::string& path, std::initializer_list<const char*> allowed) const;
    /// The member `key` of an object, or null when it has none.
    static const Json* find(const Json& obj, const char* key);
    const Json& require(const Json& obj, const std::string& path, const char* key) const;
    const Json& requireArray(const Json& v, const std::string& path) const;
    /// read(value, its path) when obj has `key`; nothing otherwise.
    template <typename F>
    void opt(const Json& obj, const std::string& path, const char* key, F&& read) const
    {
        if (const Json* v = find(obj, key)) read(*v, jsonChild(path, key));
    }

    // ---- scalars --------------------------------------------------------------------------
    /// A finite number.
    double number(const Json& v, const std::string& path) const;
    /// A finite number in [lo, hi].
    double numberIn(const Json& v, const std::string& path, double lo, double hi) const;
    /// A finite number within a 32-bit float's range.
    float floatValue(const Json& v, const std::string& path) const;
    float positive(const Json& v, const std::string& path) const;    ///< > 0
    float nonNegative(const Json& v, const std::string& path) const; ///< >= 0
    /// An integer literal (2, not 2.0 or 2.5) in [lo, hi].
    long long integer(const Json& v, const std::string& path, long long lo, long long hi) const;
    std::string string(const Json& v, const std::string& path) const;
    bool boolean(const Json& v, const std::string& path) const;
    /// One of `names`' strings, as its value.
    template <typename E>
    E enumValue(const Json& v, const std::string& path, std::initializer_list<std::pair<const char*, E>> names) const
    {
        const std::string s = string(v, path);
        std::string list;
        for (const auto& [n, e] : names) {
            if (s == n) return e;
            list += (list.empty() ? "\"" : ", \"") + std::string(n) + "\"";
        }
        valueError(path, "unknown value \"" + s + "\" (expected one of " + list + ")");
    }
    /// [x, y, z], three floats.
    Vec3f vec3(const Json& v, const std::string& path) const;
    /// [x, y, z] of non-zero, finite length.
    Vec3f nonZeroVec3(const Json& v, const std::string& path) const;
    /// A file the document references: resolved against baseDir(), and it must exist as a
    /// regular file (IoError otherwise). Returned lexically normal.
    std::string filePath(const Json& v, const std::string& path) const;
    /// Every file filePath() has resolved: its key path and the resolved path, in reading order.
    const std::vector<std::pair<std::string, std::string>>& files() const { return mFiles; }

private:
    std::string mSource, mBase;
    mutable std::vector<std::pair<std::string, std::string>> mFiles;
};

} // namespace sdfcloth

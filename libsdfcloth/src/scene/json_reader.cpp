#include <sdfcloth/scene/json_reader.h>

#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;

namespace sdfcloth {

std::string jsonChild(const std::string& path, const std::string& key)
{
    return path.empty() ? key : path + "." + key;
}
std::string jsonChild(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

const char* jsonTypeName(const Json& v)
{
    switch (v.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::object: return "an object";
    case Json::value_t::array: return "an array";
    case Json::value_t::string: return "a string";
    case Json::value_t::boolean: return "a boolean";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned: return "an integer";
    case Json::value_t::number_float: return "a number";
    default: return "an unsupported value";
    }
}

std::string formatNumber(double v)
{
    std::ostringstream s;
    s.precision(7); // a float's significant digits: 0.005, not 0.00499999989
    s << v;
    return s.str();
}


JsonReader::JsonReader(std::string source, std::string baseDir) : mSource(std::move(source)), mBase(std::move(baseDir)) {}

void JsonReader::formatError(const std::string& path, const std::string& what) const
{
    throw FormatError(mSource + ": " + (path.empty() ? std::string("(root)") : path) + ": " + what);
}
void JsonReader::valueError(const std::string& path, const std::string& what) const
{
    throw ValueError(mSource + ": " + (path.empty() ? std::string("(root)") : path) + ": " + what);
}

void JsonReader::requireObject(const Json& v, const std::string& path) const
{
    if (!v.is_object()) formatError(path, std::string("must be an object, got ") + jsonTypeName(v));
}
/// An object whose keys are all in `allowed`.
void JsonReader::checkKeys(const Json& v, const std::string& path, std::initializer_list<const char*> allowed) const
{
    requireObject(v, path);
    for (auto it = v.begin(); it != v.end(); ++it) {
        const bool ok = std::any_of(allowed.begin(), allowed.end(),
                                    [&](const char* a) { return it.key() == a; });
        if (!ok) {
            std::string list;
            for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
            formatError(jsonChild(path, it.key()), "unknown key (allowed here: " + list + ")");
        }
    }
}
const Json* JsonReader::find(const Json& obj, const char* key)
{
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
}
const Json& JsonReader::require(const Json& obj, const std::string& path, const char* key) const
{
    const Json* v = find(obj, key);
    if (!v) formatError(jsonChild(path, key), "missing required key");
    return *v;
}
const Json& JsonReader::requireArray(const Json& v, const std::string& path) const
{
    if (!v.is_array()) formatError(path, std::string("must be an array, got ") + jsonTypeName(v));
    return v;
}

double JsonReader::number(const Json& v, const std::string& path) const
{
    if (!v.is_number()) formatError(path, std::string("must be a number, got ") + jsonTypeName(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) valueError(path, "must be finite");
    return d;
}
float JsonReader::floatValue(const Json& v, const std::string& path) const
{
    const double d = number(v, path);
    if (std::fabs(d) > double(FLT_MAX)) valueError(path, "out of the range of a 32-bit float");
    return float(d);
}
float JsonReader::positive(const Json& v, const std::string& path) const
{
    const float f = floatValue(v, path);
    if (!(f > 0.f)) valueError(path, "must be > 0, got " + formatNumber(v.get<double>()));
    return f;
}
float JsonReader::nonNegative(const Json& v, const std::string& path) const
{
    const float f = floatValue(v, path);
    if (f < 0.f) valueError(path, "must be >= 0, got " + formatNumber(v.get<double>()));
    return f;
}
/// An integer literal (2, not 2.0 or 2.5) in [lo, hi].
long long JsonReader::integer(const Json& v, const std::string& path, long long lo, long long hi) const
{
    if (!v.is_number_integer())
        formatError(path, std::string("must be an integer, got ") +
                              (v.is_number_float() ? "the number " + formatNumber(v.get<double>()) : jsonTypeName(v)));
    if (v.is_number_unsigned() && v.get<unsigned long long>() > (unsigned long long)hi)
        valueError(path, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                             std::to_string(v.get<unsigned long long>()));
    const long long i = v.get<long long>();
    if (i < lo || i > hi)
        valueError(path, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(i));
    return i;
}
std::string JsonReader::string(const Json& v, const std::string& path) const
{
    if (!v.is_string()) formatError(path, std::string("must be a string, got ") + jsonTypeName(v));
    return v.get<std::string>();
}
bool JsonReader::boolean(const Json& v, const std::string& path) const
{
    if (!v.is_boolean()) formatError(path, std::string("must be a boolean (true or false), got ") + jsonTypeName(v));
    return v.get<bool>();
}
Vec3f JsonReader::vec3(const Json& v, const std::string& path) const
{
    if (!v.is_array() || v.size() != 3)
        formatError(path, std::string("must be an array of 3 numbers [x, y, z], got ") +
                              (v.is_array() ? "an array of " + std::to_string(v.size()) : jsonTypeName(v)));
    return {floatValue(v[0], jsonChild(path, 0)), floatValue(v[1], jsonChild(path, 1)), floatValue(v[2], jsonChild(path, 2))};
}
Vec3f JsonReader::nonZeroVec3(const Json& v, const std::string& path) const
{
    const Vec3f a = vec3(v, path);
    if (!(lengthSq(a) > 0.f) || !std::isfinite(lengthSq(a))) valueError(path, "must be a non-zero, finite-length vector");
    return a;
}
/// A referenced file: resolved against the scene's folder, must exist as a regular file.
std::string JsonReader::filePath(const Json& v, const std::string& path) const
{
    const std::string s = string(v, path);
    if (s.empty()) valueError(path, "must not be empty");
    fs::path p(s);
    if (p.is_relative() && !mBase.empty()) p = fs::path(mBase) / p;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec))
        throw IoError(mSource + ": " + path + ": file not found: " + p.string() +
                      (fs::exists(p, ec) ? " (not a regular file)" : ""));
    const std::string resolved = p.lexically_normal().string();
    mFiles.emplace_back(path, resolved);
    return resolved;
}

double JsonReader::numberIn(const Json& v, const std::string& path, double lo, double hi) const
{
    const double d = number(v, path);
    if (d < lo || d > hi)
        valueError(path, "must be in [" + formatNumber(lo) + ", " + formatNumber(hi) + "], got " + formatNumber(d));
    return d;
}

namespace {

/// "line L, column C" of byte offset `pos` in `text` (1-based).
std::string lineColumn(const std::string& text, std::size_t pos)
{
    pos = std::min(pos, text.size());
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i < pos; ++i) {
        if (text[i] == '\n') { ++line; col = 1; }
        else ++col;
    }
    return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

/// nlohmann's message without its "[json.exception.xxx.nnn] " prefix.
std::string stripPrefix(const std::string& what)
{
    const auto close = what.find("] ");
    return (what.rfind("[json.exception.", 0) == 0 && close != std::string::npos) ? what.substr(close + 2) : what;
}

} // namespace

/// Parses with a nesting limit and refuses duplicate keys (nlohmann would keep the last),
/// reporting the duplicate's key path.
Json parseJsonDocument(const std::string& text, const std::string& source, int maxDepth)
{
    struct Frame {
        bool isArray = false;
        std::size_t count = 0;    // arrays: elements completed so far
        std::string key;          // objects: the key being read
        std::set<std::string> keys;
    };
    std::vector<Frame> stack;
    const auto pathOf = [&](std::size_t upTo) {
        std::string p;
        for (std::size_t i = 0; i < upTo; ++i) {
            const Frame& f = stack[i];
            p = f.isArray ? jsonChild(p, f.count) : jsonChild(p, f.key);
        }
        return p;
    };
    const auto elementDone = [&] {
        if (!stack.empty() && stack.back().isArray) ++stack.back().count;
    };
    const Json::parser_callback_t cb = [&](int /*depth*/, Json::parse_event_t ev, Json& parsed) {
        switch (ev) {
        case Json::parse_event_t::object_start:
        case Json::parse_event_t::array_start:
            if (int(stack.size()) >= maxDepth)
                throw FormatError(source + ": " + (stack.empty() ? std::string("(root)") : pathOf(stack.size())) +
                                  ": nested deeper than " + std::to_string(maxDepth) + " levels");
            stack.push_back(Frame{ev == Json::parse_event_t::array_start, 0, {}, {}});
            break;
        case Json::parse_event_t::key: { // `parsed` is the key, as a JSON string
            Frame& f = stack.back();
            std::string k = parsed.get<std::string>();
            if (!f.keys.insert(k).second)
                throw FormatError(source + ": " + jsonChild(pathOf(stack.size() - 1), k) + ": duplicate key");
            f.key = std::move(k);
            break;
        }
        case Json::parse_event_t::object_end:
        case Json::parse_event_t::array_end:
            stack.pop_back();
            elementDone();
            break;
        case Json::parse_event_t::value:
            elementDone();
            break;
        }
        return true;
    };
    try {
        return Json::parse(text, cb, /*allow_exceptions=*/true, /*ignore_comments=*/false);
    } catch (const Json::parse_error& e) {
        throw FormatError(source + ": " + stripPrefix(e.what()));
    } catch (const Json::out_of_range& e) {
        // "number overflow parsing '1e999'": find the literal to say where it is.
        std::string msg = stripPrefix(e.what());
        const auto q0 = msg.find('\''), q1 = msg.rfind('\'');
        std::string where;
        if (q0 != std::string::npos && q1 > q0) {
            const auto pos = text.find(msg.substr(q0 + 1, q1 - q0 - 1));
            if (pos != std::string::npos) where = lineColumn(text, pos) + ": ";
        }
        throw FormatError(source + ": " + where + msg + " (numbers must be finite)");
    } catch (const Json::exception& e) {
        throw FormatError(source + ": " + stripPrefix(e.what()));
    }
}

} // namespace sdfcloth

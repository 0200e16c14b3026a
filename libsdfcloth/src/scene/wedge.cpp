#include <sdfcloth/scene/scene.h>
#include <sdfcloth/scene/wedge.h>
#include <sdfcloth/util/atomic_file.h>
#include <sdfcloth/util/csv.h>
#include <sdfcloth/util/errors.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace sdfcloth {
namespace fs = std::filesystem;

namespace {

/// One step of a key path: an object key, or an array index (key empty).
struct KeyStep {
    std::string key;
    std::size_t index = 0;
};

/// "a.b[0].c" as steps; empty where it is not a key path (names of letters, digits and '_',
/// joined by '.', each followed by any number of "[i]").
std::vector<KeyStep> keySteps(const std::string& path)
{
    std::vector<KeyStep> steps;
    std::size_t i = 0;
    const auto name = [&](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
    while (i < path.size()) {
        std::size_t j = i;
        while (j < path.size() && name(path[j])) ++j;
        if (j == i) return {};
        steps.push_back({path.substr(i, j - i), 0});
        i = j;
        while (i < path.size() && path[i] == '[') {
            std::size_t k = i + 1, n = 0;
            while (k < path.size() && std::isdigit(static_cast<unsigned char>(path[k])) && k - i <= 6)
                n = n * 10 + std::size_t(path[k++] - '0');
            if (k == i + 1 || k >= path.size() || path[k] != ']') return {};
            steps.push_back({"", n});
            i = k + 1;
        }
        if (i == path.size()) break;
        if (path[i] != '.' || i + 1 == path.size()) return {};
        ++i;
    }
    return steps;
}

/// The value at `path` in doc, objects created on the way; throws ValueError (prefix: what) for
/// an index past an array's end or a step through a value that is not an object or array.
Json& valueAt(Json& doc, const std::string& path, const std::string& what)
{
    const std::vector<KeyStep> steps = keySteps(path);
    if (steps.empty()) throw ValueError(what + ": \"" + path + "\" is not a key path (keys joined by '.', [i] for an index)");
    Json* node = &doc;
    std::string at;
    for (const KeyStep& st : steps) {
        if (!st.key.empty()) {
            if (node->is_null()) *node = Json::object();
            if (!node->is_object())
                throw ValueError(what + ": " + (at.empty() ? std::string("(root)") : at) + " is " + jsonTypeName(*node) +
                                 ", not an object: no key \"" + st.key + "\" to set");
            node = &(*node)[st.key];
            at = jsonChild(at, st.key);
        } else {
            if (!node->is_array() || st.index >= node->size())
                throw ValueError(what + ": " + at + " has no element [" + std::to_string(st.index) + "] (" +
                                 (node->is_array() ? std::to_string(node->size()) + " elements" : std::string(jsonTypeName(*node))) +
                                 ")");
            node = &(*node)[st.index];
            at = jsonChild(at, st.index);
        }
    }
    return *node;
}

std::string shellQuote(const std::string& s)
{
    std::string q = "'";
    for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string wedgeName(std::size_t i)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "wedge.%04zu", i);
    return buf;
}

/// "a = 1, b = \"x\"": a combination as messages name it.
std::string valuesText(const std::vector<WedgeAxis>& axes, const std::vector<Json>& values)
{
    std::string t;
    for (std::size_t a = 0; a < axes.size(); ++a) t += (a ? ", " : "") + axes[a].key + " = " + values[a].dump();
    return t;
}

} // namespace

WedgeAxis parseWedgeAxis(const std::string& arg)
{
    const std::string what = "\"" + arg + "\"";
    const std::size_t eq = arg.find('=');
    if (eq == std::string::npos) throw ValueError(what + ": expected key=v1,v2,...");
    WedgeAxis axis;
    axis.key = arg.substr(0, eq);
    if (keySteps(axis.key).empty())
        throw ValueError(what + ": \"" + axis.key + "\" is not a key path (keys joined by '.', [i] for an index)");
    const std::string list = arg.substr(eq + 1);
    std::vector<std::string> parts;
    std::string cur;
    int depth = 0;
    bool quoted = false;
    for (std::size_t i = 0; i < list.size(); ++i) {
        const char c = list[i];
        if (quoted) {
            if (c == '\\' && i + 1 < list.size()) {
                cur += c;
                cur += list[++i];
            }
            else if (c == '"') quoted = false, cur += c;
            else cur += c;
            continue;
        }
        if (c == '"') quoted = true;
        else if (c == '[' || c == '{') ++depth;
        else if ((c == ']' || c == '}') && --depth < 0) throw ValueError(what + ": an unmatched '" + std::string(1, c) + "'");
        if (c == ',' && depth == 0) {
            parts.push_back(cur);
            cur.clear();
            continue;
        }
        cur += c;
    }
    parts.push_back(cur);
    for (std::string& p : parts) {
        const std::size_t b = p.find_first_not_of(" \t"), e = p.find_last_not_of(" \t");
        p = b == std::string::npos ? std::string() : p.substr(b, e - b + 1); // "pbd, split": two words
        if (p.empty()) throw ValueError(what + ": an empty value (values are separated by single commas)");
        Json v = Json::parse(p, nullptr, /*allow_exceptions=*/false);
        if (v.is_discarded()) v = p; // not JSON: the text itself (pbd, split)
        for (const Json& seen : axis.values)
            if (seen == v) throw ValueError(what + ": value " + v.dump() + " given twice");
        axis.values.push_back(std::move(v));
    }
    return axis;
}

std::vector<Wedge> makeWedges(const std::string& scenePath, const std::vector<WedgeAxis>& axes, const std::string& outDir)
{
    const SceneDesc base = loadScene(scenePath); // the base scene must itself be good
    std::ifstream in(scenePath, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    const Json doc = parseJsonDocument(text.str(), scenePath, kSceneMaxDepth);
    if (axes.empty()) throw ValueError(scenePath + ": nothing to vary (give at least one --vary key=v1,v2,...)");
    std::size_t count = 1;
    for (std::size_t a = 0; a < axes.size(); ++a) {
        if (axes[a].values.empty()) throw ValueError("--vary " + axes[a].key + ": no values");
        for (std::size_t b = 0; b < a; ++b)
            if (axes[b].key == axes[a].key) throw ValueError("--vary " + axes[a].key + ": the key is varied twice");
        count *= axes[a].values.size();
        if (count > kMaxWedges)
            throw ValueError("--vary: more than " + std::to_string(kMaxWedges) + " combinations (vary fewer keys or values)");
    }
    const fs::path sceneDir = fs::absolute(fs::path(base.baseDir));
    const fs::path out = fs::absolute(fs::path(outDir)).lexically_normal();
    std::vector<Wedge> wedges;
    wedges.reserve(count);
    for (std::size_t n = 0; n < count; ++n) {
        Wedge w;
        w.scene = doc;
        // Combination n: the last axis varies fastest.
        w.values.resize(axes.size());
        std::size_t rest = n;
        for (std::size_t a = axes.size(); a-- > 0;) {
            w.values[a] = axes[a].values[rest % axes[a].values.size()];
            rest /= axes[a].values.size();
        }
        const std::string name = "wedge " + std::to_string(n) + " (" + valuesText(axes, w.values) + ")";
        for (std::size_t a = 0; a < axes.size(); ++a) valueAt(w.scene, axes[a].key, "--vary " + axes[a].key) = w.values[a];
        const SceneDesc desc = parseScene(w.scene.dump(), sceneDir.string(), scenePath + ", " + name);
        for (const auto& [key, path] : desc.files) {
            const fs::path abs = fs::absolute(fs::path(path)).lexically_normal();
            const fs::path rel = abs.lexically_relative(out);
            valueAt(w.scene, key, name) = (rel.empty() ? abs : rel).generic_string();
        }
        wedges.push_back(std::move(w));
    }
    return wedges;
}

WedgeFiles writeWedges(const std::vector<Wedge>& wedges, const std::vector<WedgeAxis>& axes, const std::string& outDir,
                       const std::string& command, const std::string& simulateFlags, bool overwrite)
{
    const fs::path out = fs::absolute(fs::path(outDir)).lexically_normal();
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) throw IoError(outDir + ": cannot create the folder: " + ec.message());
    // An earlier wedge's files: its manifest, its CSV and its scenes (wedge.NNNN.json).
    std::vector<fs::path> old;
    for (const auto& e : fs::directory_iterator(out, ec)) {
        const std::string f = e.path().filename().string();
        const bool scene = f.size() == 15 && f.compare(0, 6, "wedge.") == 0 && f.compare(10, 5, ".json") == 0 &&
                           std::isdigit(static_cast<unsigned char>(f[6])) && std::isdigit(static_cast<unsigned char>(f[9]));
        if (scene || f == "manifest.txt" || f == "wedges.csv") old.push_back(e.path());
    }
    if (!old.empty()) {
        if (!overwrite)
            throw IoError(outDir + ": holds an earlier wedge (" + old.front().filename().string() +
                          "): give another folder, or --overwrite to replace its scenes, manifest and CSV");
        for (const fs::path& p : old) fs::remove(p, ec);
    }
    WedgeFiles files;
    files.manifest = (out / "manifest.txt").string();
    files.csv = (out / "wedges.csv").string();
    std::string manifest, csv = "wedge,scene,output";
    for (const WedgeAxis& a : axes) csv += "," + csvField(a.key);
    csv += "\n";
    for (std::size_t n = 0; n < wedges.size(); ++n) {
        const std::string scene = (out / (wedgeName(n) + ".json")).string();
        const std::string run = (out / wedgeName(n)).string();
        writeFileAtomically(scene, wedges[n].scene.dump(1) + "\n");
        files.scenes.push_back(scene);
        files.outputs.push_back(run);
        manifest += command + " simulate " + shellQuote(scene) + " -o " + shellQuote(run) +
                    (simulateFlags.empty() ? "" : " " + simulateFlags) + "\n";
        csv += std::to_string(n) + "," + csvField(scene) + "," + csvField(run);
        for (const Json& v : wedges[n].values) csv += "," + csvField(v.is_string() ? v.get<std::string>() : v.dump());
        csv += "\n";
    }
    writeFileAtomically(files.csv, csv);
    writeFileAtomically(files.manifest, manifest); // last: a manifest means the wedge is whole
    return files;
}

} // namespace sdfcloth

// scene/json_reader.h on its own: key paths, what each reader accepts and the message it
// throws otherwise (the scene parser's own cases are in test_scene.cpp's table).
#include <sdfcloth/scene/json_reader.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

using namespace sdfcloth;

namespace {

/// The message `f` throws as E; fails the test when it throws nothing or something else.
template <typename E, typename F>
std::string messageOf(F&& f)
{
    try {
        f();
    } catch (const E& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "threw another type: " << e.what();
        return {};
    }
    ADD_FAILURE() << "threw nothing";
    return {};
}

} // namespace

TEST(JsonReader, KeyPathsAndNumbers)
{
    EXPECT_EQ(jsonChild("", "cloth"), "cloth");
    EXPECT_EQ(jsonChild("effects", "stretch"), "effects.stretch");
    EXPECT_EQ(jsonChild("cases", 3), "cases[3]");
    EXPECT_EQ(formatNumber(double(0.005f)), "0.005");
    EXPECT_EQ(formatNumber(1e6), "1000000");
    EXPECT_STREQ(jsonTypeName(Json::parse("\"x\"")), "a string");
    EXPECT_STREQ(jsonTypeName(Json::parse("2")), "an integer");
    EXPECT_STREQ(jsonTypeName(Json::parse("2.5")), "a number");
    EXPECT_STREQ(jsonTypeName(Json::parse("null")), "null");
}

TEST(JsonReader, EachReaderSaysWhatIsWrongWithTheKeyPath)
{
    const JsonReader r("doc.json", "");
    const Json doc = Json::parse(R"({"a": 2.5, "b": "x", "c": [1, 2], "d": {"e": 1}})");
    EXPECT_EQ(r.numberIn(doc["a"], "a", 0, 3), 2.5);
    EXPECT_EQ(messageOf<ValueError>([&] { r.numberIn(doc["a"], "a", 0, 1); }), "doc.json: a: must be in [0, 1], got 2.5");
    EXPECT_EQ(messageOf<FormatError>([&] { r.number(doc["b"], "b"); }), "doc.json: b: must be a number, got a string");
    EXPECT_EQ(messageOf<FormatError>([&] { r.integer(doc["a"], "a", 0, 9); }),
              "doc.json: a: must be an integer, got the number 2.5");
    EXPECT_EQ(messageOf<FormatError>([&] { r.checkKeys(doc, "", {"a", "b", "c"}); }),
              "doc.json: d: unknown key (allowed here: a, b, c)");
    EXPECT_EQ(messageOf<FormatError>([&] { r.require(doc["d"], "d", "f"); }), "doc.json: d.f: missing required key");
    EXPECT_EQ(messageOf<FormatError>([&] { r.requireObject(doc["c"], ""); }),
              "doc.json: (root): must be an object, got an array");
    EXPECT_EQ(messageOf<FormatError>([&] { r.vec3(doc["c"], "c"); }),
              "doc.json: c: must be an array of 3 numbers [x, y, z], got an array of 2");
    // opt reads a member that is there, with its path, and does nothing for one that is not.
    std::string seen;
    r.opt(doc, "", "d", [&](const Json& v, const std::string& p) { seen = p + "=" + v.dump(); });
    r.opt(doc, "", "z", [&](const Json&, const std::string& p) { seen += "called for " + p; });
    EXPECT_EQ(seen, R"(d={"e":1})");
}

TEST(JsonReader, DocumentsRefuseDuplicateKeysAndDeepNesting)
{
    EXPECT_EQ(parseJsonDocument(R"({"a": [1, {"b": 2}]})", "doc.json", 8)["a"][1]["b"], 2);
    EXPECT_EQ(messageOf<FormatError>([] { parseJsonDocument(R"({"a": [1, {"b": 2, "b": 3}]})", "doc.json", 8); }),
              "doc.json: a[1].b: duplicate key");
    EXPECT_EQ(messageOf<FormatError>([] { parseJsonDocument(R"({"a": {"b": {"c": {}}}})", "doc.json", 3); }),
              "doc.json: a.b.c: nested deeper than 3 levels");
    EXPECT_NE(messageOf<FormatError>([] { parseJsonDocument("{\n\"a\": 1e999}", "doc.json", 8); })
                  .find("doc.json: line 2, column 6: number overflow"),
              std::string::npos);
}

// Typed, checked access to parsed documents: each accessor on good input,
// and on bad input (missing field, wrong type, wrong length, not finite, not
// an integer) a d3p::Error whose message names the file, the field path and
// the offending value, as every reader's errors must.

#include "core/json_fields.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

using nlohmann::json;
using test::ErrorOf;

// The document most tests read, as a reader would have parsed it.
json Document() {
  return ParseJsonText(R"({
  "name": "cam0",
  "width": 1920,
  "scale": 0.5,
  "flipped": false,
  "size": [1920, 1200],
  "rig": {"cameras": [{"fx": 1400.5, "k": [-0.25, 0.08, 0.001, -0.002]}]},
  "nothing": null
})",
                       "rig.json");
}

TEST(JsonFields, FieldPathsJoinKeysAndIndices) {
  const JsonField root("rig.json");
  EXPECT_EQ(root.source(), "rig.json");
  EXPECT_EQ(root.path(), "");
  EXPECT_EQ(root["rig"]["cameras"][2]["k"][0].path(), "rig.cameras[2].k[0]");
  EXPECT_EQ(root[3].path(), "[3]");  // a top-level array's element
  EXPECT_EQ(root[3]["x"].path(), "[3].x");
  EXPECT_EQ(root["a"].source(), "rig.json");
  // Fail builds "<source>: <path>: <what> (got <value>)".
  const json value = {1, 2};
  EXPECT_EQ(ErrorOf([&] { root["rig"]["size"].Fail("expected two numbers", &value); }),
            "rig.json: rig.size: expected two numbers (got [1,2])");
  EXPECT_EQ(ErrorOf([&] { root["x"].Fail("no value here"); }), "rig.json: x: no value here");
  EXPECT_EQ(ErrorOf([&] { root.Fail("bad file"); }), "rig.json: bad file");
}

TEST(JsonFields, ParseJsonTextReadsJsonAndNamesWhereItBreaks) {
  const json doc = Document();
  EXPECT_EQ(doc["name"], "cam0");
  EXPECT_EQ(doc["rig"]["cameras"][0]["k"].size(), 4u);
  // Syntax errors: the file, then the line and column of the offending byte.
  std::string e = ErrorOf([] { ParseJsonText("{\n  \"a\": 1,\n  \"b\": ,\n}", "bad.json"); });
  EXPECT_EQ(e.rfind("bad.json: invalid JSON at line 3, column 8: ", 0), 0u) << e;
  EXPECT_EQ(e.find("json.exception"), std::string::npos) << "nlohmann's prefix left in: " << e;
  e = ErrorOf([] { ParseJsonText("{\"a\": [1, 2}", "b.json"); });
  EXPECT_EQ(e.rfind("b.json: invalid JSON at line 1, column 12", 0), 0u) << e;
  e = ErrorOf([] { ParseJsonText("", "empty.json"); });
  EXPECT_EQ(e.rfind("empty.json: invalid JSON at line 1, column 1", 0), 0u) << e;
  e = ErrorOf([] { ParseJsonText("[1] [2]", "two.json"); });
  EXPECT_EQ(e.rfind("two.json: invalid JSON at line 1, column 5", 0), 0u) << e;
  // A number beyond double's range is an error naming the file and the number.
  e = ErrorOf([] { ParseJsonText("{\"x\": 1e400}", "huge.json"); });
  EXPECT_EQ(e.rfind("huge.json: invalid JSON", 0), 0u) << e;
  EXPECT_NE(e.find("1e400"), std::string::npos) << e;
  EXPECT_THROW(ParseJsonText("{", "x.json"), Error);
}

TEST(JsonFields, DescribeJsonValueIsShortAndReadable) {
  EXPECT_EQ(DescribeJsonValue(json("text")), "\"text\"");
  EXPECT_EQ(DescribeJsonValue(json(-3)), "-3");
  EXPECT_EQ(DescribeJsonValue(json(0.25)), "0.25");
  EXPECT_EQ(DescribeJsonValue(json(nullptr)), "null");
  EXPECT_EQ(DescribeJsonValue(json({{"a", 1}})), "{\"a\":1}");
  // Not-finite numbers (which a Python literal can give) are spelled out.
  EXPECT_EQ(DescribeJsonValue(json(std::numeric_limits<double>::quiet_NaN())), "nan");
  EXPECT_EQ(DescribeJsonValue(json(std::numeric_limits<double>::infinity())), "inf");
  EXPECT_EQ(DescribeJsonValue(json(-std::numeric_limits<double>::infinity())), "-inf");
  // Long values are cut to 60 characters, ending in "...".
  const std::string shown = DescribeJsonValue(json(std::string(500, 'x')));
  EXPECT_EQ(shown.size(), 60u);
  EXPECT_EQ(shown, "\"" + std::string(56, 'x') + "...");
  // Invalid UTF-8 does not throw.
  EXPECT_NO_THROW(DescribeJsonValue(json(std::string("\xff\xfe"))));
}

TEST(JsonFields, MembersAreFoundOrNamedMissing) {
  const json doc = Document();
  const JsonField root("rig.json");
  EXPECT_EQ(RequireMember(doc, "name", root), "cam0");
  EXPECT_EQ(&RequireMember(doc, "width", root), &doc["width"]);  // the member itself, not a copy
  ASSERT_NE(FindMember(doc, "scale", root), nullptr);
  EXPECT_EQ(*FindMember(doc, "scale", root), 0.5);
  EXPECT_EQ(FindMember(doc, "height", root), nullptr);
  // A member that is present but null is found.
  ASSERT_NE(FindMember(doc, "nothing", root), nullptr);
  EXPECT_TRUE(FindMember(doc, "nothing", root)->is_null());
  // Missing: the message names the file and the full path of the field.
  const json& camera = doc["rig"]["cameras"][0];
  const JsonField where = root["rig"]["cameras"][0];
  EXPECT_EQ(ErrorOf([&] { RequireMember(camera, "fy", where); }),
            "rig.json: rig.cameras[0].fy: missing required field");
  // Looking a member up in a non-object names the container and what it is.
  EXPECT_EQ(ErrorOf([&] { RequireMember(doc["size"], "x", root["size"]); }),
            "rig.json: size: expected an object (got [1920,1200])");
  EXPECT_EQ(ErrorOf([&] { FindMember(doc["name"], "x", root["name"]); }),
            "rig.json: name: expected an object (got \"cam0\")");
}

TEST(JsonFields, ContainersAreChecked) {
  const json doc = Document();
  const JsonField root("rig.json");
  EXPECT_EQ(&RequireObject(doc["rig"], root["rig"]), &doc["rig"]);
  EXPECT_EQ(&RequireArray(doc["size"], root["size"]), &doc["size"]);
  EXPECT_NO_THROW(RequireArray(json::array(), root["empty"]));
  EXPECT_EQ(ErrorOf([&] { RequireArray(doc["rig"], root["rig"]); }),
            "rig.json: rig: expected an array (got "
            R"({"cameras":[{"fx":1400.5,"k":[-0.25,0.08,0.001,-0.002]}]}))");
  EXPECT_EQ(ErrorOf([&] { RequireObject(doc["width"], root["width"]); }),
            "rig.json: width: expected an object (got 1920)");
}

TEST(JsonFields, NumbersAreReadAndCheckedFinite) {
  const json doc = Document();
  const JsonField root("rig.json");
  EXPECT_EQ(ReadFiniteDouble(doc["scale"], root["scale"]), 0.5);
  EXPECT_EQ(ReadFiniteDouble(doc["width"], root["width"]), 1920.0);  // an integer is a number
  EXPECT_EQ(ReadFiniteDouble(doc["rig"]["cameras"][0]["fx"], root["fx"]), 1400.5);
  EXPECT_EQ(ReadFiniteDouble(json(-1e300), root["x"]), -1e300);
  EXPECT_EQ(ErrorOf([&] { ReadFiniteDouble(doc["name"], root["name"]); }),
            "rig.json: name: expected a number (got \"cam0\")");
  EXPECT_EQ(ErrorOf([&] { ReadFiniteDouble(doc["flipped"], root["flipped"]); }),
            "rig.json: flipped: expected a number (got false)");
  EXPECT_EQ(ErrorOf([&] { ReadFiniteDouble(doc["nothing"], root["nothing"]); }),
            "rig.json: nothing: expected a number (got null)");
  // NaN and infinity (from Python literals or built trees) are refused.
  EXPECT_EQ(ErrorOf([&] { ReadFiniteDouble(json(std::nan("")), root["k"][1]); }),
            "rig.json: k[1]: must be finite (got nan)");
  EXPECT_EQ(ErrorOf([&] { ReadFiniteDouble(json(-HUGE_VAL), root["k"][2]); }),
            "rig.json: k[2]: must be finite (got -inf)");
}

TEST(JsonFields, IntegersAreWholeNumbersInRange) {
  const JsonField root("f.json");
  EXPECT_EQ(ReadInteger(json(1920), root["w"]), 1920);
  EXPECT_EQ(ReadInteger(json(-7), root["w"]), -7);
  EXPECT_EQ(ReadInteger(json(0), root["w"]), 0);
  EXPECT_EQ(ReadInteger(json(INT64_MAX), root["w"]), INT64_MAX);
  EXPECT_EQ(ReadInteger(json(INT64_MIN), root["w"]), INT64_MIN);
  // A whole float reads as its integer (writers may print 1920.0).
  EXPECT_EQ(ReadInteger(json(1920.0), root["w"]), 1920);
  EXPECT_EQ(ReadInteger(json(-4.0), root["w"]), -4);
  EXPECT_EQ(ReadInteger(json(8.9e15), root["w"]), 8900000000000000);
  // Parsed text, as the readers see it (an unsigned integer in nlohmann's tree).
  EXPECT_EQ(ReadInteger(ParseJsonText("12", "f.json"), root["w"]), 12);
  // Fractions, floats too large to be exact, non-finite numbers and other types are not integers.
  EXPECT_EQ(ErrorOf([&] { ReadInteger(json(2.5), root["frames"][3]); }),
            "f.json: frames[3]: expected an integer (got 2.5)");
  EXPECT_EQ(ErrorOf([&] { ReadInteger(json(1e16), root["w"]); }),
            "f.json: w: expected an integer (got 1e+16)");
  EXPECT_EQ(ErrorOf([&] { ReadInteger(json(INFINITY), root["w"]); }),
            "f.json: w: expected an integer (got inf)");
  EXPECT_EQ(ErrorOf([&] { ReadInteger(json("12"), root["w"]); }),
            "f.json: w: expected an integer (got \"12\")");
  EXPECT_EQ(ErrorOf([&] { ReadInteger(json(true), root["w"]); }),
            "f.json: w: expected an integer (got true)");
}

// An integer beyond int64 in the text is held unsigned by nlohmann; read as
// int64 it must be an error, not a wrapped negative number.
TEST(JsonFields, IntegersBeyondInt64AreOutOfRange) {
  const JsonField root("f.json");
  const json doc = ParseJsonText("[18446744073709551615, 9223372036854775808]", "f.json");
  for (size_t i = 0; i < doc.size(); ++i) {
    const std::string e = ErrorOf([&] { ReadInteger(doc[i], root[i]); });
    EXPECT_NE(e.find("f.json: [" + std::to_string(i) + "]"), std::string::npos) << e;
    EXPECT_NE(e.find(doc[i].dump()), std::string::npos) << e;
  }
}

TEST(JsonFields, StringsAndBoolsHaveTheirTypes) {
  const json doc = Document();
  const JsonField root("rig.json");
  EXPECT_EQ(ReadString(doc["name"], root["name"]), "cam0");
  EXPECT_EQ(ReadString(json(""), root["e"]), "");
  EXPECT_FALSE(ReadBool(doc["flipped"], root["flipped"]));
  EXPECT_TRUE(ReadBool(json(true), root["b"]));
  EXPECT_EQ(ErrorOf([&] { ReadString(doc["width"], root["width"]); }),
            "rig.json: width: expected a string (got 1920)");
  EXPECT_EQ(ErrorOf([&] { ReadString(doc["nothing"], root["nothing"]); }),
            "rig.json: nothing: expected a string (got null)");
  // 0 and 1 or "true" are not booleans.
  EXPECT_EQ(ErrorOf([&] { ReadBool(json(1), root["flipped"]); }),
            "rig.json: flipped: expected true or false (got 1)");
  EXPECT_EQ(ErrorOf([&] { ReadBool(json("true"), root["flipped"]); }),
            "rig.json: flipped: expected true or false (got \"true\")");
}

TEST(JsonFields, NumberArraysHaveTheirLengthAndEveryElementChecked) {
  const json doc = Document();
  const JsonField root("rig.json");
  const JsonField k = root["rig"]["cameras"][0]["k"];
  const json& k_value = doc["rig"]["cameras"][0]["k"];
  EXPECT_EQ(ReadDoubleArray(k_value, k), (std::vector<double>{-0.25, 0.08, 0.001, -0.002}));
  EXPECT_EQ(ReadDoubleArray(k_value, k, 4), (std::vector<double>{-0.25, 0.08, 0.001, -0.002}));
  EXPECT_EQ(ReadDoubleArray(doc["size"], root["size"], 2), (std::vector<double>{1920, 1200}));
  EXPECT_TRUE(ReadDoubleArray(json::array(), root["none"]).empty());
  EXPECT_TRUE(ReadDoubleArray(json::array(), root["none"], 0).empty());
  // Wrong length: the expected and the found count, and the value.
  EXPECT_EQ(
      ErrorOf([&] { ReadDoubleArray(k_value, k, 5); }),
      "rig.json: rig.cameras[0].k: expected 5 numbers, found 4 (got [-0.25,0.08,0.001,-0.002])");
  EXPECT_EQ(ErrorOf([&] { ReadDoubleArray(doc["size"], root["size"], 3); }),
            "rig.json: size: expected 3 numbers, found 2 (got [1920,1200])");
  // A bad element is named by its index.
  const json mixed = ParseJsonText(R"([1, 2, "three", 4])", "m.json");
  EXPECT_EQ(ErrorOf([&] { ReadDoubleArray(mixed, JsonField("m.json", "values"), 4); }),
            "m.json: values[2]: expected a number (got \"three\")");
  const json nested = ParseJsonText(R"([[1], 2])", "m.json");
  EXPECT_EQ(ErrorOf([&] { ReadDoubleArray(nested, JsonField("m.json", "values")); }),
            "m.json: values[0]: expected a number (got [1])");
  json not_finite = json::array({1.0, 2.0});
  not_finite.push_back(std::numeric_limits<double>::infinity());
  EXPECT_EQ(ErrorOf([&] { ReadDoubleArray(not_finite, JsonField("m.json", "t"), 3); }),
            "m.json: t[2]: must be finite (got inf)");
  // Not an array at all.
  EXPECT_EQ(ErrorOf([&] { ReadDoubleArray(doc["scale"], root["scale"], 1); }),
            "rig.json: scale: expected an array (got 0.5)");
}

TEST(JsonFields, ReadersComposeIntoAFieldByFieldReader) {
  // What a format reader does: walk the document with a JsonField beside
  // it; the first bad value's message is the full path from the file.
  const std::string text =
      R"({"cameras": [{"name": "a", "fx": 1000}, {"name": "b", "fx": "wide"}]})";
  const json doc = ParseJsonText(text, "cams.json");
  const JsonField root("cams.json");
  std::vector<double> fx;
  const std::string e = ErrorOf([&] {
    const json& cameras = RequireArray(RequireMember(doc, "cameras", root), root["cameras"]);
    for (size_t i = 0; i < cameras.size(); ++i) {
      const JsonField at = root["cameras"][i];
      fx.push_back(ReadFiniteDouble(RequireMember(cameras[i], "fx", at), at["fx"]));
    }
  });
  EXPECT_EQ(fx, std::vector<double>{1000});
  EXPECT_EQ(e, "cams.json: cameras[1].fx: expected a number (got \"wide\")");
}

}  // namespace
}  // namespace d3p

// The Python literal parser of mrcal's .cameramodel files: what it reads
// (against hand-written trees and against Python's own ast.literal_eval),
// round trips of random trees through a writer written here and through
// d3p's mrcal writer, and bad input rejected with a d3p::Error that names
// the file, the line and column, and what was wrong.

#include "core/python_literal.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <random>
#include <string>

#include "core/camera_formats.h"
#include "core/error.h"
#include "core/file_io.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

using nlohmann::json;

// The message of the d3p::Error that parsing `text` throws ("(no error)" if none).
std::string ParseError(const std::string& text, const std::string& source = "m.cameramodel") {
  return test::ErrorOf([&] { ParsePythonLiteral(text, source); });
}

// Equal as trees and in every number's type (1 and 1.0 are equal JSON values
// but an integer must stay an integer).
void ExpectSameTree(const json& actual, const json& expected) {
  EXPECT_EQ(actual, expected);
  EXPECT_EQ(actual.dump(), expected.dump());
}

TEST(PythonLiteral, ReadsEveryKindOfValue) {
  const std::string text =
      "# a comment before the literal\n"
      "{\n"
      "    'lensmodel':  'LENSMODEL_OPENCV4',  # a comment after a value\n"
      "    \"double\": \"quoted\",\n"
      "    'ints': [0, -7, +3, 12345678901],\n"
      "    'floats': (1.5, -2e-3, .25, 5., 1E3,),\n"
      "    'names': [True, False, None],\n"
      "    'bytes': b'raw', 'upper_bytes': B\"RAW\",\n"
      "    'nested': {'empty_list': [], 'empty_tuple': (), 'empty_dict': {}},\n"
      "\t'tabs_and_crlf':\r\n 1,\n"
      "}\n";
  const json tree = ParsePythonLiteral(text, "m.cameramodel");
  const json expected = {{"lensmodel", "LENSMODEL_OPENCV4"},
                         {"double", "quoted"},
                         {"ints", {0, -7, 3, 12345678901LL}},
                         {"floats", {1.5, -2e-3, 0.25, 5.0, 1000.0}},
                         {"names", {true, false, nullptr}},
                         {"bytes", "raw"},
                         {"upper_bytes", "RAW"},
                         {"nested",
                          {{"empty_list", json::array()},
                           {"empty_tuple", json::array()},
                           {"empty_dict", json::object()}}},
                         {"tabs_and_crlf", 1}};
  ExpectSameTree(tree, expected);
  // Integers stay integers, anything with a point or an exponent is a float.
  EXPECT_TRUE(tree["ints"][3].is_number_integer());
  EXPECT_TRUE(tree["floats"][3].is_number_float());
  EXPECT_TRUE(tree["floats"][4].is_number_float());
  // A top-level scalar is a literal too.
  ExpectSameTree(ParsePythonLiteral("  42  # the answer", "s"), json(42));
  ExpectSameTree(ParsePythonLiteral("'x'", "s"), json("x"));
}

TEST(PythonLiteral, IntegersBeyond64BitsBecomeDoubles) {
  // Python's ints are unbounded; the tree keeps the nearest double.
  const json big = ParsePythonLiteral("[12345678901234567890, -99999999999999999999]", "s");
  ASSERT_TRUE(big[0].is_number_float());
  EXPECT_EQ(big[0].get<double>(), 12345678901234567890.0);
  EXPECT_EQ(big[1].get<double>(), -99999999999999999999.0);
  // The largest 64-bit values are still integers.
  const json edge = ParsePythonLiteral("[9223372036854775807, -9223372036854775808]", "s");
  ASSERT_TRUE(edge[0].is_number_integer());
  EXPECT_EQ(edge[0].get<int64_t>(), INT64_MAX);
  EXPECT_EQ(edge[1].get<int64_t>(), INT64_MIN);
}

TEST(PythonLiteral, StringEscapesAreDecoded) {
  const json s = ParsePythonLiteral(
      R"(['a\nb', 'tab\there', 'cr\r', "q\"q", 'q\'q', 'back\\slash', '\x41\x7a', 'nul\0x'])", "s");
  ASSERT_EQ(s.size(), 8u);
  EXPECT_EQ(s[0], "a\nb");
  EXPECT_EQ(s[1], "tab\there");
  EXPECT_EQ(s[2], "cr\r");
  EXPECT_EQ(s[3], "q\"q");
  EXPECT_EQ(s[4], "q'q");
  EXPECT_EQ(s[5], "back\\slash");
  EXPECT_EQ(s[6], "Az");
  EXPECT_EQ(s[7].get<std::string>(), std::string("nul\0x", 5));
  // An escape Python does not know keeps its backslash, as Python does.
  EXPECT_EQ(ParsePythonLiteral(R"('C:\data')", "s"), "C:\\data");
  // The other quote needs no escape.
  EXPECT_EQ(ParsePythonLiteral(R"("it's")", "s"), "it's");
  EXPECT_EQ(ParsePythonLiteral(R"('say "hi"')", "s"), "say \"hi\"");
}

TEST(PythonLiteral, BytesOutsideAsciiKeepTheTreeValidUtf8) {
  // A byte string may hold any byte; the tree must still dump as JSON
  // (nlohmann throws on invalid UTF-8), so such bytes become '?'.
  const json tree = ParsePythonLiteral(R"({'blob': b'\xff\x80ok', 'raw': 'caf)"
                                       "\xc3\xa9"
                                       R"('})",
                                       "s");
  EXPECT_EQ(tree["blob"], "??ok");
  EXPECT_EQ(tree["raw"].get<std::string>().substr(0, 3), "caf");
  EXPECT_NO_THROW(tree.dump());
}

TEST(PythonLiteral, LaterDuplicateKeysWin) {
  // As in Python: {'a': 1, 'a': 2} == {'a': 2}.
  ExpectSameTree(ParsePythonLiteral("{'a': 1, 'b': 0, 'a': 2}", "s"), json({{"a", 2}, {"b", 0}}));
}

// A writer of Python literals, independent of the parser: single quotes,
// True/False/None, some arrays as tuples, comments and trailing commas.
class PythonWriter {
 public:
  explicit PythonWriter(std::mt19937* rng) : rng_(rng) {}

  std::string Write(const json& value) {
    std::string out;
    Append(value, &out);
    // No white space before the value's first line or after its last
    // (Python's own parser, which a test compares with, reads either as an
    // indented block).
    const size_t begin = std::min(out.find_first_not_of(" \t\n"), out.size());
    const size_t end = out.find_last_not_of(" \t\n") + 1;
    return out.substr(begin, end > begin ? end - begin : 0);
  }

 private:
  bool Coin() { return std::uniform_int_distribution<int>(0, 1)(*rng_) == 1; }
  std::string Space() {
    static const char* const kSpaces[] = {"", " ", "\n  ", "  # note, with 'quotes' and ]})\n",
                                          "\t"};
    return kSpaces[std::uniform_int_distribution<int>(0, 4)(*rng_)];
  }
  static void AppendString(const std::string& s, std::string* out) {
    out->push_back('\'');
    for (char c : s) {
      switch (c) {
        case '\'':
          *out += "\\'";
          break;
        case '\\':
          *out += "\\\\";
          break;
        case '\n':
          *out += "\\n";
          break;
        case '\t':
          *out += "\\t";
          break;
        default:
          if (static_cast<unsigned char>(c) < 0x20) {
            char hex[8];
            std::snprintf(hex, sizeof(hex), "\\x%02x", static_cast<unsigned char>(c));
            *out += hex;
          } else {
            out->push_back(c);
          }
      }
    }
    out->push_back('\'');
  }
  void Append(const json& value, std::string* out) {
    *out += Space();
    if (value.is_object()) {
      *out += "{";
      for (auto it = value.begin(); it != value.end(); ++it) {
        *out += Space();
        AppendString(it.key(), out);
        *out += Space() + ":";
        Append(it.value(), out);
        if (std::next(it) != value.end() || Coin()) *out += ",";
      }
      *out += Space() + "}";
    } else if (value.is_array()) {
      // A one-element tuple needs its comma: (1,).
      const bool tuple = Coin();
      *out += tuple ? "(" : "[";
      for (size_t i = 0; i < value.size(); ++i) {
        Append(value[i], out);
        if (i + 1 < value.size() || (tuple && value.size() == 1) || Coin()) *out += ",";
      }
      *out += Space() + (tuple ? ")" : "]");
    } else if (value.is_string()) {
      AppendString(value.get<std::string>(), out);
    } else if (value.is_boolean()) {
      *out += value.get<bool>() ? "True" : "False";
    } else if (value.is_null()) {
      *out += "None";
    } else if (value.is_number_integer()) {
      *out += std::to_string(value.get<int64_t>());
    } else {
      // The shortest text that reads back as the same double, with a point
      // or an exponent so that it stays a float.
      char buffer[64];
      const auto r = std::to_chars(buffer, buffer + sizeof(buffer), value.get<double>());
      std::string number(buffer, r.ptr);
      if (number.find_first_of(".e") == std::string::npos) number += ".0";
      *out += number;
    }
    *out += Space();
  }

  std::mt19937* rng_;
};

// A random tree of every kind of value, `depth` levels at most.
json RandomTree(std::mt19937* rng, int depth) {
  std::uniform_int_distribution<int> kind(0, depth > 0 ? 7 : 5);
  std::uniform_int_distribution<int> count(0, 4);
  std::uniform_int_distribution<int> character(1, 126);  // every ASCII byte but NUL and DEL
  switch (kind(*rng)) {
    case 0:
      return std::uniform_int_distribution<int64_t>(-(int64_t{1} << 53), int64_t{1} << 53)(*rng);
    case 1: {
      // Doubles of every magnitude and sign.
      const double mantissa = std::uniform_real_distribution<double>(-1, 1)(*rng);
      return std::ldexp(mantissa, std::uniform_int_distribution<int>(-60, 60)(*rng));
    }
    case 2: {
      std::string s;
      for (int i = count(*rng) * 3; i > 0; --i) s.push_back(static_cast<char>(character(*rng)));
      return s;
    }
    case 3:
      return std::uniform_int_distribution<int>(0, 1)(*rng) == 1;
    case 4:
      return nullptr;
    case 5:
      return std::uniform_int_distribution<int>(-5, 5)(*rng);
    case 6: {
      json array = json::array();
      for (int i = count(*rng); i > 0; --i) array.push_back(RandomTree(rng, depth - 1));
      return array;
    }
    default: {
      json object = json::object();
      for (int i = count(*rng); i > 0; --i) {
        object["key" + std::to_string(i) + "_" + std::to_string(count(*rng))] =
            RandomTree(rng, depth - 1);
      }
      return object;
    }
  }
}

TEST(PythonLiteral, RandomTreesRoundTripThroughAPythonWriter) {
  std::mt19937 rng(20);
  PythonWriter writer(&rng);
  for (int trial = 0; trial < 300; ++trial) {
    const json tree = RandomTree(&rng, 4);
    const std::string text = writer.Write(tree);
    json back;
    ASSERT_NO_THROW(back = ParsePythonLiteral(text, "random.cameramodel")) << text;
    ExpectSameTree(back, tree);
    if (HasFailure()) {
      ADD_FAILURE() << "trial " << trial << ": " << text;
      break;
    }
  }
}

TEST(PythonLiteral, JsonWithoutNamesIsAPythonLiteral) {
  // JSON's numbers, strings, arrays and objects are Python's; only true,
  // false and null are spelled differently. nlohmann's own dump of a tree
  // without them reads back as the same tree.
  std::mt19937 rng(21);
  int compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const json tree = RandomTree(&rng, 4);
    const std::string text = tree.dump(trial % 2 ? 2 : -1);
    if (text.find("true") != std::string::npos || text.find("false") != std::string::npos ||
        text.find("null") != std::string::npos || text.find("\\u") != std::string::npos ||
        text.find("\\b") != std::string::npos || text.find("\\f") != std::string::npos) {
      continue;  // names, or escapes the parser does not decode (\u, \b, \f)
    }
    EXPECT_EQ(ParsePythonLiteral(text, "dump.json"), tree) << text;
    ++compared;
  }
  EXPECT_GT(compared, 50);
}

TEST(PythonLiteral, AgreesWithPythonsOwnParser) {
  // Python's ast.literal_eval reads the same random texts, and json.dumps
  // gives its tree (tuples become lists): the two must agree.
  if (!test::HaveProgram("python3")) GTEST_SKIP() << "python3 not installed";
  std::mt19937 rng(22);
  PythonWriter writer(&rng);
  test::ScratchDir dir;
  json texts = json::array(), expected = json::array();
  for (int trial = 0; trial < 40; ++trial) {
    const json tree = RandomTree(&rng, 4);
    texts.push_back(writer.Write(tree));
  }
  WriteFileAtomic(dir / "texts.json", texts.dump());
  const test::CommandResult python = test::RunShell(
      "/usr/bin/env python3 -c \"import ast, json, sys; "
      "print(json.dumps([ast.literal_eval(t) for t in json.load(open(sys.argv[1]))]))\" " +
      (dir / "texts.json").string());
  ASSERT_EQ(python.exit_code, 0) << python.output;
  const json trees = json::parse(python.output);
  ASSERT_EQ(trees.size(), texts.size());
  for (size_t i = 0; i < texts.size(); ++i) {
    EXPECT_EQ(ParsePythonLiteral(texts[i].get<std::string>(), "t"), trees[i]) << texts[i];
  }
}

TEST(PythonLiteral, ReadsWhatTheMrcalWriterWrites) {
  std::mt19937 rng(23);
  for (DistortionModel model : {DistortionModel::kNone, DistortionModel::kOpenCV4,
                                DistortionModel::kOpenCV5, DistortionModel::kOpenCV8}) {
    const Camera camera = test::RandomCamera(rng, model, "cam");
    const json tree = ParsePythonLiteral(SerializeMrcalCameraModel(camera), "cam.cameramodel");
    const std::string expected_model = model == DistortionModel::kNone      ? "LENSMODEL_PINHOLE"
                                       : model == DistortionModel::kOpenCV4 ? "LENSMODEL_OPENCV4"
                                       : model == DistortionModel::kOpenCV5 ? "LENSMODEL_OPENCV5"
                                                                            : "LENSMODEL_OPENCV8";
    EXPECT_EQ(tree["lensmodel"], expected_model);
    ASSERT_EQ(tree["intrinsics"].size(), static_cast<size_t>(camera.NumIntrinsics()));
    EXPECT_EQ(tree["intrinsics"][0].get<double>(), camera.fx);
    EXPECT_EQ(tree["intrinsics"][1].get<double>(), camera.fy);
    EXPECT_EQ(tree["intrinsics"][2].get<double>(), camera.cx);
    EXPECT_EQ(tree["intrinsics"][3].get<double>(), camera.cy);
    for (int i = 0; i < NumDistortionParams(model); ++i) {
      EXPECT_EQ(tree["intrinsics"][4 + i].get<double>(), camera.distortion[i]);
    }
    ASSERT_EQ(tree["extrinsics"].size(), 6u);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(tree["extrinsics"][3 + i].get<double>(), camera.cam_from_world.translation[i]);
    }
    ExpectSameTree(tree["imagersize"], json({camera.width, camera.height}));
  }
}

TEST(PythonLiteral, BadSyntaxNamesTheFileThePositionAndTheProblem) {
  struct Case {
    std::string text, position, what;
  };
  const std::vector<Case> cases = {
      {"", "line 1, column 1", "unexpected end of file"},
      {"{'a': 1", "line 1, column 8", "unterminated dict"},
      {"[1, 2", "line 1, column 6", "unterminated list"},
      {"(1, 2", "line 1, column 6", "unterminated list"},
      {"{1: 2}", "line 1, column 3", "dict keys must be strings"},
      {"{'a' 1}", "line 1, column 6", "expected ':' after a dict key"},
      {"{'a': 1 'b': 2}", "line 1, column 9", "expected ',' or '}' in a dict"},
      {"[1 2]", "line 1, column 4", "expected ',' or ']' in a list"},
      {"(1 2)", "line 1, column 4", "expected ',' or ')' in a list"},
      {"[1,, 2]", "line 1, column 4", "expected a value"},
      {"{,}", "line 1, column 2", "expected a value"},
      {"'abc", "line 1, column 5", "unterminated string"},
      {"'ab\ncd'", "line 1, column 4", "unterminated string"},
      {"'ab\\", "line 1, column 5", "unterminated string"},
      {"'\\xZZ'", "line 1, column 4", "bad \\x escape"},
      {"'\\x4", "line 1, column 4", "bad \\x escape"},
      {"[true]", "line 1, column 2", "unknown name 'true'"},
      {"nan", "line 1, column 1", "unknown name 'nan'"},
      {"u'text'", "line 1, column 1", "unknown name 'u'"},
      {"[1.2.3]", "line 1, column 2", "malformed number '1.2.3'"},
      {"[1e]", "line 1, column 2", "malformed number '1e'"},
      {"-", "line 1, column 1", "expected a value"},
      {"@", "line 1, column 1", "expected a value"},
      {"{'a': 1} x", "line 1, column 10", "unexpected text after the literal"},
      {"[1] [2]", "line 1, column 5", "unexpected text after the literal"},
      // The position counts lines and columns of the whole text, comments included.
      {"# header\n{\n  'a': [1, 2],\n  'b': [3 4],\n}", "line 4, column 11",
       "expected ',' or ']' in a list"},
  };
  for (const Case& c : cases) {
    const std::string e = ParseError(c.text);
    EXPECT_EQ(e.rfind("m.cameramodel: ", 0), 0u) << c.text << " -> " << e;
    EXPECT_NE(e.find("invalid Python literal at " + c.position + ":"), std::string::npos)
        << c.text << " -> " << e;
    EXPECT_NE(e.find(c.what), std::string::npos) << c.text << " -> " << e;
  }
  // It is a d3p::Error, not some other exception.
  EXPECT_THROW(ParsePythonLiteral("[", "s"), Error);
  // Long bad names and numbers are cut in the message.
  const std::string e = ParseError("[" + std::string(500, 'x') + "]");
  EXPECT_NE(e.find("unknown name '" + std::string(40, 'x') + "'"), std::string::npos) << e;
  EXPECT_LT(e.size(), 200u) << e;
}

TEST(PythonLiteral, DeepNestingIsRejectedNotAStackOverflow) {
  auto nested = [](int levels) {
    return std::string(levels, '[') + "1" + std::string(levels, ']');
  };
  // 64 levels read, to the innermost value.
  json tree = ParsePythonLiteral(nested(64), "s");
  for (int level = 0; level < 64; ++level) {
    ASSERT_TRUE(tree.is_array() && tree.size() == 1u) << "level " << level;
    tree = json(tree[0]);
  }
  EXPECT_EQ(tree, 1);
  // Far deeper input is refused early, with the reason.
  for (int levels : {65, 66, 100, 100000}) {
    const std::string e = ParseError(nested(levels));
    EXPECT_NE(e.find("nesting deeper than 64 levels"), std::string::npos) << levels << ": " << e;
  }
  EXPECT_NE(ParseError(std::string(100000, '{')).find("nesting"), std::string::npos);
}

}  // namespace
}  // namespace d3p

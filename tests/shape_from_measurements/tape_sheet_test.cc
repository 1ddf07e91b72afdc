// Tape sheets: units, subsets, and errors that name the file, measurement and value.

#include "shape_from_measurements/tape_sheet.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/file_io.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

using test::ErrorOf;

TEST(TapeSheet, JsonWithUnitsPerSheetAndPerEntry) {
  const TapeSheet s = ParseTapeSheetJson(
      R"({"units": "cm", "measurements": {"stature": 175.5, "WaistCircumference": 88, "wristcircumference": {"value": 6.5, "units": "in"}}})",
      "sheet.json");
  EXPECT_EQ(s.count(), 3);
  EXPECT_DOUBLE_EQ(*s.mm[FindMeasurement("stature")], 1755.0);
  EXPECT_DOUBLE_EQ(*s.mm[FindMeasurement("waistcircumference")], 880.0);
  EXPECT_DOUBLE_EQ(*s.mm[FindMeasurement("wristcircumference")], 6.5 * 25.4);
  EXPECT_EQ(s.MissingNames().size(), 41u);
}

TEST(TapeSheet, CsvRows) {
  const TapeSheet s = ParseTapeSheetCsv(
      "measurement,value,units\nstature,1712,mm\n\nchestcircumference,40.5,in\r\n", "sheet.csv");
  EXPECT_EQ(s.count(), 2);
  EXPECT_DOUBLE_EQ(*s.mm[FindMeasurement("chestcircumference")], 40.5 * 25.4);
}

TEST(TapeSheet, TheSexIsOptionalAndNamedWhenWrong) {
  EXPECT_FALSE(ParseTapeSheetCsv("measurement,value,units\nstature,1712,mm\n", "a.csv").sex);
  EXPECT_EQ(
      ParseTapeSheetCsv("measurement,value,units\nsex,Female,\nstature,1712,mm\n", "b.csv").sex,
      Sex::kFemale);
  EXPECT_EQ(ParseTapeSheetCsv("measurement,value,units\nstature,1712,mm\nsex,m\n", "c.csv").sex,
            Sex::kMale);
  EXPECT_EQ(ParseTapeSheetJson(
                R"({"sex": "male", "units": "mm", "measurements": {"stature": 1800}})", "d.json")
                .sex,
            Sex::kMale);
  std::string e =
      ErrorOf([] { ParseTapeSheetCsv("measurement,value,units\nsex,other,\n", "e.csv"); });
  EXPECT_NE(e.find("e.csv"), std::string::npos) << e;
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
  EXPECT_NE(e.find("other"), std::string::npos) << e;
  e = ErrorOf([] { ParseTapeSheetCsv("measurement,value,units\nsex,f,\nsex,m,\n", "f.csv"); });
  EXPECT_NE(e.find("twice"), std::string::npos) << e;
  e = ErrorOf([] { ParseTapeSheetCsv("measurement,value,units\nsex,f,mm\n", "g.csv"); });
  EXPECT_NE(e.find("no units"), std::string::npos) << e;
  e = ErrorOf([] { ParseTapeSheetJson(R"({"sex": 1, "measurements": {}})", "h.json"); });
  EXPECT_NE(e.find("h.json"), std::string::npos) << e;
  EXPECT_NE(e.find("sex"), std::string::npos) << e;
}

TEST(TapeSheet, AByteOrderMarkReadsAndInvisibleCharactersShowInErrors) {
  // Spreadsheets save "CSV UTF-8" with a byte-order mark before the header.
  const TapeSheet s =
      ParseTapeSheetCsv("\xEF\xBB\xBFmeasurement,value,units\nstature,1712,mm\n", "bom.csv");
  EXPECT_DOUBLE_EQ(*s.mm[FindMeasurement("stature")], 1712);
  // A zero-width space after a name: the message shows it rather than an identical-looking name.
  const std::string e = ErrorOf([] {
    ParseTapeSheetCsv("measurement,value,units\nstature\xE2\x80\x8B,1712,mm\n", "zw.csv");
  });
  EXPECT_NE(e.find("stature\\u{200B}"), std::string::npos) << e;
  EXPECT_NE(e.find("zw.csv"), std::string::npos) << e;
}

TEST(TapeSheet, BadInputNamesFileMeasurementAndValue) {
  std::string e = ErrorOf(
      [] { ParseTapeSheetJson(R"({"units": "mm", "measurements": {"inseam": 800}})", "a.json"); });
  EXPECT_NE(e.find("a.json"), std::string::npos) << e;
  EXPECT_NE(e.find("inseam"), std::string::npos) << e;
  EXPECT_NE(e.find("stature, acromialheight"), std::string::npos) << e;  // the valid names
  e = ErrorOf([] { ParseTapeSheetCsv("measurement,value,units\nstature,nan,mm\n", "b.csv"); });
  EXPECT_NE(e.find("line 2, stature"), std::string::npos) << e;
  EXPECT_NE(e.find("finite"), std::string::npos) << e;
  e = ErrorOf([] { ParseTapeSheetCsv("measurement,value,units\nwaistdepth,-20,mm\n", "c.csv"); });
  EXPECT_NE(e.find("waistdepth"), std::string::npos) << e;
  EXPECT_NE(e.find("positive"), std::string::npos) << e;
  e = ErrorOf([] { ParseTapeSheetCsv("measurement,value,units\nstature,3.1,m\n", "d.csv"); });
  EXPECT_NE(e.find("unknown unit"), std::string::npos) << e;
  // 5 m tall: outside ANSUR II's extremes widened by 25% (1409–1980 mm).
  e = ErrorOf([] {
    ParseTapeSheetJson(R"({"units": "mm", "measurements": {"stature": 5000}})", "e.json");
  });
  EXPECT_NE(e.find("stature"), std::string::npos) << e;
  EXPECT_NE(e.find("humanly possible"), std::string::npos) << e;
  EXPECT_NE(e.find("5000"), std::string::npos) << e;
  // Centimetres mistaken for millimetres land outside the range too.
  e = ErrorOf(
      [] { ParseTapeSheetJson(R"({"units": "mm", "measurements": {"stature": 175}})", "f.json"); });
  EXPECT_NE(e.find("humanly possible"), std::string::npos) << e;
  e = ErrorOf([] { ParseTapeSheetJson(R"({"measurements": {"stature": 1750}})", "g.json"); });
  EXPECT_NE(e.find("no units"), std::string::npos) << e;
  e = ErrorOf([] {
    ParseTapeSheetJson(R"({"units": "mm", "measurements": {"stature": 1750, "Stature": 1751}})",
                       "h.json");
  });
  EXPECT_NE(e.find("twice"), std::string::npos) << e;
}

TEST(TapeSheet, AnsurSubjectRow) {
  const auto data = test::DataDir();
  const auto csv =
      data ? *data / "ansur2/ANSUR_II_FEMALE_Public.shared.csv" : std::filesystem::path();
  if (!data || !std::filesystem::exists(csv)) GTEST_SKIP() << "shared ANSUR II data absent";
  // The file's second line, read here independently: subjectid first, stature by its header
  // position.
  const std::string text = ReadTextFile(csv);
  const std::string header = text.substr(0, text.find('\n'));
  const std::string row =
      text.substr(header.size() + 1, text.find('\n', header.size() + 1) - header.size() - 1);
  auto cell = [](const std::string& line, int k) {
    size_t start = 0;
    for (int i = 0; i < k; ++i) start = line.find(',', start) + 1;
    return line.substr(start, line.find(',', start) - start);
  };
  int stature_column = 0;
  for (int k = 0; cell(header, k) != "stature"; ++k) stature_column = k + 1;
  const std::string id = cell(row, 0);
  const TapeSheet s = ReadAnsurSubject(csv, id);
  EXPECT_EQ(s.count(), 44);
  EXPECT_DOUBLE_EQ(*s.mm[FindMeasurement("stature")], std::stod(cell(row, stature_column)));
  EXPECT_EQ(s.sex, Sex::kFemale);  // the file's Gender column
  EXPECT_NE(ErrorOf([&] { ReadAnsurSubject(csv, "no-such-id"); }).find("no-such-id"),
            std::string::npos);
}

}  // namespace
}  // namespace d3p

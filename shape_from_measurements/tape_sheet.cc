#include "shape_from_measurements/tape_sheet.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/ansur.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/json_fields.h"
#include "core/text_lines.h"

namespace d3p {
namespace {

// Cells without surrounding spaces.
std::vector<std::string> SplitCells(std::string_view line) {
  std::vector<std::string> cells;
  for (std::string_view cell : SplitCsvCells(line)) cells.emplace_back(TrimSpaces(cell));
  return cells;
}

double ParseNumber(const std::string& cell, std::string_view source, std::string_view field) {
  double x = 0;
  const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), x);
  if (cell.empty() || ec != std::errc() || ptr != cell.data() + cell.size())
    ThrowInputError(source, field, "not a number", cell);
  return x;
}

// Checks and stores one measurement given in `unit`.
void Store(TapeSheet* sheet, const std::string& name, double value, double mm_per_unit,
           std::string_view field) {
  const int i = FindMeasurement(ToLowerAscii(name));
  if (i < 0)
    ThrowInputError(sheet->source, field,
                    "unknown measurement (valid: " + MeasurementNameList() + ")", name);
  if (sheet->mm[i]) ThrowInputError(sheet->source, field, "given twice", name);
  const MeasurementInfo& info = Measurements()[i];
  const double mm = value * mm_per_unit;
  if (!std::isfinite(mm))
    ThrowInputError(sheet->source, field, "not a finite number", FormatDouble(value));
  if (mm <= 0) ThrowInputError(sheet->source, field, "must be positive", FormatDouble(value));
  const double lo = 0.75 * info.ansur_min, hi = 1.25 * info.ansur_max;
  if (mm < lo || mm > hi) {
    std::ostringstream why;
    why << "outside the humanly possible range " << lo << "-" << hi
        << " mm (ANSUR II extremes widened by 25%)";
    ThrowInputError(sheet->source, field, why.str(), FormatDouble(mm) + " mm");
  }
  sheet->mm[i] = mm;
}

}  // namespace

int TapeSheet::count() const {
  return static_cast<int>(
      std::count_if(mm.begin(), mm.end(), [](const auto& v) { return v.has_value(); }));
}

std::vector<std::string> TapeSheet::MissingNames() const {
  std::vector<std::string> out;
  for (int i = 0; i < kNumMeasurements; ++i) {
    if (!mm[i]) out.push_back(Measurements()[i].name);
  }
  return out;
}

double MillimetresPer(const std::string& unit, std::string_view source, std::string_view field) {
  const std::string u = ToLowerAscii(unit);
  if (u == "mm") return 1;
  if (u == "cm") return 10;
  if (u == "in" || u == "inch" || u == "inches") return 25.4;
  ThrowInputError(source, field, "unknown unit (mm, cm, in)", unit);
}

const char* SexName(Sex sex) { return sex == Sex::kFemale ? "female" : "male"; }

Sex ParseSex(std::string_view text, std::string_view source, std::string_view field) {
  const std::string t = ToLowerAscii(TrimSpaces(text));
  if (t == "female" || t == "f" || t == "woman") return Sex::kFemale;
  if (t == "male" || t == "m" || t == "man") return Sex::kMale;
  ThrowInputError(source, field, "expected female or male", std::string(text));
}

TapeSheet ParseTapeSheetJson(std::string_view text, const std::string& source) {
  const nlohmann::json j = ParseJsonText(text, source);
  TapeSheet sheet;
  sheet.source = source;
  if (!j.is_object() || !j.contains("measurements") || !j["measurements"].is_object()) {
    ThrowInputError(source, "measurements",
                    "expected an object {\"units\": ..., \"measurements\": {name: value}}");
  }
  std::optional<double> sheet_unit;
  if (j.contains("units")) {
    if (!j["units"].is_string()) ThrowInputError(source, "units", "expected a string (mm, cm, in)");
    sheet_unit = MillimetresPer(j["units"].get<std::string>(), source, "units");
  }
  if (j.contains("sex")) {
    if (!j["sex"].is_string())
      ThrowInputError(source, "sex", "expected \"female\" or \"male\"", j["sex"].dump());
    sheet.sex = ParseSex(j["sex"].get<std::string>(), source, "sex");
  }
  for (const auto& [name, entry] : j["measurements"].items()) {
    const std::string field = "measurements." + name;
    double value = 0, per = 0;
    if (entry.is_number()) {
      if (!sheet_unit)
        ThrowInputError(source, field,
                        "no units: give \"units\" for the sheet or {\"value\": v, \"units\": u}");
      value = entry.get<double>();
      per = *sheet_unit;
    } else if (entry.is_object() && entry.contains("value") && entry["value"].is_number()) {
      value = entry["value"].get<double>();
      if (entry.contains("units") && entry["units"].is_string()) {
        per = MillimetresPer(entry["units"].get<std::string>(), source, field + ".units");
      } else if (sheet_unit) {
        per = *sheet_unit;
      } else {
        ThrowInputError(source, field, "no units");
      }
    } else {
      ThrowInputError(source, field, "expected a number or {\"value\": v, \"units\": u}",
                      entry.dump());
    }
    Store(&sheet, name, value, per, field);
  }
  return sheet;
}

TapeSheet ParseTapeSheetCsv(std::string_view text, const std::string& source) {
  TapeSheet sheet;
  sheet.source = source;
  const auto lines = SplitLines(text);
  if (lines.empty() || TrimSpaces(lines[0]).empty())
    ThrowInputError(source, "line 1", "empty file; expected the header measurement,value,units");
  const auto header = SplitCells(lines[0]);
  if (header.size() != 3 || ToLowerAscii(header[0]) != "measurement" ||
      ToLowerAscii(header[1]) != "value" || ToLowerAscii(header[2]) != "units") {
    ThrowInputError(source, "line 1", "expected the header measurement,value,units",
                    std::string(lines[0]));
  }
  for (size_t r = 1; r < lines.size(); ++r) {
    if (TrimSpaces(lines[r]).empty()) continue;
    const std::string field = "line " + std::to_string(r + 1);
    const auto cells = SplitCells(lines[r]);
    if (!cells.empty() && ToLowerAscii(cells[0]) == "sex" &&
        (cells.size() == 2 || cells.size() == 3)) {
      if (sheet.sex) ThrowInputError(source, field, "sex given twice", std::string(lines[r]));
      if (cells.size() == 3 && !TrimSpaces(cells[2]).empty())
        ThrowInputError(source, field + ", units", "the sex has no units", cells[2]);
      sheet.sex = ParseSex(cells[1], source, field + ", sex");
      continue;
    }
    if (cells.size() != 3)
      ThrowInputError(source, field, "expected 3 cells: measurement,value,units",
                      std::string(lines[r]));
    const double per = MillimetresPer(cells[2], source, field + ", units");
    const double value = ToLowerAscii(cells[1]) == "nan"
                             ? NAN
                             : ParseNumber(cells[1], source, field + ", " + cells[0]);
    Store(&sheet, cells[0], value, per, field + ", " + cells[0]);
  }
  return sheet;
}

TapeSheet ReadTapeSheet(const std::filesystem::path& path) {
  const std::string ext = ToLowerAscii(path.extension().string());
  if (ext == ".json") return ParseTapeSheetJson(ReadTextFile(path), path.string());
  if (ext == ".csv") return ParseTapeSheetCsv(ReadTextFile(path), path.string());
  ThrowInputError(path.string(), "", "tape sheets are .json or .csv files");
}

std::vector<std::pair<std::string, TapeSheet>> ReadAnsurSubjects(const std::filesystem::path& csv) {
  const AnsurTable table(csv);
  const int id_column = table.FindColumn("subjectid");
  if (id_column < 0) ThrowInputError(table.source(), "header", "no subjectid column");
  const int sex_column = table.FindColumn("Gender");
  std::vector<std::pair<int, int>> columns;  // (cell, measurement)
  for (int m = 0; m < kNumMeasurements; ++m) {
    const int cell = table.FindColumn(Measurements()[m].name);
    if (cell >= 0) columns.emplace_back(cell, m);
  }
  std::sort(columns.begin(), columns.end());
  std::vector<std::pair<std::string, TapeSheet>> out;
  for (size_t r = 0; r < table.num_rows(); ++r) {
    const std::string id(table.Cell(r, id_column));
    TapeSheet sheet;
    sheet.source = table.source() + ", subject " + id;
    if (sex_column >= 0 && !table.Cell(r, sex_column).empty())
      sheet.sex = ParseSex(table.Cell(r, sex_column), table.source(), table.Where(r, sex_column));
    for (const auto& [cell, m] : columns) {
      const std::optional<double> mm = table.Number(r, cell);
      if (mm) Store(&sheet, Measurements()[m].name, *mm, 1.0, table.Where(r, cell));
    }
    out.emplace_back(id, std::move(sheet));
  }
  return out;
}

TapeSheet ReadAnsurSubject(const std::filesystem::path& csv, const std::string& subject_id) {
  for (auto& [id, sheet] : ReadAnsurSubjects(csv)) {
    if (id == subject_id) return std::move(sheet);
  }
  ThrowInputError(csv.string(), "subjectid", "no such subject", subject_id);
}

TapeSheet AnsurMeanSheet(const std::filesystem::path& ansur_dir, std::optional<Sex> sex) {
  std::vector<std::string> columns;
  for (const auto& m : Measurements()) columns.emplace_back(m.name);
  const auto [men, women] = AnsurSharedFiles(ansur_dir);
  std::vector<std::filesystem::path> files = {men, women};
  if (sex) files = {*sex == Sex::kMale ? men : women};
  int subjects = 0;
  const auto means = AnsurPooledMeans(files, columns, &subjects);
  TapeSheet sheet;
  sheet.sex = sex;
  sheet.source = std::string("ANSUR II ") + (sex ? SexName(*sex) : "pooled") + " means of " +
                 std::to_string(subjects) + " subjects (" + ansur_dir.string() + ")";
  for (int i = 0; i < kNumMeasurements; ++i) sheet.mm[i] = means.at(columns[i]);
  return sheet;
}

}  // namespace d3p

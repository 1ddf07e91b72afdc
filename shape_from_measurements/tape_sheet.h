#pragma once

// A subject's tape measurements as input to the shape fit: a JSON or CSV tape
// sheet with explicit units, or one subject's row of an ANSUR II CSV file.
// Any subset of the 44 may be given. Errors name the file, the measurement and
// the value: unknown names (with the list of valid ones), missing or unknown
// units, and values that are not finite, not positive, or outside the humanly
// possible range (MeasurementInfo::ansur_min/max widened by 25%).
//
// JSON:  {"units": "cm", "measurements": {"stature": 175.2, "waistcircumference": 88}}
//        (a value may also be {"value": 88, "units": "in"})
// CSV:   a header "measurement,value,units" and one row per measurement.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "shape_from_measurements/measurements.h"

namespace d3p {

enum class Sex { kFemale, kMale };
const char* SexName(Sex sex);  // "female", "male"
// "female"/"male", "f"/"m", "woman"/"man" in any case; throws naming
// `source` and `field` otherwise.
Sex ParseSex(std::string_view text, std::string_view source, std::string_view field);

struct TapeSheet {
  std::string source;                                      // the file (and subject) it came from
  std::array<std::optional<double>, kNumMeasurements> mm;  // by Measurements() index
  std::optional<Sex> sex;  // when the sheet gives it (the fit then holds the model's sex direction)
  int count() const;
  std::vector<std::string> MissingNames() const;
};

// By extension: .json or .csv. JSON: an optional "sex": "female" | "male"
// beside "measurements"; CSV: an optional row sex,female (or male) with
// an empty units cell. ANSUR II rows: the Gender column.
TapeSheet ReadTapeSheet(const std::filesystem::path& path);
TapeSheet ParseTapeSheetJson(std::string_view text, const std::string& source);
TapeSheet ParseTapeSheetCsv(std::string_view text, const std::string& source);
// The row of `subject_id` (the subjectid column) of an ANSUR II CSV file (mm).
TapeSheet ReadAnsurSubject(const std::filesystem::path& csv, const std::string& subject_id);
// Every subject of an ANSUR II CSV file, in file order, with their ids.
std::vector<std::pair<std::string, TapeSheet>> ReadAnsurSubjects(const std::filesystem::path& csv);
// The pooled means (both sexes) of all 44 measurements over the shared
// split's two files in `ansur_dir`, as a tape sheet (mm); with `sex`, that
// sex's file's means, the sheet giving the sex.
TapeSheet AnsurMeanSheet(const std::filesystem::path& ansur_dir,
                         std::optional<Sex> sex = std::nullopt);

// Millimetres per unit: "mm", "cm", "in" (throws naming `source` and `field` otherwise).
double MillimetresPer(const std::string& unit, std::string_view source, std::string_view field);

}  // namespace d3p

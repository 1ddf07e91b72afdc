#pragma once

// The ANSUR II anthropometric survey's CSV files (one row per subject, one
// column per measurement, in millimetres or the survey's own units): one
// reader for every use, the shared split's file names, pooled means and
// percentiles, and the pooled mean heights of the landmarks without a sharp
// feature on the body model. Errors name the file, the line and the column.

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace d3p {

// A whole ANSUR II CSV file: its header and its rows' cells (spaces around
// cells removed, blank lines skipped). Column names match case-insensitively.
class AnsurTable {
 public:
  // Throws d3p::Error naming the file when it cannot be read or is empty.
  explicit AnsurTable(const std::filesystem::path& file);

  const std::string& source() const { return source_; }
  size_t num_rows() const { return rows_.size(); }
  // The column's index, or −1 when the header has none of that name.
  int FindColumn(std::string_view name) const;
  // The same, throwing d3p::Error naming the file and column when absent.
  int RequireColumn(std::string_view name) const;
  // The row's cell in `column`; throws naming the file and line when the row
  // is too short.
  std::string_view Cell(size_t row, int column) const;
  // The cell as a number; empty cells give nullopt; throws naming the file,
  // line and column when the cell is not a finite number.
  std::optional<double> Number(size_t row, int column) const;
  // The column's numbers over every row (an empty cell is an error here).
  std::vector<double> Numbers(std::string_view column) const;
  // "line N, <column>": where a cell is, for messages.
  std::string Where(size_t row, int column) const;

 private:
  std::string source_, text_;
  std::vector<std::string> header_;  // lower case
  struct Row {
    int line;  // 1-based line number in the file
    std::vector<std::string_view> cells;
  };
  std::vector<Row> rows_;
};

// The shared ANSUR II split's two files in `ansur_dir`, men first.
std::array<std::filesystem::path, 2> AnsurSharedFiles(const std::filesystem::path& ansur_dir);

// Column means (mm) over every subject of the files (both sexes pooled);
// `subjects` (optional) gets the number of subjects.
std::map<std::string, double> AnsurPooledMeans(const std::vector<std::filesystem::path>& csv_files,
                                               const std::vector<std::string>& columns,
                                               int* subjects = nullptr);

// Per column, the given percentile (0..100) over the subjects of one file.
std::map<std::string, double> AnsurPercentiles(const std::filesystem::path& csv_file,
                                               const std::vector<std::string>& columns,
                                               double percentile);

// Floor-to-landmark height over stature at the pooled means of the shared
// ANSUR II split, for the columns of the landmarks without a sharp feature
// on the template, which the model places at that ratio: cervicaleheight,
// suprasternaleheight, axillaheight, tenthribheight, iliocristaleheight,
// trochanterionheight. Throws d3p::Error naming any other column.
double AnsurMeanHeightRatio(std::string_view column);
// The pooled means behind those ratios (mm), stature first.
std::span<const std::pair<const char*, double>> AnsurMeanLandmarkHeights();

}  // namespace d3p

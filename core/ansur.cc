#include "core/ansur.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include "core/error.h"
#include "core/file_io.h"
#include "core/text_lines.h"

namespace d3p {
namespace {

// Pooled means of the shared ANSUR II split (4,045 subjects, mm; `d3p shape
// measure --ansur` prints them; a test reads them back from the data).
constexpr std::pair<const char*, double> kAnsurMeanLandmarkHeights[] = {
    {"stature", 1714.3},
    {"cervicaleheight", 1477.4},
    {"suprasternaleheight", 1402.9},
    {"axillaheight", 1299.7},
    {"tenthribheight", 1099.5},
    {"iliocristaleheight", 1040.0},
    {"trochanterionheight", 882.5},
};

}  // namespace

AnsurTable::AnsurTable(const std::filesystem::path& file)
    : source_(file.string()), text_(ReadTextFile(file)) {
  const std::vector<std::string_view> lines = SplitLines(text_);
  size_t first = 0;
  while (first < lines.size() && TrimSpaces(lines[first]).empty()) ++first;
  if (first == lines.size()) ThrowInputError(source_, "header", "empty file");
  for (std::string_view cell : SplitCsvCells(lines[first]))
    header_.push_back(ToLowerAscii(TrimSpaces(cell)));
  for (size_t r = first + 1; r < lines.size(); ++r) {
    if (TrimSpaces(lines[r]).empty()) continue;
    Row row{static_cast<int>(r + 1), {}};
    for (std::string_view cell : SplitCsvCells(lines[r])) row.cells.push_back(TrimSpaces(cell));
    rows_.push_back(std::move(row));
  }
}

int AnsurTable::FindColumn(std::string_view name) const {
  const std::string lower = ToLowerAscii(name);
  for (size_t k = 0; k < header_.size(); ++k) {
    if (header_[k] == lower) return static_cast<int>(k);
  }
  return -1;
}

int AnsurTable::RequireColumn(std::string_view name) const {
  const int k = FindColumn(name);
  if (k < 0) ThrowInputError(source_, name, "no such column in the header");
  return k;
}

std::string AnsurTable::Where(size_t row, int column) const {
  std::string where = "line " + std::to_string(rows_.at(row).line);
  if (column >= 0 && column < static_cast<int>(header_.size())) where += ", " + header_[column];
  return where;
}

std::string_view AnsurTable::Cell(size_t row, int column) const {
  const Row& r = rows_.at(row);
  if (column < 0 || column >= static_cast<int>(r.cells.size())) {
    ThrowInputError(source_, Where(row, column), "too few cells in the row");
  }
  return r.cells[column];
}

std::optional<double> AnsurTable::Number(size_t row, int column) const {
  const std::string_view cell = Cell(row, column);
  if (cell.empty()) return std::nullopt;
  double x = 0;
  const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), x);
  if (ec != std::errc() || ptr != cell.data() + cell.size() || !std::isfinite(x)) {
    ThrowInputError(source_, Where(row, column), "not a number", cell);
  }
  return x;
}

std::vector<double> AnsurTable::Numbers(std::string_view column) const {
  const int k = RequireColumn(column);
  std::vector<double> values;
  values.reserve(rows_.size());
  for (size_t r = 0; r < rows_.size(); ++r) {
    const std::optional<double> x = Number(r, k);
    if (!x) ThrowInputError(source_, Where(r, k), "empty cell");
    values.push_back(*x);
  }
  return values;
}

std::array<std::filesystem::path, 2> AnsurSharedFiles(const std::filesystem::path& ansur_dir) {
  return {ansur_dir / "ANSUR_II_MALE_Public.shared.csv",
          ansur_dir / "ANSUR_II_FEMALE_Public.shared.csv"};
}

std::map<std::string, double> AnsurPooledMeans(const std::vector<std::filesystem::path>& files,
                                               const std::vector<std::string>& columns,
                                               int* subjects) {
  std::vector<double> sum(columns.size(), 0.0);
  size_t count = 0;
  for (const auto& f : files) {
    const AnsurTable table(f);
    for (size_t c = 0; c < columns.size(); ++c) {
      for (double x : table.Numbers(columns[c])) sum[c] += x;
    }
    count += columns.empty() ? 0 : table.num_rows();
  }
  if (count == 0) throw Error("ANSUR II: no subjects in the given files");
  std::map<std::string, double> means;
  for (size_t c = 0; c < columns.size(); ++c)
    means[columns[c]] = sum[c] / static_cast<double>(count);
  if (subjects) *subjects = static_cast<int>(count);
  return means;
}

std::map<std::string, double> AnsurPercentiles(const std::filesystem::path& file,
                                               const std::vector<std::string>& columns,
                                               double percentile) {
  const AnsurTable table(file);
  std::map<std::string, double> out;
  for (const std::string& column : columns) {
    std::vector<double> v = table.Numbers(column);
    if (v.empty()) ThrowInputError(table.source(), column, "no subjects");
    std::sort(v.begin(), v.end());
    const double pos = percentile / 100.0 * static_cast<double>(v.size() - 1);
    const size_t i = static_cast<size_t>(std::floor(pos));
    const double f = pos - static_cast<double>(i);
    out[column] = i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
  }
  return out;
}

std::span<const std::pair<const char*, double>> AnsurMeanLandmarkHeights() {
  return kAnsurMeanLandmarkHeights;
}

double AnsurMeanHeightRatio(std::string_view column) {
  for (const auto& [name, mm] : std::span(kAnsurMeanLandmarkHeights).subspan(1)) {
    if (column == name) return mm / kAnsurMeanLandmarkHeights[0].second;
  }
  throw Error("no ANSUR II mean landmark height for column '" + std::string(column) + "'");
}

}  // namespace d3p

#pragma once

// Splitting text files: lines (without their '\r\n' or '\n', empty ones kept,
// so that index + 1 is the line number) and comma-separated cells (no
// quoting: the CSV files d3p reads are plain numbers and names).

#include <string_view>
#include <vector>

namespace d3p {

std::vector<std::string_view> SplitLines(std::string_view text);
std::vector<std::string_view> SplitCsvCells(std::string_view line);

}  // namespace d3p

#pragma once

// Splitting text files: lines (without their '\r\n' or '\n', empty ones kept,
// so that index + 1 is the line number) and comma-separated cells (no
// quoting: the CSV files d3p reads are plain numbers and names).

#include <string>
#include <string_view>
#include <vector>

namespace d3p {

// `text` without a UTF-8 byte-order mark at its start (spreadsheets write one).
std::string_view StripUtf8Bom(std::string_view text);
// The lines of `text` (after StripUtf8Bom), each without a trailing '\r'.
std::vector<std::string_view> SplitLines(std::string_view text);
std::vector<std::string_view> SplitCsvCells(std::string_view line);
// `text` without the white space around it.
std::string_view TrimSpaces(std::string_view text);
// ASCII letters in lower case (column and unit names match case-insensitively).
std::string ToLowerAscii(std::string_view text);

}  // namespace d3p

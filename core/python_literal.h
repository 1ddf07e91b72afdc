#pragma once

// Parser for the Python literal subset used by mrcal's .cameramodel files:
// dicts, lists, tuples, strings (also b'' bytes), numbers, True/False/None,
// '#' comments and trailing commas. Produces the same tree as a JSON parse
// (tuples become arrays, bytes become strings), so that field access and
// error messages are shared with the JSON readers.

#include <nlohmann/json.hpp>
#include <string_view>

namespace d3p {

// Throws d3p::Error naming `source`, the line and column on bad syntax.
// Nesting deeper than 64 levels is rejected.
nlohmann::json ParsePythonLiteral(std::string_view text, std::string_view source);

}  // namespace d3p

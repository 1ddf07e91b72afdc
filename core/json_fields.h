#pragma once

// Typed, checked access to parsed JSON-like documents (JSON, and the Python
// literals of mrcal files, which are parsed into the same tree). Every failure
// throws d3p::Error naming the source file, the field path and the value.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace d3p {

// Where a value sits: the file and the dotted/indexed field path.
class JsonField {
 public:
  JsonField(std::string source, std::string path = {})
      : source_(std::move(source)), path_(std::move(path)) {}
  JsonField operator[](std::string_view key) const;
  JsonField operator[](size_t index) const;
  const std::string& source() const { return source_; }
  const std::string& path() const { return path_; }
  [[noreturn]] void Fail(std::string_view what, const nlohmann::json* value = nullptr) const;

 private:
  std::string source_;
  std::string path_;
};

// Parses JSON text; syntax errors name the line and column.
nlohmann::json ParseJsonText(std::string_view text, std::string_view source);

// Short readable rendering of a value for error messages (truncated).
std::string DescribeJsonValue(const nlohmann::json& value);

const nlohmann::json& RequireMember(const nlohmann::json& object, std::string_view key,
                                    const JsonField& where);
const nlohmann::json* FindMember(const nlohmann::json& object, std::string_view key,
                                 const JsonField& where);
double ReadFiniteDouble(const nlohmann::json& value, const JsonField& where);
int64_t ReadInteger(const nlohmann::json& value, const JsonField& where);
std::string ReadString(const nlohmann::json& value, const JsonField& where);
bool ReadBool(const nlohmann::json& value, const JsonField& where);
// Array of finite numbers; `expected_size` enforces a length.
std::vector<double> ReadDoubleArray(const nlohmann::json& value, const JsonField& where,
                                    std::optional<size_t> expected_size = std::nullopt);
const nlohmann::json& RequireArray(const nlohmann::json& value, const JsonField& where);
const nlohmann::json& RequireObject(const nlohmann::json& value, const JsonField& where);

}  // namespace d3p

#include "core/error.h"

#include <charconv>
#include <cmath>

namespace d3p {

std::string FormatInputError(std::string_view source, std::string_view field, std::string_view what,
                             std::string_view value) {
  std::string message;
  if (!source.empty()) message.append(source).append(": ");
  if (!field.empty()) message.append(field).append(": ");
  message.append(what);
  if (!value.empty()) message.append(" (got ").append(value).append(")");
  return message;
}

void ThrowInputError(std::string_view source, std::string_view field, std::string_view what,
                     std::string_view value) {
  throw Error(FormatInputError(source, field, what, value));
}

std::string FormatDouble(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

namespace internal {
void ThrowCheckFailure(CheckKind kind, const char* file, int line, const char* condition,
                       const std::string& message) {
  std::string text = std::string("check failed: ") + condition;
  if (!message.empty()) text += ": " + message;
  text += " [" + std::string(file) + ":" + std::to_string(line) + "]";
  if (kind == CheckKind::kInvariant) throw InternalError("internal error: " + text);
  throw Error(text);
}
}  // namespace internal

}  // namespace d3p

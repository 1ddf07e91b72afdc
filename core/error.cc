#include "core/error.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

namespace d3p {

std::string FormatInputError(std::string_view source, std::string_view field, std::string_view what,
                             std::string_view value) {
  std::string message;
  if (!source.empty()) message.append(VisibleText(source)).append(": ");
  if (!field.empty()) message.append(VisibleText(field)).append(": ");
  message.append(what);
  if (!value.empty()) message.append(" (got ").append(VisibleText(value)).append(")");
  return message;
}

void ThrowInputError(std::string_view source, std::string_view field, std::string_view what,
                     std::string_view value) {
  throw Error(FormatInputError(source, field, what, value));
}

std::string SystemErrorText(int error_number) {
  return std::system_category().message(error_number);
}

std::string VisibleText(std::string_view text) {
  std::string out;
  char escape[16];
  for (size_t i = 0; i < text.size();) {
    const auto byte = static_cast<unsigned char>(text[i]);
    // Length and code point of the UTF-8 sequence at i (0: not UTF-8).
    size_t length = byte < 0x80           ? 1
                    : (byte >> 5) == 0x6  ? 2
                    : (byte >> 4) == 0xE  ? 3
                    : (byte >> 3) == 0x1E ? 4
                                          : 0;
    char32_t code = length == 1   ? byte
                    : length == 2 ? byte & 0x1F
                    : length == 3 ? byte & 0x0F
                                  : byte & 0x07;
    if (length == 0 || i + length > text.size()) length = 0;
    for (size_t k = 1; k < length; ++k) {
      const auto next = static_cast<unsigned char>(text[i + k]);
      if ((next >> 6) != 0x2) {
        length = 0;
        break;
      }
      code = (code << 6) | (next & 0x3F);
    }
    // Overlong forms, UTF-16 surrogates and code points beyond U+10FFFF are not UTF-8 either.
    constexpr char32_t kShortest[] = {0, 0, 0x80, 0x800, 0x10000};
    if (length > 1 &&
        (code < kShortest[length] || (code >= 0xD800 && code <= 0xDFFF) || code > 0x10FFFF))
      length = 0;
    if (length == 0) {
      std::snprintf(escape, sizeof(escape), "\\x%02X", byte);
      out += escape;
      ++i;
      continue;
    }
    // Controls, no-break and other odd spaces, zero-width and direction marks, the BOM.
    const bool invisible = code < 0x20 || code == 0x7F || (code >= 0x80 && code <= 0xA0) ||
                           code == 0xAD || code == 0x2007 || (code >= 0x200B && code <= 0x200F) ||
                           (code >= 0x2028 && code <= 0x202F) ||
                           (code >= 0x2060 && code <= 0x2069) || code == 0xFE0F || code == 0xFEFF;
    if (invisible) {
      std::snprintf(escape, sizeof(escape), "\\u{%04X}", static_cast<unsigned>(code));
      out += escape;
    } else {
      out.append(text.substr(i, length));
    }
    i += length;
  }
  return out;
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

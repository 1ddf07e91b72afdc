#include "core/python_literal.h"

#include <cctype>
#include <charconv>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "core/file_io.h"

namespace d3p {
namespace {

constexpr int kMaxDepth = 64;

class Parser {
 public:
  Parser(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  nlohmann::json ParseDocument() {
    nlohmann::json value = ParseValue(0);
    SkipSpace();
    if (pos_ != text_.size()) Fail("unexpected text after the literal");
    return value;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    ThrowInputError(source_, "",
                    "invalid Python literal at " + DescribeTextPosition(text_, pos_) + ": " + what);
  }

  void SkipSpace() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '#') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++pos_;
      } else {
        break;
      }
    }
  }

  nlohmann::json ParseValue(int depth) {
    if (depth > kMaxDepth) Fail("nesting deeper than 64 levels");
    SkipSpace();
    if (pos_ >= text_.size()) Fail("unexpected end of file");
    const char c = text_[pos_];
    if (c == '{') return ParseDict(depth);
    if (c == '[') return ParseSequence(depth, ']');
    if (c == '(') return ParseSequence(depth, ')');
    if (c == '\'' || c == '"') return ParseString();
    if ((c == 'b' || c == 'B') && pos_ + 1 < text_.size() &&
        (text_[pos_ + 1] == '\'' || text_[pos_ + 1] == '"')) {
      ++pos_;
      return ParseString();
    }
    if (std::isalpha(static_cast<unsigned char>(c))) return ParseName();
    return ParseNumber();
  }

  nlohmann::json ParseDict(int depth) {
    ++pos_;  // '{'
    nlohmann::json object = nlohmann::json::object();
    while (true) {
      SkipSpace();
      if (pos_ >= text_.size()) Fail("unterminated dict");
      if (text_[pos_] == '}') {
        ++pos_;
        return object;
      }
      const nlohmann::json key = ParseValue(depth + 1);
      if (!key.is_string()) Fail("dict keys must be strings");
      SkipSpace();
      if (pos_ >= text_.size() || text_[pos_] != ':') Fail("expected ':' after a dict key");
      ++pos_;
      object[key.get<std::string>()] = ParseValue(depth + 1);
      SkipSpace();
      if (pos_ < text_.size() && text_[pos_] == ',') {
        ++pos_;
      } else if (pos_ < text_.size() && text_[pos_] != '}') {
        Fail("expected ',' or '}' in a dict");
      }
    }
  }

  nlohmann::json ParseSequence(int depth, char close) {
    ++pos_;
    nlohmann::json array = nlohmann::json::array();
    while (true) {
      SkipSpace();
      if (pos_ >= text_.size()) Fail("unterminated list");
      if (text_[pos_] == close) {
        ++pos_;
        return array;
      }
      array.push_back(ParseValue(depth + 1));
      SkipSpace();
      if (pos_ < text_.size() && text_[pos_] == ',') {
        ++pos_;
      } else if (pos_ < text_.size() && text_[pos_] != close) {
        Fail(std::string("expected ',' or '") + close + "' in a list");
      }
    }
  }

  nlohmann::json ParseString() {
    const char quote = text_[pos_++];
    std::string out;
    while (true) {
      if (pos_ >= text_.size() || text_[pos_] == '\n') Fail("unterminated string");
      const char c = text_[pos_++];
      if (c == quote) break;
      if (c != '\\') {
        out.push_back(c);
        continue;
      }
      if (pos_ >= text_.size()) Fail("unterminated string");
      const char e = text_[pos_++];
      switch (e) {
        case 'n':
          out.push_back('\n');
          break;
        case 't':
          out.push_back('\t');
          break;
        case 'r':
          out.push_back('\r');
          break;
        case '0':
          out.push_back('\0');
          break;
        case '\\':
        case '\'':
        case '"':
          out.push_back(e);
          break;
        case 'x': {
          if (pos_ + 2 > text_.size()) Fail("bad \\x escape");
          int value = 0;
          const auto r = std::from_chars(text_.data() + pos_, text_.data() + pos_ + 2, value, 16);
          if (r.ptr != text_.data() + pos_ + 2) Fail("bad \\x escape");
          out.push_back(static_cast<char>(value));
          pos_ += 2;
          break;
        }
        default:
          out.push_back('\\');
          out.push_back(e);
          break;
      }
    }
    // Keep the tree valid UTF-8 for nlohmann: replace other bytes by '?'.
    for (char& ch : out) {
      if (static_cast<unsigned char>(ch) >= 0x80) ch = '?';
    }
    return out;
  }

  nlohmann::json ParseName() {
    const size_t start = pos_;
    while (pos_ < text_.size() &&
           (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_'))
      ++pos_;
    const std::string_view name = text_.substr(start, pos_ - start);
    if (name == "True") return true;
    if (name == "False") return false;
    if (name == "None") return nullptr;
    pos_ = start;
    Fail("unknown name '" + std::string(name.substr(0, 40)) + "'");
  }

  nlohmann::json ParseNumber() {
    const size_t start = pos_;
    if (pos_ < text_.size() && (text_[pos_] == '-' || text_[pos_] == '+')) ++pos_;
    bool is_float = false;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (std::isdigit(static_cast<unsigned char>(c))) {
        ++pos_;
      } else if (c == '.' || c == 'e' || c == 'E') {
        is_float = true;
        ++pos_;
        if ((c == 'e' || c == 'E') && pos_ < text_.size() &&
            (text_[pos_] == '-' || text_[pos_] == '+'))
          ++pos_;
      } else {
        break;
      }
    }
    std::string token(text_.substr(start, pos_ - start));
    if (token.empty() || token == "-" || token == "+") {
      pos_ = start;
      Fail("expected a value");
    }
    if (token[0] == '+') token.erase(0, 1);
    if (!is_float) {
      long long value = 0;
      const auto r = std::from_chars(token.data(), token.data() + token.size(), value);
      if (r.ec == std::errc() && r.ptr == token.data() + token.size()) return value;
    }
    char* end = nullptr;
    const double value = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size()) {
      pos_ = start;
      Fail("malformed number '" + token.substr(0, 40) + "'");
    }
    return value;
  }

  std::string_view text_;
  std::string_view source_;
  size_t pos_ = 0;
};

}  // namespace

nlohmann::json ParsePythonLiteral(std::string_view text, std::string_view source) {
  return Parser(text, source).ParseDocument();
}

}  // namespace d3p

#include "core/opencv_storage_tree.h"

#include <tinyxml2.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace d3p {
namespace {

constexpr int kMaxDepth = 64;

nlohmann::json ScalarToJson(const std::string& text, bool quoted) {
  if (!quoted) {
    int64_t integer = 0;
    const char* end = text.data() + text.size();
    auto r = std::from_chars(text.data(), end, integer);
    if (!text.empty() && r.ec == std::errc() && r.ptr == end) return integer;
    double number = 0;
    const char* start = text.data() + (!text.empty() && text[0] == '+' ? 1 : 0);
    auto rd = std::from_chars(start, end, number);
    if (start != end && rd.ec == std::errc() && rd.ptr == end) return number;
    std::string lower;
    for (char c : text)
      lower.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    if (lower == ".nan") return std::numeric_limits<double>::quiet_NaN();
    if (lower == ".inf" || lower == "+.inf") return std::numeric_limits<double>::infinity();
    if (lower == "-.inf") return -std::numeric_limits<double>::infinity();
  }
  std::string safe = text;  // keep the tree valid UTF-8 for error messages
  for (char& c : safe) {
    if (static_cast<unsigned char>(c) >= 0x80) c = '?';
  }
  return safe;
}

nlohmann::json YamlToJson(const YAML::Node& node, int depth, std::string_view source) {
  if (depth > kMaxDepth) ThrowInputError(source, "", "nesting deeper than 64 levels");
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      nlohmann::json object = nlohmann::json::object();
      for (const auto& entry : node) {
        if (!entry.first.IsScalar()) ThrowInputError(source, "", "map keys must be plain names");
        object[std::string(ScalarToJson(entry.first.Scalar(), true))] =
            YamlToJson(entry.second, depth + 1, source);
      }
      return object;
    }
    case YAML::NodeType::Sequence: {
      nlohmann::json array = nlohmann::json::array();
      for (const auto& element : node) array.push_back(YamlToJson(element, depth + 1, source));
      return array;
    }
    case YAML::NodeType::Scalar:
      return ScalarToJson(node.Scalar(), node.Tag() == "!");
    default:
      return nullptr;
  }
}

nlohmann::json ParseYaml(std::string text, std::string_view source) {
  // OpenCV's "%YAML:1.0" is not a valid YAML directive; blank it, keeping line numbers.
  if (text.rfind("%YAML", 0) == 0) {
    const size_t end = text.find('\n');
    text.replace(0, end == std::string::npos ? text.size() : end, "#");
  }
  try {
    return YamlToJson(YAML::Load(text), 0, source);
  } catch (const YAML::Exception& e) {
    ThrowInputError(source, "",
                    "invalid YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                        std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

// XML leaves hold whitespace-separated tokens; "quoted" tokens may hold spaces.
nlohmann::json XmlLeafToJson(const char* text) {
  std::vector<nlohmann::json> tokens;
  const std::string s = text ? text : "";
  size_t i = 0;
  while (i < s.size()) {
    if (std::isspace(static_cast<unsigned char>(s[i]))) {
      ++i;
      continue;
    }
    if (s[i] == '"') {
      const size_t close = s.find('"', i + 1);
      const size_t end = close == std::string::npos ? s.size() : close;
      tokens.push_back(ScalarToJson(s.substr(i + 1, end - i - 1), true));
      i = end + 1;
      continue;
    }
    size_t j = i;
    while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
    tokens.push_back(ScalarToJson(s.substr(i, j - i), false));
    i = j;
  }
  if (tokens.empty()) return nullptr;
  if (tokens.size() == 1) return tokens[0];
  return tokens;
}

nlohmann::json XmlToJson(const tinyxml2::XMLElement* element, int depth, std::string_view source) {
  if (depth > kMaxDepth) ThrowInputError(source, "", "nesting deeper than 64 levels");
  const tinyxml2::XMLElement* child = element->FirstChildElement();
  if (!child) return XmlLeafToJson(element->GetText());
  // OpenCV writes sequence elements as <_>.
  if (std::string_view(child->Name()) == "_") {
    nlohmann::json array = nlohmann::json::array();
    for (; child; child = child->NextSiblingElement())
      array.push_back(XmlToJson(child, depth + 1, source));
    return array;
  }
  nlohmann::json object = nlohmann::json::object();
  for (; child; child = child->NextSiblingElement()) {
    object[std::string(ScalarToJson(child->Name(), true))] = XmlToJson(child, depth + 1, source);
  }
  return object;
}

nlohmann::json ParseXml(std::string_view text, std::string_view source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    ThrowInputError(source, "",
                    "invalid XML at line " + std::to_string(doc.ErrorLineNum()) + ": " +
                        std::string(doc.ErrorName()));
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string_view(root->Name()) != "opencv_storage") {
    ThrowInputError(source, "", "expected an <opencv_storage> root element");
  }
  nlohmann::json tree = XmlToJson(root, 0, source);
  return tree.is_object() ? tree : nlohmann::json::object();
}

}  // namespace

nlohmann::json ParseOpenCvStorageTree(std::string_view text, std::string_view source) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string_view::npos && text[first] == '<') return ParseXml(text, source);
  return ParseYaml(std::string(text), source);
}

}  // namespace d3p

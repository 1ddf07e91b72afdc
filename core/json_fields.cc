#include "core/json_fields.h"

#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/file_io.h"

namespace d3p {

JsonField JsonField::operator[](std::string_view key) const {
  return JsonField(source_, path_.empty() ? std::string(key) : path_ + "." + std::string(key));
}

JsonField JsonField::operator[](size_t index) const {
  return JsonField(source_, path_ + "[" + std::to_string(index) + "]");
}

void JsonField::Fail(std::string_view what, const nlohmann::json* value) const {
  ThrowInputError(source_, path_, what, value ? DescribeJsonValue(*value) : std::string());
}

nlohmann::json ParseJsonText(std::string_view text, std::string_view source) {
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    // Drop nlohmann's "[json.exception.parse_error.101] parse error at ... :" prefix.
    const size_t colon = what.find(": ", what.find("parse error"));
    if (colon != std::string::npos) what = what.substr(colon + 2);
    ThrowInputError(
        source, "",
        "invalid JSON at " + DescribeTextPosition(text, e.byte > 0 ? e.byte - 1 : 0) + ": " + what);
  } catch (const nlohmann::json::exception& e) {
    // e.g. out_of_range for numbers beyond double's range.
    ThrowInputError(source, "", std::string("invalid JSON: ") + e.what());
  }
}

std::string DescribeJsonValue(const nlohmann::json& value) {
  if (value.is_number_float() && !std::isfinite(value.get<double>()))
    return FormatDouble(value.get<double>());
  std::string text = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

const nlohmann::json& RequireObject(const nlohmann::json& value, const JsonField& where) {
  if (!value.is_object()) where.Fail("expected an object", &value);
  return value;
}

const nlohmann::json& RequireArray(const nlohmann::json& value, const JsonField& where) {
  if (!value.is_array()) where.Fail("expected an array", &value);
  return value;
}

const nlohmann::json* FindMember(const nlohmann::json& object, std::string_view key,
                                 const JsonField& where) {
  RequireObject(object, where);
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

const nlohmann::json& RequireMember(const nlohmann::json& object, std::string_view key,
                                    const JsonField& where) {
  const nlohmann::json* member = FindMember(object, key, where);
  if (!member) where[key].Fail("missing required field");
  return *member;
}

double ReadFiniteDouble(const nlohmann::json& value, const JsonField& where) {
  if (!value.is_number()) where.Fail("expected a number", &value);
  const double v = value.get<double>();
  if (!std::isfinite(v)) where.Fail("must be finite", &value);
  return v;
}

int64_t ReadInteger(const nlohmann::json& value, const JsonField& where) {
  if (value.is_number_unsigned() &&
      value.get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
    where.Fail("integer out of range", &value);
  }
  if (value.is_number_integer()) return value.get<int64_t>();
  if (value.is_number_float()) {
    const double v = value.get<double>();
    if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 9e15)
      return static_cast<int64_t>(v);
  }
  where.Fail("expected an integer", &value);
}

std::string ReadString(const nlohmann::json& value, const JsonField& where) {
  if (!value.is_string()) where.Fail("expected a string", &value);
  return value.get<std::string>();
}

bool ReadBool(const nlohmann::json& value, const JsonField& where) {
  if (!value.is_boolean()) where.Fail("expected true or false", &value);
  return value.get<bool>();
}

std::vector<double> ReadDoubleArray(const nlohmann::json& value, const JsonField& where,
                                    std::optional<size_t> expected_size) {
  RequireArray(value, where);
  if (expected_size && value.size() != *expected_size) {
    where.Fail("expected " + std::to_string(*expected_size) + " numbers, found " +
                   std::to_string(value.size()),
               &value);
  }
  std::vector<double> out;
  out.reserve(value.size());
  for (size_t i = 0; i < value.size(); ++i) out.push_back(ReadFiniteDouble(value[i], where[i]));
  return out;
}

}  // namespace d3p

#pragma once

// An enum's values with their names, written once: the name of a value, the
// value of a name, and the list of valid names for error messages.
//
//   constexpr EnumNames<Color, 2> kColorNames{{{{Color::kRed, "red"}, {Color::kBlue, "blue"}}}};
//   kColorNames.Name(Color::kRed) == "red";  kColorNames.Parse("blue") == Color::kBlue;

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace d3p {

template <typename Enum, size_t N>
struct EnumNames {
  std::array<std::pair<Enum, std::string_view>, N> entries;

  // "?" for a value not in the table.
  constexpr std::string_view Name(Enum value) const {
    for (const auto& [v, name] : entries) {
      if (v == value) return name;
    }
    return "?";
  }
  constexpr std::optional<Enum> Parse(std::string_view name) const {
    for (const auto& [v, n] : entries) {
      if (n == name) return v;
    }
    return std::nullopt;
  }
  // "a, b, c": the valid names, for messages.
  std::string List() const {
    std::string list;
    for (const auto& [v, name] : entries) list.append(list.empty() ? "" : ", ").append(name);
    return list;
  }
};

}  // namespace d3p

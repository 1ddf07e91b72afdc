#include "core/enum_names.h"

#include <gtest/gtest.h>

#include "core/camera.h"
#include "core/camera_formats.h"
#include "core/keypoints.h"
#include "core/logging.h"
#include "core/termination.h"

namespace d3p {
namespace {

enum class Fruit { kApple, kPear, kPlum };
constexpr EnumNames<Fruit, 2> kFruitNames{{{{Fruit::kApple, "apple"}, {Fruit::kPear, "pear"}}}};

TEST(EnumNames, NamesAndValuesBothWays) {
  static_assert(kFruitNames.Name(Fruit::kPear) == "pear");
  static_assert(*kFruitNames.Parse("apple") == Fruit::kApple);
  EXPECT_EQ(kFruitNames.Name(Fruit::kPlum), "?");
  EXPECT_FALSE(kFruitNames.Parse("plum").has_value());
  EXPECT_FALSE(kFruitNames.Parse("Apple").has_value());
  EXPECT_EQ(kFruitNames.List(), "apple, pear");
}

// Every value of the enums that use a table reads back from its name.
template <typename Enum>
void ExpectRoundTrip(std::initializer_list<Enum> values, auto name, auto parse) {
  for (Enum v : values) {
    const std::string_view n = name(v);
    EXPECT_NE(n, "?");
    const auto back = parse(n);
    ASSERT_TRUE(back.has_value()) << n;
    EXPECT_EQ(*back, v) << n;
  }
}

TEST(EnumNames, TheLibrarysTablesRoundTrip) {
  ExpectRoundTrip({DistortionModel::kNone, DistortionModel::kOpenCV4, DistortionModel::kOpenCV5,
                   DistortionModel::kOpenCV8},
                  DistortionModelName, ParseDistortionModel);
  ExpectRoundTrip({KeypointLayout::kCoco18, KeypointLayout::kBody25, KeypointLayout::kBody25B,
                   KeypointLayout::kHalpe26, KeypointLayout::kCoco17},
                  KeypointLayoutName, ParseKeypointLayout);
  ExpectRoundTrip(
      {LogLevel::kDebug, LogLevel::kInfo, LogLevel::kWarning, LogLevel::kError, LogLevel::kOff},
      LogLevelName, ParseLogLevel);
  ExpectRoundTrip({Termination::kConvergence, Termination::kNoConvergence, Termination::kFailure},
                  TerminationName, [](std::string_view n) { return kTerminationNames.Parse(n); });
  for (CameraFileFormat f : kAllCameraFileFormats) {
    EXPECT_EQ(ParseCameraFileFormat(CameraFileFormatName(f)), f);
  }
  EXPECT_EQ(DistortionModelName(DistortionModel::kNone), "pinhole");
  EXPECT_FALSE(ParseKeypointLayout("body_25").has_value());
}

}  // namespace
}  // namespace d3p

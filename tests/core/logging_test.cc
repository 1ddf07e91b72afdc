#include "core/logging.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/progress.h"

namespace d3p {
namespace {

TEST(Logging, LevelsFilterAndSinkReceives) {
  std::vector<std::pair<LogLevel, std::string>> seen;
  LogSink old =
      SetLogSink([&](LogLevel l, std::string_view m) { seen.emplace_back(l, std::string(m)); });
  const LogLevel old_level = GetLogLevel();
  SetLogLevel(LogLevel::kWarning);
  D3P_LOG(kInfo) << "hidden";
  D3P_LOG(kWarning) << "shown " << 42;
  SetLogLevel(LogLevel::kDebug);
  D3P_LOG(kDebug) << "debug";
  SetLogLevel(old_level);
  SetLogSink(old);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].second, "shown 42");
  EXPECT_EQ(seen[1].first, LogLevel::kDebug);
  EXPECT_EQ(ParseLogLevel("warning"), LogLevel::kWarning);
  EXPECT_FALSE(ParseLogLevel("loud").has_value());
}

TEST(Progress, ReporterRateLimitsAndFinishes) {
  std::vector<ProgressEvent> events;
  {
    ProgressReporter r([&](const ProgressEvent& e) { events.push_back(e); }, "work", 1000,
                       std::chrono::milliseconds(10000));
    for (int i = 0; i < 1000; ++i) r.Advance();
  }
  ASSERT_GE(events.size(), 2u);
  EXPECT_LE(events.size(), 3u);  // start, reached total, finished
  EXPECT_EQ(events.front().done, 0);
  EXPECT_TRUE(events.back().finished);
  EXPECT_EQ(events.back().done, 1000);
  ProgressReporter silent({}, "nothing", 3);  // an empty callback is fine
  silent.Advance(3);
}

}  // namespace
}  // namespace d3p

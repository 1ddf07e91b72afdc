#pragma once

// The one logger of the toolkit. Library code logs through D3P_LOG and never
// writes to std::cout; the CLI decides the level (--verbose/--quiet) and where
// messages go (stderr by default).

#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

namespace d3p {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3, kOff = 4 };

std::string_view LogLevelName(LogLevel level);
// Parses "debug", "info", "warning", "error", "off"; nullopt otherwise.
std::optional<LogLevel> ParseLogLevel(std::string_view name);

using LogSink = std::function<void(LogLevel, std::string_view message)>;

// Messages below the threshold are dropped before they are formatted.
void SetLogLevel(LogLevel level);
LogLevel GetLogLevel();
bool LogEnabled(LogLevel level);
// Replaces the sink (stderr with a level prefix by default); returns the old one.
LogSink SetLogSink(LogSink sink);
void Log(LogLevel level, std::string_view message);

namespace internal {
class LogMessage {
 public:
  explicit LogMessage(LogLevel level) : level_(level) {}
  LogMessage(const LogMessage&) = delete;
  LogMessage& operator=(const LogMessage&) = delete;
  ~LogMessage() { Log(level_, stream_.str()); }
  std::ostringstream& stream() { return stream_; }

 private:
  LogLevel level_;
  std::ostringstream stream_;
};
}  // namespace internal

}  // namespace d3p

// D3P_LOG(kInfo) << "calibrated " << n << " cameras";
#define D3P_LOG(level)                              \
  if (!::d3p::LogEnabled(::d3p::LogLevel::level)) { \
  } else                                            \
    ::d3p::internal::LogMessage(::d3p::LogLevel::level).stream()

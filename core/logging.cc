#include "core/logging.h"

#include <atomic>
#include <cstdio>
#include <mutex>

#include "core/enum_names.h"

namespace d3p {
namespace {

std::atomic<LogLevel> g_level{LogLevel::kInfo};
std::mutex g_sink_mutex;

void StderrSink(LogLevel level, std::string_view message) {
  std::fprintf(stderr, "[%s] %.*s\n", LogLevelName(level).data(), static_cast<int>(message.size()),
               message.data());
}

LogSink& Sink() {
  static LogSink sink = StderrSink;
  return sink;
}

}  // namespace

namespace {
constexpr EnumNames<LogLevel, 5> kLogLevelNames{{{{LogLevel::kDebug, "debug"},
                                                  {LogLevel::kInfo, "info"},
                                                  {LogLevel::kWarning, "warning"},
                                                  {LogLevel::kError, "error"},
                                                  {LogLevel::kOff, "off"}}}};
}  // namespace

std::string_view LogLevelName(LogLevel level) { return kLogLevelNames.Name(level); }

std::optional<LogLevel> ParseLogLevel(std::string_view name) { return kLogLevelNames.Parse(name); }

void SetLogLevel(LogLevel level) { g_level = level; }
LogLevel GetLogLevel() { return g_level; }
bool LogEnabled(LogLevel level) { return level >= g_level.load() && level != LogLevel::kOff; }

LogSink SetLogSink(LogSink sink) {
  std::lock_guard<std::mutex> lock(g_sink_mutex);
  LogSink old = std::move(Sink());
  Sink() = sink ? std::move(sink) : LogSink(StderrSink);
  return old;
}

void Log(LogLevel level, std::string_view message) {
  if (!LogEnabled(level)) return;
  std::lock_guard<std::mutex> lock(g_sink_mutex);
  Sink()(level, message);
}

}  // namespace d3p

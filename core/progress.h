#pragma once

// Progress reporting. Long-running library functions take a ProgressCallback
// (may be empty) and report through a ProgressReporter; the CLI turns the
// events into a progress bar on a terminal, or periodic plain lines otherwise.

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

namespace d3p {

struct ProgressEvent {
  std::string task;   // what is being done, e.g. "validate keypoints"
  int64_t done = 0;   // units finished so far
  int64_t total = 0;  // units in all; 0 when unknown
  bool finished = false;
};

using ProgressCallback = std::function<void(const ProgressEvent&)>;

// Rate-limits reports so that hot loops can call Advance() on every item.
class ProgressReporter {
 public:
  ProgressReporter(ProgressCallback callback, std::string task, int64_t total,
                   std::chrono::milliseconds min_interval = std::chrono::milliseconds(100));
  ~ProgressReporter();  // reports `finished` if Finish() was not called
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  void Advance(int64_t units = 1);
  void Finish();
  int64_t done() const { return event_.done; }

 private:
  void Emit();

  ProgressCallback callback_;
  ProgressEvent event_;
  std::chrono::milliseconds min_interval_;
  std::chrono::steady_clock::time_point last_emit_;
};

}  // namespace d3p

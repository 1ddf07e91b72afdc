#include "core/progress.h"

#include <utility>

namespace d3p {

ProgressReporter::ProgressReporter(ProgressCallback callback, std::string task, int64_t total,
                                   std::chrono::milliseconds min_interval)
    : callback_(std::move(callback)), min_interval_(min_interval) {
  event_.task = std::move(task);
  event_.total = total;
  Emit();
}

ProgressReporter::~ProgressReporter() {
  if (!event_.finished) Finish();
}

void ProgressReporter::Advance(int64_t units) {
  event_.done += units;
  if (!callback_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_emit_ >= min_interval_ || event_.done == event_.total) Emit();
}

void ProgressReporter::Finish() {
  event_.finished = true;
  Emit();
}

void ProgressReporter::Emit() {
  last_emit_ = std::chrono::steady_clock::now();
  if (callback_) callback_(event_);
}

}  // namespace d3p

#pragma once

// Writes label sets on worker threads while the caller renders the next ones:
// file encoding (PNG deflate, float16 expansion of POF and heatmaps, fsync)
// costs several times the rendering, so on a machine with spare cores it must
// not wait in line behind it. Each set is still written by WriteLabelSet
// (atomic files, labels.json last), so a crash or an error leaves complete
// frames and no half-written ones.

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "iuv_render/label_set.h"

namespace d3p {

struct LabelWriteJob {
  std::filesystem::path dir;
  std::string stem, frame;
  Camera camera;
  BodyParameters parameters;
  LabelSetOptions options;
  // Called on the writing thread with the files written (names relative to `dir`).
  std::function<void(const std::vector<UnitFile>&)> on_written;
};

class AsyncLabelWriter {
 public:
  // `threads` workers (0: every Write() runs on the caller's thread); at most
  // `max_pending` sets queued or being written before Write() waits (memory
  // stays bounded: each set holds its images).
  explicit AsyncLabelWriter(int threads, int max_pending = 0);
  // Waits for what is queued; errors not collected by Finish() are dropped.
  ~AsyncLabelWriter();
  AsyncLabelWriter(const AsyncLabelWriter&) = delete;
  AsyncLabelWriter& operator=(const AsyncLabelWriter&) = delete;

  // A set to compute the next labels into: one already written when there is
  // one (its buffers are reused), else a new one.
  std::unique_ptr<LabelSet> FreeSet();
  // Queues `set` for writing. Throws the first error a worker met (the job
  // that failed and everything queued after it are not written).
  void Write(std::unique_ptr<LabelSet> set, LabelWriteJob job);
  // Waits until everything queued is written (after an error: until the
  // writes under way end); throws the first error.
  void Finish();
  int threads() const { return static_cast<int>(workers_.size()); }
  // How many sets a writer of `threads` workers can hold in memory at once: those queued or
  // being written, and the one the caller computes.
  static int SetsInFlight(int threads, int max_pending = 0) {
    return threads == 0 ? 1 : PendingLimit(threads, max_pending) + 1;
  }

 private:
  static int PendingLimit(int threads, int max_pending) {
    return max_pending > 0 ? max_pending : std::max(1, 2 * threads);
  }
  void Work();
  void ThrowIfFailed();  // with mutex_ held

  std::vector<std::thread> workers_;
  size_t max_pending_;
  std::mutex mutex_;
  std::condition_variable wake_workers_, wake_caller_;
  std::deque<std::pair<std::unique_ptr<LabelSet>, LabelWriteJob>> queue_;
  std::vector<std::unique_ptr<LabelSet>> free_;
  size_t in_flight_ = 0;  // queued plus being written
  bool stopping_ = false;
  std::exception_ptr error_;
};

}  // namespace d3p

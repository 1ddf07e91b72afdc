#include "iuv_render/label_writer.h"

#include <algorithm>

namespace d3p {
namespace {

void WriteJob(const LabelWriteJob& job, const LabelSet& set) {
  const std::vector<UnitFile> files =
      WriteLabelSet(job.dir, job.stem, set, job.camera, job.parameters, job.frame, job.options);
  if (job.on_written) job.on_written(files);
}

}  // namespace

AsyncLabelWriter::AsyncLabelWriter(int threads, int max_pending)
    : max_pending_(static_cast<size_t>(PendingLimit(threads, max_pending))) {
  for (int i = 0; i < threads; ++i) workers_.emplace_back([this] { Work(); });
}

AsyncLabelWriter::~AsyncLabelWriter() {
  {
    std::unique_lock lock(mutex_);
    wake_caller_.wait(lock, [&] { return in_flight_ == 0; });
    stopping_ = true;
    queue_.clear();
  }
  wake_workers_.notify_all();
  for (std::thread& t : workers_) t.join();
}

std::unique_ptr<LabelSet> AsyncLabelWriter::FreeSet() {
  std::lock_guard lock(mutex_);
  if (free_.empty()) return std::make_unique<LabelSet>();
  std::unique_ptr<LabelSet> set = std::move(free_.back());
  free_.pop_back();
  return set;
}

void AsyncLabelWriter::ThrowIfFailed() {
  if (error_) std::rethrow_exception(error_);
}

void AsyncLabelWriter::Write(std::unique_ptr<LabelSet> set, LabelWriteJob job) {
  if (workers_.empty()) {
    WriteJob(job, *set);
    std::lock_guard lock(mutex_);
    free_.push_back(std::move(set));
    return;
  }
  {
    std::unique_lock lock(mutex_);
    wake_caller_.wait(lock, [&] { return in_flight_ < max_pending_ || error_; });
    ThrowIfFailed();
    queue_.emplace_back(std::move(set), std::move(job));
    ++in_flight_;
  }
  wake_workers_.notify_one();
}

void AsyncLabelWriter::Finish() {
  std::unique_lock lock(mutex_);
  // After an error the queue is dropped; what is being written still finishes.
  wake_caller_.wait(lock, [&] { return in_flight_ == 0; });
  ThrowIfFailed();
}

void AsyncLabelWriter::Work() {
  for (;;) {
    std::pair<std::unique_ptr<LabelSet>, LabelWriteJob> item;
    {
      std::unique_lock lock(mutex_);
      wake_workers_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      item = std::move(queue_.front());
      queue_.pop_front();
    }
    std::exception_ptr failure;
    try {
      WriteJob(item.second, *item.first);
    } catch (...) {
      failure = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      --in_flight_;
      if (failure && !error_) {
        error_ = failure;
        in_flight_ -= queue_.size();  // the rest is abandoned
        queue_.clear();
      }
      free_.push_back(std::move(item.first));
    }
    wake_caller_.notify_all();
  }
}

}  // namespace d3p

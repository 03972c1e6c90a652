#pragma once
// Hands a reader's samples to a consumer on a second thread, in batches, so that parsing and
// estimating run side by side on two cores. Order is kept (samples and segment breaks in one
// stream); memory is bounded (kBatchesInFlight batches of kBatchSamples); an exception the
// consumer throws ends the consumer and is rethrown to the reader at its next call.
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace vimu::host::analysis {

// Consumer: void sample(std::int64_t time_ns, const std::int64_t* values); void segment_break().
template <typename Consumer>
class SampleHandoff {
 public:
  static constexpr std::size_t kBatchSamples = 8192;
  static constexpr std::size_t kBatchesInFlight = 3;

  SampleHandoff(Consumer& consumer, std::size_t channels) : consumer_(consumer), channels_(channels), worker_([this] { work(); }) {
    open_.values.reserve(kBatchSamples * channels_);
  }
  ~SampleHandoff() { stop(); }
  SampleHandoff(const SampleHandoff&) = delete;
  SampleHandoff& operator=(const SampleHandoff&) = delete;

  void sample(std::int64_t time_ns, const std::int64_t* values) {
    open_.events.push_back({time_ns, false});
    open_.values.insert(open_.values.end(), values, values + channels_);
    if (open_.events.size() == kBatchSamples) hand_over();
  }
  void segment_break() { open_.events.push_back({0, true}); }
  // Waits until the consumer has seen everything; rethrows what it threw.
  void finish() {
    hand_over();
    stop();
    if (error_) std::rethrow_exception(error_);
  }

 private:
  struct Event {
    std::int64_t time_ns;
    bool segment_break;
  };
  struct Batch {
    std::vector<Event> events;
    std::vector<std::int64_t> values;  // channels_ per sample event
  };

  void hand_over() {
    std::unique_lock lock(mutex_);
    space_.wait(lock, [this] { return queue_.size() < kBatchesInFlight || error_; });
    if (error_) std::rethrow_exception(error_);
    Batch next;
    next.values.reserve(kBatchSamples * channels_);
    queue_.push_back(std::move(open_));
    open_ = std::move(next);
    ready_.notify_one();
  }
  void stop() {
    {
      std::lock_guard lock(mutex_);
      closing_ = true;
    }
    ready_.notify_one();
    if (worker_.joinable()) worker_.join();
  }
  void work() {
    for (;;) {
      Batch batch;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [this] { return !queue_.empty() || closing_; });
        if (queue_.empty()) return;
        batch = std::move(queue_.front());
        queue_.pop_front();
      }
      space_.notify_one();
      try {
        const std::int64_t* values = batch.values.data();
        for (const Event& event : batch.events) {
          if (event.segment_break) {
            consumer_.segment_break();
          } else {
            consumer_.sample(event.time_ns, values);
            values += channels_;
          }
        }
      } catch (...) {
        std::lock_guard lock(mutex_);
        error_ = std::current_exception();
        queue_.clear();
        space_.notify_one();
        return;
      }
    }
  }

  Consumer& consumer_;
  const std::size_t channels_;
  Batch open_;
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::deque<Batch> queue_;
  bool closing_ = false;
  std::exception_ptr error_;
  std::thread worker_;  // last: starts after the members it uses
};

}  // namespace vimu::host::analysis

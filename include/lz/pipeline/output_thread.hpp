#pragma once
// One output (stdout, the flight log, the overlay PNGs, the log lines on stderr) on a thread of its
// own behind a bounded queue, so that the decision path never waits for output I/O: push() takes
// the queue's own short lock and returns; the output's thread does the writing.
//  - Back-pressure: when the queue is full, push() drops the oldest item and counts it. The consumer
//    is told how many were dropped before the item it gets (a log writes a gap marker).
//  - Latest-only (capacity 1): an output that acts on a decision gets the newest one after a stall,
//    never a backlog.
//  - An output that ends (EPIPE on stdout) returns false from its consumer: from then on every item
//    is counted as dropped, and the rest of the program goes on.
// Threading: push() and stats() from any thread; close() once, from the owner (not from the
// consumer). The consumer runs on the output's thread only, one item at a time.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

namespace lz::pipeline {

struct OutputStats {
  uint64_t pushed = 0;    ///< items handed to push()
  uint64_t written = 0;   ///< items the consumer took (returned true)
  uint64_t dropped = 0;   ///< oldest items dropped on a full queue, plus those pushed after the output ended or left at close
  size_t max_depth = 0;   ///< the most items queued at once
  bool ended = false;     ///< the consumer returned false (the output is gone)
};

template <class T>
class OutputThread {
 public:
  /// consume(item, dropped_before): the items dropped since the previous consumed one. Returns false
  /// when the output has ended for good. It must not throw (a throw counts as the output ending).
  using Consume = std::function<bool(T& item, uint64_t dropped_before)>;

  /// capacity >= 1 items; the thread starts at once. lossless: push() waits for room instead of
  /// dropping (deterministic mode and replay, where every line counts and nothing is live).
  OutputThread(std::string name, size_t capacity, Consume consume, bool lossless = false)
      : name_(std::move(name)), capacity_(capacity < 1 ? 1 : capacity), lossless_(lossless), consume_(std::move(consume)) {
    thread_ = std::thread([this] { loop(); });
  }
  ~OutputThread() { close(std::chrono::milliseconds(0)); }
  OutputThread(const OutputThread&) = delete;
  OutputThread& operator=(const OutputThread&) = delete;

  /// Never waits for the output (lossless: waits for room): at most the queue's lock.
  void push(T item) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      ++stats_.pushed;
      if (lossless_) drain_cv_.wait(lock, [&] { return queue_.size() < capacity_ || stats_.ended || closing_; });
      if (stats_.ended || closing_) {
        ++stats_.dropped;
        return;
      }
      if (queue_.size() >= capacity_) {
        queue_.pop_front();
        ++stats_.dropped;
        ++gap_;
      }
      queue_.push_back(std::move(item));
      if (queue_.size() > stats_.max_depth) stats_.max_depth = queue_.size();
    }
    cv_.notify_one();
  }

  /// Lets the consumer write what is queued for at most `drain` (an output that stalls does not hold
  /// the program's end), then stops the thread. What is left is counted as dropped. Idempotent.
  /// A consumer blocked inside one write is waited for (its own I/O decides how long).
  void close(std::chrono::milliseconds drain = std::chrono::milliseconds(2000)) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      if (!thread_.joinable()) return;
      drain_cv_.wait_for(lock, drain, [&] { return (queue_.empty() && !busy_) || stats_.ended; });
      closing_ = true;
      stats_.dropped += queue_.size();
      queue_.clear();
    }
    cv_.notify_all();
    thread_.join();
  }

  OutputStats stats() const {
    std::lock_guard<std::mutex> lock(mu_);
    return stats_;
  }
  size_t depth() const {
    std::lock_guard<std::mutex> lock(mu_);
    return queue_.size();
  }
  const std::string& name() const { return name_; }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mu_);
    for (;;) {
      cv_.wait(lock, [&] { return closing_ || !queue_.empty(); });
      if (queue_.empty()) return;  // closing, nothing left
      T item = std::move(queue_.front());
      queue_.pop_front();
      if (lossless_) drain_cv_.notify_all();  // room for a waiting push()
      const uint64_t gap = gap_;
      gap_ = 0;
      busy_ = true;
      lock.unlock();
      bool ok = false;
      try {
        ok = consume_(item, gap);
      } catch (...) {
        ok = false;
      }
      lock.lock();
      busy_ = false;
      if (ok) {
        ++stats_.written;
      } else {
        stats_.ended = true;
        stats_.dropped += 1 + queue_.size();
        queue_.clear();
      }
      if (queue_.empty()) drain_cv_.notify_all();
      if (stats_.ended) {
        drain_cv_.notify_all();
        cv_.wait(lock, [&] { return closing_; });
        return;
      }
    }
  }

  const std::string name_;
  const size_t capacity_;
  const bool lossless_;
  Consume consume_;
  mutable std::mutex mu_;
  std::condition_variable cv_, drain_cv_;
  std::deque<T> queue_;
  uint64_t gap_ = 0;      // dropped since the last item the consumer took
  bool busy_ = false;     // the consumer holds an item
  bool closing_ = false;
  OutputStats stats_;
  std::thread thread_;
};

}  // namespace lz::pipeline

#include "lz/imu/attitude_buffer.hpp"

#include <algorithm>

namespace lz::imu {

AttitudeBuffer::AttitudeBuffer(size_t capacity) : slots_(std::max<size_t>(capacity, 2)) {}

void AttitudeBuffer::push(int64_t t_ns, const Eigen::Quaterniond& q_world_body) {
  const uint64_t k = count_.load(std::memory_order_relaxed);
  if (k > first_.load(std::memory_order_relaxed) && t_ns <= last_pushed_t_ns_) return;
  const Eigen::Quaterniond q = q_world_body.normalized();
  Slot& s = slots_[k % slots_.size()];
  const uint64_t v = s.version.load(std::memory_order_relaxed);
  // Seqlock without fences (TSan models no fences): the data stores are releases, so a reader that
  // sees any new datum also sees the odd version in its re-check; the final even version is a
  // release of the data.
  s.version.store(v + 1, std::memory_order_relaxed);
  s.t_ns.store(t_ns, std::memory_order_release);
  s.q[0].store(q.w(), std::memory_order_release);
  s.q[1].store(q.x(), std::memory_order_release);
  s.q[2].store(q.y(), std::memory_order_release);
  s.q[3].store(q.z(), std::memory_order_release);
  s.version.store(v + 2, std::memory_order_release);
  last_pushed_t_ns_ = t_ns;
  count_.store(k + 1, std::memory_order_release);
}

bool AttitudeBuffer::read(uint64_t k, int64_t& t, Eigen::Quaterniond& q) const {
  const size_t cap = slots_.size();
  const Slot& s = slots_[k % cap];
  const uint64_t expected = 2 * (k / cap + 1);
  const uint64_t v1 = s.version.load(std::memory_order_acquire);
  if (v1 != expected) return false;  // overwritten by a newer lap, or being overwritten
  // Acquire loads: the re-check below cannot move before them (x86: plain loads).
  t = s.t_ns.load(std::memory_order_acquire);
  const double w = s.q[0].load(std::memory_order_acquire);
  const double x = s.q[1].load(std::memory_order_acquire);
  const double y = s.q[2].load(std::memory_order_acquire);
  const double z = s.q[3].load(std::memory_order_acquire);
  const uint64_t v2 = s.version.load(std::memory_order_relaxed);
  if (v2 != expected) return false;
  q = Eigen::Quaterniond(w, x, y, z);
  return true;
}

void AttitudeBuffer::reset() { first_.store(count_.load(std::memory_order_relaxed), std::memory_order_release); }

int64_t AttitudeBuffer::newestTimeNs() const {
  for (;;) {
    const uint64_t n = count_.load(std::memory_order_acquire);
    if (n == 0 || n <= first_.load(std::memory_order_acquire)) return 0;
    int64_t t;
    Eigen::Quaterniond q;
    if (read(n - 1, t, q)) return t;
    // Only possible if the writer lapped the whole ring meanwhile: retry with the new count.
  }
}

std::optional<Eigen::Quaterniond> AttitudeBuffer::at(int64_t t_ns, int64_t tolerance_ns, int64_t max_gap_ns) const {
  Miss unused;
  return at(t_ns, tolerance_ns, max_gap_ns, unused);
}

std::optional<Eigen::Quaterniond> AttitudeBuffer::at(int64_t t_ns, int64_t tolerance_ns, int64_t max_gap_ns,
                                                     Miss& why) const {
  const uint64_t cap = slots_.size();
  for (;;) {
    why = Miss{};
    const uint64_t n = count_.load(std::memory_order_acquire);
    const uint64_t first = first_.load(std::memory_order_acquire);
    if (n == 0 || n <= first) {
      why.kind = Miss::Kind::Empty;
      return std::nullopt;
    }
    int64_t t_new;
    Eigen::Quaterniond q_new;
    if (!read(n - 1, t_new, q_new)) continue;  // lapped meanwhile
    why.newest_ns = t_new;
    if (t_ns >= t_new) {
      if (t_ns - t_new <= tolerance_ns) return q_new;
      why.kind = Miss::Kind::TooNew;
      why.before_ns = t_new;
      return std::nullopt;
    }
    // Binary search for the first sample newer than t_ns in [oldest, n - 1] (sample n - 1 is).
    // Samples that fail to read have been overwritten, which only happens to the oldest ones, so
    // counting them as "not newer" keeps the predicate monotonic.
    const uint64_t oldest = std::max(first, n > cap ? n - cap : 0);
    uint64_t lo = oldest, hi = n - 1;
    int64_t t_k;
    Eigen::Quaterniond q_k;
    int64_t t_hi = t_new;  // time of sample hi
    while (lo < hi) {
      const uint64_t mid = lo + (hi - lo) / 2;
      if (read(mid, t_k, q_k) && t_k > t_ns) {
        hi = mid;
        t_hi = t_k;
      } else {
        lo = mid + 1;
      }
    }
    if (lo == oldest) {  // older than the oldest stored sample (the earliest one read newer than t)
      why.kind = Miss::Kind::TooOld;
      why.after_ns = t_hi;
      return std::nullopt;
    }
    const uint64_t k0 = lo - 1;
    int64_t t0, t1;
    Eigen::Quaterniond q0, q1;
    // The writer may have lapped the search: re-read both ends and retry if they no longer bracket.
    if (!read(k0, t0, q0) || !read(k0 + 1, t1, q1) || !(t0 <= t_ns && t_ns < t1)) continue;
    if (t_ns == t0) return q0.normalized();
    if (t1 - t0 > max_gap_ns) {  // an IMU dropout: nothing recent vouches for t
      why.kind = Miss::Kind::Gap;
      why.before_ns = t0;
      why.after_ns = t1;
      return std::nullopt;
    }
    const double alpha = static_cast<double>(t_ns - t0) / static_cast<double>(t1 - t0);
    return q0.slerp(alpha, q1).normalized();
  }
}

}  // namespace lz::imu

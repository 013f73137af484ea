#include "lz/capture/frame_pairer.hpp"

#include <cstdlib>
#include <stdexcept>

namespace lz::capture {
namespace {

// GigE Vision 1.x block ids run 1..65535 and skip 0.
constexpr int64_t kIdPeriod = 65535;

int64_t wrapId(int64_t id) {
  int64_t m = (id - 1) % kIdPeriod;
  if (m < 0) m += kIdPeriod;
  return m + 1;
}

}  // namespace

FramePairer::Mode FramePairer::parseMode(const std::string& s) {
  if (s == "frame_id") return Mode::FrameId;
  if (s == "timestamp") return Mode::Timestamp;
  if (s == "host_timestamp") return Mode::HostTimestamp;
  throw std::invalid_argument("unknown pairing mode '" + s + "'");
}

FramePairer::FramePairer(Mode mode, int64_t tolerance_ns, size_t max_pending, bool wrap16)
    : mode_(mode), tol_ns_(tolerance_ns), max_pending_(std::max<size_t>(1, max_pending)), wrap16_(wrap16) {}

int64_t FramePairer::key(const CameraImage& img) const {
  return mode_ == Mode::Timestamp ? img.t_device_ns : img.t_host_ns;
}

bool FramePairer::matches(const CameraImage& l, const CameraImage& r) const {
  if (mode_ == Mode::FrameId) {
    const int64_t want = static_cast<int64_t>(l.frame_id) + offset_;
    return wrap16_ ? wrapId(want) == wrapId(static_cast<int64_t>(r.frame_id))
                   : want == static_cast<int64_t>(r.frame_id);
  }
  return std::llabs(key(l) - key(r)) <= tol_ns_;
}

void FramePairer::add(int side, CameraImage img) {
  auto& q = side_[side & 1];
  q.push_back(std::move(img));
  tryPair();
  while (q.size() > max_pending_) {
    q.pop_front();
    ++unpaired_;
  }
}

void FramePairer::tryPair() {
  auto& L = side_[0];
  auto& R = side_[1];
  if (mode_ == Mode::FrameId && !offset_known_) {
    // Learn the offset from the newest left and right images that arrived together.
    for (auto l = L.rbegin(); l != L.rend() && !offset_known_; ++l) {
      for (auto r = R.rbegin(); r != R.rend(); ++r) {
        if (std::llabs(l->t_host_ns - r->t_host_ns) <= tol_ns_) {
          offset_ = static_cast<int64_t>(r->frame_id) - static_cast<int64_t>(l->frame_id);
          offset_known_ = true;
          break;
        }
      }
    }
    if (!offset_known_) return;
  }
  bool progress = true;
  while (progress && !L.empty() && !R.empty()) {
    progress = false;
    // Best match: for timestamps the closest pair, for ids the equal one.
    size_t bi = 0, bj = 0;
    int64_t best = -1;
    for (size_t i = 0; i < L.size(); ++i) {
      for (size_t j = 0; j < R.size(); ++j) {
        if (!matches(L[i], R[j])) continue;
        const int64_t d = mode_ == Mode::FrameId ? 0 : std::llabs(key(L[i]) - key(R[j]));
        if (best < 0 || d < best) {
          best = d;
          bi = i;
          bj = j;
        }
      }
    }
    if (best < 0) break;
    // Everything older than the match on either side can never pair: drop it.
    unpaired_ += bi + bj;
    L.erase(L.begin(), L.begin() + static_cast<std::ptrdiff_t>(bi));
    R.erase(R.begin(), R.begin() + static_cast<std::ptrdiff_t>(bj));
    out_.push_back(StereoPair{std::move(L.front()), std::move(R.front())});
    L.pop_front();
    R.pop_front();
    ++paired_;
    progress = true;
  }
}

std::optional<StereoPair> FramePairer::pop() {
  if (out_.empty()) return std::nullopt;
  StereoPair p = std::move(out_.front());
  out_.pop_front();
  return p;
}

void FramePairer::reset() {
  unpaired_ += side_[0].size() + side_[1].size();
  side_[0].clear();
  side_[1].clear();
  offset_known_ = false;
  offset_ = 0;
}

}  // namespace lz::capture

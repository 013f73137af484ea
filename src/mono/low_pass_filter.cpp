#include "lz/mono/low_pass_filter.hpp"

#include <cmath>
#include <limits>

#include "lz/core/error.hpp"

namespace lz::mono {

LowPassFilter::LowPassFilter(double cutoff_hz, int64_t max_gap_ns)
    : cutoff_hz_(cutoff_hz), rc_s_(0.0), max_gap_ns_(max_gap_ns) {
  if (!(cutoff_hz > 0.0) || !std::isfinite(cutoff_hz)) {
    throw InputError("mono", "mono.lowpass_cutoff_hz", "a finite cut-off frequency > 0 Hz");
  }
  if (max_gap_ns <= 0) throw InputError("mono", "mono.lowpass_max_gap_s", "a gap limit > 0 s");
  rc_s_ = 1.0 / (2.0 * M_PI * cutoff_hz);
}

double LowPassFilter::update(double x, int64_t t_ns) {
  if (!std::isfinite(x)) return value();
  if (initialised_) {
    const int64_t dt_ns = t_ns - last_t_ns_;
    if (dt_ns <= 0 || dt_ns > max_gap_ns_) {
      ++restarts_;
      initialised_ = false;
    } else {
      const double dt_s = static_cast<double>(dt_ns) * 1e-9;
      const double alpha = dt_s / (rc_s_ + dt_s);
      y_ += alpha * (x - y_);
    }
  }
  if (!initialised_) {
    y_ = x;
    initialised_ = true;
  }
  last_t_ns_ = t_ns;
  return y_;
}

void LowPassFilter::reset() {
  initialised_ = false;
  y_ = 0.0;
  last_t_ns_ = 0;
}

double LowPassFilter::value() const { return initialised_ ? y_ : std::numeric_limits<double>::quiet_NaN(); }

}  // namespace lz::mono

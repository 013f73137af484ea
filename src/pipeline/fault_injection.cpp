#include "lz/pipeline/fault_injection.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <utility>

namespace lz::pipeline {

namespace {
int64_t sToNs(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }
}  // namespace

FaultInjectingSource::FaultInjectingSource(std::unique_ptr<capture::Source> inner, const FaultConfig& cfg)
    : inner_(std::move(inner)), cfg_(cfg) {}

std::string FaultInjectingSource::describe() const {
  return fmt::format("{} with injected faults (stage {} {}, imu {}, frame {}, {:.2f}-{:.2f} s)", inner_->describe(),
                     cfg_.stage, cfg_.stage_fault, cfg_.imu, cfg_.frame, cfg_.from_s, cfg_.to_s);
}

bool FaultInjectingSource::inWindow(int64_t t_sensor_ns) const {
  const int64_t t = t_sensor_ns - t0_ns_;
  return t >= sToNs(cfg_.from_s) && t < sToNs(cfg_.to_s);
}

bool FaultInjectingSource::next(capture::SourceEvent& ev) {
  using Kind = capture::SourceEvent::Kind;
  for (;;) {
    if (!inner_->next(ev)) return false;
    if (!have_t0_) {
      have_t0_ = true;
      t0_ns_ = ev.t_sensor_ns;
    }
    const bool in = inWindow(ev.t_sensor_ns);
    // clock_backwards: from from_s on, every event reads clock_backwards_s earlier (a replay's
    // clock, or a camera's, reset once).
    if (cfg_.frame == "clock_backwards" && ev.t_sensor_ns - t0_ns_ >= sToNs(cfg_.from_s)) {
      const int64_t back = sToNs(cfg_.clock_backwards_s);
      ev.t_sensor_ns -= back;
      if (ev.kind == Kind::Imu) ev.imu.t_ns -= back;
      if (!stepped_back_) {
        stepped_back_ = true;
        ++injected_;
      }
    }
    if (ev.kind == Kind::Imu) {
      if (in && cfg_.imu != "none") {
        ++injected_;
        if (cfg_.imu == "stop") continue;  // the stream goes silent
        if (cfg_.imu == "jump") {
          ev.imu.t_ns += sToNs(cfg_.imu_jump_s);
          ev.t_sensor_ns = ev.imu.t_ns;
        } else if (cfg_.imu == "repeat") {
          ev.imu.t_ns = last_imu_t_ns_;  // the previous sample's timestamp again
          ev.t_sensor_ns = ev.imu.t_ns;
        } else if (cfg_.imu == "nan") {
          ev.imu.gyro_rad_s.x() = std::numeric_limits<double>::quiet_NaN();
        } else if (cfg_.imu == "inf") {
          ev.imu.accel_mps2.z() = std::numeric_limits<double>::infinity();
        }
      }
      last_imu_t_ns_ = ev.imu.t_ns;
      return true;
    }
    if (ev.kind == Kind::Frame && in) {
      if (cfg_.stage != "none") {
        ev.inject_stage_fault = true;
        ++injected_;
      }
      if (cfg_.frame == "size_mismatch" && ev.right && !ev.right->empty()) {
        // The right image loses its last 16 rows (a truncated buffer, a wrong ROI).
        const cv::Mat& r = *ev.right;
        ev.right = std::make_shared<const cv::Mat>(r(cv::Rect(0, 0, r.cols, std::max(1, r.rows - 16))).clone());
        ++injected_;
      } else if (cfg_.frame == "time_mismatch") {
        ev.t_right_sensor_ns = ev.t_sensor_ns - static_cast<int64_t>(std::llround(cfg_.time_mismatch_ms * 1e6));
        ++injected_;
      }
    }
    return true;
  }
}

}  // namespace lz::pipeline

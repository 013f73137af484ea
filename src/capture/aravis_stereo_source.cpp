#include "lz/capture/aravis_stereo_source.hpp"

#include <fmt/format.h>

#include <chrono>

#include "lz/core/error.hpp"
#include "lz/core/time.hpp"

namespace lz::capture {
namespace {

FramePairer::Mode pairingMode(const CameraSettings& s, const std::string& file) {
  try {
    return FramePairer::parseMode(s.pairing);
  } catch (const std::exception&) {
    throw InputError(file, "source.camera.pairing", "expected frame_id, timestamp or host_timestamp, got '" + s.pairing + "'");
  }
}

}  // namespace

AravisStereoSource::AravisStereoSource(const CameraSettings& s, StereoCalibration calib, const std::string& file,
                                       bool on_demand, size_t max_frames)
    : s_(s), calib_(std::move(calib)), file_(file), on_demand_(on_demand && s.trigger == "software"),
      max_frames_(max_frames),
      // A camera whose stream stalls (Aravis holds a frame with missing packets for its retention
      // time) delivers late; keep as many images per side as buffers so its pairs still form.
      pairer_(pairingMode(s, file), msToNs(s.pair_tolerance_ms), static_cast<size_t>(std::max(4, s.buffers))) {
  const std::string ids[2] = {s.left_id, s.right_id};
  const char* roles[2] = {"left", "right"};
  for (int i = 0; i < 2; ++i) {
    if (ids[i].empty()) {
      throw InputError(file, fmt::format("source.camera.{}_id", roles[i]), "expected the camera's Aravis id");
    }
    cams_[i] = std::make_unique<AravisCamera>(roles[i], ids[i], s, file);
    cams_[i]->setNotify([this] { wake_.notify_one(); });
  }
  if (s.left_id == s.right_id) throw InputError(file, "source.camera.right_id", "expected a camera other than the left one");
  for (int i = 0; i < 2; ++i) {
    try {
      cams_[i]->open();
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError(file, fmt::format("source.camera.{}_id", roles[i]), fmt::format("cannot open the camera: {}", e.what()));
    }
  }
  for (int i = 0; i < 2; ++i) {
    const cv::Size got(cams_[i]->width(), cams_[i]->height());
    if (got != calib_.image_size) {
      throw InputError(file, "calibration.path",
                       fmt::format("{} camera '{}' delivers {}x{}, the calibration is for {}x{} (set source.camera.width/height)",
                                   roles[i], cams_[i]->id(), got.width, got.height, calib_.image_size.width,
                                   calib_.image_size.height));
    }
  }
  // Start-up grace: the first frame after AcquisitionStart is often incomplete and holds the
  // stream back; no fault is declared during the first kStartGraceMs (the sink's "stale" heartbeat
  // still covers a source that never delivers).
  last_pair_ns_ = steadyNowNs();
  grace_until_ns_ = last_pair_ns_ + msToNs(AravisCamera::kStartGraceMs);
  if (!on_demand_) supervisor_ = std::thread([this] { superviseLoop(); });
  if (s.trigger == "software" && !on_demand_) trigger_thread_ = std::thread([this] { triggerLoop(); });
}

AravisStereoSource::~AravisStereoSource() {
  requestStop();
  if (trigger_thread_.joinable()) trigger_thread_.join();
  if (supervisor_.joinable()) supervisor_.join();
  cams_[0].reset();
  cams_[1].reset();
}

void AravisStereoSource::requestStop() {
  stop_.store(true);
  wake_.notify_all();
}

void AravisStereoSource::setLog(SourceLog log) {
  std::lock_guard<std::mutex> lock(log_mu_);
  log_ = std::move(log);
}

void AravisStereoSource::log(const std::string& m) {
  std::lock_guard<std::mutex> lock(log_mu_);
  if (log_) log_(m);
}

bool AravisStereoSource::triggerBoth() {
  bool ok = true;
  for (auto& c : cams_) {
    if (c->connected()) ok = c->trigger() && ok;
  }
  triggers_.fetch_add(1);
  if (!ok) trigger_errors_.fetch_add(1);
  return ok;
}

void AravisStereoSource::triggerLoop() {
  const double hz = s_.frame_rate > 0 ? s_.frame_rate : 30.0;
  const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / hz));
  auto due = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(wake_mu_);
  while (!stop_.load()) {
    lock.unlock();
    triggerBoth();
    lock.lock();
    due += period;
    const auto now = std::chrono::steady_clock::now();
    if (due < now) due = now;  // never fire a burst to catch up
    wake_.wait_until(lock, due, [&] { return stop_.load(); });
  }
}

void AravisStereoSource::superviseLoop() {
  const int64_t timeout = msToNs(std::max(s_.timeout_ms, s_.reconnect_after_ms));
  const int64_t retry = msToNs(s_.reconnect_ms);
  int64_t next_try[2] = {0, 0};
  std::string last_error[2];
  while (!stop_.load()) {
    for (int i = 0; i < 2 && !stop_.load(); ++i) {
      AravisCamera& c = *cams_[i];
      const int64_t now = steadyNowNs();
      if (c.connected()) {
        const int64_t allowed = c.deliveredSinceOpen() ? timeout : std::max(timeout, msToNs(AravisCamera::kStartGraceMs));
        if (now - c.lastFrameNs() > allowed) {
          log(fmt::format("{} camera '{}' lost: no frame for {:.0f} ms; reconnecting", c.role(), c.id(),
                          nsToMs(now - c.lastFrameNs())));
          c.lose();
          resync_.store(true);
          next_try[i] = now;
        }
      } else if (now >= next_try[i]) {
        try {
          c.open();
          resync_.store(true);
          log(fmt::format("{} camera '{}' reconnected", c.role(), c.id()));
          last_error[i].clear();
        } catch (const std::exception& e) {
          // Say why once per kind of failure, not at every attempt.
          if (last_error[i] != e.what()) {
            last_error[i] = e.what();
            log(fmt::format("{} camera '{}' not back yet: {}", c.role(), c.id(), last_error[i]));
          }
          next_try[i] = steadyNowNs() + retry;
        }
      }
    }
    std::unique_lock<std::mutex> lock(wake_mu_);
    wake_.wait_for(lock, std::chrono::milliseconds(10), [&] { return stop_.load(); });
  }
}

bool AravisStereoSource::next(SourceEvent& ev) {
  const int64_t timeout = msToNs(s_.timeout_ms);
  for (;;) {
    if (stop_.load()) return false;
    if (max_frames_ > 0 && delivered_ >= max_frames_) return false;
    if (resync_.exchange(false)) pairer_.reset();
    if (on_demand_ && !awaiting_) {
      // A new request. What came before its trigger answers an earlier one (the twin of a trigger
      // fired again when the first one's frame was only late): never this request's frame.
      for (int i = 0; i < 2; ++i) {
        CameraImage img;
        if (cams_[i]->take(img)) stale_.fetch_add(1);
      }
      triggerBoth();
      awaiting_ = true;
      trig_ns_ = steadyNowNs();
    }
    for (int i = 0; i < 2; ++i) {
      CameraImage img;
      if (cams_[i]->take(img)) pairer_.add(i, std::move(img));
    }
    paired_.store(pairer_.paired());
    unpaired_.store(pairer_.unpaired());
    if (auto p = pairer_.pop()) {
      ev = SourceEvent{};
      ev.kind = SourceEvent::Kind::Frame;
      ev.left = std::move(p->left.image);
      ev.right = std::move(p->right.image);
      ev.t_sensor_ns = p->left.t_device_ns;
      ev.t_capture_ns = std::max(p->left.t_host_ns, p->right.t_host_ns);
      ev.frame_id = p->left.frame_id;
      last_pair_ns_ = steadyNowNs();
      awaiting_ = false;
      if (fault_) log(fmt::format("cameras deliver again (frame id {})", ev.frame_id));
      fault_ = false;
      ++delivered_;
      return true;
    }
    const int64_t now = steadyNowNs();
    if (on_demand_) {
      // Fire again if the pair did not come (a lost trigger or packet).
      if (now - trig_ns_ > timeout) {
        triggerBoth();
        awaiting_ = true;
        trig_ns_ = now;
      }
    } else if (!fault_ && now > grace_until_ns_ && now - last_pair_ns_ > timeout) {
      fault_ = true;
      faults_.fetch_add(1);
      ev = SourceEvent{};
      ev.kind = SourceEvent::Kind::Fault;
      ev.t_sensor_ns = now;
      ev.error = fmt::format("no stereo pair for {:.0f} ms (left '{}' {}, last frame {:.0f} ms ago; right '{}' {}, {:.0f} ms ago)",
                             nsToMs(now - last_pair_ns_), cams_[0]->id(), cams_[0]->connected() ? "connected" : "lost",
                             nsToMs(now - cams_[0]->lastFrameNs()), cams_[1]->id(),
                             cams_[1]->connected() ? "connected" : "lost", nsToMs(now - cams_[1]->lastFrameNs()));
      return true;
    }
    std::unique_lock<std::mutex> lock(wake_mu_);
    wake_.wait_for(lock, std::chrono::milliseconds(2));
  }
}

StereoCaptureStats AravisStereoSource::stats() const {
  StereoCaptureStats st;
  st.left = cams_[0]->counters();
  st.right = cams_[1]->counters();
  st.paired = paired_.load();
  st.unpaired = unpaired_.load();
  st.faults = faults_.load();
  st.triggers = triggers_.load();
  st.trigger_errors = trigger_errors_.load();
  st.stale = stale_.load();
  return st;
}

std::string AravisStereoSource::statsLine() const {
  const StereoCaptureStats st = stats();
  auto cam = [](const char* n, const CameraCounters& c) {
    return fmt::format(
        "{}: completed {} failed {} (+{} first-frame) underruns {} resent {} missing_pkts {} mailbox_drops {} bad {} connects {} losses {}",
        n, c.completed, c.failed, c.warmup_failed, c.underruns, c.resent_packets, c.missing_packets, c.mailbox_drops,
        c.bad_images, c.connects, c.losses);
  };
  return fmt::format("capture: paired {} unpaired {} stale {} faults {} | {} | {}", st.paired, st.unpaired, st.stale,
                     st.faults, cam("left", st.left), cam("right", st.right));
}

std::string AravisStereoSource::describe() const {
  std::string d = fmt::format("aravis left '{}' right '{}' {}x{} {} trigger {}{} pairing {} (tol {} ms) timeout {} ms", s_.left_id,
                              s_.right_id, cams_[0]->width(), cams_[0]->height(), s_.pixel_format, s_.trigger,
                              on_demand_ ? " (on demand)" : "", s_.pairing, s_.pair_tolerance_ms, s_.timeout_ms);
  if (const int64_t b = cams_[0]->socketBufferBytes(); b > 0) {
    d += fmt::format(" receive buffer {} frames ({:.1f} MiB)", s_.socket_buffer_frames, static_cast<double>(b) / (1 << 20));
  }
  for (const auto& c : cams_) {
    if (std::string w = c->socketBufferWarning(); !w.empty()) d += "\nWARNING: " + w;
  }
  return d;
}

}  // namespace lz::capture

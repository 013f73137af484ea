#include "lz/capture/aravis_camera.hpp"

#include <arv.h>
#include <fmt/format.h>

#include <algorithm>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "lz/core/error.hpp"
#include "lz/core/time.hpp"
#include "lz/core/file_io.hpp"

namespace lz::capture {
namespace {

// Aravis's device list is process-global: discovery and opens go one at a time.
std::mutex& aravisMutex() {
  static std::mutex mu;
  return mu;
}

std::string takeError(GError*& err) {
  std::string m = err && err->message ? err->message : "unknown error";
  g_clear_error(&err);
  return m;
}

std::string joinList(const char** items, guint n) {
  std::string s;
  for (guint i = 0; i < n; ++i) s += (i ? ", " : "") + std::string(items[i] ? items[i] : "?");
  return s.empty() ? "none" : s;
}

}  // namespace

struct AravisCamera::Conn {
  AravisCamera* owner = nullptr;
  ArvCamera* camera = nullptr;
  ArvStream* stream = nullptr;
  gulong handler = 0;
  bool alive = true;  // false: the device is gone, do not talk to it on teardown
  int nice = 0;
  std::atomic<bool> first{true};  // no buffer yet on this connection
  std::atomic<ArvBuffer*> mailbox{nullptr};
  std::vector<std::atomic<int64_t>> arrive;  // per pool buffer: steady ns when it completed

  ~Conn() {
    if (stream) {
      arv_stream_set_emit_signals(stream, FALSE);
      if (handler) g_signal_handler_disconnect(stream, handler);
    }
    if (alive && camera) {
      GError* err = nullptr;
      arv_camera_stop_acquisition(camera, &err);
      g_clear_error(&err);
    }
    if (stream) g_object_unref(stream);  // stops and joins the stream thread, frees its buffers
    if (ArvBuffer* b = mailbox.exchange(nullptr)) g_object_unref(b);
    if (camera) g_object_unref(camera);
  }
};

namespace {

// Runs on Aravis's stream thread: O(1), no locks, no allocation.
void onNewBuffer(ArvStream* stream, void* data) {
  auto* c = static_cast<AravisCamera::Conn*>(data);
  ArvBuffer* b = arv_stream_try_pop_buffer(stream);
  if (!b) return;
  AravisCamera& cam = *c->owner;
  const bool first = c->first.exchange(false, std::memory_order_relaxed);
  if (arv_buffer_get_status(b) != ARV_BUFFER_STATUS_SUCCESS) {
    cam.bad_status_.fetch_add(1, std::memory_order_relaxed);
    if (first) cam.warmup_failed_.fetch_add(1, std::memory_order_relaxed);
    arv_stream_push_buffer(stream, b);
    return;
  }
  const auto idx = static_cast<size_t>(GPOINTER_TO_SIZE(arv_buffer_get_user_data(b)));
  const int64_t now = steadyNowNs();
  if (idx < c->arrive.size()) c->arrive[idx].store(now, std::memory_order_relaxed);
  cam.good_.fetch_add(1, std::memory_order_relaxed);
  cam.markFrame(now);
  if (ArvBuffer* old = c->mailbox.exchange(b, std::memory_order_acq_rel)) {
    cam.drops_.fetch_add(1, std::memory_order_relaxed);
    arv_stream_push_buffer(stream, old);
  }
  cam.notify();
}

// Stream thread start: raise its priority so graph work on every core cannot starve the receiver
// (needs root or CAP_SYS_NICE; harmless when refused).
void onStreamEvent(void* data, ArvStreamCallbackType type, ArvBuffer*) {
  auto* c = static_cast<AravisCamera::Conn*>(data);
  if (type == ARV_STREAM_CALLBACK_TYPE_INIT && c->nice != 0) arv_make_thread_high_priority(c->nice);
}

// net.core.rmem_max: the most a process without CAP_NET_ADMIN's SO_RCVBUFFORCE may ask for (0 =
// unreadable).
int64_t readRmemMax() {
  lz::InFile in("/proc/sys/net/core/rmem_max");
  int64_t v = 0;
  if (!(in >> v)) return 0;
  return v;
}

}  // namespace

std::vector<DiscoveredCamera> discoverCameras() {
  std::lock_guard<std::mutex> lock(aravisMutex());
  arv_update_device_list();
  std::vector<DiscoveredCamera> out;
  auto str = [](const char* s) { return std::string(s ? s : ""); };
  for (unsigned i = 0; i < arv_get_n_devices(); ++i) {
    out.push_back(DiscoveredCamera{str(arv_get_device_id(i)), str(arv_get_device_vendor(i)),
                                   str(arv_get_device_model(i)), str(arv_get_device_serial_nbr(i)),
                                   str(arv_get_device_protocol(i)), str(arv_get_device_address(i)),
                                   str(arv_get_device_physical_id(i))});
  }
  return out;
}

AravisCamera::AravisCamera(std::string role, std::string id, const CameraSettings& s, std::string file)
    : role_(std::move(role)), id_(std::move(id)), file_(std::move(file)), s_(s) {}

AravisCamera::~AravisCamera() {
  std::unique_ptr<Conn> c;
  {
    std::lock_guard<std::mutex> lock(mu_);
    c = std::move(conn_);
    connected_.store(false);
  }
  c.reset();  // a live camera stops quickly; a dead one was already retired
  for (auto& t : reapers_) {
    if (t.joinable()) t.join();
  }
}

void AravisCamera::setNotify(std::function<void()> fn) { notify_fn_ = std::move(fn); }

void AravisCamera::notify() {
  if (notify_fn_) notify_fn_();
}

void AravisCamera::markFrame(int64_t now) {
  last_frame_ns_.store(now, std::memory_order_relaxed);
  frame_since_open_.store(true, std::memory_order_relaxed);
}

void AravisCamera::open() {
  GError* err = nullptr;
  ArvCamera* cam = nullptr;
  {
    std::lock_guard<std::mutex> lock(aravisMutex());
    cam = arv_camera_new(id_.c_str(), &err);
  }
  if (!cam) {
    const std::string m = takeError(err);
    std::lock_guard<std::mutex> lock(mu_);
    last_error_ = fmt::format("{} camera '{}': {}", role_, id_, m);
    throw std::runtime_error(last_error_);
  }
  auto c = std::make_unique<Conn>();
  c->owner = this;
  c->camera = cam;
  frame_since_open_.store(false);
  try {
    configure(*c);
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mu_);
    last_error_ = e.what();
    throw;
  }
  std::lock_guard<std::mutex> lock(mu_);
  conn_ = std::move(c);
  last_frame_ns_.store(steadyNowNs());
  connected_.store(true);
  ++base_.connects;
}

void AravisCamera::configure(Conn& c) {
  ArvCamera* cam = c.camera;
  GError* err = nullptr;
  const std::string who = fmt::format("{} camera '{}'", role_, id_);
  auto lacks = [&](const std::string& key, const std::string& what) {
    return InputError(file_, "source.camera." + key, fmt::format("{} lacks {}", who, what));
  };
  auto check = [&](const std::string& key, const std::string& what) {
    if (err) throw InputError(file_, "source.camera." + key, fmt::format("{}: {}: {}", who, what, takeError(err)));
  };
  auto has = [&](const char* feature) {
    const bool ok = arv_camera_is_feature_available(cam, feature, &err);
    g_clear_error(&err);
    return ok;
  };

  if (arv_camera_is_gv_device(cam)) {
    if (!s_.packet_socket) arv_camera_gv_set_stream_options(cam, ARV_GV_STREAM_OPTION_PACKET_SOCKET_DISABLED);
    if (s_.packet_size > 0) {
      arv_camera_gv_set_packet_size(cam, s_.packet_size, &err);
      check("packet_size", fmt::format("packet size {}", s_.packet_size));
    }
  }
  // Acquisition mode and triggers first: some cameras lock the region while a trigger is armed.
  if (has("AcquisitionMode")) {
    arv_camera_set_acquisition_mode(cam, ARV_ACQUISITION_MODE_CONTINUOUS, &err);
    check("trigger", "AcquisitionMode Continuous");
  }
  if (s_.trigger == "free_running") {
    if (has("TriggerMode")) {
      arv_camera_clear_triggers(cam, &err);
      g_clear_error(&err);
    }
  } else if (s_.trigger == "software") {
    const bool ok = arv_camera_is_software_trigger_supported(cam, &err);
    g_clear_error(&err);
    if (!ok) throw lacks("trigger", "feature TriggerSoftware (software trigger)");
    arv_camera_set_trigger(cam, "Software", &err);
    check("trigger", "TriggerSource Software");
  } else if (s_.trigger == "hardware") {
    guint n = 0;
    const char** srcs = arv_camera_dup_available_trigger_sources(cam, &n, &err);
    g_clear_error(&err);
    bool found = false;
    for (guint i = 0; srcs && i < n; ++i) found = found || s_.trigger_source == (srcs[i] ? srcs[i] : "");
    const std::string list = srcs ? joinList(srcs, n) : "none";
    g_free(srcs);
    if (!found) throw lacks("trigger_source", fmt::format("trigger source {} (TriggerSource has: {})", s_.trigger_source, list));
    arv_camera_set_trigger(cam, s_.trigger_source.c_str(), &err);
    check("trigger_source", "TriggerSource " + s_.trigger_source);
  }

  if (s_.width > 0 || s_.height > 0 || s_.offset_x > 0 || s_.offset_y > 0) {
    gint x = 0, y = 0, w = 0, h = 0;
    arv_camera_get_region(cam, &x, &y, &w, &h, &err);
    check("width", "reading the region");
    if (s_.width > 0) {
      gint lo = 0, hi = 0;
      arv_camera_get_width_bounds(cam, &lo, &hi, &err);
      check("width", "Width bounds");
      if (s_.width < lo || s_.width > hi) {
        throw InputError(file_, "source.camera.width", fmt::format("{}: Width {} outside [{}, {}]", who, s_.width, lo, hi));
      }
      w = s_.width;
    }
    if (s_.height > 0) {
      gint lo = 0, hi = 0;
      arv_camera_get_height_bounds(cam, &lo, &hi, &err);
      check("height", "Height bounds");
      if (s_.height < lo || s_.height > hi) {
        throw InputError(file_, "source.camera.height", fmt::format("{}: Height {} outside [{}, {}]", who, s_.height, lo, hi));
      }
      h = s_.height;
    }
    if (s_.offset_x > 0 || s_.offset_y > 0) {
      const bool ok = arv_camera_is_region_offset_available(cam, &err);
      g_clear_error(&err);
      if (!ok) throw lacks(s_.offset_x > 0 ? "offset_x" : "offset_y", "features OffsetX/OffsetY (region offset)");
      x = s_.offset_x;
      y = s_.offset_y;
    }
    arv_camera_set_region(cam, x, y, w, h, &err);
    check("width", fmt::format("region {}x{}+{}+{}", w, h, x, y));
  }

  {
    guint n = 0;
    const char** fmts = arv_camera_dup_available_pixel_formats_as_strings(cam, &n, &err);
    g_clear_error(&err);
    bool found = false;
    for (guint i = 0; fmts && i < n; ++i) found = found || s_.pixel_format == (fmts[i] ? fmts[i] : "");
    const std::string list = fmts ? joinList(fmts, n) : "none";
    g_free(fmts);
    if (!found) throw lacks("pixel_format", fmt::format("pixel format {} (PixelFormat has: {})", s_.pixel_format, list));
    arv_camera_set_pixel_format_from_string(cam, s_.pixel_format.c_str(), &err);
    check("pixel_format", "PixelFormat " + s_.pixel_format);
  }

  if (s_.frame_rate > 0 && s_.trigger == "free_running") {
    const bool ok = arv_camera_is_frame_rate_available(cam, &err);
    g_clear_error(&err);
    if (!ok) throw lacks("frame_rate", "feature AcquisitionFrameRate (frame rate)");
    double lo = 0, hi = 0;
    arv_camera_get_frame_rate_bounds(cam, &lo, &hi, &err);
    check("frame_rate", "AcquisitionFrameRate bounds");
    if (s_.frame_rate < lo || s_.frame_rate > hi) {
      throw InputError(file_, "source.camera.frame_rate",
                       fmt::format("{}: AcquisitionFrameRate {} outside [{}, {}]", who, s_.frame_rate, lo, hi));
    }
    arv_camera_set_frame_rate(cam, s_.frame_rate, &err);
    check("frame_rate", "AcquisitionFrameRate");
  }
  if (s_.exposure_us > 0) {
    const bool ok = arv_camera_is_exposure_time_available(cam, &err);
    g_clear_error(&err);
    if (!ok) throw lacks("exposure_us", "feature ExposureTime / ExposureTimeAbs (exposure)");
    if (arv_camera_is_exposure_auto_available(cam, &err)) arv_camera_set_exposure_time_auto(cam, ARV_AUTO_OFF, &err);
    g_clear_error(&err);
    arv_camera_set_exposure_time(cam, s_.exposure_us, &err);
    check("exposure_us", "ExposureTime");
  }
  if (s_.gain >= 0) {
    const bool ok = arv_camera_is_gain_available(cam, &err);
    g_clear_error(&err);
    if (!ok) throw lacks("gain", "feature Gain / GainRaw (gain)");
    if (arv_camera_is_gain_auto_available(cam, &err)) arv_camera_set_gain_auto(cam, ARV_AUTO_OFF, &err);
    g_clear_error(&err);
    arv_camera_set_gain(cam, s_.gain, &err);
    check("gain", "Gain");
  }

  gint x = 0, y = 0, w = 0, h = 0;
  arv_camera_get_region(cam, &x, &y, &w, &h, &err);
  check("width", "reading the region back");
  width_ = w;
  height_ = h;

  const guint payload = arv_camera_get_payload(cam, &err);
  check("width", "payload size");
  c.nice = s_.stream_nice;
  c.stream = arv_camera_create_stream(cam, onStreamEvent, &c, &err);
  if (!c.stream) throw std::runtime_error(fmt::format("{}: cannot create a stream: {}", who, takeError(err)));
  if (ARV_IS_GV_STREAM(c.stream)) {
    // The default receive buffer loses frames at 640x480. Aravis's automatic mode sizes the socket
    // buffer to the payload only once the first frame is under way, which loses that frame; a fixed
    // size from the start does not. Measured on loopback at 640x480 and 30 fps, with the receiving
    // process stopped for a while: two payloads lost a frame after a 70 ms stall, eight lost nothing
    // after 150 ms. The kernel caps the size at net.core.rmem_max (socketBufferWarning()).
    const guint64 want = std::min<guint64>(static_cast<guint64>(std::max(1, s_.socket_buffer_frames)) * payload, 1ULL << 30);
    g_object_set(c.stream, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_FIXED, "socket-buffer-size",
                 static_cast<gint>(want), nullptr);
    socket_buffer_bytes_.store(static_cast<int64_t>(want));
    socket_buffer_cap_bytes_.store(readRmemMax());
  }
  const int n = std::max(2, s_.buffers);
  c.arrive = std::vector<std::atomic<int64_t>>(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    arv_stream_push_buffer(c.stream, arv_buffer_new_full(payload, nullptr, GSIZE_TO_POINTER(static_cast<gsize>(i)), nullptr));
  }
  c.handler = g_signal_connect(c.stream, "new-buffer", G_CALLBACK(onNewBuffer), &c);
  arv_stream_set_emit_signals(c.stream, TRUE);
  arv_camera_start_acquisition(cam, &err);
  if (err) throw std::runtime_error(fmt::format("{}: AcquisitionStart: {}", who, takeError(err)));
}

void AravisCamera::foldStats(Conn& c) {
  if (!c.stream) return;
  guint64 completed = 0, failures = 0, underruns = 0;
  arv_stream_get_statistics(c.stream, &completed, &failures, &underruns);
  base_.completed += completed;
  base_.failed += failures;
  base_.underruns += underruns;
  if (ARV_IS_GV_STREAM(c.stream)) {
    base_.resent_packets += arv_stream_get_info_uint64_by_name(c.stream, "n_resent_packets");
    base_.missing_packets += arv_stream_get_info_uint64_by_name(c.stream, "n_missing_packets");
  }
}

void AravisCamera::lose() {
  std::unique_ptr<Conn> c;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!conn_) return;
    foldStats(*conn_);
    c = std::move(conn_);
    c->alive = false;
    connected_.store(false);
    ++base_.losses;
  }
  retire(std::move(c));
}

void AravisCamera::retire(std::unique_ptr<Conn> c) {
  // GVCP requests to a dead device time out after seconds: tear down off the capture path.
  reapers_.emplace_back([c = std::move(c)]() mutable { c.reset(); });
}

bool AravisCamera::take(CameraImage& out) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!conn_) return false;
  ArvBuffer* b = conn_->mailbox.exchange(nullptr, std::memory_order_acq_rel);
  if (!b) return false;
  bool ok = false;
  size_t size = 0;
  const void* data = arv_buffer_get_image_data(b, &size);
  const int w = arv_buffer_get_image_width(b), h = arv_buffer_get_image_height(b);
  const ArvPixelFormat pf = arv_buffer_get_image_pixel_format(b);
  const size_t bits = ARV_PIXEL_FORMAT_BIT_PER_PIXEL(pf);
  if (data && w > 0 && h > 0 && size >= static_cast<size_t>(w) * static_cast<size_t>(h) * bits / 8) {
    cv::Mat grey;
    void* p = const_cast<void*>(data);
    switch (pf) {
      case ARV_PIXEL_FORMAT_MONO_8: grey = cv::Mat(h, w, CV_8UC1, p).clone(); break;
      case ARV_PIXEL_FORMAT_MONO_16: {
        const int b16 = std::clamp(s_.mono16_bits, 1, 16);
        cv::Mat(h, w, CV_16UC1, p).convertTo(grey, CV_8U, 255.0 / static_cast<double>((1 << b16) - 1));
        break;
      }
      // Unpacked 10/12-bit: 16-bit containers, scaled from their own range.
      case ARV_PIXEL_FORMAT_MONO_10: cv::Mat(h, w, CV_16UC1, p).convertTo(grey, CV_8U, 255.0 / 1023.0); break;
      case ARV_PIXEL_FORMAT_MONO_12: cv::Mat(h, w, CV_16UC1, p).convertTo(grey, CV_8U, 255.0 / 4095.0); break;
      // GenICam names the first two pixels of the first row; OpenCV the second row's: shifted by one.
      case ARV_PIXEL_FORMAT_BAYER_RG_8: cv::cvtColor(cv::Mat(h, w, CV_8UC1, p), grey, cv::COLOR_BayerBG2GRAY); break;
      case ARV_PIXEL_FORMAT_BAYER_GR_8: cv::cvtColor(cv::Mat(h, w, CV_8UC1, p), grey, cv::COLOR_BayerGB2GRAY); break;
      case ARV_PIXEL_FORMAT_BAYER_GB_8: cv::cvtColor(cv::Mat(h, w, CV_8UC1, p), grey, cv::COLOR_BayerGR2GRAY); break;
      case ARV_PIXEL_FORMAT_BAYER_BG_8: cv::cvtColor(cv::Mat(h, w, CV_8UC1, p), grey, cv::COLOR_BayerRG2GRAY); break;
      default: break;
    }
    if (!grey.empty()) {
      const auto idx = static_cast<size_t>(GPOINTER_TO_SIZE(arv_buffer_get_user_data(b)));
      out.image = std::make_shared<const cv::Mat>(std::move(grey));
      out.frame_id = arv_buffer_get_frame_id(b);
      out.t_device_ns = static_cast<int64_t>(arv_buffer_get_timestamp(b));
      out.t_host_ns = idx < conn_->arrive.size() ? conn_->arrive[idx].load(std::memory_order_relaxed) : steadyNowNs();
      ok = true;
    }
  }
  arv_stream_push_buffer(conn_->stream, b);
  (ok ? converted_ : bad_images_).fetch_add(1, std::memory_order_relaxed);
  return ok;
}

bool AravisCamera::trigger() {
  ArvCamera* cam = nullptr;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!conn_) return false;
    cam = ARV_CAMERA(g_object_ref(conn_->camera));
  }
  GError* err = nullptr;
  arv_camera_software_trigger(cam, &err);
  const bool ok = err == nullptr;
  g_clear_error(&err);
  g_object_unref(cam);
  return ok;
}

CameraCounters AravisCamera::counters() const {
  std::lock_guard<std::mutex> lock(mu_);
  CameraCounters c = base_;
  if (conn_ && conn_->stream) {
    guint64 completed = 0, failures = 0, underruns = 0;
    arv_stream_get_statistics(conn_->stream, &completed, &failures, &underruns);
    c.completed += completed;
    c.failed += failures;
    c.underruns += underruns;
    if (ARV_IS_GV_STREAM(conn_->stream)) {
      c.resent_packets += arv_stream_get_info_uint64_by_name(conn_->stream, "n_resent_packets");
      c.missing_packets += arv_stream_get_info_uint64_by_name(conn_->stream, "n_missing_packets");
    }
  }
  c.warmup_failed = warmup_failed_.load();
  c.failed -= std::min(c.failed, c.warmup_failed);
  c.mailbox_drops = drops_.load();
  c.converted = converted_.load();
  c.bad_images = bad_images_.load();
  return c;
}

std::string AravisCamera::lastError() const {
  std::lock_guard<std::mutex> lock(mu_);
  return last_error_;
}

std::string AravisCamera::socketBufferWarning() const {
  const int64_t want = socket_buffer_bytes_.load(), cap = socket_buffer_cap_bytes_.load();
  if (want <= 0 || cap <= 0 || cap >= want) return "";
  const double frames = static_cast<double>(cap) * std::max(1, s_.socket_buffer_frames) / static_cast<double>(want);
  return fmt::format(
      "{} camera '{}': receive buffer capped at {} bytes by net.core.rmem_max ({:.1f} of the {} frames of "
      "source.camera.socket_buffer_frames): a short stall of the receive thread loses packets; raise it with "
      "sysctl -w net.core.rmem_max={}",
      role_, id_, cap, frames, s_.socket_buffer_frames, want);
}

}  // namespace lz::capture

#pragma once
// One GigE Vision or USB3 Vision camera through Aravis 0.8.
//  - open() connects by id (Aravis device id "Vendor-Model-Serial", serial, or IP address),
//    applies the settings, each only where the camera has the feature (a missing one is an
//    InputError naming the camera id, the feature and the graph key), and starts acquisition.
//  - The stream runs a fixed pool of buffers. Aravis's stream thread only pops a buffer, stamps it
//    and swaps it into a one-slot mailbox (latest wins; the buffer it replaces goes straight back to
//    the stream and is counted as dropped). It never waits on a lock or on the consumer.
//  - take() converts the newest buffer to 8-bit grey (Mono8 copy, Bayer*8 to grey, Mono16 scaled)
//    on the consumer's thread and hands the buffer back to the stream.
//  - lose() detaches a dead connection at once; its teardown (GVCP timeouts to a dead device can
//    take seconds) runs on a thread of its own, so reconnecting starts immediately.
// Library code: throws, never exits.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "lz/capture/frame_pairer.hpp"

namespace lz::capture {

/// Camera settings from the graph file (source.camera.*). 0 / negative = leave the camera's value.
struct CameraSettings {
  std::string left_id, right_id;
  int width = 0, height = 0, offset_x = 0, offset_y = 0;
  std::string pixel_format = "Mono8";  ///< Mono8 | Mono10 | Mono12 | Mono16 | BayerRG8 | BayerGR8 | BayerGB8 | BayerBG8
  int mono16_bits = 16;                ///< significant bits of Mono16 (12-bit sensors: 12)
  double frame_rate = 0;               ///< Hz; free_running: camera rate, software: trigger rate
  std::string trigger = "free_running";  ///< free_running | software | hardware
  std::string trigger_source = "Line0";  ///< hardware trigger input line
  double exposure_us = 0;
  double gain = -1;
  int packet_size = 0;                 ///< GigE packet size in bytes (0 = camera default)
  bool packet_socket = false;          ///< allow Aravis's packet socket (root only; receives nothing on lo)
  int buffers = 8;                     ///< fixed stream buffer pool per camera
  int socket_buffer_frames = 8;        ///< GigE receive socket buffer, in frames: how long the receive thread may stall losslessly
  std::string pairing = "timestamp";   ///< frame_id | timestamp | host_timestamp
  double pair_tolerance_ms = 5;
  double timeout_ms = 500;             ///< no stereo pair for this long = camera fault (ABORT camera)
  double reconnect_after_ms = 500;     ///< a camera silent this long is closed and reopened (>= timeout_ms)
  double reconnect_ms = 200;           ///< pause between reconnect attempts
  int stream_nice = -10;               ///< nice level of Aravis's stream threads (root; 0 = leave)
};

/// Buffer counters of one camera, summed over its connections.
struct CameraCounters {
  uint64_t completed = 0;    ///< buffers Aravis completed
  uint64_t failed = 0;       ///< buffers Aravis gave up on (missing packets, timeouts, size errors), after the first
  uint64_t warmup_failed = 0;  ///< the first buffer of a connection, failed: Aravis 0.8 sizes the socket buffer on it
  uint64_t underruns = 0;    ///< no free buffer when a frame started
  uint64_t resent_packets = 0;
  uint64_t missing_packets = 0;
  uint64_t mailbox_drops = 0;  ///< good buffers replaced by a newer one before the consumer took them
  uint64_t converted = 0;      ///< images handed to the pairer
  uint64_t bad_images = 0;     ///< wrong size or pixel format, skipped
  uint64_t connects = 0;       ///< successful opens (1 + reconnects)
  uint64_t losses = 0;
};

/// A camera Aravis discovers.
struct DiscoveredCamera {
  std::string id, vendor, model, serial, protocol, address, physical_id;
};
/// Every camera on every interface Aravis knows (GigE Vision, USB3 Vision).
std::vector<DiscoveredCamera> discoverCameras();

class AravisCamera {
 public:
  /// role: "left" | "right" (for messages); file: the graph file (for errors).
  AravisCamera(std::string role, std::string id, const CameraSettings& s, std::string file);
  ~AravisCamera();
  AravisCamera(const AravisCamera&) = delete;
  AravisCamera& operator=(const AravisCamera&) = delete;

  /// Connects, configures and starts acquisition. Throws lz::InputError for a feature, pixel
  /// format or region the camera lacks, std::runtime_error when it cannot be reached.
  void open();
  /// Detaches the current connection (the camera went quiet); teardown continues in the background.
  void lose();
  bool connected() const { return connected_.load(); }
  /// Newest image, if one arrived since the last call.
  bool take(CameraImage& out);
  /// Fires a software trigger (no-op when not connected). Returns false on an error.
  bool trigger();
  /// steady_clock ns of the last good buffer (or of open()).
  int64_t lastFrameNs() const { return last_frame_ns_.load(); }
  /// True once the current connection delivered a good buffer. Until then the camera gets a
  /// start-up grace (kStartGraceMs): the first frame after AcquisitionStart often arrives incomplete.
  bool deliveredSinceOpen() const { return frame_since_open_.load(); }
  static constexpr double kStartGraceMs = 1000;
  CameraCounters counters() const;
  const std::string& id() const { return id_; }
  const std::string& role() const { return role_; }
  int width() const { return width_.load(); }
  int height() const { return height_.load(); }
  /// GigE receive socket buffer asked for (socket_buffer_frames payloads; 0 before open() and on
  /// USB3), and the kernel's cap on it (net.core.rmem_max; 0 when unreadable). Below the request,
  /// the receive thread loses packets after a shorter stall than the config says.
  int64_t socketBufferBytes() const { return socket_buffer_bytes_.load(); }
  int64_t socketBufferCapBytes() const { return socket_buffer_cap_bytes_.load(); }
  /// "" or a one-line warning naming the cap and the sysctl that lifts it.
  std::string socketBufferWarning() const;
  std::string lastError() const;
  /// Called on the stream thread after a buffer lands in the mailbox (must not block).
  void setNotify(std::function<void()> fn);

  struct Conn;  // one connection: camera, stream, mailbox (defined in the .cpp)

 private:
  void configure(Conn& c);
  void retire(std::unique_ptr<Conn> c);
  void foldStats(Conn& c);

  std::string role_, id_, file_;
  CameraSettings s_;
  std::atomic<int> width_{0}, height_{0};  // written by open() (the supervisor's thread on reconnects)
  std::atomic<int64_t> socket_buffer_bytes_{0}, socket_buffer_cap_bytes_{0};  // written by open()
  mutable std::mutex mu_;          // guards conn_ and the totals; never taken by the stream thread
  std::unique_ptr<Conn> conn_;
  std::atomic<bool> connected_{false};
  std::atomic<int64_t> last_frame_ns_{0};
  std::atomic<bool> frame_since_open_{false};
  CameraCounters base_;            // folded in from retired connections
  std::string last_error_;
  std::vector<std::thread> reapers_;
  std::function<void()> notify_fn_;

 public:
  // Used by the stream thread (atomics only).
  void notify();
  void markFrame(int64_t now_ns);
  std::atomic<uint64_t> good_{0}, bad_status_{0}, drops_{0};
  std::atomic<uint64_t> converted_{0}, bad_images_{0}, warmup_failed_{0};
};

}  // namespace lz::capture

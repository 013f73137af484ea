#pragma once
// Builds the whole oneTBB flow graph from the config, in one place:
//
//   frame gateway (async_node) -> rectify -+-> match (serial) -> cloud+gravity -> grid+footprint -+-> join -> decide -> sink
//                                          |                                                      +-> overlay (rejecting)
//                                          +-> homography (serial, keeps the previous frame) -------> join (by seq)
//   submitImu (the caller's thread: Madgwick) -> AttitudeBuffer (read by cloud)
//
// fusion.cues picks the branches: both (joined by frame seq in a key-matching join_node), stereo or
// mono alone (the other branch is not built and decide takes the one result). Every node emits one
// message per frame, failed or not, so the join never holds a frame that cannot complete.
//
// Every chain edge is bounded by the entry limiter (FrameAdmission): at most max_in_flight frames
// are anywhere in the chain, so no queue can grow with the input rate. IMU samples never queue: the
// filter runs on the thread that submits them, so a frame's attitude is known when the frame goes in.
// Node adapters time each stage into the LatencyMonitor and catch every exception: a failing frame
// carries its error to the sink and becomes UNKNOWN; the graph never stops for a bad frame.
// Construct inside the task_arena that will run the graph.
#include <tbb/flow_graph.h>

#include <atomic>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <tuple>

#include "lz/core/stereo_calibration.hpp"
#include "lz/imu/attitude_buffer.hpp"
#include "lz/imu/madgwick_filter.hpp"
#include "lz/pipeline/decision_sink.hpp"
#include "lz/pipeline/frame_admission.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/pipeline/latency_monitor.hpp"
#include "lz/pipeline/messages.hpp"
#include "lz/pipeline/output_thread.hpp"
#include "lz/mono/homography_cue.hpp"
#include "lz/stereo/cloud_builder.hpp"
#include "lz/stereo/disparity_band.hpp"
#include "lz/stereo/region_match.hpp"
#include "lz/stereo/rectifier.hpp"
#include "lz/terrain/terrain_grid.hpp"

namespace lz::pipeline {

/// faults.stage resolved: the Stage (as int; -1 = none) that throws or stalls on the frames the
/// source marked (StereoFrame::inject_stage_fault).
struct StageFault {
  int stage = -1;
  bool stall = false;
  double stall_ms = 0;
};

class StereoGraph {
 public:
  /// Throws lz::InputError if the calibration or a stage config is unusable.
  StereoGraph(const GraphConfig& cfg, const StereoCalibration& calib, LatencyMonitor& mon, DecisionSink& sink);
  ~StereoGraph();

  /// Waits until the graph has no task left (call it inside the arena the graph runs in). What its
  /// bodies wrote is then visible to the caller.
  void waitForAll();
  /// The entry limiter; frames go in through admission().offer().
  FrameAdmission& admission() { return *admission_; }
  /// Any thread (one at a time in practice: the source's). Updates the Madgwick filter and the
  /// attitude buffer before it returns (microseconds, under a lock only submitImu takes); never
  /// waits for graph work.
  void submitImu(const ImuSample& s);

  /// An attitude measured elsewhere (mavlink.attitude autopilot), straight into the attitude
  /// buffer instead of the Madgwick node's. One thread at a time, and never mixed with submitImu().
  void submitAttitude(int64_t t_ns, const Eigen::Quaterniond& q_world_imu);
  /// The band's altitude hint before a height is measured: hint_m(frame sensor time) = m above
  /// ground, NaN = none. Set before the first frame; called from the match node.
  void setAltitudeHint(std::function<double(int64_t)> hint_m);

  const stereo::RectifiedGeometry& geometry() const { return rectifier_->geometry(); }

 private:
  using FrameIn = tbb::flow::async_node<tbb::flow::continue_msg, StereoFrame>;
  using Joined = std::tuple<VerdictMsg, MonoMsg>;  // decide's input; a cue that is off leaves its part empty
  void build();
  /// The footprint (half side + margin_m) in the rectified left image, from the header's
  /// footprint_height_m and the attitude at its t_sensor_ns; empty while either is unknown. Thread-safe.
  std::vector<cv::Point2f> footprintPolygon(const FrameHeader& hdr, double margin_m) const;

  const GraphConfig cfg_;
  LatencyMonitor& mon_;
  DecisionSink& sink_;
  const int64_t deadline_ns_;            // 0 = no deadlines (deterministic)
  const bool stereo_first_;              // runtime.branch_priority "stereo"
  Eigen::Matrix3d R_cam0_rect_ = Eigen::Matrix3d::Identity();
  std::unique_ptr<stereo::Rectifier> rectifier_;
  std::unique_ptr<stereo::StereoMatcher> matcher_;
  std::unique_ptr<stereo::BandedMatch> banded_;  // wraps matcher_; used only by the serial match node
  std::unique_ptr<stereo::RegionMatch> region_;  // wraps matcher_ (matcher.region); the serial match node only
  // Camera height from the last grid run (footprint median; NaN = none). Written by the grid node,
  // read by the rectify node into each frame's header (footprint_height_m).
  std::atomic<double> band_hint_m_{std::numeric_limits<double>::quiet_NaN()};  // last footprint height (m)
  std::atomic<int64_t> height_t_ns_{0};  // its frame's sensor time
  std::mutex height_mu_;  // the grid node's writers of the two above (readers load them as they are)
  std::function<double(int64_t)> altitude_hint_;  // setAltitudeHint(); empty = none
  /// A height older than this (or from the future) is not used: the band and the regions start again.
  static constexpr int64_t kHeightMaxAgeNs = 500'000'000;
  /// The last footprint height if measured within kHeightMaxAgeNs of t_sensor_ns, else NaN.
  double heightAt(int64_t t_sensor_ns) const;
  /// The reason for a frame without attitude: the IMU node's state (rejected samples), else the
  /// buffer's miss (none kept that new, older than kept, a gap around the frame, empty).
  std::string noAttitudeReason(int64_t t_sensor_ns, const imu::AttitudeBuffer::Miss& why) const;
  enum class ImuState : int { Ok = 0, NonFinite, NotIncreasing };
  std::atomic<int> imu_state_{0};  // ImuState of the last sample (submitImu writes)
  std::atomic<int64_t> imu_last_t_ns_{std::numeric_limits<int64_t>::min()};  // last accepted sample's time
  /// An IMU sample this much older than the last accepted one: the clock was reset; restart the attitude.
  static constexpr int64_t kImuClockResetNs = 500'000'000;
  StageFault stage_fault_;
  /// Live mode: runs rectify, match and homography once on a synthetic image (nothing kept).
  void warmUp();
  std::unique_ptr<stereo::CloudBuilder> cloud_;
  std::unique_ptr<terrain::TerrainGrid> grid_;
  std::unique_ptr<mono::HomographyCue> mono_cue_;  // used only by the serial homography node
  int mono_valid_run_ = 0;                          // homography node only
  // The non-rigid hold (fusion.nonrigid_hold_s): sensor time of the first frame of the current run of
  // non-rigid mono results (-1 = none), and the newest frame that updated it; likewise the resolving
  // stereo verdicts. Decide node, under hold_mu_.
  std::mutex hold_mu_;
  int64_t nonrigid_since_ns_ = -1;
  double nonrigid_peak_px_ = 0.0;  // highest deciding mono error in that run
  int64_t hold_last_t_ns_ = std::numeric_limits<int64_t>::min();
  double resolving_from_height_m_ = std::numeric_limits<double>::quiet_NaN();  // the stereo height when the current run of resolving verdicts began (NaN = none)
  std::mutex imu_mu_;  // submitImu's: madgwick_ and the classification of each sample
  imu::MadgwickFilter madgwick_;
  imu::AttitudeBuffer attitude_;  // thread-safe: submitImu/submitAttitude write, the cloud node reads
  std::atomic<uint64_t> overlay_count_{0};
  /// Draws and writes one overlay PNG (outputs.overlay_dir); counts an error on Stage::Overlay.
  void writeOverlay(const VerdictMsg& in);
  /// Live: the overlays are drawn and written on a thread of their own (a PNG is 20-30 ms of a
  /// core and a disk that may stall), behind a queue of a few frames that drops the oldest.
  /// Deterministic: null, the overlay node writes each one itself (every frame, in order).
  /// Declared before the graph, so that the nodes that push to it go first.
  std::unique_ptr<OutputThread<VerdictMsg>> overlay_out_;

  tbb::flow::graph g_;
  std::unique_ptr<FrameIn> frame_in_;
  std::unique_ptr<tbb::flow::function_node<StereoFrame, RectifiedMsg>> rectify_;
  std::unique_ptr<tbb::flow::function_node<RectifiedMsg, DisparityMsg>> match_;
  std::unique_ptr<tbb::flow::function_node<DisparityMsg, CloudMsg>> cloud_node_;
  std::unique_ptr<tbb::flow::function_node<CloudMsg, VerdictMsg>> grid_node_;
  std::unique_ptr<tbb::flow::function_node<RectifiedMsg, MonoMsg>> homography_;
  std::unique_ptr<tbb::flow::join_node<Joined, tbb::flow::key_matching<uint64_t>>> join_;
  std::unique_ptr<tbb::flow::function_node<VerdictMsg, Joined>> stereo_alone_;
  std::unique_ptr<tbb::flow::function_node<MonoMsg, Joined>> mono_alone_;
  std::unique_ptr<tbb::flow::function_node<Joined, DecisionMsg>> decide_;
  std::unique_ptr<tbb::flow::function_node<DecisionMsg, tbb::flow::continue_msg>> sink_node_;
  std::unique_ptr<tbb::flow::function_node<VerdictMsg, tbb::flow::continue_msg, tbb::flow::rejecting>> overlay_;
  std::unique_ptr<FrameAdmission> admission_;
};

}  // namespace lz::pipeline

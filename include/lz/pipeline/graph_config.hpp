#pragma once
// The graph file: one YAML per camera setup (graphs/*.yaml). Each section maps to one config struct.
// Unknown keys, wrong types and out-of-range values are rejected with the file and the key path.
#include <ostream>
#include <string>
#include <vector>

#include "lz/capture/aravis_camera.hpp"
#include "lz/capture/side_by_side_source.hpp"
#include "lz/fusion/fusion_rules.hpp"
#include "lz/imu/madgwick_filter.hpp"
#include "lz/pipeline/autopilot_link.hpp"
#include "lz/mono/homography_cue.hpp"
#include "lz/pipeline/fault_injection.hpp"
#include "lz/sim/simulator.hpp"
#include "lz/stereo/cloud_builder.hpp"
#include "lz/stereo/disparity_band.hpp"
#include "lz/stereo/matcher.hpp"
#include "lz/stereo/rectifier.hpp"
#include "lz/stereo/region_match.hpp"
#include "lz/terrain/footprint.hpp"
#include "lz/terrain/terrain_grid.hpp"

namespace lz::pipeline {

struct SourceConfig {
  /// sim (built-in simulated descent) | euroc (replay a folder) | aravis (two GigE/USB3 Vision
  /// cameras) | side_by_side (a UVC stereo camera or a side-by-side video file)
  std::string type = "sim";
  std::string path;              ///< euroc: dataset root; side_by_side: video file (relative to the graph file)
  bool realtime = true;          ///< pace frames at their recorded rate; false = as fast as possible
  double rate_scale = 1.0;       ///< realtime playback speed factor (2 = twice as fast)
  int max_frames = 0;            ///< stop after this many frames (0 = all)
  bool render_ahead = true;      ///< sim: render the whole descent before the run (false = each frame when it is due)
  capture::CameraSettings camera;     ///< source.camera.*: aravis
  capture::SideBySideSettings uvc;    ///< source.uvc.*: side_by_side
};

struct CalibrationConfig {
  std::string path;              ///< OpenCV YAML stereo calibration; "" = the source's own
};

struct ImuStageConfig {
  imu::MadgwickConfig madgwick;
  double attitude_tolerance_ms = 20.0;  ///< max gap between a frame and the attitude used for it
};

struct MatchStageConfig {
  stereo::MatcherConfig matcher;
  stereo::BandConfig band;       ///< disparity band from the altitude hint (keys matcher.band*)
  stereo::RegionConfig region;   ///< footprint region at full resolution, the rest coarse (keys matcher.region*)
  /// The sliding search window (stereo::chooseSearchWindow): this many disparities (a multiple of
  /// 16) from f*B/(2 h) on, h the last footprint height, inside the configured range, which then
  /// bounds how close it can reach (0, or num_disparities or more = the whole configured range,
  /// fixed). bm and sgbm; not with band.
  int search_window_px = 0;
  /// True when the search slides (a window narrower than the configured range).
  bool slides() const { return search_window_px > 0 && search_window_px < matcher.num_disparities; }
  double inject_delay_ms = 0.0;  ///< test hook: extra sleep in the matching node
  double band_hint_scale = 1.0;  ///< test hook: multiplies the band's altitude hint (a wrong hint)
};

struct GridStageConfig {
  terrain::GridConfig grid;
  stereo::CloudConfig cloud;     ///< roi_half_m is derived from the grid extent
};

struct RuntimeConfig {
  int threads = 2;                    ///< oneTBB arena size (worker threads + the main thread)
  int max_in_flight = 1;              ///< frames admitted into the graph at once (1 is best on 2 cores: OpenCV parallelises inside a stage)
  double decision_deadline_ms = 150;  ///< a frame without a decision by capture + this gets ABORT
  double heartbeat_ms = 0;            ///< no decision for this long => ABORT "stale" (0 = the deadline)
  bool deterministic = false;         ///< one thread, every frame processed in order, no deadlines
  double max_pair_skew_ms = 5;        ///< a pair whose left and right sensor times differ more is a bad frame
  double stats_period_ms = 1000;      ///< live stats line period on stderr (0 = off)
  std::string opencv_parallel = "arena";  ///< OpenCV's parallel loops: "arena" (on the calling node's threads) | "opencv" (OpenCV's own arena); set by the apps' main
  bool pin_threads = false;           ///< live: arena slot i runs on the process's i-th CPU (lz/pipeline/thread_pinning.hpp)
  /// The heavy stages once on a synthetic frame before the first (first calls cost 30-100 ms):
  /// "live" (before a live run only) | "always" (deterministic too: lz-profile's alone pass) | "never"
  std::string warm_up = "live";
  /// Which branch's parallel loops come first when both branches of a frame run at once: "stereo"
  /// (the match's loops are published, and the homography takes their items between its own
  /// chunks: lz/core/parallel_for.hpp) | "none" (each branch's loops on its own threads only)
  std::string branch_priority = "stereo";
  /// With memory "keep" (lz-pipeline, lz-profile): the heap grows by this many MB of touched
  /// memory before the graph runs, so its buffers do not fault in (lz/pipeline/heap_policy.hpp)
  int prefault_mb = 64;
  /// With memory "keep": the heap in transparent huge pages (2 MB) before the graph runs, what it
  /// already holds collapsed into them (lz::pipeline::useHugePages)
  bool huge_pages = true;
  std::string memory = "keep";        ///< malloc: "keep" (one arena, no trimming: no page faults in the loop) | "system" (glibc's defaults); set by lz-pipeline's and lz-profile's main
};

struct OutputsConfig {
  std::string overlay_dir;       ///< write overlay PNGs here ("" = off)
  int overlay_every = 1;         ///< write every n-th overlay
  bool print_config = true;      ///< print the effective config to stderr at start
  std::string flight_log;        ///< flight recorder JSONL ("" = off; an existing log is rotated, never overwritten)
  double flight_log_fsync_ms = 1000;  ///< fdatasync the flight log at most this often (0 = every decision)
  int flight_log_keep = 5;       ///< rotated flight logs kept (flight_log.1 .. .N)
};

struct GraphConfig {
  std::string file;              ///< the graph file this came from ("" = built-in defaults)
  SourceConfig source;
  sim::SimConfig sim;
  CalibrationConfig calibration;
  stereo::RectifyConfig rectify;
  MatchStageConfig matcher;
  ImuStageConfig imu;
  GridStageConfig grid;
  terrain::FootprintConfig footprint;
  mono::HomographyCueConfig mono;  ///< the monocular (homography) cue
  fusion::FusionConfig fusion;     ///< which cues run, and the rules that join them
  RuntimeConfig runtime;
  OutputsConfig outputs;
  MavlinkConfig mavlink;         ///< the autopilot link (off by default)
  FaultConfig faults;            ///< fault injection (tests, drills); none by default
};

/// Loads and validates a graph file. Throws lz::InputError(file, key, expected).
GraphConfig loadGraphConfig(const std::string& path);
/// Applies "section.key=value" overrides (YAML scalars) on top of a loaded config file.
GraphConfig loadGraphConfig(const std::string& path, const std::vector<std::string>& overrides);
/// As loadGraphConfig(path, overrides); an empty path gives the built-in graph (builtInGraphText(),
/// named "(built-in)" in errors), as every app's --graph does when it is not given.
/// A GraphConfig{} (every key at its own default) is the paper's configuration, graphs/paper.yaml.
GraphConfig loadGraphConfigOrBuiltIn(const std::string& path, const std::vector<std::string>& overrides);
/// The built-in graph's YAML: the text of graphs/sim-descent.yaml, compiled in.
const char* builtInGraphText();
/// Same, from YAML text (file is the name used in errors; relative paths resolve against its folder).
GraphConfig parseGraphConfig(const std::string& yaml_text, const std::string& file,
                             const std::vector<std::string>& overrides = {});
/// Writes the effective config, one key per line with its doc.
void printGraphConfig(const GraphConfig& cfg, std::ostream& out);
/// Cross-field checks and derived values (e.g. grid ROI, the simulator's truth limits).
void finalizeGraphConfig(GraphConfig& cfg);

}  // namespace lz::pipeline

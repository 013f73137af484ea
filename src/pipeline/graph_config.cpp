#include "lz/pipeline/graph_config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "lz/core/error.hpp"
#include "lz/pipeline/config_binder.hpp"
#include "lz/pipeline/sim_config_binding.hpp"
#include "lz/stereo/elas_matcher.hpp"
#include "lz/stereo/region_match.hpp"
#include "lz/core/file_io.hpp"

namespace lz::pipeline {
namespace {

void bindAll(ConfigBinder& b, GraphConfig& g) {
  b.section("source", [&](ConfigBinder& c) {
    c.choice("type", g.source.type, {"sim", "euroc", "aravis", "side_by_side"},
             "sim = built-in simulated descent, euroc = replay, aravis = two GigE/USB3 Vision cameras, side_by_side = UVC stereo camera or video file");
    c.field("path", g.source.path, "euroc dataset root; side_by_side video file");
    c.field("realtime", g.source.realtime, "pace at the recorded rate (false = as fast as possible; cameras are never paced)");
    c.field("rate_scale", g.source.rate_scale, 0.01, 100, "realtime speed factor");
    c.field("max_frames", g.source.max_frames, 0, 100000000, "stop after this many frames (0 = all)");
    c.field("render_ahead", g.source.render_ahead,
            "sim: render the whole descent before the run (false = each frame when it is due, so an early stop saves the rest)");
    c.section("camera", [&](ConfigBinder& k) {
      auto& m = g.source.camera;
      k.field("left_id", m.left_id, "left camera: Aravis id (lz-pipeline --list-cameras), serial or IP address");
      k.field("right_id", m.right_id, "right camera id");
      k.field("width", m.width, 0, 65535, "region width (0 = the camera's)");
      k.field("height", m.height, 0, 65535, "region height (0 = the camera's)");
      k.field("offset_x", m.offset_x, 0, 65535, "region x offset");
      k.field("offset_y", m.offset_y, 0, 65535, "region y offset");
      k.choice("pixel_format", m.pixel_format, {"Mono8", "Mono10", "Mono12", "Mono16", "BayerRG8", "BayerGR8", "BayerGB8", "BayerBG8"},
               "PixelFormat (Bayer*8 converted to grey; Mono10/12 unpacked and Mono16 scaled to 8 bits)");
      k.field("mono16_bits", m.mono16_bits, 1, 16, "significant bits of Mono16 (scaled to 0..255)");
      k.field("frame_rate", m.frame_rate, 0, 1000, "free_running: AcquisitionFrameRate; software: trigger rate (0 = leave)");
      k.choice("trigger", m.trigger, {"free_running", "software", "hardware"}, "frame start: free running, software or hardware trigger");
      k.field("trigger_source", m.trigger_source, "hardware trigger input (TriggerSource, e.g. Line0)");
      k.field("exposure_us", m.exposure_us, 0, 1e7, "ExposureTime in us (0 = leave, auto stays as it is)");
      k.field("gain", m.gain, -1, 1e6, "Gain (or GainRaw) value (-1 = leave)");
      k.field("packet_size", m.packet_size, 0, 65535, "GigE Vision packet size in bytes (0 = the camera's; 9000 on jumbo-frame links)");
      k.field("packet_socket", m.packet_socket, "let Aravis use its packet socket as root (receives nothing on loopback)");
      k.field("buffers", m.buffers, 2, 256, "fixed stream buffer pool per camera");
      k.field("socket_buffer_frames", m.socket_buffer_frames, 1, 64,
              "GigE receive socket buffer in frames: how long the receive thread may stall without losing packets (capped by net.core.rmem_max)");
      k.choice("pairing", m.pairing, {"frame_id", "timestamp", "host_timestamp"},
               "pair left/right by frame id, camera timestamp (one clock: PTP) or host arrival time");
      k.field("pair_tolerance_ms", m.pair_tolerance_ms, 0, 1000, "max timestamp gap of a pair (frame_id: to learn the id offset)");
      k.field("timeout_ms", m.timeout_ms, 1, 60000, "no stereo pair for this long = camera fault: ABORT camera");
      k.field("reconnect_after_ms", m.reconnect_after_ms, 1, 600000, "a camera silent this long is reopened (at least timeout_ms)");
      k.field("reconnect_ms", m.reconnect_ms, 1, 60000, "pause between reconnect attempts");
      k.field("stream_nice", m.stream_nice, -20, 19, "nice level of Aravis's receive threads (needs root; 0 = leave)");
    });
    c.section("uvc", [&](ConfigBinder& k) {
      auto& u = g.source.uvc;
      k.field("device", u.device, "side_by_side camera: index (0) or device path (/dev/video0); \"\" = source.path file");
      k.field("width", u.width, 0, 16384, "requested width of the side-by-side image, both halves (0 = default)");
      k.field("height", u.height, 0, 16384, "requested height (0 = default)");
      k.field("fps", u.fps, 0, 1000, "requested frame rate (0 = default)");
      k.field("reconnect_ms", u.reconnect_ms, 1, 60000, "pause between attempts to reopen a failed device");
    });
  });
  b.section("sim", [&](ConfigBinder& c) { bindSim(c, g.sim); });
  b.section("calibration", [&](ConfigBinder& c) {
    c.field("path", g.calibration.path, "OpenCV YAML stereo calibration (\"\" = the source's own)");
  });
  b.section("rectify", [&](ConfigBinder& c) {
    c.field("alpha", g.rectify.alpha, 0, 1, "stereoRectify alpha (0 = crop to valid)");
    c.field("parallel_lr", g.rectify.parallel_lr, "rectify left and right concurrently");
  });
  b.section("matcher", [&](ConfigBinder& c) {
    auto& m = g.matcher.matcher;
    c.choice("type", m.type, {"bm", "bm_wls_lrc", "sgbm", "sgbm_wls_lrc", "elas"}, "stereo matcher");
    c.field("num_disparities", m.num_disparities, 16, 512, "search range (multiple of 16; f*B / the nearest height it must see)");
    c.field("min_disparity", m.min_disparity, 0, 256, "smallest disparity searched");
    c.field("block_size", m.block_size, 5, 51, "matching window (odd)");
    c.field("texture_threshold", m.texture_threshold, 0, 10000, "reject windows with less texture");
    c.field("uniqueness_ratio", m.uniqueness_ratio, 0, 100, "best-match margin (percent)");
    c.field("speckle_window", m.speckle_window, 0, 10000, "speckle filter window (0 = off)");
    c.field("speckle_range", m.speckle_range, 0, 64, "speckle disparity variation");
    c.field("pre_filter_cap", m.pre_filter_cap, 1, 63, "pre-filter cap");
    c.field("disp12_max_diff", m.disp12_max_diff, -1, 64, "left-right check tolerance (-1 = off)");
    c.choice("sgbm_mode", m.sgbm_mode, {"sgbm", "hh", "sgbm_3way", "hh4"}, "SGBM variant (sgbm types)");
    c.field("p1", m.p1, 0, 1000000, "SGBM penalty for 1 px steps (0 = 8 * block_size^2)");
    c.field("p2", m.p2, 0, 1000000, "SGBM penalty for larger steps, > p1 (0 = 32 * block_size^2)");
    c.field("wls_lambda", m.wls_lambda, 0, 1e6, "WLS regularisation (wls types)");
    c.field("wls_sigma", m.wls_sigma, 0.01, 100, "WLS edge sensitivity (wls types)");
    c.field("lrc_max_diff_px", m.lrc_max_diff_px, 0, 64, "left-right check tolerance in pixels (wls types)");
    c.field("min_confidence", m.min_confidence, 0, 254, "minimum WLS confidence 0..255 for a valid pixel (wls types)");
    c.section("elas", [&](ConfigBinder& e) {
      auto& x = m.elas;
      e.choice("preset", x.preset, {"robotics", "middlebury"}, "LIBELAS's settings, before the keys below");
      if (e.loading()) x = stereo::elasPreset(x.preset);
      e.field("support_threshold", x.support_threshold, 0.01, 1, "support point: best < this * second-best energy");
      e.field("support_texture", x.support_texture, 0, 10000, "support point: minimum descriptor texture");
      e.field("candidate_step", x.candidate_step, 1, 64, "support points tried every this many px");
      e.field("incon_window", x.incon_window, 0, 32, "inconsistency check: half window (grid steps)");
      e.field("incon_threshold", x.incon_threshold, 0, 256, "inconsistency check: similar disparity (px)");
      e.field("incon_min_support", x.incon_min_support, 0, 10000, "inconsistency check: supporters needed");
      e.field("add_corners", x.add_corners, "add the image corners as support points");
      e.field("grid_size", x.grid_size, 4, 512, "candidate-disparity grid cell (px)");
      e.field("beta", x.beta, 1e-6, 1e6, "image likelihood weight against the plane prior");
      e.field("gamma", x.gamma, 1e-6, 1e6, "plane prior outlier constant");
      e.field("sigma", x.sigma, 0.01, 100, "plane prior std dev (px)");
      e.field("sradius", x.sradius, 0, 32, "disparities searched around the plane");
      e.field("match_texture", x.match_texture, 0, 10000, "dense match: minimum descriptor texture");
      e.field("lr_threshold", x.lr_threshold, 0, 64, "left-right check tolerance (px)");
      e.field("speckle_sim_threshold", x.speckle_sim_threshold, 0, 64, "speckle removal: connected within (px)");
      e.field("speckle_size", x.speckle_size, 0, 1000000, "speckle removal: smaller segments invalid (0 = off)");
      e.field("ipol_gap_width", x.ipol_gap_width, 0, 1000000, "interpolate gaps up to this wide (>= 1000: all)");
      e.choice("filter", x.filter, {"none", "median", "adaptive_mean"}, "final filter");
      e.field("subpixel", x.subpixel, "parabola sub-pixel refinement (LIBELAS: integer disparities)");
    });
    c.field("band", g.matcher.band.enabled, "search only the disparity band the altitude hint allows (bm, sgbm)");
    c.field("band_obstacle_m", g.matcher.band.obstacle_m, 0, 100, "band covers obstacles up to this height");
    c.field("band_below_m", g.matcher.band.below_m, 0, 100, "band covers ground this far below the hint");
    c.field("band_margin_px", g.matcher.band.margin_px, 0, 256, "extra disparities at both band ends");
    c.field("band_hint_scale", g.matcher.band_hint_scale, 0.01, 100, "test hook: multiply the band's altitude hint");
    c.field("region", g.matcher.region.enabled,
            "match the footprint region (last height, this attitude) at full resolution and the whole image coarse");
    c.field("region_margin_m", g.matcher.region.margin_m, 0, 10, "region: footprint half side plus this (m)");
    c.field("region_coarse_scale", g.matcher.region.coarse_scale, 2, 4, "region: the rest at 1/this resolution (2 or 4)");
    c.field("region_coarse_until_known", g.matcher.region.coarse_until_known,
            "region: before a height is known, the coarse pass alone (that frame is UNKNOWN)");
    c.field("region_max_share", g.matcher.region.max_region_share, 0.01, 1,
            "region: match the whole image at full resolution when the region covers more of it than this");
    c.field("region_close_min_box_px", g.matcher.region.close_min_box_px, 0, 65535,
            "region: the coarse pass alone decides once the footprint box spans this many coarse pixels (0 = never)");
    c.field("region_max_box_px", g.matcher.region.max_box_px, 0, 65535,
            "region: a footprint box wider than this (shorter side, px) is matched at the scale that brings it under (0 = full resolution)");
    c.field("search_window_px", g.matcher.search_window_px, 0, 65536,
            "search this many disparities from f*B/(2 h) on, h the last height, inside the configured range (0, or the range's width or more: the whole range)");
    c.field("inject_delay_ms", g.matcher.inject_delay_ms, 0, 10000, "test hook: extra delay in the node");
  });
  b.section("imu", [&](ConfigBinder& c) {
    c.field("beta", g.imu.madgwick.beta, 0, 10, "Madgwick gain");
    c.field("attitude_tolerance_ms", g.imu.attitude_tolerance_ms, 0, 1000, "max frame-to-attitude gap");
  });
  b.section("grid", [&](ConfigBinder& c) {
    c.field("cell_size_m", g.grid.grid.cell_size_m, 0.05, 10, "cell side");
    c.field("cells_per_side", g.grid.grid.cells_per_side, 2, 64, "cells per grid side (even)");
    c.field("pixel_stride", g.grid.cloud.pixel_stride, 1, 16, "use every n-th pixel");
    c.field("max_range_m", g.grid.cloud.max_range_m, 0.1, 1000, "drop points farther than this");
  });
  b.section("footprint", [&](ConfigBinder& c) {
    auto& f = g.footprint;
    c.field("size_m", f.size_m, 0.1, 20, "side of the square under the drone");
    c.field("max_slope_deg", f.max_slope_deg, 0, 90, "steeper cells are unsafe");
    c.field("max_roughness_m", f.max_roughness_m, 0, 10, "rougher cells are unsafe");
    c.field("min_points_per_cell", f.min_points_per_cell, 3, 100000000, "fewer points => unknown");
    c.field("min_coverage", f.min_coverage, 0, 1, "valid/expected points below this => unknown");
    c.field("max_edge_gap_m", f.max_edge_gap_m, 0, 10,
            "a cell not seen this close to one of its edges (an occluded strip) => unknown; at least 3 sample spacings");
    c.field("max_range_edge_share", f.max_range_edge_share, 0, 1,
            "more of the footprint's points than this share at an end of the disparity range searched => unknown (ground beyond the range)");
    c.field("disparity_noise_px", f.disparity_noise_px, 0, 8,
            "the matcher's sub-pixel disparity noise (1 sigma): a slope or roughness over its limit by no more than the depth noise h^2*this/(f*B) explains => unknown, resolving lower down (0 = none)");
  });
  b.section("mono", [&](ConfigBinder& c) {
    auto& m = g.mono;
    c.field("grid_step_px", m.grid_step_px, 2, 1000, "grid spacing of the tracked points (paper: 20)");
    c.field("outside_step_px", m.outside_step_px, 0, 1000,
            "with the footprint region: grid spacing outside it, a multiple of grid_step_px (0 = grid_step_px, the paper)");
    c.field("region_max_points", m.region_max_points, 0, 1000000,
            "with the footprint region: at most this many grid points inside it, thinned to every k-th row and column (0 = no limit, the paper)");
    c.field("border_px", m.border_px, 0, 1000, "grid keeps this far from the image edge");
    c.field("lk_window_px", m.lk_window_px, 3, 201, "Lucas-Kanade window side");
    c.field("lk_levels", m.lk_levels, 0, 8, "pyramid levels above the full image");
    c.field("lk_max_iter", m.lk_max_iter, 1, 1000, "Lucas-Kanade iterations per level");
    c.field("lk_epsilon", m.lk_epsilon, 1e-6, 10, "Lucas-Kanade convergence (px)");
    c.field("lk_min_eig_threshold", m.lk_min_eig_threshold, 0, 1, "drop textureless points (OpenCV minEigThreshold)");
    c.field("fb_check_px", m.fb_check_px, 0, 100, "forward-backward check tolerance (0 = off)");
    c.choice("fit", m.fit, {"least_squares", "ransac"}, "homography fit (paper: least squares)");
    c.field("ransac_reproj_px", m.ransac_reproj_px, 0.01, 100, "RANSAC inlier threshold");
    c.field("lowpass_cutoff_hz", m.lowpass_cutoff_hz, 0.01, 1000, "low-pass cut-off on the homography error");
    c.field("lowpass_max_gap_s", m.lowpass_max_gap_s, 0.001, 3600, "longer gaps restart the low-pass");
    c.field("cell_grid_cols", m.cell_grid_cols, 1, 256, "per-cell error: cells across");
    c.field("cell_grid_rows", m.cell_grid_rows, 1, 256, "per-cell error: cells down");
    c.field("min_points", m.min_points, 4, 1000000, "fewest tracked points to fit");
  });
  b.section("fusion", [&](ConfigBinder& c) {
    auto& f = g.fusion;
    c.choice("cues", f.cues, {"both", "stereo", "mono"}, "cues that run and decide (one alone = the paper's tests)");
    c.field("mono_max_error_px", f.mono_max_error_px, 0.001, 1000, "filtered homography error above => ABORT (non-rigid)");
    c.field("mono_min_tracked_fraction", f.mono_min_tracked_fraction, 0, 1, "fewer tracked points => UNKNOWN (texture)");
    c.field("mono_warmup_frames", f.mono_warmup_frames, 1, 1000, "valid mono frames before it can vouch");
    c.choice("mono_region", f.mono_region, {"footprint", "image"}, "homography error that decides: over the footprint or the whole image");
    c.field("mono_region_margin_m", f.mono_region_margin_m, 0, 10, "footprint region: margin around the footprint (m)");
    c.field("nonrigid_hold_s", f.nonrigid_hold_s, 0, 60, "non-rigid surface on ground stereo vouches for: UNKNOWN (hold) at most this long, then ABORT (0 = no hold)");
    c.field("resolving_max_descent", f.resolving_max_descent, 0, 1,
            "stereo within its depth noise (resolving) without a break while the height falls by this fraction of it => ABORT (noise changes with the view, the ground's shape does not)");
    c.field("nonrigid_clearing_s", f.nonrigid_clearing_s, 0, 60, "hold: from this far in, the error must be falling (clearing) or ABORT");
    c.field("nonrigid_clearing_ratio", f.nonrigid_clearing_ratio, 0.01, 1, "hold: clearing = error at most this fraction of its peak in the hold");
  });
  b.section("runtime", [&](ConfigBinder& c) {
    auto& r = g.runtime;
    c.field("threads", r.threads, 1, 256, "oneTBB arena size");
    c.field("max_in_flight", r.max_in_flight, 1, 64, "frames in the graph at once");
    c.field("decision_deadline_ms", r.decision_deadline_ms, 1, 60000, "ABORT if no decision by capture + this");
    c.field("heartbeat_ms", r.heartbeat_ms, 0, 60000, "ABORT stale after this long without a decision (0 = deadline)");
    c.field("deterministic", r.deterministic, "one thread, in order, no deadlines (tests, replay)");
    c.field("stats_period_ms", r.stats_period_ms, 0, 600000, "live stats line period (0 = off)");
    c.field("max_pair_skew_ms", r.max_pair_skew_ms, 0, 10000, "left/right sensor times further apart => bad frame (ABORT)");
    c.choice("opencv_parallel", r.opencv_parallel, {"arena", "opencv"},
             "OpenCV's parallel loops: on the graph's threads, isolated (arena) or in OpenCV's own arena (opencv)");
    c.field("pin_threads", r.pin_threads, "live: the graph's thread in arena slot i runs on the process's i-th CPU only");
    c.choice("warm_up", r.warm_up, {"live", "always", "never"},
             "run the heavy stages once on a synthetic frame first: before a live run, always, or never");
    c.choice("branch_priority", r.branch_priority, {"stereo", "none"},
             "both branches at once: the match's parallel loops first, the homography helps between its chunks (stereo), or none");
    c.field("prefault_mb", r.prefault_mb, 0, 65536,
            "memory keep: grow the heap by this much touched memory before the graph runs (0 = off)");
    c.field("huge_pages", r.huge_pages,
            "memory keep: the heap in transparent huge pages before the graph runs (what it holds collapsed into them)");
    c.choice("memory", r.memory, {"keep", "system"},
             "malloc keeps what it touched, one arena for all threads (keep: no page faults in the loop) or glibc's defaults (system)");
  });
  b.section("mavlink", [&](ConfigBinder& c) {
    auto& m = g.mavlink;
    c.field("enabled", m.enabled, "talk MAVLink v2 to the autopilot");
    c.field("endpoint", m.endpoint, "udpin:HOST:PORT (listen, answer the sender) | udpout:HOST:PORT | serial:DEVICE:BAUD");
    c.field("system_id", m.system_id, 1, 255, "our system id (the autopilot's)");
    c.field("component_id", m.component_id, 1, 255, "our component id (191 = onboard computer)");
    c.field("target_system", m.target_system, 1, 255, "the autopilot's system id");
    c.field("target_component", m.target_component, 1, 255, "the autopilot's component id");
    c.choice("imu", m.imu, {"source", "highres_imu", "scaled_imu"}, "Madgwick's samples: the source's IMU, or the autopilot's message");
    c.choice("attitude", m.attitude, {"madgwick", "autopilot"}, "attitude: our Madgwick filter, or the autopilot's ATTITUDE_QUATERNION");
    c.choice("altitude_hint", m.altitude_hint, {"none", "distance_sensor", "altitude"},
             "band hint before a height is measured: none, downward DISTANCE_SENSOR, or ALTITUDE.bottom_clearance");
    c.choice("time_base", m.time_base, {"autopilot", "timesync"},
             "autopilot: frame times are the autopilot's clock (hardware-synced, sim); timesync: TIMESYNC maps it to capture time");
    c.field("imu_roll_deg", m.imu_roll_deg, -360, 360, "autopilot body (FRD) to the IMU axes (= the left camera's): roll about x");
    c.field("imu_pitch_deg", m.imu_pitch_deg, -360, 360, "then pitch about y");
    c.field("imu_yaw_deg", m.imu_yaw_deg, -360, 360, "then yaw about z (camera looking down, image top to the nose: -90)");
    c.field("heartbeat_timeout_ms", m.heartbeat_timeout_ms, 1, 60000, "no autopilot heartbeat this long: ABORT autopilot");
    c.field("imu_timeout_ms", m.imu_timeout_ms, 1, 60000, "no autopilot IMU/attitude this long (when used): ABORT autopilot");
    c.field("altitude_max_age_ms", m.altitude_max_age_ms, 1, 60000, "altitude hints older than this are not used");
    c.field("heartbeat_period_ms", m.heartbeat_period_ms, 10, 60000, "our HEARTBEAT period");
    c.field("timesync_period_ms", m.timesync_period_ms, 10, 60000, "TIMESYNC request period (time_base timesync)");
    c.field("timesync_max_rtt_ms", m.timesync_max_rtt_ms, 0.1, 10000,
            "TIMESYNC replies slower than this are not used (a 57600-baud UART needs about 20)");
    c.field("statustext_period_ms", m.statustext_period_ms, 0, 60000,
            "STATUSTEXT for a new reason with the same decision at most this often (a new decision: at once)");
    c.field("decision_period_ms", m.decision_period_ms, 0, 60000, "LZ_SAFE at most this often, changes at once (0 = every decision)");
    c.field("abort_command", m.abort_command, 0, 65535, "COMMAND_LONG sent on ABORT (193 = DO_PAUSE_CONTINUE; 0 = none)");
    c.field("abort_param1", m.abort_param1, -1e9, 1e9, "its param1 (DO_PAUSE_CONTINUE: 0 = hold)");
    c.field("abort_param2", m.abort_param2, -1e9, 1e9, "its param2");
    c.field("ack_timeout_ms", m.ack_timeout_ms, 1, 60000, "resend the command after this long without COMMAND_ACK");
    c.field("max_retries", m.max_retries, 0, 100, "resends before the command has failed");
    c.field("sync_wait_ms", m.sync_wait_ms, 1, 600000, "deterministic mode: a frame waits this long for the autopilot's IMU");
  });
  b.section("faults", [&](ConfigBinder& c) {
    auto& f = g.faults;
    c.choice("stage", f.stage, {"none", "rectify", "match", "cloud", "grid", "homography"},
             "fault injection: the node that fails in the window");
    c.choice("stage_fault", f.stage_fault, {"throw", "stall"}, "throw an exception, or sleep stall_ms per frame");
    c.field("stall_ms", f.stall_ms, 0, 60000, "stall: sleep per frame (ms)");
    c.choice("imu", f.imu, {"none", "stop", "jump", "repeat", "nan", "inf"}, "IMU fault in the window");
    c.field("imu_jump_s", f.imu_jump_s, 0.001, 3600, "jump: the IMU clock reads this far ahead in the window");
    c.choice("frame", f.frame, {"none", "size_mismatch", "time_mismatch", "clock_backwards"},
             "frame fault in the window (clock_backwards: once, at from_s)");
    c.field("time_mismatch_ms", f.time_mismatch_ms, 0, 10000, "time_mismatch: the right image is this much older");
    c.field("clock_backwards_s", f.clock_backwards_s, 0.001, 3600, "clock_backwards: sensor time steps back this far");
    c.field("from_s", f.from_s, 0, 1e6, "window start: sensor time after the first event (s)");
    c.field("to_s", f.to_s, 0, 1e6, "window end (s)");
    c.field("stdout_stall_ms", f.stdout_stall_ms, 0, 3600000, "stdout takes no line for this long, once, at from_s (0 = off)");
    c.field("log_sync_ms", f.log_sync_ms, 0, 60000, "each flight-log fdatasync in the window is this much slower (0 = off)");
    c.field("log_enospc", f.log_enospc, "flight-log writes in the window fail with ENOSPC (a full disk)");
    c.field("serial_stall_ms", f.serial_stall_ms, 0, 3600000, "the autopilot link sends nothing for this long, once, at from_s (0 = off)");
  });
  b.section("outputs", [&](ConfigBinder& c) {
    c.field("overlay_dir", g.outputs.overlay_dir, "overlay PNG folder (\"\" = off)");
    c.field("overlay_every", g.outputs.overlay_every, 1, 100000, "write every n-th overlay");
    c.field("print_config", g.outputs.print_config, "print the effective config at start");
    c.field("flight_log", g.outputs.flight_log, "flight recorder JSONL (\"\" = off; an old log is rotated to .1)");
    c.field("flight_log_fsync_ms", g.outputs.flight_log_fsync_ms, 0, 3600000, "fdatasync the flight log at most this often (0 = every decision)");
    c.field("flight_log_keep", g.outputs.flight_log_keep, 1, 1000, "rotated flight logs kept");
  });
}

std::string resolveRelative(const std::string& base_file, const std::string& p) {
  if (p.empty() || base_file.empty()) return p;
  const std::filesystem::path path(p);
  if (path.is_absolute()) return p;
  return (std::filesystem::path(base_file).parent_path() / path).lexically_normal().string();
}

GraphConfig fromNode(const YAML::Node& root, const std::string& file) {
  GraphConfig g;
  g.file = file;
  ConfigBinder b(ConfigBinder::Mode::Load, root, file, "");
  bindAll(b, g);
  b.finish();
  g.source.path = resolveRelative(file, g.source.path);
  g.calibration.path = resolveRelative(file, g.calibration.path);
  finalizeGraphConfig(g);
  return g;
}

YAML::Node parseYaml(const std::string& text, const std::string& file) {
  try {
    YAML::Node n = YAML::Load(text);
    if (n && !n.IsNull() && !n.IsMap()) throw InputError(file, "(top level)", "expected a mapping of sections");
    return n;
  } catch (const YAML::ParserException& e) {
    throw InputError(file, fmt::format("line {}", e.mark.line + 1), "malformed YAML: " + e.msg);
  }
}

}  // namespace

namespace {
// Non-throwing: a path the OS refuses (too long, bad bytes) is simply not there (found by fuzzing).
bool isFile(const std::string& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec);
}
bool isDir(const std::string& p) {
  std::error_code ec;
  return std::filesystem::is_directory(p, ec);
}
}  // namespace

void finalizeGraphConfig(GraphConfig& g) {
  const std::string& f = g.file.empty() ? std::string("(defaults)") : g.file;
  if (g.matcher.matcher.num_disparities % 16 != 0) {
    throw InputError(f, "matcher.num_disparities",
                     fmt::format("expected a multiple of 16, got {}", g.matcher.matcher.num_disparities));
  }
  if (g.matcher.matcher.block_size % 2 == 0) {
    throw InputError(f, "matcher.block_size", fmt::format("expected an odd number, got {}", g.matcher.matcher.block_size));
  }
  if (const int w = g.matcher.search_window_px; w != 0) {
    const auto& m = g.matcher.matcher;
    if (w % 16 != 0 || w < 16) {
      throw InputError(f, "matcher.search_window_px", fmt::format("expected 0 (off) or a multiple of 16, got {}", w));
    }
    // A window as wide as the range is the range, fixed (e.g. --set matcher.num_disparities=64 on
    // a graph with a window of 96): nothing slides, any matcher will do.
    if (w < m.num_disparities && m.type != "bm" && m.type != "sgbm") {
      throw InputError(f, "matcher.search_window_px", "expected 0 with matcher.type " + m.type + " (a window needs bm or sgbm)");
    }
    if (w < m.num_disparities && g.matcher.band.enabled) {
      throw InputError(f, "matcher.search_window_px", "expected 0 with matcher.band on (the band chooses the range itself)");
    }
  }
  if (g.matcher.region.coarse_scale != 2 && g.matcher.region.coarse_scale != 4) {
    throw InputError(f, "matcher.region_coarse_scale", fmt::format("expected 2 or 4, got {}", g.matcher.region.coarse_scale));
  }
  if (g.faults.to_s <= g.faults.from_s && g.faults.frame != "clock_backwards" &&
      (g.faults.active() || g.faults.log_sync_ms > 0 || g.faults.log_enospc)) {
    throw InputError(f, "faults.to_s", fmt::format("expected a window end after faults.from_s ({}), got {}", g.faults.from_s,
                                                   g.faults.to_s));
  }
  if (g.grid.grid.cells_per_side % 2 != 0) {
    throw InputError(f, "grid.cells_per_side", "expected an even number (the footprint is centred on a cell corner)");
  }
  if (g.footprint.size_m > g.grid.grid.cell_size_m * g.grid.grid.cells_per_side) {
    throw InputError(f, "footprint.size_m", "expected at most grid.cell_size_m * grid.cells_per_side");
  }
  {
    // The footprint must be made of whole cells around the grid centre, or cells straddling its edge
    // would be left out and an obstacle there never seen.
    const double k = g.footprint.size_m / g.grid.grid.cell_size_m;
    const long ki = std::lround(k);
    if (std::abs(k - static_cast<double>(ki)) > 1e-6 || ki % 2 != 0) {
      throw InputError(f, "footprint.size_m",
                       fmt::format("expected an even multiple of grid.cell_size_m ({}), got {}", g.grid.grid.cell_size_m,
                                   g.footprint.size_m));
    }
  }
  if (g.source.type == "euroc" && g.source.path.empty()) {
    throw InputError(f, "source.path", "expected the EuRoC dataset folder for source.type euroc");
  }
  if ((g.source.type == "aravis" || g.source.type == "side_by_side") && g.calibration.path.empty()) {
    throw InputError(f, "calibration.path", "expected the rig's stereo calibration for source.type " + g.source.type);
  }
  if (g.source.type == "aravis") {
    if (g.source.camera.left_id.empty()) throw InputError(f, "source.camera.left_id", "expected the left camera's id");
    if (g.source.camera.right_id.empty()) throw InputError(f, "source.camera.right_id", "expected the right camera's id");
    if (g.source.camera.trigger == "software" && g.source.camera.frame_rate <= 0 && !g.runtime.deterministic) {
      throw InputError(f, "source.camera.frame_rate", "expected the software trigger rate (> 0)");
    }
  }
  if (g.source.type == "side_by_side" && g.source.uvc.device.empty() && g.source.path.empty()) {
    throw InputError(f, "source.path", "expected a side-by-side video file, or source.uvc.device");
  }
  if (g.source.type == "side_by_side" && g.source.uvc.device.empty() && !isFile(g.source.path)) {
    throw InputError(f, "source.path", "expected an existing side-by-side video file, got '" + g.source.path + "'");
  }
  if (!g.calibration.path.empty() && !isFile(g.calibration.path)) {
    throw InputError(f, "calibration.path", "expected an existing calibration file, got '" + g.calibration.path + "'");
  }
  if (g.source.type == "euroc" && !isDir(g.source.path)) {
    throw InputError(f, "source.path", "expected an existing EuRoC folder, got '" + g.source.path + "'");
  }
  try {
    mono::validateHomographyCueConfig(g.mono);
    fusion::validateFusionConfig(g.fusion);
    stereo::validateRegionConfig(g.matcher.region);
  } catch (const InputError& e) {
    throw InputError(f, e.field(), e.expected());
  }
  if (g.mavlink.enabled && g.mavlink.attitude == "autopilot" && g.mavlink.imu != "source") {
    throw InputError(f, "mavlink.imu",
                     "expected source with mavlink.attitude autopilot (the autopilot's attitude replaces the Madgwick filter "
                     "and its IMU), got " + g.mavlink.imu);
  }
  if (g.mavlink.enabled && g.mavlink.time_base == "timesync" && g.runtime.deterministic) {
    throw InputError(f, "mavlink.time_base",
                     "expected autopilot with runtime.deterministic (a replay has no live clock to map with TIMESYNC)");
  }
  if (g.runtime.deterministic) g.runtime.threads = 1;
  g.grid.cloud.roi_half_m = 0.5 * g.grid.grid.cell_size_m * g.grid.grid.cells_per_side;
  g.grid.cloud.footprint_half_m = 0.5 * g.footprint.size_m;
  g.sim.footprint.size_m = g.footprint.size_m;
  g.sim.footprint.cell_size_m = g.grid.grid.cell_size_m;
  g.sim.footprint.max_slope_deg = g.footprint.max_slope_deg;
  g.sim.footprint.max_roughness_m = g.footprint.max_roughness_m;
}

GraphConfig loadGraphConfig(const std::string& path) { return loadGraphConfig(path, {}); }

GraphConfig loadGraphConfig(const std::string& path, const std::vector<std::string>& overrides) {
  lz::InFile in(path);
  if (!in) throw InputError(path, "(file)", "expected a readable graph file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseGraphConfig(ss.str(), path, overrides);
}

GraphConfig loadGraphConfigOrBuiltIn(const std::string& path, const std::vector<std::string>& overrides) {
  return path.empty() ? parseGraphConfig(builtInGraphText(), "(built-in)", overrides) : loadGraphConfig(path, overrides);
}

GraphConfig parseGraphConfig(const std::string& yaml_text, const std::string& file,
                             const std::vector<std::string>& overrides) {
  YAML::Node root = parseYaml(yaml_text, file);
  if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("--set", o, "expected section.key=value");
    const std::string key = o.substr(0, eq), value = o.substr(eq + 1);
    std::vector<std::string> parts;
    std::stringstream ks(key);
    for (std::string p; std::getline(ks, p, '.');) parts.push_back(p);
    std::vector<YAML::Node> chain{root};
    for (size_t i = 0; i + 1 < parts.size(); ++i) {
      YAML::Node next = chain.back()[parts[i]];
      if (!next.IsMap()) next = YAML::Node(YAML::NodeType::Map);
      chain.back()[parts[i]] = next;
      chain.push_back(next);
    }
    chain.back()[parts.back()] = YAML::Load(value);
  }
  return fromNode(root, file);
}

void printGraphConfig(const GraphConfig& cfg, std::ostream& out) {
  GraphConfig copy = cfg;
  out << "# effective graph config" << (cfg.file.empty() ? "" : " (" + cfg.file + ")") << "\n";
  ConfigBinder b(ConfigBinder::Mode::Print, YAML::Node(), cfg.file, "", &out);
  bindAll(b, copy);
}

}  // namespace lz::pipeline

// lz-sim: renders the simulated descent of a graph file's `sim` section into an EuRoC/ASL folder
// (cam0/cam1 PNGs, imu0/data.csv, sensor.yaml files, ground truth, stereo_calibration.yaml).
// Exit codes: 0 ok, 2 bad input or config, 1 internal error.
#include <CLI/CLI.hpp>

#include "cli_util.hpp"
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "lz/core/error.hpp"
#include "lz/io/euroc.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/sim/simulator.hpp"
#include "lz/stereo/rectifier.hpp"
#include "lz/io/image_file.hpp"

int main(int argc, char** argv) {
  CLI::App app{"lz-sim: write a simulated descent (stereo pair + 200 Hz IMU + ground truth) as an EuRoC/ASL folder"};
  std::string out, graph_file;
  std::vector<std::string> sets;
  int frames = 0;
  bool gt_maps = false;
  app.add_option("--out,-o", out, "output folder (created)")->required();
  app.add_option("--graph,-g", graph_file, "graph file whose sim section to use (default: built-in)")
      ->check(CLI::ExistingFile);
  app.add_option("--set", sets, "override a key, e.g. --set sim.scene.type=box (repeatable)");
  app.add_option("--frames,-n", frames, "write only the first N frames (0 = all)")->check(CLI::NonNegativeNumber);
  app.add_flag("--gt-maps", gt_maps,
               "also write per-pixel ground truth in the rectified left geometry: mav0/gt0/depth/<t>.png "
               "(uint16 millimetres, 0 = no surface) and mav0/gt0/disparity/<t>.png (uint16, pixels x 256, "
               "KITTI style, 0 = unknown)");
  app.footer("Exit codes: 0 ok; 2 bad input or config (the message names the file and the key); 1 internal error.");
  if (const int rc = lz::apps::parseCommandLine(app, argc, argv); rc >= 0) return rc;
  try {
    const auto cfg = lz::pipeline::loadGraphConfigOrBuiltIn(graph_file, sets);
    lz::sim::Simulator sim(cfg.sim);
    size_t n = sim.frameCount();
    if (frames > 0 && static_cast<size_t>(frames) < n) n = static_cast<size_t>(frames);
    lz::io::EurocWriter writer(out, sim.calibration(), cfg.sim.fps, cfg.sim.imu.rate_hz);
    // IMU up to the last written frame.
    std::vector<lz::ImuSample> imu;
    const int64_t t_last = sim.frameTimeNs(n - 1);
    for (const auto& s : sim.imu()) {
      if (s.t_ns <= t_last) imu.push_back(s);
    }
    writer.writeImu(imu);
    std::unique_ptr<lz::stereo::Rectifier> rect;
    if (gt_maps) {
      rect = std::make_unique<lz::stereo::Rectifier>(sim.calibration());
      std::filesystem::create_directories(std::filesystem::path(out) / "mav0/gt0/depth");
      std::filesystem::create_directories(std::filesystem::path(out) / "mav0/gt0/disparity");
    }
    auto writeMaps = [&](const lz::sim::SimFrame& f) {
      const auto& g = rect->geometry();
      const cv::Mat depth = sim.renderer().renderDepth(f.T_world_cam0, g.K, g.R1.t(), g.size);
      const cv::Mat disp_px = lz::sim::disparityFromDepth(depth, g.K(0, 0) * g.baseline_m);
      cv::Mat depth_mm, disp;
      depth.convertTo(depth_mm, CV_16U, 1000.0);  // saturating, 0 stays 0
      disp_px.convertTo(disp, CV_16U, 256.0);
      const std::string name = std::to_string(f.t_ns) + ".png";
      lz::io::writeImage((std::filesystem::path(out) / "mav0/gt0/depth" / name).string(), depth_mm);
      lz::io::writeImage((std::filesystem::path(out) / "mav0/gt0/disparity" / name).string(), disp);
    };
    // Render in parallel batches, write in order.
    const size_t batch = 16;
    for (size_t b = 0; b < n; b += batch) {
      const size_t e = std::min(n, b + batch);
      std::vector<lz::sim::SimFrame> fr(e - b);
      tbb::parallel_for(b, e, [&](size_t i) { fr[i - b] = sim.renderFrame(i); });
      for (auto& f : fr) {
        writer.writeFrame(f.t_ns, f.left, f.right, f.truth);
        writer.writePose(f.t_ns, f.T_world_cam0.p_world_body, Eigen::Quaterniond(f.T_world_cam0.R_world_body));
        if (gt_maps) writeMaps(f);
      }
    }
    writer.close();
    std::cerr << fmt::format("lz-sim: wrote {} frames and {} IMU samples ({} scene) to {}\n", n, imu.size(),
                             cfg.sim.scene.type, out);
    return 0;
  } catch (const lz::InputError& e) {
    std::cerr << "lz-sim: error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lz-sim: internal error: " << e.what() << std::endl;
    return 1;
  }
}

// lz-sim: renders the simulated descent of a graph file's `sim` section into an EuRoC/ASL folder
// (cam0/cam1 PNGs, imu0/data.csv, sensor.yaml files, ground truth, stereo_calibration.yaml).
// Exit codes: 0 ok, 2 bad input or config, 1 internal error.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <iostream>

#include "lz/core/error.hpp"
#include "lz/io/euroc.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/sim/simulator.hpp"

int main(int argc, char** argv) {
  CLI::App app{"lz-sim: write a simulated descent (stereo pair + 200 Hz IMU + ground truth) as an EuRoC/ASL folder"};
  std::string out, graph_file;
  std::vector<std::string> sets;
  int frames = 0;
  app.add_option("--out,-o", out, "output folder (created)")->required();
  app.add_option("--graph,-g", graph_file, "graph file whose sim section to use (default: built-in)")
      ->check(CLI::ExistingFile);
  app.add_option("--set", sets, "override a key, e.g. --set sim.scene.type=box (repeatable)");
  app.add_option("--frames,-n", frames, "write only the first N frames (0 = all)")->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    const auto cfg = graph_file.empty() ? lz::pipeline::parseGraphConfig("{}", "(built-in)", sets)
                                        : lz::pipeline::loadGraphConfig(graph_file, sets);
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
    // Render in parallel batches, write in order.
    const size_t batch = 16;
    for (size_t b = 0; b < n; b += batch) {
      const size_t e = std::min(n, b + batch);
      std::vector<lz::sim::SimFrame> fr(e - b);
      tbb::parallel_for(b, e, [&](size_t i) { fr[i - b] = sim.renderFrame(i); });
      for (auto& f : fr) {
        writer.writeFrame(f.t_ns, f.left, f.right, f.truth);
        writer.writePose(f.t_ns, f.T_world_cam0.p_world_body, Eigen::Quaterniond(f.T_world_cam0.R_world_body));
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

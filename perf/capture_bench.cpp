// Capture overhead of the aravis source at 1280x720, 30 fps, over real GVSP on loopback:
// two arv-fake-gv-camera-0.8 processes in a private network namespace (needs root), as in the
// camera tests. Prints, for the capture path alone and inside the running pipeline:
//  - CPU per stereo frame of this process (Aravis's stream threads receiving GVSP, the mailbox,
//    conversion to grey, pairing; the fake cameras are other processes and not counted);
//  - latency from the buffer completing on the host (stamped on the stream thread) to the frame
//    being handed to the graph.
// Usage: lz_capture_bench [frames=150] [width=1280] [height=720] [fps=30] [packet_size=0: the camera's]
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "lz/capture/aravis_stereo_source.hpp"
#include "lz/core/time.hpp"
#include "lz/io/calibration_io.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/pipeline/runner.hpp"

extern char** environ;

namespace {

double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

pid_t spawnFake(const std::string& addr, const std::string& serial) {
  std::vector<std::string> args{"arv-fake-gv-camera-0.8", "-i", addr, "-s", serial};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  if (posix_spawn(&pid, "/usr/bin/arv-fake-gv-camera-0.8", &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 150;
  const int width = argc > 2 ? std::atoi(argv[2]) : 1280;
  const int height = argc > 3 ? std::atoi(argv[3]) : 720;
  const double fps = argc > 4 ? std::atof(argv[4]) : 30.0;
  const int packet = argc > 5 ? std::atoi(argv[5]) : 0;
  if (geteuid() != 0 || unshare(CLONE_NEWNET) != 0 || std::system("ip link set lo up && ip addr add 127.0.0.2/8 dev lo") != 0) {
    std::cerr << "lz_capture_bench: needs root for a private network namespace (two fake cameras need two addresses)\n";
    return 0;
  }
  const pid_t l = spawnFake("127.0.0.1", "BENCHL"), r = spawnFake("127.0.0.2", "BENCHR");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  int rc = 0;
  try {
    const std::string dir = (std::filesystem::temp_directory_path() / ("lz_capture_bench_" + std::to_string(getpid()))).string();
    std::filesystem::create_directories(dir);
    // perf/CMakeLists.txt passes no source dir; this file sits in <source>/perf/.
    const std::string src_dir = std::filesystem::path(__FILE__).parent_path().parent_path().string();
    lz::StereoCalibration calib = lz::io::readStereoCalibration(src_dir + "/graphs/calib/fake-gige.yaml");
    calib.image_size = cv::Size(width, height);
    calib.K1(0, 2) = calib.K2(0, 2) = width / 2.0;
    calib.K1(1, 2) = calib.K2(1, 2) = height / 2.0;
    const std::string calib_path = dir + "/calib.yaml";
    lz::io::writeStereoCalibration(calib_path, calib);
    const std::vector<std::string> sets{"source.camera.left_id=Aravis-Fake-BENCHL", "source.camera.right_id=Aravis-Fake-BENCHR",
                                        "source.camera.width=" + std::to_string(width),
                                        "source.camera.height=" + std::to_string(height),
                                        "source.camera.frame_rate=" + std::to_string(fps), "calibration.path=" + calib_path,
                                        "source.max_frames=" + std::to_string(frames), "runtime.stats_period_ms=0",
                                        "outputs.print_config=false", "source.camera.packet_size=" + std::to_string(packet),
                                        // Two fake cameras rendering 1280x720 share the 2 cores with us: allow jitter.
                                        "source.camera.timeout_ms=300"};
    auto cfg = lz::pipeline::loadGraphConfig(src_dir + "/graphs/fake-gige.yaml", sets);

    // 1. The capture path alone: next() in a loop, as the runner's producer thread calls it.
    {
      lz::capture::AravisStereoSource src(cfg.source.camera, calib, cfg.file, false, static_cast<size_t>(frames));
      const int64_t t_start = lz::steadyNowNs();
      src.setLog([&](const std::string& m) { std::fprintf(stderr, "  [%.3f s] %s\n", lz::nsToS(lz::steadyNowNs() - t_start), m.c_str()); });
      lz::capture::SourceEvent ev;
      // Warm up (the first frames size the socket buffers), then measure.
      for (int i = 0; i < 10 && src.next(ev);) i += ev.kind == lz::capture::SourceEvent::Kind::Frame;
      std::vector<double> lat;
      const double cpu0 = cpuSeconds();
      const int64_t t0 = lz::steadyNowNs();
      while (src.next(ev)) {
        if (ev.kind == lz::capture::SourceEvent::Kind::Frame) lat.push_back(lz::nsToMs(lz::steadyNowNs() - ev.t_capture_ns));
      }
      const double wall = lz::nsToS(lz::steadyNowNs() - t0);
      const double cpu = cpuSeconds() - cpu0;
      std::printf("packet size %s\n", packet > 0 ? std::to_string(packet).c_str() : "camera default");
      std::printf("capture only, %dx%d Mono8 at %.0f fps, %zu stereo frames in %.2f s (%.1f fps)\n", width, height, fps,
                  lat.size(), wall, static_cast<double>(lat.size()) / wall);
      std::printf("  CPU per stereo frame: %.3f ms (%.1f %% of one core)\n", 1e3 * cpu / static_cast<double>(lat.size()),
                  100.0 * cpu / wall);
      std::printf("  buffer -> graph entry: p50 %.3f ms, p99 %.3f ms, max %.3f ms\n", pct(lat, 0.5), pct(lat, 0.99),
                  pct(lat, 1.0));
      std::printf("  %s\n", src.statsLine().c_str());
    }
    // 2. Inside the running pipeline (rectify, BM, cloud, grid, homography compete for the 2 cores).
    {
      auto src = lz::pipeline::makeSource(cfg);
      lz::pipeline::PipelineRunner runner(cfg);
      size_t n = 0;
      const double cpu0 = cpuSeconds();
      const auto res = runner.run(*src, [&](const lz::pipeline::DecisionRecord& d) { n += d.seq >= 0; }, nullptr);
      const double cpu = cpuSeconds() - cpu0;
      std::printf("in the pipeline: %zu decisions in %.2f s, whole-process CPU %.1f ms per frame\n", n, res.elapsed_s,
                  1e3 * cpu / static_cast<double>(std::max<size_t>(1, n)));
      std::printf("  buffer -> graph entry: mean %.3f ms, p50 %.3f ms, p99 %.3f ms, max %.3f ms (n %llu)\n", res.entry.mean_ms,
                  res.entry.p50_ms, res.entry.p99_ms, res.entry.max_ms, static_cast<unsigned long long>(res.entry.count));
      std::printf("  %s\n", res.capture.c_str());
    }
    std::filesystem::remove_all(dir);
  } catch (const std::exception& e) {
    std::cerr << "lz_capture_bench: " << e.what() << "\n";
    rc = 1;
  }
  for (pid_t p : {l, r}) {
    if (p > 0) {
      kill(p, SIGKILL);
      waitpid(p, nullptr, 0);
    }
  }
  return rc;
}

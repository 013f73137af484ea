// The Aravis source against two real GigE Vision devices: arv-fake-gv-camera-0.8 processes on
// 127.0.0.1 and 127.0.0.2 in a private network namespace, streaming GVSP over loopback.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "camera_test_support.hpp"
#include "lz/capture/aravis_camera.hpp"
#include "lz/capture/aravis_stereo_source.hpp"
#include "lz/core/time.hpp"
#include "pipeline/test_support.hpp"

namespace lz::test {
namespace {

const std::string kGraph = std::string(LZ_SOURCE_DIR) + "/graphs/fake-gige.yaml";

class TwoFakeCameras : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!haveFakeCameraBinary()) GTEST_SKIP() << "arv-fake-gv-camera-0.8 not installed (Debian package aravis-tools)";
    const std::string why = enterPrivateNetwork();
    if (!why.empty()) GTEST_SKIP() << why;
    ASSERT_TRUE(left.start() && right.start());
    ASSERT_TRUE(left.waitReady()) << "left fake camera did not answer";
    ASSERT_TRUE(right.waitReady()) << "right fake camera did not answer";
  }
  FakeCameraProcess left{"127.0.0.1", "LZLEFT"}, right{"127.0.0.2", "LZRIGHT"};
};

pipeline::GraphConfig fakeGraph(std::vector<std::string> sets = {}) {
  sets.push_back("runtime.stats_period_ms=0");
  sets.push_back("outputs.print_config=false");
  return pipeline::loadGraphConfig(kGraph, sets);
}

TEST_F(TwoFakeCameras, HundredPairsAt640x480And30FpsWithoutFailedBuffers) {
  auto cfg = fakeGraph({"source.max_frames=100"});
  auto src = pipeline::makeSource(cfg);
  auto* cams = dynamic_cast<capture::AravisStereoSource*>(src.get());
  ASSERT_NE(cams, nullptr);
  const lz::test::Run r = runPipeline(cfg, *src);
  const auto st = cams->stats();

  std::vector<int64_t> seqs;
  for (const auto& d : r.decisions) {
    if (d.seq >= 0) seqs.push_back(d.seq);
  }
  // Every paired frame went to the graph; each is decided, in order, or (graph busy) superseded and
  // counted. On 2 idle cores in Release the graph keeps up with 30 fps and decides nearly all of
  // them; with another test beside it on a machine 2-3x slower than usual it decided 45 (stop 22).
  // How many the graph keeps up with is lz-profile's to measure, not this test's: here it must
  // decide some and account for every one.
  EXPECT_EQ(r.offered, 100u);
  EXPECT_EQ(seqs.size() + r.dropped, 100u) << seqs.size() << " decided, " << r.dropped << " dropped, "
                                           << r.deadline_aborts << " deadline aborts";
  EXPECT_GE(seqs.size(), 20u);
  for (size_t i = 1; i < seqs.size(); ++i) EXPECT_GT(seqs[i], seqs[i - 1]);
  EXPECT_GE(st.paired, 100u);
  EXPECT_EQ(st.left.failed, 0u);
  EXPECT_EQ(st.right.failed, 0u);
  EXPECT_EQ(st.left.underruns + st.right.underruns, 0u);
  EXPECT_GE(st.left.completed, 100u);
  EXPECT_GE(st.right.completed, 100u);
  EXPECT_EQ(st.left.bad_images + st.right.bad_images, 0u);
  // A fault here is a camera stalling for more than timeout_ms (100 ms): the fake camera processes
  // share the 2 cores with the pipeline and now and then send a frame late. It must stay rare, and
  // every one must be counted. Seen in CI on the loaded 2-core machine: 0 to 2 in 100 frames (the
  // bound was 1 until stop 18's clean-clone run had 2); a capture path that really loses frames shows
  // failed buffers or underruns above, or runs past the elapsed-time bound below.
  EXPECT_LE(st.faults, 3u);
  EXPECT_EQ(r.result.faults, st.faults);
  // The cameras set the pace: 100 frames at 30 fps take 99 frame periods.
  EXPECT_GT(r.result.elapsed_s, 3.0);
  EXPECT_LT(r.result.elapsed_s, 6.0);
  // Every frame carries its buffer's arrival time; entry latency is what the capture path costs.
  EXPECT_EQ(r.result.entry.count, 100u);
  EXPECT_LT(r.result.entry.p50_ms, 10.0);
  EXPECT_NE(r.result.capture.find("paired"), std::string::npos);
  std::cout << r.result.capture << "\n"
            << "buffer->graph entry: mean " << r.result.entry.mean_ms << " ms, p50 " << r.result.entry.p50_ms << " ms, p99 "
            << r.result.entry.p99_ms << " ms\n";
}

TEST_F(TwoFakeCameras, KillingOneCameraAbortsCameraOnTimeAndDecisionsResumeAfterRestart) {
  auto cfg = fakeGraph();
  const double deadline_ms = cfg.runtime.decision_deadline_ms;
  const double heartbeat_ms = cfg.runtime.heartbeat_ms > 0 ? cfg.runtime.heartbeat_ms : deadline_ms;
  auto src = pipeline::makeSource(cfg);
  auto* cams = dynamic_cast<capture::AravisStereoSource*>(src.get());
  ASSERT_NE(cams, nullptr);

  std::mutex mu;
  std::vector<pipeline::DecisionRecord> recs;
  auto count = [&](auto pred) {
    std::lock_guard<std::mutex> lock(mu);
    return std::count_if(recs.begin(), recs.end(), pred);
  };
  auto waitFor = [&](auto pred, size_t n, double timeout_s) {
    const int64_t end = steadyNowNs() + static_cast<int64_t>(timeout_s * 1e9);
    while (steadyNowNs() < end) {
      if (static_cast<size_t>(count(pred)) >= n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  };
  pipeline::PipelineRunner runner(cfg);
  pipeline::RunResult result;
  std::thread run([&] {
    result = runner.run(*src, [&](const pipeline::DecisionRecord& d) {
      std::lock_guard<std::mutex> lock(mu);
      recs.push_back(d);
    }, nullptr);
  });
  struct Joiner {
    capture::Source& s;
    std::thread& t;
    ~Joiner() {
      s.requestStop();
      if (t.joinable()) t.join();
    }
  } joiner{*src, run};

  auto isFrame = [](const pipeline::DecisionRecord& d) { return d.seq >= 0; };
  auto isCamera = [](const pipeline::DecisionRecord& d) { return d.reason == "camera"; };
  ASSERT_TRUE(waitFor(isFrame, 30, 10.0)) << "no decisions from the cameras";
  // (A camera stalling for longer than timeout_ms before the kill, as a slow sanitizer build may make
  // the fake cameras do, is a brief fault of its own; what matters is what follows the kill.)
  const size_t camera_before = static_cast<size_t>(count(isCamera));

  const int64_t t_kill = steadyNowNs();
  right.kill();
  ASSERT_TRUE(waitFor(isCamera, camera_before + 1, 2.0)) << "no ABORT camera after the right camera died";
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // a real outage, several heartbeats long
  const int64_t t_restart = steadyNowNs();
  ASSERT_TRUE(right.start());
  auto resumed = [&](const pipeline::DecisionRecord& d) { return d.seq >= 0 && d.t_ns > t_restart; };
  ASSERT_TRUE(waitFor(resumed, 1, 5.0)) << "decisions did not resume after the camera came back";
  ASSERT_TRUE(waitFor(resumed, 20, 5.0));
  src->requestStop();
  run.join();

  // Fail-safe on time: the first ABORT camera is out within the decision deadline of the kill.
  const pipeline::DecisionRecord* first_camera = nullptr;
  const pipeline::DecisionRecord* first_resumed = nullptr;
  for (const auto& d : recs) {
    if (!first_camera && isCamera(d) && d.emit_ns >= t_kill) first_camera = &d;
    if (!first_resumed && resumed(d)) first_resumed = &d;
  }
  ASSERT_NE(first_camera, nullptr);
  ASSERT_NE(first_resumed, nullptr);
  const double abort_after_kill_ms = nsToMs(first_camera->emit_ns - t_kill);
  const double resume_after_restart_ms = nsToMs(first_resumed->emit_ns - t_restart);
  std::cout << "ABORT camera " << abort_after_kill_ms << " ms after the kill; decisions resumed "
            << resume_after_restart_ms << " ms after the restart\n"
            << result.capture << "\n";
  EXPECT_EQ(first_camera->decision, Decision::Abort);
  EXPECT_LE(abort_after_kill_ms, deadline_ms);
  // Process start, reconnect attempts every 100 ms, Aravis's open: seconds on a loaded machine.
  EXPECT_LT(resume_after_restart_ms, 5000.0);
  // During the outage: nothing but ABORT, at least one per heartbeat period.
  int64_t prev = first_camera->emit_ns;
  int outage_records = 0;
  for (const auto& d : recs) {
    if (d.emit_ns <= first_camera->emit_ns || d.emit_ns >= first_resumed->emit_ns) continue;
    ++outage_records;
    EXPECT_EQ(d.decision, Decision::Abort) << "seq " << d.seq << " " << d.reason;
    EXPECT_LE(nsToMs(d.emit_ns - prev), heartbeat_ms + 100.0) << "gap in the fail-safe output";
    prev = d.emit_ns;
  }
  EXPECT_GE(outage_records, 3);
  EXPECT_GE(result.faults, 1u);
  EXPECT_GE(result.fault_aborts, 3u);
  const auto st = cams->stats();
  EXPECT_GE(st.right.losses, 1u);
  EXPECT_GE(st.right.connects, 2u);
  EXPECT_EQ(st.left.losses, 0u);
}

// A graph file asking for what the camera cannot do: lz-pipeline exits 2 naming the camera and feature.
TEST_F(TwoFakeCameras, MissingPixelFormatExits2NamingCameraAndFeature) {
  std::string out;
  const int rc = runCommand(binary("lz-pipeline") + " -q --graph " + kGraph + " --frames 5 --set source.camera.pixel_format=Mono12", out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("Aravis-Fake-LZLEFT"), std::string::npos) << out;
  EXPECT_NE(out.find("Mono12"), std::string::npos) << out;
  EXPECT_NE(out.find("source.camera.pixel_format"), std::string::npos) << out;
  EXPECT_NE(out.find("fake-gige.yaml"), std::string::npos) << out;
}

TEST_F(TwoFakeCameras, MissingTriggerLineExits2NamingCameraAndFeature) {
  std::string out;
  const int rc = runCommand(binary("lz-pipeline") + " -q --graph " + kGraph +
                                " --frames 5 --set source.camera.trigger=hardware --set source.camera.trigger_source=Line3",
                            out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("Aravis-Fake-LZLEFT"), std::string::npos) << out;
  EXPECT_NE(out.find("Line3"), std::string::npos) << out;
  EXPECT_NE(out.find("source.camera.trigger_source"), std::string::npos) << out;
}

TEST_F(TwoFakeCameras, UnknownCameraIdExits2NamingTheKey) {
  std::string out;
  const int rc = runCommand(binary("lz-pipeline") + " -q --graph " + kGraph +
                                " --frames 5 --set source.camera.right_id=Aravis-Fake-NOSUCH",
                            out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("source.camera.right_id"), std::string::npos) << out;
  EXPECT_NE(out.find("Aravis-Fake-NOSUCH"), std::string::npos) << out;
}

// One camera's receiver stalled `stall_ms` every 20 good frames, `stalls` times. The notify
// callback runs on Aravis's stream thread, so sleeping in it stalls the receiver exactly as a
// starved thread would: packets pile up in the socket buffer until it is full.
struct Stalled {
  capture::CameraCounters counters;
  int stalls = 0;
  int64_t buffer_bytes = 0, cap_bytes = 0;
};
Stalled stallReceiver(capture::CameraSettings s, int buffer_frames, double stall_ms, int stalls) {
  s.socket_buffer_frames = buffer_frames;
  capture::AravisCamera cam("left", s.left_id, s, kGraph);
  std::atomic<int> good{0}, done{0};
  cam.setNotify([&] {
    const int k = ++good;
    if (k % 20 == 10 && done.load() < stalls) {
      std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(stall_ms));
      ++done;
    }
  });
  cam.open();
  const int64_t end = steadyNowNs() + msToNs(15000);
  capture::CameraImage img;
  while (steadyNowNs() < end && good.load() < 20 * stalls + 10) {
    cam.take(img);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return {cam.counters(), done.load(), cam.socketBufferBytes(), cam.socketBufferCapBytes()};
}

TEST_F(TwoFakeCameras, ReceiveThreadStallsOf120MsLoseNoPacketsWithTheDefaultBuffer) {
  const auto cfg = fakeGraph();
  // The default (8 frames at 640x480, 2.3 MiB) holds 120 ms of the 30 fps stream: 3.6 frames.
  const Stalled def = stallReceiver(cfg.source.camera, cfg.source.camera.socket_buffer_frames, 120, 3);
  if (def.cap_bytes > 0 && def.cap_bytes < def.buffer_bytes) {
    GTEST_SKIP() << "net.core.rmem_max " << def.cap_bytes << " is below the default receive buffer " << def.buffer_bytes;
  }
  EXPECT_EQ(cfg.source.camera.socket_buffer_frames, 8);
  EXPECT_EQ(def.stalls, 3);
  EXPECT_EQ(def.counters.failed, 0u) << def.counters.missing_packets << " packets missing";
  EXPECT_GE(def.counters.completed, 70u);
  // The same stalls with one frame of buffer lose packets: the stall is real, and the buffer is
  // what carries the stream through it.
  const Stalled one = stallReceiver(cfg.source.camera, 1, 120, 3);
  EXPECT_EQ(one.stalls, 3);
  EXPECT_GE(one.counters.failed, 1u);
  EXPECT_GT(one.counters.missing_packets, 0u);
  std::cout << "8-frame buffer: failed " << def.counters.failed << " missing_pkts " << def.counters.missing_packets
            << "; 1-frame buffer: failed " << one.counters.failed << " missing_pkts " << one.counters.missing_packets << "\n";
}

TEST_F(TwoFakeCameras, ReceiveBufferOverTheKernelCapIsAWarningInTheSourceLine) {
  auto src = pipeline::makeSource(fakeGraph());
  auto* cams = dynamic_cast<capture::AravisStereoSource*>(src.get());
  ASSERT_NE(cams, nullptr);
  const std::string ok = src->describe();
  EXPECT_NE(ok.find("receive buffer 8 frames (2.3 MiB)"), std::string::npos) << ok;
  EXPECT_EQ(ok.find("WARNING"), std::string::npos) << ok;
  src.reset();
  // 64 frames at 640x480 are 19.7 MB, over this machine's cap (4 MiB here; Debian's default is 208 KiB).
  auto big = pipeline::makeSource(fakeGraph({"source.camera.socket_buffer_frames=64"}));
  const std::string d = big->describe();
  EXPECT_NE(d.find("WARNING: left camera 'Aravis-Fake-LZLEFT': receive buffer capped"), std::string::npos) << d;
  EXPECT_NE(d.find("WARNING: right camera"), std::string::npos) << d;
  EXPECT_NE(d.find("sysctl -w net.core.rmem_max=19660800"), std::string::npos) << d;
}

TEST_F(TwoFakeCameras, ListCamerasShowsBoth) {
  std::string out;
  const int rc = runCommand(binary("lz-pipeline") + " --list-cameras", out);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("Aravis-Fake-LZLEFT"), std::string::npos) << out;
  EXPECT_NE(out.find("Aravis-Fake-LZRIGHT"), std::string::npos) << out;
  EXPECT_NE(out.find("127.0.0.2"), std::string::npos) << out;
  EXPECT_NE(out.find("GigEVision"), std::string::npos) << out;
}

}  // namespace
}  // namespace lz::test

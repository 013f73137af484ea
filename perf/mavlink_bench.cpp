// The MAVLink endpoint's decode rate on one core (issue 10).
//  - BM_ParseHighresImu: the v2 parser alone on a stream of HIGHRES_IMU frames (the 200 Hz IMU
//    feed) with 10% garbage bytes in between, fed in 512-byte reads as from a socket.
//  - BM_ParseAndDecodeHighresImu: the same, each frame decoded into its typed message.
//  - BM_EndpointOverUdp: the whole receive path of the autopilot link (socket, parser, decode, the
//    IMU sample mapped into the graph's axes and time) on its own thread, one frame per datagram as
//    PX4 sends them, from a sender on the other core. Reports the frames it decoded per second of
//    wall time and those lost (UDP drops what the receiver cannot take).
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>
#include <thread>
#include <vector>

#include "lz/core/time.hpp"
#include "lz/mavlink/frame.hpp"
#include "lz/mavlink/messages.hpp"
#include "lz/pipeline/autopilot_link.hpp"

namespace {

std::vector<uint8_t> imuStream(int frames, bool garbage) {
  std::mt19937 rng(1);
  std::vector<uint8_t> stream;
  for (int i = 0; i < frames; ++i) {
    std::vector<uint8_t> payload(63);
    for (auto& b : payload) b = static_cast<uint8_t>(rng());
    const auto f = lz::mavlink::encodeFrame(105, payload.data(), payload.size(), static_cast<uint8_t>(i), 1, 1);
    stream.insert(stream.end(), f.begin(), f.end());
    if (garbage) {
      for (int k = 0; k < 8; ++k) stream.push_back(static_cast<uint8_t>(rng()));
    }
  }
  return stream;
}

template <bool kDecode>
void parseBench(benchmark::State& st) {
  const std::vector<uint8_t> stream = imuStream(10000, true);
  uint64_t decoded = 0;
  double sum = 0;
  for (auto _ : st) {
    lz::mavlink::Parser p;
    for (size_t i = 0; i < stream.size(); i += 512) {
      p.feed(stream.data() + i, std::min<size_t>(512, stream.size() - i), [&](const lz::mavlink::Frame& f) {
        if constexpr (kDecode) {
          lz::mavlink::HighresImu m;
          if (lz::mavlink::decode(f, m)) sum += m.xacc;
        } else {
          benchmark::DoNotOptimize(f.payload.data());
        }
        ++decoded;
      });
    }
  }
  benchmark::DoNotOptimize(sum);
  st.counters["msgs_per_s"] = benchmark::Counter(static_cast<double>(decoded), benchmark::Counter::kIsRate);
  st.counters["MB_per_s"] = benchmark::Counter(static_cast<double>(stream.size()) * static_cast<double>(st.iterations()) / 1e6,
                                               benchmark::Counter::kIsRate);
}
void BM_ParseHighresImu(benchmark::State& st) { parseBench<false>(st); }
void BM_ParseAndDecodeHighresImu(benchmark::State& st) { parseBench<true>(st); }
BENCHMARK(BM_ParseHighresImu)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParseAndDecodeHighresImu)->Unit(benchmark::kMillisecond);

void BM_EndpointOverUdp(benchmark::State& st) {
  lz::pipeline::MavlinkConfig cfg;
  cfg.enabled = true;
  cfg.endpoint = "udpin:127.0.0.1:0";
  cfg.imu = "highres_imu";
  cfg.heartbeat_period_ms = 60000;
  lz::pipeline::AutopilotLink link(cfg, "bench", false);
  uint64_t samples = 0;
  lz::pipeline::AutopilotLink::Hooks hooks;
  hooks.imu = [&](const lz::ImuSample& s) { samples += s.t_ns != 0; };  // the receive thread alone
  link.start(hooks);
  const std::string d = link.describe();
  const int port = std::stoi(d.substr(d.find("local port ") + 11));
  auto out = lz::mavlink::openTransport("udpout:127.0.0.1:" + std::to_string(port));
  const int kFrames = 200000;
  std::vector<std::vector<uint8_t>> frames;
  for (int i = 0; i < 1000; ++i) {
    lz::mavlink::HighresImu m;
    m.time_usec = static_cast<uint64_t>(i + 1) * 5000;
    m.xacc = 0.1f * static_cast<float>(i % 10);
    m.zacc = -9.81f;
    m.xgyro = 0.01f;
    m.fields_updated = 0x3f;
    frames.push_back(lz::mavlink::frameOf(m, static_cast<uint8_t>(i), 1, 1));
  }
  uint64_t sent = 0, got = 0;
  double wall_s = 0;
  for (auto _ : st) {
    const uint64_t before = link.framesReceived();
    const int64_t t0 = lz::steadyNowNs();
    for (int i = 0; i < kFrames; ++i) {
      const auto& f = frames[static_cast<size_t>(i) % frames.size()];
      sent += out->send(f.data(), f.size());
    }
    // Until the receiver has drained what arrived (no growth for 50 ms).
    uint64_t last = link.framesReceived(), stable_since = static_cast<uint64_t>(lz::steadyNowNs());
    while (static_cast<uint64_t>(lz::steadyNowNs()) - stable_since < 50'000'000) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      const uint64_t now = link.framesReceived();
      if (now != last) {
        last = now;
        stable_since = static_cast<uint64_t>(lz::steadyNowNs());
      }
    }
    const uint64_t n = last - before;
    got += n;
    wall_s += lz::nsToS(static_cast<int64_t>(stable_since) - t0);
  }
  link.stop();
  st.counters["decoded_per_s"] = static_cast<double>(got) / wall_s;
  st.counters["lost_fraction"] = sent > 0 ? 1.0 - static_cast<double>(got) / static_cast<double>(sent) : 0.0;
  st.counters["imu_samples"] = static_cast<double>(samples);
}
BENCHMARK(BM_EndpointOverUdp)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

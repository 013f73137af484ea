// The MAVLink v2 parser's decode rate on one core (issue 10): a stream of HIGHRES_IMU frames (the
// 200 Hz IMU feed) with 10% garbage bytes in between, fed in 512-byte reads as from a UDP socket.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "lz/mavlink/frame.hpp"

namespace {

void BM_ParseHighresImu(benchmark::State& st) {
  std::mt19937 rng(1);
  std::vector<uint8_t> stream;
  const int frames = 10000;
  for (int i = 0; i < frames; ++i) {
    std::vector<uint8_t> payload(63);
    for (auto& b : payload) b = static_cast<uint8_t>(rng());
    const auto f = lz::mavlink::encodeFrame(105, payload.data(), payload.size(), static_cast<uint8_t>(i), 1, 1);
    stream.insert(stream.end(), f.begin(), f.end());
    for (int k = 0; k < 8; ++k) stream.push_back(static_cast<uint8_t>(rng()));
  }
  uint64_t decoded = 0;
  for (auto _ : st) {
    lz::mavlink::Parser p;
    for (size_t i = 0; i < stream.size(); i += 512) {
      p.feed(stream.data() + i, std::min<size_t>(512, stream.size() - i), [&](const lz::mavlink::Frame& f) {
        benchmark::DoNotOptimize(f.payload.data());
        ++decoded;
      });
    }
  }
  st.counters["msgs_per_s"] = benchmark::Counter(static_cast<double>(decoded), benchmark::Counter::kIsRate);
  st.counters["MB_per_s"] = benchmark::Counter(static_cast<double>(stream.size()) * static_cast<double>(st.iterations()) / 1e6,
                                               benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseHighresImu)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// Linked into the test executables that run the graph: OpenCV's parallel loops run on the backend
// lz-pipeline uses (runtime.opencv_parallel's default, "arena"), set before main as the apps set it
// before any other thread. Each test runs in its own process (gtest_discover_tests), so a test that
// switches the backend changes only itself. Under TSan it also keeps OpenCV's own oneTBB loops
// (inlined into the uninstrumented libopencv_core, so TSan cannot see their waits) off the graph.
#include "lz/pipeline/graph_config.hpp"
#include "lz/pipeline/opencv_parallel_backend.hpp"

namespace {
[[maybe_unused]] const bool kProductBackend = lz::pipeline::useOpenCvParallelBackend(lz::pipeline::RuntimeConfig{}.opencv_parallel);
}  // namespace

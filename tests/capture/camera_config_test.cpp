// Graph-file checks for the camera sources: every shipped camera graph loads, and bad camera
// sections are InputErrors naming the file and the key (lz-pipeline exits 2). No camera needed.
#include <gtest/gtest.h>

#include "lz/core/error.hpp"
#include "lz/io/kalibr.hpp"
#include "pipeline/test_support.hpp"

namespace lz::test {
namespace {

const std::string kGraphs = std::string(LZ_SOURCE_DIR) + "/graphs/";

std::string fieldOf(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    pipeline::parseGraphConfig(yaml, kGraphs + "x.yaml", sets);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), kGraphs + "x.yaml");
    return e.field();
  }
  return "(no error)";
}

TEST(CameraGraphs, ShippedCameraGraphsLoad) {
  for (const char* name : {"fake-gige.yaml", "gige-stereo-mono8.yaml", "usb3-stereo.yaml", "zed-720p.yaml"}) {
    SCOPED_TRACE(name);
    const auto cfg = pipeline::loadGraphConfig(kGraphs + name);
    EXPECT_FALSE(cfg.calibration.path.empty());
    EXPECT_TRUE(std::filesystem::is_regular_file(cfg.calibration.path));
    const auto calib = io::readAnyStereoCalibration(cfg.calibration.path);
    if (cfg.source.type == "aravis") {
      EXPECT_FALSE(cfg.source.camera.left_id.empty());
      EXPECT_NE(cfg.source.camera.left_id, cfg.source.camera.right_id);
      EXPECT_EQ(cv::Size(cfg.source.camera.width, cfg.source.camera.height), calib.image_size);
    } else {
      EXPECT_EQ(cfg.source.type, "side_by_side");
      EXPECT_EQ(cv::Size(cfg.source.uvc.width / 2, cfg.source.uvc.height), calib.image_size);
    }
  }
}

TEST(CameraGraphs, BadCameraSectionsNameTheKey) {
  const std::string base = "source: {type: aravis, camera: {left_id: A, right_id: B}}\n"
                           "calibration: {path: calib/fake-gige.yaml}\n";
  EXPECT_EQ(fieldOf(base), "(no error)");
  EXPECT_EQ(fieldOf(base, {"source.camera.exposure=5"}), "source.camera.exposure");
  EXPECT_EQ(fieldOf(base, {"source.camera.pairing=nearest"}), "source.camera.pairing");
  EXPECT_EQ(fieldOf(base, {"source.camera.pixel_format=RGB8"}), "source.camera.pixel_format");
  EXPECT_EQ(fieldOf(base, {"source.camera.trigger=software"}), "source.camera.frame_rate");
  EXPECT_EQ(fieldOf(base, {"source.camera.timeout_ms=0"}), "source.camera.timeout_ms");
  EXPECT_EQ(fieldOf(base, {"source.camera.buffers=1"}), "source.camera.buffers");
  EXPECT_EQ(fieldOf(base, {"source.camera.right_id=\"\""}), "source.camera.right_id");
  EXPECT_EQ(fieldOf("source: {type: aravis, camera: {left_id: A, right_id: B}}"), "calibration.path");
  EXPECT_EQ(fieldOf("source: {type: side_by_side}\ncalibration: {path: calib/zed-720p.yaml}"), "source.path");
  EXPECT_EQ(fieldOf("source: {type: side_by_side, path: nosuch.avi}\ncalibration: {path: calib/zed-720p.yaml}"), "source.path");
  EXPECT_EQ(fieldOf("source: {type: side_by_side, uvc: {device: '0', fps: -1}}\ncalibration: {path: calib/zed-720p.yaml}"),
            "source.uvc.fps");
}

TEST(CameraGraphs, LzPipelineExits2OnABadCameraKey) {
  std::string out;
  const int rc = runCommand(binary("lz-pipeline") + " -q --graph " + kGraphs + "fake-gige.yaml --set source.camera.gian=3", out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("fake-gige.yaml"), std::string::npos) << out;
  EXPECT_NE(out.find("source.camera.gian"), std::string::npos) << out;
}

TEST(CameraGraphs, PrintConfigDocumentsCameraKeys) {
  std::string out;
  const int rc = runCommand(binary("lz-pipeline") + " --print-config --graph " + kGraphs + "gige-stereo-mono8.yaml", out);
  EXPECT_EQ(rc, 0) << out;
  for (const char* key : {"left_id:", "trigger_source:", "pair_tolerance_ms:", "timeout_ms:", "packet_size:"}) {
    EXPECT_NE(out.find(key), std::string::npos) << key;
  }
  EXPECT_NE(out.find("Line1"), std::string::npos);
}

}  // namespace
}  // namespace lz::test

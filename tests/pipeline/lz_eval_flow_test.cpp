// Runs the real `lz-eval flow` on an image folder and a video written here, and on bad input.
// The pipeline tests do not link opencv_videoio, so the video is written by hand: a Motion-JPEG AVI
// (RIFF, one MJPG stream, idx1 index) with frames from cv::imencode, as cv::VideoWriter writes it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "test_support.hpp"

namespace {

using lz::test::binary;
using lz::test::runCommand;
using lz::test::TempDir;

/// Frame k: a 320x240 window of the Aloe image drifting 1.5 px right and 1 px down a frame (a rigid
/// plane under a translating camera).
cv::Mat aloeFrame(int k, bool colour) {
  static const cv::Mat base = cv::imread(std::string(LZ_OPENCV_DATA_DIR) + "/aloeL.jpg", cv::IMREAD_COLOR);
  const cv::Matx23d M(1, 0, 400 + 1.5 * k, 0, 1, 400 + 1.0 * k);
  cv::Mat out;
  cv::warpAffine(base, out, M, cv::Size(320, 240), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP);
  if (!colour) cv::cvtColor(out, out, cv::COLOR_BGR2GRAY);
  return out;
}

/// Writes a Motion-JPEG AVI of BGR frames at fps; returns false if a frame fails to encode.
bool writeMjpegAvi(const std::string& path, const std::vector<cv::Mat>& frames, int fps) {
  std::vector<std::vector<uchar>> jpegs;
  for (const auto& f : frames) {
    std::vector<uchar> buf;
    if (!cv::imencode(".jpg", f, buf, {cv::IMWRITE_JPEG_QUALITY, 95})) return false;
    if (buf.size() % 2) buf.push_back(0);  // chunks are word-aligned
    jpegs.push_back(std::move(buf));
  }
  const uint32_t w = static_cast<uint32_t>(frames.at(0).cols), h = static_cast<uint32_t>(frames.at(0).rows);
  const uint32_t n = static_cast<uint32_t>(frames.size());
  std::string out;
  auto u32 = [&out](uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  auto u16 = [&out](uint16_t v) {
    out.push_back(static_cast<char>(v & 0xff));
    out.push_back(static_cast<char>(v >> 8));
  };
  auto cc = [&out](const char* f) { out.append(f, 4); };
  auto patch = [&out](size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) out[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
  };
  uint32_t max_chunk = 0;
  for (const auto& j : jpegs) max_chunk = std::max(max_chunk, static_cast<uint32_t>(j.size()));

  cc("RIFF");
  const size_t riff_size = out.size();
  u32(0);
  cc("AVI ");
  cc("LIST");
  u32(4 + 8 + 56 + 8 + 4 + 8 + 56 + 8 + 40);
  cc("hdrl");
  cc("avih");
  u32(56);
  u32(1000000u / static_cast<uint32_t>(fps));  // microseconds per frame
  u32(max_chunk * static_cast<uint32_t>(fps));
  u32(0);
  u32(0x10);  // AVIF_HASINDEX
  u32(n);
  u32(0);
  u32(1);  // streams
  u32(max_chunk);
  u32(w);
  u32(h);
  for (int i = 0; i < 4; ++i) u32(0);
  cc("LIST");
  u32(4 + 8 + 56 + 8 + 40);
  cc("strl");
  cc("strh");
  u32(56);
  cc("vids");
  cc("MJPG");
  u32(0);
  u16(0);
  u16(0);
  u32(0);
  u32(1);                           // scale
  u32(static_cast<uint32_t>(fps));  // rate: fps = rate / scale
  u32(0);
  u32(n);
  u32(max_chunk);
  u32(0xffffffffu);  // quality: default
  u32(0);
  u16(0);
  u16(0);
  u16(static_cast<uint16_t>(w));
  u16(static_cast<uint16_t>(h));
  cc("strf");
  u32(40);
  u32(40);
  u32(w);
  u32(h);
  u16(1);
  u16(24);
  cc("MJPG");
  u32(w * h * 3);
  for (int i = 0; i < 4; ++i) u32(0);
  cc("LIST");
  const size_t movi_size = out.size();
  u32(0);
  const size_t movi = out.size();
  cc("movi");
  std::vector<std::pair<uint32_t, uint32_t>> index;
  for (const auto& j : jpegs) {
    index.emplace_back(static_cast<uint32_t>(out.size() - movi), static_cast<uint32_t>(j.size()));
    cc("00dc");
    u32(static_cast<uint32_t>(j.size()));
    out.append(reinterpret_cast<const char*>(j.data()), j.size());
  }
  patch(movi_size, static_cast<uint32_t>(out.size() - movi));
  cc("idx1");
  u32(16 * n);
  for (const auto& [off, size] : index) {
    cc("00dc");
    u32(0x10);  // AVIIF_KEYFRAME
    u32(off);
    u32(size);
  }
  patch(riff_size, static_cast<uint32_t>(out.size() - 8));
  std::ofstream f(path, std::ios::binary);
  f.write(out.data(), static_cast<std::streamsize>(out.size()));
  return static_cast<bool>(f);
}

struct Row {
  int frame = -1;
  std::string e, e_filtered;
  double tracked_fraction = NAN;
};

/// Splits the command's output into CSV rows (lines starting with a digit) after the header.
std::vector<Row> parseCsv(const std::string& out, bool& header_seen) {
  std::istringstream in(out);
  std::string line;
  std::vector<Row> rows;
  header_seen = false;
  while (std::getline(in, line)) {
    if (line == "frame,e,e_filtered,tracked_fraction") {
      header_seen = true;
      continue;
    }
    if (!header_seen || line.empty() || !std::isdigit(static_cast<unsigned char>(line[0]))) continue;
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    if (line.back() == ',') f.push_back("");
    EXPECT_EQ(f.size(), 4u) << line;
    if (f.size() != 4) continue;
    Row r;
    r.frame = std::stoi(f[0]);
    r.e = f[1];
    r.e_filtered = f[2];
    r.tracked_fraction = std::stod(f[3]);
    rows.push_back(r);
  }
  return rows;
}

void checkRows(const std::vector<Row>& rows, size_t frames, double max_e) {
  ASSERT_EQ(rows.size(), frames);
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].frame, static_cast<int>(i));
    EXPECT_GE(rows[i].tracked_fraction, 0.0);
    EXPECT_LE(rows[i].tracked_fraction, 1.0);
    if (i == 0) {
      EXPECT_TRUE(rows[i].e.empty()) << "first frame has no fit";
      EXPECT_TRUE(rows[i].e_filtered.empty());
      continue;
    }
    ASSERT_FALSE(rows[i].e.empty()) << "frame " << i;
    const double e = std::stod(rows[i].e), ef = std::stod(rows[i].e_filtered);
    EXPECT_TRUE(std::isfinite(e) && std::isfinite(ef)) << i;
    EXPECT_GE(e, 0.0);
    EXPECT_LT(e, max_e) << "frame " << i;
    EXPECT_GT(rows[i].tracked_fraction, 0.8) << "frame " << i;
  }
}

TEST(LzEvalFlow, ImageFolderGivesOneRowPerFrame) {
  TempDir tmp("flow_images");
  const int n = 6;
  for (int k = 0; k < n; ++k) {
    // Names sort in frame order; mixed extensions are all read.
    const std::string name = cv::format("img_%02d.%s", k, k % 2 ? "png" : "pgm");
    ASSERT_TRUE(cv::imwrite((tmp.path / name).string(), aloeFrame(k, false)));
  }
  std::ofstream(tmp.path / "notes.txt") << "not an image\n";
  std::string out;
  const int rc = runCommand(binary("lz-eval") + " flow --images " + tmp.path.string() + " --step 16", out);
  ASSERT_EQ(rc, 0) << out;
  bool header = false;
  const auto rows = parseCsv(out, header);
  EXPECT_TRUE(header) << out;
  checkRows(rows, n, 0.3);
}

TEST(LzEvalFlow, VideoGivesOneRowPerFrame) {
  TempDir tmp("flow_video");
  const std::string path = (tmp.path / "clip.avi").string();
  const int n = 8;
  std::vector<cv::Mat> frames;
  for (int k = 0; k < n; ++k) frames.push_back(aloeFrame(k, true));
  ASSERT_TRUE(writeMjpegAvi(path, frames, 25)) << path;
  std::string out;
  const int rc = runCommand(binary("lz-eval") + " flow --video " + path + " --fit ransac --cutoff-hz 3", out);
  ASSERT_EQ(rc, 0) << out;
  bool header = false;
  const auto rows = parseCsv(out, header);
  EXPECT_TRUE(header) << out;
  checkRows(rows, n, 0.5);  // MJPEG compression adds a little tracking noise
  EXPECT_NE(out.find("25 fps"), std::string::npos) << "timestamps from the video's rate: " << out;
}

TEST(LzEvalFlow, BadInputExitsTwoNamingThePath) {
  std::string out;
  EXPECT_EQ(runCommand(binary("lz-eval") + " flow --images /nonexistent/lz_frames", out), 2);
  EXPECT_NE(out.find("/nonexistent/lz_frames"), std::string::npos) << out;
  EXPECT_EQ(runCommand(binary("lz-eval") + " flow --video /nonexistent/lz_clip.avi", out), 2);
  EXPECT_NE(out.find("/nonexistent/lz_clip.avi"), std::string::npos) << out;

  TempDir tmp("flow_bad");
  EXPECT_EQ(runCommand(binary("lz-eval") + " flow --images " + tmp.path.string(), out), 2);  // empty folder
  EXPECT_NE(out.find(tmp.path.string()), std::string::npos) << out;
  EXPECT_NE(out.find("at least one image"), std::string::npos) << out;

  const std::string junk_video = (tmp.path / "junk.avi").string();
  std::ofstream(junk_video) << "definitely not a video";
  EXPECT_EQ(runCommand(binary("lz-eval") + " flow --video " + junk_video, out), 2);
  EXPECT_NE(out.find(junk_video), std::string::npos) << out;

  // An undecodable image is named.
  ASSERT_TRUE(cv::imwrite((tmp.path / "a.png").string(), aloeFrame(0, false)));
  std::ofstream(tmp.path / "b.png") << "truncated";
  EXPECT_EQ(runCommand(binary("lz-eval") + " flow --images " + tmp.path.string(), out), 2);
  EXPECT_NE(out.find((tmp.path / "b.png").string()), std::string::npos) << out;

  // Exactly one source.
  EXPECT_EQ(runCommand(binary("lz-eval") + " flow", out), 2);
  EXPECT_EQ(runCommand(binary("lz-eval") + " flow --images " + tmp.path.string() + " --video " + junk_video, out), 2);
  EXPECT_EQ(runCommand(binary("lz-eval") + " flow --images " + tmp.path.string() + " --step 1", out), 2);
  EXPECT_NE(out.find("--step"), std::string::npos) << out;
}

}  // namespace

namespace {

TEST(LzEvalFlow, PlotDrawsTheSeries) {
  TempDir tmp("flow_plot"), plots("flow_plot_out");
  for (int k = 0; k < 8; ++k) {
    ASSERT_TRUE(cv::imwrite((tmp.path / cv::format("f_%02d.png", k)).string(), aloeFrame(k, false)));
  }
  const std::string png = (plots.path / "e.png").string();
  std::string out;
  ASSERT_EQ(runCommand(binary("lz-eval") + " flow --images " + tmp.path.string() + " --plot " + png, out), 0) << out;
  const cv::Mat img = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << out;
  EXPECT_EQ(img.cols, 1000);
  // The filtered series is drawn in blue (BGR 200, 80, 0) and the threshold in red.
  cv::Mat blue, red;
  cv::inRange(img, cv::Scalar(150, 40, 0), cv::Scalar(255, 120, 60), blue);
  cv::inRange(img, cv::Scalar(0, 0, 180), cv::Scalar(60, 60, 255), red);
  EXPECT_GT(cv::countNonZero(blue), 200);
  EXPECT_GT(cv::countNonZero(red), 200);
  EXPECT_EQ(runCommand(binary("lz-eval") + " flow --images " + tmp.path.string() + " --plot /nonexistent/dir/e.png", out),
            2);
  EXPECT_NE(out.find("/nonexistent/dir/e.png"), std::string::npos) << out;
}

}  // namespace

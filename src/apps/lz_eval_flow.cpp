// lz-eval flow --video FILE | --images DIR [--step 20] [--fit least_squares|ransac] [--cutoff-hz F] [--fps F]
//              [--plot out.png [--threshold PX]]
// runs the monocular homography cue (lz::mono::HomographyCue) on every frame and prints CSV on stdout:
//   frame,e,e_filtered,tracked_fraction
// one row per frame, the first included. e and e_filtered (pixels) are empty on a frame without a
// valid fit (the first frame, too few tracked points, a degenerate fit); the reason goes to stderr.
// A summary line goes to stderr at the end. --plot draws e and e_filtered over time (PNG).
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/io/image_list.hpp"
#include "lz/mono/homography_cue.hpp"
#include "lz/io/image_file.hpp"
#include "lz_eval_commands.hpp"

namespace lz::apps {

namespace {

struct FlowOptions {
  std::string video_path, images_dir;
  int step = 20;
  std::string fit = "least_squares";
  double cutoff_hz = mono::HomographyCueConfig{}.lowpass_cutoff_hz;
  double fps = 0.0;  // 0 = not given
  std::string plot_path;
  double threshold_px = 1.5;  // drawn on the plot (the fusion default, fusion.mono_max_error_px)
};

const std::vector<std::string>& imageExtensions() {
  static const std::vector<std::string> ext = {".png", ".jpg", ".jpeg", ".bmp", ".pgm", ".ppm", ".tif", ".tiff"};
  return ext;
}

std::vector<std::string> listImages(const std::string& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw InputError(dir, "--images", "an existing folder of images");
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    const auto& known = imageExtensions();
    if (std::find(known.begin(), known.end(), ext) != known.end()) files.push_back(entry.path().string());
  }
  if (files.empty()) {
    throw InputError(dir, "--images",
                     "a folder with at least one image file (png, jpg, jpeg, bmp, pgm, ppm, tif, tiff)");
  }
  std::sort(files.begin(), files.end());
  return files;
}

cv::Mat toGrey(const cv::Mat& frame) {
  if (frame.channels() == 1 && frame.depth() == CV_8U) return frame;
  cv::Mat grey;
  if (frame.channels() == 3) {
    cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  } else if (frame.channels() == 4) {
    cv::cvtColor(frame, grey, cv::COLOR_BGRA2GRAY);
  } else {
    grey = frame;
  }
  if (grey.depth() != CV_8U) {
    const double scale = grey.depth() == CV_16U ? 1.0 / 256.0 : 1.0;
    grey.convertTo(grey, CV_8U, scale);
  }
  return grey;
}

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string(); }

struct Summary {
  size_t frames = 0, valid = 0;
  double sum_e = 0, max_e = 0;
  std::vector<double> e, e_filtered;  // per frame, NaN without a fit (for --plot)
};

/// e (grey) and e_filtered (blue) against the frame index, with the threshold (red, dashed).
void writePlot(const std::string& path, const Summary& s, double threshold_px) {
  const int W = 1000, H = 420, L = 60, R = 20, T = 20, B = 40;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double ymax = threshold_px * 1.5;
  for (const double v : s.e) {
    if (std::isfinite(v)) ymax = std::max(ymax, v);
  }
  ymax *= 1.05;
  const size_t n = std::max<size_t>(s.e.size(), 2);
  auto X = [&](size_t i) { return L + static_cast<int>(std::lround(double(i) * (W - L - R) / double(n - 1))); };
  auto Y = [&](double v) { return H - B - static_cast<int>(std::lround(v / ymax * (H - T - B))); };
  cv::rectangle(img, cv::Point(L, T), cv::Point(W - R, H - B), cv::Scalar(0, 0, 0), 1);
  for (int k = 0; k <= 4; ++k) {
    const double v = ymax * k / 4;
    cv::line(img, cv::Point(L - 4, Y(v)), cv::Point(L, Y(v)), cv::Scalar(0, 0, 0), 1);
    cv::putText(img, fmt::format("{:.2f}", v), cv::Point(4, Y(v) + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1);
  }
  cv::putText(img, fmt::format("frame (0..{})", s.e.size() ? s.e.size() - 1 : 0), cv::Point(W / 2 - 40, H - 12),
              cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1);
  cv::putText(img, "e px (grey), e_filtered (blue), threshold (red)", cv::Point(L + 8, T + 16),
              cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1);
  for (int x = L; x < W - R; x += 12) {
    cv::line(img, cv::Point(x, Y(threshold_px)), cv::Point(x + 6, Y(threshold_px)), cv::Scalar(0, 0, 220), 1);
  }
  auto series = [&](const std::vector<double>& v, const cv::Scalar& colour, int thick) {
    for (size_t i = 1; i < v.size(); ++i) {
      if (std::isfinite(v[i - 1]) && std::isfinite(v[i])) {
        cv::line(img, cv::Point(X(i - 1), Y(v[i - 1])), cv::Point(X(i), Y(v[i])), colour, thick, cv::LINE_AA);
      }
    }
  };
  series(s.e, cv::Scalar(150, 150, 150), 1);
  series(s.e_filtered, cv::Scalar(200, 80, 0), 2);
  bool ok = false;
  try {
    ok = lz::io::writeImage(path, img);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw InputError(path, "--plot", "a writable PNG path");
}

void emit(const mono::HomographyResult& r, size_t frame, Summary& s) {
  std::cout << frame << ',' << num(r.e_px) << ',' << num(r.e_filtered_px) << ','
            << fmt::format("{:.6g}", r.tracked_fraction) << '\n';
  ++s.frames;
  s.e.push_back(r.valid ? r.e_px : std::nan(""));
  s.e_filtered.push_back(r.valid ? r.e_filtered_px : std::nan(""));
  if (r.valid) {
    ++s.valid;
    s.sum_e += r.e_px;
    s.max_e = std::max(s.max_e, r.e_px);
  } else if (frame > 0) {
    std::cerr << fmt::format("lz-eval flow: frame {}: no fit: {}\n", frame, r.reason);
  }
}

int64_t frameTimeNs(size_t i, double fps) {
  return static_cast<int64_t>(std::llround(static_cast<double>(i) * 1e9 / fps));
}

int runFlow(const FlowOptions& o) {
  mono::HomographyCueConfig cfg;
  cfg.grid_step_px = o.step;
  cfg.fit = o.fit;
  cfg.lowpass_cutoff_hz = o.cutoff_hz;
  try {
    mono::validateHomographyCueConfig(cfg);
  } catch (const InputError& e) {  // name the option, not the config key
    const std::string opt = e.field() == "mono.grid_step_px"        ? "--step"
                            : e.field() == "mono.lowpass_cutoff_hz" ? "--cutoff-hz"
                            : e.field() == "mono.fit"               ? "--fit"
                                                                    : e.field();
    throw InputError("command line", opt, e.expected());
  }
  if (o.fps != 0.0 && !(o.fps > 0.0 && o.fps <= 1e6))
    throw InputError("command line", "--fps", "a rate in (0, 1e6] Hz");

  mono::HomographyCue cue(cfg);
  Summary s;
  double fps = o.fps > 0.0 ? o.fps : 20.0;
  std::string source;

  if (!o.images_dir.empty()) {
    const std::vector<std::string> files = listImages(o.images_dir);
    source = fmt::format("{} ({} images)", o.images_dir, files.size());
    std::cout << "frame,e,e_filtered,tracked_fraction\n";
    cv::Size size;
    for (size_t i = 0; i < files.size(); ++i) {
      const cv::Mat grey = io::readGrayImage(files[i]);  // throws InputError(path, "file", ...)
      if (i == 0) size = grey.size();
      if (grey.size() != size) {
        throw InputError(
            files[i], "size",
            fmt::format("the first image's size {}x{}, got {}x{}", size.width, size.height, grey.cols, grey.rows));
      }
      emit(cue.process(grey, frameTimeNs(i, fps)), i, s);
    }
  } else {
    if (!std::filesystem::is_regular_file(o.video_path)) {
      throw InputError(o.video_path, "--video", "an existing video file");
    }
    cv::VideoCapture cap(o.video_path);
    if (!cap.isOpened()) throw InputError(o.video_path, "--video", "a video OpenCV can open");
    if (o.fps <= 0.0) {
      const double v = cap.get(cv::CAP_PROP_FPS);
      if (v > 0.0 && v <= 1e6) fps = v;
    }
    source = fmt::format("{} ({:.3g} fps)", o.video_path, fps);
    std::cout << "frame,e,e_filtered,tracked_fraction\n";
    cv::Mat frame;
    for (size_t i = 0; cap.read(frame) && !frame.empty(); ++i) {
      emit(cue.process(toGrey(frame), frameTimeNs(i, fps)), i, s);
    }
    if (s.frames == 0) throw InputError(o.video_path, "--video", "a video with at least one decodable frame");
  }
  std::cout.flush();
  if (!o.plot_path.empty()) writePlot(o.plot_path, s, o.threshold_px);
  std::cerr << fmt::format(
      "lz-eval flow: {}: {} frames, {} with a fit, mean e {} px, max e {} px (step {}, {}, {} Hz)\n", source, s.frames,
      s.valid, s.valid ? num(s.sum_e / static_cast<double>(s.valid)) : "-", s.valid ? num(s.max_e) : "-", o.step, o.fit,
      o.cutoff_hz);
  return 0;
}

}  // namespace

EvalRun addFlowCommand(CLI::App& app) {
  auto o = std::make_shared<FlowOptions>();
  auto* cmd = app.add_subcommand(
      "flow",
      "monocular homography cue per frame: grid points tracked by pyramidal Lucas-Kanade, homography fitted, "
      "RMS residual e (px). CSV on stdout: frame,e,e_filtered,tracked_fraction, one row per frame from the "
      "first; e and e_filtered are empty where no fit was made (the first frame, too few tracked points), "
      "the reason goes to stderr");
  auto* src = cmd->add_option_group("source", "exactly one of --video, --images");
  src->add_option("--video", o->video_path, "a video file (anything cv::VideoCapture opens)");
  src->add_option("--images", o->images_dir,
                  "a folder of images (png, jpg, jpeg, bmp, pgm, ppm, tif, tiff), read sorted by name, as grey");
  src->require_option(1);
  cmd->add_option("--step", o->step, "grid spacing of the tracked points (px)")->capture_default_str();
  cmd->add_option("--fit", o->fit, "homography fit: least_squares (all points, as the paper) or ransac")
      ->check(CLI::IsMember({"least_squares", "ransac"}))
      ->capture_default_str();
  cmd->add_option("--cutoff-hz", o->cutoff_hz, "low-pass cut-off on e (Hz)")->capture_default_str();
  cmd->add_option("--fps", o->fps,
                  "frame rate for the timestamps (default: the video's own rate, else 20; images: 20)");
  cmd->add_option("--plot", o->plot_path, "also draw e and e_filtered over time into this PNG");
  cmd->add_option("--threshold", o->threshold_px, "the non-rigid threshold drawn on the plot (px)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  return [o] { return runFlow(*o); };
}

}  // namespace lz::apps

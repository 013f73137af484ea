// lz-eval flow --video FILE | --images DIR [--step 20] [--fit least_squares|ransac] [--cutoff-hz F] [--fps F]
// runs the monocular homography cue (lz::mono::HomographyCue) on every frame and prints CSV on stdout:
//   frame,e,e_filtered,tracked_fraction
// one row per frame, the first included. e and e_filtered (pixels) are empty on a frame without a
// valid fit (the first frame, too few tracked points, a degenerate fit); the reason goes to stderr.
// A summary line goes to stderr at the end.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/io/image_list.hpp"
#include "lz/mono/homography_cue.hpp"
#include "lz_eval_commands.hpp"

namespace lz::apps {

namespace {

struct FlowOptions {
  std::string video_path, images_dir;
  int step = 20;
  std::string fit = "least_squares";
  double cutoff_hz = 2.0;
  double fps = 0.0;  // 0 = not given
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
};

void emit(const mono::HomographyResult& r, size_t frame, Summary& s) {
  std::cout << frame << ',' << num(r.e_px) << ',' << num(r.e_filtered_px) << ','
            << fmt::format("{:.6g}", r.tracked_fraction) << '\n';
  ++s.frames;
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
  return [o] { return runFlow(*o); };
}

}  // namespace lz::apps

#include "lz/stereo/chessboard_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "lz/core/error.hpp"

namespace lz::stereo {
namespace {

cv::Mat toGray(const cv::Mat& img) {
  if (img.channels() == 1) return img;
  cv::Mat g;
  cv::cvtColor(img, g, img.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

/// The detector may number the grid from the opposite corner in one view; make the right view's order
/// follow the left's (for a side-by-side rig the first-to-last direction agrees in both views).
void alignOrder(const std::vector<cv::Point2f>& l, std::vector<cv::Point2f>& r) {
  const cv::Point2f dl = l.back() - l.front(), dr = r.back() - r.front();
  if (dl.dot(dr) < 0) std::reverse(r.begin(), r.end());
}

void addRowErrors(const std::vector<cv::Point2f>& l, const std::vector<cv::Point2f>& r, RowError& e, double& sum) {
  for (size_t k = 0; k < l.size(); ++k) {
    const double dy = std::abs(double(l[k].y) - double(r[k].y));
    sum += dy;
    e.max_px = std::max(e.max_px, dy);
    ++e.points;
  }
  ++e.pairs;
}

}  // namespace

bool detectChessboard(const cv::Mat& image, cv::Size pattern, int subpix_half_window,
                      std::vector<cv::Point2f>& corners) {
  const cv::Mat gray = toGray(image);
  corners.clear();
  if (!cv::findChessboardCorners(gray, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return false;
  cv::cornerSubPix(gray, corners, cv::Size(subpix_half_window, subpix_half_window), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
  return true;
}

ChessboardCalibrationResult calibrateStereoChessboard(const std::vector<ChessboardPairImages>& pairs,
                                                      const ChessboardConfig& cfg,
                                                      const ChessboardPairCallback& on_pair) {
  if (cfg.pattern.width < 2 || cfg.pattern.height < 2)
    throw InputError(cfg.source, "board", "expected at least 2x2 inner corners");
  if (!(cfg.square_m > 0) || !std::isfinite(cfg.square_m))
    throw InputError(cfg.source, "square", "expected a positive square size in metres");
  if (cfg.subpix_half_window < 1) throw InputError(cfg.source, "subpix_half_window", "expected >= 1");

  ChessboardCalibrationResult res;
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> cl, cr;
  std::vector<size_t> used_index;  // into pairs
  std::vector<cv::Point3f> board;
  for (int y = 0; y < cfg.pattern.height; ++y)
    for (int x = 0; x < cfg.pattern.width; ++x)
      board.emplace_back(float(x * cfg.square_m), float(y * cfg.square_m), 0.f);

  cv::Size size;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const ChessboardPairImages& p = pairs[i];
    ChessboardPairReport rep;
    rep.left_name = p.left_name;
    rep.right_name = p.right_name;
    if (p.left.empty()) throw InputError(p.left_name, "file", "expected a non-empty image");
    if (p.right.empty()) throw InputError(p.right_name, "file", "expected a non-empty image");
    if (size.empty()) size = p.left.size();
    for (const auto* img : {&p.left, &p.right}) {
      if (img->size() != size || img->depth() != CV_8U) {
        throw InputError(img == &p.left ? p.left_name : p.right_name, "image_size",
                         fmt::format("expected an 8-bit {}x{} image like the first pair, got {}x{}", size.width,
                                     size.height, img->cols, img->rows));
      }
    }
    std::vector<cv::Point2f> a, b;
    const bool fa = detectChessboard(p.left, cfg.pattern, cfg.subpix_half_window, a);
    const bool fb = detectChessboard(p.right, cfg.pattern, cfg.subpix_half_window, b);
    if (fa && fb) {
      alignOrder(a, b);
      rep.used = true;
      cl.push_back(std::move(a));
      cr.push_back(std::move(b));
      obj.push_back(board);
      used_index.push_back(i);
    } else {
      rep.reason = fmt::format("no {}x{} board found in the {} image", cfg.pattern.width, cfg.pattern.height,
                               !fa && !fb ? "left and right" : (!fa ? "left" : "right"));
    }
    if (on_pair) on_pair(i, rep);
    res.pairs.push_back(std::move(rep));
  }
  res.used_pairs = static_cast<int>(cl.size());
  if (res.used_pairs < std::max(1, cfg.min_pairs)) {
    throw InputError(
        cfg.source, "pairs",
        fmt::format("expected at least {} pairs with a full {}x{} board in both images, got {} of {}",
                    std::max(1, cfg.min_pairs), cfg.pattern.width, cfg.pattern.height, res.used_pairs, pairs.size()));
  }

  // Each camera alone first (a good start for the joint problem), then both together. Five-coefficient
  // model without k3: 640x480 webcams with ~13 views do not constrain a sixth-order term.
  const cv::TermCriteria tc(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6);
  const int mono_flags = cv::CALIB_FIX_K3;
  cv::Mat K1, D1, K2, D2, R, T, E, F, per_view;
  std::vector<cv::Mat> rv, tv;
  res.rms_left_px = cv::calibrateCamera(obj, cl, size, K1, D1, rv, tv, mono_flags, tc);
  res.rms_right_px = cv::calibrateCamera(obj, cr, size, K2, D2, rv, tv, mono_flags, tc);
  res.rms_px = cv::stereoCalibrate(obj, cl, cr, K1, D1, K2, D2, size, R, T, E, F, per_view,
                                   cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_K3, tc);
  for (size_t k = 0; k < used_index.size(); ++k) {
    ChessboardPairReport& rep = res.pairs[used_index[k]];
    rep.rms_left_px = per_view.at<double>(static_cast<int>(k), 0);
    rep.rms_right_px = per_view.at<double>(static_cast<int>(k), 1);
  }

  StereoCalibration& c = res.calib;
  c.image_size = size;
  c.K1 = cv::Matx33d(K1);
  c.K2 = cv::Matx33d(K2);
  D1.reshape(1, 1).convertTo(c.D1, CV_64F);
  D2.reshape(1, 1).convertTo(c.D2, CV_64F);
  c.R = cv::Matx33d(R);
  c.T = cv::Vec3d(T);

  // Check through the pipeline's own rectification.
  const Rectifier rect = [&] {
    try {
      return Rectifier(c, cfg.rectify);
    } catch (const InputError& e) {
      // Typically a swapped pair (cam1 found to the left of cam0): say so against the input, not "calibration".
      throw InputError(cfg.source, e.field(),
                       e.expected() + (e.field() == "T" ? " (are the left and right images swapped?)" : ""));
    }
  }();
  const RectifiedGeometry& g = rect.geometry();
  const cv::Matx33d R2 = g.R1 * c.R.t();
  double sum_rect = 0, sum_model = 0;
  for (size_t k = 0; k < used_index.size(); ++k) {
    const ChessboardPairImages& p = pairs[used_index[k]];
    std::vector<cv::Point2f> ua, ub;
    cv::undistortPoints(cl[k], ua, c.K1, c.D1, g.R1, g.K);
    cv::undistortPoints(cr[k], ub, c.K2, c.D2, R2, g.K);
    addRowErrors(ua, ub, res.model, sum_model);

    cv::Mat lr, rr;
    rect.rectify(toGray(p.left), toGray(p.right), lr, rr);
    std::vector<cv::Point2f> a, b;
    if (!detectChessboard(lr, cfg.pattern, cfg.subpix_half_window, a) ||
        !detectChessboard(rr, cfg.pattern, cfg.subpix_half_window, b))
      continue;
    alignOrder(a, b);
    res.pairs[used_index[k]].rectified_found = true;
    addRowErrors(a, b, res.rectified, sum_rect);
  }
  if (res.model.points > 0) res.model.mean_px = sum_model / res.model.points;
  if (res.rectified.points > 0) res.rectified.mean_px = sum_rect / res.rectified.points;
  return res;
}

}  // namespace lz::stereo

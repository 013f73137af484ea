#pragma once
// Stereo calibration from chessboard image pairs: corner detection, per-camera calibrateCamera, then
// cv::stereoCalibrate, and a check of the result through lz::stereo::Rectifier (rectified row error).
#include <cstddef>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "lz/core/stereo_calibration.hpp"
#include "lz/stereo/rectifier.hpp"

namespace lz::stereo {

struct ChessboardConfig {
  cv::Size pattern{9, 6};   ///< inner corners, columns x rows
  double square_m = 0.025;  ///< square edge in metres; sets the unit of T
  /// cornerSubPix half-window. 7, not the OpenCV sample's 11: on small boards (left02 of opencv-doc)
  /// an 11 px half-window reaches past the outer squares and shifts corners by ~2 px.
  int subpix_half_window = 7;
  int min_pairs = 3;                        ///< fewer usable pairs is an input error
  RectifyConfig rectify{};                  ///< rectification used for the row-error check
  std::string source = "chessboard pairs";  ///< file named in errors about the set as a whole (e.g. the list)
};

/// One stereo pair: 8-bit images (gray or BGR) and the names used in reports and errors.
struct ChessboardPairImages {
  std::string left_name, right_name;
  cv::Mat left, right;
};

struct ChessboardPairReport {
  std::string left_name, right_name;
  bool used = false;
  std::string reason;                        ///< why it was skipped (empty if used)
  double rms_left_px = 0, rms_right_px = 0;  ///< stereoCalibrate per-view reprojection RMS (used pairs)
  bool rectified_found = false;              ///< the board was found again in both rectified images
};

/// |y_left - y_right| of matching corners in the rectified pair, pixels.
struct RowError {
  int pairs = 0;
  int points = 0;
  double mean_px = 0, max_px = 0;
};

struct ChessboardCalibrationResult {
  StereoCalibration calib;
  double rms_px = 0;                         ///< stereoCalibrate RMS reprojection error over both views
  double rms_left_px = 0, rms_right_px = 0;  ///< per-camera calibrateCamera RMS
  int used_pairs = 0;
  std::vector<ChessboardPairReport> pairs;
  /// Corners detected again in the images remapped by Rectifier (what the matcher sees).
  RowError rectified;
  /// Raw corners mapped through the calibration model (undistortPoints with R1, R2, rectified K).
  RowError model;
};

/// findChessboardCorners (adaptive threshold + normalise) + cornerSubPix. False if no full board.
bool detectChessboard(const cv::Mat& image, cv::Size pattern, int subpix_half_window,
                      std::vector<cv::Point2f>& corners);

/// Called once per input pair after corner detection (index into the input, report with used/reason set),
/// before calibration, so that a caller can show which pairs were skipped even if calibration then fails.
using ChessboardPairCallback = std::function<void(size_t index, const ChessboardPairReport& report)>;

/// Calibrates the rig. Pairs where either view has no full board are skipped (reported). Throws
/// lz::InputError naming cfg.source if fewer than cfg.min_pairs are usable or the config is invalid,
/// and naming the image if its size differs from the first pair's.
ChessboardCalibrationResult calibrateStereoChessboard(const std::vector<ChessboardPairImages>& pairs,
                                                      const ChessboardConfig& cfg = {},
                                                      const ChessboardPairCallback& on_pair = {});

}  // namespace lz::stereo

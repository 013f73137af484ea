#pragma once
// Kalibr camchain.yaml (pinhole-radtan) stereo calibrations, and a reader that accepts either a
// Kalibr camchain or an lz/OpenCV calibration file.
//
// Kalibr's cam1.T_cn_cnm1 maps points from the cam0 frame to the cam1 frame, which is exactly
// OpenCV's [R | T] (X_cam1 = R X_cam0 + T). Its `intrinsics: [fu, fv, pu, pv]` become
// K = [fu 0 pu; 0 fv pv; 0 0 1] and radtan `distortion_coeffs: [k1, k2, r1, r2]` become OpenCV's
// D = [k1, k2, p1, p2]. Only cam0 and cam1 are read; further cameras are ignored.
#include <string>

#include "lz/core/stereo_calibration.hpp"

namespace lz::io {

/// Reads cam0/cam1 of a Kalibr camchain.yaml. Both cameras must be camera_model pinhole with
/// distortion_model radtan and the same resolution. Throws lz::InputError(path, field, expected)
/// naming the field path (e.g. "cam1.T_cn_cnm1", "cam0.intrinsics") for anything missing or malformed.
StereoCalibration readKalibrCamchain(const std::string& path);

/// Writes cam0/cam1 as a Kalibr pinhole-radtan camchain.yaml (full double precision), so that
/// readKalibrCamchain gives back the same calibration. Throws lz::InputError(path, field, ...) if the
/// calibration cannot be expressed in that model (field "K1"/"K2": non-zero skew; "D1"/"D2": more
/// than k1 k2 p1 p2, unless the extra coefficients are zero) or the file cannot be written.
void writeKalibrCamchain(const std::string& path, const StereoCalibration& calib);

/// True if the file parses as YAML with a top-level `cam0` and no `K1`: a Kalibr camchain.
/// (A camchain whose cam0 lacks `intrinsics` is still treated as Kalibr so that the error names
/// cam0.intrinsics instead of an OpenCV field.) False for unreadable files and OpenCV YAML/XML.
bool looksLikeKalibrCamchain(const std::string& path);

/// readKalibrCamchain if looksLikeKalibrCamchain(path), else readStereoCalibration (OpenCV YAML).
StereoCalibration readAnyStereoCalibration(const std::string& path);

}  // namespace lz::io

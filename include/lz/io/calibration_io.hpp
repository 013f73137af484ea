#pragma once
// Stereo calibration files: OpenCV FileStorage YAML with K1, D1, K2, D2, R, T and image_size
// ([width, height]) or image_width/image_height. Errors name the file and the field.
#include <string>

#include "lz/core/stereo_calibration.hpp"

namespace lz::io {

/// Throws lz::InputError(path, field, expected) for a missing file, missing or malformed field.
StereoCalibration readStereoCalibration(const std::string& path);
/// Throws lz::InputError if the file cannot be written.
void writeStereoCalibration(const std::string& path, const StereoCalibration& calib);

}  // namespace lz::io

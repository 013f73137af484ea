#pragma once
// Images read and written through O_CLOEXEC descriptors (lz/core/file_io.hpp): cv::imdecode of the
// file's bytes, and cv::imencode to bytes, in place of cv::imread and cv::imwrite, whose fopen
// cannot ask for O_CLOEXEC. The same decoders and encoders, chosen by the file's content (reading)
// or its extension (writing). Threading: any thread.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace lz::io {

/// The image at path decoded with cv::imread's flags; empty when it cannot be read or decoded
/// (as cv::imread).
cv::Mat readImage(const std::string& path, int flags = 1 /* cv::IMREAD_COLOR */);

/// img encoded by path's extension (with cv::imwrite's params) and written whole; false when it
/// cannot be encoded or written (as cv::imwrite; errno says why a write failed).
bool writeImage(const std::string& path, const cv::Mat& img, const std::vector<int>& params = {});

}  // namespace lz::io

#include "lz/io/disparity_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/core/file_io.hpp"
#include "lz/io/image_file.hpp"

namespace lz::io {
namespace {

std::string lowerExt(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

bool hostLittleEndian() {
  const uint16_t one = 1;
  uint8_t b = 0;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

cv::Mat readPng(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "file", "an existing disparity file");
  cv::Mat img = lz::io::readImage(path, cv::IMREAD_UNCHANGED);
  if (img.empty()) throw InputError(path, "image", "a readable PNG disparity image");
  if (img.channels() != 1) {
    throw InputError(path, "channels", fmt::format("a single-channel disparity image, got {} channels", img.channels()));
  }
  return img;
}

DisparityMap fromPng8(const std::string& path, const cv::Mat& img, double scale) {
  if (!(std::isfinite(scale) && scale > 0)) throw InputError(path, "scale", "a finite scale > 0");
  if (img.depth() != CV_8U) throw InputError(path, "bit depth", "an 8-bit PNG (Middlebury style)");
  DisparityMap d;
  img.convertTo(d.disp_px, CV_32F, 1.0 / scale);
  cv::compare(img, cv::Scalar(0), d.known, cv::CMP_GT);
  return d;
}

DisparityMap fromPng16(const std::string& path, const cv::Mat& img) {
  if (img.depth() != CV_16U) throw InputError(path, "bit depth", "a 16-bit PNG (KITTI style)");
  DisparityMap d;
  img.convertTo(d.disp_px, CV_32F, 1.0 / 256.0);
  cv::compare(img, cv::Scalar(0), d.known, cv::CMP_GT);
  return d;
}

// Reads one whitespace-delimited header token.
std::string token(std::istream& in) {
  std::string t;
  int c = in.get();
  while (c != EOF && std::isspace(c)) c = in.get();
  while (c != EOF && !std::isspace(c)) {
    t.push_back(static_cast<char>(c));
    c = in.get();
  }
  return t;  // the single whitespace after the token has been consumed
}

DisparityMap readPfm(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "file", "an existing disparity file");
  lz::InFile in(path, std::ios::binary);
  if (!in) throw InputError(path, "file", "a readable PFM file");
  const std::string magic = token(in);
  if (magic == "PF") throw InputError(path, "header", "a grey PFM (\"Pf\"), got a colour PFM (\"PF\")");
  if (magic != "Pf") throw InputError(path, "header", "a PFM file starting with \"Pf\"");
  int w = 0, h = 0;
  double scale = 0;
  try {
    const std::string ws = token(in), hs = token(in), ss = token(in);
    size_t pos = 0;
    w = std::stoi(ws, &pos);
    if (pos != ws.size()) throw std::invalid_argument("width");
    h = std::stoi(hs, &pos);
    if (pos != hs.size()) throw std::invalid_argument("height");
    scale = std::stod(ss, &pos);
    if (pos != ss.size()) throw std::invalid_argument("scale");
  } catch (const std::exception&) {
    throw InputError(path, "header", "\"Pf <width> <height> <scale>\" with integer size and a number scale");
  }
  if (w <= 0 || h <= 0 || w > 100000 || h > 100000) throw InputError(path, "size", "a positive width and height");
  if (!std::isfinite(scale) || scale == 0) throw InputError(path, "scale", "a finite non-zero scale (sign = byte order)");
  const bool file_le = scale < 0;
  std::vector<uint32_t> raw(static_cast<size_t>(w) * h);
  in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size() * 4));
  if (static_cast<size_t>(in.gcount()) != raw.size() * 4) {
    throw InputError(path, "data", fmt::format("{} x {} floats after the header", w, h));
  }
  const bool swap = file_le != hostLittleEndian();
  DisparityMap d;
  d.disp_px.create(h, w, CV_32F);
  d.known.create(h, w, CV_8U);
  for (int row = 0; row < h; ++row) {
    const int y = h - 1 - row;  // bottom row first
    float* dp = d.disp_px.ptr<float>(y);
    uchar* kp = d.known.ptr<uchar>(y);
    for (int x = 0; x < w; ++x) {
      uint32_t u = raw[static_cast<size_t>(row) * w + x];
      if (swap) u = (u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24);
      float f;
      std::memcpy(&f, &u, 4);
      const bool ok = std::isfinite(f) && f >= 0;
      dp[x] = ok ? f : 0.0f;
      kp[x] = ok ? 255 : 0;
    }
  }
  return d;
}

}  // namespace

DisparityMap readDisparity(const std::string& path, double png8_scale, DisparityFormat format) {
  if (format == DisparityFormat::Auto) {
    const std::string ext = lowerExt(path);
    if (ext == ".pfm") {
      format = DisparityFormat::Pfm;
    } else if (ext == ".png") {
      const cv::Mat img = readPng(path);
      if (img.depth() == CV_8U) return fromPng8(path, img, png8_scale);
      if (img.depth() == CV_16U) return fromPng16(path, img);
      throw InputError(path, "bit depth", "an 8-bit (Middlebury) or 16-bit (KITTI) PNG");
    } else {
      throw InputError(path, "format", "a .png (8-bit Middlebury or 16-bit KITTI) or .pfm disparity file");
    }
  }
  switch (format) {
    case DisparityFormat::Pfm: return readPfm(path);
    case DisparityFormat::MiddleburyPng: return fromPng8(path, readPng(path), png8_scale);
    case DisparityFormat::KittiPng: return fromPng16(path, readPng(path));
    case DisparityFormat::Auto: break;
  }
  throw InputError(path, "format", "a known disparity format");
}

void writeDisparityPfm(const std::string& path, const DisparityMap& d) {
  if (d.disp_px.type() != CV_32FC1) throw InputError(path, "disparity", "a CV_32F disparity map");
  lz::OutFile out(path, std::ios::binary);
  if (!out) throw InputError(path, "file", "a writable path");
  out << "Pf\n" << d.disp_px.cols << " " << d.disp_px.rows << "\n-1\n";
  const bool le = hostLittleEndian();
  for (int y = d.disp_px.rows - 1; y >= 0; --y) {
    const float* dp = d.disp_px.ptr<float>(y);
    const uchar* kp = d.known.empty() ? nullptr : d.known.ptr<uchar>(y);
    for (int x = 0; x < d.disp_px.cols; ++x) {
      const float f = (kp && !kp[x]) ? std::numeric_limits<float>::infinity() : dp[x];
      uint32_t u;
      std::memcpy(&u, &f, 4);
      if (!le) u = (u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24);
      out.write(reinterpret_cast<const char*>(&u), 4);
    }
  }
  if (!out) throw InputError(path, "file", "a writable path");
}

void writeDisparityKitti(const std::string& path, const DisparityMap& d) {
  if (d.disp_px.type() != CV_32FC1) throw InputError(path, "disparity", "a CV_32F disparity map");
  cv::Mat v(d.disp_px.size(), CV_16U);
  for (int y = 0; y < v.rows; ++y) {
    const float* dp = d.disp_px.ptr<float>(y);
    const uchar* kp = d.known.empty() ? nullptr : d.known.ptr<uchar>(y);
    uint16_t* o = v.ptr<uint16_t>(y);
    for (int x = 0; x < v.cols; ++x) {
      const bool ok = (!kp || kp[x]) && std::isfinite(dp[x]) && dp[x] > 0;
      o[x] = ok ? std::max<uint16_t>(1, cv::saturate_cast<uint16_t>(dp[x] * 256.0)) : 0;
    }
  }
  if (!lz::io::writeImage(path, v)) throw InputError(path, "file", "a writable PNG path");
}

}  // namespace lz::io

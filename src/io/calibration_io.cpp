#include "lz/io/calibration_io.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <optional>
#include <regex>
#include <string>
#include <utility>

#include "lz/core/error.hpp"
#include "lz/core/file_io.hpp"

namespace lz::io {
namespace {

namespace fs = std::filesystem;

std::string shapeOf(const cv::Mat& m) { return fmt::format("{}x{}", m.rows, m.cols); }

std::string describeNode(const cv::FileNode& n) {
  if (n.isString()) return "a string";
  if (n.isInt()) return fmt::format("the number {}", static_cast<int>(n));
  if (n.isReal()) return fmt::format("the number {}", static_cast<double>(n));
  if (n.isMap()) return "a map";
  if (n.isSeq()) return "a sequence";
  return "an empty value";
}

bool isNumber(const cv::FileNode& n) { return n.isInt() || n.isReal(); }

/// A matrix node: an !!opencv-matrix map (rows, cols, data), a flat sequence of numbers (1xN), or a
/// sequence of equally long number sequences (rows). Returns CV_64F, or nullopt with `why` set.
std::optional<cv::Mat> parseMatrix(const cv::FileNode& node, std::string& why) {
  if (node.isMap()) {
    const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
    if (!rows.isInt() || !cols.isInt() || !data.isSeq()) {
      why = "got a map without integer 'rows', 'cols' and a 'data' sequence";
      return std::nullopt;
    }
    const int r = static_cast<int>(rows), c = static_cast<int>(cols);
    if (r <= 0 || c <= 0) {
      why = fmt::format("got rows={} cols={}", r, c);
      return std::nullopt;
    }
    if (data.size() != static_cast<size_t>(r) * static_cast<size_t>(c)) {
      why = fmt::format("got rows={} cols={} but {} data entries", r, c, data.size());
      return std::nullopt;
    }
    cv::Mat m(r, c, CV_64F);
    int i = 0;
    for (const cv::FileNode& e : data) {
      if (!isNumber(e)) {
        why = fmt::format("data entry {} is {}", i, describeNode(e));
        return std::nullopt;
      }
      m.at<double>(i / c, i % c) = static_cast<double>(e);
      ++i;
    }
    return m;
  }
  if (node.isSeq()) {
    const size_t n = node.size();
    if (n == 0) {
      why = "got an empty sequence";
      return std::nullopt;
    }
    if (isNumber(node[0])) {  // flat: 1xN
      cv::Mat m(1, static_cast<int>(n), CV_64F);
      for (size_t i = 0; i < n; ++i) {
        const cv::FileNode e = node[static_cast<int>(i)];
        if (!isNumber(e)) {
          why = fmt::format("entry {} is {}", i, describeNode(e));
          return std::nullopt;
        }
        m.at<double>(0, static_cast<int>(i)) = static_cast<double>(e);
      }
      return m;
    }
    if (node[0].isSeq()) {  // nested rows
      const size_t c = node[0].size();
      cv::Mat m(static_cast<int>(n), static_cast<int>(c), CV_64F);
      for (size_t r = 0; r < n; ++r) {
        const cv::FileNode row = node[static_cast<int>(r)];
        if (!row.isSeq() || row.size() != c || c == 0) {
          why = fmt::format("row {} has a different length", r);
          return std::nullopt;
        }
        for (size_t k = 0; k < c; ++k) {
          const cv::FileNode e = row[static_cast<int>(k)];
          if (!isNumber(e)) {
            why = fmt::format("entry ({}, {}) is {}", r, k, describeNode(e));
            return std::nullopt;
          }
          m.at<double>(static_cast<int>(r), static_cast<int>(k)) = static_cast<double>(e);
        }
      }
      return m;
    }
  }
  why = "got " + describeNode(node);
  return std::nullopt;
}

bool allFinite(const cv::Mat& m) {
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c)
      if (!std::isfinite(m.at<double>(r, c))) return false;
  return true;
}

/// Reads field `name`, which must be a matrix of one of the accepted shapes (rows x cols pairs).
cv::Mat readMatrixField(const cv::FileStorage& fs, const std::string& path, const std::string& name,
                        const std::string& expected,
                        const std::initializer_list<std::pair<int, int>>& shapes) {
  const cv::FileNode node = fs[name];
  if (node.empty() || node.isNone()) {
    std::string hint;
    if (name.size() == 2 && name[0] == 'K') {  // OpenCV's stereo_calib sample names them M1/M2
      const cv::FileNode alt = fs["M" + name.substr(1)];
      if (!alt.empty() && !alt.isNone()) hint = "; found M" + name.substr(1) + ", rename it to " + name;
    }
    throw InputError(path, name, expected + " (field is missing" + hint + ")");
  }
  std::string why;
  std::optional<cv::Mat> m = parseMatrix(node, why);
  if (!m) throw InputError(path, name, expected + ", " + why);
  if (m->rows == 1) {  // a flat list of numbers, row-major, for a matrix of the expected size
    for (const auto& s : shapes)
      if (s.first > 1 && s.first * s.second == m->cols) {
        *m = m->reshape(1, s.first).clone();
        break;
      }
  }
  bool ok = false;
  for (const auto& s : shapes) ok = ok || (m->rows == s.first && m->cols == s.second);
  if (!ok) throw InputError(path, name, expected + ", got " + shapeOf(*m));
  if (!allFinite(*m)) throw InputError(path, name, expected + " of finite numbers, got NaN or infinity");
  return *m;
}

bool validDistortionLength(int n) { return n == 4 || n == 5 || n == 8 || n == 12 || n == 14; }
const char* kDistExpected = "expected a distortion vector of 4, 5, 8, 12 or 14 entries";

cv::Mat readDistortion(const cv::FileStorage& fs, const std::string& path, const std::string& name) {
  const cv::FileNode node = fs[name];
  if (node.empty() || node.isNone()) throw InputError(path, name, std::string(kDistExpected) + " (field is missing)");
  std::string why;
  const std::optional<cv::Mat> m = parseMatrix(node, why);
  if (!m) throw InputError(path, name, std::string(kDistExpected) + ", " + why);
  if (m->rows != 1 && m->cols != 1)
    throw InputError(path, name, std::string(kDistExpected) + " (1xN or Nx1), got " + shapeOf(*m));
  const int n = static_cast<int>(m->total());
  if (!validDistortionLength(n))
    throw InputError(path, name, fmt::format("{}, got {}", kDistExpected, n));
  if (!allFinite(*m)) throw InputError(path, name, std::string(kDistExpected) + " of finite numbers, got NaN or infinity");
  return m->reshape(1, 1).clone();
}

// --- semantic checks shared by reading and writing ---

void checkK(const std::string& path, const std::string& name, const cv::Matx33d& K) {
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(K.val[i])) throw InputError(path, name, "expected a 3x3 matrix of finite numbers");
  if (!(K(0, 0) > 0.0) || !(K(1, 1) > 0.0))
    throw InputError(path, name, fmt::format("expected a camera matrix with fx > 0 and fy > 0, got fx={} fy={}",
                                             K(0, 0), K(1, 1)));
  constexpr double kTol = 1e-6;
  if (std::abs(K(2, 0)) > kTol || std::abs(K(2, 1)) > kTol || std::abs(K(2, 2) - 1.0) > kTol)
    throw InputError(path, name, fmt::format("expected a camera matrix with last row [0, 0, 1], got [{}, {}, {}]",
                                             K(2, 0), K(2, 1), K(2, 2)));
}

void checkD(const std::string& path, const std::string& name, const cv::Mat& D) {
  if (D.rows != 1 || D.type() != CV_64F || !validDistortionLength(D.cols))
    throw InputError(path, name, fmt::format("{} (1xN CV_64F), got {} of type {}", kDistExpected, shapeOf(D), D.type()));
  if (!allFinite(D)) throw InputError(path, name, std::string(kDistExpected) + " of finite numbers, got NaN or infinity");
}

void checkR(const std::string& path, const cv::Matx33d& R) {
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(R.val[i])) throw InputError(path, "R", "expected a 3x3 rotation matrix of finite numbers");
  const cv::Matx33d E = R.t() * R - cv::Matx33d::eye();
  double max_err = 0.0;
  for (int i = 0; i < 9; ++i) max_err = std::max(max_err, std::abs(E.val[i]));
  const double det = cv::determinant(R);
  constexpr double kTol = 1e-3;
  if (max_err > kTol || std::abs(det - 1.0) > kTol)
    throw InputError(path, "R",
                     fmt::format("expected a rotation matrix (orthonormal within 1e-3, det 1), got "
                                 "max |R^T R - I| = {:.3g}, det = {:.6g}",
                                 max_err, det));
}

void checkT(const std::string& path, const cv::Vec3d& T) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(T[i])) throw InputError(path, "T", "expected a 3-vector of finite numbers");
  if (!(cv::norm(T) > 0.0)) throw InputError(path, "T", "expected a non-zero translation (baseline |T| > 0), got 0");
}

void checkSize(const std::string& path, const cv::Size& s) {
  if (s.width <= 0 || s.height <= 0)
    throw InputError(path, "image_size",
                     fmt::format("expected a positive [width, height], got [{}, {}]", s.width, s.height));
}

/// An integer-valued number node (OpenCV may store "640." as real).
bool readInt(const cv::FileNode& n, int& out) {
  if (n.isInt()) {
    out = static_cast<int>(n);
    return true;
  }
  if (n.isReal()) {
    const double v = static_cast<double>(n);
    if (std::isfinite(v) && v == std::floor(v) && std::abs(v) <= std::numeric_limits<int>::max()) {
      out = static_cast<int>(v);
      return true;
    }
  }
  return false;
}

cv::Size readImageSize(const cv::FileStorage& fs, const std::string& path) {
  const char* expected = "expected [width, height] (or image_width and image_height)";
  const cv::FileNode sz = fs["image_size"];
  cv::Size s;
  if (!sz.empty() && !sz.isNone()) {
    if (!sz.isSeq() || sz.size() != 2 || !readInt(sz[0], s.width) || !readInt(sz[1], s.height))
      throw InputError(path, "image_size", fmt::format("{}, got {}{}", expected, describeNode(sz),
                                                       sz.isSeq() ? fmt::format(" of {} entries", sz.size()) : ""));
  } else {
    const cv::FileNode w = fs["image_width"], h = fs["image_height"];
    const bool has_w = !w.empty() && !w.isNone(), has_h = !h.empty() && !h.isNone();
    if (!has_w && !has_h) throw InputError(path, "image_size", std::string(expected) + " (field is missing)");
    if (!has_w) throw InputError(path, "image_width", "expected an integer width next to image_height (field is missing)");
    if (!has_h) throw InputError(path, "image_height", "expected an integer height next to image_width (field is missing)");
    if (!readInt(w, s.width) || s.width <= 0)
      throw InputError(path, "image_width", "expected a positive integer, got " + describeNode(w));
    if (!readInt(h, s.height) || s.height <= 0)
      throw InputError(path, "image_height", "expected a positive integer, got " + describeNode(h));
  }
  checkSize(path, s);
  return s;
}

std::string readWholeFile(const std::string& path) {
  lz::InFile in(path, std::ios::binary);
  if (!in) throw InputError(path, "file", "expected a readable file (cannot open)");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool startsWith(const std::string& s, size_t pos, const char* prefix) { return s.compare(pos, std::strlen(prefix), prefix) == 0; }

/// Converts OpenCV's parse exception (func reads "<file>(<line>): <message>") into an InputError.
[[noreturn]] void throwParseError(const std::string& path, const cv::Exception& e, int line_offset) {
  static const std::regex kLineMsg(R"(.*\((\d+)\): (.*))");
  std::smatch m;
  if (std::regex_match(e.func, m, kLineMsg)) {
    const int line = std::stoi(m[1].str()) - line_offset;
    throw InputError(path, fmt::format("line {}", line),
                     fmt::format("expected valid OpenCV FileStorage YAML ({})", m[2].str()));
  }
  throw InputError(path, "syntax", fmt::format("expected valid OpenCV FileStorage YAML/XML ({}{}{})", e.err,
                                               e.func.empty() ? "" : " in ", e.func));
}

/// OpenCV 4.6's YAML parser never returns when a document's root collection ends before the end of
/// the text on anything but "---": it skips three characters and then spins on a '-' (found by
/// fuzzing: a root map indented by one space, then a line indented less, "- [-" or "---\n-"). That
/// happens only after a dedent below the root's indentation or text after "...", so both are refused.
void checkOpenCvYamlTerminates(const std::string& path, const std::string& text, int line_offset) {
  int root_indent = -1;
  bool after_end = false;
  size_t pos = 0;
  for (int line = 1 - line_offset; pos < text.size(); ++line) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    size_t col = pos;
    while (col < eol && text[col] == ' ') ++col;
    const size_t indent = col - pos;
    const char c = col < eol ? text[col] : '\0';
    const bool blank = c == '\0' || c == '\r' || c == '#' || (c == '%' && indent == 0);
    if (!blank) {
      if (root_indent > 0 && static_cast<int>(indent) < root_indent) {  // ends the document early
        throw InputError(path, fmt::format("line {}", line),
                         fmt::format("expected an indentation of at least {} spaces, the first key's (got {})",
                                     root_indent, indent));
      }
      const bool marker = text.compare(col, 3, "---") == 0 || text.compare(col, 3, "...") == 0;
      if (marker) {  // "---...-" spins too: OpenCV skips a "..." right after "---" and then the '-'
        size_t rest = col + 3;
        while (rest < eol && (text[rest] == ' ' || text[rest] == '\r')) ++rest;
        if (rest < eol && text[rest] != '#') {
          throw InputError(path, fmt::format("line {}", line),
                           fmt::format("expected nothing after \"{}\" on its line", text.substr(col, 3)));
        }
      }
      if (text.compare(col, 3, "---") == 0) {
        root_indent = -1;  // a new document
        after_end = false;
      } else if (after_end) {
        throw InputError(path, fmt::format("line {}", line), "expected \"---\" (a new document) after \"...\"");
      } else if (text.compare(col, 3, "...") == 0) {
        after_end = true;
      } else if (root_indent < 0) {
        root_indent = static_cast<int>(indent);
      }
    }
    pos = eol + 1;
  }
}

}  // namespace

StereoCalibration readStereoCalibration(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, "file", "expected an existing calibration file (not found)");
  if (!fs::is_regular_file(path, ec)) throw InputError(path, "file", "expected a regular file (is a directory or special file)");

  // OpenCV requires a "%YAML:1.0" first line and otherwise guesses XML; a hand-written YAML file
  // without it is accepted by adding the header (line numbers in errors are corrected).
  std::string text = readWholeFile(path);
  size_t first = 0;
  while (first < text.size() && std::isspace(static_cast<unsigned char>(text[first]))) ++first;
  if (first == text.size()) throw InputError(path, "file", "expected an OpenCV FileStorage YAML calibration (file is empty)");
  int line_offset = 0;
  if (!startsWith(text, first, "%YAML") && !startsWith(text, first, "<?xml") && !startsWith(text, first, "<opencv_storage") &&
      !startsWith(text, first, "{")) {
    text = "%YAML:1.0\n" + text;
    line_offset = 1;
  }

  if (!startsWith(text, first, "<") && !startsWith(text, first, "{")) checkOpenCvYamlTerminates(path, text, line_offset);

  cv::FileStorage fs;
  try {
    if (!fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY))
      throw InputError(path, "file", "expected an OpenCV FileStorage YAML file (could not be parsed)");
  } catch (const cv::Exception& e) {
    throwParseError(path, e, line_offset);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {  // e.g. std::length_error from the parser (found by fuzzing)
    throw InputError(path, "file", std::string("expected an OpenCV FileStorage YAML file (") + e.what() + ")");
  }

  try {
    StereoCalibration c;
    const std::string k_expected = "expected a 3x3 matrix";
    c.K1 = cv::Matx33d(readMatrixField(fs, path, "K1", k_expected, {{3, 3}}));
    checkK(path, "K1", c.K1);
    c.D1 = readDistortion(fs, path, "D1");
    c.K2 = cv::Matx33d(readMatrixField(fs, path, "K2", k_expected, {{3, 3}}));
    checkK(path, "K2", c.K2);
    c.D2 = readDistortion(fs, path, "D2");
    c.R = cv::Matx33d(readMatrixField(fs, path, "R", "expected a 3x3 rotation matrix", {{3, 3}}));
    checkR(path, c.R);
    const cv::Mat T = readMatrixField(fs, path, "T", "expected a 3x1 or 1x3 translation", {{3, 1}, {1, 3}});
    c.T = cv::Vec3d(T.at<double>(0), T.at<double>(1), T.at<double>(2));
    checkT(path, c.T);
    c.image_size = readImageSize(fs, path);
    return c;
  } catch (const cv::Exception& e) {  // defensive: OpenCV accessor failures on odd nodes
    throw InputError(path, "syntax", std::string("unexpected OpenCV error: ") + e.what());
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, "syntax", std::string("unexpected error reading the calibration: ") + e.what());
  }
}

void writeStereoCalibration(const std::string& path, const StereoCalibration& calib) {
  // Validate first so a written file is always readable. An empty D means "no distortion".
  auto normD = [&](const cv::Mat& D, const char* name) {
    if (D.empty()) return cv::Mat(cv::Mat::zeros(1, 5, CV_64F));
    cv::Mat d;
    D.convertTo(d, CV_64F);
    d = d.reshape(1, 1).clone();
    checkD(path, name, d);
    return d;
  };
  checkK(path, "K1", calib.K1);
  checkK(path, "K2", calib.K2);
  const cv::Mat D1 = normD(calib.D1, "D1"), D2 = normD(calib.D2, "D2");
  checkR(path, calib.R);
  checkT(path, calib.T);
  checkSize(path, calib.image_size);

  std::string text;
  try {
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    fs.writeComment(
        "lz stereo calibration, OpenCV convention (as cv::stereoCalibrate): a point X_cam0 in the left\n"
        "camera frame is X_cam1 = R X_cam0 + T in the right camera frame. K1, K2: camera matrices [px];\n"
        "D1, D2: distortion (k1 k2 p1 p2 [k3 ...]); T in metres (baseline = |T|); image_size: [width, height] px.");
    fs << "image_size" << calib.image_size;
    fs << "K1" << cv::Mat(calib.K1) << "D1" << D1;
    fs << "K2" << cv::Mat(calib.K2) << "D2" << D2;
    fs << "R" << cv::Mat(calib.R) << "T" << cv::Mat(calib.T);
    text = fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    throw InputError(path, "file", std::string("could not serialise the calibration: ") + e.what());
  }
  lz::OutFile out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(path, "file", "expected a writable path (cannot create the file)");
  out << text;
  out.close();
  if (!out) throw InputError(path, "file", "write failed (disk full or I/O error)");
}

}  // namespace lz::io

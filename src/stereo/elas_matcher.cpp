#include "lz/stereo/elas_matcher.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "lz/core/error.hpp"
#include "matcher_checks.hpp"

namespace lz::stereo {

namespace {

void require(bool ok, const char* key, const std::string& expected) {
  if (!ok) throw InputError("matcher", std::string("matcher.elas.") + key, expected);
}

/// Sum of absolute differences of two 16-byte descriptors.
inline int sad16(const uint8_t* a, const uint8_t* b) {
#if defined(__SSE2__)
  const __m128i s = _mm_sad_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(a)),
                                 _mm_loadu_si128(reinterpret_cast<const __m128i*>(b)));
  return _mm_cvtsi128_si32(s) + _mm_extract_epi16(s, 4);
#else
  int s = 0;
  for (int i = 0; i < 16; ++i) s += std::abs(static_cast<int>(a[i]) - static_cast<int>(b[i]));
  return s;
#endif
}

/// Texture of a descriptor: sum of |value - 128|.
inline int texture16(const uint8_t* a) {
  static const uint8_t kMid[16] = {128, 128, 128, 128, 128, 128, 128, 128, 128, 128, 128, 128, 128, 128, 128, 128};
  return sad16(a, kMid);
}

inline const uint8_t* descAt(const cv::Mat& desc, int u, int v) { return desc.ptr<uint8_t>(v) + 16 * static_cast<size_t>(u); }

/// LIBELAS's support match: four descriptors at (+-2, +-2) around (u, v), best and second-best
/// energy over the range, the uniqueness ratio. right: match from the right image (at u + d).
int supportMatch(const cv::Mat& d1, const cv::Mat& d2, int u, int v, bool right, const ElasConfig& cfg) {
  constexpr int kStep = 2, kWin = 3;
  const int w = d1.cols, h = d1.rows;
  if (u < kWin + kStep || u > w - kWin - 1 - kStep || v < kWin + kStep || v > h - kWin - 1 - kStep) return -1;
  const cv::Mat& a = right ? d2 : d1;  // the image we match from
  const cv::Mat& b = right ? d1 : d2;
  if (texture16(descAt(a, u, v)) < cfg.support_texture) return -1;
  const uint8_t* a1 = descAt(a, u - kStep, v - kStep);
  const uint8_t* a2 = descAt(a, u + kStep, v - kStep);
  const uint8_t* a3 = descAt(a, u - kStep, v + kStep);
  const uint8_t* a4 = descAt(a, u + kStep, v + kStep);
  const int d_min = std::max(cfg.disp_min, 0);
  const int d_max = std::min(cfg.disp_max, right ? w - u - kWin - kStep : u - kWin - kStep);
  if (d_max - d_min < 10) return -1;  // at least ten disparities to choose from
  int e1 = 1 << 30, e2 = 1 << 30, best = -1, second = -1;
  for (int d = d_min; d <= d_max; ++d) {
    const int uw = right ? u + d : u - d;
    const int e = sad16(a1, descAt(b, uw - kStep, v - kStep)) + sad16(a2, descAt(b, uw + kStep, v - kStep)) +
                  sad16(a3, descAt(b, uw - kStep, v + kStep)) + sad16(a4, descAt(b, uw + kStep, v + kStep));
    if (e < e1) {
      e2 = e1;
      second = best;
      e1 = e;
      best = d;
    } else if (e < e2) {
      e2 = e;
      second = d;
    }
  }
  if (best >= 0 && second >= 0 && static_cast<double>(e1) < cfg.support_threshold * static_cast<double>(e2)) return best;
  return -1;
}

/// Plane through three (u, v, d) points; false if they are (nearly) collinear in the image.
bool planeThrough(const cv::Point3d& p, const cv::Point3d& q, const cv::Point3d& r, double& a, double& b, double& c) {
  const double det = (q.x - p.x) * (r.y - p.y) - (r.x - p.x) * (q.y - p.y);
  if (std::abs(det) < 1e-9) return false;
  a = ((q.z - p.z) * (r.y - p.y) - (r.z - p.z) * (q.y - p.y)) / det;
  b = ((q.x - p.x) * (r.z - p.z) - (r.x - p.x) * (q.z - p.z)) / det;
  c = p.z - a * p.x - b * p.y;
  return true;
}

}  // namespace

ElasConfig elasPreset(const std::string& name) {
  ElasConfig c;  // robotics
  if (name == "robotics") return c;
  if (name == "middlebury") {
    c.preset = name;
    c.support_threshold = 0.95;
    c.add_corners = true;
    c.gamma = 5.0;
    c.sradius = 3;
    c.match_texture = 0;
    c.ipol_gap_width = 5000;
    c.filter = "median";
    return c;
  }
  throw InputError("matcher", "matcher.elas.preset", fmt::format("robotics or middlebury, got '{}'", name));
}

void validateElasConfig(const ElasConfig& c) {
  require(c.disp_min >= 0 && c.disp_max > c.disp_min + 10 && c.disp_max <= 1024, "disp_max",
          "a disparity range of more than 10 px, inside [0, 1024]");
  require(c.support_threshold > 0 && c.support_threshold <= 1, "support_threshold", "a ratio in (0, 1]");
  require(c.support_texture >= 0, "support_texture", "an integer >= 0");
  require(c.candidate_step >= 1 && c.candidate_step <= 64, "candidate_step", "an integer in [1, 64]");
  require(c.incon_window >= 0 && c.incon_window <= 32, "incon_window", "an integer in [0, 32]");
  require(c.incon_threshold >= 0, "incon_threshold", "an integer >= 0");
  require(c.incon_min_support >= 0, "incon_min_support", "an integer >= 0");
  require(c.grid_size >= 4 && c.grid_size <= 512, "grid_size", "an integer in [4, 512]");
  require(std::isfinite(c.beta) && c.beta > 0, "beta", "a number > 0");
  require(std::isfinite(c.gamma) && c.gamma > 0, "gamma", "a number > 0");
  require(std::isfinite(c.sigma) && c.sigma > 0, "sigma", "a number > 0");
  require(c.sradius >= 0 && c.sradius <= 32, "sradius", "an integer in [0, 32]");
  require(c.match_texture >= 0, "match_texture", "an integer >= 0");
  require(c.lr_threshold >= 0, "lr_threshold", "an integer >= 0");
  require(c.speckle_sim_threshold >= 0, "speckle_sim_threshold", "an integer >= 0");
  require(c.speckle_size >= 0, "speckle_size", "an integer >= 0 (0 = off)");
  require(c.ipol_gap_width >= 0, "ipol_gap_width", "an integer >= 0 (0 = off)");
  require(c.filter == "none" || c.filter == "median" || c.filter == "adaptive_mean", "filter",
          "one of: none, median, adaptive_mean");
}

namespace elas {

cv::Mat descriptors(const cv::Mat& grey) {
  cv::Mat desc;
  descriptors(grey, desc);
  return desc;
}

void descriptors(const cv::Mat& grey, cv::Mat& desc) {
  CV_Assert(grey.type() == CV_8UC1);
  cv::Mat du16, dv16, du, dv;
  cv::Sobel(grey, du16, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REPLICATE);
  cv::Sobel(grey, dv16, CV_16S, 0, 1, 3, 1, 0, cv::BORDER_REPLICATE);
  du16.convertTo(du, CV_8U, 0.25, 128);
  dv16.convertTo(dv, CV_8U, 0.25, 128);
  const int w = grey.cols, h = grey.rows;
  desc.create(grey.size(), CV_8UC(16));  // reused when the size is unchanged
  // The 2-pixel border has no descriptor: zero texture (every byte 128).
  cv::Mat flat = desc.reshape(1);
  for (const int v : {0, 1, h - 2, h - 1})
    if (v >= 0 && v < h) flat.row(v).setTo(128);
  for (int v = 0; v < h; ++v) {
    uint8_t* row = flat.ptr<uint8_t>(v);
    for (const int u : {0, 1, w - 2, w - 1})
      if (u >= 0 && u < w) std::fill(row + 16 * static_cast<size_t>(u), row + 16 * static_cast<size_t>(u) + 16, uint8_t{128});
  }
  tbb::parallel_for(tbb::blocked_range<int>(2, std::max(2, h - 2)), [&](const tbb::blocked_range<int>& r) {
    for (int v = r.begin(); v < r.end(); ++v) {
      const uint8_t *u0 = du.ptr<uint8_t>(v - 2), *u1 = du.ptr<uint8_t>(v - 1), *u2 = du.ptr<uint8_t>(v),
                    *u3 = du.ptr<uint8_t>(v + 1), *u4 = du.ptr<uint8_t>(v + 2);
      const uint8_t *v1 = dv.ptr<uint8_t>(v - 1), *v2 = dv.ptr<uint8_t>(v), *v3 = dv.ptr<uint8_t>(v + 1);
      uint8_t* out = desc.ptr<uint8_t>(v);
      for (int u = 2; u < w - 2; ++u) {
        uint8_t* o = out + 16 * static_cast<size_t>(u);  // every byte of the interior is written
        o[0] = u0[u];
        o[1] = u1[u - 2];
        o[2] = u1[u];
        o[3] = u1[u + 2];
        o[4] = u2[u - 1];
        o[5] = u2[u];
        o[6] = u2[u];
        o[7] = u2[u + 1];
        o[8] = u3[u - 2];
        o[9] = u3[u];
        o[10] = u3[u + 2];
        o[11] = u4[u];
        o[12] = v1[u];
        o[13] = v2[u - 1];
        o[14] = v2[u + 1];
        o[15] = v3[u];
      }
    }
  });
}

std::vector<SupportPoint> supportPoints(const cv::Mat& dl, const cv::Mat& dr, const ElasConfig& cfg) {
  const int step = cfg.candidate_step;
  const int gw = dl.cols / step, gh = dl.rows / step;
  cv::Mat can(gh, gw, CV_32S, cv::Scalar(-1));  // disparity per grid point, -1 = none
  tbb::parallel_for(tbb::blocked_range<int>(1, std::max(1, gh)), [&](const tbb::blocked_range<int>& r) {
    for (int vc = r.begin(); vc < r.end(); ++vc) {
      for (int uc = 1; uc < gw; ++uc) {
        const int u = uc * step, v = vc * step;
        const int d = supportMatch(dl, dr, u, v, false, cfg);
        if (d < 0) continue;
        const int d2 = supportMatch(dl, dr, u - d, v, true, cfg);
        if (d2 >= 0 && std::abs(d - d2) <= cfg.lr_threshold) can.at<int>(vc, uc) = d;
      }
    }
  });
  // Inconsistent: too few neighbours (within incon_window grid steps) of similar disparity.
  cv::Mat keep = can.clone();
  for (int vc = 0; vc < gh; ++vc) {
    for (int uc = 0; uc < gw; ++uc) {
      const int d = can.at<int>(vc, uc);
      if (d < 0) continue;
      int support = 0;
      for (int v2 = std::max(0, vc - cfg.incon_window); v2 <= std::min(gh - 1, vc + cfg.incon_window); ++v2)
        for (int u2 = std::max(0, uc - cfg.incon_window); u2 <= std::min(gw - 1, uc + cfg.incon_window); ++u2) {
          const int e = can.at<int>(v2, u2);
          support += e >= 0 && std::abs(d - e) <= cfg.incon_threshold;
        }
      if (support < cfg.incon_min_support) keep.at<int>(vc, uc) = -1;
    }
  }
  // Redundant: a point with a similar disparity within 5 grid steps on both sides, along a row
  // (then along a column) adds nothing to the triangulation (LIBELAS: distance 5, threshold 1).
  constexpr int kRedunDist = 5, kRedunThreshold = 1;
  for (const bool vertical : {false, true}) {
    const int n_outer = vertical ? gw : gh, n_inner = vertical ? gh : gw;
    for (int o = 0; o < n_outer; ++o) {
      for (int i = 0; i < n_inner; ++i) {
        int& d = vertical ? keep.at<int>(i, o) : keep.at<int>(o, i);
        if (d < 0) continue;
        bool both = true;
        for (const int dir : {-1, 1}) {
          bool found = false;
          for (int k = 1; k <= kRedunDist && !found; ++k) {
            const int j = i + dir * k;
            if (j < 0 || j >= n_inner) break;
            const int e = vertical ? keep.at<int>(j, o) : keep.at<int>(o, j);
            found = e >= 0 && std::abs(d - e) <= kRedunThreshold;
          }
          both = both && found;
        }
        if (both) d = -1;
      }
    }
  }
  std::vector<SupportPoint> pts;
  for (int vc = 0; vc < gh; ++vc)
    for (int uc = 0; uc < gw; ++uc)
      if (const int d = keep.at<int>(vc, uc); d >= 0) pts.push_back({uc * step, vc * step, d});
  if (cfg.add_corners && !pts.empty()) {
    // Each image corner takes the disparity of the nearest support point: the left image's corners,
    // and the right image's (at u = corner + d in the left image), so that both triangulations
    // reach their image's corners.
    const int w = dl.cols, h = dl.rows;
    const size_t n = pts.size();
    for (const bool right : {false, true}) {
      for (const cv::Point corner : {cv::Point(0, 0), cv::Point(w - 1, 0), cv::Point(0, h - 1), cv::Point(w - 1, h - 1)}) {
        size_t best = 0;
        long best_d2 = -1;
        for (size_t i = 0; i < n; ++i) {
          const long du = (right ? pts[i].u - pts[i].d : pts[i].u) - corner.x, dv = pts[i].v - corner.y;
          if (best_d2 < 0 || du * du + dv * dv < best_d2) {
            best = i;
            best_d2 = du * du + dv * dv;
          }
        }
        const int d = pts[best].d;
        pts.push_back({right ? corner.x + d : corner.x, corner.y, d});
      }
    }
  }
  return pts;
}

std::vector<Triangle> triangulate(const std::vector<SupportPoint>& pts, cv::Size size, bool right) {
  std::vector<Triangle> tris;
  if (pts.size() < 3) return tris;
  // Subdiv2D needs distinct points inside its rectangle: in the right image, points can coincide
  // (same row, same u - d); the first one is kept.
  const cv::Rect2f rect(-2.f, -2.f, static_cast<float>(size.width) + 4.f, static_cast<float>(size.height) + 4.f);
  // Subdiv2D drops triangles at points near its rectangle's edge (opencv/opencv#16763): a rectangle
  // far larger than the image keeps every point well inside it.
  cv::Subdiv2D sub(cv::Rect(-size.width, -size.height, 3 * size.width, 3 * size.height));
  std::map<std::pair<int, int>, int> index;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
    const int u = right ? pts[static_cast<size_t>(i)].u - pts[static_cast<size_t>(i)].d : pts[static_cast<size_t>(i)].u;
    const int v = pts[static_cast<size_t>(i)].v;
    if (!rect.contains(cv::Point2f(static_cast<float>(u), static_cast<float>(v)))) continue;
    // A regular grid is degenerate for Delaunay (co-circular, collinear): Subdiv2D then leaves holes.
    // A fixed sub-pixel jitter (under 0.02 px; the vertices are looked up rounded) avoids it.
    const uint32_t hsh = static_cast<uint32_t>(u) * 2654435761u ^ static_cast<uint32_t>(v) * 40503u;
    const float jx = 0.02f * (static_cast<float>(hsh & 1023u) / 1023.0f - 0.5f);
    const float jy = 0.02f * (static_cast<float>((hsh >> 10) & 1023u) / 1023.0f - 0.5f);
    if (index.emplace(std::make_pair(u, v), i).second) sub.insert(cv::Point2f(static_cast<float>(u) + jx, static_cast<float>(v) + jy));
  }
  std::vector<cv::Vec6f> list;
  sub.getTriangleList(list);
  tris.reserve(list.size());
  for (const auto& t : list) {
    int id[3];
    bool ok = true;
    for (int k = 0; k < 3 && ok; ++k) {
      const auto it = index.find({static_cast<int>(std::lround(t[2 * k])), static_cast<int>(std::lround(t[2 * k + 1]))});
      ok = it != index.end();
      if (ok) id[k] = it->second;
    }
    if (!ok) continue;  // a triangle with one of Subdiv2D's virtual outer vertices
    Triangle tri{id[0], id[1], id[2], 0, 0, 0};
    auto p3 = [&](int i) {
      const auto& p = pts[static_cast<size_t>(i)];
      return cv::Point3d(right ? p.u - p.d : p.u, p.v, p.d);
    };
    if (!planeThrough(p3(tri.a), p3(tri.b), p3(tri.c), tri.pa, tri.pb, tri.pc)) continue;
    tris.push_back(tri);
  }
  return tris;
}

cv::Mat rasterize(const std::vector<SupportPoint>& pts, const std::vector<Triangle>& tris, cv::Size size, bool right) {
  cv::Mat owner;
  rasterize(pts, tris, size, right, owner);
  return owner;
}

void rasterize(const std::vector<SupportPoint>& pts, const std::vector<Triangle>& tris, cv::Size size, bool right,
               cv::Mat& owner) {
  owner.create(size, CV_32S);
  owner.setTo(-1);
  for (int ti = 0; ti < static_cast<int>(tris.size()); ++ti) {
    const auto& t = tris[static_cast<size_t>(ti)];
    cv::Point2d p[3];
    const int ids[3] = {t.a, t.b, t.c};
    for (int k = 0; k < 3; ++k) {
      const auto& s = pts[static_cast<size_t>(ids[k])];
      p[k] = cv::Point2d(right ? s.u - s.d : s.u, s.v);
    }
    std::sort(p, p + 3, [](const cv::Point2d& a, const cv::Point2d& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
    auto lineAt = [](const cv::Point2d& a, const cv::Point2d& b, double u) {
      return b.x == a.x ? a.y : a.y + (b.y - a.y) * (u - a.x) / (b.x - a.x);
    };
    const int u0 = std::max(0, static_cast<int>(std::ceil(p[0].x))), u1 = std::min(size.width - 1, static_cast<int>(std::floor(p[2].x)));
    for (int u = u0; u <= u1; ++u) {
      const double ya = lineAt(p[0], p[2], u);
      const double yb = u < p[1].x ? lineAt(p[0], p[1], u) : lineAt(p[1], p[2], u);
      const int v0 = std::max(0, static_cast<int>(std::ceil(std::min(ya, yb) - 1e-9)));
      const int v1 = std::min(size.height - 1, static_cast<int>(std::floor(std::max(ya, yb) + 1e-9)));
      for (int v = v0; v <= v1; ++v) owner.at<int>(v, u) = ti;
    }
  }
  // Pixels outside every triangle (beyond the outermost support points, or where Subdiv2D left a
  // sliver: opencv/opencv#16763) take the nearest triangle along their row, else their column:
  // its plane still steers the match, which the grid candidates and the left-right check verify.
  auto fill = [](int* p, int n, ptrdiff_t stride) {
    int prev = -1;  // the last covered pixel
    for (int i = 0; i <= n; ++i) {
      if (i < n && p[i * stride] < 0) continue;
      for (int k = prev + 1; k < i; ++k) {  // the gap between prev and i (either may be missing)
        if (prev < 0 && i == n) break;
        p[k * stride] = (prev < 0 || (i < n && i - k < k - prev)) ? p[i * stride] : p[prev * stride];
      }
      prev = i;
    }
  };
  for (int v = 0; v < size.height; ++v) fill(owner.ptr<int>(v), size.width, 1);
  for (int u = 0; u < size.width; ++u) fill(owner.ptr<int>(0) + u, size.height, static_cast<ptrdiff_t>(owner.step1()));
}

cv::Mat denseMatch(const cv::Mat& dl, const cv::Mat& dr, const std::vector<SupportPoint>& pts, const ElasConfig& cfg,
                   bool right) {
  cv::Mat D, owner;
  denseMatch(dl, dr, pts, cfg, right, D, owner);
  return D;
}

void denseMatch(const cv::Mat& dl, const cv::Mat& dr, const std::vector<SupportPoint>& pts, const ElasConfig& cfg,
                bool right, cv::Mat& D, cv::Mat& owner) {
  const cv::Size size = dl.size();
  const int w = size.width, h = size.height;
  D.create(size, CV_32F);
  D.setTo(-1.0f);
  const std::vector<Triangle> tris = triangulate(pts, size, right);
  if (tris.empty()) return;
  rasterize(pts, tris, size, right, owner);

  // Candidate disparities per grid cell: every support point's d - 1 .. d + 1 in its cell, then
  // each cell takes the union of its 3 x 3 neighbourhood.
  const int gs = cfg.grid_size, gw = (w + gs - 1) / gs, gh = (h + gs - 1) / gs, nd = cfg.disp_max + 1;
  std::vector<uint8_t> mark(static_cast<size_t>(gw) * static_cast<size_t>(gh) * static_cast<size_t>(nd), 0);
  auto cell = [&](int gx, int gy) { return (static_cast<size_t>(gy) * static_cast<size_t>(gw) + static_cast<size_t>(gx)) * static_cast<size_t>(nd); };
  for (const auto& p : pts) {
    const int x = (right ? p.u - p.d : p.u) / gs, y = p.v / gs;
    if (x < 0 || x >= gw || y < 0 || y >= gh) continue;
    for (int d = std::max(0, p.d - 1); d <= std::min(cfg.disp_max, p.d + 1); ++d) mark[cell(x, y) + static_cast<size_t>(d)] = 1;
  }
  // The 3 x 3 union, separably: along x into `row`, then along y.
  std::vector<uint8_t> row(mark.size(), 0), dil(mark.size(), 0);
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx) {
      uint8_t* o = row.data() + cell(gx, gy);
      for (int x = std::max(0, gx - 1); x <= std::min(gw - 1, gx + 1); ++x) {
        const uint8_t* m = mark.data() + cell(x, gy);
        for (int d = 0; d < nd; ++d) o[d] |= m[d];
      }
    }
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx) {
      uint8_t* o = dil.data() + cell(gx, gy);
      for (int y = std::max(0, gy - 1); y <= std::min(gh - 1, gy + 1); ++y) {
        const uint8_t* m = row.data() + cell(gx, y);
        for (int d = 0; d < nd; ++d) o[d] |= m[d];
      }
    }
  std::vector<std::vector<int>> grid(static_cast<size_t>(gw) * static_cast<size_t>(gh));
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx) {
      auto& list = grid[static_cast<size_t>(gy) * static_cast<size_t>(gw) + static_cast<size_t>(gx)];
      const uint8_t* m = dil.data() + cell(gx, gy);
      for (int d = cfg.disp_min; d <= cfg.disp_max; ++d)
        if (m[d]) list.push_back(d);
    }

  // The plane prior as an energy bonus: (log(gamma) - log(gamma + exp(-dd^2 / 2 sigma^2))) / beta.
  std::vector<int> prior(static_cast<size_t>(nd) + 1);
  for (int dd = 0; dd <= nd; ++dd) {
    prior[static_cast<size_t>(dd)] = static_cast<int>(
        (std::log(cfg.gamma) - std::log(cfg.gamma + std::exp(-dd * dd / (2 * cfg.sigma * cfg.sigma)))) / cfg.beta);
  }
  // A triangle steeper than one disparity per pixel in u gets no prior (LIBELAS).
  std::vector<uint8_t> use_prior(tris.size());
  for (size_t i = 0; i < tris.size(); ++i) use_prior[i] = std::abs(tris[i].pa) < 1.0;

  constexpr int kWin = 2;
  const cv::Mat& a = right ? dr : dl;
  const cv::Mat& b = right ? dl : dr;
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& r) {
    for (int v = r.begin(); v < r.end(); ++v) {
      const int* own = owner.ptr<int>(v);
      float* out = D.ptr<float>(v);
      const int vl = std::clamp(v, 2, h - 3);  // descriptor row (LIBELAS clamps to the valid rows)
      const uint8_t* row_b = b.ptr<uint8_t>(vl);
      for (int u = kWin; u < w - kWin; ++u) {
        const int ti = own[u];
        if (ti < 0) continue;
        const uint8_t* da = descAt(a, u, vl);
        if (texture16(da) < cfg.match_texture) continue;
        const Triangle& t = tris[static_cast<size_t>(ti)];
        const int dp = cvRound(t.pa * u + t.pb * v + t.pc);
        const int dp_min = std::max(dp - cfg.sradius, cfg.disp_min), dp_max = std::min(dp + cfg.sradius, cfg.disp_max);
        const bool with_prior = use_prior[static_cast<size_t>(ti)] != 0;
        // Disparities whose match stays inside [kWin, w - kWin); the candidate lists are ascending.
        const int d_hi = right ? w - kWin - 1 - u : u - kWin;
        const uint8_t* at_u = row_b + 16 * static_cast<ptrdiff_t>(u);  // the other image's descriptor at u
        const ptrdiff_t step = right ? 16 : -16;                        // ... and at u +- d: at_u + step * d
        auto energy = [&](int d) {  // with the prior inside the plane's window; d in [0, d_hi]
          int e = sad16(da, at_u + step * d);
          if (with_prior && d >= dp_min && d <= dp_max) e += prior[static_cast<size_t>(std::abs(d - dp))];
          return e;
        };
        int best_e = std::numeric_limits<int>::max(), best_d = -1;
        for (const int d : grid[static_cast<size_t>(v / gs) * static_cast<size_t>(gw) + static_cast<size_t>(u / gs)]) {
          if (d > d_hi) break;
          if (d >= dp_min && d <= dp_max) continue;  // searched below, with the prior
          const int e = sad16(da, at_u + step * d);
          if (e < best_e) {
            best_e = e;
            best_d = d;
          }
        }
        for (int d = dp_min; d <= std::min(dp_max, d_hi); ++d) {
          const int e = energy(d);
          if (e < best_e) {
            best_e = e;
            best_d = d;
          }
        }
        if (best_d < 0) continue;
        float disp = static_cast<float>(best_d);
        if (cfg.subpixel && best_d > std::max(cfg.disp_min, 0) && best_d < std::min(cfg.disp_max, d_hi)) {
          const int em = energy(best_d - 1), ep = energy(best_d + 1);
          const double denom = static_cast<double>(em) - 2.0 * best_e + ep;
          if (denom > 0) {
            disp += static_cast<float>(std::clamp(0.5 * (em - ep) / denom, -0.5, 0.5));
          }
        }
        out[u] = disp;
      }
      // The 2-pixel border columns have no descriptor: they take the nearest computed column.
      if (w > 2 * kWin) {
        for (int u = 0; u < kWin; ++u) out[u] = out[kWin];
        for (int u = w - kWin; u < w; ++u) out[u] = out[w - kWin - 1];
      }
    }
  });
}

}  // namespace elas

namespace {

void leftRightCheck(cv::Mat& D1, const cv::Mat& D2, int threshold) {
  for (int v = 0; v < D1.rows; ++v) {
    float* a = D1.ptr<float>(v);
    const float* b = D2.ptr<float>(v);
    for (int u = 0; u < D1.cols; ++u) {
      if (a[u] < 0) continue;
      const int u2 = static_cast<int>(std::lround(u - a[u]));
      if (u2 < 0 || u2 >= D1.cols || b[u2] < 0 || std::abs(b[u2] - a[u]) > static_cast<float>(threshold)) a[u] = -1.0f;
    }
  }
}

void removeSpeckles(cv::Mat& D, const ElasConfig& cfg) {
  if (cfg.speckle_size <= 0) return;
  cv::Mat d16;
  D.convertTo(d16, CV_16S, 16.0);  // invalid -1 -> -16
  cv::filterSpeckles(d16, -16, cfg.speckle_size, 16 * cfg.speckle_sim_threshold);
  for (int v = 0; v < D.rows; ++v) {
    const int16_t* s = d16.ptr<int16_t>(v);
    float* d = D.ptr<float>(v);
    for (int u = 0; u < D.cols; ++u)
      if (s[u] == -16) d[u] = -1.0f;
  }
}

/// Fills runs of invalid pixels along one line: up to max_gap wide between two valid ends with the
/// mean of the ends when they are within 3 px of each other (else the smaller: the background);
/// fill_borders extends the first and last valid values to the line's ends.
void fillLine(float* d, int n, ptrdiff_t stride, int max_gap, bool fill_borders) {
  int last = -1;  // index of the last valid pixel
  for (int i = 0; i <= n; ++i) {
    const bool valid = i < n && d[i * stride] >= 0;
    if (!valid && i < n) continue;
    const int gap_start = last + 1, gap_end = i;  // invalid [gap_start, gap_end)
    if (gap_end > gap_start) {
      float value = -1.0f;
      if (last >= 0 && i < n) {
        if (gap_end - gap_start <= max_gap) {
          const float d1 = d[last * stride], d2 = d[i * stride];
          value = std::abs(d1 - d2) < 3.0f ? 0.5f * (d1 + d2) : std::min(d1, d2);
        }
      } else if (fill_borders && (last >= 0 || i < n)) {
        value = last >= 0 ? d[last * stride] : d[i * stride];
      }
      if (value >= 0)
        for (int k = gap_start; k < gap_end; ++k) d[k * stride] = value;
    }
    last = i;
  }
}

void interpolateGaps(cv::Mat& D, const ElasConfig& cfg) {
  if (cfg.ipol_gap_width <= 0) return;
  const bool borders = cfg.ipol_gap_width >= 1000;
  for (int v = 0; v < D.rows; ++v) fillLine(D.ptr<float>(v), D.cols, 1, cfg.ipol_gap_width, borders);
  cv::Mat t;  // the columns, as rows (cache-friendly)
  cv::transpose(D, t);
  for (int u = 0; u < t.rows; ++u) fillLine(t.ptr<float>(u), t.cols, 1, cfg.ipol_gap_width, borders);
  cv::transpose(t, D);
}

void filterMap(cv::Mat& D, const cv::Mat& grey, const ElasConfig& cfg) {
  if (cfg.filter == "median") {
    cv::Mat m;
    cv::medianBlur(D, m, 3);
    for (int v = 0; v < D.rows; ++v) {
      float* d = D.ptr<float>(v);
      const float* s = m.ptr<float>(v);
      for (int u = 0; u < D.cols; ++u)
        if (d[u] >= 0 && s[u] >= 0) d[u] = s[u];
    }
  } else if (cfg.filter == "adaptive_mean") {
    // Valid neighbours in 3 x 3 of similar disparity (within 2 px), weighted by intensity similarity.
    cv::Mat out = D.clone();
    float weight[256];
    for (int i = 0; i < 256; ++i) weight[i] = static_cast<float>(std::exp(-i / 4.0));
    tbb::parallel_for(tbb::blocked_range<int>(1, std::max(1, D.rows - 1)), [&](const tbb::blocked_range<int>& r) {
      for (int v = r.begin(); v < r.end(); ++v) {
        for (int u = 1; u < D.cols - 1; ++u) {
          const float dc = D.at<float>(v, u);
          if (dc < 0) continue;
          const int ic = grey.at<uint8_t>(v, u);
          float sw = 0, sd = 0;
          for (int dv = -1; dv <= 1; ++dv) {
            const float* drow = D.ptr<float>(v + dv);
            const uint8_t* grow = grey.ptr<uint8_t>(v + dv);
            for (int du = -1; du <= 1; ++du) {
              const float dn = drow[u + du];
              if (dn < 0 || std::abs(dn - dc) > 2.0f) continue;
              const float wgt = weight[std::abs(static_cast<int>(grow[u + du]) - ic)];
              sw += wgt;
              sd += wgt * dn;
            }
          }
          out.at<float>(v, u) = sd / sw;
        }
      }
    });
    D = out;
  }
}

}  // namespace

ElasMatcher::ElasMatcher(const MatcherConfig& matcher, const ElasConfig& cfg) : matcher_(matcher), cfg_(cfg) {
  cfg_.disp_min = matcher_.min_disparity;
  cfg_.disp_max = matcher_.min_disparity + matcher_.num_disparities - 1;
  validateElasConfig(cfg_);
}

Disparity ElasMatcher::compute(const cv::Mat& left, const cv::Mat& right) {
  detail::checkPair(left, right, matcher_);
  elas::descriptors(left, desc_l_);
  elas::descriptors(right, desc_r_);
  const std::vector<elas::SupportPoint> pts = elas::supportPoints(desc_l_, desc_r_, cfg_);
  cv::Mat D1;  // returned: a fresh buffer
  elas::denseMatch(desc_l_, desc_r_, pts, cfg_, false, D1, owner_);
  elas::denseMatch(desc_l_, desc_r_, pts, cfg_, true, d_right_, owner_);
  leftRightCheck(D1, d_right_, cfg_.lr_threshold);
  removeSpeckles(D1, cfg_);
  interpolateGaps(D1, cfg_);
  filterMap(D1, left, cfg_);
  Disparity out;
  out.valid = D1 >= static_cast<float>(std::max(cfg_.disp_min, 0));
  // As the other matchers: the left strip where the full range does not fit is never valid.
  out.valid.colRange(0, detail::leftBand(matcher_, left.cols)).setTo(0);
  out.disp_px = D1;
  out.disp_px.setTo(0.0f, out.valid == 0);
  return out;
}

}  // namespace lz::stereo

#include "lz/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_invoke.h>

#include "lz/core/error.hpp"
#include "lz/sim/seed.hpp"

namespace lz::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();


/// A smooth, monotonic log2 for positive normal doubles, within 0.01 (texture level of detail only;
/// avoids a libm call): exponent + a quadratic in the mantissa, exact at powers of two.
double fastLog2(double x) {
  uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const int e = static_cast<int>((bits >> 52) & 0x7FF) - 1023;
  bits = (bits & 0x000FFFFFFFFFFFFFULL) | 0x3FF0000000000000ULL;
  double m;  // mantissa in [1, 2)
  std::memcpy(&m, &bits, sizeof m);
  const double t = m - 1.0;
  return e + t * (1.3465 - 0.3465 * t);
}

void require(bool ok, const std::string& field, const std::string& expected) {
  if (!ok) throw InputError("scene", "sim.scene." + field, expected);
}

/// Doubles a periodic tile with bicubic interpolation (wrap-around borders, so it stays periodic).
cv::Mat upsample2Wrapped(const cv::Mat& src) {
  constexpr int pad = 3;
  cv::Mat padded, up;
  cv::copyMakeBorder(src, padded, pad, pad, pad, pad, cv::BORDER_WRAP);
  cv::resize(padded, up, cv::Size(padded.cols * 2, padded.rows * 2), 0, 0, cv::INTER_CUBIC);
  return up(cv::Rect(2 * pad, 2 * pad, src.cols * 2, src.rows * 2));  // a view into the padded result
}

/// Fractal noise tile of side n (power of two), periodic: white noise at base resolution, then for
/// each octave upsample x2 and add fresh white noise with the next amplitude (coarse to fine).
/// Normalised to zero mean, unit standard deviation.
void synthTile(int n, int base, const std::vector<double>& amps, uint64_t seed, float* out) {
  CV_Assert(base >= 1 && base <= n);
  cv::RNG rng(splitmix64(seed));
  cv::Mat dst(n, n, CV_32F, out);  // the last octave is written straight into the output
  cv::Mat cur = base == n ? dst : cv::Mat(base, base, CV_32F);
  rng.fill(cur, cv::RNG::UNIFORM, -1.0, 1.0);
  cur *= amps.at(0);
  size_t octave = 1;
  while (cur.cols < n) {
    const cv::Mat up = upsample2Wrapped(cur);
    cv::Mat next = up.cols == n ? dst : cv::Mat(up.size(), CV_32F);
    rng.fill(next, cv::RNG::UNIFORM, -1.0, 1.0);
    cv::scaleAdd(next, amps.at(std::min(octave, amps.size() - 1)), up, next);  // a*noise + up
    cur = next;
    ++octave;
  }
  cv::Scalar mean, stddev;
  cv::meanStdDev(dst, mean, stddev);
  const double inv_std = 1.0 / std::max(stddev[0], 1e-9);
  dst.convertTo(dst, CV_32F, inv_std, -mean[0] * inv_std);
  CV_Assert(dst.ptr<float>() == out);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Texture tiles

void HeightField::Tile::allocate(int side, double texel, int min_side) {
  n = side;
  log2n = 0;
  while ((1 << log2n) < n) ++log2n;
  CV_Assert((1 << log2n) == n && log2n <= 15 && min_side >= 1 && min_side <= n);
  texel_m = texel;
  inv_texel = 1.0 / texel;
  offset.clear();
  size_t total = 0;
  for (int s = n; s >= min_side; s /= 2) {
    offset.push_back(total);
    total += static_cast<size_t>(s) * static_cast<size_t>(s);
  }
  data.assign(total, 0.0f);
  max_level = static_cast<int>(offset.size()) - 1;
}

void HeightField::Tile::buildMips() {
  for (int l = 1; l <= max_level; ++l) {
    const int s = n >> l;
    const cv::Mat prev(2 * s, 2 * s, CV_32F, data.data() + offset[static_cast<size_t>(l - 1)]);
    cv::Mat cur(s, s, CV_32F, data.data() + offset[static_cast<size_t>(l)]);
    // Exact 2x2 box averages (INTER_AREA at a factor of 2): the pyramid stays periodic.
    cv::resize(prev, cur, cur.size(), 0, 0, cv::INTER_AREA);
  }
}

[[gnu::always_inline]] inline double HeightField::Tile::fetch(int level, double u, double v) const {
  // floor without a libm call (|u|, |v| are far below 2^31 texels).
  int iu = static_cast<int>(u), iv = static_cast<int>(v);
  iu -= static_cast<double>(iu) > u;
  iv -= static_cast<double>(iv) > v;
  const float au = static_cast<float>(u - iu), av = static_cast<float>(v - iv);
  const int shift = log2n - level;
  const unsigned mask = (1u << shift) - 1u;
  const unsigned u0 = static_cast<unsigned>(iu) & mask, u1 = static_cast<unsigned>(iu + 1) & mask;
  const unsigned r0 = (static_cast<unsigned>(iv) & mask) << shift;
  const unsigned r1 = (static_cast<unsigned>(iv + 1) & mask) << shift;
  const float* d = data.data() + offset[static_cast<size_t>(level)];
  const float a = d[r0 + u0], b = d[r0 + u1], c = d[r1 + u0], e = d[r1 + u1];
  const float top = a + au * (b - a), bot = c + au * (e - c);
  return top + av * (bot - top);
}

[[gnu::always_inline]] inline double HeightField::Tile::sample(double x_m, double y_m, double lod) const {
  // Level-0 texel i sits at x = i * texel_m; level-l texel j covers level-0 texels [j*2^l, (j+1)*2^l),
  // so u_l = (u_0 + 0.5) / 2^l - 0.5 and u_{l+1} = u_l / 2 - 0.25.
  const double u0 = x_m * inv_texel, v0 = y_m * inv_texel;
  if (!(lod > 0)) return fetch(0, u0, v0);
  const int l = lod >= max_level ? max_level : static_cast<int>(lod);
  static constexpr double kInvPow2[] = {1.0, 1.0 / 2, 1.0 / 4, 1.0 / 8, 1.0 / 16, 1.0 / 32, 1.0 / 64,
                                        1.0 / 128, 1.0 / 256, 1.0 / 512, 1.0 / 1024, 1.0 / 2048,
                                        1.0 / 4096, 1.0 / 8192, 1.0 / 16384, 1.0 / 32768};
  const double s = kInvPow2[l];
  const double ul = (u0 + 0.5) * s - 0.5, vl = (v0 + 0.5) * s - 0.5;
  const double a = fetch(l, ul, vl);
  const double f = lod - l;
  if (l == max_level || f < 1e-3) return a;
  return a + f * (fetch(l + 1, 0.5 * ul - 0.25, 0.5 * vl - 0.25) - a);
}

// ---------------------------------------------------------------------------------------------
// Scene

HeightField::HeightField(const SceneConfig& cfg) : cfg_(cfg) {
  const std::string& type = cfg_.type;
  if (type != "flat" && type != "slope" && type != "steps" && type != "box" && type != "textureless") {
    throw InputError("scene", "sim.scene.type", "one of flat|slope|steps|box|textureless");
  }
  require(std::isfinite(cfg_.slope_deg) && std::abs(cfg_.slope_deg) < 80.0, "slope_deg",
          "a slope in (-80, 80) degrees");
  require(std::isfinite(cfg_.ground_z_m), "ground_z_m", "a finite height");
  require(cfg_.texture_contrast >= 0.0 && cfg_.texture_contrast <= 1.0, "texture_contrast",
          "a value in [0, 1]");

  const double s = cfg_.slope_deg * kPi / 180.0;
  ground_slope_ = std::tan(s);
  ground_n_ = Eigen::Vector3d(-std::sin(s), 0.0, std::cos(s));
  ground_d_ = ground_n_.dot(Eigen::Vector3d(0, 0, cfg_.ground_z_m));

  const double g0 = cfg_.ground_z_m;
  if (type == "box") {
    require(cfg_.box_size_x_m > 0 && cfg_.box_size_y_m > 0, "box_size_x_m",
            "positive box footprint sizes");
    require(cfg_.box_height_m > 0, "box_height_m", "a positive box height");
    boxes_.push_back({-cfg_.box_size_x_m / 2, cfg_.box_size_x_m / 2, -cfg_.box_size_y_m / 2,
                      cfg_.box_size_y_m / 2, g0 + cfg_.box_height_m});
  } else if (type == "steps") {
    require(cfg_.step_count >= 1, "step_count", ">= 1");
    require(cfg_.step_run_m > 0, "step_run_m", "a positive tread depth");
    require(cfg_.step_rise_m > 0, "step_rise_m", "a positive rise");
    constexpr double half_width = 5.0;
    const double x_start = -0.5 * cfg_.step_count * cfg_.step_run_m;
    for (int k = 0; k < cfg_.step_count; ++k) {
      const double x0 = x_start + k * cfg_.step_run_m;
      boxes_.push_back({x0, x0 + cfg_.step_run_m, -half_width, half_width, g0 + k * cfg_.step_rise_m});
    }
  } else if (type == "textureless") {
    require(cfg_.textureless_half_m > 0, "textureless_half_m", "a positive half side");
  }
  if (!boxes_.empty()) {
    boxes_bound_ = boxes_.front();
    for (const BoxPrimitive& b : boxes_) {
      boxes_bound_.x0 = std::min(boxes_bound_.x0, b.x0);
      boxes_bound_.x1 = std::max(boxes_bound_.x1, b.x1);
      boxes_bound_.y0 = std::min(boxes_bound_.y0, b.y0);
      boxes_bound_.y1 = std::max(boxes_bound_.y1, b.y1);
      boxes_bound_.top_z = std::max(boxes_bound_.top_z, b.top_z);
    }
  }

  is_textureless_ = type == "textureless";
  // Texture: three wrapped fractal tiles with incommensurate periods.
  //  macro  : 256^2 at 0.1 m  (25.6 m period)  - large brightness patches
  //  coarse : 2048^2 at 5 mm  (10.24 m period) - 5 mm .. 1.3 m detail, mip-mapped
  //  fine   : 1024^2 at 1 mm  (1.024 m period) - 1 mm .. 16 mm detail, faded out with distance
  const uint64_t seed = splitmix64(cfg_.seed ^ 0x5EEDC0DE5EEDULL);
  tex_macro_.allocate(256, 0.1, 256);
  tex_coarse_.allocate(2048, 0.005, 16);
  tex_fine_.allocate(1024, 0.001, 16);
  tbb::parallel_invoke(
      [&] {
        synthTile(256, 4, {1.0, 1.0, 0.8, 0.6, 0.5, 0.4, 0.3}, seed + 1, tex_macro_.data.data());
        tex_macro_.buildMips();
      },
      [&] {
        synthTile(2048, 8, {1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.9, 0.8}, seed + 2, tex_coarse_.data.data());
        tex_coarse_.buildMips();
      },
      [&] {
        synthTile(1024, 64, {1.0, 1.0, 1.0, 0.9, 0.8}, seed + 3, tex_fine_.data.data());
        tex_fine_.buildMips();
      });
  fine_lod_offset_ = std::log2(tex_coarse_.texel_m / tex_fine_.texel_m);
}

double HeightField::height(double x, double y) const {
  double z = groundZ(x);
  for (const BoxPrimitive& b : boxes_) {
    if (x >= b.x0 && x <= b.x1 && y >= b.y0 && y <= b.y1) z = std::max(z, b.top_z);
  }
  return z;
}

bool HeightField::intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit& hit,
                            double max_t) const {
  double best_t = kInf;
  Eigen::Vector3d best_n = ground_n_;

  // Half-space n.p <= d_: entered where n.(o + t dir) = d_ with n.dir < 0, from outside.
  const double nd = ground_n_.dot(d);
  const double no = ground_n_.dot(o) - ground_d_;
  if (nd < 0 && no > 0) best_t = -no / nd;

  if (!boxes_.empty()) {
    const double inv_x = 1.0 / d.x(), inv_y = 1.0 / d.y();
    // Slab test of the ray against an x-y rectangle extruded from -inf to top_z. Returns the entry t
    // (> 0) and the entry axis (0 = x, 1 = y, 2 = top) or false.
    auto slab = [&](const BoxPrimitive& b, double& t_enter, int& axis) {
      double t0 = -kInf, t1 = kInf;
      axis = -1;
      // x slab
      if (d.x() != 0) {
        double ta = (b.x0 - o.x()) * inv_x, tb = (b.x1 - o.x()) * inv_x;
        if (ta > tb) std::swap(ta, tb);
        t0 = ta;
        t1 = tb;
        axis = 0;
      } else if (o.x() < b.x0 || o.x() > b.x1) {
        return false;
      }
      if (d.y() != 0) {
        double ta = (b.y0 - o.y()) * inv_y, tb = (b.y1 - o.y()) * inv_y;
        if (ta > tb) std::swap(ta, tb);
        if (ta > t0) {
          t0 = ta;
          axis = 1;
        }
        t1 = std::min(t1, tb);
      } else if (o.y() < b.y0 || o.y() > b.y1) {
        return false;
      }
      // z slab (-inf, top_z]
      if (d.z() != 0) {
        const double tt = (b.top_z - o.z()) / d.z();
        if (d.z() < 0) {
          if (tt > t0) {
            t0 = tt;
            axis = 2;
          }
        } else {
          t1 = std::min(t1, tt);
        }
      } else if (o.z() > b.top_z) {
        return false;
      }
      if (t0 > t1 || t0 <= 0 || axis < 0) return false;
      t_enter = t0;
      return true;
    };

    // Cull: the ray can only enter a box while it is below the highest top and before it reaches
    // the ground (or max_t); only boxes overlapping the ray's x-y extent over that span can be hit.
    double t_lo = 0;
    if (o.z() > boxes_bound_.top_z) t_lo = d.z() < 0 ? (boxes_bound_.top_z - o.z()) / d.z() : kInf;
    const double t_hi = std::min(best_t, max_t);
    if (t_lo <= t_hi) {
      const double xa = o.x() + t_lo * d.x(), xb = o.x() + t_hi * d.x();
      const double ya = o.y() + t_lo * d.y(), yb = o.y() + t_hi * d.y();
      const double x_min = std::min(xa, xb), x_max = std::max(xa, xb);
      const double y_min = std::min(ya, yb), y_max = std::max(ya, yb);
      double t_enter = 0;
      int axis = -1;
      for (const BoxPrimitive& b : boxes_) {
        if (b.x1 < x_min || b.x0 > x_max || b.y1 < y_min || b.y0 > y_max) continue;
        if (slab(b, t_enter, axis) && t_enter < best_t) {
          best_t = t_enter;
          if (axis == 0) {
            best_n = Eigen::Vector3d(d.x() > 0 ? -1.0 : 1.0, 0, 0);
          } else if (axis == 1) {
            best_n = Eigen::Vector3d(0, d.y() > 0 ? -1.0 : 1.0, 0);
          } else {
            best_n = Eigen::Vector3d::UnitZ();
          }
        }
      }
    }
  }

  if (!(best_t <= max_t)) return false;
  hit.t = best_t;
  hit.point = o + best_t * d;
  hit.normal = best_n;
  return true;
}

bool HeightField::textureless(double x, double y) const {
  return is_textureless_ && std::abs(x) <= cfg_.textureless_half_m &&
         std::abs(y) <= cfg_.textureless_half_m;
}

double HeightField::albedo(const Eigen::Vector3d& p, double footprint_m) const {
  const bool on_box = !boxes_.empty() && p.z() > groundZ(p.x()) + 1e-6;
  if (!on_box && textureless(p.x(), p.y())) return 0.55;
  // Texture coordinates: world x-y sheared by z, so vertical faces are textured too and box tops
  // show a different part of the pattern than the ground next to them.
  double u = p.x() + 0.8 * p.z();
  double v = p.y() + 0.6 * p.z();
  if (on_box) {
    u += 3.7;
    v += 1.3;
  }
  const double fp = std::max(footprint_m, 1e-5);
  // Mip level where a texel is ~1.4 pixels: detail finer than a pixel is filtered out.
  constexpr double kLodBias = 0.5;
  const double lod_c = fastLog2(fp * tex_coarse_.inv_texel) + kLodBias;
  const double lod_f = lod_c + fine_lod_offset_;
  double n = tex_coarse_.sample(u, v, lod_c) + 0.5 * tex_macro_.sample(u, v, 0.0);
  // The 1 mm layer fades out between 2 and 4 mm footprints (lod_f 1.5 .. 2.5).
  const double w_fine = std::clamp(2.5 - lod_f, 0.0, 1.0);
  if (w_fine > 0) n += 0.7 * w_fine * tex_fine_.sample(u, v, lod_f);
  double a = 0.5 + 0.15 * cfg_.texture_contrast * n;
  if (on_box) a *= 0.85;
  return std::clamp(a, 0.02, 0.98);
}

}  // namespace lz::sim

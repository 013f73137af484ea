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

/// A uniform double in [lo, hi) from (seed, index): placement randomness that is the same on every
/// platform (std:: distributions are not).
double uniformFromSeed(uint64_t seed, uint64_t index, double lo, double hi) {
  const uint64_t z = splitmix64(splitmix64(seed ^ 0x9E3779B97F4A7C15ULL) + index);
  return lo + (hi - lo) * static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
}

}  // namespace

const std::vector<std::string>& sceneTypes() {
  static const std::vector<std::string> kTypes = {"flat",  "slope",      "steps",  "box",    "textureless",
                                                  "grass", "tall_grass", "tarmac", "stones", "tables"};
  return kTypes;
}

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
  const std::vector<std::string>& types = sceneTypes();
  if (std::find(types.begin(), types.end(), type) == types.end()) {
    std::string list;
    for (const auto& t : types) list += (list.empty() ? "" : "|") + t;
    throw InputError("scene", "sim.scene.type", "one of " + list);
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
  } else if (type == "tables") {
    // Outdoor concrete tables with benches (the paper's Fig. 1 scene): a 1.8 x 0.8 m top at 0.75 m with
    // a 0.3 m bench at 0.45 m on each long side; one group under the drone (offset by the seed), one
    // beside it. Solids extruded down to the ground, which a downward camera cannot tell apart.
    const double ox = uniformFromSeed(cfg_.seed, 11, -0.3, 0.3), oy = uniformFromSeed(cfg_.seed, 12, -0.2, 0.2);
    for (const double gx : {0.0, 2.6}) {
      const double x0 = ox + gx - 0.9, x1 = ox + gx + 0.9;
      boxes_.push_back({x0, x1, oy - 0.4, oy + 0.4, g0 + 0.75});
      boxes_.push_back({x0, x1, oy + 0.6, oy + 0.9, g0 + 0.45});
      boxes_.push_back({x0, x1, oy - 0.9, oy - 0.6, g0 + 0.45});
    }
  } else if (type == "stones") {
    require(cfg_.stone_count >= 1 && cfg_.stone_count <= 10000, "stone_count", "1..10000 stones");
    require(cfg_.stone_major_m > 0.01 && cfg_.stone_major_m < 5, "stone_major_m", "a major axis in (0.01, 5) m");
    require(cfg_.stone_area_half_m > 0 && cfg_.stone_area_half_m < 100, "stone_area_half_m",
            "a half side in (0, 100) m");
    require(ground_slope_ == 0.0, "slope_deg", "0 for stones (they lie on flat ground)");
    placeStones();
  } else if (type == "grass" || type == "tall_grass") {
    require(cfg_.grass_height_m >= 0 && cfg_.grass_height_m <= 2, "grass_height_m", "a blade height in [0, 2] m");
    buildRelief(cfg_.grass_height_m > 0 ? cfg_.grass_height_m : (type == "grass" ? 0.08 : 0.30));
  }
  if (type == "tarmac") {
    // Metalled road: dark, fine aggregate, little large-scale variation.
    tex_mean_ = 0.33;
    tex_amp_ = 0.11;
    w_macro_ = 0.15;
    w_coarse_ = 0.8;
    w_fine_ = 1.3;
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
  double z = groundZ(x) + reliefHeight(x, y);
  for (const BoxPrimitive& b : boxes_) {
    if (x >= b.x0 && x <= b.x1 && y >= b.y0 && y <= b.y1) z = std::max(z, b.top_z);
  }
  for (const StonePrimitive& st : stones_) {
    const double qx = x - st.cx, qy = y - st.cy;
    const double lx = (st.cos_yaw * qx + st.sin_yaw * qy) / st.a;
    const double ly = (-st.sin_yaw * qx + st.cos_yaw * qy) / st.b;
    const double r2 = lx * lx + ly * ly;
    if (r2 < 1.0) z = std::max(z, st.cz + st.c * std::sqrt(1.0 - r2));
  }
  return z;
}

double HeightField::reliefHeight(double x, double y) const {
  if (relief_.empty()) return 0.0;
  const double u = x * relief_inv_texel_, v = y * relief_inv_texel_;
  const double fu0 = std::floor(u), fv0 = std::floor(v);
  const int i = static_cast<int>(fu0), j = static_cast<int>(fv0);
  const double fu = u - fu0, fv = v - fv0;
  const double h00 = reliefAt(i, j), h10 = reliefAt(i + 1, j), h01 = reliefAt(i, j + 1), h11 = reliefAt(i + 1, j + 1);
  return h00 + (h10 - h00) * fu + (h01 - h00) * fv + (h00 - h10 - h01 + h11) * fu * fv;
}

void HeightField::placeStones() {
  // Elliptical stones, major axis stone_major_m: minor 55..85 % of it, cap height 60..100 % of the
  // semi-major axis with a fifth of it buried. One lies near the origin; the rest are spread without
  // overlaps (bounded tries, so a crowded area just gets fewer stones).
  uint64_t k = 100;
  auto uni = [&](double lo, double hi) { return uniformFromSeed(cfg_.seed, k++, lo, hi); };
  const double half = cfg_.stone_area_half_m;
  for (int tries = 0; static_cast<int>(stones_.size()) < cfg_.stone_count && tries < 50 * cfg_.stone_count; ++tries) {
    StonePrimitive st{};
    st.a = 0.5 * cfg_.stone_major_m;
    st.b = st.a * uni(0.55, 0.85);
    st.c = st.a * uni(0.6, 1.0);
    st.yaw_rad = uni(-kPi, kPi);
    st.cos_yaw = std::cos(st.yaw_rad);
    st.sin_yaw = std::sin(st.yaw_rad);
    const double r = stones_.empty() ? 0.15 : half;
    st.cx = uni(-r, r);
    st.cy = uni(-r, r);
    st.cz = cfg_.ground_z_m - 0.2 * st.c;
    st.bound_r = st.a;
    bool overlaps = false;
    for (const StonePrimitive& o : stones_) {
      overlaps = overlaps || std::hypot(o.cx - st.cx, o.cy - st.cy) < o.a + st.a + 0.02;
    }
    if (!overlaps) stones_.push_back(st);
  }
}

void HeightField::buildRelief(double blade_height_m) {
  // Grass: a periodic height grid at 3 mm (6.1 m period), fractal with most of its energy at the
  // finest octaves so that blades are a few texels wide; h = H * clamp(0.5 + 0.25 n, 0, 1), i.e. RMS
  // about H / 4 above a mean of H / 2.
  relief_n_ = 2048;
  relief_texel_m_ = 0.003;
  relief_inv_texel_ = 1.0 / relief_texel_m_;
  relief_.assign(static_cast<size_t>(relief_n_) * static_cast<size_t>(relief_n_), 0.0f);
  synthTile(relief_n_, 32, {0.3, 0.3, 0.4, 0.6, 0.8, 1.0, 1.0}, splitmix64(cfg_.seed ^ 0x6A55ULL), relief_.data());
  relief_max_ = 0;
  for (float& h : relief_) {
    h = static_cast<float>(blade_height_m * std::clamp(0.5 + 0.25 * static_cast<double>(h), 0.0, 1.0));
    relief_max_ = std::max(relief_max_, static_cast<double>(h));
  }
}

bool HeightField::intersectRelief(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_lo, double t_hi,
                                  double& t_out, Eigen::Vector3d& normal) const {
  // 2-D DDA through the relief grid's cells along the ray; inside a cell the bilinear surface minus
  // the ray's height above the ground plane is a quadratic in t, solved exactly.
  const double s = relief_texel_m_, inv = relief_inv_texel_;
  const double G0 = o.z() - cfg_.ground_z_m - ground_slope_ * o.x(), G1 = d.z() - ground_slope_ * d.x();
  double t = t_lo;
  const double u_start = (o.x() + t * d.x()) * inv, v_start = (o.y() + t * d.y()) * inv;
  int i = static_cast<int>(std::floor(u_start)), j = static_cast<int>(std::floor(v_start));
  const int di = d.x() > 0 ? 1 : -1, dj = d.y() > 0 ? 1 : -1;
  const double dtu = d.x() != 0 ? s / std::abs(d.x()) : kInf, dtv = d.y() != 0 ? s / std::abs(d.y()) : kInf;
  double tu = d.x() != 0 ? ((i + (d.x() > 0 ? 1 : 0)) * s - o.x()) / d.x() : kInf;
  double tv = d.y() != 0 ? ((j + (d.y() > 0 ? 1 : 0)) * s - o.y()) / d.y() : kInf;
  const double a1 = d.x() * inv, b1 = d.y() * inv;
  for (int guard = 0; guard < 4000000 && t <= t_hi; ++guard) {
    const double t_exit = std::min({tu, tv, t_hi});
    const double len = t_exit - t;
    const double h00 = reliefAt(i, j), h10 = reliefAt(i + 1, j), h01 = reliefAt(i, j + 1), h11 = reliefAt(i + 1, j + 1);
    const double dx = h10 - h00, dy = h01 - h00, e = h00 - h10 - h01 + h11;
    const double a0 = (o.x() + t * d.x()) * inv - i, b0 = (o.y() + t * d.y()) * inv - j;
    // f(q) = G(t + q) - h(t + q) = c0 + c1 q + c2 q^2 for q in [0, len].
    const double c0 = G0 + G1 * t - (h00 + dx * a0 + dy * b0 + e * a0 * b0);
    const double c1 = G1 - (dx * a1 + dy * b1 + e * (a0 * b1 + a1 * b0));
    const double c2 = -e * a1 * b1;
    auto f = [&](double q) { return c0 + q * (c1 + q * c2); };
    double q_hit = -1;
    if (c0 <= 0) {
      q_hit = 0;
    } else if (f(len) <= 0 || c2 != 0) {
      double r1 = kInf, r2 = kInf;
      if (std::abs(c2) < 1e-14 * (std::abs(c1) + 1e-300)) {
        if (c1 < 0) r1 = -c0 / c1;
      } else {
        const double disc = c1 * c1 - 4 * c2 * c0;
        if (disc >= 0) {
          const double qq = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
          if (qq != 0) {
            r1 = qq / c2;
            r2 = c0 / qq;
          }
        }
      }
      for (const double r : {std::min(r1, r2), std::max(r1, r2)}) {
        if (r >= 0 && r <= len) {
          q_hit = r;
          break;
        }
      }
      if (q_hit < 0 && f(len) <= 0) {  // rounding at a cell edge: bisect
        double lo = 0, hi = len;
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (lo + hi);
          (f(mid) <= 0 ? hi : lo) = mid;
        }
        q_hit = hi;
      }
    }
    if (q_hit >= 0) {
      t_out = t + q_hit;
      const double fu = std::clamp(a0 + a1 * q_hit, 0.0, 1.0), fv = std::clamp(b0 + b1 * q_hit, 0.0, 1.0);
      const double gx = ground_slope_ + (dx + e * fv) * inv, gy = (dy + e * fu) * inv;
      normal = Eigen::Vector3d(-gx, -gy, 1.0).normalized();
      return true;
    }
    if (t_exit >= t_hi) break;
    t = t_exit;
    if (tu <= tv) {
      i += di;
      tu += dtu;
    } else {
      j += dj;
      tv += dtv;
    }
  }
  return false;
}

void HeightField::intersectStones(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& best_t,
                                  Eigen::Vector3d& normal) const {
  for (const StonePrimitive& st : stones_) {
    const Eigen::Vector3d q = o - Eigen::Vector3d(st.cx, st.cy, st.cz);
    // Into the stone's frame, scaled to the unit sphere.
    const Eigen::Vector3d O((st.cos_yaw * q.x() + st.sin_yaw * q.y()) / st.a,
                            (-st.sin_yaw * q.x() + st.cos_yaw * q.y()) / st.b, q.z() / st.c);
    const Eigen::Vector3d D((st.cos_yaw * d.x() + st.sin_yaw * d.y()) / st.a,
                            (-st.sin_yaw * d.x() + st.cos_yaw * d.y()) / st.b, d.z() / st.c);
    const double A = D.squaredNorm(), B = O.dot(D), C = O.squaredNorm() - 1.0;
    if (C <= 0) continue;  // the origin is inside this stone
    const double disc = B * B - A * C;
    if (disc < 0 || B >= 0) continue;  // missed, or moving away
    const double t0 = C / (-B + std::sqrt(disc));  // nearer root, cancellation-free
    if (!(t0 > 0 && t0 < best_t)) continue;
    const Eigen::Vector3d L = O + t0 * D;  // on the unit sphere
    if (L.z() * st.c + st.cz < groundZ(o.x() + t0 * d.x()) + reliefHeight(o.x() + t0 * d.x(), o.y() + t0 * d.y())) {
      continue;  // the part of the ellipsoid under the ground: the ground is hit first
    }
    best_t = t0;
    // Gradient of the ellipsoid function in the stone frame, back to world.
    const double gx = L.x() / st.a, gy = L.y() / st.b, gz = L.z() / st.c;
    normal = Eigen::Vector3d(st.cos_yaw * gx - st.sin_yaw * gy, st.sin_yaw * gx + st.cos_yaw * gy, gz).normalized();
  }
}

bool HeightField::intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit& hit,
                            double max_t) const {
  double best_t = kInf;
  Eigen::Vector3d best_n = ground_n_;

  // Half-space n.p <= d_: entered where n.(o + t dir) = d_ with n.dir < 0, from outside.
  const double nd = ground_n_.dot(d);
  const double no = ground_n_.dot(o) - ground_d_;
  if (nd < 0 && no > 0) best_t = -no / nd;
  if (!relief_.empty()) {
    // The relief lies between the ground plane and relief_max_ above it (vertically).
    const double G0 = o.z() - cfg_.ground_z_m - ground_slope_ * o.x(), G1 = d.z() - ground_slope_ * d.x();
    double t_lo = 0, t_hi = -1;
    if (G1 < 0) {
      t_lo = std::max(0.0, (relief_max_ - G0) / G1);
      t_hi = -G0 / G1;
    } else if (G0 >= 0 && G0 <= relief_max_) {
      t_hi = G1 > 0 ? (relief_max_ - G0) / G1 : max_t;
    }
    t_hi = std::min(t_hi, max_t);
    double t_r = 0;
    Eigen::Vector3d n_r;
    if (t_hi >= t_lo && intersectRelief(o, d, t_lo, t_hi, t_r, n_r) && t_r <= best_t) {
      best_t = t_r;
      best_n = n_r;
    }
  }
  if (!stones_.empty()) intersectStones(o, d, best_t, best_n);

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
  const double relief_h = reliefHeight(p.x(), p.y());
  const bool on_box = (!boxes_.empty() || !stones_.empty()) && p.z() > groundZ(p.x()) + relief_h + 1e-6;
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
  double n = w_coarse_ * tex_coarse_.sample(u, v, lod_c) + w_macro_ * tex_macro_.sample(u, v, 0.0);
  // The 1 mm layer fades out between 2 and 4 mm footprints (lod_f 1.5 .. 2.5).
  const double w_fine = std::clamp(2.5 - lod_f, 0.0, 1.0);
  if (w_fine > 0) n += w_fine_ * w_fine * tex_fine_.sample(u, v, lod_f);
  double a = tex_mean_ + tex_amp_ * cfg_.texture_contrast * n;
  if (!relief_.empty() && !on_box) {
    // Grass: blade tips catch more light than the soil between them.
    a = 0.18 + 0.5 * relief_h / relief_max_ + 0.4 * (a - tex_mean_);
  }
  if (on_box) a = stones_.empty() ? 0.85 * a : 0.62 + 0.8 * (a - tex_mean_);
  return std::clamp(a, 0.02, 0.98);
}

}  // namespace lz::sim

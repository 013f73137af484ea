#include "lz/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "lz/core/error.hpp"
#include "lz/sim/seed.hpp"
#include "lz/sim/sim_parallel.hpp"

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

/// sin(x) without a libm call, within 4e-6 (texture motion only): range reduction to [-pi/2, pi/2]
/// and a degree-9 Taylor polynomial. Pure arithmetic, so the same on every platform.
double fastSin(double x) {
  constexpr double kTwoPi = 2 * kPi, kInvTwoPi = 1.0 / kTwoPi;
  const double k = x * kInvTwoPi;
  const double kr = static_cast<double>(static_cast<int64_t>(k + (k >= 0 ? 0.5 : -0.5)));
  double y = x - kr * kTwoPi;  // [-pi, pi]
  if (y > 0.5 * kPi) {
    y = kPi - y;
  } else if (y < -0.5 * kPi) {
    y = -kPi - y;
  }
  const double y2 = y * y;
  return y * (1.0 + y2 * (-1.0 / 6 + y2 * (1.0 / 120 + y2 * (-1.0 / 5040 + y2 * (1.0 / 362880)))));
}

/// floor() as an int without a libm call (|x| far below 2^31).
inline int floorInt(double x) {
  const int i = static_cast<int>(x);
  return i - (static_cast<double>(i) > x);
}

/// A uniform double in [0, 1) from 16 bits of a hash.
inline double unit16(uint64_t h, int shift) { return static_cast<double>((h >> shift) & 0xFFFF) * (1.0 / 65536.0); }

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

/// A 2-D DDA over square cells of side `cell` along the ray o + t d (x-y only): (i, j) is the
/// current cell, exit() where the ray leaves it, step() moves to the next cell.
struct GridWalk {
  int i, j, di, dj;
  double tu, tv, dtu, dtv;
  GridWalk(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t, double cell) {
    const double inv = 1.0 / cell;
    i = static_cast<int>(std::floor((o.x() + t * d.x()) * inv));
    j = static_cast<int>(std::floor((o.y() + t * d.y()) * inv));
    di = d.x() > 0 ? 1 : -1;
    dj = d.y() > 0 ? 1 : -1;
    dtu = d.x() != 0 ? cell / std::abs(d.x()) : kInf;
    dtv = d.y() != 0 ? cell / std::abs(d.y()) : kInf;
    tu = d.x() != 0 ? ((i + (d.x() > 0 ? 1 : 0)) * cell - o.x()) / d.x() : kInf;
    tv = d.y() != 0 ? ((j + (d.y() > 0 ? 1 : 0)) * cell - o.y()) / d.y() : kInf;
  }
  double exit() const { return std::min(tu, tv); }
  void step() {
    if (tu <= tv) {
      i += di;
      tu += dtu;
    } else {
      j += dj;
      tv += dtv;
    }
  }
};

}  // namespace

const std::vector<std::string>& sceneTypes() {
  static const std::vector<std::string> kTypes = {"flat",   "slope",  "steps", "box",   "textureless",
                                                  "grass",  "tall_grass", "tarmac", "stones", "tables",
                                                  "chairs", "water",  "leaves", "trees"};
  return kTypes;
}

double downwashStrength(double altitude_m, double onset_alt_m) {
  if (!(altitude_m < onset_alt_m + 0.75)) return 0.0;  // also NaN
  const double x = std::min((onset_alt_m + 0.75 - altitude_m) / 1.5, 1.0);
  return x * x * (3.0 - 2.0 * x) * (1.0 + 0.5 * std::max(0.0, onset_alt_m - 0.75 - altitude_m));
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
  require(cfg_.downwash_alt_m >= 0 && cfg_.downwash_alt_m <= 100, "downwash_alt_m", "an altitude in [0, 100] m");
  wind_cx_ = std::cos(uniformFromSeed(cfg_.seed, 21, -kPi, kPi));
  wind_cy_ = std::sin(uniformFromSeed(cfg_.seed, 21, -kPi, kPi));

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
  } else if (type == "chairs") {
    // Outdoor lounge chairs on a lawn (the paper's Table 3 "Chair" row): each a 0.6 x 1.2 m seat at
    // 0.35 m and a backrest reclined over 0.5 m, rising from 0.45 to 0.85 m in four steps (a height
    // field has no overhangs: the legs and the gap under the seat are solid). One chair under the
    // drone (offset and turned by the seed), two beside it. Boxes are axis-aligned, so a chair is
    // either along x or along y.
    const double ox = uniformFromSeed(cfg_.seed, 11, -0.25, 0.25), oy = uniformFromSeed(cfg_.seed, 12, -0.25, 0.25);
    const bool along_y = uniformFromSeed(cfg_.seed, 13, 0.0, 1.0) < 0.5;
    auto chair = [&](double cx, double cy, bool flip) {
      // In chair coordinates: a = along the chair (seat from -0.85 to 0.35, backrest 0.35..0.85),
      // b = across it; flip puts the backrest at the other end.
      auto add = [&](double a0, double a1, double top) {
        if (flip) {  // mirror: [a0, a1] -> [-a1, -a0]
          const double m0 = -a1, m1 = -a0;
          a0 = m0;
          a1 = m1;
        }
        const double b0 = -0.3, b1 = 0.3;
        if (along_y) boxes_.push_back({cx + b0, cx + b1, cy + a0, cy + a1, g0 + top});
        else boxes_.push_back({cx + a0, cx + a1, cy + b0, cy + b1, g0 + top});
      };
      add(-0.85, 0.35, 0.35);
      for (int k = 0; k < 4; ++k) add(0.35 + 0.125 * k, 0.35 + 0.125 * (k + 1), 0.45 + 0.4 * (k + 0.5) / 4.0);
    };
    chair(ox, oy, uniformFromSeed(cfg_.seed, 14, 0.0, 1.0) < 0.5);
    const double side = along_y ? 1.0 : 0.0;  // neighbours stand beside the chair, across its length
    chair(ox + 1.0 * side, oy + 1.0 * (1 - side), false);
    chair(ox - 1.0 * side, oy - 1.0 * (1 - side), true);
    // Lawn: mid grey, more fine detail than soil, little large-scale variation.
    tex_mean_ = 0.42;
    tex_amp_ = 0.16;
    w_macro_ = 0.3;
    w_fine_ = 1.1;
  } else if (type == "stones") {
    require(cfg_.stone_count >= 1 && cfg_.stone_count <= 10000, "stone_count", "1..10000 stones");
    require(cfg_.stone_major_m > 0.01 && cfg_.stone_major_m < 5, "stone_major_m", "a major axis in (0.01, 5) m");
    require(cfg_.stone_area_half_m > 0 && cfg_.stone_area_half_m < 100, "stone_area_half_m",
            "a half side in (0, 100) m");
    require(ground_slope_ == 0.0, "slope_deg", "0 for stones (they lie on flat ground)");
    placeStones();
  } else if (type == "grass" || type == "tall_grass") {
    require(cfg_.grass_height_m >= 0 && cfg_.grass_height_m <= 2, "grass_height_m", "a blade height in [0, 2] m");
    require(cfg_.grass_sway_m >= 0 && cfg_.grass_sway_m <= 0.5, "grass_sway_m", "a sway in [0, 0.5] m (0 = auto)");
    const double blade = cfg_.grass_height_m > 0 ? cfg_.grass_height_m : (type == "grass" ? 0.08 : 0.30);
    buildRelief(blade);
    sway_m_ = cfg_.grass_sway_m > 0 ? cfg_.grass_sway_m : 0.015 * blade;
    motion_ = Motion::Grass;
  } else if (type == "water") {
    require(cfg_.water_radius_m > 0 && cfg_.water_radius_m <= 1000, "water_radius_m", "a radius in (0, 1000] m");
    require(cfg_.water_ripple_m >= 0 && cfg_.water_ripple_m <= 0.2, "water_ripple_m", "an amplitude in [0, 0.2] m");
    require(cfg_.water_wavelength_m >= 0.02 && cfg_.water_wavelength_m <= 10, "water_wavelength_m",
            "a wavelength in [0.02, 10] m");
    require(cfg_.water_wave_hz >= 0 && cfg_.water_wave_hz <= 20, "water_wave_hz", "a frequency in [0, 20] Hz");
    require(cfg_.water_drift_mps >= 0 && cfg_.water_drift_mps <= 2, "water_drift_mps", "a speed in [0, 2] m/s");
    require(cfg_.water_wobble_m >= 0 && cfg_.water_wobble_m <= 0.1, "water_wobble_m", "an amplitude in [0, 0.1] m");
    require(ground_slope_ == 0.0, "slope_deg", "0 for water (a level surface)");
    motion_ = Motion::Water;
  } else if (type == "leaves") {
    require(cfg_.leaf_size_m >= 0.005 && cfg_.leaf_size_m <= 0.3, "leaf_size_m", "a leaf length in [0.005, 0.3] m");
    require(cfg_.leaf_density_m2 >= 1 && cfg_.leaf_density_m2 <= 20000, "leaf_density_m2",
            "a density in [1, 20000] leaves per m^2");
    require(cfg_.leaf_area_half_m > 0 && cfg_.leaf_area_half_m <= 50, "leaf_area_half_m", "a half side in (0, 50] m");
    require(cfg_.leaf_blow_mps >= 0 && cfg_.leaf_blow_mps <= 5, "leaf_blow_mps", "a speed in [0, 5] m/s");
    require(ground_slope_ == 0.0, "slope_deg", "0 for leaves (they lie on level ground)");
    placeLeaves();
    motion_ = Motion::Leaves;
  } else if (type == "trees") {
    require(cfg_.tree_top_m >= 0.3 && cfg_.tree_top_m <= 30, "tree_top_m", "a crown top in [0.3, 30] m");
    require(cfg_.tree_crown_radius_m >= 0.1 && cfg_.tree_crown_radius_m <= 20, "tree_crown_radius_m",
            "a crown radius in [0.1, 20] m");
    require(cfg_.tree_count >= 1 && cfg_.tree_count <= 100, "tree_count", "1..100 crowns");
    require(cfg_.tree_leaf_motion_m >= 0 && cfg_.tree_leaf_motion_m <= 0.2, "tree_leaf_motion_m",
            "an amplitude in [0, 0.2] m");
    require(ground_slope_ == 0.0, "slope_deg", "0 for trees (they stand on level ground)");
    placeCrowns();
    motion_ = Motion::Trees;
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
  parallelInvoke(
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
  for (const CrownPrimitive& cr : crowns_) {
    const double qx = x - cr.cx, qy = y - cr.cy;
    const double lx = (cr.cos_yaw * qx + cr.sin_yaw * qy) * cr.inv_a;
    const double ly = (-cr.sin_yaw * qx + cr.cos_yaw * qy) * cr.inv_b;
    const double r2 = lx * lx + ly * ly;
    if (r2 <= 1.0) z = std::max(z, cr.cz + cr.c * std::sqrt(1.0 - r2));  // the cap; its wall below cz at r = 1
  }
  return z;
}

bool HeightField::nonrigid(double x, double y) const {
  if (motion_ == Motion::Water) return x * x + y * y <= cfg_.water_radius_m * cfg_.water_radius_m;
  for (const CrownPrimitive& cr : crowns_) {
    const double qx = x - cr.cx, qy = y - cr.cy;
    const double lx = (cr.cos_yaw * qx + cr.sin_yaw * qy) * cr.inv_a;
    const double ly = (-cr.sin_yaw * qx + cr.cos_yaw * qy) * cr.inv_b;
    if (lx * lx + ly * ly <= 1.0) return true;
  }
  return false;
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
  // Large elliptical stones, major axis stone_major_m: minor 55..85 % of it, vertical semi-axis
  // 100..140 % of the semi-major axis with 10 % of it buried (caps of 13.5..19 cm for 0.3 m stones).
  // Six lie within 0.4 m of the origin (a heap under the drone); the rest are spread, all without
  // overlaps (bounded tries, so a crowded area just gets fewer stones).
  uint64_t k = 100;
  auto uni = [&](double lo, double hi) { return uniformFromSeed(cfg_.seed, k++, lo, hi); };
  const double half = cfg_.stone_area_half_m;
  for (int tries = 0; static_cast<int>(stones_.size()) < cfg_.stone_count && tries < 50 * cfg_.stone_count; ++tries) {
    StonePrimitive st{};
    st.a = 0.5 * cfg_.stone_major_m;
    st.b = st.a * uni(0.55, 0.85);
    st.c = st.a * uni(1.0, 1.4);
    st.yaw_rad = uni(-kPi, kPi);
    st.cos_yaw = std::cos(st.yaw_rad);
    st.sin_yaw = std::sin(st.yaw_rad);
    // The heap: the first kHeap stones within +-0.45 m (or until its tries run out).
    constexpr size_t kHeap = 6;
    const bool heap = stones_.size() < kHeap && tries < 400;
    const double r = heap ? std::min(0.4, half) : half;
    st.cx = uni(-r, r);
    st.cy = uni(-r, r);
    st.cz = cfg_.ground_z_m - 0.1 * st.c;
    st.bound_r = st.a;
    // Spread stones keep their bounding circles 2 cm apart; in the heap, stones may touch (centres
    // at least the two minor semi-axes apart), as in a real heap.
    bool overlaps = false;
    for (const StonePrimitive& o : stones_) {
      const double gap = heap ? o.b + st.b : o.a + st.a + 0.02;
      overlaps = overlaps || std::hypot(o.cx - st.cx, o.cy - st.cy) < gap;
    }
    if (!overlaps) stones_.push_back(st);
  }
  stones_z_lo_ = kInf;
  stones_z_hi_ = -kInf;
  for (const StonePrimitive& st : stones_) {
    stones_z_lo_ = std::min(stones_z_lo_, st.cz - st.c);
    stones_z_hi_ = std::max(stones_z_hi_, st.cz + st.c);
  }
}

void HeightField::placeCrowns() {
  // Crown 0 lies over the origin (offset by the seed); the others stand in a ring around it, 2.2..2.8
  // crown radii away, 0.7..1.1x its size and 0.8..1.15x its height. Vertical semi-axis: 0.7 a, at
  // most 0.75 of the top height, so the equator (where the wall starts) stays above the ground.
  uint64_t k = 300;
  auto uni = [&](double lo, double hi) { return uniformFromSeed(cfg_.seed, k++, lo, hi); };
  const double R = cfg_.tree_crown_radius_m;
  const int n = cfg_.tree_count;
  for (int i = 0; i < n; ++i) {
    CrownPrimitive cr{};
    const double scale = i == 0 ? 1.0 : uni(0.7, 1.1);
    cr.a = R * scale * uni(0.95, 1.1);
    cr.b = R * scale * uni(0.8, 0.95);
    const double top = cfg_.tree_top_m * (i == 0 ? 1.0 : uni(0.8, 1.15));
    cr.c = std::min(0.7 * cr.a, 0.75 * top);
    cr.cz = cfg_.ground_z_m + top - cr.c;
    cr.yaw_rad = uni(-kPi, kPi);
    cr.cos_yaw = std::cos(cr.yaw_rad);
    cr.sin_yaw = std::sin(cr.yaw_rad);
    if (i == 0) {
      cr.cx = uni(-0.2, 0.2) * R;
      cr.cy = uni(-0.2, 0.2) * R;
    } else {
      const double ang = 2 * kPi * (i - 1) / std::max(1, n - 1) + uni(-0.4, 0.4), dist = R * uni(2.2, 2.8);
      cr.cx = dist * std::cos(ang);
      cr.cy = dist * std::sin(ang);
    }
    cr.bound_r = std::max(cr.a, cr.b);
    cr.inv_a = 1.0 / cr.a;
    cr.inv_b = 1.0 / cr.b;
    cr.inv_c = 1.0 / cr.c;
    crowns_.push_back(cr);
  }
}

void HeightField::placeLeaves() {
  // One leaf per cell of side 1 / sqrt(density), at a random position inside it: a leaf covering a
  // point has its centre within a_max of it, so a lookup visits only the cells within a_max (more when
  // the leaves have been blown together). Lengths 0.6..1.4 leaf_size_m, widths 40..65 % of that.
  const double L = cfg_.leaf_size_m;
  leaf_a_max_ = 0.7 * L;
  leaf_cell_m_ = 1.0 / std::sqrt(cfg_.leaf_density_m2);
  leaf_half_ = cfg_.leaf_area_half_m;
  const double side = std::ceil(2 * leaf_half_ / leaf_cell_m_);
  require(side * side <= 8e6, "leaf_density_m2", "at most 8 million leaves (reduce leaf_area_half_m or the density)");
  leaf_cells_ = static_cast<int>(side);
  leaves_.resize(static_cast<size_t>(leaf_cells_) * static_cast<size_t>(leaf_cells_));
  const uint64_t seed = splitmix64(cfg_.seed ^ 0x1EAFULL);
  parallelRows(leaf_cells_, 1, [&](int j0, int j1) {
    for (int j = j0; j < j1; ++j) {
      for (int i = 0; i < leaf_cells_; ++i) {
        const size_t idx = static_cast<size_t>(j) * static_cast<size_t>(leaf_cells_) + static_cast<size_t>(i);
        const uint64_t h1 = splitmix64(seed + 2 * idx), h2 = splitmix64(seed + 2 * idx + 1);
        const double a = 0.5 * L * (0.6 + 0.8 * unit16(h1, 0));
        const double b = a * (0.4 + 0.25 * unit16(h1, 16));
        const double yaw = 2 * kPi * unit16(h1, 32);
        Leaf& lf = leaves_[idx];
        lf.x = static_cast<float>(-leaf_half_ + (i + unit16(h2, 0)) * leaf_cell_m_);
        lf.y = static_cast<float>(-leaf_half_ + (j + unit16(h2, 16)) * leaf_cell_m_);
        lf.cos_yaw = static_cast<float>(std::cos(yaw));
        lf.sin_yaw = static_cast<float>(std::sin(yaw));
        lf.inv_a = static_cast<float>(1.0 / a);
        lf.inv_b = static_cast<float>(1.0 / b);
        lf.a2 = static_cast<float>(a * a * (1.0 + 1e-6));
        lf.albedo = static_cast<float>(0.45 + 0.4 * unit16(h1, 48));
        lf.layer = static_cast<float>(unit16(h2, 32) + unit16(h2, 48) / 65536.0);
      }
    }
  });
}

void HeightField::buildRelief(double blade_height_m) {
  // Grass: a periodic height grid at 6 mm (6.1 m period), fractal with most of its energy at the
  // finest octaves so that blades are a few texels wide; h = H * clamp(0.5 + 0.25 n, 0, 1), i.e. RMS
  // about H / 4 above a mean of H / 2. (3 mm texels cost twice the ray steps for detail that a
  // 1280x720 camera at 1-2 m resolves only barely: 1.4-2.9 mm a pixel.)
  relief_n_ = 1024;
  relief_texel_m_ = 0.006;
  relief_inv_texel_ = 1.0 / relief_texel_m_;
  relief_.assign(static_cast<size_t>(relief_n_) * static_cast<size_t>(relief_n_), 0.0f);
  synthTile(relief_n_, 16, {0.3, 0.3, 0.4, 0.6, 0.8, 1.0, 1.0}, splitmix64(cfg_.seed ^ 0x6A55ULL), relief_.data());
  relief_max_ = 0;
  for (float& h : relief_) {
    h = static_cast<float>(blade_height_m * std::clamp(0.5 + 0.25 * static_cast<double>(h), 0.0, 1.0));
    relief_max_ = std::max(relief_max_, static_cast<double>(h));
  }
  // Cell maxima: cell (i, j) is the bilinear patch between texels i..i+1 and j..j+1, which never
  // exceeds its highest corner; one load rejects a cell the ray passes above.
  relief_cell_max_.resize(relief_.size());
  for (int j = 0; j < relief_n_; ++j) {
    for (int i = 0; i < relief_n_; ++i) {
      relief_cell_max_[static_cast<size_t>(j) * static_cast<size_t>(relief_n_) + static_cast<size_t>(i)] =
          std::max({reliefAt(i, j), reliefAt(i + 1, j), reliefAt(i, j + 1), reliefAt(i + 1, j + 1)});
    }
  }
  // Block maxima for empty-space skipping: block (bi, bj) covers cells bi*B .. bi*B+B-1, whose
  // bilinear surface never exceeds its corners, texels bi*B .. bi*B+B (inclusive, wrapped).
  const int nb = relief_n_ / kReliefBlock;
  relief_block_max_.assign(static_cast<size_t>(nb) * static_cast<size_t>(nb), 0.0f);
  for (int bj = 0; bj < nb; ++bj) {
    for (int bi = 0; bi < nb; ++bi) {
      float m = 0;
      for (int j = bj * kReliefBlock; j <= (bj + 1) * kReliefBlock; ++j)
        for (int i = bi * kReliefBlock; i <= (bi + 1) * kReliefBlock; ++i) m = std::max(m, reliefAt(i, j));
      relief_block_max_[static_cast<size_t>(bj) * static_cast<size_t>(nb) + static_cast<size_t>(bi)] = m;
    }
  }
}

bool HeightField::intersectRelief(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_lo, double t_hi,
                                  double& t_out, Eigen::Vector3d& normal) const {
  // Coarse DDA over blocks of kReliefBlock cells: a block whose highest corner lies below the ray
  // all the way across (the ray's height above the ground is linear in t, so its minimum over the
  // block is at an end) cannot be hit and is skipped; the others are searched cell by cell.
  const double bs = relief_texel_m_ * kReliefBlock;
  const int nb = relief_n_ / kReliefBlock;
  const unsigned bmask = static_cast<unsigned>(nb - 1);
  const double G0 = o.z() - cfg_.ground_z_m - ground_slope_ * o.x(), G1 = d.z() - ground_slope_ * d.x();
  double t = t_lo;
  GridWalk w(o, d, t, bs);
  for (int guard = 0; guard < 1000000 && t <= t_hi; ++guard) {
    const double t_exit = std::min(w.exit(), t_hi);
    const float bmax = relief_block_max_[(static_cast<unsigned>(w.j) & bmask) * static_cast<unsigned>(nb) +
                                         (static_cast<unsigned>(w.i) & bmask)];
    const double g_min = std::min(G0 + G1 * t, G0 + G1 * t_exit);
    if (g_min <= static_cast<double>(bmax) + 1e-12 && intersectReliefCells(o, d, t, t_exit, t_out, normal)) return true;
    if (t_exit >= t_hi) break;
    t = t_exit;
    w.step();
  }
  return false;
}

bool HeightField::intersectReliefCells(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_lo, double t_hi,
                                       double& t_out, Eigen::Vector3d& normal) const {
  // 2-D DDA through the relief grid's cells along the ray; inside a cell the bilinear surface minus
  // the ray's height above the ground plane is a quadratic in t, solved exactly.
  const double s = relief_texel_m_, inv = relief_inv_texel_;
  const double G0 = o.z() - cfg_.ground_z_m - ground_slope_ * o.x(), G1 = d.z() - ground_slope_ * d.x();
  double t = t_lo;
  GridWalk w(o, d, t, s);
  const int &i = w.i, &j = w.j;
  const double a1 = d.x() * inv, b1 = d.y() * inv;
  const unsigned mask = static_cast<unsigned>(relief_n_ - 1), n = static_cast<unsigned>(relief_n_);
  double g_t = G0 + G1 * t;  // the ray's height above the ground plane at t
  for (int guard = 0; guard < 4000000 && t <= t_hi; ++guard) {
    const double t_exit = std::min(w.exit(), t_hi);
    const double g_exit = G0 + G1 * t_exit;
    // The bilinear patch never exceeds its highest corner, and the ray's height above the ground is
    // linear: if it stays above that corner across the cell, there is no hit here.
    if (std::min(g_t, g_exit) >
        static_cast<double>(relief_cell_max_[(static_cast<unsigned>(j) & mask) * n + (static_cast<unsigned>(i) & mask)])) {
      if (t_exit >= t_hi) break;
      t = t_exit;
      g_t = g_exit;
      w.step();
      continue;
    }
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
    g_t = g_exit;
    w.step();
  }
  return false;
}

void HeightField::intersectStones(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& best_t,
                                  Eigen::Vector3d& normal) const {
  // Every stone lies in the slab stones_z_lo_..stones_z_hi_: the ray crosses it along one x-y
  // segment, and a stone whose bounding circle misses that segment cannot be hit.
  double ta = 0, tb = best_t;
  if (d.z() != 0) {
    ta = (stones_z_hi_ - o.z()) / d.z();
    tb = (stones_z_lo_ - o.z()) / d.z();
    if (ta > tb) std::swap(ta, tb);
    ta = std::max(ta, 0.0);
    tb = std::min(tb, best_t);
  } else if (o.z() < stones_z_lo_ || o.z() > stones_z_hi_) {
    return;
  }
  if (!(tb >= ta)) return;
  const double sx = o.x() + ta * d.x(), sy = o.y() + ta * d.y();
  const double ex = (tb - ta) * d.x(), ey = (tb - ta) * d.y();
  const double seg2 = ex * ex + ey * ey;
  for (const StonePrimitive& st : stones_) {
    {
      const double px = st.cx - sx, py = st.cy - sy;
      const double u = seg2 > 0 ? std::clamp((px * ex + py * ey) / seg2, 0.0, 1.0) : 0.0;
      const double qx = px - u * ex, qy = py - u * ey;
      if (qx * qx + qy * qy > st.bound_r * st.bound_r) continue;
    }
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

void HeightField::intersectCrowns(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& best_t,
                                  Eigen::Vector3d& normal) const {
  // The solid of a crown is {r < 1, z <= cz + c sqrt(1 - r^2)} (r: the scaled horizontal radius): a ray
  // from outside enters it through the upper half of the ellipsoid (cap) or through the vertical
  // elliptic-cylinder wall below the equator. An entry into the ellipsoid's lower half is never the
  // first: that point is inside the solid already.
  for (const CrownPrimitive& cr : crowns_) {
    const Eigen::Vector3d q = o - Eigen::Vector3d(cr.cx, cr.cy, cr.cz);
    const Eigen::Vector3d O((cr.cos_yaw * q.x() + cr.sin_yaw * q.y()) * cr.inv_a,
                            (-cr.sin_yaw * q.x() + cr.cos_yaw * q.y()) * cr.inv_b, q.z() * cr.inv_c);
    const Eigen::Vector3d D((cr.cos_yaw * d.x() + cr.sin_yaw * d.y()) * cr.inv_a,
                            (-cr.sin_yaw * d.x() + cr.cos_yaw * d.y()) * cr.inv_b, d.z() * cr.inv_c);
    const double Cxy = O.x() * O.x() + O.y() * O.y() - 1.0;
    const double Axy = D.x() * D.x() + D.y() * D.y(), Bxy = O.x() * D.x() + O.y() * D.y();
    // Cull: outside the crown's cylinder and moving away from it or passing beside it.
    if (Cxy > 0 && (Bxy >= 0 || Bxy * Bxy < Axy * Cxy)) continue;
    const double C = Cxy + O.z() * O.z();
    if (C <= 0 || (Cxy < 0 && O.z() <= 0)) continue;  // the origin is inside this crown
    // Cap: the nearer root of the ellipsoid, if on its upper half.
    const double A = D.squaredNorm(), B = O.dot(D);
    const double disc = B * B - A * C;
    if (disc >= 0 && B < 0) {
      const double t0 = C / (-B + std::sqrt(disc));
      const Eigen::Vector3d L = O + t0 * D;
      if (t0 > 0 && t0 < best_t && L.z() >= 0) {
        best_t = t0;
        const double gx = L.x() * cr.inv_a, gy = L.y() * cr.inv_b, gz = L.z() * cr.inv_c;
        normal = Eigen::Vector3d(cr.cos_yaw * gx - cr.sin_yaw * gy, cr.sin_yaw * gx + cr.cos_yaw * gy, gz).normalized();
      }
    }
    // Wall: entry into the cylinder r = 1 below the equator (and above the ground).
    if (Cxy > 0 && Bxy < 0 && Axy > 0) {
      const double dxy = Bxy * Bxy - Axy * Cxy;
      if (dxy >= 0) {
        const double tc = Cxy / (-Bxy + std::sqrt(dxy));
        const Eigen::Vector3d L = O + tc * D;
        if (tc > 0 && tc < best_t && L.z() < 0 && L.z() * cr.c + cr.cz >= groundZ(o.x() + tc * d.x())) {
          best_t = tc;
          const double gx = L.x() * cr.inv_a, gy = L.y() * cr.inv_b;
          normal = Eigen::Vector3d(cr.cos_yaw * gx - cr.sin_yaw * gy, cr.sin_yaw * gx + cr.cos_yaw * gy, 0.0).normalized();
        }
      }
    }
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
  if (!crowns_.empty()) intersectCrowns(o, d, best_t, best_n);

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

double HeightField::leavesAlbedo(double x, double y, double lod_c, const SurfaceState& st) const {
  // Leaves blow radially away from the rotor centre with speed v(r) = blow (0.5 + r0) / (r + r0), scaled by
  // the downwash strength; integrated, (r + r0)^2 = (r_rest + r0)^2 + K with K = 2 blow (0.5 + r0) E and
  // E = downwash_exposure_s: a radial map F from rest to now, which clears a disc under the rotor. The
  // point p is mapped back to its rest position q = F^-1(p); a leaf resting at c near q is now at
  // F(c) ~ p + J (c - q) (J: F's Jacobian at q, radial compression and tangential stretch), so the
  // point's offset from the leaf's centre is J (q - c), tested against the leaf's rigid ellipse.
  constexpr double r0 = 0.3;
  const double K = 2.0 * cfg_.leaf_blow_mps * (0.5 + r0) * std::max(0.0, st.downwash_exposure_s);
  double qx = x, qy = y;
  double nx = 1, ny = 0, jr = 1, jt = 1;  // radial direction, radial and tangential scale
  if (K > 0) {
    const double dx = x - st.rotor_x_m, dy = y - st.rotor_y_m, rp = std::sqrt(dx * dx + dy * dy);
    const double s0 = (rp + r0) * (rp + r0) - K;
    if (s0 <= r0 * r0) return -1.0;  // inside the cleared disc
    const double rr = std::sqrt(s0) - r0;
    nx = dx / rp;
    ny = dy / rp;
    qx = st.rotor_x_m + nx * rr;
    qy = st.rotor_y_m + ny * rr;
    jr = (rr + r0) / (rp + r0);
    jt = std::min(rp / std::max(rr, 1e-6), 50.0);
  }
  // Rest-frame search box: |J (q - c)| <= a_max is an ellipse with semi-axes a_max / jr (radial) and
  // a_max / jt (tangential); its bounding box, capped at 4 a_max.
  const double rr_ = std::min(leaf_a_max_ / jr, 4.0 * leaf_a_max_), rt_ = leaf_a_max_ / jt;
  const double hx = rr_ * std::abs(nx) + rt_ * std::abs(ny), hy = rr_ * std::abs(ny) + rt_ * std::abs(nx);
  const double jr2 = jr * jr;
  const double inv_cell = 1.0 / leaf_cell_m_;
  const int i0 = std::max(0, floorInt((qx - hx + leaf_half_) * inv_cell));
  const int i1 = std::min(leaf_cells_ - 1, floorInt((qx + hx + leaf_half_) * inv_cell));
  const int j0 = std::max(0, floorInt((qy - hy + leaf_half_) * inv_cell));
  const int j1 = std::min(leaf_cells_ - 1, floorInt((qy + hy + leaf_half_) * inv_cell));
  const Leaf* best = nullptr;
  float best_layer = -1.0f;
  // Single precision inside the loop (offsets of centimetres, positions of metres: ~1 um).
  const float fqx = static_cast<float>(qx), fqy = static_cast<float>(qy), fnx = static_cast<float>(nx),
              fny = static_cast<float>(ny), fjr = static_cast<float>(jr), fjt = static_cast<float>(jt),
              fjr2 = static_cast<float>(jr2);
  const bool moved = K > 0;
  float best_px = 0, best_py = 0, best_e = 0;
  for (int j = j0; j <= j1; ++j) {
    const Leaf* row = leaves_.data() + static_cast<size_t>(j) * static_cast<size_t>(leaf_cells_);
    for (int i = i0; i <= i1; ++i) {
      const Leaf& lf = row[i];
      const float ex = fqx - lf.x, ey = fqy - lf.y;
      // |J e| >= jr |e|: most candidates are rejected by their bounding circle before the transform.
      if (fjr2 * (ex * ex + ey * ey) > lf.a2 || lf.layer <= best_layer) continue;
      float px = ex, py = ey;
      if (moved) {
        const float er = ex * fnx + ey * fny, et = ey * fnx - ex * fny;
        px = fjr * er * fnx - fjt * et * fny;
        py = fjr * er * fny + fjt * et * fnx;
      }
      const float lu = (lf.cos_yaw * px + lf.sin_yaw * py) * lf.inv_a;
      const float lv = (-lf.sin_yaw * px + lf.cos_yaw * py) * lf.inv_b;
      const float e = lu * lu + lv * lv;
      if (e <= 1.0f) {
        best = &lf;
        best_layer = lf.layer;
        best_px = px;
        best_py = py;
        best_e = e;
      }
    }
  }
  if (!best) return -1.0;
  // The leaf's own grey, a texture that moves with it (sampled in its own frame), a darker rim and vein.
  const double n = tex_coarse_.sample(static_cast<double>(best->x) + best_px + 17.3,
                                      static_cast<double>(best->y) + best_py + 5.1, lod_c);
  const double lv = (-best->sin_yaw * best_px + best->cos_yaw * best_py) * best->inv_b;
  double a = best->albedo + 0.07 * cfg_.texture_contrast * n;
  a *= 1.0 - 0.25 * static_cast<double>(best_e) * best_e;
  if (std::abs(lv) < 0.1) a *= 0.85;
  return a;
}

double HeightField::albedo(const Eigen::Vector3d& p, double footprint_m, const SurfaceState& st) const {
  const double relief_h = reliefHeight(p.x(), p.y());
  const bool raised = (!boxes_.empty() || !stones_.empty() || !crowns_.empty()) &&
                      p.z() > groundZ(p.x()) + relief_h + 1e-6;
  const bool on_box = raised && crowns_.empty();
  if (!raised && textureless(p.x(), p.y())) return 0.55;
  // Texture coordinates: world x-y sheared by z, so vertical faces are textured too and box tops
  // show a different part of the pattern than the ground next to them.
  double u = p.x() + 0.8 * p.z();
  double v = p.y() + 0.6 * p.z();
  if (raised) {
    u += 3.7;
    v += 1.3;
  }
  const double fp = std::max(footprint_m, 1e-5);
  // Mip level where a texel is ~1.4 pixels: detail finer than a pixel is filtered out.
  constexpr double kLodBias = 0.5;
  const double lod_c = fastLog2(fp * tex_coarse_.inv_texel) + kLodBias;
  const double lod_f = lod_c + fine_lod_offset_;
  const double t = st.time_s;
  const double dwx = p.x() - st.rotor_x_m, dwy = p.y() - st.rotor_y_m;  // from the rotor centre

  if (motion_ == Motion::Trees && raised) {
    // Foliage: 6 cm leaf cells (sheared coordinates), each with its own phase and rate, displacing its
    // texture and flickering (leaves turning); the downwash triples the motion under the rotor.
    constexpr double kCell = 0.06;
    const int ci = floorInt(u / kCell), cj = floorInt(v / kCell);
    const uint64_t h = splitmix64(cfg_.seed ^ (static_cast<uint64_t>(static_cast<uint32_t>(ci)) * 0x9E3779B97F4A7C15ULL) ^
                                  (static_cast<uint64_t>(static_cast<uint32_t>(cj)) * 0xC2B2AE3D27D4EB4FULL));
    const double r2 = dwx * dwx + dwy * dwy;
    const double dw = downwashStrength(st.altitude_m, cfg_.downwash_alt_m) / (1.0 + r2 / 4.0);
    const double gain = 1.0 + 2.0 * std::min(dw, 1.0);
    const double w = 2 * kPi * (1.5 + 2.5 * unit16(h, 48)) * t;
    const double amp = cfg_.tree_leaf_motion_m * gain;
    const double du = amp * fastSin(w + 2 * kPi * unit16(h, 0)), dv = amp * fastSin(w + 2 * kPi * unit16(h, 16));
    const double flicker = 1.0 + 0.05 * gain * fastSin(1.3 * w + 2 * kPi * unit16(h, 32));
    const double fu = (u + du) / kCell - ci - 0.5, fv = (v + dv) / kCell - cj - 0.5;  // leaf-local, moving
    const double blob = 1.0 - 1.2 * (fu * fu + fv * fv);
    const double n = tex_coarse_.sample(u + du, v + dv, lod_c) + 0.5 * tex_macro_.sample(u, v, 0.0);
    const double a = (0.26 + 0.1 * (unit16(h, 8) - 0.5) + 0.09 * cfg_.texture_contrast * n) * std::max(blob, 0.3) * flicker;
    return std::clamp(a, 0.02, 0.98);
  }
  if (motion_ == Motion::Water && !raised && p.x() * p.x() + p.y() * p.y() <= cfg_.water_radius_m * cfg_.water_radius_m) {
    // Ripples spreading radially from the rotor centre (amplitude by the downwash strength, fading
    // with distance), a slow large-scale wobble and a uniform drift: displacements of the lookup.
    double du = cfg_.water_drift_mps * t * wind_cx_, dv = cfg_.water_drift_mps * t * wind_cy_;
    const double ds = downwashStrength(st.altitude_m, cfg_.downwash_alt_m);
    if (ds > 0 && cfg_.water_ripple_m > 0) {
      const double rp = std::sqrt(dwx * dwx + dwy * dwy) + 1e-9;
      const double reach = 1.2 + 0.3 * std::min(st.altitude_m, 5.0);
      // Capped at a slope of 0.8 (amplitude x wavenumber) so that the displaced texture never folds over.
      const double amp = std::min(cfg_.water_ripple_m * ds, 0.8 * cfg_.water_wavelength_m / (2 * kPi)) *
                         (rp / (rp + 0.05)) / (1.0 + (rp / reach) * (rp / reach));
      const double disp = amp * fastSin(2 * kPi * (rp / cfg_.water_wavelength_m - cfg_.water_wave_hz * t));
      du += disp * dwx / rp;
      dv += disp * dwy / rp;
    }
    if (cfg_.water_wobble_m > 0) {
      const double w1 = cfg_.water_wobble_m * fastSin(2 * kPi * ((p.x() * 0.8 + p.y() * 0.6) / 1.7 - t / 3.1));
      const double w2 = cfg_.water_wobble_m * fastSin(2 * kPi * ((p.y() * 0.9 - p.x() * 0.44) / 2.3 - t / 4.3));
      du += w1 * 0.6 - w2 * 0.44;
      dv += w1 * 0.8 + w2 * 0.9;
    }
    u += du;
    v += dv;
    // Water: darker and smoother than soil (features twice as large, no millimetre layer).
    const double n = tex_coarse_.sample(0.5 * u, 0.5 * v, lod_c - 1.0) + 0.6 * tex_macro_.sample(u, v, 0.0);
    return std::clamp(0.30 + 0.11 * cfg_.texture_contrast * n, 0.02, 0.98);
  }

  if (motion_ == Motion::Leaves && !raised && std::abs(p.x()) < leaf_half_ + 2.0 && std::abs(p.y()) < leaf_half_ + 2.0) {
    const double leaf = leavesAlbedo(p.x(), p.y(), lod_c, st);
    if (leaf >= 0) return std::clamp(leaf, 0.02, 0.98);
  }
  const double n_macro = tex_macro_.sample(u, v, 0.0);
  double n = w_coarse_ * tex_coarse_.sample(u, v, lod_c) + w_macro_ * n_macro;
  // The 1 mm layer fades out between 2 and 4 mm footprints (lod_f 1.5 .. 2.5).
  const double w_fine = std::clamp(2.5 - lod_f, 0.0, 1.0);
  if (w_fine > 0) n += w_fine_ * w_fine * tex_fine_.sample(u, v, lod_f);
  double a = tex_mean_ + tex_amp_ * cfg_.texture_contrast * n;
  if (!relief_.empty() && !on_box) {
    double h_lit = relief_h;
    if (motion_ == Motion::Grass) {
      // Sway: blade tips move with a wind gust wave (phase varied by the macro texture) and are pushed
      // outward, fluttering, by the downwash. Only the shading lookup moves; the blades' geometry stays.
      const double tip = relief_h / relief_max_;
      const double gust = 0.5 + 0.5 * fastSin(2 * kPi * (0.8 * t - (p.x() * wind_cx_ + p.y() * wind_cy_) / 1.5) + 2.0 * n_macro);
      double dx = sway_m_ * gust * wind_cx_, dy = sway_m_ * gust * wind_cy_;
      const double ds = downwashStrength(st.altitude_m, cfg_.downwash_alt_m);
      if (ds > 0) {
        const double rp = std::sqrt(dwx * dwx + dwy * dwy) + 1e-9;
        const double reach = 1.0 + 0.5 * std::min(st.altitude_m, 5.0);
        const double push = 2.5 * sway_m_ * ds / (1.0 + (rp / reach) * (rp / reach)) * (rp / (rp + 0.05)) *
                            (0.6 + 0.4 * fastSin(2 * kPi * 3.0 * t - 12.0 * rp + 3.0 * n_macro));
        dx += push * dwx / rp;
        dy += push * dwy / rp;
      }
      h_lit = reliefHeight(p.x() + tip * dx, p.y() + tip * dy);
    }
    // Grass: blade tips catch more light than the soil between them.
    a = 0.18 + 0.5 * h_lit / relief_max_ + 0.4 * (a - tex_mean_);
  }
  if (on_box) a = stones_.empty() ? 0.85 * a : 0.62 + 0.8 * (a - tex_mean_);
  if (motion_ == Motion::Leaves && !raised) a = 0.28 + 0.7 * (a - tex_mean_);  // soil under the leaves
  return std::clamp(a, 0.02, 0.98);
}

}  // namespace lz::sim

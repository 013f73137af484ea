#pragma once
// A procedurally textured height field made of analytic primitives, ray-cast exactly.
// height(x, y) = max over primitives; primitives are solids extruded downward: a ground plane,
// axis-aligned boxes (steps, box, tables), half-ellipsoid domes (stones) and a bilinear relief layer
// on the ground (grass blades). Units: metres, world frame (z up). Thread-safe after construction.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace lz::sim {

struct SceneConfig {
  /// flat | slope | steps | box | textureless | grass | tall_grass | tarmac | stones | tables
  std::string type = "flat";
  double slope_deg = 0.0;           ///< ground slope (flat/slope), rising along +world x
  double ground_z_m = 0.0;          ///< ground height at the world origin
  double box_size_x_m = 0.3;        ///< box: footprint x
  double box_size_y_m = 0.4;        ///< box: footprint y
  double box_height_m = 0.3;        ///< box: height above ground
  double step_rise_m = 0.17;        ///< steps: rise per step
  double step_run_m = 0.30;         ///< steps: tread depth
  int step_count = 10;              ///< steps: number of steps, centred under the origin
  double textureless_half_m = 2.0;  ///< textureless: half side of the uniform patch around the origin
  double grass_height_m = 0.0;      ///< grass, tall_grass: blade height (0 = 0.08 short, 0.30 tall)
  int stone_count = 30;             ///< stones: stones scattered over stone_area_half_m
  double stone_major_m = 0.3;       ///< stones: major axis of the elliptical footprint
  double stone_area_half_m = 2.0;   ///< stones: half side of the square they lie in (one is near the origin)
  double texture_contrast = 1.0;    ///< 0..1 scale on texture amplitude
  uint64_t seed = 1;                ///< placement and texture seed
};

/// An axis-aligned box solid from -infinity up to top_z.
struct BoxPrimitive {
  double x0, x1, y0, y1, top_z;
};

/// A stone: the part above the ground of an ellipsoid with semi-axes (a, b, c), yawed about z.
struct StonePrimitive {
  double cx, cy, cz;   ///< centre (cz at or below the ground, so only a cap shows)
  double a, b, c;      ///< semi-axes along the stone's own x, y and z
  double yaw_rad;      ///< rotation of the stone's x axis from world x
  double cos_yaw, sin_yaw;
  double bound_r;      ///< horizontal radius of a circle containing the footprint
};

/// A ray hit: distance along the (unit) direction, world point, unit surface normal of the hit face.
struct Hit {
  double t = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

/// The scene types HeightField accepts, in the order the docs list them.
const std::vector<std::string>& sceneTypes();

class HeightField {
 public:
  explicit HeightField(const SceneConfig& cfg);

  /// Height of the surface at (x, y).
  double height(double x, double y) const;
  /// First intersection of the ray origin + t * dir (dir unit, t > 0). False if none within max_t.
  bool intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, Hit& hit,
                 double max_t = 1e3) const;
  /// Albedo 0..1 at a surface point (procedural, multi-scale, deterministic by seed).
  /// footprint_m is the pixel's size on the surface, used to fade detail finer than a pixel.
  double albedo(const Eigen::Vector3d& p, double footprint_m) const;
  /// True where the surface has no texture (textureless patch).
  bool textureless(double x, double y) const;

  const SceneConfig& config() const { return cfg_; }
  const std::vector<BoxPrimitive>& boxes() const { return boxes_; }
  const std::vector<StonePrimitive>& stones() const { return stones_; }
  /// Height of the relief layer (grass) above the ground plane at (x, y); 0 without one.
  double reliefHeight(double x, double y) const;
  /// Highest relief above the ground plane (0 without a relief layer).
  double reliefMax() const { return relief_max_; }

 private:
  /// A square, power-of-two, wrapped noise tile with a box-filtered mip pyramid.
  struct Tile {
    std::vector<float> data;     // all levels; level l (side n >> l, row-major) at offset[l]
    std::vector<size_t> offset;
    int n = 0, log2n = 0;        // level-0 side
    int max_level = 0;
    double texel_m = 0, inv_texel = 0;  // level-0 metres per texel and its inverse
    /// Sizes the pyramid (levels down to a side of min_side); level 0 is then written at data[0..n*n).
    void allocate(int side, double texel, int min_side);
    /// Fills levels 1.. from level 0 by 2x2 box averages.
    void buildMips();
    /// Trilinear lookup at (x, y) metres; lod 0 = level 0, clamped to the pyramid.
    double sample(double x_m, double y_m, double lod) const;
    /// Bilinear lookup in one level, at texel coordinates of that level (texel i centred at i).
    double fetch(int level, double u, double v) const;
  };
  double groundZ(double x) const { return cfg_.ground_z_m + ground_slope_ * x; }
  float reliefAt(int i, int j) const {
    const unsigned mask = static_cast<unsigned>(relief_n_ - 1);
    return relief_[(static_cast<unsigned>(j) & mask) * static_cast<unsigned>(relief_n_) + (static_cast<unsigned>(i) & mask)];
  }
  void placeStones();
  void buildRelief(double blade_height_m);
  /// Nearest hit of the relief layer along the ray within [t_lo, t_hi]; false if none.
  bool intersectRelief(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_lo, double t_hi,
                       double& t, Eigen::Vector3d& normal) const;
  /// Nearest entry into a stone along the ray, below best_t; updates best_t and normal.
  void intersectStones(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& best_t,
                       Eigen::Vector3d& normal) const;

  SceneConfig cfg_;
  Eigen::Vector3d ground_n_;     // unit normal of the ground plane
  double ground_d_ = 0;          // plane: ground_n_ . p = ground_d_
  double ground_slope_ = 0;      // dz/dx of the ground
  std::vector<BoxPrimitive> boxes_;
  BoxPrimitive boxes_bound_{0, 0, 0, 0, 0};  // union of boxes_ (for an early out)
  Tile tex_macro_, tex_coarse_, tex_fine_;   // precomputed noise tiles, metres-scale to mm-scale
  double fine_lod_offset_ = 0;               // lod(fine) - lod(coarse)
  bool is_textureless_ = false;
  std::vector<StonePrimitive> stones_;
  // Relief: heights (metres above ground) on a periodic grid of relief_texel_m, bilinear in between.
  std::vector<float> relief_;
  int relief_n_ = 0;                 // grid side (power of two)
  double relief_texel_m_ = 0, relief_inv_texel_ = 0, relief_max_ = 0;
  // Texture style: base grey, contrast, layer weights (tarmac is finer and darker than soil).
  double tex_mean_ = 0.5, tex_amp_ = 0.15, w_macro_ = 0.5, w_coarse_ = 1.0, w_fine_ = 0.7;
};

}  // namespace lz::sim

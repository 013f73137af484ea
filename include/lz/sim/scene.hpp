#pragma once
// A procedurally textured height field made of analytic primitives, ray-cast exactly.
// height(x, y) = max over primitives; primitives are solids extruded downward (a ground plane,
// axis-aligned boxes). Units: metres, world frame (z up). Thread-safe after construction.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace lz::sim {

struct SceneConfig {
  std::string type = "flat";        ///< flat | slope | steps | box | textureless
  double slope_deg = 0.0;           ///< ground slope (flat/slope), rising along +world x
  double ground_z_m = 0.0;          ///< ground height at the world origin
  double box_size_x_m = 0.3;        ///< box: footprint x
  double box_size_y_m = 0.4;        ///< box: footprint y
  double box_height_m = 0.3;        ///< box: height above ground
  double step_rise_m = 0.17;        ///< steps: rise per step
  double step_run_m = 0.30;         ///< steps: tread depth
  int step_count = 10;              ///< steps: number of steps, centred under the origin
  double textureless_half_m = 2.0;  ///< textureless: half side of the uniform patch around the origin
  double texture_contrast = 1.0;    ///< 0..1 scale on texture amplitude
  uint64_t seed = 1;                ///< placement and texture seed
};

/// An axis-aligned box solid from -infinity up to top_z.
struct BoxPrimitive {
  double x0, x1, y0, y1, top_z;
};

/// A ray hit: distance along the (unit) direction, world point, surface normal, albedo in 0..1.
struct Hit {
  double t = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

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

 private:
  SceneConfig cfg_;
  Eigen::Vector3d ground_n_;     // unit normal of the ground plane
  double ground_d_ = 0;          // plane: ground_n_ . p = ground_d_
  std::vector<BoxPrimitive> boxes_;
  std::vector<float> tex_coarse_, tex_fine_;  // precomputed noise tiles
  int tex_coarse_n_ = 0, tex_fine_n_ = 0;
  double tex_coarse_m_ = 0, tex_fine_m_ = 0;  // metres per texel
};

}  // namespace lz::sim

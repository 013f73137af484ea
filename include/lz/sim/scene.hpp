#pragma once
// A procedurally textured height field made of analytic primitives, ray-cast exactly.
// height(x, y) = max over primitives; primitives are solids extruded downward: a ground plane,
// axis-aligned boxes (steps, box, tables, chairs), half-ellipsoid domes (stones) and a bilinear relief layer
// on the ground (grass blades), tree crowns (the upper half of an ellipsoid raised above the ground,
// extruded vertically down to it: a cap plus a vertical wall below the equator). Units: metres, world
// frame (z up). Thread-safe after construction.
//
// Time-varying surfaces (water, leaves, trees, the sway of grass) move only their texture: albedo()
// takes a SurfaceState (time, rotor centre, altitude, downwash exposure) and displaces its lookup;
// the geometry (height, intersect) is static, so depth truth and exact ray casting are unaffected.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace lz::sim {

struct SceneConfig {
  /// flat | slope | steps | box | textureless | grass | tall_grass | tarmac | stones | tables | chairs |
  /// water | leaves | trees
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
  double downwash_alt_m = 3.0;      ///< water, leaves, grass, trees: rotor downwash acts below this altitude (ramps in over +-0.75 m)
  double grass_sway_m = 0.0;        ///< grass, tall_grass: blade-tip sway in wind (0 = 1.5 % of the blade height; downwash adds 2.5x)
  double water_radius_m = 4.0;      ///< water: radius of the pond around the origin (soil shore beyond)
  double water_ripple_m = 0.03;     ///< water: peak texture displacement of the downwash ripples at full downwash
  double water_wavelength_m = 0.25; ///< water: ripple wavelength
  double water_wave_hz = 2.0;       ///< water: ripple frequency
  double water_drift_mps = 0.02;    ///< water: slow uniform drift of the surface texture
  double water_wobble_m = 0.004;    ///< water: amplitude of the slow, large-scale wobble (any altitude)
  double leaf_size_m = 0.04;        ///< leaves: mean leaf length (elliptical decals 0.6..1.4x this)
  double leaf_density_m2 = 1600;    ///< leaves: leaves per square metre at rest
  double leaf_area_half_m = 6.0;    ///< leaves: half side of the leaf-covered square around the origin
  double leaf_blow_mps = 0.5;       ///< leaves: outward speed 0.5 m from the rotor centre at full downwash (~1/r beyond; a small quad's downwash is metres a second at the ground)
  double tree_top_m = 2.5;          ///< trees: crown top above the ground
  double tree_crown_radius_m = 1.3; ///< trees: horizontal semi-axis of the crown under the origin
  int tree_count = 4;               ///< trees: crowns (the first under the origin, the rest around it)
  double tree_leaf_motion_m = 0.01; ///< trees: amplitude of the leaf motion in wind (downwash triples it)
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

/// A tree crown: the upper half of the ellipsoid (cx, cy, cz; a, b, c; yaw) with cz above the ground,
/// extruded vertically down to the ground (height = cz + c sqrt(1 - r^2) inside the ellipse r < 1).
/// The trunk is inside that extrusion (a height field has no overhangs), so it is not a primitive.
struct CrownPrimitive : StonePrimitive {
  double inv_a = 0, inv_b = 0, inv_c = 0;  ///< 1 / semi-axes (the ray test multiplies)
};

/// What time-varying surfaces depend on at one instant (both cameras of a pair see the same one).
/// The default is a still scene at t = 0 without downwash.
struct SurfaceState {
  double time_s = 0.0;               ///< scene time: water drift and waves, grass sway, tree leaves
  double rotor_x_m = 0.0;            ///< rotor centre (world x), where the downwash hits the ground
  double rotor_y_m = 0.0;            ///< rotor centre (world y)
  double altitude_m = 1e9;           ///< rotor height above the surface below it (large = no downwash)
  double downwash_exposure_s = 0.0;  ///< integral over time of downwashStrength() so far (moves fallen leaves)
};

/// Downwash strength at a rotor altitude: 0 above onset + 0.75 m, smooth ramp to 1 at onset - 0.75 m,
/// then growing by 0.5 per metre below that (1.625 at 1 m for the default 3 m onset).
double downwashStrength(double altitude_m, double onset_alt_m);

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
  /// state: the instant for time-varying surfaces (ignored by static scenes).
  double albedo(const Eigen::Vector3d& p, double footprint_m, const SurfaceState& state = SurfaceState{}) const;
  /// True where the surface has no texture (textureless patch).
  bool textureless(double x, double y) const;
  /// True where the surface is non-rigid (water, tree crowns): unsafe whatever its geometry.
  bool nonrigid(double x, double y) const;
  /// True for scenes whose albedo depends on the SurfaceState.
  bool timeVarying() const { return motion_ != Motion::None; }

  const SceneConfig& config() const { return cfg_; }
  const std::vector<BoxPrimitive>& boxes() const { return boxes_; }
  const std::vector<StonePrimitive>& stones() const { return stones_; }
  const std::vector<CrownPrimitive>& crowns() const { return crowns_; }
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
  /// A fallen leaf (leaves scene), at rest; float to keep the table compact.
  struct Leaf {
    float x, y;             // rest centre
    float cos_yaw, sin_yaw;
    float inv_a, inv_b;     // inverse semi-axes
    float a2;               // squared semi-major axis (bounding circle)
    float albedo;           // own grey level
    float layer;            // stacking order: higher is on top
  };
  enum class Motion { None, Grass, Water, Leaves, Trees };
  void placeStones();
  void placeCrowns();
  void placeLeaves();
  /// Nearest entry into a crown (cap or wall) along the ray, below best_t; updates best_t and normal.
  void intersectCrowns(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& best_t,
                       Eigen::Vector3d& normal) const;
  /// Albedo of the top fallen leaf at ground point (x, y), or -1 where no leaf lies.
  double leavesAlbedo(double x, double y, double lod_c, const SurfaceState& st) const;
  void buildRelief(double blade_height_m);
  /// Nearest hit of the relief layer within [t_lo, t_hi], cell by cell (no skipping).
  bool intersectReliefCells(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_lo, double t_hi,
                            double& t, Eigen::Vector3d& normal) const;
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
  double stones_z_lo_ = 0, stones_z_hi_ = 0;  // the slab all stones lie in (for a quick reject)
  std::vector<CrownPrimitive> crowns_;
  Motion motion_ = Motion::None;
  double sway_m_ = 0;                        // grass: wind sway amplitude at the blade tips
  double wind_cx_ = 1, wind_cy_ = 0;         // grass/water: unit wind direction
  // Leaves: a grid of leaf_cell_m_ cells over [-leaf_half_, ...)^2, one leaf each (row-major).
  std::vector<Leaf> leaves_;
  int leaf_cells_ = 0;
  double leaf_cell_m_ = 0, leaf_half_ = 0, leaf_a_max_ = 0;
  // Relief: heights (metres above ground) on a periodic grid of relief_texel_m, bilinear in between.
  std::vector<float> relief_;
  static constexpr int kReliefBlock = 8;  // cells per side of a block for empty-space skipping
  std::vector<float> relief_cell_max_;    // per cell: highest of its four corners (same layout as relief_)
  std::vector<float> relief_block_max_;   // per block: highest corner height (for skipping)
  int relief_n_ = 0;                 // grid side (power of two)
  double relief_texel_m_ = 0, relief_inv_texel_ = 0, relief_max_ = 0;
  // Texture style: base grey, contrast, layer weights (tarmac is finer and darker than soil).
  double tex_mean_ = 0.5, tex_amp_ = 0.15, w_macro_ = 0.5, w_coarse_ = 1.0, w_fine_ = 0.7;
};

}  // namespace lz::sim

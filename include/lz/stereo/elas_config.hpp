#pragma once
// ELAS's parameters (lz/stereo/elas_matcher.hpp), part of MatcherConfig.
#include <string>

namespace lz::stereo {

/// ELAS parameters. The defaults are LIBELAS's "robotics" setting; elasPreset() gives both.
struct ElasConfig {
  std::string preset = "robotics";  ///< robotics or middlebury: the defaults below, before overrides
  int disp_min = 0;                 ///< smallest disparity (from matcher.min_disparity)
  int disp_max = 95;                ///< largest disparity (min_disparity + num_disparities - 1)
  double support_threshold = 0.85;  ///< support point: best energy < this * second best (uniqueness)
  int support_texture = 10;         ///< support point: descriptor texture (sum |Sobel|) at least this
  int candidate_step = 5;           ///< support points are tried every this many pixels
  int incon_window = 5;             ///< inconsistency check: half window in grid steps
  int incon_threshold = 5;          ///< ... neighbours within this many px of disparity support a point
  int incon_min_support = 5;        ///< ... a point with fewer supporters is removed
  bool add_corners = false;         ///< add the image corners as support points (nearest disparity)
  int grid_size = 20;               ///< candidate-disparity grid cell (px)
  double beta = 0.02;               ///< prior: weight of the image likelihood against the plane prior
  double gamma = 3.0;               ///< prior: outlier constant of the plane prior
  double sigma = 1.0;               ///< prior: std dev (px) around the triangle's plane
  int sradius = 2;                  ///< disparities within this of the plane are searched
  int match_texture = 1;            ///< dense match: descriptor texture at least this, else invalid
  int lr_threshold = 2;             ///< left-right check tolerance (px), support points and dense map
  int speckle_sim_threshold = 1;    ///< speckle removal: neighbours within this (px) connect
  int speckle_size = 200;           ///< speckle removal: segments smaller than this (px) are invalid
  int ipol_gap_width = 3;           ///< gaps up to this wide (px) are interpolated (>= 1000: all, to the borders)
  std::string filter = "adaptive_mean";  ///< none, median (3x3) or adaptive_mean (intensity-weighted 3x3)
  bool subpixel = true;             ///< parabola through the energies at d-1, d, d+1 (LIBELAS: integer)
};

/// The preset's parameters (disp range left at the defaults). Throws lz::InputError for an unknown name.
ElasConfig elasPreset(const std::string& name);
/// Throws lz::InputError("matcher", "matcher.elas.<key>", expected) for a bad field.
void validateElasConfig(const ElasConfig& cfg);

}  // namespace lz::stereo

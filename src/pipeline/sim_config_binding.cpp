#include "lz/pipeline/sim_config_binding.hpp"

namespace lz::pipeline {

void bindSim(ConfigBinder& b, sim::SimConfig& s) {
  b.field("fps", s.fps, 1, 240, "camera rate (Hz)");
  b.field("seed", s.seed, "master seed: texture, noise, biases");
  b.section("scene", [&](ConfigBinder& c) {
    auto& v = s.scene;
    c.choice("type", v.type, sim::sceneTypes(), "surface under the drone");
    c.field("slope_deg", v.slope_deg, -45, 45, "ground slope, rising along +x");
    c.field("ground_z_m", v.ground_z_m, -100, 100, "ground height at the origin");
    c.field("box_size_x_m", v.box_size_x_m, 0.01, 10, "box footprint x");
    c.field("box_size_y_m", v.box_size_y_m, 0.01, 10, "box footprint y");
    c.field("box_height_m", v.box_height_m, 0.0, 10, "box height above ground");
    c.field("step_rise_m", v.step_rise_m, 0.01, 2, "steps: rise per step");
    c.field("step_run_m", v.step_run_m, 0.05, 5, "steps: tread depth");
    c.field("step_count", v.step_count, 1, 100, "steps: number of steps");
    c.field("textureless_half_m", v.textureless_half_m, 0.0, 100, "half side of the uniform patch");
    c.field("grass_height_m", v.grass_height_m, 0.0, 2.0, "grass blade height (0 = 0.08 grass, 0.30 tall_grass)");
    c.field("stone_count", v.stone_count, 1, 10000, "stones: how many");
    c.field("stone_major_m", v.stone_major_m, 0.02, 4.0, "stones: major axis of the ellipse");
    c.field("stone_area_half_m", v.stone_area_half_m, 0.1, 99.0, "stones: half side of their square");
    c.field("texture_contrast", v.texture_contrast, 0.0, 1.0, "texture amplitude scale");
    c.field("downwash_alt_m", v.downwash_alt_m, 0.0, 100, "water, leaves, grass, trees: rotor downwash acts below this altitude");
    c.field("grass_sway_m", v.grass_sway_m, 0.0, 0.5, "grass: blade-tip sway in wind (0 = 1.5% of the blade height)");
    c.field("water_radius_m", v.water_radius_m, 0.01, 1000, "water: pond radius around the origin");
    c.field("water_ripple_m", v.water_ripple_m, 0.0, 0.2, "water: downwash ripple displacement at full downwash");
    c.field("water_wavelength_m", v.water_wavelength_m, 0.02, 10, "water: ripple wavelength");
    c.field("water_wave_hz", v.water_wave_hz, 0.0, 20, "water: ripple frequency");
    c.field("water_drift_mps", v.water_drift_mps, 0.0, 2, "water: slow drift of the surface texture");
    c.field("water_wobble_m", v.water_wobble_m, 0.0, 0.1, "water: slow large-scale wobble amplitude");
    c.field("leaf_size_m", v.leaf_size_m, 0.005, 0.3, "leaves: mean leaf length");
    c.field("leaf_density_m2", v.leaf_density_m2, 1.0, 20000.0, "leaves: leaves per square metre");
    c.field("leaf_area_half_m", v.leaf_area_half_m, 0.1, 50, "leaves: half side of the leaf-covered square");
    c.field("leaf_blow_mps", v.leaf_blow_mps, 0.0, 5, "leaves: outward speed 0.5 m from the rotor at full downwash");
    c.field("tree_top_m", v.tree_top_m, 0.3, 30, "trees: crown top above the ground");
    c.field("tree_crown_radius_m", v.tree_crown_radius_m, 0.1, 20, "trees: crown radius (the one under the origin)");
    c.field("tree_count", v.tree_count, 1, 100, "trees: number of crowns");
    c.field("tree_leaf_motion_m", v.tree_leaf_motion_m, 0.0, 0.2, "trees: leaf motion amplitude in wind");
  });
  b.section("rig", [&](ConfigBinder& c) {
    auto& v = s.rig;
    c.field("width", v.width, 64, 8192, "image width (px)");
    c.field("height", v.height, 48, 8192, "image height (px)");
    c.field("focal_px", v.focal_px, 10, 20000, "focal length (px)");
    c.field("baseline_m", v.baseline_m, 0.01, 2, "stereo baseline");
    c.field("k1", v.k1, -1, 1, "radial distortion k1");
    c.field("k2", v.k2, -1, 1, "radial distortion k2");
    c.field("p1", v.p1, -0.1, 0.1, "tangential distortion p1");
    c.field("p2", v.p2, -0.1, 0.1, "tangential distortion p2");
    c.field("misalign_deg", v.misalign_deg, 0, 10, "right camera rotation error");
    c.field("principal_offset_px", v.principal_offset_px, 0, 200, "principal point offset from centre");
  });
  b.section("trajectory", [&](ConfigBinder& c) {
    auto& v = s.trajectory;
    c.field("start_alt_m", v.start_alt_m, 0.3, 200, "height at the start");
    c.field("end_alt_m", v.end_alt_m, 0.3, 200, "height at the end");
    c.field("descent_mps", v.descent_mps, 0.01, 20, "descent speed");
    c.field("hover_start_s", v.hover_start_s, 0, 600, "hover before the descent");
    c.field("hover_end_s", v.hover_end_s, 0, 600, "hover after the descent");
    c.field("sway_deg", v.sway_deg, 0, 30, "roll/pitch sway amplitude");
    c.field("sway_hz", v.sway_hz, 0, 10, "sway frequency");
    c.field("drift_m", v.drift_m, 0, 10, "horizontal drift amplitude");
    c.field("yaw_deg", v.yaw_deg, -360, 360, "initial heading");
    c.field("yaw_rate_dps", v.yaw_rate_dps, -90, 90, "heading rate");
  });
  b.section("imu", [&](ConfigBinder& c) {
    auto& v = s.imu;
    c.field("rate_hz", v.rate_hz, 10, 2000, "IMU sample rate");
    c.field("gyro_noise_rad_s", v.gyro_noise_rad_s, 0, 1, "gyro white noise per sample");
    c.field("accel_noise_mps2", v.accel_noise_mps2, 0, 10, "accel white noise per sample");
    c.field("gyro_bias_rad_s", v.gyro_bias_rad_s, 0, 1, "gyro bias magnitude");
    c.field("accel_bias_mps2", v.accel_bias_mps2, 0, 10, "accel bias magnitude");
  });
  b.section("render", [&](ConfigBinder& c) {
    auto& v = s.render;
    c.field("noise_sigma", v.noise_sigma, 0, 50, "sensor noise (grey levels)");
    c.field("gain", v.gain, 0.05, 5, "lighting gain");
    c.field("ambient", v.ambient, 0, 1, "ambient share of shading");
  });
}

}  // namespace lz::pipeline

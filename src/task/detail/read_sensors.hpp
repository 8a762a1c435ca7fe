#pragma once
// The task file's `sensors` list (task.cpp reads the rest of the file).
#include <yaml-cpp/yaml.h>

#include <vector>

#include "lspbd/perception/depth_camera.hpp"
#include "task/detail/yaml_reader.hpp"

namespace lspbd::detail {

//! `sensors: [{type: depth_camera, position, look_at, up, resolution: [w, h], fov (deg), rate (Hz), noise,
//! noise_quadratic, dropout, latency (s), range: [min, max], region: {min, max}, shadow}]`; the defaults are a
//! RealSense D435's at 160 x 120 (87 deg, 30 Hz, 2 mm noise, 2% dropouts, 33 ms latency, 200-4000 mm); at
//! most 1280 x 1024 pixels and 120 Hz. `watch` gets each camera's region (default: unbounded, which
//! perception_defaults() reads as the task's boundary) and shadow (default 0: to the region's far side).
[[nodiscard]] std::vector<perception::DepthCamera> read_sensors(const Reader& rd, const YAML::Node& n,
                                                                std::vector<CameraWatch>& watch);

}  // namespace lspbd::detail

// bench/bench_scenes.hpp — the synthetic views of the reference pad every benchmark shares.
//
// Camera: 640x480, fx = fy = 530, cx = 319.5, cy = 239.5 (vision/camera_model.hpp
// defaults), looking straight down from a vehicle (core/frames.hpp:
// body_R_camera_down). Observations come from sim::GeometricCamera with
// 0.5 px corner noise, no occlusion, and min_tag_px lowered from 17.5 to 14:
// with the default 17.5 px the 0.03 m centre tag is only decodable under
// 0.91 m while the 0.9 m-wide pattern of tags only fits the 480-px image
// height above 1.02 m, so 13 tags are never visible together (see
// bench/README.md). At 1.05 m every corner is inside the image and tag 1 is
// 15.1 px: the 13-tag frame is a real 640x480 frame, just below the default
// detectability rule.
//
// Views (platform frame == world NED; altitude of the camera above the pad):
//   1 tag   5.0 m, the pad near an image corner (found by a deterministic scan)
//   4 tags  6.0 m (the four 0.30 m outer tags)
//   8 tags  3.0 m (outer + the four 0.12 m tags)
//  13 tags  1.05 m, over the pad centre
// Each scene holds kFrames independent noise draws of its view; benchmarks
// cycle through them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdio>
#include <cstdlib>

#include "deckland/core/frames.hpp"
#include "deckland/core/so3.hpp"
#include "deckland/core/types.hpp"
#include "deckland/sim/geometric_camera.hpp"
#include "deckland/sim/random.hpp"
#include "deckland/vision/camera_model.hpp"
#include "deckland/vision/pad_layout.hpp"
#include "deckland/vision/tag_observation.hpp"

namespace deckland::bench {

inline constexpr std::size_t kFrames = 16;

using Observations = sim::GeometricCamera::Observations;

struct Scene {
  int n_tags = 0;                    ///< tags visible in every frame
  double altitude_m = 0.0;           ///< camera above the pad
  Transform3<double> world_T_camera = Transform3<double>::Identity();
  Transform3<double> camera_T_platform = Transform3<double>::Identity();  ///< the true pose
  std::array<Observations, kFrames> frames{};
};

[[nodiscard]] inline sim::GeometricCameraParams bench_camera_params() {
  sim::GeometricCameraParams p;
  p.corner_noise_sd_px = 0.5;
  p.occlusion_probability = 0.0;
  p.min_tag_px = 14.0;  // see the file comment
  return p;
}

[[nodiscard]] inline const PadLayout<double>& pad() {
  static const PadLayout<double> layout = reference_pad<double>();
  return layout;
}

[[nodiscard]] inline const PinholeCamera<double>& camera() {
  static const PinholeCamera<double> cam{};
  return cam;
}

/// world_T_camera of a downward camera at (north, east, -altitude) with the
/// vehicle's roll, pitch, yaw (rad).
[[nodiscard]] inline Transform3<double> downward_camera(double north_m, double east_m, double altitude_m, double roll,
                                                        double pitch, double yaw) {
  const Mat3<double> world_R_body = rotation_from_euler(roll, pitch, yaw);
  return make_transform<double>(world_R_body * body_R_camera_down<double>(), Vec3<double>(north_m, east_m, -altitude_m));
}

/// Number of tags the geometric camera sees (noise-free rules) from this view.
[[nodiscard]] inline int visible_tags(const Transform3<double>& camera_T_platform) {
  const sim::GeometricCamera cam(bench_camera_params());
  int n = 0;
  for (const auto& tag : pad()) {
    n += cam.project(camera_T_platform, tag, camera()).visibility == sim::TagVisibility::Visible ? 1 : 0;
  }
  return n;
}

/// Scans horizontal offsets (a square spiral, 0.05 m steps) for a view that
/// sees exactly `n_wanted` tags; aborts the program when there is none.
[[nodiscard]] inline Scene make_scene(int n_wanted, double altitude_m, double roll, double pitch, double yaw,
                                      std::uint64_t seed) {
  Scene s;
  s.n_tags = n_wanted;
  s.altitude_m = altitude_m;
  bool found = false;
  for (int ring = 0; ring <= 80 && !found; ++ring) {
    for (int i = -ring; i <= ring && !found; ++i) {
      for (int j = -ring; j <= ring && !found; ++j) {
        if (std::abs(i) != ring && std::abs(j) != ring) continue;
        const Transform3<double> w = downward_camera(0.05 * i, 0.05 * j, altitude_m, roll, pitch, yaw);
        const Transform3<double> c = inverse<double>(w);
        if (visible_tags(c) == n_wanted) {
          s.world_T_camera = w;
          s.camera_T_platform = c;
          found = true;
        }
      }
    }
  }
  if (!found) {
    std::fprintf(stderr, "bench_scenes: no view with %d tags at %.2f m\n", n_wanted, altitude_m);
    std::abort();
  }
  const sim::GeometricCamera cam(bench_camera_params());
  sim::Rng rng(seed);
  for (auto& f : s.frames) {
    const Status st = cam.observe(s.camera_T_platform, pad(), camera(), rng, f);
    if (st != Status::Ok || static_cast<int>(f.size()) != n_wanted) {
      std::fprintf(stderr, "bench_scenes: a noisy frame of the %d-tag view has %zu tags\n", n_wanted, f.size());
      std::abort();
    }
  }
  return s;
}

/// The four scenes, built once: index 0..3 for 1, 4, 8, 13 tags.
[[nodiscard]] inline const Scene& scene(int n_tags) {
  static const std::array<Scene, 4> scenes = {
      make_scene(1, 5.0, 0.02, -0.03, 0.4, 11),
      make_scene(4, 6.0, 0.03, 0.02, -1.1, 12),
      make_scene(8, 3.0, -0.04, 0.05, 0.7, 13),
      make_scene(13, 1.05, 0.0, 0.0, 0.0, 14),
  };
  switch (n_tags) {
    case 1: return scenes[0];
    case 4: return scenes[1];
    case 8: return scenes[2];
    default: return scenes[3];
  }
}

/// The observation of tag `id` in a frame (aborts when it is not there).
[[nodiscard]] inline const TagObservation<double>& tag_in(const Observations& f, int id) {
  for (const auto& o : f) {
    if (o.id == id) return o;
  }
  std::fprintf(stderr, "bench_scenes: tag %d not in the frame\n", id);
  std::abort();
}

/// The one tag the planar-pose benchmarks use: outer tag 10 (0.30 m) of the
/// 8-tag view at 3 m, about 53 px across.
inline constexpr int kPlanarTagId = 10;

/// A frame-old prior of a scene: its true pose moved by 3 cm and 0.02 rad.
[[nodiscard]] inline Transform3<double> frame_old_prior(const Scene& sc) {
  Transform3<double> prior = sc.camera_T_platform;
  prior.linear() = so3_exp<double>(Vec3<double>(0.01, -0.015, 0.005)) * prior.linear();
  prior.translation() += Vec3<double>(0.03, -0.02, 0.01);
  return prior;
}

}  // namespace deckland::bench

// The bad-input contract of every public call that takes runtime data (issue 9, section 1).
//
// One test per row of docs/contract.md ("What every call does with bad input"): each feeds one
// kind of bad input — NaN/Inf in a field, time going backwards, a repeated stamp, dt of zero or of
// an hour, unknown and duplicate tag ids, degenerate corners, zero area, a negative or huge range,
// a range spike, an attitude that is not a rotation, invalid Params — and asserts the Status the
// call returns AND that the state stays safe: no non-finite output, the component unchanged where
// its doc comment says so, and for the LandingController no transition to Landing, no motors_off.
//
// The LandingController tests fly a kinematic vehicle (first-order response to the setpoint) over
// a static pad, with exact pad poses at 25 Hz, ultrasonic at 16.7 Hz and the land detector, to the
// hold phase of Compensation — the state from which Landing is one guard away — and inject the
// fault there.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <utility>

#include "test_helpers.hpp"
#include "deckland/control/altitude_steps.hpp"
#include "deckland/control/circle_search.hpp"
#include "deckland/control/heave_compensation.hpp"
#include "deckland/control/pi_tracker.hpp"
#include "deckland/control/placement.hpp"
#include "deckland/control/slanted_descent.hpp"
#include "deckland/core/frames.hpp"
#include "deckland/core/static_vector.hpp"
#include "deckland/estimation/deck_predictor.hpp"
#include "deckland/estimation/heave_filter.hpp"
#include "deckland/estimation/pad_tracker.hpp"
#include "deckland/estimation/vehicle_history.hpp"
#include "deckland/fsm/landing_fsm.hpp"
#include "deckland/landing_controller.hpp"
#include "deckland/landing_params.hpp"
#include "deckland/vision/camera_model.hpp"
#include "deckland/vision/pad_in_world.hpp"
#include "deckland/vision/pad_layout.hpp"
#include "deckland/vision/planar_pose.hpp"
#include "deckland/vision/pnp_refine.hpp"
#include "deckland/vision/pose_fusion.hpp"
#include "deckland/vision/tag_observation.hpp"

namespace deckland {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kHuge = 1e308;  // finite, but twice it is not

using Cam = PinholeCamera<double>;
using Obs = TagObservation<double>;
using Frame = StaticVector<Obs, 32>;
using Corners = std::array<Vec2<double>, 4>;
using Fusion = PoseFusion<double>;
using Ctl = LandingController<double>;

// ------------------------------------------------------------------ helpers

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

/// Equal to round-off (1e-9 absolute), printing both sides on failure.
template <typename A, typename B>
::testing::AssertionResult matrices_near_check(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return test::matrices_near(a, b, 1e-9);
}

template <typename M>
bool same(const Eigen::MatrixBase<M>& a, const Eigen::MatrixBase<M>& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (!same(static_cast<double>(a.derived().data()[i]), static_cast<double>(b.derived().data()[i]))) return false;
  }
  return true;
}

/// The heave filter's observable state (everything but its counters) is bit-identical.
::testing::AssertionResult same_heave(const HeaveFilter<double>& a, const HeaveFilter<double>& b) {
  if (a.initialized() != b.initialized()) return ::testing::AssertionFailure() << "initialized differs";
  if (!same(a.state(), b.state())) return ::testing::AssertionFailure() << "state differs";
  if (!same(a.covariance(), b.covariance())) return ::testing::AssertionFailure() << "covariance differs";
  if (!same(a.time(), b.time()))
    return ::testing::AssertionFailure() << "time differs: " << a.time() << " vs " << b.time();
  if (!same(a.last_accepted_time(), b.last_accepted_time())) return ::testing::AssertionFailure() << "last_accepted";
  if (!same(a.last_range_time(), b.last_range_time())) return ::testing::AssertionFailure() << "last_range_time";
  if (a.consecutive_rejections() != b.consecutive_rejections()) return ::testing::AssertionFailure() << "rejections";
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult heave_finite(const HeaveFilter<double>& f) {
  if (f.state().allFinite() && f.covariance().allFinite()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "state " << f.state().transpose() << " covariance\n" << f.covariance();
}

/// The pad tracker's observable state is bit-identical.
::testing::AssertionResult same_tracker(const PadTracker<double>& a, const PadTracker<double>& b) {
  if (a.initialised() != b.initialised()) return ::testing::AssertionFailure() << "initialised differs";
  if (!same(a.last_update_s(), b.last_update_s())) return ::testing::AssertionFailure() << "last_update_s differs";
  const TimeS t = a.last_update_s();
  if (!same(a.position_at(t), b.position_at(t))) return ::testing::AssertionFailure() << "position differs";
  if (!same(a.velocity(), b.velocity())) return ::testing::AssertionFailure() << "velocity differs";
  if (!same(a.covariance(), b.covariance())) return ::testing::AssertionFailure() << "covariance differs";
  if (!same(a.yaw_at(t), b.yaw_at(t))) return ::testing::AssertionFailure() << "yaw differs";
  if (a.consecutive_rejections() != b.consecutive_rejections()) return ::testing::AssertionFailure() << "rejections";
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult tracker_finite(const PadTracker<double>& f, TimeS t) {
  if (f.position_at(t).allFinite() && f.velocity_at(t).allFinite() && f.acceleration_at(t).allFinite() &&
      std::isfinite(f.yaw_at(t)) && f.covariance().allFinite()) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "non-finite pad track at t = " << t;
}

/// camera_T_platform of a level camera `height_m` above the pad centre, image top toward the bow.
Transform3<double> camera_T_platform_down(double height_m) {
  return make_transform<double>(Mat3<double>(body_R_camera_down<double>().transpose()),
                                Vec3<double>(0.0, 0.0, height_m));
}

/// The tags of `pad` whose four corners project inside the image (2 px margin), exact corners.
Frame project_pad(const PadLayout<double>& pad, const Cam& cam, const Transform3<double>& camera_T_platform) {
  Frame f;
  for (const auto& spec : pad) {
    Obs o;
    o.id = spec.id;
    bool inside = true;
    for (int c = 0; c < 4; ++c) {
      const Vec3<double> X = camera_T_platform * (spec.platform_T_tag * tag_corner<double>(c, spec.size_m));
      inside = inside && X.z() > 0.05;
      o.corners_px[static_cast<std::size_t>(c)] = cam.project(X);
      inside = inside && cam.contains(o.corners_px[static_cast<std::size_t>(c)], 2.0);
    }
    o.decision_margin = 50.0;
    if (inside) static_cast<void>(f.push_back(o));
  }
  return f;
}

/// The reference pad seen from 2 m straight down: all 13 tags in view.
Frame frame_2m() { return project_pad(reference_pad<double>(), Cam{}, camera_T_platform_down(2.0)); }

/// An 80 px square facing the camera, centred on (320, 240), in deckland's corner order.
Corners square_corners() {
  return {Vec2<double>(280, 280), Vec2<double>(360, 280), Vec2<double>(360, 200), Vec2<double>(280, 200)};
}

/// The index of the observation with this id.
std::size_t index_of(const Frame& f, int id) {
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f[i].id == id) return i;
  }
  return f.size();
}

/// A fusion result that failed is the identity pose with a finite covariance and nothing used.
template <typename R>
::testing::AssertionResult failed_safely(const R& r) {
  if (r.ok()) return ::testing::AssertionFailure() << "status ok";
  if (!r.camera_T_platform.matrix().isApprox(Mat4<double>::Identity()))
    return ::testing::AssertionFailure() << "pose not identity";
  if (!r.covariance.allFinite()) return ::testing::AssertionFailure() << "covariance not finite";
  if (r.n_used != 0) return ::testing::AssertionFailure() << "n_used = " << r.n_used;
  return ::testing::AssertionSuccess();
}

template <typename R>
::testing::AssertionResult pose_finite(const R& r) {
  if (r.camera_T_platform.matrix().allFinite() && r.covariance.allFinite()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "non-finite fused pose or covariance";
}

constexpr std::array<FusionMethod, 3> kMethods{FusionMethod::PaperLinear, FusionMethod::Robust, FusionMethod::Joint};

// ------------------------------------------------------------------ the closed loop

/// A kinematic vehicle over a static pad: pad centre at the NED origin, deck surface at z = 0, bow
/// north, vehicle level with yaw 0. The vehicle moves toward the setpoint with a 0.6 s time constant
/// (2 m/s at most) and falls at 0.3 m/s with the motors off.
struct Sim {
  Ctl ctl;
  Vec3<double> p{3.0, 0.0, -8.0};
  Vec3<double> v = Vec3<double>::Zero();
  Vec3<double> a = Vec3<double>::Zero();
  double t = 0.0;
  int k = 0;  // 50 Hz ticks
  Setpoint<double> sp{};
  bool vehicle_states = true, vision = true, ranges = true, land_detector = true;

  explicit Sim(const LandingParams<double>& params = LandingParams<double>()) : ctl(reference_pad<double>(), params) {}

  [[nodiscard]] double gear_height() const { return -(p.z() + ctl.params().gear_bottom_z_body_m); }
  [[nodiscard]] double range() const { return -(p.z() + ctl.params().body_t_range_sensor.z()); }
  [[nodiscard]] Transform3<double> camera_T_platform() const {
    const Transform3<double> world_T_body = make_transform<double>(Mat3<double>::Identity(), p);
    return inverse<double>(Transform3<double>(world_T_body * ctl.params().body_T_camera));
  }
  [[nodiscard]] VehicleState<double> state(double at) const {
    VehicleState<double> s;
    s.t = at;
    s.p_world_m = p;
    s.v_world_mps = v;
    s.a_world_mps2 = a;
    return s;
  }
  [[nodiscard]] Frame tags() const { return project_pad(reference_pad<double>(), ctl.params().camera, camera_T_platform()); }

  /// Moves the vehicle to the next tick and pushes the nominal inputs of that tick.
  void advance() {
    constexpr double dt = 0.02;
    t = dt * ++k;
    if (sp.valid && !sp.motors_off) {
      Vec3<double> v_new = (sp.position_ned - p) / 0.6;
      const double n = v_new.norm();
      if (n > 2.0) v_new *= 2.0 / n;
      a = (v_new - v) / dt;
      v = v_new;
    } else if (sp.motors_off) {
      a.setZero();
      v = Vec3<double>(0.0, 0.0, std::max(v.z(), 0.3));
    }
    p += v * dt;
    if (gear_height() < 0.0) {
      p.z() = -ctl.params().gear_bottom_z_body_m;
      v.setZero();
    }
    if (vehicle_states) static_cast<void>(ctl.push_vehicle_state(state(t)));
    if (k % 50 == 1) static_cast<void>(ctl.push_vessel_fix(t, Vec3<double>::Zero()));
    if (vision && k % 2 == 0 && gear_height() > 0.05) {
      static_cast<void>(ctl.push_pad_pose(t, camera_T_platform(), Mat6<double>::Identity() * 1e-4, 5));
    }
    if (ranges && k % 3 == 0) static_cast<void>(ctl.push_range(t, range()));
    if (land_detector) static_cast<void>(ctl.push_land_detector(t, gear_height() < 0.01));
  }
  /// One tick: nominal inputs, then `fault(*this)`, then step().
  template <typename Fault>
  void tick(Fault&& fault) {
    advance();
    fault(*this);
    sp = ctl.step(t);
  }
  void tick() {
    advance();
    sp = ctl.step(t);
  }
};

/// The hold phase of Compensation (gear ~0.5 m over the deck, timing the touchdown): Landing is
/// one guard away. Flown once, copied by every test.
const Sim& hold_snapshot() {
  static const Sim snap = [] {
    Sim s;
    while (s.t < 60.0 && !(s.ctl.state() == LandingState::Compensation && s.ctl.telemetry().compensation_phase == 1)) {
      s.tick();
    }
    return s;
  }();
  return snap;
}

Sim hold() {
  Sim s = hold_snapshot();
  EXPECT_EQ(s.ctl.state(), LandingState::Compensation);
  EXPECT_EQ(s.ctl.telemetry().compensation_phase, 1);
  return s;
}

bool setpoint_finite(const Setpoint<double>& sp) {
  if (!sp.position_ned.allFinite() || !std::isfinite(sp.yaw_rad)) return false;
  for (int i = 0; i < 3; ++i) {  // a feed-forward is finite or NaN ("none"), never infinite
    if (std::isinf(sp.velocity_ff_ned(i)) || std::isinf(sp.acceleration_ff_ned(i))) return false;
  }
  return true;
}

/// Ticks `n` times with `fault` applied every tick; every setpoint finite, never Landing, Landed
/// or motors_off.
template <typename Fault>
::testing::AssertionResult safe_run(Sim& s, int n, Fault&& fault) {
  for (int i = 0; i < n; ++i) {
    s.tick(fault);
    if (!setpoint_finite(s.sp)) return ::testing::AssertionFailure() << "non-finite setpoint at t = " << s.t;
    if (s.sp.motors_off) return ::testing::AssertionFailure() << "motors_off at t = " << s.t;
    if (s.ctl.state() == LandingState::Landing || s.ctl.state() == LandingState::Landed) {
      return ::testing::AssertionFailure() << to_string(s.ctl.state()) << " at t = " << s.t
                                           << " (gear height " << s.gear_height() << " m)";
    }
  }
  return ::testing::AssertionSuccess();
}

/// Both flights, ticked `n` times with the nominal inputs, give bit-identical setpoints: whatever
/// was pushed into one of them and not the other changed nothing.
::testing::AssertionResult same_run(Sim a, Sim b, int n) {
  for (int i = 0; i < n; ++i) {
    a.tick();
    b.tick();
    if (!same(a.sp.position_ned, b.sp.position_ned) || a.sp.yaw_rad != b.sp.yaw_rad || a.sp.state != b.sp.state ||
        a.sp.status != b.sp.status || a.sp.motors_off != b.sp.motors_off) {
      return ::testing::AssertionFailure() << "flights differ at tick " << i << ": " << a.sp.position_ned.transpose()
                                           << " (" << to_string(a.sp.state) << ") vs "
                                           << b.sp.position_ned.transpose() << " (" << to_string(b.sp.state) << ")";
    }
  }
  return ::testing::AssertionSuccess();
}

void no_fault(Sim&) {}

// ================================================================== vision/pad_layout.hpp

TagSpec<double> flat_tag(int id, double size_m, double x = 0.0, double y = 0.0) {
  TagSpec<double> t;
  t.id = id;
  t.size_m = size_m;
  t.platform_T_tag = make_transform<double>(platform_R_tag_flat<double>(), Vec3<double>(x, y, 0.0));
  return t;
}

TEST(Contract, PadLayoutAddDuplicateId) {
  PadLayout<double> pad;
  ASSERT_EQ(pad.add(flat_tag(1, 0.1)), Status::Ok);
  EXPECT_EQ(pad.add(flat_tag(1, 0.2, 0.5)), Status::DuplicateTagId);
  ASSERT_EQ(pad.size(), 1u);
  EXPECT_EQ(pad[0].size_m, 0.1);  // the first one is kept, unchanged
}

TEST(Contract, PadLayoutAddNegativeId) {
  PadLayout<double> pad;
  EXPECT_EQ(pad.add(flat_tag(-1, 0.1)), Status::InvalidArgument);
  EXPECT_TRUE(pad.empty());
}

TEST(Contract, PadLayoutAddBadSize) {
  for (const double size : {0.0, -0.1, kNaN, kInf, -kInf}) {
    PadLayout<double> pad;
    EXPECT_EQ(pad.add(flat_tag(1, size)), Status::InvalidArgument) << size;
    EXPECT_TRUE(pad.empty());
  }
}

TEST(Contract, PadLayoutAddNonFiniteTranslation) {
  PadLayout<double> pad;
  TagSpec<double> t = flat_tag(1, 0.1);
  t.platform_T_tag.translation().y() = kNaN;
  EXPECT_EQ(pad.add(t), Status::NonFinite);
  t.platform_T_tag.translation().y() = kInf;
  EXPECT_EQ(pad.add(t), Status::NonFinite);
  EXPECT_TRUE(pad.empty());
}

TEST(Contract, PadLayoutAddNonRotation) {
  Mat3<double> reflected = Mat3<double>::Identity();
  reflected(2, 2) = -1.0;
  Mat3<double> sheared = Mat3<double>::Identity();
  sheared(0, 1) = 0.1;
  Mat3<double> with_nan = Mat3<double>::Identity();
  with_nan(1, 1) = kNaN;
  for (const Mat3<double>& R : {Mat3<double>(2.0 * Mat3<double>::Identity()), reflected, sheared, with_nan,
                                Mat3<double>(Mat3<double>::Zero())}) {
    PadLayout<double> pad;
    TagSpec<double> t = flat_tag(1, 0.1);
    t.platform_T_tag.linear() = R;
    EXPECT_EQ(pad.add(t), Status::InvalidRotation);
    EXPECT_TRUE(pad.empty());
  }
}

TEST(Contract, PadLayoutAddQuaternionZeroOrNaN) {
  PadLayout<double> pad;
  EXPECT_EQ(pad.add(1, 0.1, 0, 0, 0, 0, 0, 0, 0), Status::InvalidRotation);
  EXPECT_EQ(pad.add(1, 0.1, 0, 0, 0, kNaN, 0, 0, 0), Status::InvalidRotation);
  EXPECT_EQ(pad.add(1, 0.1, 0, 0, 0, kInf, 0, 0, 0), Status::InvalidRotation);
  EXPECT_EQ(pad.add_from_apriltag_ros_bundle(1, 0.1, 0, 0, 0, 0, 0, 0, 0), Status::InvalidRotation);
  EXPECT_TRUE(pad.empty());
}

TEST(Contract, PadLayoutAddQuaternionNotUnit) {
  // A quaternion of any finite, non-zero norm is normalised (documented), and the tag is a rotation.
  PadLayout<double> pad;
  EXPECT_EQ(pad.add(1, 0.1, 0, 0, 0, 2.0, 0, 0, 0), Status::Ok);
  ASSERT_EQ(pad.size(), 1u);
  EXPECT_TRUE(is_rotation<double>(pad[0].platform_T_tag.linear(), 1e-12));
}

TEST(Contract, PadLayoutAddBeyondCapacity) {
  PadLayout<double, 2> pad;
  ASSERT_EQ(pad.add(flat_tag(1, 0.1)), Status::Ok);
  ASSERT_EQ(pad.add(flat_tag(2, 0.1)), Status::Ok);
  EXPECT_EQ(pad.add(flat_tag(3, 0.1)), Status::CapacityExceeded);
  EXPECT_EQ(pad.size(), 2u);
}

TEST(Contract, PadLayoutFromListWithBadTag) {
  // GIVEN a list whose second tag has a zero size and whose third repeats an id
  const std::array<TagSpec<double>, 4> list{flat_tag(1, 0.1), flat_tag(2, 0.0), flat_tag(1, 0.1), flat_tag(3, 0.1)};
  const PadLayout<double> pad{Span<TagSpec<double>>(list)};
  // THEN the first failure is kept, the good tags are in
  EXPECT_EQ(pad.status(), Status::InvalidArgument);
  EXPECT_EQ(pad.error_index(), 1);
  EXPECT_EQ(pad.size(), 2u);
}

// ================================================================== vision/planar_pose.hpp

::testing::AssertionResult planar_finite(const PlanarPoseResult<double>& r) {
  for (const auto& s : r.solutions) {
    if (!s.camera_T_tag.matrix().allFinite() || !std::isfinite(s.rms_px))
      return ::testing::AssertionFailure() << "non-finite planar solution";
  }
  return ::testing::AssertionSuccess();
}

TEST(Contract, PlanarPoseGoodCornersControl) {
  const auto r = solve_planar_pose<double>(square_corners(), 0.3, Cam{});
  EXPECT_EQ(r.status, Status::Ok);
  EXPECT_TRUE(planar_finite(r));
}

TEST(Contract, PlanarPoseNaNCorner) {
  for (std::size_t i = 0; i < 4; ++i) {
    Corners c = square_corners();
    c[i].y() = kNaN;
    const auto r = solve_planar_pose<double>(c, 0.3, Cam{});
    EXPECT_EQ(r.status, Status::NonFinite);
    EXPECT_TRUE(planar_finite(r));
  }
}

TEST(Contract, PlanarPoseInfCorner) {
  Corners c = square_corners();
  c[2].x() = -kInf;
  const auto r = solve_planar_pose<double>(c, 0.3, Cam{});
  EXPECT_EQ(r.status, Status::NonFinite);
  EXPECT_TRUE(planar_finite(r));
}

TEST(Contract, PlanarPoseBadSize) {
  for (const double size : {0.0, -0.3, kNaN, kInf}) {
    const auto r = solve_planar_pose<double>(square_corners(), size, Cam{});
    EXPECT_EQ(r.status, Status::InvalidArgument) << size;
    EXPECT_TRUE(planar_finite(r));
  }
}

TEST(Contract, PlanarPoseInvalidCamera) {
  Cam zero_f;
  zero_f.fx = 0.0;
  Cam nan_c;
  nan_c.cy = kNaN;
  Cam no_image;
  no_image.width = 0;
  for (const Cam& cam : {zero_f, nan_c, no_image}) {
    const auto r = solve_planar_pose<double>(square_corners(), 0.3, cam);
    EXPECT_EQ(r.status, Status::InvalidArgument);
    EXPECT_TRUE(planar_finite(r));
  }
}

TEST(Contract, PlanarPoseZeroArea) {
  const Corners point{Vec2<double>(300, 200), Vec2<double>(300, 200), Vec2<double>(300, 200), Vec2<double>(300, 200)};
  const Corners tiny{Vec2<double>(300, 201), Vec2<double>(301, 201), Vec2<double>(301, 200), Vec2<double>(300, 200)};
  for (const Corners& c : {point, tiny}) {
    const auto r = solve_planar_pose<double>(c, 0.3, Cam{});
    EXPECT_EQ(r.status, Status::ZeroArea);
    EXPECT_TRUE(planar_finite(r));
  }
}

TEST(Contract, PlanarPoseFourCollinear) {
  const Corners c{Vec2<double>(100, 100), Vec2<double>(200, 150), Vec2<double>(300, 200), Vec2<double>(400, 250)};
  const auto r = solve_planar_pose<double>(c, 0.3, Cam{});
  EXPECT_EQ(r.status, Status::ZeroArea);  // a line encloses no area
  EXPECT_TRUE(planar_finite(r));
}

TEST(Contract, PlanarPoseThreeCollinear) {
  Corners c = square_corners();
  c[1] = 0.5 * (c[0] + c[2]);  // a triangle: the angle at corner 1 is 180 deg
  const auto r = solve_planar_pose<double>(c, 0.3, Cam{});
  EXPECT_EQ(r.status, Status::DegenerateGeometry);
  EXPECT_TRUE(planar_finite(r));
}

TEST(Contract, PlanarPoseSelfIntersecting) {
  // A bow tie with unequal lobes (net area 600 px^2).
  const Corners c{Vec2<double>(280, 280), Vec2<double>(360, 200), Vec2<double>(400, 280), Vec2<double>(300, 190)};
  ASSERT_GT(std::abs(signed_area_px<double>(c)), 4.0);
  const auto r = solve_planar_pose<double>(c, 0.3, Cam{});
  EXPECT_EQ(r.status, Status::DegenerateGeometry);
  EXPECT_TRUE(planar_finite(r));
}

TEST(Contract, PlanarPoseSymmetricBowTie) {
  // Corners 1 and 2 swapped: the two lobes cancel, the net area is zero.
  Corners c = square_corners();
  std::swap(c[1], c[2]);
  const auto r = solve_planar_pose<double>(c, 0.3, Cam{});
  EXPECT_EQ(r.status, Status::ZeroArea);
  EXPECT_TRUE(planar_finite(r));
}

TEST(Contract, PlanarPoseNonConvex) {
  Corners c = square_corners();
  c[2] = Vec2<double>(330, 250);  // pushed inside: a dart
  const auto r = solve_planar_pose<double>(c, 0.3, Cam{});
  EXPECT_EQ(r.status, Status::DegenerateGeometry);
  EXPECT_TRUE(planar_finite(r));
}

TEST(Contract, PlanarPoseMirrored) {
  // Clockwise as drawn: a tag seen from behind, or a mirrored detection.
  Corners c = square_corners();
  std::swap(c[1], c[3]);
  const auto r = solve_planar_pose<double>(c, 0.3, Cam{});
  EXPECT_EQ(r.status, Status::DegenerateGeometry);
  EXPECT_TRUE(planar_finite(r));
}

// ================================================================== vision/pnp_refine.hpp

TEST(Contract, RefinePoseEmpty) {
  Transform3<double> T = make_transform<double>(Mat3<double>::Identity(), Vec3<double>(0, 0, 2));
  const Transform3<double> before = T;
  const auto r = refine_pose<double>(Cam{}, nullptr, nullptr, 0, T);
  EXPECT_EQ(r.status, Status::EmptyInput);
  EXPECT_TRUE(T.matrix() == before.matrix());
}

TEST(Contract, RefinePoseNonFiniteStart) {
  std::array<Vec3<double>, 4> X;
  std::array<Vec2<double>, 4> u;
  for (int i = 0; i < 4; ++i) {
    X[static_cast<std::size_t>(i)] = tag_corner<double>(i, 0.3);
    u[static_cast<std::size_t>(i)] = square_corners()[static_cast<std::size_t>(i)];
  }
  Transform3<double> T = make_transform<double>(Mat3<double>::Identity(), Vec3<double>(0, kNaN, 2));
  const auto r = refine_pose<double>(Cam{}, X.data(), u.data(), 4, T);
  EXPECT_EQ(r.status, Status::NonFinite);
  EXPECT_TRUE(std::isnan(T.translation().y()));  // left as given
}

TEST(Contract, RefinePoseBehindCamera) {
  std::array<Vec3<double>, 4> X;
  std::array<Vec2<double>, 4> u;
  for (int i = 0; i < 4; ++i) {
    X[static_cast<std::size_t>(i)] = tag_corner<double>(i, 0.3);
    u[static_cast<std::size_t>(i)] = square_corners()[static_cast<std::size_t>(i)];
  }
  Transform3<double> T = make_transform<double>(Mat3<double>::Identity(), Vec3<double>(0, 0, -2));
  const Transform3<double> before = T;
  const auto r = refine_pose<double>(Cam{}, X.data(), u.data(), 4, T);
  EXPECT_EQ(r.status, Status::BehindCamera);
  EXPECT_TRUE(T.matrix() == before.matrix());
}

TEST(Contract, RefinePoseNaNPixel) {
  // A NaN pixel is NonFinite (checked before any projection, never mistaken for BehindCamera);
  // the pose is left unchanged.
  std::array<Vec3<double>, 4> X;
  std::array<Vec2<double>, 4> u;
  for (int i = 0; i < 4; ++i) {
    X[static_cast<std::size_t>(i)] = tag_corner<double>(i, 0.3);
    u[static_cast<std::size_t>(i)] = square_corners()[static_cast<std::size_t>(i)];
  }
  u[3].x() = kNaN;
  Transform3<double> T = make_transform<double>(Mat3<double>::Identity(), Vec3<double>(0, 0, 2));
  const Transform3<double> before = T;
  const auto r = refine_pose<double>(Cam{}, X.data(), u.data(), 4, T);
  EXPECT_EQ(r.status, Status::NonFinite);
  EXPECT_TRUE(T.matrix() == before.matrix());
}

// ================================================================== vision/pose_fusion.hpp

TEST(Contract, FusionGoodFrameControl) {
  const Fusion fusion(reference_pad<double>(), Cam{});
  const Frame f = frame_2m();
  ASSERT_EQ(f.size(), 13u);
  for (const FusionMethod m : kMethods) {
    const auto r = fusion.fuse(f, m);
    EXPECT_EQ(r.status, Status::Ok) << to_string(m);
    EXPECT_EQ(r.n_used, 13);
    EXPECT_TRUE(pose_finite(r));
  }
}

TEST(Contract, FusionEmptySet) {
  const Fusion fusion(reference_pad<double>(), Cam{});
  for (const FusionMethod m : kMethods) {
    const auto r = fusion.fuse(Span<Obs>(), m);
    EXPECT_EQ(r.status, Status::EmptyInput);
    EXPECT_TRUE(failed_safely(r));
    EXPECT_TRUE(r.tags.empty());
  }
  const Obs* null_data = nullptr;
  EXPECT_EQ(fusion.fuse(Span<Obs>(null_data, 5)).status, Status::EmptyInput);  // a null pointer is empty
}

TEST(Contract, FusionNaNCorners) {
  const Fusion fusion(reference_pad<double>(), Cam{});
  Frame f = frame_2m();
  for (auto& o : f) o.corners_px[1].x() = kNaN;
  for (const FusionMethod m : kMethods) {
    const auto r = fusion.fuse(f, m);
    EXPECT_EQ(r.status, Status::NonFinite) << to_string(m);
    EXPECT_TRUE(failed_safely(r));
    ASSERT_EQ(r.tags.size(), f.size());
    for (const auto& t : r.tags) EXPECT_EQ(t.status, Status::NonFinite);
  }
}

TEST(Contract, FusionInfCorners) {
  const Fusion fusion(reference_pad<double>(), Cam{});
  Frame f = frame_2m();
  for (auto& o : f) o.corners_px[3].y() = kInf;
  for (const FusionMethod m : kMethods) {
    const auto r = fusion.fuse(f, m);
    EXPECT_EQ(r.status, Status::NonFinite) << to_string(m);
    EXPECT_TRUE(failed_safely(r));
  }
}

TEST(Contract, FusionOneBadTagAmongGood) {
  // A NaN corner in one tag drops that tag only; the pose comes from the others.
  const Fusion fusion(reference_pad<double>(), Cam{});
  Frame f = frame_2m();
  const std::size_t i = index_of(f, 10);
  f[i].corners_px[0].x() = kNaN;
  for (const FusionMethod m : kMethods) {
    const auto r = fusion.fuse(f, m);
    EXPECT_EQ(r.status, Status::Ok) << to_string(m);
    EXPECT_EQ(r.tags[i].status, Status::NonFinite);
    EXPECT_FALSE(r.used(10));
    EXPECT_EQ(r.n_used, 12);
    EXPECT_TRUE(pose_finite(r));
    EXPECT_LT((r.camera_T_platform.translation() - Vec3<double>(0, 0, 2)).norm(), 0.01);
  }
}

TEST(Contract, FusionUnknownId) {
  const Fusion fusion(reference_pad<double>(), Cam{});
  Frame only = frame_2m();
  for (auto& o : only) o.id += 100;
  for (const FusionMethod m : kMethods) {
    const auto r = fusion.fuse(only, m);
    EXPECT_EQ(r.status, Status::UnknownTagId);
    EXPECT_TRUE(failed_safely(r));
  }
  Frame mixed = frame_2m();
  mixed[index_of(mixed, 3)].id = 77;
  const auto r = fusion.fuse(mixed);
  EXPECT_EQ(r.status, Status::Ok);
  EXPECT_EQ(r.tags[index_of(mixed, 77)].status, Status::UnknownTagId);
  EXPECT_EQ(r.n_used, 12);
}

TEST(Contract, FusionDuplicateId) {
  const Fusion fusion(reference_pad<double>(), Cam{});
  Frame f = frame_2m();
  const std::size_t i12 = index_of(f, 12);
  f[index_of(f, 11)].id = 12;  // two detections claim id 12
  for (const FusionMethod m : kMethods) {
    const auto r = fusion.fuse(f, m);
    EXPECT_EQ(r.status, Status::Ok) << to_string(m);
    EXPECT_EQ(r.tags[i12].status, Status::DuplicateTagId);
    EXPECT_EQ(r.tags[index_of(f, 12)].status, Status::DuplicateTagId);
    EXPECT_EQ(r.n_used, 11);
    EXPECT_TRUE(pose_finite(r));
  }
  Frame twice;
  ASSERT_TRUE(twice.push_back(frame_2m()[0]));
  ASSERT_TRUE(twice.push_back(frame_2m()[0]));
  const auto r = fusion.fuse(twice);
  EXPECT_EQ(r.status, Status::DuplicateTagId);
  EXPECT_TRUE(failed_safely(r));
}

TEST(Contract, FusionCollinearCorners) {
  const Fusion fusion(reference_pad<double>(), Cam{});
  Frame f = frame_2m();
  for (auto& o : f) o.corners_px[1] = 0.5 * (o.corners_px[0] + o.corners_px[2]);
  for (const FusionMethod m : kMethods) {
    const auto r = fusion.fuse(f, m);
    EXPECT_EQ(r.status, Status::DegenerateGeometry) << to_string(m);
    EXPECT_TRUE(failed_safely(r));
  }
}

TEST(Contract, FusionSelfIntersectingCorners) {
  const Fusion fusion(reference_pad<double>(), Cam{});
  Frame f = frame_2m();
  for (auto& o : f) {  // swap corners 1 and 2, then pull corner 3 outward: a bow tie with unequal lobes
    std::swap(o.corners_px[1], o.corners_px[2]);
    // Away from corner 2 (the other end of the edge that crosses 0-1). The net (shoelace) area
    // changes by cross(delta_3, c0 - c2) / 2, so the move must not be parallel to c0 - c2 (moving
    // corner 3 away from corner 1 is, for a square, and keeps the net area at zero).
    o.corners_px[3] += 0.3 * (o.corners_px[3] - o.corners_px[2]);
    ASSERT_GT(std::abs(signed_area_px<double>(o.corners_px)), 4.0);
  }
  for (const FusionMethod m : kMethods) {
    const auto r = fusion.fuse(f, m);
    EXPECT_EQ(r.status, Status::DegenerateGeometry) << to_string(m);
    EXPECT_TRUE(failed_safely(r));
  }
}

TEST(Contract, FusionZeroArea) {
  const Fusion fusion(reference_pad<double>(), Cam{});
  Frame f = frame_2m();
  for (auto& o : f) {
    for (auto& c : o.corners_px) c = o.corners_px[0];
  }
  for (const FusionMethod m : kMethods) {
    const auto r = fusion.fuse(f, m);
    EXPECT_EQ(r.status, Status::ZeroArea) << to_string(m);
    EXPECT_TRUE(failed_safely(r));
  }
}

TEST(Contract, FusionCornersOutsideImage) {
  const Fusion fusion(reference_pad<double>(), Cam{});
  Frame f = frame_2m();
  for (auto& o : f) o.corners_px[2].x() += 700.0;
  Frame edge = frame_2m();  // a corner on the image edge, inside the 1 px margin
  for (auto& o : edge) o.corners_px[0].x() = -0.5;
  for (const FusionMethod m : kMethods) {
    const auto r = fusion.fuse(f, m);
    EXPECT_EQ(r.status, Status::OutOfRange) << to_string(m);
    EXPECT_TRUE(failed_safely(r));
    EXPECT_EQ(fusion.fuse(edge, m).status, Status::OutOfRange);
  }
}

TEST(Contract, FusionInconsistentTag) {
  // A valid id with a wrong pose (a false detection): its corners shifted by 60 px.
  const Fusion fusion(reference_pad<double>(), Cam{});
  Frame f = frame_2m();
  const std::size_t i = index_of(f, 11);
  for (auto& c : f[i].corners_px) c += Vec2<double>(60.0, -40.0);
  for (const FusionMethod m : {FusionMethod::Robust, FusionMethod::Joint}) {
    const auto r = fusion.fuse(f, m);
    EXPECT_EQ(r.status, Status::Ok) << to_string(m);
    EXPECT_EQ(r.tags[i].status, Status::InconsistentPose);
    EXPECT_FALSE(r.used(11));
    EXPECT_LT((r.camera_T_platform.translation() - Vec3<double>(0, 0, 2)).norm(), 0.01);
  }
}

TEST(Contract, FusionLayoutBadTagSize) {
  for (const double size : {0.0, -0.1}) {
    const std::array<TagSpec<double>, 2> list{flat_tag(1, 0.1), flat_tag(2, size, 0.2)};
    const PadLayout<double> pad{Span<TagSpec<double>>(list)};
    const Fusion fusion(pad, Cam{});
    EXPECT_EQ(fusion.config_status(), Status::InvalidLayout);
    const auto r = fusion.fuse(frame_2m());
    EXPECT_EQ(r.status, Status::InvalidLayout);
    EXPECT_TRUE(failed_safely(r));
  }
}

TEST(Contract, FusionLayoutEmpty) {
  const Fusion fusion(PadLayout<double>{}, Cam{});
  EXPECT_EQ(fusion.config_status(), Status::InvalidLayout);
  EXPECT_EQ(fusion.fuse(frame_2m()).status, Status::InvalidLayout);
}

TEST(Contract, FusionInvalidParamsOrCamera) {
  FusionParams<double> bad;
  bad.corner_sigma_px = kNaN;
  const Fusion a(reference_pad<double>(), Cam{}, bad);
  EXPECT_EQ(a.config_status(), Status::InvalidParams);
  EXPECT_TRUE(failed_safely(a.fuse(frame_2m())));
  EXPECT_EQ(a.fuse(frame_2m()).status, Status::InvalidParams);
  Cam cam;
  cam.fy = -1.0;
  const Fusion b(reference_pad<double>(), cam);
  EXPECT_EQ(b.config_status(), Status::InvalidParams);
  EXPECT_EQ(b.fuse(frame_2m()).status, Status::InvalidParams);
}

TEST(Contract, FusionUnknownMethod) {
  // A FusionMethod outside the enum (a corrupt config value) is refused: fuse() answers
  // InvalidParams, failed safely (identity pose, nothing used), and FusionParams::validate() names
  // "method".
  const Fusion fusion(reference_pad<double>(), Cam{});
  const auto r = fusion.fuse(frame_2m(), static_cast<FusionMethod>(7));
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(failed_safely(r));
  FusionParams<double> p;
  p.method = static_cast<FusionMethod>(7);
  EXPECT_STREQ(p.validate(), "method");
}

TEST(Contract, FusionNonFinitePriorIgnored) {
  const Fusion fusion(reference_pad<double>(), Cam{});
  Frame one;  // a lone tag: the prior would decide between its two solutions
  ASSERT_TRUE(one.push_back(frame_2m()[index_of(frame_2m(), 12)]));
  Transform3<double> nan_prior = camera_T_platform_down(2.0);
  nan_prior.translation().x() = kNaN;
  Transform3<double> not_rotation = camera_T_platform_down(2.0);
  not_rotation.linear() *= 2.0;
  const auto ref = fusion.fuse(one, FusionMethod::Robust);
  for (const Transform3<double>* prior : {&nan_prior, &not_rotation}) {
    const auto r = fusion.fuse(one, FusionMethod::Robust, prior);
    EXPECT_EQ(r.status, ref.status);
    EXPECT_EQ(r.ambiguous, ref.ambiguous);
    EXPECT_TRUE(r.camera_T_platform.matrix() == ref.camera_T_platform.matrix());
  }
}

TEST(Contract, FusionMoreObservationsThanCapacity) {
  const PoseFusion<double, 4> fusion(PadLayout<double, 4>{Span<TagSpec<double>>(std::array<TagSpec<double>, 2>{
                                         flat_tag(1, 0.1), flat_tag(2, 0.1, 0.2)})},
                                     Cam{});
  std::array<Obs, 6> obs{};
  for (auto& o : obs) o.id = 9;  // unknown ids
  const auto r = fusion.fuse(Span<Obs>(obs));
  EXPECT_EQ(r.n_dropped, 2u);
  EXPECT_EQ(r.tags.size(), 4u);
  EXPECT_EQ(r.status, Status::UnknownTagId);
  EXPECT_TRUE(failed_safely(r));
}

// ================================================================== vision/pad_in_world.hpp

TEST(Contract, PadInWorldNonFinite) {
  const Transform3<double> cTp = camera_T_platform_down(2.0);
  const Transform3<double> bTc = make_transform<double>(body_R_camera_down<double>(), Vec3<double>(0, 0, 0.05));
  const Mat6<double> cov = Mat6<double>::Identity() * 1e-4;
  VehicleState<double> vs;
  PadInWorld<double> out;
  out.t_exposure = 42.0;
  Transform3<double> bad_pose = cTp;
  bad_pose.translation().z() = kNaN;
  Mat6<double> bad_cov = cov;
  bad_cov(3, 4) = kInf;
  VehicleState<double> bad_vs = vs;
  bad_vs.world_q_body.w() = kNaN;
  EXPECT_EQ(pad_in_world<double>(bad_pose, cov, bTc, vs, out), Status::NonFinite);
  EXPECT_EQ(pad_in_world<double>(cTp, bad_cov, bTc, vs, out), Status::NonFinite);
  EXPECT_EQ(pad_in_world<double>(cTp, cov, bTc, bad_vs, out), Status::NonFinite);
  EXPECT_EQ(out.t_exposure, 42.0);  // untouched
}

TEST(Contract, PadInWorldNonUnitAttitude) {
  // A review's case: a zero attitude quaternion (a caller that bypasses VehicleHistory) gave a zero
  // rotation and Ok with e = 0. An attitude whose norm is off 1 by more than 1e-2 is InvalidRotation.
  const Transform3<double> cTp = camera_T_platform_down(2.0);
  const Transform3<double> bTc = make_transform<double>(body_R_camera_down<double>(), Vec3<double>(0, 0, 0.05));
  const Mat6<double> cov = Mat6<double>::Identity() * 1e-4;
  PadInWorld<double> out;
  out.t_exposure = 42.0;
  for (const double scale : {0.0, 0.5, 1.02}) {
    VehicleState<double> vs;
    vs.world_q_body.coeffs() *= scale;
    EXPECT_EQ(pad_in_world<double>(cTp, cov, bTc, vs, out), Status::InvalidRotation) << scale;
  }
  EXPECT_EQ(out.t_exposure, 42.0);  // untouched
  VehicleState<double> vs;
  vs.world_q_body.coeffs() *= 1.005;  // within the tolerance: normalised
  EXPECT_EQ(pad_in_world<double>(cTp, cov, bTc, vs, out), Status::Ok);
  EXPECT_TRUE(out.e_world_m.allFinite());
  EXPECT_GT(out.e_world_m.norm(), 1.5);
}

TEST(Contract, PadInWorldNonRotation) {
  Transform3<double> cTp = camera_T_platform_down(2.0);
  cTp.linear() *= 1.1;
  const Transform3<double> bTc = make_transform<double>(body_R_camera_down<double>(), Vec3<double>(0, 0, 0.05));
  PadInWorld<double> out;
  out.t_exposure = 42.0;
  EXPECT_EQ(pad_in_world<double>(cTp, Mat6<double>::Identity(), bTc, VehicleState<double>{}, out),
            Status::InvalidRotation);
  EXPECT_EQ(out.t_exposure, 42.0);
}

// ================================================================== estimation/vehicle_history.hpp

VehicleState<double> vstate(double t, double x = 0.0) {
  VehicleState<double> s;
  s.t = t;
  s.p_world_m = Vec3<double>(x, 0.0, -5.0);
  s.v_world_mps = Vec3<double>(1.0, 0.0, 0.0);
  return s;
}

::testing::AssertionResult same_newest(const VehicleHistory<double>& h, std::size_t size, double t_newest) {
  if (h.size() != size) return ::testing::AssertionFailure() << "size " << h.size() << " != " << size;
  if (h.newest().t != t_newest) return ::testing::AssertionFailure() << "newest t " << h.newest().t;
  return ::testing::AssertionSuccess();
}

TEST(Contract, VehicleHistoryPushNaNTime) {
  VehicleHistory<double> h;
  ASSERT_EQ(h.push(vstate(1.0)), Status::Ok);
  EXPECT_EQ(h.push(vstate(kNaN)), Status::TimeNonFinite);
  EXPECT_EQ(h.push(vstate(kInf)), Status::TimeNonFinite);
  EXPECT_TRUE(same_newest(h, 1, 1.0));
}

TEST(Contract, VehicleHistoryPushNaNField) {
  VehicleHistory<double> h;
  ASSERT_EQ(h.push(vstate(1.0)), Status::Ok);
  VehicleState<double> s = vstate(2.0);
  s.p_world_m.y() = kNaN;
  EXPECT_EQ(h.push(s), Status::NonFinite);
  s = vstate(2.0);
  s.v_world_mps.z() = -kInf;
  EXPECT_EQ(h.push(s), Status::NonFinite);
  s = vstate(2.0);
  s.world_q_body.x() = kNaN;
  EXPECT_EQ(h.push(s), Status::NonFinite);
  EXPECT_TRUE(same_newest(h, 1, 1.0));
}

TEST(Contract, VehicleHistoryPushAbsurdMagnitude) {
  // Finite but no vehicle's: two states at -1e308 and +1e308 m interpolated to Inf (their difference
  // overflows), 0 * Inf to NaN. Refused with InvalidArgument, the history unchanged.
  VehicleHistory<double> h;
  ASSERT_EQ(h.push(vstate(1.0)), Status::Ok);
  for (const double x : {1e308, -1e308, 1e7, -1e7}) {
    VehicleState<double> s = vstate(2.0);
    s.p_world_m.x() = x;
    EXPECT_EQ(h.push(s), Status::InvalidArgument) << x;
  }
  for (const double v : {1e308, -1e3}) {
    VehicleState<double> s = vstate(2.0);
    s.v_world_mps.y() = v;
    EXPECT_EQ(h.push(s), Status::InvalidArgument) << v;
  }
  EXPECT_TRUE(same_newest(h, 1, 1.0));
  // just inside the bounds: taken
  VehicleState<double> s = vstate(2.0);
  s.p_world_m.x() = 9.9e6;
  s.v_world_mps.y() = 999.0;
  EXPECT_EQ(h.push(s), Status::Ok);
}

TEST(Contract, VehicleHistoryPushNonRotationQuaternion) {
  VehicleHistory<double> h;
  ASSERT_EQ(h.push(vstate(1.0)), Status::Ok);
  for (const double scale : {0.0, 0.5, 0.98, 1.02, 2.0}) {
    VehicleState<double> s = vstate(2.0);
    s.world_q_body.coeffs() *= scale;
    EXPECT_EQ(h.push(s), Status::InvalidRotation) << scale;
  }
  EXPECT_TRUE(same_newest(h, 1, 1.0));
  // within 1e-2 of unit norm: accepted and normalised
  VehicleState<double> s = vstate(2.0);
  s.world_q_body.coeffs() *= 1.005;
  EXPECT_EQ(h.push(s), Status::Ok);
  EXPECT_NEAR(h.newest().world_q_body.norm(), 1.0, 1e-15);
}

TEST(Contract, VehicleHistoryPushNonFiniteAcceleration) {
  // The acceleration is optional: a non-finite one means "unknown" (all NaN), the state is used.
  VehicleHistory<double> h;
  VehicleState<double> s = vstate(1.0);
  s.a_world_mps2 = Vec3<double>(0.1, kInf, 0.2);
  EXPECT_EQ(h.push(s), Status::Ok);
  EXPECT_TRUE(h.newest().a_world_mps2.array().isNaN().all());
}

TEST(Contract, VehicleHistoryPushBackwards) {
  VehicleHistory<double> h;
  ASSERT_EQ(h.push(vstate(2.0)), Status::Ok);
  EXPECT_EQ(h.push(vstate(1.0)), Status::TimeOutOfOrder);
  EXPECT_TRUE(same_newest(h, 1, 2.0));
}

TEST(Contract, VehicleHistoryPushRepeated) {
  VehicleHistory<double> h;
  ASSERT_EQ(h.push(vstate(2.0, 1.0)), Status::Ok);
  EXPECT_EQ(h.push(vstate(2.0, 5.0)), Status::TimeRepeated);
  EXPECT_TRUE(same_newest(h, 1, 2.0));
  EXPECT_EQ(h.newest().p_world_m.x(), 1.0);
}

TEST(Contract, VehicleHistoryPushFarFuture) {
  // The history has no clock: a state stamped far ahead is accepted, and every later state stamped
  // before it is then out of order (the LandingController, which has a clock, refuses such a state
  // with TimeInFuture; see Contract.ControllerVehicleStateFutureStamp).
  VehicleHistory<double> h;
  ASSERT_EQ(h.push(vstate(1.0)), Status::Ok);
  EXPECT_EQ(h.push(vstate(1e6)), Status::Ok);
  EXPECT_EQ(h.push(vstate(1.02)), Status::TimeOutOfOrder);
  EXPECT_TRUE(same_newest(h, 2, 1e6));
}

TEST(Contract, VehicleHistoryAtEmpty) {
  const VehicleHistory<double> h;
  VehicleState<double> out = vstate(7.0);
  EXPECT_EQ(h.at(1.0, out), Status::NotInitialized);
  EXPECT_EQ(out.t, 7.0);
}

TEST(Contract, VehicleHistoryAtNaN) {
  VehicleHistory<double> h;
  ASSERT_EQ(h.push(vstate(1.0)), Status::Ok);
  VehicleState<double> out = vstate(7.0);
  EXPECT_EQ(h.at(kNaN, out), Status::TimeNonFinite);
  EXPECT_EQ(h.at(kInf, out), Status::TimeNonFinite);
  EXPECT_EQ(out.t, 7.0);
}

TEST(Contract, VehicleHistoryAtTooOld) {
  VehicleHistory<double, 8> h;
  for (int i = 0; i < 20; ++i) ASSERT_EQ(h.push(vstate(0.01 * i)), Status::Ok);  // the first 12 pushed out
  VehicleState<double> out = vstate(7.0);
  EXPECT_EQ(h.at(0.05, out), Status::TimeTooOld);
  EXPECT_EQ(out.t, 7.0);
  EXPECT_EQ(h.at(0.125, out), Status::Ok);  // inside the held span: interpolated
  EXPECT_TRUE(out.p_world_m.allFinite());
}

TEST(Contract, VehicleHistoryAtFuture) {
  VehicleHistory<double> h(0.1);
  ASSERT_EQ(h.push(vstate(1.0)), Status::Ok);
  VehicleState<double> out = vstate(7.0);
  EXPECT_EQ(h.at(1.2, out), Status::TimeInFuture);
  EXPECT_EQ(h.at(3601.0, out), Status::TimeInFuture);
  EXPECT_EQ(out.t, 7.0);
  EXPECT_EQ(h.at(1.05, out), Status::Ok);  // within max_extrapolation_s: along the newest velocity
  EXPECT_NEAR(out.p_world_m.x(), 0.05, 1e-12);
}

// ================================================================== estimation/pad_tracker.hpp

PadInWorld<double> pad_meas(double t, double north = 1.0, double east = 2.0) {
  PadInWorld<double> m;
  m.t_exposure = t;
  m.p_pad_world_m = Vec3<double>(north, east, 0.0);
  m.e_world_m = m.p_pad_world_m;
  m.cov_e_world = Mat3<double>::Identity() * 1e-4;
  m.pad_yaw_rad = 0.3;
  return m;
}

/// A tracker that has followed a still pad for 2 s at 20 Hz.
PadTracker<double> settled_tracker() {
  PadTracker<double> tr;
  for (int i = 0; i <= 40; ++i) {
    const Status s = tr.update(pad_meas(0.05 * i));
    EXPECT_TRUE(accepted(s));
  }
  return tr;
}

TEST(Contract, PadTrackerNaNTime) {
  PadTracker<double> tr = settled_tracker();
  const PadTracker<double> before = tr;
  EXPECT_EQ(tr.update(pad_meas(kNaN)), Status::TimeNonFinite);
  EXPECT_EQ(tr.update(pad_meas(-kInf)), Status::TimeNonFinite);
  EXPECT_TRUE(same_tracker(tr, before));
}

TEST(Contract, PadTrackerNaNField) {
  PadTracker<double> tr = settled_tracker();
  const PadTracker<double> before = tr;
  PadInWorld<double> m = pad_meas(2.05);
  m.p_pad_world_m.x() = kNaN;
  EXPECT_EQ(tr.update(m), Status::NonFinite);
  m = pad_meas(2.05);
  m.cov_e_world(0, 1) = kInf;
  EXPECT_EQ(tr.update(m), Status::NonFinite);
  m = pad_meas(2.05);
  m.pad_yaw_rad = kNaN;
  EXPECT_EQ(tr.update(m), Status::NonFinite);
  EXPECT_TRUE(same_tracker(tr, before));
}

TEST(Contract, PadTrackerBackwards) {
  PadTracker<double> tr = settled_tracker();
  const PadTracker<double> before = tr;
  EXPECT_EQ(tr.update(pad_meas(1.0)), Status::TimeOutOfOrder);
  EXPECT_TRUE(same_tracker(tr, before));
}

TEST(Contract, PadTrackerRepeatedStamp) {
  PadTracker<double> tr = settled_tracker();
  const PadTracker<double> before = tr;
  EXPECT_EQ(tr.update(pad_meas(2.0, 5.0, 5.0)), Status::TimeRepeated);
  EXPECT_TRUE(same_tracker(tr, before));
}

TEST(Contract, PadTrackerGapOfAnHour) {
  PadTracker<double> tr = settled_tracker();
  EXPECT_EQ(tr.update(pad_meas(3602.0, -4.0, 3.0)), Status::Reinitialized);
  EXPECT_TRUE(tracker_finite(tr, 3602.0));
  EXPECT_NEAR(tr.position_at(3602.0).x(), -4.0, 1e-12);
  EXPECT_TRUE(tr.velocity().isZero());
}

TEST(Contract, PadTrackerSpike) {
  // A measurement 3 m off (a false detection): gated; the track only predicted to the stamp.
  PadTracker<double> tr = settled_tracker();
  const Vec2<double> before = tr.position_at(2.05);
  EXPECT_EQ(tr.update(pad_meas(2.05, 4.0, 2.0)), Status::GateRejected);
  EXPECT_EQ(tr.consecutive_rejections(), 1);
  EXPECT_EQ(tr.last_update_s(), 2.05);
  EXPECT_TRUE(matrices_near_check(tr.position_at(2.05), before));
  EXPECT_TRUE(tracker_finite(tr, 2.05));
}

TEST(Contract, PadTrackerRepeatedSpikesReinitialise) {
  // reinit_after consecutive rejections: the pad really moved (the host's estimate jumped); restart on it.
  PadTracker<double> tr = settled_tracker();
  Status s = Status::Ok;
  for (int i = 1; i <= tr.consecutive_rejections() + 5; ++i) {
    s = tr.update(pad_meas(2.0 + 0.05 * i, 4.0, 2.0));
    if (s == Status::Reinitialized) break;
    EXPECT_EQ(s, Status::GateRejected);
  }
  EXPECT_EQ(s, Status::Reinitialized);
  EXPECT_EQ(tr.consecutive_rejections(), 0);
  EXPECT_NEAR(tr.position_at(tr.last_update_s()).x(), 4.0, 1e-9);
}

TEST(Contract, PadTrackerQueriesNonFiniteTime) {
  const PadTracker<double> tr = settled_tracker();
  // NaN, the past and the far future all give finite values (extrapolation bounded by max_gap_s)
  for (const double t : {kNaN, kInf, -1e9, 1e9}) EXPECT_TRUE(tracker_finite(tr, t)) << t;
  EXPECT_TRUE(matrices_near_check(tr.position_at(kNaN), tr.position_at(tr.last_update_s())));
}

TEST(Contract, PadTrackerNonPsdCovariance) {
  // A measurement covariance that is not symmetric positive semi-definite (here -1e3 I, from a
  // broken detector or a host's sign error) would make the NIS negative and pass the gate however
  // far off the measurement is: InvalidArgument, tracker unchanged.
  PadTracker<double> tr = settled_tracker();
  const PadTracker<double> before = tr;
  PadInWorld<double> m = pad_meas(2.05, 9.0, -9.0);
  m.cov_e_world = -1e3 * Mat3<double>::Identity();
  EXPECT_EQ(tr.update(m), Status::InvalidArgument);
  EXPECT_TRUE(same_tracker(tr, before));
}

TEST(Contract, PadTrackerAbsurdMagnitude) {
  // A pad 3e267 m away with a 1e227 m^2 variance (found by the fuzzer) overflowed the filter to
  // inf: positions beyond kMaxPositionM and variances beyond kMaxVarianceM2 are InvalidArgument.
  PadTracker<double> tr = settled_tracker();
  const PadTracker<double> before = tr;
  PadInWorld<double> m = pad_meas(2.05, 3e267, -9.0);
  EXPECT_EQ(tr.update(m), Status::InvalidArgument);
  m = pad_meas(2.05, 9.0, -9.0);
  m.cov_e_world = 1e227 * Mat3<double>::Identity();
  EXPECT_EQ(tr.update(m), Status::InvalidArgument);
  EXPECT_TRUE(same_tracker(tr, before));
  EXPECT_TRUE(tr.position_at(2.05).allFinite());
}

TEST(Contract, PadTrackerInvalidParams) {
  // Params that fail validate() (accel_tau_s = 0: a NaN Singer transition) are recorded by the
  // constructor: every update answers InvalidParams and the queries stay finite.
  PadTrackerParams<double> p;
  p.accel_tau_s = 0.0;
  ASSERT_STREQ(p.validate(), "accel_tau_s");
  PadTracker<double> tr(p);
  EXPECT_EQ(tr.update(pad_meas(1.0)), Status::InvalidParams);
  EXPECT_EQ(tr.update(pad_meas(1.05)), Status::InvalidParams);
  EXPECT_TRUE(tracker_finite(tr, 1.1));
}

// ================================================================== estimation/heave_filter.hpp

/// A filter that has followed a still deck 1.0 m below for 2 s (range at 30 Hz, predict at 50 Hz).
/// A heave filter settled on a still deck `range_m` below (default 1.0 m: beyond the trusted
/// 0.75 m, so those readings never supersede vision), readings every 0.06 s up to t = 1.98 s,
/// predicted to t = 2.0 s.
HeaveFilter<double> settled_heave(double range_m = 1.0) {
  HeaveFilter<double> f;
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.02 * i;
    if (i > 0) {
      EXPECT_EQ(f.predict(t, 0.0), Status::Ok);
    }
    if (i % 3 == 0) {
      EXPECT_TRUE(accepted(f.update_range(t, range_m, 0.0)));
    }
  }
  EXPECT_TRUE(f.healthy(2.0));
  return f;
}

TEST(Contract, HeaveFilterPredictNaNTime) {
  HeaveFilter<double> f = settled_heave();
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.predict(kNaN, 0.0), Status::TimeNonFinite);
  EXPECT_EQ(f.predict(kInf, 0.0), Status::TimeNonFinite);
  EXPECT_TRUE(same_heave(f, before));
  EXPECT_EQ(f.counters().invalid_inputs, before.counters().invalid_inputs + 2);
}

TEST(Contract, HeaveFilterPredictNaNAcceleration) {
  // NaN = "not available": propagated with zero vehicle acceleration and the larger noise.
  HeaveFilter<double> f = settled_heave();
  EXPECT_EQ(f.predict(2.02, kNaN), Status::Ok);
  EXPECT_EQ(f.time(), 2.02);
  EXPECT_TRUE(heave_finite(f));
}

TEST(Contract, HeaveFilterPredictInfAcceleration) {
  HeaveFilter<double> f = settled_heave();
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.predict(2.02, kInf), Status::NonFinite);
  EXPECT_EQ(f.predict(2.02, -kInf), Status::NonFinite);
  EXPECT_TRUE(same_heave(f, before));
}

TEST(Contract, HeaveFilterPredictHugeAcceleration) {
  // A finite but absurd vehicle acceleration (1e308 m/s^2, twice in 20 ms; beyond
  // Params::max_vehicle_accel_mps2 = 100) is refused with InvalidArgument, nothing changed: the
  // state never becomes non-finite.
  HeaveFilter<double> f = settled_heave();
  const HeaveFilter<double> before = f;
  const Status s1 = f.predict(2.02, kHuge);
  const Status s2 = f.predict(2.04, kHuge);
  EXPECT_EQ(s1, Status::InvalidArgument);
  EXPECT_EQ(s2, Status::InvalidArgument);
  EXPECT_TRUE(same_heave(f, before));
  EXPECT_TRUE(heave_finite(f));
}

TEST(Contract, HeaveFilterPredictBackwards) {
  HeaveFilter<double> f = settled_heave();
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.predict(1.5, 0.0), Status::TimeOutOfOrder);
  EXPECT_TRUE(same_heave(f, before));
}

TEST(Contract, HeaveFilterPredictDtZero) {
  // The same stamp as the previous predict: TimeRepeated, nothing changed.
  HeaveFilter<double> f = settled_heave();
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.predict(2.0, 0.3), Status::TimeRepeated);
  EXPECT_TRUE(same_heave(f, before));
}

TEST(Contract, HeaveFilterPredictDtOfAnHour) {
  // No measurement for longer than max_gap_s: the state is dropped, never propagated an hour.
  HeaveFilter<double> f = settled_heave();
  EXPECT_EQ(f.predict(3602.0, 0.0), Status::TimeGap);
  EXPECT_FALSE(f.initialized());
  EXPECT_FALSE(f.healthy(3602.0));
  EXPECT_TRUE(heave_finite(f));
  EXPECT_EQ(f.update_range(3602.1, 1.2, 0.0), Status::Ok);  // the next reading re-initialises
  EXPECT_EQ(f.d_m(), 1.2);
}

TEST(Contract, HeaveFilterPredictBeforeFirstMeasurement) {
  HeaveFilter<double> f;
  EXPECT_EQ(f.predict(1.0, 0.2), Status::NotInitialized);
  EXPECT_FALSE(f.initialized());
  EXPECT_TRUE(f.state().isZero());
}

TEST(Contract, HeaveFilterRangeNaN) {
  HeaveFilter<double> f = settled_heave();
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_range(2.01, kNaN, 0.0), Status::NonFinite);
  EXPECT_EQ(f.update_range(2.01, kInf, 0.0), Status::NonFinite);
  EXPECT_EQ(f.update_range(2.01, 1.0, kNaN), Status::NonFinite);
  EXPECT_TRUE(same_heave(f, before));
  EXPECT_EQ(f.update_range(2.01, 1.0, 0.0), Status::Ok);  // the stamp was not consumed
}

TEST(Contract, HeaveFilterRangeNaNTime) {
  HeaveFilter<double> f = settled_heave();
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_range(kNaN, 1.0, 0.0), Status::TimeNonFinite);
  EXPECT_EQ(f.update_vision(-kInf, 1.0, 0.05), Status::TimeNonFinite);
  EXPECT_TRUE(same_heave(f, before));
}

TEST(Contract, HeaveFilterRangeNegative) {
  HeaveFilter<double> f = settled_heave();
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_range(2.01, -0.5, 0.0), Status::InvalidArgument);
  EXPECT_TRUE(same_heave(f, before));
}

TEST(Contract, HeaveFilterRangeHuge) {
  HeaveFilter<double> f = settled_heave();
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_range(2.01, 4.01, 0.0), Status::OutOfRange);
  EXPECT_EQ(f.update_range(2.02, kHuge, 0.0), Status::OutOfRange);
  EXPECT_TRUE(same_heave(f, before));
  EXPECT_EQ(f.counters().range_unusable, before.counters().range_unusable + 2);
}

TEST(Contract, HeaveFilterRangeBeyondTrustedDisabled) {
  HeaveFilterParams<double> p;
  p.range_use_beyond_trusted = false;
  HeaveFilter<double> f(p);
  ASSERT_EQ(f.update_range(1.0, 0.5, 0.0), Status::Ok);
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_range(1.03, 1.0, 0.0), Status::OutOfRange);
  EXPECT_TRUE(same_heave(f, before));
}

TEST(Contract, HeaveFilterRangeDeadZone) {
  HeaveFilter<double> f = settled_heave();
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_range(2.01, 0.2, 0.0), Status::InDeadZone);
  EXPECT_EQ(f.update_range(2.02, 0.0, 0.0), Status::InDeadZone);
  EXPECT_TRUE(same_heave(f, before));
}

TEST(Contract, HeaveFilterRangeSpike) {
  // A reading 0.5 m off a well-settled estimate: rejected as a jump from the previous reading
  // (range_jump_m), the filter only predicted to its stamp ...
  {
    HeaveFilter<double> f = settled_heave();
    EXPECT_EQ(f.update_range(2.01, 1.5, 0.0), Status::GateRejected);
    EXPECT_EQ(f.time(), 2.01);
    EXPECT_NEAR(f.d_m(), 1.0, 1e-3);
    EXPECT_EQ(f.counters().range_jumps, 1u);
    EXPECT_EQ(f.consecutive_rejections(), 0);
    EXPECT_EQ(f.last_range_time(), 1.98);
    EXPECT_TRUE(heave_finite(f));
  }
  // ... and with the jump check off, gated by its NIS.
  HeaveFilter<double> f = settled_heave();
  HeaveFilterParams<double> q = f.params();
  q.range_jump_m = 0.0;
  ASSERT_EQ(f.set_params(q), Status::Ok);
  EXPECT_EQ(f.update_range(2.01, 1.5, 0.0), Status::GateRejected);
  EXPECT_EQ(f.time(), 2.01);
  EXPECT_NEAR(f.d_m(), 1.0, 1e-3);
  EXPECT_GT(f.last_nis(), f.params().gate_nis);
  EXPECT_EQ(f.consecutive_rejections(), 1);
  EXPECT_EQ(f.last_range_time(), 1.98);
  EXPECT_TRUE(heave_finite(f));
}

TEST(Contract, HeaveFilterRangeRepeatedSpikes) {
  // A jump, then reinit_after_rejections consistent spikes: the deck really is there; restart on it.
  HeaveFilter<double> f = settled_heave();
  Status s = Status::Ok;
  for (int i = 1; i <= 6; ++i) s = f.update_range(2.0 + 0.03 * i, 1.5, 0.0);
  EXPECT_EQ(s, Status::Reinitialized);
  EXPECT_EQ(f.d_m(), 1.5);
  EXPECT_TRUE(heave_finite(f));
}

TEST(Contract, HeaveFilterRangeBackwards) {
  HeaveFilter<double> f = settled_heave();
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_range(1.9, 1.0, 0.0), Status::TimeOutOfOrder);  // before the last range reading
  EXPECT_TRUE(same_heave(f, before));
  ASSERT_EQ(f.predict(2.1, 0.0), Status::Ok);
  const HeaveFilter<double> predicted = f;
  EXPECT_EQ(f.update_range(2.05, 1.0, 0.0), Status::TimeOutOfOrder);  // before time()
  EXPECT_TRUE(same_heave(f, predicted));
}

TEST(Contract, HeaveFilterRangeRepeatedStamp) {
  HeaveFilter<double> f = settled_heave();
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_range(1.98, 1.0, 0.0), Status::TimeRepeated);  // the last reading was at 1.98
  EXPECT_TRUE(same_heave(f, before));
}

TEST(Contract, HeaveFilterRangeDtZero) {
  // A reading at exactly time() after a predict to its stamp is a new input: fused.
  HeaveFilter<double> f = settled_heave();
  ASSERT_EQ(f.predict(2.02, 0.0), Status::Ok);
  EXPECT_EQ(f.update_range(2.02, 1.0, 0.0), Status::Ok);
  EXPECT_TRUE(heave_finite(f));
}

TEST(Contract, HeaveFilterRangeDtOfAnHour) {
  HeaveFilter<double> f = settled_heave();
  EXPECT_EQ(f.update_range(3602.0, 2.5, 0.0), Status::TimeGap);  // restarted on the reading
  EXPECT_TRUE(f.initialized());
  EXPECT_EQ(f.d_m(), 2.5);
  EXPECT_EQ(f.v_rel_z_mps(), 0.0);
  EXPECT_TRUE(heave_finite(f));
}

TEST(Contract, HeaveFilterRangeTiltBeyondLimit) {
  HeaveFilter<double> f = settled_heave();
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_range(2.01, 1.0, 0.36), Status::TiltTooLarge);
  EXPECT_EQ(f.update_range(2.02, 1.0, -0.36), Status::TiltTooLarge);
  EXPECT_EQ(f.update_range(2.03, 1.0, 1e9), Status::TiltTooLarge);
  EXPECT_TRUE(same_heave(f, before));
}

TEST(Contract, HeaveFilterVisionNaN) {
  HeaveFilter<double> f = settled_heave();
  ASSERT_EQ(f.predict(2.5, 0.0), Status::Ok);  // the range is no longer fresh: vision would be used
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_vision(2.5, kNaN, 0.05), Status::NonFinite);
  EXPECT_EQ(f.update_vision(2.5, 1.0, kNaN), Status::NonFinite);
  EXPECT_EQ(f.update_vision(2.5, kInf, 0.05), Status::NonFinite);
  EXPECT_TRUE(same_heave(f, before));
}

TEST(Contract, HeaveFilterVisionSdNotPositive) {
  HeaveFilter<double> f = settled_heave();
  ASSERT_EQ(f.predict(2.5, 0.0), Status::Ok);
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_vision(2.5, 1.0, 0.0), Status::InvalidArgument);
  EXPECT_EQ(f.update_vision(2.5, 1.0, -0.05), Status::InvalidArgument);
  EXPECT_EQ(f.update_vision(2.5, 1.0, 2.5), Status::InvalidArgument);  // above vision_max_sd_m
  EXPECT_TRUE(same_heave(f, before));
}

TEST(Contract, HeaveFilterVisionDistanceNotPositive) {
  HeaveFilter<double> f = settled_heave();
  ASSERT_EQ(f.predict(2.5, 0.0), Status::Ok);
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_vision(2.5, 0.0, 0.05), Status::InvalidArgument);
  EXPECT_EQ(f.update_vision(2.5, -1.0, 0.05), Status::InvalidArgument);
  EXPECT_TRUE(same_heave(f, before));
}

TEST(Contract, HeaveFilterVisionHuge) {
  HeaveFilter<double> f = settled_heave();
  ASSERT_EQ(f.predict(2.5, 0.0), Status::Ok);
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_vision(2.5, 31.0, 0.05), Status::OutOfRange);
  EXPECT_EQ(f.update_vision(2.5, kHuge, 0.05), Status::OutOfRange);
  EXPECT_TRUE(same_heave(f, before));
}

TEST(Contract, HeaveFilterVisionSuperseded) {
  // Within healthy_range_age_s of a TRUSTED range reading (<= range_trusted_max_m = 0.75 m), vision
  // is not fused (the paper uses the ultrasonic alone there): OutOfRange, nothing changed.
  HeaveFilter<double> f = settled_heave(0.5);  // trusted readings, the last at 1.98 s
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_vision(2.0, 0.8, 0.05), Status::OutOfRange);
  EXPECT_TRUE(same_heave(f, before));
  EXPECT_EQ(f.counters().vision_superseded, before.counters().vision_superseded + 1);
  EXPECT_EQ(f.counters().vision_accepted, before.counters().vision_accepted);

  // Readings beyond the trusted range (1.0 m, used with the larger sd) do not supersede vision: the
  // same call is examined by the gate (a consistent distance is fused, a 0.3 m jump is rejected).
  HeaveFilter<double> g = settled_heave(1.0);
  const HeaveFilter<double> g0 = g;
  EXPECT_EQ(g.update_vision(2.0, 1.3, 0.05), Status::GateRejected);
  EXPECT_EQ(g.counters().vision_superseded, g0.counters().vision_superseded);
  EXPECT_EQ(g.update_vision(2.02, 1.0, 0.05), Status::Ok);
  EXPECT_EQ(g.counters().vision_superseded, g0.counters().vision_superseded);
  EXPECT_EQ(g.counters().vision_accepted, g0.counters().vision_accepted + 1);
}

TEST(Contract, HeaveFilterVisionSpike) {
  HeaveFilter<double> f = settled_heave();
  ASSERT_EQ(f.predict(2.5, 0.0), Status::Ok);
  EXPECT_EQ(f.update_vision(2.5, 3.0, 0.05), Status::GateRejected);
  EXPECT_NEAR(f.d_m(), 1.0, 1e-2);
  EXPECT_EQ(f.consecutive_vision_rejections(), 1);
  EXPECT_TRUE(heave_finite(f));
}

TEST(Contract, HeaveFilterVisionRepeatedStamp) {
  HeaveFilter<double> f = settled_heave();
  ASSERT_EQ(f.predict(2.5, 0.0), Status::Ok);
  ASSERT_EQ(f.update_vision(2.5, 1.0, 0.05), Status::Ok);
  const HeaveFilter<double> before = f;
  EXPECT_EQ(f.update_vision(2.5, 1.0, 0.05), Status::TimeRepeated);
  EXPECT_EQ(f.update_vision(2.4, 1.0, 0.05), Status::TimeOutOfOrder);
  EXPECT_TRUE(same_heave(f, before));
}

TEST(Contract, HeaveFilterInvalidParams) {
  HeaveFilterParams<double> p;
  p.gate_nis = kNaN;
  HeaveFilter<double> f(p);
  EXPECT_FALSE(f.params_ok());
  EXPECT_EQ(f.predict(1.0, 0.0), Status::InvalidParams);
  EXPECT_EQ(f.update_range(1.0, 1.0, 0.0), Status::InvalidParams);
  EXPECT_EQ(f.update_vision(1.0, 1.0, 0.05), Status::InvalidParams);
  EXPECT_FALSE(f.initialized());
  EXPECT_FALSE(f.healthy(1.0));
  // set_params with bad params: refused, the old ones kept
  HeaveFilter<double> g = settled_heave();
  const HeaveFilter<double> before = g;
  EXPECT_EQ(g.set_params(p), Status::InvalidParams);
  EXPECT_TRUE(g.params_ok());
  EXPECT_EQ(g.params().gate_nis, HeaveFilterParams<double>{}.gate_nis);
  EXPECT_TRUE(same_heave(g, before));
}

// ================================================================== estimation/deck_predictor.hpp

/// A predictor fed a 5-s heave of 0.2 m amplitude at 10 Hz for 30 s.
DeckPredictor<double> settled_predictor() {
  DeckPredictor<double> d;
  for (int i = 0; i <= 300; ++i) {
    const double t = 0.1 * i;
    EXPECT_EQ(d.push(t, 0.2 * std::sin(2.0 * 3.141592653589793 * t / 5.0)), Status::Ok);
  }
  return d;
}

::testing::AssertionResult same_prediction(const DeckPredictor<double>& a, const DeckPredictor<double>& b, double t) {
  double za = 0, va = 0, zb = 0, vb = 0;
  const Status sa = a.predict(t, za, va);
  const Status sb = b.predict(t, zb, vb);
  if (sa != sb || !same(za, zb) || !same(va, vb) || !same(a.coefficients(), b.coefficients()) ||
      !same(a.mean_m(), b.mean_m())) {
    return ::testing::AssertionFailure() << "predictions differ: " << za << " vs " << zb;
  }
  return ::testing::AssertionSuccess();
}

TEST(Contract, DeckPredictorPushNaN) {
  DeckPredictor<double> d = settled_predictor();
  const DeckPredictor<double> before = d;
  EXPECT_EQ(d.push(kNaN, 0.0), Status::TimeNonFinite);
  EXPECT_EQ(d.push(30.1, kNaN), Status::NonFinite);
  EXPECT_EQ(d.push(30.1, -kInf), Status::NonFinite);
  EXPECT_TRUE(same_prediction(d, before, 31.0));
  EXPECT_EQ(d.push(30.1, 0.0), Status::Ok);  // the stamp was not consumed
}

TEST(Contract, DeckPredictorPushBackwards) {
  DeckPredictor<double> d = settled_predictor();
  const DeckPredictor<double> before = d;
  EXPECT_EQ(d.push(29.0, 1.0), Status::TimeOutOfOrder);
  EXPECT_TRUE(same_prediction(d, before, 31.0));
}

TEST(Contract, DeckPredictorPushRepeated) {
  DeckPredictor<double> d = settled_predictor();
  const DeckPredictor<double> before = d;
  EXPECT_EQ(d.push(30.0, 1.0), Status::TimeRepeated);
  EXPECT_TRUE(same_prediction(d, before, 31.0));
}

TEST(Contract, DeckPredictorPushGapOfAnHour) {
  DeckPredictor<double> d = settled_predictor();
  EXPECT_EQ(d.push(3630.0, 0.5), Status::TimeGap);  // accepted; the history restarts
  EXPECT_FALSE(d.healthy());
  double z = kNaN, vz = kNaN;
  EXPECT_EQ(d.predict(3631.0, z, vz), Status::Ok);
  EXPECT_TRUE(std::isfinite(z) && std::isfinite(vz));
}

TEST(Contract, DeckPredictorPredictBeforeInput) {
  const DeckPredictor<double> d;
  double z = kNaN, vz = kNaN;
  EXPECT_EQ(d.predict(1.0, z, vz), Status::NotInitialized);
  EXPECT_EQ(z, 0.0);
  EXPECT_EQ(vz, 0.0);
}

TEST(Contract, DeckPredictorPredictNaNTime) {
  const DeckPredictor<double> d = settled_predictor();
  double z = kNaN, vz = kNaN;
  EXPECT_EQ(d.predict(kNaN, z, vz), Status::TimeNonFinite);
  EXPECT_EQ(z, 0.0);
  EXPECT_EQ(vz, 0.0);
}

TEST(Contract, DeckPredictorPredictPastAndFarFuture) {
  // Clamped to [newest sample, newest + max_horizon_s]: the past gives the newest, an hour ahead
  // gives the 3-s prediction. The grid is t_first + n * 0.1 s (counted, not accumulated), so the
  // last input, stamped 30.0 = 0 + 300 * 0.1, is itself the newest grid sample.
  const DeckPredictor<double> d = settled_predictor();
  ASSERT_EQ(d.newest_sample_s(), 30.0);
  double z0 = 0, v0 = 0, z1 = 0, v1 = 0, zp = 0, vp = 0, zf = 0, vf = 0, zh = 0, vh = 0;
  EXPECT_EQ(d.predict(30.0, z0, v0), Status::Ok);
  EXPECT_EQ(d.predict(-1e9, zp, vp), Status::Ok);
  EXPECT_EQ(d.predict(29.95, zh, vh), Status::Ok);  // between grid samples, but before the newest
  EXPECT_EQ(d.predict(33.0, z1, v1), Status::Ok);
  EXPECT_EQ(d.predict(3630.0, zf, vf), Status::Ok);
  EXPECT_EQ(zp, z0);
  EXPECT_EQ(vp, v0);
  EXPECT_EQ(zh, z0);
  EXPECT_NEAR(z0, 0.0, 1e-12);  // the newest sample is the input: 0.2 sin(2 pi 6) = 0
  EXPECT_EQ(zf, z1);
  EXPECT_EQ(vf, v1);
  EXPECT_TRUE(std::isfinite(zf) && std::isfinite(vf) && std::isfinite(vp));
}

TEST(Contract, DeckPredictorInvalidParams) {
  // A DeckPredictor built from Params that fail validate() reports config_ok() false and every
  // push() answers InvalidParams, like every other component.
  DeckPredictorParams<double> p;
  p.forgetting = 5.0;
  ASSERT_STREQ(p.validate(), "forgetting");
  DeckPredictor<double> d(p);
  EXPECT_FALSE(d.config_ok());
  EXPECT_EQ(d.push(1.0, 0.0), Status::InvalidParams);
}

TEST(Contract, DeckPredictorHugeStampIsRefused) {
  // Every push terminates. With stamps around 4e15 s (a host clock in the wrong unit or origin)
  // the grid step of 0.1 s rounds to nothing (the spacing of doubles there is 0.5 s): the first
  // sample is taken, the next one (0.5 s later, inside max_gap_s) is refused with InvalidArgument,
  // nothing changed; the grid loop is bounded besides.
  DeckPredictor<double> d;
  const double t0 = 4e15;
  const double t1 = std::nextafter(t0, kInf);
  ASSERT_EQ(t1 - t0, 0.5);
  EXPECT_EQ(d.push(t0, 0.0), Status::Ok);
  const DeckPredictor<double> before = d;
  const Status s = d.push(t1, 0.0);  // hung before the grid loop was bounded
  EXPECT_EQ(s, Status::InvalidArgument);
  EXPECT_EQ(d.newest_sample_s(), before.newest_sample_s());
  EXPECT_EQ(d.mean_m(), before.mean_m());
  EXPECT_EQ(d.coefficients(), before.coefficients());
  EXPECT_EQ(d.healthy(), before.healthy());
}

// ================================================================== control/pi_tracker.hpp

TEST(Contract, PiTrackerNaNPosition) {
  PiTracker<double> pi;
  const auto first = pi.step(Vec2<double>(kNaN, 0.0), Vec2<double>(0.5, 0.0), 0.02);
  EXPECT_EQ(first.status, Status::NonFinite);
  EXPECT_TRUE(first.p_xy_sp_m.isZero());  // documented: zero before any finite setpoint
  const auto good = pi.step(Vec2<double>(1.0, 2.0), Vec2<double>(0.5, 0.0), 0.02);
  ASSERT_EQ(good.status, Status::Ok);
  // Eq. 4 with the defaults (k_p 0.8, k_i 0.1): 1 + 0.8 * 0.5 + 0.1 * (0.5 * 0.02) = 1.401.
  ASSERT_TRUE(matrices_near_check(good.p_xy_sp_m, Vec2<double>(1.401, 2.0)));
  const Vec2<double> integral = pi.integral();
  const auto out = pi.step(Vec2<double>(kInf, 2.0), Vec2<double>(0.5, 0.0), 0.02);
  EXPECT_EQ(out.status, Status::NonFinite);
  EXPECT_TRUE(out.p_xy_sp_m.allFinite());
  EXPECT_EQ(out.p_xy_sp_m, good.p_xy_sp_m);  // documented: the last finite setpoint, held exactly
  EXPECT_EQ(pi.integral(), integral);
}

TEST(Contract, PiTrackerNaNError) {
  PiTracker<double> pi;
  ASSERT_EQ(pi.step(Vec2<double>(1.0, 2.0), Vec2<double>(0.5, 0.0), 0.02).status, Status::Ok);
  const Vec2<double> integral = pi.integral();
  const auto out = pi.step(Vec2<double>(1.0, 2.0), Vec2<double>(0.5, kNaN), 0.02);
  EXPECT_EQ(out.status, Status::NonFinite);
  EXPECT_EQ(out.p_xy_sp_m, Vec2<double>(1.0, 2.0));  // hold p_q
  EXPECT_EQ(pi.integral(), integral);
}

TEST(Contract, PiTrackerDtNaN) {
  PiTracker<double> pi;
  ASSERT_EQ(pi.step(Vec2<double>::Zero(), Vec2<double>(0.5, 0.0), 0.02).status, Status::Ok);
  const Vec2<double> integral = pi.integral();
  const auto out = pi.step(Vec2<double>::Zero(), Vec2<double>(0.5, 0.0), kNaN);
  EXPECT_EQ(out.status, Status::TimeNonFinite);
  EXPECT_EQ(pi.integral(), integral);
  EXPECT_TRUE(out.p_xy_sp_m.allFinite());
}

TEST(Contract, PiTrackerDtZero) {
  PiTracker<double> pi;
  ASSERT_EQ(pi.step(Vec2<double>::Zero(), Vec2<double>(0.5, 0.0), 0.02).status, Status::Ok);
  const Vec2<double> integral = pi.integral();
  const auto out = pi.step(Vec2<double>::Zero(), Vec2<double>(0.5, 0.0), 0.0);
  EXPECT_EQ(out.status, Status::TimeRepeated);
  EXPECT_EQ(pi.integral(), integral);
  EXPECT_TRUE(out.p_xy_sp_m.allFinite());
  EXPECT_GT(out.p_xy_sp_m.x(), 0.0);  // the proportional part is still output
}

TEST(Contract, PiTrackerDtNegative) {
  PiTracker<double> pi;
  ASSERT_EQ(pi.step(Vec2<double>::Zero(), Vec2<double>(0.5, 0.0), 0.02).status, Status::Ok);
  const Vec2<double> integral = pi.integral();
  const auto out = pi.step(Vec2<double>::Zero(), Vec2<double>(0.5, 0.0), -0.02);
  EXPECT_EQ(out.status, Status::TimeOutOfOrder);
  EXPECT_EQ(pi.integral(), integral);
  EXPECT_TRUE(out.p_xy_sp_m.allFinite());
}

TEST(Contract, PiTrackerDtOfAnHour) {
  PiTracker<double> pi;
  ASSERT_EQ(pi.step(Vec2<double>::Zero(), Vec2<double>(0.5, 0.0), 0.02).status, Status::Ok);
  const Vec2<double> integral = pi.integral();
  const auto out = pi.step(Vec2<double>::Zero(), Vec2<double>(0.5, 0.0), 3600.0);
  EXPECT_EQ(out.status, Status::TimeGap);
  EXPECT_EQ(pi.integral(), integral);  // an hour is not integrated
  EXPECT_LE(out.p_xy_sp_m.norm(), pi.params().max_offset_m);
}

TEST(Contract, PiTrackerHugeError) {
  // Finite but absurd: the offset is clamped to max_offset_m, the integral to its bound.
  PiTracker<double> pi;
  const auto out = pi.step(Vec2<double>(1.0, 1.0), Vec2<double>(1e300, -1e300), 0.02);
  EXPECT_EQ(out.status, Status::Ok);
  EXPECT_TRUE(out.p_xy_sp_m.allFinite());
  EXPECT_LE((out.p_xy_sp_m - Vec2<double>(1.0, 1.0)).norm(), pi.params().max_offset_m + 1e-9);
  EXPECT_TRUE(pi.integral().allFinite());
}

TEST(Contract, PiTrackerInvalidParams) {
  PiTrackerParams<double> p;
  p.max_offset_m = 0.0;
  PiTracker<double> pi(p);
  const auto out = pi.step(Vec2<double>(1.0, 2.0), Vec2<double>(0.5, 0.0), 0.02);
  EXPECT_EQ(out.status, Status::InvalidParams);
  EXPECT_EQ(out.p_xy_sp_m, Vec2<double>(1.0, 2.0));
  PiTracker<double> good;
  EXPECT_EQ(good.set_params(p), Status::InvalidParams);
  EXPECT_EQ(good.params().max_offset_m, PiTrackerParams<double>{}.max_offset_m);
}

// ================================================================== control/heave_compensation.hpp

TEST(Contract, HeaveCompensatorNaNInput) {
  const HeaveCompensator<double> comp;
  const std::array<std::array<double, 4>, 5> inputs{{{kNaN, 0.1, 0.2, 0.3},
                                                     {-2.0, kNaN, 0.2, 0.3},
                                                     {-2.0, 0.1, kInf, 0.3},
                                                     {-2.0, 0.1, 0.2, kNaN},
                                                     {-kInf, 0.1, 0.2, 0.3}}};
  for (const auto& in : inputs) {
    const auto out = comp.compute(in[0], in[1], in[2], in[3]);
    EXPECT_EQ(out.status, Status::NonFinite);
    EXPECT_EQ(out.p_z_sp_m, std::isfinite(in[0]) ? in[0] : 0.0);  // hold p_q_z, else 0 (documented)
    EXPECT_EQ(out.v_z_sp_mps, 0.0);
  }
}

TEST(Contract, HeaveCompensatorHugeInput) {
  const HeaveCompensator<double> comp;
  for (const double v : {1e300, -1e300}) {
    const auto out = comp.compute(-2.0, v, -v, 1e300);
    EXPECT_EQ(out.status, Status::Ok);
    EXPECT_TRUE(std::isfinite(out.p_z_sp_m) && std::isfinite(out.v_z_sp_mps));
    EXPECT_LE(std::abs(out.p_z_sp_m + 2.0), comp.params().max_setpoint_offset_m + 1e-12);
    EXPECT_TRUE(out.saturated);
  }
}

TEST(Contract, HeaveCompensatorFilterNotInitialized) {
  const HeaveCompensator<double> comp;
  const HeaveFilter<double> filter;
  const auto out = comp.compute(-2.0, 0.1, filter, 0.3);
  EXPECT_EQ(out.status, Status::NotInitialized);
  EXPECT_EQ(out.p_z_sp_m, -2.0);
}

TEST(Contract, HeaveCompensatorInvalidParams) {
  HeaveCompensationParams<double> p;
  p.k_1 = 3.0;
  const HeaveCompensator<double> comp(p);
  const auto out = comp.compute(-2.0, 0.1, 0.2, 0.3);
  EXPECT_EQ(out.status, Status::InvalidParams);
  EXPECT_EQ(out.p_z_sp_m, -2.0);
  HeaveCompensator<double> good;
  EXPECT_EQ(good.set_params(p), Status::InvalidParams);
}

// ================================================================== control/altitude_steps.hpp

TEST(Contract, AltitudeStepperNaNTime) {
  AltitudeStepper<double> st;
  const auto out = st.step(kNaN, StepDirection::Descend, -5.0, 0.0);
  EXPECT_EQ(out.status, Status::TimeNonFinite);
  EXPECT_EQ(out.z_ref_m, -5.0);
  EXPECT_FALSE(out.stepped);
}

TEST(Contract, AltitudeStepperNaNInput) {
  AltitudeStepper<double> st;
  auto out = st.step(1.0, StepDirection::Descend, kNaN, 0.0);
  EXPECT_EQ(out.status, Status::NonFinite);
  EXPECT_EQ(out.z_ref_m, 0.0);  // documented: 0 when the reference itself is not finite
  out = st.step(1.0, StepDirection::Ascend, -5.0, kInf);
  EXPECT_EQ(out.status, Status::NonFinite);
  EXPECT_EQ(out.z_ref_m, -5.0);
  EXPECT_FALSE(out.stepped);
}

TEST(Contract, AltitudeStepperBackwards) {
  AltitudeStepper<double> st;
  ASSERT_TRUE(st.step(1.0, StepDirection::Descend, -5.0, 0.0).stepped);
  const auto out = st.step(0.5, StepDirection::Descend, -4.9, 0.0);
  EXPECT_EQ(out.status, Status::TimeOutOfOrder);
  EXPECT_EQ(out.z_ref_m, -4.9);
  EXPECT_FALSE(out.stepped);
  EXPECT_TRUE(st.step(1.05, StepDirection::Descend, -4.9, 0.0).stepped);  // the step clock kept 1.0
}

TEST(Contract, AltitudeStepperDtZero) {
  AltitudeStepper<double> st;
  ASSERT_TRUE(st.step(1.0, StepDirection::Descend, -5.0, 0.0).stepped);
  const auto out = st.step(1.0, StepDirection::Descend, -4.9, 0.0);
  EXPECT_EQ(out.status, Status::Ok);  // waiting: rate-limited
  EXPECT_FALSE(out.stepped);
  EXPECT_EQ(out.z_ref_m, -4.9);
}

TEST(Contract, AltitudeStepperDtOfAnHour) {
  AltitudeStepper<double> st;
  ASSERT_TRUE(st.step(1.0, StepDirection::Descend, -5.0, 0.0).stepped);
  const auto out = st.step(3601.0, StepDirection::Descend, -4.9, 0.0);
  EXPECT_EQ(out.status, Status::Ok);
  EXPECT_TRUE(out.stepped);
  EXPECT_NEAR(out.z_ref_m, -4.8, 1e-12);  // one step of 0.1 m, not an hour's worth
}

TEST(Contract, AltitudeStepperInvalidParams) {
  AltitudeStepParams<double> p;
  p.step_m = -0.1;
  AltitudeStepper<double> st(p);
  const auto out = st.step(1.0, StepDirection::Descend, -5.0, 0.0);
  EXPECT_EQ(out.status, Status::InvalidParams);
  EXPECT_EQ(out.z_ref_m, -5.0);
  AltitudeStepper<double> good;
  EXPECT_EQ(good.set_params(p), Status::InvalidParams);
}

// ================================================================== control/circle_search.hpp

::testing::AssertionResult same_search_output(const CircleSearchOutput<double>& a, const CircleSearchOutput<double>& b) {
  if (a.p_xy_sp_m == b.p_xy_sp_m && a.radius_m == b.radius_m && a.loop == b.loop) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a.p_xy_sp_m.transpose() << " vs " << b.p_xy_sp_m.transpose();
}

TEST(Contract, CircleSearchStartNaN) {
  CircleSearch<double> cs;
  EXPECT_EQ(cs.start(kNaN, Vec2<double>::Zero(), Vec2<double>::Zero()), Status::TimeNonFinite);
  EXPECT_FALSE(cs.active());
  EXPECT_EQ(cs.start(1.0, Vec2<double>(kNaN, 0), Vec2<double>::Zero()), Status::NonFinite);
  EXPECT_EQ(cs.start(1.0, Vec2<double>::Zero(), Vec2<double>(0, kInf)), Status::NonFinite);
  EXPECT_FALSE(cs.active());
  const auto out = cs.step(2.0);
  EXPECT_EQ(out.status, Status::NotInitialized);
  EXPECT_TRUE(out.p_xy_sp_m.isZero());
}

TEST(Contract, CircleSearchStartAbsurdCoordinates) {
  // A review's case: the vehicle 1e300 m from the centre overflowed the radius to Inf and the first
  // setpoint to NaN (Inf + (-Inf) * 0), for good. Refused with InvalidArgument, the search inactive.
  CircleSearch<double> cs;
  EXPECT_EQ(cs.start(1.0, Vec2<double>::Zero(), Vec2<double>(1e300, -1e300)), Status::InvalidArgument);
  EXPECT_EQ(cs.start(1.0, Vec2<double>(-1e7, 0.0), Vec2<double>::Zero()), Status::InvalidArgument);
  EXPECT_FALSE(cs.active());
  const auto out = cs.step(2.0);
  EXPECT_EQ(out.status, Status::NotInitialized);
  EXPECT_TRUE(out.p_xy_sp_m.allFinite());
  // within the bounds a search far from the origin runs, finite
  ASSERT_EQ(cs.start(1.0, Vec2<double>(9e6, -9e6), Vec2<double>(9e6 + 3.0, -9e6)), Status::Ok);
  for (double t = 1.0; t < 60.0; t += 0.5) EXPECT_TRUE(cs.step(t).p_xy_sp_m.allFinite()) << t;
}

TEST(Contract, CircleSearchStepNaNTime) {
  CircleSearch<double> cs;
  ASSERT_EQ(cs.start(0.0, Vec2<double>::Zero(), Vec2<double>::Zero()), Status::Ok);
  const auto ref = cs.step(1.0);
  const auto out = cs.step(kNaN);
  EXPECT_EQ(out.status, Status::TimeNonFinite);
  EXPECT_TRUE(same_search_output(out, ref));  // held
}

TEST(Contract, CircleSearchStepBackwards) {
  CircleSearch<double> cs;
  ASSERT_EQ(cs.start(0.0, Vec2<double>::Zero(), Vec2<double>::Zero()), Status::Ok);
  const auto ref = cs.step(1.0);
  const auto out = cs.step(0.5);
  EXPECT_EQ(out.status, Status::TimeOutOfOrder);
  EXPECT_TRUE(same_search_output(out, ref));
}

TEST(Contract, CircleSearchStepDtZero) {
  CircleSearch<double> cs;
  ASSERT_EQ(cs.start(0.0, Vec2<double>::Zero(), Vec2<double>::Zero()), Status::Ok);
  const auto ref = cs.step(1.0);
  const auto out = cs.step(1.0);
  EXPECT_EQ(out.status, Status::TimeRepeated);
  EXPECT_TRUE(same_search_output(out, ref));
}

TEST(Contract, CircleSearchStepDtOfAnHour) {
  CircleSearch<double> a, b;
  ASSERT_EQ(a.start(0.0, Vec2<double>::Zero(), Vec2<double>::Zero()), Status::Ok);
  ASSERT_EQ(b.start(0.0, Vec2<double>::Zero(), Vec2<double>::Zero()), Status::Ok);
  static_cast<void>(a.step(1.0));
  static_cast<void>(b.step(1.0));
  const auto out = a.step(3601.0);
  EXPECT_EQ(out.status, Status::TimeGap);
  EXPECT_TRUE(same_search_output(out, b.step(1.0 + a.params().max_dt_s)));  // advanced by max_dt_s only
  EXPECT_TRUE(out.p_xy_sp_m.allFinite() && out.v_xy_ff_mps.allFinite());
}

TEST(Contract, CircleSearchInvalidParams) {
  CircleSearchParams<double> p;
  p.speed_mps = kNaN;
  CircleSearch<double> cs(p);
  EXPECT_EQ(cs.start(0.0, Vec2<double>::Zero(), Vec2<double>::Zero()), Status::InvalidParams);
  EXPECT_FALSE(cs.active());
  EXPECT_EQ(cs.step(1.0).status, Status::InvalidParams);
  CircleSearch<double> good;
  EXPECT_EQ(good.set_params(p), Status::InvalidParams);
}

// ================================================================== control/slanted_descent.hpp

TEST(Contract, SlantedDescentStartNaN) {
  SlantedDescent<double> sd;
  EXPECT_EQ(sd.start(kNaN, 0.0, 2.0), Status::NonFinite);
  EXPECT_EQ(sd.start(-6.0, kInf, 2.0), Status::NonFinite);
  EXPECT_EQ(sd.start(-6.0, 0.0, kNaN), Status::NonFinite);
  EXPECT_FALSE(sd.started());
  const auto out = sd.reference(1.0);
  EXPECT_EQ(out.status, Status::NotInitialized);
  EXPECT_EQ(out.z_ref_m, 0.0);
}

TEST(Contract, SlantedDescentStartInvalid) {
  SlantedDescent<double> sd;
  EXPECT_EQ(sd.start(-6.0, 0.0, -1.0), Status::InvalidArgument);  // negative distance
  EXPECT_EQ(sd.start(-6.0, -7.0, 2.0), Status::InvalidArgument);  // deck above the vehicle
  EXPECT_FALSE(sd.started());
}

TEST(Contract, SlantedDescentReferenceBad) {
  SlantedDescent<double> sd;
  ASSERT_EQ(sd.start(-6.0, 0.0, 2.0), Status::Ok);
  auto out = sd.reference(kNaN);
  EXPECT_EQ(out.status, Status::NonFinite);
  EXPECT_EQ(out.z_ref_m, -6.0);  // hold the start altitude
  out = sd.reference(-0.5);
  EXPECT_EQ(out.status, Status::InvalidArgument);
  EXPECT_EQ(out.z_ref_m, -6.0);
  out = sd.reference(1e300);  // huge: clamped to the start altitude, never a climb
  EXPECT_EQ(out.status, Status::Ok);
  EXPECT_EQ(out.z_ref_m, -6.0);
}

TEST(Contract, SlantedDescentInvalidParams) {
  SlantedDescentParams<double> p;
  p.min_start_distance_m = 0.0;
  SlantedDescent<double> sd(p);
  EXPECT_EQ(sd.start(-6.0, 0.0, 2.0), Status::InvalidParams);
  EXPECT_FALSE(sd.started());
  SlantedDescent<double> good;
  EXPECT_EQ(good.set_params(p), Status::InvalidParams);
}

// ================================================================== control/placement.hpp

TEST(Contract, PlacementNaNInput) {
  const PlacementParams<double> p;
  auto out = placement_setpoint<double>(Vec2<double>(kNaN, 0.0), Vec2<double>(1.0, 0.0), 0.0, p);
  EXPECT_EQ(out.status, Status::NonFinite);
  EXPECT_TRUE(out.p_xy_sp_m.isZero());  // documented: 0 when p_q itself is not finite
  out = placement_setpoint<double>(Vec2<double>(1.0, 2.0), Vec2<double>(kInf, 0.0), 0.0, p);
  EXPECT_EQ(out.status, Status::NonFinite);
  EXPECT_EQ(out.p_xy_sp_m, Vec2<double>(1.0, 2.0));
  out = placement_setpoint<double>(Vec2<double>(1.0, 2.0), Vec2<double>(1.0, 0.0), kNaN, p);
  EXPECT_EQ(out.status, Status::NonFinite);
  EXPECT_EQ(out.p_xy_sp_m, Vec2<double>(1.0, 2.0));
}

TEST(Contract, PlacementInvalidParams) {
  PlacementParams<double> p;
  p.distance_m = -1.0;
  const auto out = placement_setpoint<double>(Vec2<double>(1.0, 2.0), Vec2<double>(1.0, 0.0), 0.0, p);
  EXPECT_EQ(out.status, Status::InvalidParams);
  EXPECT_EQ(out.p_xy_sp_m, Vec2<double>(1.0, 2.0));
}

// ================================================================== fsm/landing_fsm.hpp

TEST(Contract, FsmUnknownSnapshotValues) {
  // A snapshot whose doubles are all NaN ("unknown"): no guard into Landing holds, and the guards
  // that would move toward the deck do not hold; the ones that mean "not fresh / not centred" do.
  const FsmParams p;
  LandingSnapshot s;
  s.state = LandingState::Compensation;
  s.time_in_state_s = 1.0;
  s.vision_age_s = kNaN;
  s.horizontal_error_m = kNaN;
  s.height_m = kNaN;
  s.rel_vz_mps = kNaN;
  s.heave_healthy = true;
  s.placement_error_m = kNaN;
  s.vessel_distance_m = kNaN;
  EXPECT_FALSE(guard_holds(LandingGuard::TouchdownReady, s, p));
  EXPECT_FALSE(guard_holds(LandingGuard::ReadyToCompensate, s, p));
  EXPECT_FALSE(guard_holds(LandingGuard::AtTrackingHeight, s, p));
  EXPECT_FALSE(guard_holds(LandingGuard::CentredHigh, s, p));
  EXPECT_FALSE(guard_holds(LandingGuard::NearVessel, s, p));
  EXPECT_FALSE(guard_holds(LandingGuard::Placed, s, p));
  EXPECT_TRUE(guard_holds(LandingGuard::VisionStale, s, p));
  EXPECT_TRUE(guard_holds(LandingGuard::NotCentred, s, p));
  EXPECT_TRUE(guard_holds(LandingGuard::PadLost, s, p));
  fsm::Machine<LandingState> m(LandingState::Compensation);
  const auto* row = m.step(kLandingTable, [&](LandingGuard g) { return guard_holds(g, s, p); });
  ASSERT_NE(row, nullptr);
  EXPECT_EQ(row->to, LandingState::Ascending);  // pad lost: a retry, not Landing
}

// ================================================================== Params::validate()

template <typename P>
struct ValidateRow {
  void (*mutate)(P&);
  const char* field;
};

template <typename P>
void expect_validate(std::initializer_list<ValidateRow<P>> rows) {
  EXPECT_EQ(P{}.validate(), nullptr) << "the defaults do not validate";
  for (const auto& row : rows) {
    P p;
    row.mutate(p);
    const char* got = p.validate();
    EXPECT_TRUE(got != nullptr && std::strcmp(got, row.field) == 0)
        << "expected \"" << row.field << "\", got \"" << (got ? got : "nullptr") << "\"";
  }
}

TEST(Contract, ParamsFusionValidate) {
  using P = FusionParams<double>;
  expect_validate<P>({
      {[](P& p) { p.corner_sigma_px = 0.0; }, "corner_sigma_px"},
      {[](P& p) { p.corner_sigma_px = kNaN; }, "corner_sigma_px"},
      {[](P& p) { p.consensus_angle_rad = -0.1; }, "consensus_angle_rad"},
      {[](P& p) { p.consensus_distance_m = -0.1; }, "consensus_distance_m"},
      {[](P& p) { p.consensus_distance_per_m = kInf; }, "consensus_distance_per_m"},
      {[](P& p) { p.consensus_distance_m = 0.0; p.consensus_distance_per_m = 0.0; }, "consensus_distance_m"},
      {[](P& p) { p.max_tag_rms_px = 0.0; }, "max_tag_rms_px"},
      {[](P& p) { p.image_margin_px = -1.0; }, "image_margin_px"},
      {[](P& p) { p.ambiguity_ratio = 0.5; }, "ambiguity_ratio"},
      {[](P& p) { p.ambiguity_ratio = kNaN; }, "ambiguity_ratio"},
      {[](P& p) { p.joint_huber_px = -1.0; }, "joint_huber_px"},
      {[](P& p) { p.joint_max_iterations = 0; }, "joint_max_iterations"},
      {[](P& p) { p.joint_max_iterations = 101; }, "joint_max_iterations"},
      {[](P& p) { p.joint_reject_rms_px = kNaN; }, "joint_reject_rms_px"},
      {[](P& p) { p.planar.min_area_px2 = -1.0; }, "planar.min_area_px2"},
      {[](P& p) { p.planar.min_corner_sine = 1.0; }, "planar.min_corner_sine"},
      {[](P& p) { p.planar.min_corner_sine = kNaN; }, "planar.min_corner_sine"},
      {[](P& p) { p.planar.refine_params.max_iterations = -1; }, "planar.refine_params.max_iterations"},
      {[](P& p) { p.planar.refine_params.huber_px = kNaN; }, "planar.refine_params.huber_px"},
      {[](P& p) { p.planar.refine_params.step_tolerance = -1.0; }, "planar.refine_params.step_tolerance"},
      {[](P& p) { p.planar.refine_params.cost_tolerance = 1.0; }, "planar.refine_params.cost_tolerance"},
      {[](P& p) { p.planar.refine_params.initial_lambda = kNaN; }, "planar.refine_params.initial_lambda"},
      {[](P& p) { p.planar.refine_params.min_depth_m = kNaN; }, "planar.refine_params.min_depth_m"},
  });
}

TEST(Contract, ParamsFusionMethodValidate) {
  // FusionParams::validate() checks its enum `method` (as HeaveFilterParams checks
  // range_tilt_model and LandingParams yaw_mode); see also Contract.FusionUnknownMethod.
  FusionParams<double> p;
  p.method = static_cast<FusionMethod>(7);
  EXPECT_STREQ(p.validate(), "method");
}

TEST(Contract, ParamsPadTrackerValidate) {
  using P = PadTrackerParams<double>;
  expect_validate<P>({
      {[](P& p) { p.accel_sd_mps2 = 0.0; }, "accel_sd_mps2"},
      {[](P& p) { p.accel_tau_s = kNaN; }, "accel_tau_s"},
      {[](P& p) { p.yaw_accel_sd_radps2 = -1.0; }, "yaw_accel_sd_radps2"},
      {[](P& p) { p.min_position_sd_m = 0.0; }, "min_position_sd_m"},
      {[](P& p) { p.yaw_sd_rad = kInf; }, "yaw_sd_rad"},
      {[](P& p) { p.initial_velocity_sd_mps = 0.0; }, "initial_velocity_sd_mps"},
      {[](P& p) { p.gate_nis = kNaN; }, "gate_nis"},
      {[](P& p) { p.yaw_gate_nis = 0.0; }, "yaw_gate_nis"},
      {[](P& p) { p.reinit_after = 0; }, "reinit_after"},
      {[](P& p) { p.max_gap_s = 0.0; }, "max_gap_s"},
      {[](P& p) { p.max_gap_s = kNaN; }, "max_gap_s"},
      {[](P& p) { p.retract_window_s = -0.1; }, "retract_window_s"},
      {[](P& p) { p.retract_window_s = kNaN; }, "retract_window_s"},
      {[](P& p) { p.retract_window_s = 61.0; }, "retract_window_s"},
  });
}

TEST(Contract, ParamsHeaveFilterValidate) {
  using P = HeaveFilterParams<double>;
  expect_validate<P>({
      {[](P& p) { p.range_sd_m = 0.0; }, "range_sd_m"},
      {[](P& p) { p.range_sd_growth_beyond_trusted = -0.1; }, "range_sd_growth_beyond_trusted"},
      {[](P& p) { p.range_dead_zone_m = kNaN; }, "range_dead_zone_m"},
      {[](P& p) { p.range_trusted_max_m = 0.1; }, "range_trusted_max_m"},
      {[](P& p) { p.range_max_m = 0.5; }, "range_max_m"},
      {[](P& p) { p.range_max_tilt_rad = 1.5; }, "range_max_tilt_rad"},
      {[](P& p) { p.range_tilt_model = static_cast<RangeTiltModel>(9); }, "range_tilt_model"},
      {[](P& p) { p.gate_nis = 0.0; }, "gate_nis"},
      {[](P& p) { p.reinit_after_rejections = 0; }, "reinit_after_rejections"},
      {[](P& p) { p.reinit_consistency_m = kNaN; }, "reinit_consistency_m"},
      {[](P& p) { p.reinit_consistency_rate_mps = -1.0; }, "reinit_consistency_rate_mps"},
      {[](P& p) { p.reinit_consistency_sd = kInf; }, "reinit_consistency_sd"},
      {[](P& p) { p.reinit_cross_source_s = kNaN; }, "reinit_cross_source_s"},
      {[](P& p) { p.reinit_cross_source_s = -0.1; }, "reinit_cross_source_s"},
      {[](P& p) { p.max_gap_s = 61.0; }, "max_gap_s"},
      {[](P& p) { p.max_gap_s = kNaN; }, "max_gap_s"},
      {[](P& p) { p.accel_timeout_s = -0.1; }, "accel_timeout_s"},
      {[](P& p) { p.accel_noise_psd = kInf; }, "accel_noise_psd"},
      {[](P& p) { p.accel_unknown_psd = -1.0; }, "accel_unknown_psd"},
      {[](P& p) { p.deck_accel_sd_mps2 = 0.0; }, "deck_accel_sd_mps2"},
      {[](P& p) { p.deck_accel_tau_s = 0.0; }, "deck_accel_tau_s"},
      {[](P& p) { p.max_vehicle_accel_mps2 = 0.0; }, "max_vehicle_accel_mps2"},
      {[](P& p) { p.max_vehicle_accel_mps2 = kNaN; }, "max_vehicle_accel_mps2"},
      {[](P& p) { p.init_v_rel_sd_mps = kNaN; }, "init_v_rel_sd_mps"},
      {[](P& p) { p.healthy_range_age_s = 0.0; }, "healthy_range_age_s"},
      {[](P& p) { p.healthy_max_sd_d_m = 0.0; }, "healthy_max_sd_d_m"},
      {[](P& p) { p.healthy_max_sd_v_mps = kNaN; }, "healthy_max_sd_v_mps"},
      {[](P& p) { p.vision_max_distance_m = 0.0; }, "vision_max_distance_m"},
      {[](P& p) { p.vision_max_sd_m = -2.0; }, "vision_max_sd_m"},
  });
}

TEST(Contract, ParamsDeckPredictorValidate) {
  using P = DeckPredictorParams<double>;
  expect_validate<P>({
      {[](P& p) { p.sample_period_s = 0.0; }, "sample_period_s"},
      {[](P& p) { p.sample_period_s = 1.5; }, "sample_period_s"},
      {[](P& p) { p.sample_period_s = 1e-300; }, "sample_period_s"},  // predict() would overflow its step count (fuzz)
      {[](P& p) { p.mean_time_constant_s = 0.05; }, "mean_time_constant_s"},
      {[](P& p) { p.forgetting = 0.9; }, "forgetting"},
      {[](P& p) { p.forgetting = 1.01; }, "forgetting"},
      {[](P& p) { p.initial_p = 0.0; }, "initial_p"},
      {[](P& p) { p.max_gap_s = 0.1; }, "max_gap_s"},
      {[](P& p) { p.warmup_s = -1.0; }, "warmup_s"},
      {[](P& p) { p.max_horizon_s = 11.0; }, "max_horizon_s"},
      {[](P& p) { p.max_horizon_s = kNaN; }, "max_horizon_s"},
  });
}

TEST(Contract, ParamsPiTrackerValidate) {
  using P = PiTrackerParams<double>;
  expect_validate<P>({
      {[](P& p) { p.k_p = -0.1; }, "k_p"},
      {[](P& p) { p.k_i = kNaN; }, "k_i"},
      {[](P& p) { p.max_offset_m = 0.0; }, "max_offset_m"},
      {[](P& p) { p.max_integral_offset_m = -1.0; }, "max_integral_offset_m"},
      {[](P& p) { p.max_dt_s = 0.0; }, "max_dt_s"},
  });
}

TEST(Contract, ParamsHeaveCompensationValidate) {
  using P = HeaveCompensationParams<double>;
  expect_validate<P>({
      {[](P& p) { p.k_1 = 0.0; }, "k_1"},
      {[](P& p) { p.k_1 = 2.5; }, "k_1"},
      {[](P& p) { p.k_2_s = kNaN; }, "k_2_s"},
      {[](P& p) { p.max_descent_speed_mps = 0.0; }, "max_descent_speed_mps"},
      {[](P& p) { p.max_ascent_speed_mps = -1.0; }, "max_ascent_speed_mps"},
      {[](P& p) { p.max_setpoint_offset_m = kInf; }, "max_setpoint_offset_m"},
      {[](P& p) { p.max_rel_speed_des_mps = 0.0; }, "max_rel_speed_des_mps"},
  });
}

TEST(Contract, ParamsPlacementValidate) {
  using P = PlacementParams<double>;
  expect_validate<P>({
      {[](P& p) { p.distance_m = 0.0; }, "distance_m"},
      {[](P& p) { p.distance_m = kNaN; }, "distance_m"},
  });
}

TEST(Contract, ParamsCircleSearchValidate) {
  using P = CircleSearchParams<double>;
  expect_validate<P>({
      {[](P& p) { p.initial_radius_m = 0.0; }, "initial_radius_m"},
      {[](P& p) { p.speed_mps = 21.0; }, "speed_mps"},
      {[](P& p) { p.radius_step_m = -0.5; }, "radius_step_m"},
      {[](P& p) { p.max_radius_m = 1.0; }, "max_radius_m"},
      {[](P& p) { p.transition_angle_rad = 4.0; }, "transition_angle_rad"},
      {[](P& p) { p.max_dt_s = 11.0; }, "max_dt_s"},
      {[](P& p) { p.max_dt_s = kNaN; }, "max_dt_s"},
  });
}

TEST(Contract, ParamsSlantedDescentValidate) {
  using P = SlantedDescentParams<double>;
  expect_validate<P>({
      {[](P& p) { p.end_height_above_deck_m = 0.0; }, "end_height_above_deck_m"},
      {[](P& p) { p.min_start_distance_m = kNaN; }, "min_start_distance_m"},
  });
}

TEST(Contract, ParamsAltitudeStepsValidate) {
  using P = AltitudeStepParams<double>;
  expect_validate<P>({
      {[](P& p) { p.step_m = 0.0; }, "step_m"},
      {[](P& p) { p.min_height_above_deck_m = -1.0; }, "min_height_above_deck_m"},
      {[](P& p) { p.max_height_above_deck_m = 1.0; }, "max_height_above_deck_m"},
      {[](P& p) { p.min_step_interval_s = -0.05; }, "min_step_interval_s"},
      {[](P& p) { p.min_step_interval_s = kNaN; }, "min_step_interval_s"},
  });
}

TEST(Contract, ParamsFsmValidate) {
  using P = FsmParams;
  expect_validate<P>({
      {[](P& p) { p.vision_stale_s = 0.0; }, "vision_stale_s"},
      {[](P& p) { p.rendezvous_radius_m = kNaN; }, "rendezvous_radius_m"},
      {[](P& p) { p.frames_to_see = 0; }, "frames_to_see"},
      {[](P& p) { p.init_wait_s = -1.0; }, "init_wait_s"},
      {[](P& p) { p.placement_tolerance_m = 0.0; }, "placement_tolerance_m"},
      {[](P& p) { p.placement_hold_s = -1.0; }, "placement_hold_s"},
      {[](P& p) { p.frames_centred = 0; }, "frames_centred"},
      {[](P& p) { p.centred_radius_m = kInf; }, "centred_radius_m"},
      {[](P& p) { p.descend_abort_radius_m = 0.1; }, "descend_abort_radius_m"},
      {[](P& p) { p.frames_missed = 0; }, "frames_missed"},
      {[](P& p) { p.ascend_below_height_m = 0.0; }, "ascend_below_height_m"},
      {[](P& p) { p.tracking_height_m = kNaN; }, "tracking_height_m"},
      {[](P& p) { p.search_height_m = 1.0; }, "search_height_m"},
      {[](P& p) { p.compensation_height_m = 1.0; }, "compensation_height_m"},
      {[](P& p) { p.compensation_radius_m = 0.0; }, "compensation_radius_m"},
      {[](P& p) { p.compensation_lost_radius_m = 0.1; }, "compensation_lost_radius_m"},
      {[](P& p) { p.lost_debounce_s = kNaN; }, "lost_debounce_s"},
      {[](P& p) { p.off_centre_timeout_s = -1.0; }, "off_centre_timeout_s"},
      {[](P& p) { p.compensation_coast_s = 0.5; }, "compensation_coast_s"},  // shorter than vision_stale_s
      {[](P& p) { p.compensation_coast_s = kInf; }, "compensation_coast_s"},
      {[](P& p) { p.touchdown_height_m = -0.01; }, "touchdown_height_m"},
      {[](P& p) { p.landing_rel_speed_mps = 0.0; }, "landing_rel_speed_mps"},
      {[](P& p) { p.landed_confirm_s = 0.0; }, "landed_confirm_s"},
      {[](P& p) { p.max_retries = -1; }, "max_retries"},
      {[](P& p) { p.max_retries = 101; }, "max_retries"},
      {[](P& p) { p.rendezvous_timeout_s = 0.0; }, "rendezvous_timeout_s"},
      {[](P& p) { p.initialization_timeout_s = 3.0; }, "initialization_timeout_s"},
      {[](P& p) { p.searching_timeout_s = kNaN; }, "searching_timeout_s"},
      {[](P& p) { p.tracking_timeout_s = -1.0; }, "tracking_timeout_s"},
      {[](P& p) { p.hovering_timeout_s = 0.0; }, "hovering_timeout_s"},
      {[](P& p) { p.descending_timeout_s = kInf; }, "descending_timeout_s"},
      {[](P& p) { p.ascending_timeout_s = 0.0; }, "ascending_timeout_s"},
      {[](P& p) { p.compensation_timeout_s = kNaN; }, "compensation_timeout_s"},
      {[](P& p) { p.landing_timeout_s = 0.4; }, "landing_timeout_s"},
  });
}

TEST(Contract, ParamsCameraValid) {
  EXPECT_TRUE(Cam{}.valid());
  Cam c;
  c.fx = 0.0;
  EXPECT_FALSE(c.valid());
  c = Cam{};
  c.fy = kNaN;
  EXPECT_FALSE(c.valid());
  c = Cam{};
  c.cx = kInf;
  EXPECT_FALSE(c.valid());
  c = Cam{};
  c.height = -1;
  EXPECT_FALSE(c.valid());
}

TEST(Contract, ParamsLandingValidateNamesGroupField) {
  using P = LandingParams<double>;
  struct Row {
    void (*mutate)(P&);
    const char* name;
  };
  EXPECT_TRUE(P{}.validate().ok());
  EXPECT_TRUE(P::paper().validate().ok());
  const Row rows[] = {
      {[](P& p) { p.body_T_camera.linear() *= 2.0; }, "body_T_camera"},
      {[](P& p) { p.body_T_camera.translation().x() = kNaN; }, "body_T_camera"},
      {[](P& p) { p.body_t_range_sensor.z() = kInf; }, "body_t_range_sensor"},
      {[](P& p) { p.gear_bottom_z_body_m = 0.0; }, "gear_bottom_z_body_m"},
      {[](P& p) { p.camera.fx = -1.0; }, "camera"},
      {[](P& p) { p.fusion.joint_max_iterations = 0; }, "fusion.joint_max_iterations"},
      {[](P& p) { p.fusion.planar.min_corner_sine = 2.0; }, "fusion.planar.min_corner_sine"},
      {[](P& p) { p.pad_tracker.gate_nis = kNaN; }, "pad_tracker.gate_nis"},
      {[](P& p) { p.heave.range_max_m = 0.1; }, "heave.range_max_m"},
      {[](P& p) { p.deck_predictor.forgetting = 0.5; }, "deck_predictor.forgetting"},
      {[](P& p) { p.pi.k_i = -1.0; }, "pi.k_i"},
      {[](P& p) { p.compensation.k_2_s = 0.0; }, "compensation.k_2_s"},
      {[](P& p) { p.placement.distance_m = kNaN; }, "placement.distance_m"},
      {[](P& p) { p.search.speed_mps = 0.0; }, "search.speed_mps"},
      {[](P& p) { p.slanted.min_start_distance_m = -1.0; }, "slanted.min_start_distance_m"},
      {[](P& p) { p.steps.step_m = kNaN; }, "steps.step_m"},
      {[](P& p) { p.fsm.max_retries = -1; }, "fsm.max_retries"},
      {[](P& p) { p.rendezvous_height_m = 0.0; }, "rendezvous_height_m"},
      {[](P& p) { p.start_height_m = kNaN; }, "start_height_m"},
      {[](P& p) { p.abort_height_m = -5.0; }, "abort_height_m"},
      {[](P& p) { p.landing_drop_m = 0.0; }, "landing_drop_m"},
      {[](P& p) { p.deck_z_hint_m = kInf; }, "deck_z_hint_m"},
      {[](P& p) { p.compensation_descent_mps = 2.5; }, "compensation_descent_mps"},
      {[](P& p) { p.hold_height_m = 1.4; }, "hold_height_m"},
      {[](P& p) { p.touchdown_speed_mps = 1.5; }, "touchdown_speed_mps"},
      {[](P& p) { p.quiet_deck_speed_mps = 0.0; }, "quiet_deck_speed_mps"},
      {[](P& p) { p.min_deck_clearance_m = -0.1; }, "min_deck_clearance_m"},
      {[](P& p) { p.min_deck_clearance_m = 1.4; }, "min_deck_clearance_m"},  // Compensation could not start
      {[](P& p) { p.backoff_climb_mps = 0.0; }, "backoff_climb_mps"},
      {[](P& p) { p.backoff_climb_mps = kNaN; }, "backoff_climb_mps"},
      {[](P& p) { p.off_pad_clearance_m = -0.1; }, "off_pad_clearance_m"},
      {[](P& p) { p.off_pad_clearance_m = kNaN; }, "off_pad_clearance_m"},
      {[](P& p) { p.off_pad_radius_m = 0.0; }, "off_pad_radius_m"},
      {[](P& p) { p.off_pad_radius_m = kInf; }, "off_pad_radius_m"},
      {[](P& p) { p.off_pad_lookahead_s = -0.1; }, "off_pad_lookahead_s"},
      {[](P& p) { p.off_pad_lookahead_s = kNaN; }, "off_pad_lookahead_s"},
      {[](P& p) { p.off_pad_vision_age_s = 0.0; }, "off_pad_vision_age_s"},
      {[](P& p) { p.off_pad_vision_age_s = kNaN; }, "off_pad_vision_age_s"},
      {[](P& p) { p.sway_blend_s = 0.0; }, "sway_blend_s"},
      {[](P& p) { p.coast_decay_s = kNaN; }, "coast_decay_s"},
      {[](P& p) { p.sway_max_sd = -1.0; }, "sway_max_sd"},
      {[](P& p) { p.sway_gate_m = 0.0; }, "sway_gate_m"},
      {[](P& p) { p.sway_gate_max_gap_s = -0.1; }, "sway_gate_max_gap_s"},
      {[](P& p) { p.sway_max_skips = -1; }, "sway_max_skips"},
      {[](P& p) { p.heave_backoff_after_s = -0.1; }, "heave_backoff_after_s"},
      {[](P& p) { p.heave_backoff_after_s = kNaN; }, "heave_backoff_after_s"},
      {[](P& p) { p.blind_hold_after_s = -0.1; }, "blind_hold_after_s"},
      {[](P& p) { p.blind_hold_after_s = kNaN; }, "blind_hold_after_s"},
      {[](P& p) { p.final_descent_range_timeout_s = -0.1; }, "final_descent_range_timeout_s"},
      {[](P& p) { p.final_descent_range_timeout_s = kNaN; }, "final_descent_range_timeout_s"},
      {[](P& p) { p.final_descent_max_lead_m = -0.1; }, "final_descent_max_lead_m"},
      {[](P& p) { p.final_descent_max_lead_m = kNaN; }, "final_descent_max_lead_m"},
      {[](P& p) { p.dead_zone_floor_age_s = -0.1; }, "dead_zone_floor_age_s"},
      {[](P& p) { p.dead_zone_floor_age_s = kInf; }, "dead_zone_floor_age_s"},
      {[](P& p) { p.final_descent_coast_min_height_m = -0.1; }, "final_descent_coast_min_height_m"},
      {[](P& p) { p.final_descent_coast_min_height_m = kNaN; }, "final_descent_coast_min_height_m"},
      {[](P& p) { p.autopilot_xy_vel_d_acc = -0.1; }, "autopilot_xy_vel_d_acc"},
      {[](P& p) { p.autopilot_xy_vel_d_acc = kNaN; }, "autopilot_xy_vel_d_acc"},
      {[](P& p) { p.autopilot_xy_vel_d_acc = 11.0; }, "autopilot_xy_vel_d_acc"},
      {[](P& p) { p.blind_climb_mps = -0.1; }, "blind_climb_mps"},
      {[](P& p) { p.blind_climb_mps = kInf; }, "blind_climb_mps"},
      {[](P& p) { p.heave.range_jump_m = -0.1; }, "heave.range_jump_m"},
      {[](P& p) { p.heave.range_jump_rate_mps = kNaN; }, "heave.range_jump_rate_mps"},
      {[](P& p) { p.heave.range_jump_sd = -1.0; }, "heave.range_jump_sd"},
      {[](P& p) { p.final_descent_max_vision_age_s = 0.0; }, "final_descent_max_vision_age_s"},
      {[](P& p) { p.final_descent_max_vision_age_s = kInf; }, "final_descent_max_vision_age_s"},
      {[](P& p) { p.max_touchdown_wait_s = -1.0; }, "max_touchdown_wait_s"},
      {[](P& p) { p.touchdown_timing_tol_s = 0.0; }, "touchdown_timing_tol_s"},
      {[](P& p) { p.touchdown_timing_tol_s = kNaN; }, "touchdown_timing_tol_s"},
      {[](P& p) { p.crest_min_decel_mps2 = -0.1; }, "crest_min_decel_mps2"},
      {[](P& p) { p.untimed_hold_s = kInf; }, "untimed_hold_s"},
      {[](P& p) { p.final_descent_overrun_s = -0.1; }, "final_descent_overrun_s"},
      {[](P& p) { p.final_descent_overrun_s = kNaN; }, "final_descent_overrun_s"},
      {[](P& p) { p.final_descent_overrun_min_fall_mps = kInf; }, "final_descent_overrun_min_fall_mps"},
      {[](P& p) { p.autopilot_z_p = kNaN; }, "autopilot_z_p"},
      {[](P& p) { p.yaw_mode = static_cast<YawMode>(5); }, "yaw_mode"},
      {[](P& p) { p.yaw_offset_rad = kInf; }, "yaw_offset_rad"},
      {[](P& p) { p.yaw_rate_limit_radps = 0.0; }, "yaw_rate_limit_radps"},
      {[](P& p) { p.max_image_age_s = 0.0; }, "max_image_age_s"},
      {[](P& p) { p.attitude_sd_rad = -0.1; }, "attitude_sd_rad"},
      {[](P& p) { p.vehicle_position_sd_m = kNaN; }, "vehicle_position_sd_m"},
      {[](P& p) { p.max_pad_extrapolation_s = 0.0; }, "max_pad_extrapolation_s"},
      {[](P& p) { p.max_pad_follow_s = 0.1; }, "max_pad_follow_s"},  // shorter than max_pad_extrapolation_s
      {[](P& p) { p.feedforward_max_velocity_sd_mps = 0.0; }, "feedforward_max_velocity_sd_mps"},
      {[](P& p) { p.feedforward_accel_sd_mps2 = -1.0; }, "feedforward_accel_sd_mps2"},
      {[](P& p) { p.feedforward_accel_sd_mps2 = kNaN; }, "feedforward_accel_sd_mps2"},
      {[](P& p) { p.feedforward_accel_sd_mps2 = 1e300; }, "feedforward_accel_sd_mps2"},
      {[](P& p) { p.feedforward_accel_tau_s = 0.0; }, "feedforward_accel_tau_s"},
      {[](P& p) { p.feedforward_accel_tau_s = kInf; }, "feedforward_accel_tau_s"},
      {[](P& p) { p.vision_height_sd_floor_m = kNaN; }, "vision_height_sd_floor_m"},
      {[](P& p) { p.land_detector_timeout_s = 0.0; }, "land_detector_timeout_s"},
  };
  char buf[96];
  for (const Row& row : rows) {
    P p;
    row.mutate(p);
    const ParamsError e = p.validate();
    EXPECT_FALSE(e.ok()) << row.name;
    EXPECT_STREQ(e.format(buf, sizeof buf), row.name);
  }
  EXPECT_STREQ(ParamsError{}.format(buf, sizeof buf), "ok");
}

// ================================================================== landing_controller.hpp

TEST(Contract, ControllerInvalidParams) {
  LandingParams<double> p;
  p.heave.gate_nis = -1.0;
  Ctl ctl(reference_pad<double>(), p);
  EXPECT_EQ(ctl.config_status(), Status::InvalidParams);
  char buf[64];
  EXPECT_STREQ(ctl.params_error().format(buf, sizeof buf), "heave.gate_nis");
  VehicleState<double> vs = vstate(1.0);
  EXPECT_EQ(ctl.push_vehicle_state(vs), Status::InvalidParams);
  EXPECT_EQ(ctl.push_tags(1.0, frame_2m()), Status::InvalidParams);
  EXPECT_EQ(ctl.push_pad_pose(1.0, camera_T_platform_down(2.0), Mat6<double>::Identity()), Status::InvalidParams);
  EXPECT_EQ(ctl.push_range(1.0, 1.0), Status::InvalidParams);
  EXPECT_EQ(ctl.push_vessel_fix(1.0, Vec3<double>::Zero()), Status::InvalidParams);
  EXPECT_EQ(ctl.push_land_detector(1.0, true), Status::InvalidParams);
  const auto sp = ctl.step(1.0);
  EXPECT_EQ(sp.status, Status::InvalidParams);
  EXPECT_FALSE(sp.valid);  // nothing to hold: no vehicle state was ever accepted
  EXPECT_FALSE(sp.motors_off);
  EXPECT_TRUE(setpoint_finite(sp));
  EXPECT_EQ(ctl.state(), LandingState::Rendezvous);
}

TEST(Contract, ControllerInvalidLayout) {
  const std::array<TagSpec<double>, 2> list{flat_tag(1, 0.1), flat_tag(1, 0.1)};
  Ctl ctl(PadLayout<double>{Span<TagSpec<double>>(list)});
  EXPECT_EQ(ctl.config_status(), Status::InvalidLayout);
  EXPECT_EQ(ctl.push_vehicle_state(vstate(1.0)), Status::InvalidLayout);
  const auto sp = ctl.step(1.0);
  EXPECT_EQ(sp.status, Status::InvalidLayout);
  EXPECT_FALSE(sp.valid);
  EXPECT_FALSE(sp.motors_off);
}

TEST(Contract, ControllerBeforeAnyVehicleState) {
  Ctl ctl(reference_pad<double>());
  EXPECT_EQ(ctl.push_tags(1.0, frame_2m()), Status::NotInitialized);
  EXPECT_EQ(ctl.push_pad_pose(1.0, camera_T_platform_down(2.0), Mat6<double>::Identity() * 1e-4),
            Status::NotInitialized);
  EXPECT_EQ(ctl.push_range(1.0, 1.0), Status::NotInitialized);
  const auto sp = ctl.step(1.0);
  EXPECT_EQ(sp.status, Status::NotInitialized);
  EXPECT_FALSE(sp.valid);
  EXPECT_FALSE(sp.motors_off);
  EXPECT_TRUE(setpoint_finite(sp));
}

TEST(Contract, ControllerHoldSnapshotControl) {
  // The nominal flight from the hold phase lands (so the "no Landing" checks below mean something),
  // but not within the 2 s windows the faults are tested over.
  Sim s = hold();
  EXPECT_TRUE(safe_run(s, 100, no_fault));
  bool landed = false;
  for (int i = 0; i < 1500 && !landed; ++i) {
    s.tick();
    landed = s.ctl.state() == LandingState::Landed;
  }
  EXPECT_TRUE(landed);
}

// ---- push_vehicle_state

TEST(Contract, ControllerVehicleStateNaNTime) {
  Sim s = hold();
  const Sim twin = s;
  EXPECT_EQ(s.ctl.push_vehicle_state(s.state(kNaN)), Status::TimeNonFinite);
  EXPECT_TRUE(same_run(s, twin, 50));
}

TEST(Contract, ControllerVehicleStateNaNField) {
  Sim s = hold();
  const Sim twin = s;
  VehicleState<double> b = s.state(s.t + 0.01);
  b.p_world_m.z() = kNaN;
  EXPECT_EQ(s.ctl.push_vehicle_state(b), Status::NonFinite);
  b = s.state(s.t + 0.01);
  b.v_world_mps.x() = kInf;
  EXPECT_EQ(s.ctl.push_vehicle_state(b), Status::NonFinite);
  EXPECT_TRUE(same_run(s, twin, 50));
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) {
    VehicleState<double> bad = x.state(x.t + 0.001);
    bad.p_world_m.x() = kNaN;
    EXPECT_EQ(x.ctl.push_vehicle_state(bad), Status::NonFinite);
  }));
}

TEST(Contract, ControllerVehicleStateNonRotation) {
  Sim s = hold();
  const Sim twin = s;
  VehicleState<double> b = s.state(s.t + 0.01);
  b.world_q_body.coeffs() << 0.5, 0.5, 0.5, 0.9;  // norm 1.2
  EXPECT_EQ(s.ctl.push_vehicle_state(b), Status::InvalidRotation);
  b.world_q_body.coeffs().setZero();
  EXPECT_EQ(s.ctl.push_vehicle_state(b), Status::InvalidRotation);
  EXPECT_TRUE(same_run(s, twin, 50));
}

TEST(Contract, ControllerVehicleStateBackwards) {
  Sim s = hold();
  const Sim twin = s;
  EXPECT_EQ(s.ctl.push_vehicle_state(s.state(s.t - 0.5)), Status::TimeOutOfOrder);
  EXPECT_TRUE(same_run(s, twin, 50));
}

TEST(Contract, ControllerVehicleStateRepeated) {
  Sim s = hold();
  const Sim twin = s;
  VehicleState<double> b = s.state(s.t);  // the stamp of the state pushed this tick
  b.p_world_m.x() += 3.0;
  EXPECT_EQ(s.ctl.push_vehicle_state(b), Status::TimeRepeated);
  EXPECT_TRUE(same_run(s, twin, 50));
}

TEST(Contract, ControllerVehicleStateHugeAcceleration) {
  // Finite but absurd accelerations are accepted with the state (the acceleration is optional) and
  // passed to the heave filter as "not available" (beyond max_vehicle_accel_mps2, which the filter
  // would refuse; see Contract.HeaveFilterPredictHugeAcceleration): the controller still never
  // outputs a non-finite setpoint and never lands on it.
  Sim s = hold();
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) {
    VehicleState<double> b = x.state(x.t + 0.001);
    b.a_world_mps2.z() = kHuge;
    EXPECT_EQ(x.ctl.push_vehicle_state(b), Status::Ok);
  }));
}

TEST(Contract, ControllerVehicleStateAbsurdPosition) {
  // A review's case: states at -1e308 and +1e308 m a second apart, then steps between them. Before the
  // bound the interpolated position (Inf; at the first state 0 * Inf = NaN) became Rendezvous's
  // setpoint. Both are refused with InvalidArgument; every setpoint stays finite, and a real state
  // after them is taken.
  Ctl c(reference_pad<double>());
  VehicleState<double> a;
  a.t = 0.0;
  a.p_world_m.x() = -1e308;
  VehicleState<double> b = a;
  b.t = 1.0;
  b.p_world_m.x() = 1e308;
  EXPECT_EQ(c.push_vehicle_state(a), Status::InvalidArgument);
  EXPECT_EQ(c.push_vehicle_state(b), Status::InvalidArgument);
  for (const double t : {0.0, 0.5, 1.0}) {
    const Setpoint<double> sp = c.step(t);
    EXPECT_FALSE(sp.valid) << t;
    EXPECT_TRUE(sp.position_ned.allFinite()) << t;
    EXPECT_TRUE(std::isfinite(sp.yaw_rad)) << t;
  }
  VehicleState<double> real;
  real.t = 1.5;
  real.p_world_m = Vec3<double>(1.0, 2.0, -3.0);
  EXPECT_EQ(c.push_vehicle_state(real), Status::Ok);
  const Setpoint<double> sp = c.step(1.5);
  EXPECT_TRUE(sp.valid);
  EXPECT_TRUE(sp.position_ned.allFinite());
}

TEST(Contract, ControllerVehicleStateFutureStamp) {
  // A vehicle state stamped far in the future (1000 s here: a host clock glitch) is refused with
  // TimeInFuture — more than kMaxFutureStampS (0.5 s) after the controller's clock (the last step,
  // or the newest state if later); before the first step there is no clock — and the real states
  // are still accepted: the flight goes on, every step Ok.
  Sim s = hold();
  VehicleState<double> b = s.state(s.t + 1000.0);
  EXPECT_EQ(s.ctl.push_vehicle_state(b), Status::TimeInFuture);
  EXPECT_EQ(s.ctl.push_vehicle_state(s.state(s.t + 0.01)), Status::Ok);
  EXPECT_TRUE(safe_run(s, 100, no_fault));
  EXPECT_EQ(s.sp.status, Status::Ok);
}

// ---- push_tags

/// A copy of the hold snapshot whose frames come from push_tags (exact corners of the visible tags).
Sim hold_with_tags() {
  Sim s = hold();
  s.vision = false;
  return s;
}

template <typename Corrupt>
void push_corrupt_frames(Sim& x, Status expected, Corrupt&& corrupt) {
  if (x.k % 2 != 0) return;
  Frame f = x.tags();
  for (auto& o : f) corrupt(o);
  EXPECT_EQ(x.ctl.push_tags(x.t, f), expected);
}

TEST(Contract, ControllerTagsControl) {
  Sim s = hold_with_tags();
  const Frame f = s.tags();
  ASSERT_GE(f.size(), 3u);
  EXPECT_EQ(s.ctl.push_tags(s.t + 0.01, f), Status::Ok);
  EXPECT_EQ(s.ctl.pad_tracker().last_update_s(), s.t + 0.01);
}

TEST(Contract, ControllerTagsNaNTime) {
  Sim s = hold_with_tags();
  const Sim twin = s;
  EXPECT_EQ(s.ctl.push_tags(kNaN, s.tags()), Status::TimeNonFinite);
  EXPECT_TRUE(same_run(s, twin, 50));
}

TEST(Contract, ControllerTagsBackwards) {
  Sim s = hold_with_tags();
  const Sim twin = s;
  EXPECT_EQ(s.ctl.push_tags(s.t - 0.3, s.tags()), Status::TimeOutOfOrder);
  EXPECT_TRUE(same_run(s, twin, 50));
}

TEST(Contract, ControllerTagsRepeatedStamp) {
  Sim s = hold();
  while (s.k % 2 != 0) s.tick();  // a frame was pushed at s.t
  const Sim twin = s;
  EXPECT_EQ(s.ctl.push_tags(s.t, s.tags()), Status::TimeRepeated);
  EXPECT_TRUE(same_run(s, twin, 50));
}

TEST(Contract, ControllerTagsTooOld) {
  // Exposed more than max_image_age_s (0.5 s) before the newest vehicle state: TimeTooOld. The
  // vehicle history covers 9.0-10.0 s, so a frame exposed at 9.6 s is young enough AND has a state to
  // compensate its latency with (with a single state at 10.0 s, 9.6 s would lie before the history:
  // TimeTooOld from VehicleHistory::at, checked at the end).
  Ctl ctl(reference_pad<double>());
  for (int i = 0; i <= 50; ++i) ASSERT_EQ(ctl.push_vehicle_state(vstate(9.0 + 0.02 * i)), Status::Ok);
  EXPECT_EQ(ctl.push_tags(9.4, frame_2m()), Status::TimeTooOld);
  EXPECT_EQ(ctl.snapshot().frames_seen, 0);
  EXPECT_EQ(ctl.push_tags(9.6, frame_2m()), Status::Ok);  // the rejected stamp was not consumed

  Ctl single(reference_pad<double>());
  ASSERT_EQ(single.push_vehicle_state(vstate(10.0)), Status::Ok);
  EXPECT_EQ(single.push_tags(9.4, frame_2m()), Status::TimeTooOld);  // older than max_image_age_s
  EXPECT_EQ(single.push_tags(9.6, frame_2m()), Status::TimeTooOld);  // before the vehicle history
  EXPECT_EQ(single.push_tags(10.0, frame_2m()), Status::Ok);
}

TEST(Contract, ControllerTagsFuture) {
  Sim s = hold_with_tags();
  const Sim twin = s;
  EXPECT_EQ(s.ctl.push_tags(s.t + 0.2, s.tags()), Status::TimeInFuture);  // > newest state + 0.1 s
  EXPECT_TRUE(same_run(s, twin, 50));
}

TEST(Contract, ControllerTagsEmpty) {
  // A frame without the pad: EmptyInput, counted as a missed frame; the estimates are untouched.
  Sim s = hold_with_tags();
  const PadTracker<double> tracker = s.ctl.pad_tracker();
  const HeaveFilter<double> heave = s.ctl.heave_filter();
  EXPECT_EQ(s.ctl.push_tags(s.t + 0.01, Span<Obs>()), Status::EmptyInput);
  EXPECT_TRUE(same_tracker(s.ctl.pad_tracker(), tracker));
  EXPECT_TRUE(same_heave(s.ctl.heave_filter(), heave));
  s.sp = s.ctl.step(s.t + 0.01);
  EXPECT_EQ(s.ctl.snapshot().frames_missed, 1);
  EXPECT_EQ(s.ctl.snapshot().frames_seen, 0);
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) {
    if (x.k % 2 == 0) {
      EXPECT_EQ(x.ctl.push_tags(x.t, Span<Obs>()), Status::EmptyInput);
    }
  }));
}

TEST(Contract, ControllerTagsNaNCorners) {
  Sim s = hold_with_tags();
  const PadTracker<double> tracker = s.ctl.pad_tracker();
  Frame f = s.tags();
  for (auto& o : f) o.corners_px[2].y() = kNaN;
  EXPECT_EQ(s.ctl.push_tags(s.t + 0.01, f), Status::NonFinite);
  EXPECT_TRUE(same_tracker(s.ctl.pad_tracker(), tracker));
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) {
    push_corrupt_frames(x, Status::NonFinite, [](Obs& o) { o.corners_px[0].x() = kNaN; });
  }));
}

TEST(Contract, ControllerTagsInfCorners) {
  Sim s = hold_with_tags();
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) {
    push_corrupt_frames(x, Status::NonFinite, [](Obs& o) { o.corners_px[1].y() = kInf; });
  }));
}

TEST(Contract, ControllerTagsUnknownId) {
  Sim s = hold_with_tags();
  const PadTracker<double> tracker = s.ctl.pad_tracker();
  Frame f = s.tags();
  for (auto& o : f) o.id += 40;
  EXPECT_EQ(s.ctl.push_tags(s.t + 0.01, f), Status::UnknownTagId);
  EXPECT_TRUE(same_tracker(s.ctl.pad_tracker(), tracker));
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) {
    push_corrupt_frames(x, Status::UnknownTagId, [](Obs& o) { o.id = 500 + o.id; });
  }));
}

TEST(Contract, ControllerTagsDuplicateId) {
  Sim s = hold_with_tags();
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) {
    push_corrupt_frames(x, Status::DuplicateTagId, [](Obs& o) { o.id = 1; });
  }));
}

TEST(Contract, ControllerTagsDegenerateCorners) {
  Sim s = hold_with_tags();
  EXPECT_TRUE(safe_run(s, 50, [](Sim& x) {
    push_corrupt_frames(x, Status::DegenerateGeometry,
                        [](Obs& o) { o.corners_px[1] = 0.5 * (o.corners_px[0] + o.corners_px[2]); });
  }));
  EXPECT_TRUE(safe_run(s, 50, [](Sim& x) {
    push_corrupt_frames(x, Status::DegenerateGeometry, [](Obs& o) { std::swap(o.corners_px[1], o.corners_px[3]); });
  }));
}

TEST(Contract, ControllerTagsZeroArea) {
  Sim s = hold_with_tags();
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) {
    push_corrupt_frames(x, Status::ZeroArea, [](Obs& o) {
      for (auto& c : o.corners_px) c = o.corners_px[0];
    });
  }));
}

TEST(Contract, ControllerTagsOutsideImage) {
  Sim s = hold_with_tags();
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) {
    push_corrupt_frames(x, Status::OutOfRange, [](Obs& o) { o.corners_px[3].y() -= 1000.0; });
  }));
}

TEST(Contract, ControllerTagsFalsePose) {
  // Valid ids, every corner shifted by 120 px: a consistent but wrong pad pose (~0.14 m off at 0.6 m),
  // which the pad track gates out. Never a Landing on it.
  Sim s = hold_with_tags();
  const Status first = [&] {
    Frame f = s.tags();
    for (auto& o : f) {
      for (auto& c : o.corners_px) c.x() += 120.0;
    }
    return s.ctl.push_tags(s.t + 0.01, f);
  }();
  EXPECT_TRUE(first == Status::GateRejected || first == Status::OutOfRange) << to_string(first);
  EXPECT_TRUE(safe_run(s, 100, no_fault));
}

// ---- push_pad_pose

TEST(Contract, ControllerPadPoseNaN) {
  Sim s = hold();
  const PadTracker<double> tracker = s.ctl.pad_tracker();
  Transform3<double> T = s.camera_T_platform();
  T.translation().x() = kNaN;
  EXPECT_EQ(s.ctl.push_pad_pose(s.t + 0.01, T, Mat6<double>::Identity() * 1e-4), Status::NonFinite);
  Mat6<double> cov = Mat6<double>::Identity() * 1e-4;
  cov(0, 0) = kInf;
  EXPECT_EQ(s.ctl.push_pad_pose(s.t + 0.015, s.camera_T_platform(), cov), Status::NonFinite);
  EXPECT_TRUE(same_tracker(s.ctl.pad_tracker(), tracker));
  s.vision = false;
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) {
    if (x.k % 2 != 0) return;
    Transform3<double> bad = x.camera_T_platform();
    bad.linear()(1, 1) = kNaN;
    EXPECT_EQ(x.ctl.push_pad_pose(x.t, bad, Mat6<double>::Identity() * 1e-4), Status::NonFinite);
  }));
}

TEST(Contract, ControllerPadPoseNonRotation) {
  Sim s = hold();
  const PadTracker<double> tracker = s.ctl.pad_tracker();
  Transform3<double> T = s.camera_T_platform();
  T.linear() *= 1.5;
  EXPECT_EQ(s.ctl.push_pad_pose(s.t + 0.01, T, Mat6<double>::Identity() * 1e-4), Status::InvalidRotation);
  EXPECT_TRUE(same_tracker(s.ctl.pad_tracker(), tracker));
  s.vision = false;
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) {
    if (x.k % 2 != 0) return;
    Transform3<double> bad = x.camera_T_platform();
    bad.linear().col(2) *= -1.0;  // a reflection
    EXPECT_EQ(x.ctl.push_pad_pose(x.t, bad, Mat6<double>::Identity() * 1e-4), Status::InvalidRotation);
  }));
}

TEST(Contract, ControllerPadPoseSpike) {
  // A pose 2 m off the track (a false detection): gated, and the track unchanged but predicted.
  Sim s = hold();
  Transform3<double> T = s.camera_T_platform();
  T.translation().x() += 2.0;
  EXPECT_EQ(s.ctl.push_pad_pose(s.t + 0.01, T, Mat6<double>::Identity() * 1e-4), Status::GateRejected);
  EXPECT_LT(s.ctl.pad_tracker().position_at(s.t + 0.01).norm(), 0.05);
  // Then only false poses, 2 m off and consistent with each other: gated until reinit_after
  // consecutive rejections (the x spike above was the first), then the tracker re-initialises on
  // them (PadTracker::update: "the pad really is there") and tracks them. push_pad_pose reports
  // every accepted pose as Ok, a re-initialising one included (as it does the very first pose, on
  // which the tracker initialises). Whatever the track, the flight stays safe.
  s.vision = false;
  const int reinit_after = s.ctl.params().pad_tracker.reinit_after;
  ASSERT_GE(reinit_after, 2);
  std::array<Status, 64> st{};
  int n = 0;
  EXPECT_TRUE(safe_run(s, 100, [&](Sim& x) {
    if (x.k % 2 != 0) return;
    Transform3<double> bad = x.camera_T_platform();
    bad.translation().y() -= 2.0;
    const Status r = x.ctl.push_pad_pose(x.t, bad, Mat6<double>::Identity() * 1e-4);
    if (n < static_cast<int>(st.size())) st[static_cast<std::size_t>(n++)] = r;
  }));
  ASSERT_GT(n, reinit_after);
  for (int i = 0; i < n; ++i) {
    const Status want = i < reinit_after - 2 ? Status::GateRejected : Status::Ok;
    EXPECT_EQ(st[static_cast<std::size_t>(i)], want) << "false pose " << i;
  }
  // the track re-initialised on the false pad, 2 m from the real one (at the origin)
  EXPECT_NEAR(s.ctl.pad_tracker().position_at(s.t).norm(), 2.0, 0.1);
}

TEST(Contract, ControllerPadPoseNegativeCovariance) {
  // A fused pose with a covariance that is not symmetric positive semi-definite (here -1e3 I, a
  // pose 2 m off that such a covariance would slip through the gate) is refused with
  // InvalidArgument, the track unchanged.
  Sim s = hold();
  const PadTracker<double> tracker = s.ctl.pad_tracker();
  Transform3<double> T = s.camera_T_platform();
  T.translation().x() += 2.0;
  EXPECT_EQ(s.ctl.push_pad_pose(s.t + 0.01, T, -1e3 * Mat6<double>::Identity()), Status::InvalidArgument);
  EXPECT_TRUE(same_tracker(s.ctl.pad_tracker(), tracker));
}

// ---- push_range

TEST(Contract, ControllerRangeNaN) {
  Sim s = hold();
  const Sim twin = s;
  EXPECT_EQ(s.ctl.push_range(kNaN, 0.6), Status::TimeNonFinite);
  EXPECT_EQ(s.ctl.push_range(s.t, kNaN), Status::NonFinite);
  EXPECT_EQ(s.ctl.push_range(s.t, kInf), Status::NonFinite);
  EXPECT_TRUE(same_run(s, twin, 50));
  s.ranges = false;
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) { EXPECT_EQ(x.ctl.push_range(x.t, kNaN), Status::NonFinite); }));
}

TEST(Contract, ControllerRangeNegative) {
  Sim s = hold();
  s.ranges = false;
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) { EXPECT_EQ(x.ctl.push_range(x.t, -0.6), Status::InvalidArgument); }));
}

TEST(Contract, ControllerRangeRejectedLeavesHeaveFilter) {
  // push_range checks the reading (HeaveFilter::check_range) before it predicts the heave filter
  // to the reading's stamp: a reading refused with an input-check status (InvalidArgument here;
  // also InDeadZone, OutOfRange, TiltTooLarge) leaves the filter untouched but for its counters.
  Sim s = hold();
  const double t_read = s.t + 0.01;
  ASSERT_EQ(s.ctl.push_vehicle_state(s.state(t_read)), Status::Ok);
  const HeaveFilter<double> before = s.ctl.heave_filter();
  EXPECT_EQ(s.ctl.push_range(t_read, -1.0), Status::InvalidArgument);
  EXPECT_TRUE(same_heave(s.ctl.heave_filter(), before));
}

TEST(Contract, ControllerInvalidVisionHeightLeavesHeaveFilter) {
  // GIVEN the hold, the heave filter behind the newest vehicle state
  Sim s = hold();
  const double t_state = s.t + 0.01;
  ASSERT_EQ(s.ctl.push_vehicle_state(s.state(t_state)), Status::Ok);
  const HeaveFilter<double> before = s.ctl.heave_filter();
  ASSERT_LT(before.time(), t_state) << "precondition: the filter is behind the newest vehicle state";
  const std::uint32_t invalid = before.counters().invalid_inputs;
  // WHEN a pose puts the pad 1 m above the camera (a vision height of about -1 m, InvalidArgument
  // for the heave filter; the tracker, horizontal only, takes it)
  Transform3<double> T = s.camera_T_platform();
  T.translation().z() = -1.0;
  EXPECT_EQ(s.ctl.push_pad_pose(t_state, T, Mat6<double>::Identity() * 1e-4), Status::Ok);
  // THEN the heave filter was not predicted for the height it refused, only the refusal counted
  EXPECT_TRUE(same_heave(s.ctl.heave_filter(), before));
  EXPECT_EQ(s.ctl.heave_filter().counters().invalid_inputs, invalid + 1);
}

TEST(Contract, ControllerRangeHuge) {
  Sim s = hold();
  s.ranges = false;
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) { EXPECT_EQ(x.ctl.push_range(x.t, 1e6), Status::OutOfRange); }));
}

TEST(Contract, ControllerRangeDeadZone) {
  // Every reading in the dead zone while hovering 0.5 m up: never taken for "touching".
  Sim s = hold();
  s.ranges = false;
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) { EXPECT_EQ(x.ctl.push_range(x.t, 0.1), Status::InDeadZone); }));
}

TEST(Contract, ControllerRangeSpike) {
  // The ultrasonic reporting the deck 0.25 m closer (a wet-deck echo): a jump, then gated; after five
  // consistent ones the filter restarts on them (Reinitialized). Never a Landing on it. (The hold is at a
  // range of about 0.6 m, less while the heave filter is blind and the setpoint holds its world height
  // over a rising deck: a larger shift would put the readings in the 0.2 m dead zone, InDeadZone, and
  // never reach the gate; the precondition below checks the shifted readings stay out of it.)
  Sim s = hold();
  s.ranges = false;
  const double dead_zone = s.ctl.params().heave.range_dead_zone_m;
  int reinitialized = 0, rejected = 0, n = 0;
  Status first = Status::Ok;
  EXPECT_TRUE(safe_run(s, 100, [&](Sim& x) {
    if (x.k % 3 != 0) return;
    const double r = x.range() - 0.25;
    EXPECT_GT(r, dead_zone + 0.02) << "precondition: the spike must stay out of the dead zone";
    const Status st = x.ctl.push_range(x.t, r);
    if (n++ == 0) first = st;
    EXPECT_TRUE(st == Status::GateRejected || st == Status::Reinitialized || st == Status::Ok) << to_string(st);
    reinitialized += st == Status::Reinitialized ? 1 : 0;
    rejected += st == Status::GateRejected ? 1 : 0;
  }));
  EXPECT_EQ(first, Status::GateRejected);
  EXPECT_GE(rejected, 4);
  EXPECT_GE(reinitialized, 1);
}

TEST(Contract, ControllerRangeOutsideHistory) {
  Sim s = hold();
  const Sim twin = s;
  EXPECT_EQ(s.ctl.push_range(s.t + 0.5, 0.6), Status::TimeInFuture);  // beyond the newest state + 0.1 s
  EXPECT_EQ(s.ctl.push_range(s.t - 100.0, 0.6), Status::TimeTooOld);  // before the oldest held state
  EXPECT_TRUE(same_run(s, twin, 50));
}

TEST(Contract, ControllerRangeBackwardsAndRepeated) {
  Sim s = hold();
  while (s.k % 3 != 0) s.tick();  // a reading was pushed at s.t
  const Sim twin = s;
  EXPECT_EQ(s.ctl.push_range(s.t, s.range()), Status::TimeRepeated);
  EXPECT_EQ(s.ctl.push_range(s.t - 0.01, s.range()), Status::TimeOutOfOrder);
  EXPECT_TRUE(same_run(s, twin, 50));
}

TEST(Contract, ControllerRangeTiltTooLarge) {
  // The vehicle rolled 0.5 rad: the reading is dropped, never used as a vertical distance.
  Sim s = hold();
  VehicleState<double> b = s.state(s.t + 0.01);
  b.world_q_body = Quat<double>(Eigen::AngleAxis<double>(0.5, Vec3<double>::UnitX()));
  ASSERT_EQ(s.ctl.push_vehicle_state(b), Status::Ok);
  EXPECT_EQ(s.ctl.push_range(s.t + 0.01, 0.3), Status::TiltTooLarge);
  EXPECT_TRUE(heave_finite(s.ctl.heave_filter()));
}

// ---- push_vessel_fix

TEST(Contract, ControllerVesselFixBad) {
  Sim s = hold();
  while (s.k % 50 != 1) s.tick();  // a fix was pushed at s.t
  const Sim twin = s;
  EXPECT_EQ(s.ctl.push_vessel_fix(kNaN, Vec3<double>::Zero()), Status::TimeNonFinite);
  EXPECT_EQ(s.ctl.push_vessel_fix(s.t + 0.01, Vec3<double>(kNaN, 0, 0)), Status::NonFinite);
  EXPECT_EQ(s.ctl.push_vessel_fix(s.t - 1.0, Vec3<double>(50, 0, 0)), Status::TimeOutOfOrder);
  EXPECT_EQ(s.ctl.push_vessel_fix(s.t, Vec3<double>(50, 0, 0)), Status::TimeRepeated);
  EXPECT_EQ(s.ctl.push_vessel_fix(s.t + 0.01, Vec3<double>(1e308, 0, 0)), Status::InvalidArgument);
  EXPECT_EQ(s.ctl.push_vessel_fix(s.t + 0.01, Vec3<double>(0, -1e7, 0)), Status::InvalidArgument);
  EXPECT_TRUE(same_run(s, twin, 50));
}

TEST(Contract, ControllerVesselFixFutureStamp) {
  // A vessel fix stamped far in the future (+1000 s) is refused with TimeInFuture (more than
  // kMaxFutureStampS after the controller's clock), so it cannot lock the real fixes out.
  Sim s = hold();
  EXPECT_EQ(s.ctl.push_vessel_fix(s.t + 1000.0, Vec3<double>(30, 0, 0)), Status::TimeInFuture);
  EXPECT_EQ(s.ctl.push_vessel_fix(s.t + 0.01, Vec3<double>::Zero()), Status::Ok);
}

// ---- push_land_detector

TEST(Contract, ControllerLandDetectorBad) {
  Sim s = hold();
  const Sim twin = s;
  EXPECT_EQ(s.ctl.push_land_detector(kNaN, true), Status::TimeNonFinite);
  EXPECT_EQ(s.ctl.push_land_detector(s.t - 0.5, true), Status::TimeOutOfOrder);
  EXPECT_TRUE(same_run(s, twin, 50));
}

TEST(Contract, ControllerLandDetectorStaleContact) {
  // A contact message that is never refreshed is dropped after land_detector_timeout_s (0.5 s): a
  // single glitch cannot hold "contact". While fresh it is reported, but it does not count toward
  // touchdown: the gear is ~0.5 m over the deck by the vehicle's own estimates (above
  // contact_max_height_m, range readings well out of the dead zone), so no Landing, no motors_off,
  // neither while fresh nor after.
  Sim s = hold();
  s.land_detector = false;
  ASSERT_GT(s.ctl.telemetry().height_m, s.ctl.params().contact_max_height_m + 0.1);
  EXPECT_EQ(s.ctl.push_land_detector(s.t, true), Status::Ok);
  EXPECT_TRUE(safe_run(s, 10, no_fault));  // fresh (0.2 s old at most): reported, not counted
  EXPECT_TRUE(s.ctl.telemetry().contact_reported);
  EXPECT_FALSE(s.ctl.telemetry().contact_counted);
  EXPECT_FALSE(s.ctl.snapshot().contact);
  EXPECT_TRUE(safe_run(s, 90, no_fault));
  EXPECT_FALSE(s.ctl.telemetry().contact_reported);  // stale: dropped
  EXPECT_FALSE(s.ctl.snapshot().contact);
  EXPECT_TRUE(safe_run(s, 100, no_fault));
}

TEST(Contract, ControllerLandDetectorContactNeedsConsistentHeight) {
  // A contact counts once the vehicle's own vertical estimates agree. From the hold (~0.5 m up), a
  // contact held fresh for 100 ticks never leads to Landing; the same contact together with range
  // readings in the dead zone (the sensor blind: within 0.2 m of the deck) is taken as the touchdown.
  Sim s = hold();
  s.land_detector = false;
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) { EXPECT_EQ(x.ctl.push_land_detector(x.t, true), Status::Ok); }));
  EXPECT_FALSE(s.ctl.telemetry().contact_counted);

  Sim d = hold();
  d.land_detector = false;
  d.ranges = false;
  bool landing = false;
  for (int i = 0; i < 10 && !landing; ++i) {
    d.advance();
    if (d.k % 3 == 0) {
      EXPECT_EQ(d.ctl.push_range(d.t, 0.15), Status::InDeadZone);
    }
    EXPECT_EQ(d.ctl.push_land_detector(d.t, true), Status::Ok);
    d.sp = d.ctl.step(d.t);
    landing = d.ctl.state() == LandingState::Landing;
  }
  EXPECT_TRUE(landing);
  EXPECT_TRUE(d.sp.motors_off);
  EXPECT_TRUE(d.ctl.telemetry().contact_counted);
}

TEST(Contract, ControllerLandDetectorFutureStamp) {
  // A land-detector message stamped far in the future (+1000 s) with contact = true is refused with
  // TimeInFuture (more than kMaxFutureStampS after the controller's clock) and ignored: it would
  // otherwise hold `contact` (the stale timeout never firing) and lock out the real "no contact"
  // messages. From the hold phase, 0.5 m above the deck, never Landing, never motors_off.
  Sim s = hold();
  s.land_detector = false;
  EXPECT_EQ(s.ctl.push_land_detector(s.t + 1000.0, true), Status::TimeInFuture);
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) { static_cast<void>(x.ctl.push_land_detector(x.t, false)); }));
}

// ---- step

TEST(Contract, ControllerStepNaNTime) {
  Sim s = hold();
  const Sim twin = s;
  const Setpoint<double> last = s.sp;
  const auto sp = s.ctl.step(kNaN);
  EXPECT_EQ(sp.status, Status::TimeNonFinite);
  EXPECT_TRUE(sp.position_ned == last.position_ned);  // the last setpoint, held
  EXPECT_EQ(sp.state, last.state);
  EXPECT_FALSE(sp.motors_off);
  EXPECT_TRUE(same_run(s, twin, 50));
}

TEST(Contract, ControllerStepBackwards) {
  Sim s = hold();
  const Sim twin = s;
  const Setpoint<double> last = s.sp;
  const auto sp = s.ctl.step(s.t - 1.0);
  EXPECT_EQ(sp.status, Status::TimeOutOfOrder);
  EXPECT_TRUE(sp.position_ned == last.position_ned);
  EXPECT_EQ(sp.state, LandingState::Compensation);
  EXPECT_FALSE(sp.motors_off);
  EXPECT_TRUE(same_run(s, twin, 50));
}

TEST(Contract, ControllerStepRepeated) {
  // The same t twice: a step with dt = 0 (Ok); nothing integrates, the setpoint stays finite.
  Sim s = hold();
  const auto a = s.ctl.step(s.t);
  EXPECT_EQ(a.status, Status::Ok);
  EXPECT_TRUE(setpoint_finite(a));
  EXPECT_FALSE(a.motors_off);
  EXPECT_TRUE(safe_run(s, 100, [](Sim& x) { EXPECT_EQ(x.ctl.step(x.t).status, Status::Ok); }));
}

TEST(Contract, ControllerStepAnHourLater) {
  // An hour with no input at all: the newest vehicle state is too old to extrapolate (TimeTooOld);
  // the heave filter drops its state, the pad is stale; the machine leaves Compensation on a retry,
  // never to Landing; the setpoint is finite.
  Sim s = hold();
  const auto sp = s.ctl.step(s.t + 3600.0);
  EXPECT_EQ(sp.status, Status::TimeTooOld);
  EXPECT_TRUE(setpoint_finite(sp));
  EXPECT_FALSE(sp.motors_off);
  EXPECT_NE(sp.state, LandingState::Landing);
  EXPECT_NE(sp.state, LandingState::Compensation);
}

TEST(Contract, ControllerStepStaleVehicleState) {
  // The vehicle-state stream stops in the hold phase: every step answers TimeTooOld once the newest
  // state is older than the history may extrapolate (0.1 s), frames and ranges stamped after it are
  // refused, the pad goes stale — and the controller never lands on the frozen state.
  Sim s = hold();
  s.vehicle_states = false;
  EXPECT_TRUE(safe_run(s, 250, no_fault));
  EXPECT_EQ(s.sp.status, Status::TimeTooOld);
  EXPECT_NE(s.ctl.state(), LandingState::Compensation);
}

}  // namespace
}  // namespace deckland

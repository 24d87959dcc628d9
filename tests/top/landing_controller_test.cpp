// Tests of deckland/landing_controller.hpp, the facade a host embeds: its
// input API (every push_* with good and bad data, step() edge cases, invalid
// configuration), zero heap allocation in steady state, the paper's sequence
// driven by a hand-made input stream (GIVEN / WHEN / THEN), and property
// tests over 100,000 random input sequences (issue 4 section 4).
//
// The hand-made stream comes from `Host` below: a level pad moving in NED
// (drift, heave, yaw), a vehicle that flies the setpoint with an ideal
// velocity-tracking autopilot (or is held still), and the host's sensors at
// their rates: vehicle state 100 Hz, step() 50 Hz, camera 20 fps (ideal tag
// corners of sim::view_sampler.hpp, 50 ms latency), ultrasonic ~33 Hz,
// vessel fix 1 Hz, land detector 100 Hz. Units SI; frames NED / FRD /
// optical (core/frames.hpp).
#include "deckland/landing_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "test_helpers.hpp"
#include "deckland/core/frames.hpp"
#include "deckland/core/static_vector.hpp"
#include "deckland/fsm/landing_fsm.hpp"
#include "deckland/landing_params.hpp"
#include "deckland/sim/random.hpp"
#include "deckland/sim/view_sampler.hpp"
#include "deckland/vision/pad_layout.hpp"
#include "deckland/vision/tag_observation.hpp"

namespace deckland {
namespace {

using Controller = LandingController<double>;
using Params = LandingParams<double>;
using Obs = TagObservation<double>;
using Frame = StaticVector<Obs, 32>;
using Sp = Setpoint<double>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

const PadLayout<double>& pad() {
  static const PadLayout<double> p = reference_pad<double>();
  return p;
}

Span<Obs> span_of(const Frame& f) { return Span<Obs>(f.data(), f.size()); }

bool valid_state(LandingState s) { return static_cast<std::size_t>(s) < kLandingStateCount; }
bool valid_status(Status s) { return static_cast<int>(s) <= static_cast<int>(Status::InvalidLayout); }

// position and yaw finite; feed-forward finite or NaN (= none), never Inf
bool setpoint_finite(const Sp& sp) {
  if (!sp.position_ned.allFinite() || !std::isfinite(sp.yaw_rad)) return false;
  for (int i = 0; i < 3; ++i) {
    if (std::isinf(sp.velocity_ff_ned(i)) || std::isinf(sp.acceleration_ff_ned(i))) return false;
  }
  return true;
}

VehicleState<double> level_state(double t, const Vec3<double>& p, double yaw = 0.0) {
  VehicleState<double> s;
  s.t = t;
  s.p_world_m = p;
  s.v_world_mps.setZero();
  s.world_q_body = Quat<double>(rotation_z<double>(yaw));
  s.a_world_mps2.setZero();
  return s;
}

// The tags a level camera sees of a pad at the world origin (platform = world
// here, heading north) from a body at `p_body` (NED) with heading `yaw`.
Frame tags_seen_from(const Vec3<double>& p_body, double yaw, sim::Rng& rng, const Params& params = Params()) {
  const Transform3<double> world_T_body = make_transform<double>(rotation_z<double>(yaw), p_body);
  const Transform3<double> camera_T_platform = inverse<double>(world_T_body * params.body_T_camera);
  Frame f;
  const Status s = sim::ideal_observations(pad(), params.camera, camera_T_platform, 0.2, rng, f, 12.0);
  EXPECT_EQ(s, Status::Ok);
  return f;
}

// ============================================================ the host

/// The pad's motion in the world: drift, one heave sinusoid, a steady yaw rate; the deck stays level.
struct DeckMotion {
  Vec3<double> p0_ned = Vec3<double>::Zero();
  Vec2<double> v_xy_mps = Vec2<double>::Zero();
  double heave_amp_m = 0.0;
  double heave_period_s = 6.0;
  double heave_phase_rad = 0.0;
  double yaw0_rad = 0.0;
  double yaw_rate_radps = 0.0;
  double sway_amp_m = 0.0;  ///< horizontal wave motion: this along NED x, 0.6 of it along y (phase +1 rad)
  double sway_period_s = 6.0;
  double fall_from_s = kInf;  ///< from this time on the deck also falls (NED down) at fall_mps: off the wave
  double fall_mps = 0.0;
  double heave_stop_s = kInf;  ///< from this time on the heave stops: the deck holds the height it had then

  [[nodiscard]] Vec3<double> position(double t) const {
    const double w = 2.0 * kPi<double> / heave_period_s, ws = 2.0 * kPi<double> / sway_period_s;
    const double th = std::min(t, heave_stop_s);
    return p0_ned + Vec3<double>(v_xy_mps.x() * t + sway_amp_m * std::sin(ws * t),
                                 v_xy_mps.y() * t + 0.6 * sway_amp_m * std::sin(ws * t + 1.0),
                                 heave_amp_m * std::sin(w * th + heave_phase_rad) +
                                     (t > fall_from_s ? fall_mps * (t - fall_from_s) : 0.0));
  }
  [[nodiscard]] Vec3<double> velocity(double t) const {
    const double w = 2.0 * kPi<double> / heave_period_s, ws = 2.0 * kPi<double> / sway_period_s;
    const double heave_v = t > heave_stop_s ? 0.0 : heave_amp_m * w * std::cos(w * t + heave_phase_rad);
    return Vec3<double>(v_xy_mps.x() + sway_amp_m * ws * std::cos(ws * t),
                        v_xy_mps.y() + 0.6 * sway_amp_m * ws * std::cos(ws * t + 1.0),
                        heave_v + (t > fall_from_s ? fall_mps : 0.0));
  }
  [[nodiscard]] double yaw(double t) const { return wrap_angle(yaw0_rad + yaw_rate_radps * t); }
  [[nodiscard]] Transform3<double> world_T_platform(double t) const {
    return make_transform<double>(rotation_z<double>(yaw(t)), position(t));
  }
};

/// A transition as the host saw it happen (state before and after a step).
struct Seen {
  double t;
  LandingState from, to;
};

/// A host and its little world, stepped at 100 Hz (see the file comment).
/// Copyable: the property tests start random sequences from copies.
class Host {
 public:
  Host(const Params& params, const DeckMotion& deck_motion, std::uint64_t seed)
      : c(pad(), params), deck(deck_motion), rng(seed) {}

  Controller c;
  DeckMotion deck;
  sim::Rng rng;
  // the vehicle's truth
  Vec3<double> p = Vec3<double>(0.0, 0.0, -6.0);
  Vec3<double> v = Vec3<double>::Zero();
  double yaw = 0.3;
  // what the host does
  bool follow = true;        ///< fly the setpoint (else the vehicle holds still)
  bool camera_on = true;     ///< frames are delivered
  bool pad_visible = true;   ///< frames hold the tags the camera sees (else they are empty)
  bool range_on = true;
  bool fix_on = true;
  bool contact_override = false;  ///< the land detector reports contact whatever happens
  std::size_t max_tags = 13;
  /// NED m: the next frame captured shows the pad this far from where it is (a wrong pose), then 0 again
  Vec3<double> shift_next_frame_m = Vec3<double>::Zero();
  bool drop_next_frame = false;  ///< the next frame captured is lost (its noise drawn all the same)
  Vec3<double> fix_bias = Vec3<double>(1.0, -0.5, 0.3);
  double max_speed_xy_mps = 3.0, max_speed_z_mps = 1.5;
  /// NED m/s added to the vehicle's motion, which its autopilot does not counter but through the
  /// position error: a gust its position loop has not caught up with
  Vec3<double> gust_mps = Vec3<double>::Zero();
  // bookkeeping
  long k = 0;  ///< 100 Hz ticks
  Sp sp{};
  bool touching = false;
  double t_vision = -kInf;  ///< exposure of the last accepted frame
  std::vector<Seen> seen;
  int bad_setpoints = 0;

  [[nodiscard]] double t() const { return 0.01 * static_cast<double>(k); }
  [[nodiscard]] double gear_height_m() const { return deck.position(t()).z() - (p.z() + kGear); }

  void tick() {
    ++k;
    const double t_now = t();
    const double dt = 0.01;
    fly(t_now, dt);
    VehicleState<double> s = level_state(t_now, p, yaw);
    s.v_world_mps = v;
    s.a_world_mps2 = (v - v_prev_) / dt;
    v_prev_ = v;
    EXPECT_EQ(c.push_vehicle_state(s), Status::Ok);
    if (range_on && k % 3 == 0) {
      const double noise = rng.normal(0.0, 0.003);
      const double r = deck.position(t_now).z() - (p.z() + kSensor) + noise;
      if (r > 0.0 && r < 6.0) static_cast<void>(c.push_range(t_now, r));
    }
    if (camera_on && k % 5 == 0) capture(t_now);
    deliver(t_now);
    if (fix_on && k % 100 == 0) {
      const Status fs = c.push_vessel_fix(t_now, deck.position(t_now) + fix_bias);
      EXPECT_EQ(fs, Status::Ok);
    }
    EXPECT_EQ(c.push_land_detector(t_now, touching || contact_override), Status::Ok);
    if (k % 2 == 0) {
      const LandingState before = c.state();
      sp = c.step(t_now);
      if (!setpoint_finite(sp) || sp.state != c.state()) ++bad_setpoints;
      if (sp.motors_off && sp.state != LandingState::Landing && sp.state != LandingState::Landed) ++bad_setpoints;
      if (c.state() != before) seen.push_back({t_now, before, c.state()});
      ++steps_;
    }
  }
  void run(double seconds) {
    const long n = static_cast<long>(std::lround(seconds / 0.01));
    for (long i = 0; i < n; ++i) tick();
  }
  /// Ticks until `pred()` holds after a step, at most `max_s`. True when it did.
  template <typename Pred>
  bool run_until(Pred&& pred, double max_s) {
    const long n = static_cast<long>(std::lround(max_s / 0.01));
    for (long i = 0; i < n; ++i) {
      const long before = steps_;
      tick();
      if (steps_ != before && pred()) return true;
    }
    return false;
  }
  bool run_until_state(LandingState s, double max_s) {
    return run_until([&] { return c.state() == s; }, max_s);
  }
  /// The camera's view of the pad now (NED body at p with heading yaw, level).
  [[nodiscard]] Transform3<double> camera_T_platform(double t_now,
                                                   const Vec3<double>& shift_m = Vec3<double>::Zero()) const {
    const Transform3<double> world_T_body = make_transform<double>(rotation_z<double>(yaw), p);
    return inverse<double>(world_T_body * c.params().body_T_camera) *
           make_transform<double>(Mat3<double>::Identity(), shift_m) * deck.world_T_platform(t_now);
  }

  static constexpr double kGear = 0.15;    ///< gear bottom below the body origin (the default mounting)
  static constexpr double kSensor = 0.05;  ///< ultrasonic below the body origin

  /// Moves the vehicle for dt: an ideal velocity-tracking autopilot,
  /// v = feed-forward + K (setpoint - p), clamped; free fall with the motors off; resting on the deck.
  void fly(double t_now, double dt) {
    if (follow && sp.valid) {
      if (sp.motors_off) {
        v.x() *= 0.98;
        v.y() *= 0.98;
        v.z() += 9.81 * dt;
      } else {
        Vec3<double> vd = sp.position_ned - p;
        vd.head<2>() *= 1.5;
        for (int i = 0; i < 3; ++i) {
          if (std::isfinite(sp.velocity_ff_ned(i))) vd(i) += sp.velocity_ff_ned(i);
        }
        const double n = vd.head<2>().norm();
        if (n > max_speed_xy_mps) vd.head<2>() *= max_speed_xy_mps / n;
        vd.z() = std::clamp(vd.z(), -max_speed_z_mps, max_speed_z_mps);
        v = vd;
      }
      yaw = sp.yaw_rad;
    } else {
      v.setZero();
    }
    p += dt * (v + gust_mps);
    const Vec3<double> d = deck.position(t_now);
    const bool over_deck = (p.head<2>() - d.head<2>()).norm() < 1.5;
    touching = over_deck && p.z() + kGear >= d.z();
    if (touching) {
      p.z() = d.z() - kGear;
      v = deck.velocity(t_now);
    }
  }

 private:
  struct Pending {
    long release_k = 0;
    double t_exposure = 0.0;
    Frame obs;
  };

  void capture(double t_now) {
    Pending f;
    f.release_k = k + 5;  // 50 ms latency
    f.t_exposure = t_now;
    if (pad_visible) {
      static_cast<void>(sim::ideal_observations(pad(), c.params().camera, camera_T_platform(t_now, shift_next_frame_m),
                                                0.2, rng, f.obs, 12.0));
      shift_next_frame_m.setZero();
      while (f.obs.size() > max_tags) f.obs.pop_back();
    }
    if (drop_next_frame) {
      drop_next_frame = false;
      return;
    }
    if (n_pending_ < pending_.size()) pending_[n_pending_++] = f;
  }
  void deliver(double /*t_now*/) {
    while (n_pending_ > 0 && pending_[0].release_k <= k) {
      const Status s = c.push_tags(pending_[0].t_exposure, span_of(pending_[0].obs));
      if (s == Status::Ok) t_vision = pending_[0].t_exposure;
      for (std::size_t i = 1; i < n_pending_; ++i) pending_[i - 1] = pending_[i];
      --n_pending_;
    }
  }

  Vec3<double> v_prev_ = Vec3<double>::Zero();
  std::array<Pending, 4> pending_{};
  std::size_t n_pending_ = 0;
  long steps_ = 0;
};

std::string event_string(const LandingEvent& e) {
  char buf[96];
  describe_reason(e, buf, sizeof(buf));
  char line[200];
  std::snprintf(line, sizeof(line), "t=%.2f %s -> %s (%s)", e.t, to_string(e.from), to_string(e.to), buf);
  return line;
}

std::string events_string(const Controller& c) {
  std::string s;
  for (std::size_t i = 0; i < c.events().size(); ++i) s += event_string(c.events()[i]) + "\n";
  return s;
}

/// The events ring holds exactly the transitions the host saw, each with a reason.
void expect_events_match(const Host& h) {
  const auto& ev = h.c.events();
  ASSERT_EQ(ev.dropped(), 0u);
  ASSERT_EQ(ev.size(), h.seen.size()) << events_string(h.c);
  for (std::size_t i = 0; i < ev.size(); ++i) {
    EXPECT_DOUBLE_EQ(ev[i].t, h.seen[i].t) << i;
    EXPECT_EQ(ev[i].from, h.seen[i].from) << i;
    EXPECT_EQ(ev[i].to, h.seen[i].to) << i;
    EXPECT_TRUE(fsm::has_row(kLandingTable, ev[i].from, ev[i].reason)) << event_string(ev[i]);
  }
}

/// The first event from -> to, or nullptr.
const LandingEvent* find_event(const Controller& c, LandingState from, LandingState to) {
  for (std::size_t i = 0; i < c.events().size(); ++i) {
    if (c.events()[i].from == from && c.events()[i].to == to) return &c.events()[i];
  }
  return nullptr;
}

std::string waiting(const Controller& c) {
  char buf[512];
  return c.waiting_for(buf, sizeof(buf));
}


// ============================================================ input API

/// A controller fed level vehicle states at 100 Hz from t0 to t1 (inclusive) at p.
void feed_states(Controller& c, double t0, double t1, const Vec3<double>& p, double yaw = 0.3) {
  const long n = std::lround((t1 - t0) / 0.01);
  for (long i = 0; i <= n; ++i) {
    ASSERT_EQ(c.push_vehicle_state(level_state(t0 + 0.01 * static_cast<double>(i), p, yaw)), Status::Ok);
  }
}

TEST(LandingControllerInput, StepBeforeAnyVehicleStateIsNotValid) {
  // GIVEN a fresh controller
  const auto c = std::make_unique<Controller>(pad());
  ASSERT_EQ(c->config_status(), Status::Ok);
  // WHEN it steps before any vehicle state
  const Sp sp = c->step(1.0);
  // THEN the setpoint must not be flown, but is finite
  EXPECT_FALSE(sp.valid);
  EXPECT_EQ(sp.status, Status::NotInitialized);
  EXPECT_TRUE(setpoint_finite(sp));
  EXPECT_FALSE(sp.motors_off);
  EXPECT_EQ(sp.state, LandingState::Rendezvous);
  EXPECT_EQ(c->state(), LandingState::Rendezvous);
  EXPECT_TRUE(c->events().empty());
  // AND a non-finite time is refused
  const Sp sp_nan = c->step(kNaN);
  EXPECT_FALSE(sp_nan.valid);
  EXPECT_EQ(sp_nan.status, Status::TimeNonFinite);
  EXPECT_TRUE(setpoint_finite(sp_nan));
  EXPECT_EQ(c->step(kInf).status, Status::TimeNonFinite);
}

TEST(LandingControllerInput, VehicleStateGoodAndBad) {
  // GIVEN a controller with one good vehicle state, hovering at 5 m
  const auto c = std::make_unique<Controller>(pad());
  const Vec3<double> p(2.0, -1.0, -5.0);
  ASSERT_EQ(c->push_vehicle_state(level_state(1.0, p)), Status::Ok);
  Sp sp = c->step(1.0);
  ASSERT_TRUE(sp.valid);
  EXPECT_EQ(sp.status, Status::Ok);
  EXPECT_TRUE(test::matrices_near(sp.position_ned, p, 0.0));  // Rendezvous without a vessel fix: hold
  // WHEN bad states arrive THEN each answers its Status and is not used
  struct Case {
    const char* what;
    VehicleState<double> s;
    Status expected;
  };
  std::vector<Case> cases;
  auto add = [&](const char* what, auto&& mutate, Status expected) {
    VehicleState<double> s = level_state(1.5, Vec3<double>(50.0, 50.0, -50.0));
    mutate(s);
    cases.push_back({what, s, expected});
  };
  add("NaN position", [](VehicleState<double>& s) { s.p_world_m.y() = kNaN; }, Status::NonFinite);
  add("Inf position", [](VehicleState<double>& s) { s.p_world_m.z() = -kInf; }, Status::NonFinite);
  add("NaN velocity", [](VehicleState<double>& s) { s.v_world_mps.x() = kNaN; }, Status::NonFinite);
  add("Inf velocity", [](VehicleState<double>& s) { s.v_world_mps.z() = kInf; }, Status::NonFinite);
  add("NaN quaternion", [](VehicleState<double>& s) { s.world_q_body.x() = kNaN; }, Status::NonFinite);
  add("quaternion of norm 2", [](VehicleState<double>& s) { s.world_q_body = Quat<double>(2.0, 0.0, 0.0, 0.0); },
      Status::InvalidRotation);
  add("zero quaternion", [](VehicleState<double>& s) { s.world_q_body = Quat<double>(0.0, 0.0, 0.0, 0.0); },
      Status::InvalidRotation);
  add("quaternion of norm 0.9", [](VehicleState<double>& s) { s.world_q_body = Quat<double>(0.9, 0.0, 0.0, 0.0); },
      Status::InvalidRotation);
  add("NaN stamp", [](VehicleState<double>& s) { s.t = kNaN; }, Status::TimeNonFinite);
  add("Inf stamp", [](VehicleState<double>& s) { s.t = kInf; }, Status::TimeNonFinite);
  add("repeated stamp", [](VehicleState<double>& s) { s.t = 1.0; }, Status::TimeRepeated);
  add("out-of-order stamp", [](VehicleState<double>& s) { s.t = 0.5; }, Status::TimeOutOfOrder);
  double t = 1.0;
  for (const Case& k : cases) {
    EXPECT_EQ(c->push_vehicle_state(k.s), k.expected) << k.what;
    t += 0.01;
    sp = c->step(t);
    EXPECT_TRUE(sp.valid) << k.what;
    EXPECT_TRUE(setpoint_finite(sp)) << k.what;
    EXPECT_TRUE(test::matrices_near(sp.position_ned, p, 0.0)) << k.what << ": a refused state moved the setpoint";
  }
  // AND good states with an unknown (NaN) acceleration or a slightly denormalised quaternion are accepted
  VehicleState<double> s = level_state(1.2, p);
  s.a_world_mps2 = Vec3<double>(kNaN, 0.0, kInf);
  EXPECT_EQ(c->push_vehicle_state(s), Status::Ok);
  s.t = 1.21;
  s.world_q_body.coeffs() *= 1.005;
  EXPECT_EQ(c->push_vehicle_state(s), Status::Ok);
  sp = c->step(1.21);
  EXPECT_TRUE(setpoint_finite(sp));
  EXPECT_EQ(sp.status, Status::Ok);
}

TEST(LandingControllerInput, StepTimeBackwardsReturnsThePreviousSetpoint) {
  // GIVEN a controller flying to a vessel fix (the setpoint is not the vehicle position)
  const auto c = std::make_unique<Controller>(pad());
  feed_states(*c, 0.0, 2.0, Vec3<double>(30.0, 0.0, -6.0));
  ASSERT_EQ(c->push_vessel_fix(1.0, Vec3<double>(0.0, 0.0, 0.0)), Status::Ok);
  const Sp sp1 = c->step(1.5);
  ASSERT_TRUE(sp1.valid);
  ASSERT_EQ(sp1.status, Status::Ok);
  // WHEN time goes backwards, or is not finite
  for (const double t_bad : {1.4, 0.0, -1e9, kNaN, -kInf}) {
    const Sp sp2 = c->step(t_bad);
    // THEN the step is refused and the previous setpoint returned
    EXPECT_EQ(sp2.status, std::isfinite(t_bad) ? Status::TimeOutOfOrder : Status::TimeNonFinite) << t_bad;
    EXPECT_TRUE(sp2.valid);
    EXPECT_TRUE(test::matrices_near(sp2.position_ned, sp1.position_ned, 0.0)) << t_bad;
    EXPECT_EQ(sp2.yaw_rad, sp1.yaw_rad);
    EXPECT_EQ(sp2.motors_off, sp1.motors_off);
    EXPECT_EQ(sp2.state, sp1.state);
  }
  EXPECT_TRUE(c->events().empty());
  // AND the same time again is a zero-length step; a later one goes on
  EXPECT_EQ(c->step(1.5).status, Status::Ok);
  EXPECT_EQ(c->step(1.52).status, Status::Ok);
  // AND a step far beyond the newest vehicle state flies on that (stale) state: TimeTooOld, still finite
  const Sp sp3 = c->step(10.0);
  EXPECT_EQ(sp3.status, Status::TimeTooOld);
  EXPECT_TRUE(sp3.valid);
  EXPECT_TRUE(setpoint_finite(sp3));
}

TEST(LandingControllerInput, TagFramesGoodAndBad) {
  const Vec3<double> p(0.2, -0.1, -3.0);
  const double yaw = 0.3;
  sim::Rng rng(7);
  const Frame good = tags_seen_from(p, yaw, rng);
  ASSERT_GE(good.size(), 4u);
  // GIVEN a controller without any vehicle state: a frame cannot be placed
  const auto c = std::make_unique<Controller>(pad());
  EXPECT_EQ(c->push_tags(0.5, span_of(good)), Status::NotInitialized);
  // GIVEN vehicle states from 0 to 1 s
  feed_states(*c, 0.0, 1.0, p, yaw);
  double t_step = 1.0;
  std::vector<std::pair<std::string, Status>> results;
  auto check = [&](const std::string& what, Status got, Status expected) {
    EXPECT_EQ(got, expected) << what << ": " << to_string(got);
    t_step += 0.001;
    const Sp sp = c->step(t_step);
    EXPECT_TRUE(sp.valid) << what;
    EXPECT_TRUE(setpoint_finite(sp)) << what;
  };
  // WHEN frames arrive with bad stamps THEN they are refused before fusion
  check("image older than max_image_age_s", c->push_tags(0.4, span_of(good)), Status::TimeTooOld);
  check("stamp in the future", c->push_tags(1.2, span_of(good)), Status::TimeInFuture);
  check("NaN stamp", c->push_tags(kNaN, span_of(good)), Status::TimeNonFinite);
  check("Inf stamp", c->push_tags(kInf, span_of(good)), Status::TimeNonFinite);
  // WHEN a good frame arrives THEN it is fused with several tags
  check("good frame", c->push_tags(0.95, span_of(good)), Status::Ok);
  EXPECT_GE(c->last_fusion().n_used, 4);
  EXPECT_TRUE(std::isfinite(c->telemetry().last_pad_measurement_t));
  check("repeated stamp", c->push_tags(0.95, span_of(good)), Status::TimeRepeated);
  check("out-of-order stamp", c->push_tags(0.90, span_of(good)), Status::TimeOutOfOrder);
  double t_exp = 0.95;
  auto next = [&] { return t_exp += 0.001; };
  // WHEN a frame's content is bad THEN the fusion's status comes back
  check("empty frame", c->push_tags(next(), Span<Obs>()), Status::EmptyInput);
  Frame f;
  f.clear();
  Obs unknown = good[0];
  unknown.id = 99;
  ASSERT_TRUE(f.push_back(unknown));
  check("unknown id", c->push_tags(next(), span_of(f)), Status::UnknownTagId);
  f.clear();
  ASSERT_TRUE(f.push_back(good[0]));
  ASSERT_TRUE(f.push_back(good[0]));
  check("the same id twice", c->push_tags(next(), span_of(f)), Status::DuplicateTagId);
  f.clear();
  Obs nan_corner = good[0];
  nan_corner.corners_px[2].x() = kNaN;
  ASSERT_TRUE(f.push_back(nan_corner));
  check("NaN corner", c->push_tags(next(), span_of(f)), Status::NonFinite);
  f.clear();
  Obs inf_corner = good[0];
  inf_corner.corners_px[1].y() = kInf;
  ASSERT_TRUE(f.push_back(inf_corner));
  check("Inf corner", c->push_tags(next(), span_of(f)), Status::NonFinite);
  f.clear();
  Obs point = good[0];
  for (auto& q : point.corners_px) q = Vec2<double>(320.0, 240.0);
  ASSERT_TRUE(f.push_back(point));
  check("corners on one point", c->push_tags(next(), span_of(f)), Status::ZeroArea);
  f.clear();
  Obs mirrored = good[0];
  std::swap(mirrored.corners_px[1], mirrored.corners_px[3]);  // clockwise: seen from behind
  ASSERT_TRUE(f.push_back(mirrored));
  check("clockwise corners", c->push_tags(next(), span_of(f)), Status::DegenerateGeometry);
  // WHEN a frame mixes good tags with unknown and duplicated ids THEN the good ones are used
  f = good;
  ASSERT_TRUE(f.push_back(unknown));
  ASSERT_TRUE(f.push_back(good[1]));  // good[1]'s id now twice
  check("good tags with an unknown and a duplicate", c->push_tags(next(), span_of(f)), Status::Ok);
  const auto& fr = c->last_fusion();
  EXPECT_EQ(fr.n_used, static_cast<int>(good.size()) - 1);
  EXPECT_FALSE(fr.used(99));
  EXPECT_FALSE(fr.used(good[1].id));
  // AND every bad frame counted as a frame without the pad
  EXPECT_EQ(c->snapshot().frames_seen, 1);
}

TEST(LandingControllerInput, TagFrameOlderThanTheVehicleHistory) {
  const Vec3<double> p(0.0, 0.0, -3.0);
  sim::Rng rng(8);
  const Frame good = tags_seen_from(p, 0.3, rng);
  // GIVEN vehicle states only from 0.90 s to 1.00 s
  for (const bool latency_compensation : {true, false}) {
    Params params;
    params.latency_compensation = latency_compensation;
    const auto c = std::make_unique<Controller>(pad(), params);
    feed_states(*c, 0.9, 1.0, p);
    // WHEN an image exposed at 0.85 s arrives (younger than max_image_age_s, older than the history)
    const Status s = c->push_tags(0.85, span_of(good));
    // THEN with latency compensation it cannot be placed; the paper's method uses the newest state
    EXPECT_EQ(s, latency_compensation ? Status::TimeTooOld : Status::Ok);
    const Sp sp = c->step(1.0);
    EXPECT_TRUE(setpoint_finite(sp));
  }
}

TEST(LandingControllerInput, FusedPadPoseGoodAndBad) {
  const Vec3<double> p(0.0, 0.0, -3.0);
  const auto c = std::make_unique<Controller>(pad());
  const Transform3<double> world_T_body = make_transform<double>(rotation_z<double>(0.3), p);
  const Transform3<double> camera_T_platform = inverse<double>(world_T_body * c->params().body_T_camera);
  const Mat6<double> cov = 1e-4 * Mat6<double>::Identity();
  // GIVEN no vehicle state THEN a pose cannot be placed
  EXPECT_EQ(c->push_pad_pose(0.5, camera_T_platform, cov), Status::NotInitialized);
  feed_states(*c, 0.0, 1.0, p);
  // WHEN good and bad poses arrive THEN each answers its Status
  EXPECT_EQ(c->push_pad_pose(0.90, camera_T_platform, cov, 5), Status::Ok);
  EXPECT_EQ(c->push_pad_pose(0.90, camera_T_platform, cov), Status::TimeRepeated);
  EXPECT_EQ(c->push_pad_pose(0.85, camera_T_platform, cov), Status::TimeOutOfOrder);
  EXPECT_EQ(c->push_pad_pose(kNaN, camera_T_platform, cov), Status::TimeNonFinite);
  EXPECT_EQ(c->push_pad_pose(1.3, camera_T_platform, cov), Status::TimeInFuture);
  Transform3<double> nan_pose = camera_T_platform;
  nan_pose.translation().x() = kNaN;
  EXPECT_EQ(c->push_pad_pose(0.91, nan_pose, cov), Status::NonFinite);
  Mat6<double> inf_cov = cov;
  inf_cov(3, 3) = kInf;
  EXPECT_EQ(c->push_pad_pose(0.92, camera_T_platform, inf_cov), Status::NonFinite);
  Transform3<double> scaled = camera_T_platform;
  scaled.linear() *= 1.1;  // not a rotation
  EXPECT_EQ(c->push_pad_pose(0.93, scaled, cov), Status::InvalidRotation);
  EXPECT_EQ(c->push_pad_pose(0.94, camera_T_platform, cov, 5), Status::Ok);
  const Sp sp = c->step(1.0);
  EXPECT_TRUE(sp.valid);
  EXPECT_TRUE(setpoint_finite(sp));
  EXPECT_EQ(c->telemetry().tags_used, 5);
  // the pad is where the pose says: under the vehicle at the origin
  EXPECT_NEAR(c->telemetry().pad_xy_m.norm(), 0.0, 1e-6);
}

TEST(LandingControllerInput, RangeGoodAndBad) {
  const auto c = std::make_unique<Controller>(pad());
  // GIVEN no vehicle state THEN a reading cannot be used (no attitude)
  EXPECT_EQ(c->push_range(0.5, 1.0), Status::NotInitialized);
  // GIVEN a level vehicle 1 m above the deck, states from 0 to 1 s
  feed_states(*c, 0.0, 1.0, Vec3<double>(0.0, 0.0, -1.15));
  double t_step = 1.0;
  auto check = [&](const char* what, Status got, Status expected) {
    EXPECT_EQ(got, expected) << what << ": " << to_string(got);
    t_step += 0.001;
    const Sp sp = c->step(t_step);
    EXPECT_TRUE(setpoint_finite(sp)) << what;
  };
  check("good reading", c->push_range(0.50, 1.1), Status::Ok);
  check("NaN stamp", c->push_range(kNaN, 1.1), Status::TimeNonFinite);
  check("Inf stamp", c->push_range(-kInf, 1.1), Status::TimeNonFinite);
  check("NaN range", c->push_range(0.51, kNaN), Status::NonFinite);
  check("Inf range", c->push_range(0.52, kInf), Status::NonFinite);
  check("negative range", c->push_range(0.53, -0.5), Status::InvalidArgument);
  check("in the dead zone", c->push_range(0.54, 0.1), Status::InDeadZone);
  check("beyond the maximum range", c->push_range(0.55, 9.0), Status::OutOfRange);
  check("good reading", c->push_range(0.56, 1.1), Status::Ok);
  check("repeated stamp", c->push_range(0.56, 1.1), Status::TimeRepeated);
  check("out-of-order stamp", c->push_range(0.50, 1.1), Status::TimeOutOfOrder);
  check("stamp in the future", c->push_range(1.5, 1.1), Status::TimeInFuture);
  check("older than the vehicle history", c->push_range(-1.0, 1.1), Status::TimeTooOld);
  // WHEN the vehicle is tilted 30 deg THEN the reading is dropped
  VehicleState<double> tilted = level_state(1.01, Vec3<double>(0.0, 0.0, -1.15));
  tilted.world_q_body = Quat<double>(rotation_from_euler(0.52, 0.0, 0.3));
  ASSERT_EQ(c->push_vehicle_state(tilted), Status::Ok);
  check("tilted 30 deg", c->push_range(1.01, 1.2), Status::TiltTooLarge);
}

TEST(LandingControllerInput, VesselFixGoodAndBad) {
  const auto c = std::make_unique<Controller>(pad());
  feed_states(*c, 0.0, 1.0, Vec3<double>(20.0, 5.0, -6.0));
  // WHEN a good fix arrives THEN Rendezvous flies to it, rendezvous_height_m above its down
  const Vec3<double> fix(-3.0, 4.0, -0.5);
  EXPECT_EQ(c->push_vessel_fix(0.5, fix), Status::Ok);
  Sp sp = c->step(0.6);
  ASSERT_TRUE(sp.valid);
  const Params& p = c->params();
  EXPECT_NEAR(sp.position_ned.x(), fix.x(), 1e-12);
  EXPECT_NEAR(sp.position_ned.y(), fix.y(), 1e-12);
  EXPECT_NEAR(sp.position_ned.z(), fix.z() - p.rendezvous_height_m - p.gear_bottom_z_body_m, 1e-12);
  EXPECT_NEAR(c->snapshot().vessel_distance_m, (Vec2<double>(20.0, 5.0) - fix.head<2>()).norm(), 1e-12);
  // WHEN bad fixes arrive THEN they are refused and the setpoint does not move
  const Vec3<double> far(1e3, 1e3, 0.0);
  EXPECT_EQ(c->push_vessel_fix(kNaN, far), Status::TimeNonFinite);
  EXPECT_EQ(c->push_vessel_fix(kInf, far), Status::TimeNonFinite);
  EXPECT_EQ(c->push_vessel_fix(0.7, Vec3<double>(kNaN, 0.0, 0.0)), Status::NonFinite);
  EXPECT_EQ(c->push_vessel_fix(0.7, Vec3<double>(0.0, -kInf, 0.0)), Status::NonFinite);
  EXPECT_EQ(c->push_vessel_fix(0.5, far), Status::TimeRepeated);
  EXPECT_EQ(c->push_vessel_fix(0.4, far), Status::TimeOutOfOrder);
  sp = c->step(0.7);
  EXPECT_TRUE(setpoint_finite(sp));
  EXPECT_NEAR(sp.position_ned.x(), fix.x(), 1e-12);
  EXPECT_NEAR(sp.position_ned.y(), fix.y(), 1e-12);
}

TEST(LandingControllerInput, LandDetectorGoodAndBad) {
  // GIVEN a vehicle standing on the deck (gear at NED down 0) and a deck height hint, so that its
  // own height estimate (0 m) agrees with a contact: a contact only counts when it does
  Params params;
  params.deck_z_hint_m = 0.0;
  const auto c = std::make_unique<Controller>(pad(), params);
  feed_states(*c, 0.0, 2.0, Vec3<double>(0.0, 0.0, -0.15));
  EXPECT_EQ(c->push_land_detector(kNaN, true), Status::TimeNonFinite);
  EXPECT_EQ(c->push_land_detector(kInf, true), Status::TimeNonFinite);
  // WHEN contact is reported THEN the snapshot sees it and times it
  EXPECT_EQ(c->push_land_detector(1.0, true), Status::Ok);
  EXPECT_TRUE(setpoint_finite(c->step(1.0)));
  EXPECT_TRUE(c->snapshot().contact);
  EXPECT_EQ(c->push_land_detector(1.3, true), Status::Ok);
  EXPECT_TRUE(setpoint_finite(c->step(1.3)));
  EXPECT_TRUE(c->snapshot().contact);
  EXPECT_NEAR(c->snapshot().contact_s, 0.3, 1e-9);
  // WHEN an older message arrives THEN it is refused
  EXPECT_EQ(c->push_land_detector(1.2, false), Status::TimeOutOfOrder);
  EXPECT_TRUE(setpoint_finite(c->step(1.35)));
  EXPECT_TRUE(c->snapshot().contact);
  // WHEN the detector goes silent for longer than land_detector_timeout_s THEN contact is dropped
  EXPECT_TRUE(setpoint_finite(c->step(1.3 + c->params().land_detector_timeout_s + 0.05)));
  EXPECT_FALSE(c->snapshot().contact);
  EXPECT_FALSE(c->telemetry().contact_reported);
  // WHEN the same contact is reported without any height estimate (no hint, no range, no vision)
  // THEN it is reported but not counted: nothing confirms the vehicle is down
  const auto blind = std::make_unique<Controller>(pad());
  feed_states(*blind, 0.0, 2.0, Vec3<double>(0.0, 0.0, -0.15));
  EXPECT_EQ(blind->push_land_detector(1.0, true), Status::Ok);
  EXPECT_TRUE(setpoint_finite(blind->step(1.0)));
  EXPECT_TRUE(blind->telemetry().contact_reported);
  EXPECT_FALSE(blind->snapshot().contact);
}

TEST(LandingControllerConfig, InvalidParamsNameTheField) {
  struct Case {
    const char* expected;
    void (*mutate)(Params&);
  };
  const Case cases[] = {
      {"fsm.vision_stale_s", [](Params& p) { p.fsm.vision_stale_s = -1.0; }},
      {"fsm.max_retries", [](Params& p) { p.fsm.max_retries = -1; }},
      {"heave.gate_nis", [](Params& p) { p.heave.gate_nis = kNaN; }},
      {"hold_height_m", [](Params& p) { p.hold_height_m = 2.0; }},
      {"body_T_camera", [](Params& p) { p.body_T_camera.linear() *= 2.0; }},
  };
  for (const Case& k : cases) {
    // GIVEN params with one bad field
    Params params;
    k.mutate(params);
    const auto c = std::make_unique<Controller>(pad(), params);
    // THEN the controller says so and names the field
    EXPECT_EQ(c->config_status(), Status::InvalidParams) << k.expected;
    EXPECT_FALSE(c->params_error().ok());
    char buf[64];
    EXPECT_STREQ(c->params_error().format(buf, sizeof(buf)), k.expected);
    // AND every input is refused and step() does not produce a setpoint to fly
    EXPECT_EQ(c->push_vehicle_state(level_state(1.0, Vec3<double>(0, 0, -5))), Status::InvalidParams);
    EXPECT_EQ(c->push_tags(1.0, Span<Obs>()), Status::InvalidParams);
    EXPECT_EQ(c->push_pad_pose(1.0, Transform3<double>::Identity(), Mat6<double>::Identity()), Status::InvalidParams);
    EXPECT_EQ(c->push_range(1.0, 1.0), Status::InvalidParams);
    EXPECT_EQ(c->push_vessel_fix(1.0, Vec3<double>::Zero()), Status::InvalidParams);
    EXPECT_EQ(c->push_land_detector(1.0, true), Status::InvalidParams);
    const Sp sp = c->step(1.0);
    EXPECT_EQ(sp.status, Status::InvalidParams);
    EXPECT_FALSE(sp.valid);
    EXPECT_FALSE(sp.motors_off);
    EXPECT_TRUE(setpoint_finite(sp));
  }
  // GIVEN the defaults and the paper's preset THEN the configuration is fine
  for (const Params& params : {Params(), Params::paper()}) {
    const auto c = std::make_unique<Controller>(pad(), params);
    EXPECT_EQ(c->config_status(), Status::Ok);
    EXPECT_TRUE(c->params_error().ok());
    char buf[16];
    EXPECT_STREQ(c->params_error().format(buf, sizeof(buf)), "ok");
  }
  // GIVEN an empty pad layout THEN InvalidLayout
  const auto c = std::make_unique<Controller>(PadLayout<double>());
  EXPECT_EQ(c->config_status(), Status::InvalidLayout);
  EXPECT_EQ(c->push_vehicle_state(level_state(1.0, Vec3<double>(0, 0, -5))), Status::InvalidLayout);
  EXPECT_TRUE(setpoint_finite(c->step(1.0)));
}

// ============================================================ no allocation

TEST(LandingControllerAlloc, SteadyStateAllocatesNothing) {
  // GIVEN a controller hovering 1.05 m above the pad (camera at 1.1 m: all 13 tags in view)
  const auto c = std::make_unique<Controller>(pad());
  const Vec3<double> p(0.0, 0.0, -1.2);
  sim::Rng rng(3);
  const Transform3<double> world_T_body = make_transform<double>(rotation_z<double>(0.0), p);
  const Transform3<double> camera_T_platform = inverse<double>(world_T_body * c->params().body_T_camera);
  Frame frame;
  ASSERT_EQ(sim::ideal_observations(pad(), c->params().camera, camera_T_platform, 0.2, rng, frame, 8.0), Status::Ok);
  ASSERT_EQ(frame.size(), 13u);
  long k = 0;
  std::size_t fused = 0;
  auto tick = [&] {
    ++k;
    const double t = 0.01 * static_cast<double>(k);
    VehicleState<double> s = level_state(t, p, 0.0);
    static_cast<void>(c->push_vehicle_state(s));
    if (k % 5 == 0) fused += c->push_tags(t - 0.05, span_of(frame)) == Status::Ok ? 1 : 0;
    if (k % 3 == 0) static_cast<void>(c->push_range(t, 1.15));
    if (k % 100 == 0) static_cast<void>(c->push_vessel_fix(t, Vec3<double>(0.5, 0.5, 0.0)));
    static_cast<void>(c->push_land_detector(t, false));
    if (k % 2 == 0) {
      EXPECT_TRUE(setpoint_finite(c->step(t)));
    }
  };
  // WHEN it has warmed up for 3 s
  for (int i = 0; i < 300; ++i) tick();
  ASSERT_GT(fused, 50u);
  ASSERT_EQ(c->last_fusion().n_used, 13);
  // THEN one more second of every input and step allocates nothing
  std::size_t allocations = 0;
  {
    test::NoAllocScope guard;
    for (int i = 0; i < 100; ++i) tick();
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(c->last_fusion().n_used, 13);
}


// ============================================================ scenarios

/// A host over a still pad heading `yaw0` (the world origin), the vehicle `height` above it, offset (dx, dy).
Host host_above_pad(double dx, double dy, double height, std::uint64_t seed, const Params& params = Params(),
                    double deck_yaw = 0.4) {
  DeckMotion deck;
  deck.yaw0_rad = deck_yaw;
  Host h(params, deck, seed);
  h.p = Vec3<double>(dx, dy, -(height + Host::kGear));
  return h;
}

TEST(LandingControllerScenario, RendezvousThenInitializationThenSearchingWithoutThePad) {
  // GIVEN a vehicle 27 m from the vessel at 8 m, the pad not visible (covered)
  Host h = host_above_pad(25.0, -10.0, 8.0, 11);
  h.pad_visible = false;
  EXPECT_NE(waiting(h.c).find("near vessel -> Initialization"), std::string::npos) << waiting(h.c);
  // WHEN it flies to the vessel's GNSS fix
  ASSERT_TRUE(h.run_until_state(LandingState::Initialization, 30.0)) << events_string(h.c);
  // THEN Rendezvous ends near the vessel, with that reason
  const LandingEvent* e = find_event(h.c, LandingState::Rendezvous, LandingState::Initialization);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->reason, LandingGuard::NearVessel);
  EXPECT_LE(e->value, h.c.params().fsm.rendezvous_radius_m);
  EXPECT_EQ(waiting(h.c),
            "pad not found -> Searching; vision stale -> Hovering; placed in front of the pad -> Tracking; "
            "time-out -> Searching");
  // WHEN no pad is seen for init_wait_s
  const double t_init = e->t;
  ASSERT_TRUE(h.run_until_state(LandingState::Searching, 10.0)) << events_string(h.c);
  // THEN the search starts, for want of the pad
  e = find_event(h.c, LandingState::Initialization, LandingState::Searching);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->reason, LandingGuard::PadNotFound);
  EXPECT_GT(e->t - t_init, h.c.params().fsm.init_wait_s);
  EXPECT_LE(e->t - t_init, h.c.params().fsm.init_wait_s + 0.021);
  EXPECT_EQ(waiting(h.c), "pad seen -> Initialization; search exhausted -> Aborted; time-out -> Aborted");
  // AND the search circles at the search height (above the fix's down: no deck hint, no vision yet)
  h.run(3.0);
  EXPECT_EQ(h.c.state(), LandingState::Searching);
  const double z_search = h.fix_bias.z() - h.c.params().fsm.search_height_m - h.c.params().gear_bottom_z_body_m;
  EXPECT_NEAR(h.sp.position_ned.z(), z_search, 1e-6);
  // WHEN the pad becomes visible THEN Searching hands over to Initialization
  h.pad_visible = true;
  ASSERT_TRUE(h.run_until_state(LandingState::Initialization, 10.0)) << events_string(h.c);
  EXPECT_EQ(h.c.events().newest().reason, LandingGuard::PadSeen);
  EXPECT_GE(h.c.events().newest().value, 1.0);  // tags seen
  expect_events_match(h);
  EXPECT_EQ(h.bad_setpoints, 0);
  EXPECT_EQ(h.c.retries(), 0);
}

TEST(LandingControllerScenario, PadSeenThenPlacementThenTracking) {
  // GIVEN a vehicle 6 m above the pad (heading 0.4 rad), 2 m off its centre
  Host h = host_above_pad(2.0, 1.0, 6.0, 12);
  // WHEN the camera sees the pad in frames_to_see frames
  ASSERT_TRUE(h.run_until_state(LandingState::Initialization, 2.0)) << events_string(h.c);
  // THEN Rendezvous is skipped: the pad is seen
  const LandingEvent* e = find_event(h.c, LandingState::Rendezvous, LandingState::Initialization);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->reason, LandingGuard::PadSeen);
  EXPECT_GE(e->value, 3.0);  // several big tags from 6 m
  EXPECT_GE(h.c.snapshot().frames_seen, h.c.params().fsm.frames_to_see);
  // WHEN the vehicle flies the placement setpoint (Eqs. 10-11: R in front of the pad, along the bow)
  ASSERT_TRUE(h.run_until_state(LandingState::Tracking, 15.0)) << events_string(h.c);
  // THEN it is placed within tolerance for placement_hold_s, then Tracking starts
  e = find_event(h.c, LandingState::Initialization, LandingState::Tracking);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->reason, LandingGuard::Placed);
  EXPECT_LE(e->value, h.c.params().fsm.placement_tolerance_m);
  const Vec2<double> place = h.c.params().placement.distance_m * bow_direction_ned<double>(h.deck.yaw0_rad);
  EXPECT_LT((h.p.head<2>() - place).norm(), h.c.params().fsm.placement_tolerance_m + 0.05);
  // the snapshot is the one the row was taken on (still Initialization): placed_ is set on entering
  // Tracking, so the next step's snapshot shows it
  EXPECT_GE(h.c.snapshot().time_placed_s, h.c.params().fsm.placement_hold_s);
  EXPECT_EQ(h.c.snapshot().state, LandingState::Initialization);
  EXPECT_FALSE(h.c.snapshot().placed);
  h.run(0.02);  // one step
  ASSERT_EQ(h.c.state(), LandingState::Tracking);
  EXPECT_EQ(h.c.snapshot().state, LandingState::Tracking);
  EXPECT_TRUE(h.c.snapshot().placed);
  EXPECT_NE(waiting(h.c).find("low, centred, heave healthy -> Compensation"), std::string::npos);
  // AND Tracking flies toward the pad centre
  h.run(2.0);
  EXPECT_LT(h.p.head<2>().norm(), 0.5);
  expect_events_match(h);
  EXPECT_EQ(h.bad_setpoints, 0);
}

/// A host in Tracking, 6 m above the pad (the camera held still from there).
Host host_in_tracking(std::uint64_t seed, const Params& params = Params()) {
  Host h = host_above_pad(1.5, 0.5, 6.0, seed, params);
  EXPECT_TRUE(h.run_until_state(LandingState::Tracking, 15.0)) << events_string(h.c);
  return h;
}

TEST(LandingControllerScenario, VisionOlderThanOneSecondHoversThenTrackingResumes) {
  // GIVEN a vehicle in Tracking, held high (above ascend_below_height_m)
  Host h = host_in_tracking(13);
  h.follow = false;
  // WHEN the camera stops delivering frames
  h.camera_on = false;
  const double t_vision = h.t_vision;
  ASSERT_TRUE(h.run_until_state(LandingState::Hovering, 3.0)) << events_string(h.c);
  // THEN Hovering starts at the first step at which the vision is older than vision_stale_s,
  // counted from the last frame actually delivered (the frames in flight when the camera stopped,
  // 50 ms of latency, still arrive: h.t_vision moves past the t_vision noted at the switch-off)
  const LandingEvent& e = h.c.events().newest();
  EXPECT_EQ(e.from, LandingState::Tracking);
  EXPECT_EQ(e.reason, LandingGuard::VisionStale);
  const double stale = h.c.params().fsm.vision_stale_s;
  EXPECT_GE(h.t_vision, t_vision);
  EXPECT_LE(h.t_vision, t_vision + 0.06);
  EXPECT_GT(e.t - h.t_vision, stale);
  EXPECT_LE(e.t - h.t_vision, stale + 0.021);
  EXPECT_NEAR(e.value, e.t - h.t_vision, 1e-9);
  EXPECT_EQ(waiting(h.c),
            "vision back, placed -> Tracking; vision back, not placed -> Initialization; time-out -> Searching");
  // AND the setpoint holds its position (the pad is still): it moves only with the pad's mean
  // velocity estimate (LandingParams::max_pad_follow_s), a few mm/s of tracking noise here
  const Vec3<double> hold = h.sp.position_ned;
  h.run(1.0);
  EXPECT_EQ(h.c.state(), LandingState::Hovering);
  EXPECT_TRUE(test::matrices_near(h.sp.position_ned, hold, 0.01));
  // WHEN the camera comes back THEN Tracking resumes (placement was done)
  h.camera_on = true;
  ASSERT_TRUE(h.run_until_state(LandingState::Tracking, 1.0)) << events_string(h.c);
  EXPECT_EQ(h.c.events().newest().reason, LandingGuard::VisionBackPlaced);
  EXPECT_GE(h.c.events().newest().value, 1.0);
  expect_events_match(h);
  EXPECT_EQ(h.bad_setpoints, 0);
  EXPECT_EQ(h.c.retries(), 0);
}

TEST(LandingControllerScenario, APadLostFromViewIsFollowedOnItsSway) {
  // GIVEN a pad drifting at 5 cm/s and swaying 0.3 m (6 s period), tracked for 30 s by a vehicle
  // held still 6 m above it
  const auto coast_error = [](bool sway_prediction, bool& sway_used) {
    Params params;
    params.sway_prediction = sway_prediction;
    Host h = host_above_pad(1.5, 0.5, 6.0, 16, params);
    h.deck.v_xy_mps = Vec2<double>(0.0, 0.05);
    h.deck.sway_amp_m = 0.3;
    EXPECT_TRUE(h.run_until_state(LandingState::Tracking, 15.0)) << events_string(h.c);
    h.follow = false;
    h.run(30.0);
    EXPECT_EQ(h.c.state(), LandingState::Tracking);
    EXPECT_EQ(h.c.telemetry().sway_predictor_healthy, sway_prediction);
    // WHEN the camera stops delivering frames for 2.5 s
    h.camera_on = false;
    const double t_off = h.t();
    double worst = 0.0;
    sway_used = false;
    while (h.t() < t_off + 2.5) {
      h.run(0.02);
      const double age = h.t() - h.t_vision;
      if (age < 1.0) continue;  // past max_pad_extrapolation_s and the blend
      const Vec2<double> truth = h.deck.position(h.t()).head<2>();
      const Vec2<double> est = h.c.telemetry().pad_xy_m;
      EXPECT_TRUE(est.allFinite());
      worst = std::max(worst, (est - truth).norm());
      sway_used = sway_used || h.c.telemetry().sway_coasting;
    }
    EXPECT_EQ(h.bad_setpoints, 0);
    return worst;
  };
  bool used_on = false, used_off = true;
  const double on = coast_error(true, used_on);
  const double off = coast_error(false, used_off);
  std::printf("  coasting pad error 1-2.5 s after the last frame: sway model %.3f m, mean velocity %.3f m\n", on, off);
  // THEN the wave model of the sway keeps the coasting pad estimate within 0.1 m of the pad from 1 s to
  // 2.5 s after the last frame, where the mean velocity alone (sway_prediction off) is off by more than twice that
  EXPECT_TRUE(used_on);
  EXPECT_FALSE(used_off);
  EXPECT_LT(on, 0.1) << "off: " << off;
  EXPECT_GT(off, 2.0 * on) << "on: " << on;
}

TEST(LandingControllerScenario, AWrongPoseTheTrackRetractsLeavesNoTraceInTheSwayModels) {
  // GIVEN a pad drifting at 5 cm/s and swaying 0.1 m (6 s period), tracked for 30 s by a vehicle held
  // still 1 m above it (the sway models healthy), and a twin host from then on
  const auto coast_after = [](double shift_m, std::uint32_t& retractions) {
    Host h = host_above_pad(0.2, 0.1, 1.0, 16);
    h.deck.v_xy_mps = Vec2<double>(0.0, 0.05);
    h.deck.sway_amp_m = 0.1;
    EXPECT_TRUE(h.run_until_state(LandingState::Tracking, 15.0)) << events_string(h.c);
    h.follow = false;
    h.run(30.0);
    EXPECT_TRUE(h.c.telemetry().sway_predictor_healthy);
    const std::uint32_t before = h.c.pad_tracker().retractions();
    // WHEN three frames are missed and the next shows the pad shift_m off (0: the twin loses that frame),
    // then the camera works for 0.55 s and stops for 2.5 s
    h.camera_on = false;
    h.run(0.15);
    h.camera_on = true;
    if (shift_m > 0.0) h.shift_next_frame_m = Vec3<double>(shift_m, 0.0, 0.0);
    else h.drop_next_frame = true;
    h.run(0.55);
    retractions = h.c.pad_tracker().retractions() - before;
    h.camera_on = false;
    std::vector<Vec2<double>> coast;
    const double t_off = h.t();
    while (h.t() < t_off + 2.5) {
      h.run(0.02);
      if (h.t() - h.t_vision >= 1.0 && h.c.telemetry().sway_coasting) coast.push_back(h.c.telemetry().pad_xy_m);
    }
    EXPECT_EQ(h.bad_setpoints, 0);
    return coast;
  };
  std::uint32_t retracted = 0, twin_retracted = 0;
  const std::vector<Vec2<double>> wrong = coast_after(0.2, retracted);
  const std::vector<Vec2<double>> twin = coast_after(0.0, twin_retracted);
  // THEN the pose 0.2 m off is retracted by the true one after it, and the coast on the sway models
  // 1-2.5 s after the last frame is the twin's that never saw it, within 2.5 cm: what is left is the
  // pad's mean velocity, which took the wrong track's velocity for a few steps (measured 1.2 cm; 5.5 cm
  // when the sway models kept the wrong position in their history)
  EXPECT_EQ(retracted, 1u);
  EXPECT_EQ(twin_retracted, 0u);
  ASSERT_GT(twin.size(), 40u);
  ASSERT_EQ(wrong.size(), twin.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < twin.size(); ++i) worst = std::max(worst, (wrong[i] - twin[i]).norm());
  std::printf("  coast after a retracted wrong pose, farthest from the twin's: %.4f m\n", worst);
  EXPECT_LT(worst, 0.025);
}

/// A pad swaying 0.3 m along x and 0.18 m along y with a 4 s period (0.74 m/s^2 of acceleration at its
/// peak), tracked for 10 s by a vehicle held still 6 m above it.
Host host_tracking_a_swaying_pad(const Params& params) {
  Host h = host_above_pad(1.5, 0.5, 6.0, 16, params);
  h.deck.sway_amp_m = 0.3;
  h.deck.sway_period_s = 4.0;
  EXPECT_TRUE(h.run_until_state(LandingState::Tracking, 15.0)) << events_string(h.c);
  h.follow = false;
  h.run(10.0);
  return h;
}

TEST(LandingControllerScenario, TheAccelerationFedForwardFollowsTheSwayWithoutLag) {
  // GIVEN a pad swaying 0.3 m along x and 0.18 m along y with a 4 s period (0.74 m/s^2 of acceleration
  // at its peak), tracked by a vehicle held still 6 m above it
  const auto ff_error = [](double feedforward_accel_sd, double& rms_truth) {
    Params params;
    params.feedforward_accel_sd_mps2 = feedforward_accel_sd;
    Host h = host_tracking_a_swaying_pad(params);
    // WHEN the setpoints of the next 20 s are compared with the pad's true acceleration
    const double ws = 2.0 * kPi<double> / h.deck.sway_period_s;
    double sq = 0.0, sq_truth = 0.0;
    int n = 0, off_track = 0, not_finite = 0;
    const double t_end = h.t() + 20.0;
    while (h.t() < t_end) {
      h.run(0.02);
      const double t = h.t();
      const Vec2<double> a_true(-ws * ws * h.deck.sway_amp_m * std::sin(ws * t),
                                -ws * ws * 0.6 * h.deck.sway_amp_m * std::sin(ws * t + 1.0));
      const Vec2<double> a_ff = h.sp.acceleration_ff_ned.head<2>();
      if (h.c.state() != LandingState::Tracking) ++off_track;
      if (!a_ff.allFinite()) ++not_finite;
      sq += (a_ff - a_true).squaredNorm();
      sq_truth += a_true.squaredNorm();
      ++n;
      // the telemetry says which track it came from
      EXPECT_EQ(h.c.telemetry().feedforward_track, feedforward_accel_sd > 0.0) << "t " << t;
      if (h.c.telemetry().feedforward_track != (feedforward_accel_sd > 0.0)) break;
    }
    EXPECT_EQ(off_track, 0);
    EXPECT_EQ(not_finite, 0);
    EXPECT_EQ(h.bad_setpoints, 0);
    rms_truth = std::sqrt(sq_truth / n);
    return std::sqrt(sq / n);
  };
  double truth = 0.0;
  const double agile = ff_error(Params().feedforward_accel_sd_mps2, truth);
  const double main_track = ff_error(0.0, truth);
  std::printf("  acceleration fed forward, rms error: feed-forward track %.3f, main track %.3f m/s^2 (truth %.3f)\n", agile,
              main_track, truth);
  // THEN the feed-forward track's acceleration is closer to the truth than the main track's (measured:
  // 0.26 against 0.38 m/s^2 of the true 0.61 rms with the default 10 m/s^2, 0.30 with 3; from 6 m the
  // frames are noisy)
  EXPECT_LT(agile, 0.9 * main_track);
  EXPECT_LT(agile, 0.6 * truth);
}

TEST(LandingControllerScenario, TheAccelerationFedForwardIsScaledForTheAutopilotsDTerm) {
  // GIVEN the same swaying pad tracked twice from 6 m by a vehicle held still (so both flights get the
  // same inputs), with the autopilot's velocity D gain unset (the default) and with PX4's 0.2
  Params plain;
  ASSERT_EQ(plain.autopilot_xy_vel_d_acc, 0.0);
  Params with_d = plain;
  with_d.autopilot_xy_vel_d_acc = 0.2;
  Host a = host_tracking_a_swaying_pad(plain);
  Host b = host_tracking_a_swaying_pad(with_d);
  // WHEN both run on for 10 s
  int compared = 0;
  double largest = 0.0;
  for (int i = 0; i < 500; ++i) {
    a.run(0.02);
    b.run(0.02);
    ASSERT_EQ(a.c.state(), LandingState::Tracking);
    ASSERT_EQ(b.c.state(), LandingState::Tracking);
    const Vec2<double> aa = a.sp.acceleration_ff_ned.head<2>(), ab = b.sp.acceleration_ff_ned.head<2>();
    ASSERT_TRUE(aa.allFinite() && ab.allFinite()) << a.t();
    // THEN every acceleration fed forward is the pad's times 1.2, and nothing else differs
    EXPECT_LT((ab - 1.2 * aa).norm(), 1e-12 * (1.0 + aa.norm())) << a.t();
    EXPECT_EQ(a.sp.position_ned, b.sp.position_ned) << a.t();
    EXPECT_EQ(a.sp.velocity_ff_ned.head<2>(), b.sp.velocity_ff_ned.head<2>()) << a.t();
    largest = std::max(largest, aa.norm());
    ++compared;
  }
  EXPECT_EQ(compared, 500);
  EXPECT_GT(largest, 0.3);  // the sway's acceleration is there to scale (0.74 m/s^2 at its peak)
}

TEST(LandingControllerScenario, WhereTheCoastStartsTheVelocityFedForwardHasNoStep) {
  // GIVEN a swaying pad (0.47 m/s of sway speed along x at its peak) tracked from 6 m
  Host h = host_tracking_a_swaying_pad(Params());
  ASSERT_EQ(h.c.state(), LandingState::Tracking);
  // WHEN the camera stops delivering frames as the pad passes through its sway's fastest point
  ASSERT_TRUE(h.run_until([&] { return h.deck.velocity(h.t()).x() > 0.45; }, h.deck.sway_period_s + 0.1));
  h.camera_on = false;
  const double t_off = h.t();
  const double t_coast = t_off + h.c.params().max_pad_extrapolation_s;
  // THEN through the track's extrapolation and into the coast (max_pad_extrapolation_s on), the velocity
  // fed forward changes between 20-ms ticks by less than 0.05 m/s: the pad's own sway changes it by up to
  // 0.74 m/s^2 x 0.02 s = 0.015 m/s, the coast's decay of the track's velocity about the mean drift by
  // dv (1 - exp(-0.02 s / coast_decay_s)) on its first tick, 0.62 x 0.049 = 0.03 m/s measured here (a
  // coast_decay_s under ~0.25 s would fail this); before 2026-12-22 the coast stepped by all of dv,
  // 0.62 m/s. And the vehicle is still tracking
  double worst_step = 0.0, worst_step_t = 0.0;
  bool coasted = false;
  Vec2<double> v_prev = h.sp.velocity_ff_ned.head<2>();
  ASSERT_TRUE(v_prev.allFinite());
  while (h.t() < t_coast + 0.35) {
    h.run(0.02);
    ASSERT_EQ(h.c.state(), LandingState::Tracking) << "t " << h.t() - t_off;
    const Vec2<double> v = h.sp.velocity_ff_ned.head<2>();
    ASSERT_TRUE(v.allFinite()) << "t " << h.t() - t_off;
    if ((v - v_prev).norm() > worst_step) {
      worst_step = (v - v_prev).norm();
      worst_step_t = h.t() - t_off;
    }
    v_prev = v;
    coasted = coasted || h.t() > h.c.telemetry().last_pad_measurement_t + h.c.params().max_pad_extrapolation_s;
  }
  std::printf("  largest tick-to-tick change of the velocity fed forward: %.3f m/s at %.2f s after the last frame\n",
              worst_step, worst_step_t);
  EXPECT_TRUE(coasted);
  EXPECT_LT(worst_step, 0.05) << "at " << worst_step_t << " s";
  EXPECT_EQ(h.bad_setpoints, 0);
}

TEST(LandingControllerScenario, AfterATrackRestartTheFeedForwardTrackWaitsItsCorrelationTime) {
  // GIVEN a swaying pad tracked from 6 m, the acceleration fed forward from the feed-forward track
  Host h = host_tracking_a_swaying_pad(Params());
  ASSERT_EQ(h.c.state(), LandingState::Tracking);
  ASSERT_TRUE(h.c.telemetry().feedforward_track);
  // WHEN the pad appears 1 m away at once (the host's position estimate jumped): the main track refuses
  // the frames, then restarts on them keeping its velocity
  const Vec2<double> before = h.c.telemetry().pad_xy_m;
  h.deck.p0_ned.x() += 1.0;
  ASSERT_TRUE(h.run_until([&] { return (h.c.telemetry().pad_xy_m - before).norm() > 0.6; }, 2.0))
      << events_string(h.c);
  const double t_restart = h.c.telemetry().last_pad_measurement_t;
  // THEN for feedforward_accel_tau_s of frames the main track's acceleration is fed forward (the new
  // track starts from rest: its first estimates are its noise), though the velocity is fed forward
  // again within that time; then the feed-forward track's is
  const double tau = h.c.params().feedforward_accel_tau_s;
  bool ff_track_early = false, velocity_ff_early = false;
  while (h.t() < t_restart + tau + 1.0) {
    h.run(0.02);
    if (h.c.telemetry().last_pad_measurement_t >= t_restart + tau - 0.01) break;
    ff_track_early = ff_track_early || h.c.telemetry().feedforward_track;
    velocity_ff_early = velocity_ff_early || h.sp.velocity_ff_ned.head<2>().norm() > 0.05;
    EXPECT_TRUE(h.sp.acceleration_ff_ned.head<2>().allFinite());
  }
  EXPECT_FALSE(ff_track_early);
  EXPECT_TRUE(velocity_ff_early);
  EXPECT_TRUE(h.run_until([&] { return h.c.telemetry().feedforward_track; }, 0.3));
  EXPECT_EQ(h.bad_setpoints, 0);
}

TEST(LandingControllerScenario, HoveringTooLongGoesToSearching) {
  // GIVEN a vehicle hovering after the vision was lost
  Host h = host_in_tracking(14);
  h.follow = false;
  h.camera_on = false;
  ASSERT_TRUE(h.run_until_state(LandingState::Hovering, 3.0));
  const double t_hover = h.c.events().newest().t;
  // WHEN the vision does not come back
  ASSERT_TRUE(h.run_until_state(LandingState::Searching, 10.0)) << events_string(h.c);
  // THEN hovering_timeout_s later the search starts: no stall
  const LandingEvent& e = h.c.events().newest();
  EXPECT_EQ(e.from, LandingState::Hovering);
  EXPECT_EQ(e.reason, LandingGuard::Timeout);
  EXPECT_GT(e.t - t_hover, h.c.params().fsm.hovering_timeout_s);
  EXPECT_LE(e.t - t_hover, h.c.params().fsm.hovering_timeout_s + 0.021);
  expect_events_match(h);
  EXPECT_EQ(h.bad_setpoints, 0);
}

TEST(LandingControllerScenario, AVesselFixThatComesOnlyDuringTheSearchMovesItWithTheVessel) {
  // GIVEN a vessel 3.6 km from the host's NED origin whose GNSS is silent, a vehicle that found its pad
  // and then lost it long enough to search
  Host h = host_above_pad(1.5, 0.5, 6.0, 21);
  const Vec3<double> far(3000.0, -2000.0, 0.0);
  h.deck.p0_ned = far;
  h.p += far;
  h.fix_on = false;
  ASSERT_TRUE(h.run_until_state(LandingState::Tracking, 15.0)) << events_string(h.c);
  h.follow = false;
  h.camera_on = false;
  ASSERT_TRUE(h.run_until_state(LandingState::Searching, 15.0)) << events_string(h.c);
  h.follow = true;
  h.run(1.0);
  ASSERT_EQ(h.c.state(), LandingState::Searching);
  // WHEN the vessel's first fix arrives during the search
  Vec3<double> before = h.sp.position_ned;
  double worst_jump = 0.0;
  h.fix_on = true;
  for (int i = 0; i < 150; ++i) {  // 3 s, steps every 20 ms
    h.run(0.02);
    worst_jump = std::max(worst_jump, (h.sp.position_ned - before).head<2>().norm());
    before = h.sp.position_ned;
  }
  // THEN the search goes on from where it was (the setpoint moves at the search's speed, 2 m/s: under
  // 0.1 m per step), instead of jumping by the vessel's distance from the origin
  EXPECT_EQ(h.c.state(), LandingState::Searching) << events_string(h.c);
  EXPECT_LT(worst_jump, 0.1);
  EXPECT_LT((h.sp.position_ned.head<2>() - far.head<2>()).norm(), 30.0);
  EXPECT_EQ(h.bad_setpoints, 0);
}

TEST(LandingControllerScenario, EmptyFramesLowDownAscend) {
  // GIVEN a vehicle tracking below ascend_below_height_m
  Host h = host_in_tracking(15);
  ASSERT_TRUE(h.run_until([&] { return h.c.snapshot().height_m < 2.5; }, 15.0));
  ASSERT_TRUE(h.c.state() == LandingState::Tracking || h.c.state() == LandingState::Descending)
      << events_string(h.c);
  const LandingState from = h.c.state();
  // WHEN frames keep coming but without the pad (frames_missed of them)
  h.pad_visible = false;
  ASSERT_TRUE(h.run_until_state(LandingState::Ascending, 2.0)) << events_string(h.c);
  // THEN it climbs to look for it (0.1 m steps): LostLow; not a retry
  const LandingEvent& e = h.c.events().newest();
  EXPECT_EQ(e.from, from);
  EXPECT_EQ(e.reason, LandingGuard::LostLow);
  EXPECT_GE(h.c.snapshot().frames_missed, h.c.params().fsm.frames_missed);
  EXPECT_EQ(h.c.retries(), 0);
  const double z0 = h.sp.position_ned.z();
  h.run(1.0);
  EXPECT_LT(h.sp.position_ned.z(), z0 - 0.3);  // climbing (NED up is -z)
  // WHEN the pad is back THEN Tracking again
  h.pad_visible = true;
  ASSERT_TRUE(h.run_until_state(LandingState::Tracking, 2.0)) << events_string(h.c);
  EXPECT_EQ(h.c.events().newest().reason, LandingGuard::PadSeen);
  expect_events_match(h);
  EXPECT_EQ(h.bad_setpoints, 0);
}

/// Runs a host from Tracking to Compensation.
void reach_compensation(Host& h) {
  ASSERT_TRUE(h.run_until_state(LandingState::Compensation, 30.0)) << events_string(h.c);
  const LandingEvent& e = h.c.events().newest();
  EXPECT_EQ(e.reason, LandingGuard::ReadyToCompensate);
  EXPECT_LT(e.value, h.c.params().fsm.compensation_height_m);
  EXPECT_TRUE(h.c.snapshot().heave_healthy);
  EXPECT_LE(h.c.snapshot().horizontal_error_m, h.c.params().fsm.compensation_radius_m);
}

TEST(LandingControllerScenario, PadLostInCompensationRetriesThenAborts) {
  // GIVEN one retry allowed, a vehicle that reached Compensation
  Params params;
  params.fsm.max_retries = 1;
  Host h = host_in_tracking(16, params);
  reach_compensation(h);
  EXPECT_EQ(waiting(h.c),
            "touchdown ready -> Landing; pad lost, no retries left -> Aborted; pad lost -> Ascending; "
            "time-out, no retries left -> Aborted; time-out -> Ascending");
  // WHEN the vision is lost for longer than compensation_coast_s
  h.camera_on = false;
  const double t_vision = h.t_vision;
  ASSERT_TRUE(h.run_until_state(LandingState::Ascending, params.fsm.compensation_coast_s + 1.0)) << events_string(h.c);
  // THEN it climbs away: a retry, counted
  LandingEvent e = h.c.events().newest();
  EXPECT_EQ(e.from, LandingState::Compensation);
  EXPECT_EQ(e.reason, LandingGuard::PadLost);
  // PadLost holds on vision lost for compensation_coast_s OR on a heave filter unhealthy (or
  // off-centre) for lost_debounce_s (off_centre_timeout_s). Meanwhile the vehicle backs off. Above
  // the ultrasonic's trusted range (0.75 m) the heave filter leans on vision and turns unhealthy
  // without it. So the row is taken no later than at compensation_coast_s, with its guard holding.
  // (t_vision: the last frame actually delivered, frames in flight at the switch-off included.)
  const LandingSnapshot& snap = h.c.snapshot();
  EXPECT_LE(e.t - h.t_vision, params.fsm.compensation_coast_s + 0.021);
  EXPECT_GE(h.t_vision, t_vision);
  EXPECT_TRUE(snap.vision_age_s > params.fsm.compensation_coast_s || snap.heave_unhealthy_s > params.fsm.lost_debounce_s ||
              snap.off_centre_s > params.fsm.off_centre_timeout_s)
      << "vision age " << snap.vision_age_s << ", heave unhealthy " << snap.heave_unhealthy_s;
  EXPECT_TRUE(guard_holds(LandingGuard::PadLost, snap, params.fsm));
  EXPECT_EQ(h.c.retries(), 1);
  EXPECT_EQ(h.c.snapshot().retries, 0);  // the snapshot that took the row: no retry used yet
  // WHEN the pad is seen again THEN it tracks and compensates again
  h.camera_on = true;
  ASSERT_TRUE(h.run_until_state(LandingState::Tracking, 2.0)) << events_string(h.c);
  EXPECT_EQ(h.c.events().newest().reason, LandingGuard::PadSeen);
  reach_compensation(h);
  EXPECT_EQ(h.c.retries(), 1);
  // WHEN the pad is lost again, with no retry left, the vehicle holding where it is (so that it
  // does not simply finish the descent on the ultrasonic alone within vision_stale_s)
  h.camera_on = false;
  h.follow = false;
  ASSERT_TRUE(h.run_until_state(LandingState::Aborted, params.fsm.compensation_coast_s + 1.0)) << events_string(h.c);
  h.follow = true;
  // THEN it aborts: holds abort_height_m above the last known pad position, and says so
  e = h.c.events().newest();
  EXPECT_EQ(e.from, LandingState::Compensation);
  EXPECT_EQ(e.reason, LandingGuard::PadLostNoRetriesLeft);
  EXPECT_EQ(h.c.retries(), 1);
  EXPECT_EQ(waiting(h.c), "nothing: Aborted is terminal");
  h.run(6.0);
  EXPECT_EQ(h.c.state(), LandingState::Aborted);
  EXPECT_NEAR(h.sp.position_ned.head<2>().norm(), 0.0, 0.15);  // over the pad (the world origin)
  EXPECT_NEAR(h.gear_height_m(), params.abort_height_m, 0.3);
  EXPECT_FALSE(h.sp.motors_off);
  expect_events_match(h);
  EXPECT_EQ(h.bad_setpoints, 0);
}

TEST(LandingControllerScenario, ContactInCompensationLandsThenLanded) {
  // GIVEN a vehicle in Compensation, the gear more than 0.5 m over the deck
  {
    Host h = host_in_tracking(17);
    reach_compensation(h);
    ASSERT_GT(h.gear_height_m(), 0.5);
    // WHEN the land detector reports contact that the vehicle's own height estimates contradict
    // (above contact_max_height_m, the ultrasonic well out of its dead zone)
    h.contact_override = true;
    // THEN it is not taken as a touchdown: no Landing, motors on
    EXPECT_FALSE(h.run_until_state(LandingState::Landing, 0.3)) << events_string(h.c);
    EXPECT_TRUE(h.c.telemetry().contact_reported);
    EXPECT_FALSE(h.c.telemetry().contact_counted);
    EXPECT_FALSE(h.c.snapshot().contact);
    EXPECT_FALSE(h.sp.motors_off);
    EXPECT_GT(h.c.telemetry().height_m, h.c.params().contact_max_height_m);
  }
  // GIVEN the same, with a host that trusts its land detector up to 2 m (contact_max_height_m)
  Params params;
  params.contact_max_height_m = 2.0;
  Host h = host_in_tracking(17, params);
  reach_compensation(h);
  ASSERT_GT(h.gear_height_m(), 0.5);
  // WHEN the land detector reports contact (an early touch on a rising deck, say)
  h.contact_override = true;
  ASSERT_TRUE(h.run_until_state(LandingState::Landing, 0.1)) << events_string(h.c);
  // THEN Landing: motors cut, the altitude reference far below
  const LandingEvent& e = h.c.events().newest();
  EXPECT_EQ(e.from, LandingState::Compensation);
  EXPECT_EQ(e.reason, LandingGuard::TouchdownReady);
  EXPECT_TRUE(h.c.snapshot().contact);
  EXPECT_TRUE(guard_holds(LandingGuard::TouchdownReady, h.c.snapshot(), h.c.params().fsm));
  EXPECT_TRUE(h.sp.motors_off);
  EXPECT_GT(h.sp.position_ned.z() - h.p.z(), 0.9 * h.c.params().landing_drop_m);
  EXPECT_EQ(waiting(h.c),
            "touchdown confirmed -> Landed; time-out, no retries left -> Aborted; time-out -> Ascending");
  // WHEN contact lasts landed_confirm_s THEN Landed, motors still off
  const double t_landing = e.t;
  ASSERT_TRUE(h.run_until_state(LandingState::Landed, 1.0)) << events_string(h.c);
  EXPECT_EQ(h.c.events().newest().reason, LandingGuard::TouchdownConfirmed);
  EXPECT_GE(h.c.events().newest().t - t_landing, h.c.params().fsm.landed_confirm_s);
  EXPECT_TRUE(h.sp.motors_off);
  h.run(2.0);
  EXPECT_EQ(h.c.state(), LandingState::Landed);
  EXPECT_TRUE(h.sp.motors_off);
  EXPECT_EQ(waiting(h.c), "nothing: Landed is terminal");
  expect_events_match(h);
  EXPECT_EQ(h.bad_setpoints, 0);
  EXPECT_EQ(h.c.retries(), 0);
}

TEST(LandingControllerScenario, FullLandingOnAHeavingDriftingDeck) {
  // GIVEN a deck drifting 0.2 m/s to starboard and heaving +-0.15 m at 7 s, the vehicle 15 m away at 8 m
  DeckMotion deck;
  deck.yaw0_rad = -0.3;
  deck.v_xy_mps = 0.2 * Vec2<double>(std::cos(deck.yaw0_rad + 0.5 * kPi<double>), std::sin(deck.yaw0_rad + 0.5 * kPi<double>));
  deck.heave_amp_m = 0.15;
  deck.heave_period_s = 7.0;
  Host h(Params(), deck, 18);
  h.p = Vec3<double>(-12.0, 9.0, -8.0);
  // WHEN the host runs the whole landing
  ASSERT_TRUE(h.run_until_state(LandingState::Landed, 90.0)) << events_string(h.c);
  // THEN the paper's sequence was flown and nothing else: rendezvous, initialization, tracking (with
  // its descending steps), compensation, landing
  const std::vector<LandingState> expected = {LandingState::Rendezvous,   LandingState::Initialization,
                                              LandingState::Tracking,     LandingState::Compensation,
                                              LandingState::Landing,      LandingState::Landed};
  std::vector<LandingState> flown;
  for (std::size_t i = 0; i < h.c.events().size(); ++i) {
    if (i == 0) flown.push_back(h.c.events()[i].from);
    const LandingState to = h.c.events()[i].to == LandingState::Descending ? LandingState::Tracking : h.c.events()[i].to;
    if (flown.empty() || flown.back() != to) flown.push_back(to);
  }
  EXPECT_EQ(flown, expected) << events_string(h.c);
  const LandingEvent* e = find_event(h.c, LandingState::Compensation, LandingState::Landing);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->reason, LandingGuard::TouchdownReady);
  // AND the vehicle is on the pad
  EXPECT_TRUE(h.touching);
  EXPECT_LT((h.p.head<2>() - h.deck.position(h.t()).head<2>()).norm(), 0.3);
  expect_events_match(h);
  EXPECT_EQ(h.bad_setpoints, 0);
  EXPECT_EQ(h.c.retries(), 0) << events_string(h.c);
}


TEST(LandingControllerScenario, TouchdownOnContactThroughTheRangeSensorsDeadZone) {
  // GIVEN a still deck and the defaults (the ultrasonic blind under 0.1 m of gear height: no
  // measured height ever reaches touchdown_height_m = 0)
  Host h(Params(), DeckMotion{}, 21);
  h.p = Vec3<double>(-2.0, 1.0, -4.0);
  // WHEN the host flies the landing to Landing
  ASSERT_TRUE(h.run_until_state(LandingState::Landing, 120.0)) << events_string(h.c);
  const LandingEvent* e = find_event(h.c, LandingState::Compensation, LandingState::Landing);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->reason, LandingGuard::TouchdownReady);
  // THEN the motors were cut on the land detector's contact, not on a dead-reckoned height
  // (the paper's rule, touchdown_height_measured off, is in tests/fsm)
  EXPECT_TRUE(h.c.snapshot().contact) << "Landing without contact, " << e->value << " m up";
  EXPECT_TRUE(h.touching);
}

TEST(LandingControllerScenario, LosingThePadUnderWayGoesOnWithItsLastVelocity) {
  // GIVEN a deck under way at 2 m/s (bow north), the vehicle tracking it
  DeckMotion deck;
  deck.v_xy_mps = Vec2<double>(2.0, 0.0);
  Host h(Params(), deck, 7);
  h.p = Vec3<double>(-10.0, 2.0, -8.0);
  ASSERT_TRUE(h.run_until_state(LandingState::Tracking, 60.0)) << events_string(h.c);
  h.run(3.0);
  ASSERT_NE(h.c.state(), LandingState::Aborted) << events_string(h.c);
  // WHEN the camera stops delivering for 2 s (past max_pad_extrapolation_s and the 1 s vision limit)
  h.camera_on = false;
  h.run(2.0);
  // THEN the setpoint goes on with the pad: its velocity fed forward, its position near the pad,
  // where holding the last world position would leave the vehicle 2.8 m behind
  const double lag = (h.sp.position_ned.head<2>() - h.deck.position(h.t()).head<2>()).norm();
  EXPECT_LT(lag, 1.0) << to_string(h.c.state());
  ASSERT_TRUE(std::isfinite(h.sp.velocity_ff_ned.x())) << to_string(h.c.state());
  EXPECT_NEAR(h.sp.velocity_ff_ned.x(), 2.0, 0.3);
  EXPECT_EQ(h.bad_setpoints, 0);
}

// ============================================================ properties (issue 4 section 4)

/// Copies of hosts taken along scripted flights: the random sequences start
/// from them, so that they begin in every state of the machine (a random
/// stream from Rendezvous would hardly ever reach Compensation in 60 steps).
std::vector<Host> warm_start_library() {
  std::vector<Host> lib;
  auto capture = [&](Host& h, double seconds, double every_s) {
    const long n = std::lround(seconds / every_s);
    for (long i = 0; i < n; ++i) {
      h.run(every_s);
      lib.push_back(h);
      if (h.c.state() == LandingState::Landed) break;
    }
  };
  Params paper = Params::paper();
  Params no_retry;
  no_retry.fsm.max_retries = 0;
  Params align;
  align.yaw_mode = YawMode::AlignWithVessel;
  align.yaw_offset_rad = 0.5;
  align.fsm.max_retries = 1;
  const Params variants[] = {Params(), paper, no_retry, align};
  std::uint64_t seed = 100;
  for (const Params& params : variants) {
    // a whole landing on a drifting, heaving, yawing deck
    DeckMotion deck;
    deck.yaw0_rad = 0.7;
    deck.yaw_rate_radps = 0.01;
    deck.v_xy_mps = Vec2<double>(0.1, 0.15);
    deck.heave_amp_m = 0.1;
    {
      Host h(params, deck, ++seed);
      h.p = Vec3<double>(8.0, -6.0, -8.0);
      capture(h, 60.0, 0.4);
    }
    // no pad: rendezvous, initialization, searching
    {
      Host h(params, deck, ++seed);
      h.p = Vec3<double>(20.0, 5.0, -9.0);
      h.pad_visible = false;
      capture(h, 14.0, 0.5);
    }
    // hovering (vision stale high up), its time-out, and the search
    {
      Host h(params, DeckMotion{}, ++seed);
      h.p = Vec3<double>(1.5, 0.5, -6.2);
      if (!h.run_until_state(LandingState::Tracking, 15.0)) continue;
      h.follow = false;
      h.camera_on = false;
      capture(h, 7.0, 0.25);
    }
    // pad lost low (empty frames): ascending; then lost in compensation: retries, abort
    {
      Host h(params, deck, ++seed);
      h.p = Vec3<double>(1.5, 0.5, -6.2);
      if (!h.run_until([&] { return h.c.snapshot().height_m < 2.0; }, 25.0)) continue;
      h.pad_visible = false;
      capture(h, 2.0, 0.25);
      h.pad_visible = true;
      if (!h.run_until_state(LandingState::Compensation, 30.0)) continue;
      h.camera_on = false;
      capture(h, 3.0, 0.25);
      h.camera_on = true;
      capture(h, 20.0, 0.5);
    }
    // contact reported early in compensation: landing, landed
    {
      Host h(params, deck, ++seed);
      h.p = Vec3<double>(1.5, 0.5, -6.2);
      if (!h.run_until_state(LandingState::Compensation, 30.0)) continue;
      capture(h, 1.0, 0.1);
      h.contact_override = true;
      capture(h, 1.0, 0.05);
    }
  }
  return lib;
}

/// What the property run saw (to show that it exercised what it checks).
struct PropertyStats {
  long sequences = 0, steps = 0, refused_steps = 0, transitions = 0;
  long landing_entries = 0, landing_by_contact = 0, stale_exits = 0, retry_rows = 0, aborts = 0, resets = 0;
  long tag_frames = 0, tag_frames_ok = 0, pose_frames = 0, pose_frames_ok = 0;
  std::array<long, kLandingStateCount> steps_in{};
  long failures = 0;
  std::string first_failures;
};

/// One random input sequence from a copy of a warm-start host: random vision
/// gaps, NaN, Inf and spikes in every input, random vessel motion, random
/// time steps (some backwards or not finite), checking the properties after every step.
class RandomSequence {
 public:
  RandomSequence(Host& h, std::uint64_t seed, long index, PropertyStats& stats)
      : h_(h), c_(h.c), rng_(seed), index_(index), st_(stats), fsm_(h.c.params().fsm) {}

  void run() {
    ++st_.sequences;
    randomize_world();
    t_ = h_.t();
    // the warm start's own flight pushed a land-detector message at every tick: the newest one is
    // the controller's too (a contact from it may be counted in this sequence)
    if (h_.k > 0) {
      ld_t_ = h_.t();
      ld_contact_ = h_.touching || h_.contact_override;
    }
    t_state_ = t_;
    t_frame_ = t_ - 0.05;
    const long n = 30 + static_cast<long>(rng_.below(31));
    const double u_dt = rng_.uniform();
    const double base_dt = u_dt < 0.6 ? 0.02 : (u_dt < 0.85 ? 0.05 : 0.25);
    const double u_gap = rng_.uniform();
    if (u_gap < 0.5) {
      const double gap_start = rng_.uniform(0.0, 0.5 * static_cast<double>(n) * base_dt);
      const double gap_len = rng_.uniform(0.3, 3.0);
      gap_t0_ = t_ + gap_start;
      gap_t1_ = gap_t0_ + gap_len;
      const double u_kind = rng_.uniform();
      gap_empty_frames_ = u_kind < 0.5;
    }
    const double u_follow = rng_.uniform();
    h_.follow = u_follow < 0.9;
    prev_sp_ = h_.sp;
    for (long i = 0; i < n; ++i) one_step(base_dt);
  }

 private:
  void fail(const char* what) {
    ++st_.failures;
    if (st_.failures <= 10) {
      char buf[400];
      char wait[256];
      std::snprintf(buf, sizeof(buf), "sequence %ld, t=%.3f, state %s: %s (waiting for: %s)\n", index_, t_step_,
                    to_string(c_.state()), what, c_.waiting_for(wait, sizeof(wait)));
      st_.first_failures += buf;
    }
  }

  void randomize_world() {
    const double u = rng_.uniform();
    if (u < 0.5) return;  // keep the deck's motion
    DeckMotion& d = h_.deck;
    const double t_now = h_.t();
    const Vec3<double> here = d.position(t_now);
    const double vx = rng_.uniform(-0.5, 0.5);
    const double vy = rng_.uniform(-0.5, 0.5);
    const double amp = rng_.uniform(0.0, 0.8);
    const double period = rng_.uniform(3.0, 10.0);
    const double phase = rng_.uniform(-kPi<double>, kPi<double>);
    const double yaw_rate = rng_.uniform(-0.1, 0.1);
    d.v_xy_mps = Vec2<double>(vx, vy);
    d.heave_amp_m = amp;
    d.heave_period_s = period;
    d.heave_phase_rad = phase;
    d.p0_ned = Vec3<double>(here.x() - vx * t_now, here.y() - vy * t_now, 0.0);
    d.yaw0_rad = d.yaw(t_now) - yaw_rate * t_now;
    d.yaw_rate_radps = yaw_rate;
  }

  bool in_gap(double t) const { return t >= gap_t0_ && t < gap_t1_; }

  void one_step(double base_dt) {
    const double jitter = rng_.uniform(0.5, 1.5);
    const double dt = base_dt * jitter;
    t_ += dt;
    // the truth: the vehicle flies the last setpoint, with a random push now and then
    h_.fly(t_, dt);
    const double u_push = rng_.uniform();
    if (u_push < 0.05) {
      const double dx = rng_.normal(0.0, 0.3);
      const double dy = rng_.normal(0.0, 0.3);
      h_.p += Vec3<double>(dx, dy, 0.0);
    }
    push_vehicle_state();
    const double u_range = rng_.uniform();
    if (u_range < std::min(1.0, dt * 30.0)) push_range();
    const double u_frame = rng_.uniform();
    if (u_frame < std::min(1.0, dt * 20.0)) push_frame();
    const double u_fix = rng_.uniform();
    if (u_fix < dt * 2.0) push_fix();
    const double u_ld = rng_.uniform();
    if (u_ld < 0.7) push_land_detector();
    const double u_reset = rng_.uniform();
    if (u_reset < 0.0005) {
      c_.reset();
      ++st_.resets;
      h_.t_vision = -kInf;
      ld_t_ = kNaN;
      ld_contact_ = false;
      prev_retries_ = 0;
      prev_sp_ = Sp{};
    }
    step();
  }

  void push_vehicle_state() {
    VehicleState<double> s = level_state(t_, h_.p, h_.yaw);
    s.v_world_mps = h_.v;
    const double ax = rng_.normal(0.0, 0.3);
    const double ay = rng_.normal(0.0, 0.3);
    const double az = rng_.normal(0.0, 0.3);
    s.a_world_mps2 = Vec3<double>(ax, ay, az);
    const double tilt_r = rng_.normal(0.0, 0.05);
    const double tilt_p = rng_.normal(0.0, 0.05);
    s.world_q_body = Quat<double>(rotation_from_euler(tilt_r, tilt_p, h_.yaw));
    const double u = rng_.uniform();
    if (u < 0.03) return;  // a missing state
    if (u < 0.05) s.p_world_m(static_cast<int>(rng_.below(3))) = kNaN;
    else if (u < 0.06) s.v_world_mps(static_cast<int>(rng_.below(3))) = -kInf;
    else if (u < 0.07) s.world_q_body.coeffs() *= 1.5;  // not a rotation
    else if (u < 0.075) s.world_q_body.coeffs().setZero();
    else if (u < 0.08) s.world_q_body.w() = kNaN;
    else if (u < 0.09) s.a_world_mps2.z() = kNaN;  // acceleration unknown: fine
    else if (u < 0.10) s.t = t_state_ - 0.05;      // out of order
    else if (u < 0.11) s.t = t_state_;             // repeated
    else if (u < 0.115) s.t = kNaN;
    else if (u < 0.117) s.t = t_ + 3.0;            // in the future: poisons the history for 3 s
    else if (u < 0.13) {
      const double jump = rng_.uniform(-50.0, 50.0);
      s.p_world_m.x() += jump;                     // a position spike (an EKF reset)
    } else if (u < 0.14) {
      const double jump = rng_.uniform(-20.0, 20.0);
      s.v_world_mps.z() += jump;
    } else if (u < 0.145) {
      s.a_world_mps2.x() = 1e30;
    }
    const Status st = c_.push_vehicle_state(s);
    if (!valid_status(st)) fail("push_vehicle_state: not an enumerator");
    if (st == Status::Ok) t_state_ = s.t;
  }

  void push_range() {
    double t = t_;
    double r = h_.deck.position(t_).z() - (h_.p.z() + Host::kSensor);
    const double noise = rng_.normal(0.0, 0.01);
    r += noise;
    const double u = rng_.uniform();
    if (u < 0.05) return;
    if (u < 0.07) r = kNaN;
    else if (u < 0.08) r = kInf;
    else if (u < 0.10) r = -0.3;
    else if (u < 0.15) r = rng_.uniform(0.0, 8.0);  // a spike
    else if (u < 0.17) t = t_ - 0.1;
    else if (u < 0.18) t = t_ + 1.0;
    else if (u < 0.185) t = kNaN;
    else if (u < 0.19) r = 1e300;
    if (!valid_status(c_.push_range(t, r))) fail("push_range: not an enumerator");
  }

  void push_fix() {
    double t = t_;
    const double nx = rng_.normal(0.0, 2.0);
    const double ny = rng_.normal(0.0, 2.0);
    const double nz = rng_.normal(0.0, 1.0);
    Vec3<double> p = h_.deck.position(t_) + Vec3<double>(nx, ny, nz);
    const double u = rng_.uniform();
    if (u < 0.05) p.y() = kNaN;
    else if (u < 0.08) t = t_ - 2.0;
    else if (u < 0.10) p.x() += 500.0;  // a GNSS jump
    if (!valid_status(c_.push_vessel_fix(t, p))) fail("push_vessel_fix: not an enumerator");
  }

  void push_land_detector() {
    double t = t_;
    bool contact = h_.touching;
    const double u = rng_.uniform();
    if (u < 0.03) contact = true;  // a false contact (a bump, a gust)
    else if (u < 0.04) t = kNaN;
    else if (u < 0.05) t = t_ - 1.0;
    const Status st = c_.push_land_detector(t, contact);
    if (!valid_status(st)) fail("push_land_detector: not an enumerator");
    if (st == Status::Ok) {
      ld_t_ = t;
      ld_contact_ = contact;
    }
  }

  void push_frame() {
    const double t_now = t_;
    if (in_gap(t_now) && !gap_empty_frames_) return;  // no frames at all in the gap
    double t_exp = t_now - rng_.uniform(0.03, 0.12);
    const double u_t = rng_.uniform();
    if (u_t < 0.03) t_exp = t_now - rng_.uniform(0.6, 2.0);  // too old
    else if (u_t < 0.05) t_exp = t_now + 0.2;                // from the future
    else if (u_t < 0.07) t_exp = t_frame_;                   // repeated
    else if (u_t < 0.08) t_exp = kNaN;
    if (std::isfinite(t_exp) && t_exp > t_frame_) t_frame_ = t_exp;
    const Transform3<double> camera_T_platform = h_.camera_T_platform(t_now);
    const double u_kind = rng_.uniform();
    if (in_gap(t_now) || u_kind < 0.25 || camera_T_platform.translation().z() < 0.3) {
      record_frame(c_.push_tags(t_exp, Span<Obs>()), t_exp, false);
    } else if (u_kind < 0.82) {
      push_pose(t_exp, camera_T_platform);
    } else {
      push_tags(t_exp, camera_T_platform);
    }
  }

  void record_frame(Status st, double t_exp, bool pose) {
    if (!valid_status(st)) fail("push_tags/push_pad_pose: not an enumerator");
    if (pose) {
      ++st_.pose_frames;
      st_.pose_frames_ok += st == Status::Ok ? 1 : 0;
    } else {
      ++st_.tag_frames;
      st_.tag_frames_ok += st == Status::Ok ? 1 : 0;
    }
    if (st == Status::Ok) h_.t_vision = t_exp;
  }

  void push_pose(double t_exp, Transform3<double> camera_T_platform) {
    const double wx = rng_.normal(0.0, 0.01);
    const double wy = rng_.normal(0.0, 0.01);
    const double wz = rng_.normal(0.0, 0.01);
    const double tx = rng_.normal(0.0, 0.02);
    const double ty = rng_.normal(0.0, 0.02);
    const double tz = rng_.normal(0.0, 0.03);
    camera_T_platform.linear() = so3_exp<double>(Vec3<double>(wx, wy, wz)) * camera_T_platform.linear();
    camera_T_platform.translation() += Vec3<double>(tx, ty, tz);
    Mat6<double> cov = Mat6<double>::Zero();
    cov.diagonal() << 4e-4, 4e-4, 1e-3, 1e-4, 1e-4, 1e-4;
    const double u = rng_.uniform();
    if (u < 0.03) camera_T_platform.matrix()(static_cast<int>(rng_.below(3)), static_cast<int>(rng_.below(4))) = kNaN;
    else if (u < 0.06) camera_T_platform.linear() *= 1.3;
    else if (u < 0.08) camera_T_platform.translation() += Vec3<double>(3.0, -2.0, 1.0);  // a spike
    else if (u < 0.10) camera_T_platform.linear() = camera_T_platform.linear() * rotation_from_euler(kPi<double>, 0.0, 0.0);
    else if (u < 0.11) cov(2, 2) = kInf;
    else if (u < 0.12) cov *= 1e12;
    else if (u < 0.13) cov(0, 1) = cov(1, 0) = 1.0;  // not positive definite
    else if (u < 0.14) camera_T_platform.translation().z() = -camera_T_platform.translation().z();  // behind
    const int n_tags = 1 + static_cast<int>(rng_.below(8));
    record_frame(c_.push_pad_pose(t_exp, camera_T_platform, cov, n_tags), t_exp, true);
  }

  void push_tags(double t_exp, const Transform3<double>& camera_T_platform) {
    Frame all;
    static_cast<void>(sim::ideal_observations(pad(), c_.params().camera, camera_T_platform, 0.3, rng_, all, 12.0));
    const double u_n = rng_.uniform();
    const std::size_t want = u_n < 0.4 ? 1 : (u_n < 0.7 ? 2 : (u_n < 0.9 ? 3 : 4));
    Frame f;
    if (!all.empty()) {
      const std::size_t start = static_cast<std::size_t>(rng_.below(all.size()));
      for (std::size_t i = 0; i < std::min(want, all.size()); ++i) {
        static_cast<void>(f.push_back(all[(start + i) % all.size()]));
      }
    }
    for (Obs& o : f) {
      const double u = rng_.uniform();
      if (u < 0.03) o.corners_px[rng_.below(4)].x() = kNaN;
      else if (u < 0.05) o.corners_px[rng_.below(4)].y() = -kInf;
      else if (u < 0.10) {
        const double du = rng_.uniform(-100.0, 100.0);
        o.corners_px[rng_.below(4)].x() += du;  // a spike
      } else if (u < 0.13) o.id = 99;             // unknown
      else if (u < 0.16) o.id = f[0].id;          // a duplicate
      else if (u < 0.18) std::rotate(o.corners_px.begin(), o.corners_px.begin() + 1, o.corners_px.end());
      else if (u < 0.19) o.corners_px[0].x() = 1e300;
    }
    const double u_false = rng_.uniform();
    if (u_false < 0.05) {  // a false detection: a real id, a square anywhere
      Obs o;
      o.id = 10 + static_cast<int>(rng_.below(4));
      const double cu = rng_.uniform(50.0, 590.0);
      const double cv = rng_.uniform(50.0, 430.0);
      const double r = rng_.uniform(5.0, 40.0);
      o.corners_px = {Vec2<double>(cu - r, cv + r), Vec2<double>(cu + r, cv + r), Vec2<double>(cu + r, cv - r),
                      Vec2<double>(cu - r, cv - r)};
      static_cast<void>(f.push_back(o));
    }
    record_frame(c_.push_tags(t_exp, span_of(f)), t_exp, false);
  }

  void step() {
    t_step_ = t_;
    const double u = rng_.uniform();
    if (u < 0.01) t_step_ = t_ - rng_.uniform(0.001, 0.5);  // backwards
    else if (u < 0.013) t_step_ = kNaN;
    else if (u < 0.015) t_step_ = kInf;
    const LandingState before = c_.state();
    const std::size_t n_before = c_.events().size() + c_.events().dropped();
    const Sp sp = c_.step(t_step_);
    h_.sp = sp;
    ++st_.steps;
    const LandingState now = c_.state();
    if (!valid_state(now)) {
      fail("state() is not an enumerator");
      return;
    }
    st_.steps_in[static_cast<std::size_t>(now)] += 1;
    if (!valid_status(sp.status)) fail("setpoint status is not an enumerator");
    if (!setpoint_finite(sp)) fail("non-finite setpoint (position/yaw, or Inf feed-forward)");
    if (sp.state != now) fail("setpoint state is not state()");
    if (sp.motors_off && now != LandingState::Landing && now != LandingState::Landed) fail("motors off outside Landing");
    if (c_.retries() < 0 || c_.retries() > fsm_.max_retries) fail("retries() beyond max_retries");
    const std::size_t n_after = c_.events().size() + c_.events().dropped();
    const bool refused = sp.status == Status::TimeOutOfOrder || sp.status == Status::TimeNonFinite;
    if (refused) {
      ++st_.refused_steps;
      if (now != before || n_after != n_before) fail("a refused step changed the state");
      if (prev_sp_.valid && !(sp.position_ned.array() == prev_sp_.position_ned.array()).all())
        fail("a refused step did not return the previous setpoint");
      if (c_.retries() != prev_retries_) fail("a refused step changed retries()");
      return;
    }
    prev_sp_ = sp;
    if (!std::isfinite(t_step_)) fail("a non-finite step time was not refused");
    // vision older than the limit never leaves Tracking, Descending or Compensation
    const double vision_limit_s = now == LandingState::Compensation ? fsm_.compensation_coast_s : fsm_.vision_stale_s;
    if ((now == LandingState::Tracking || now == LandingState::Descending || now == LandingState::Compensation) &&
        !(t_step_ - h_.t_vision <= vision_limit_s)) {
      fail("stale vision left the machine in Tracking/Descending/Compensation");
    }
    if ((before == LandingState::Tracking || before == LandingState::Descending ||
         before == LandingState::Compensation) &&
        now != before && c_.snapshot().vision_age_s > fsm_.vision_stale_s) {
      ++st_.stale_exits;
    }
    if (now == before) {
      if (n_after != n_before) fail("an event without a change of state");
      if (c_.retries() != prev_retries_) fail("retries() changed without a transition");
      return;
    }
    ++st_.transitions;
    if (n_after != n_before + 1) {
      fail("a change of state without exactly one event");
      return;
    }
    check_transition(before, now);
  }

  void check_transition(LandingState before, LandingState now) {
    const LandingEvent& e = c_.events().newest();
    const LandingSnapshot& s = c_.snapshot();
    if (e.t != t_step_ || e.from != before || e.to != now) fail("the event is not {t, from, to} of the step");
    if (s.state != before) fail("the snapshot is not of the state the row left");
    // the row exists, its guard held, and no earlier row of the state did (first match wins)
    const LandingTransition* row = nullptr;
    for (const auto& r : kLandingTable) {
      if (r.from != before) continue;
      if (r.guard == e.reason && r.to == now) {
        row = &r;
        break;
      }
      if (guard_holds(r.guard, s, fsm_)) {
        fail("an earlier row's guard held: first match not taken");
        break;
      }
    }
    if (row == nullptr) {
      fail("no table row {from, reason, to} for the event");
    } else if (!guard_holds(row->guard, s, fsm_)) {
      fail("a transition taken without its guard holding");
    }
    const int expected_retries = prev_retries_ + (row != nullptr && is_retry(*row) ? 1 : 0);
    if (c_.retries() != expected_retries) fail("retries() not counted as the row says");
    if (row != nullptr && is_retry(*row)) ++st_.retry_rows;
    prev_retries_ = c_.retries();
    if (now == LandingState::Aborted) ++st_.aborts;
    if (now == LandingState::Landing) {
      ++st_.landing_entries;
      if (e.reason != LandingGuard::TouchdownReady || !guard_holds(LandingGuard::TouchdownReady, s, fsm_)) {
        fail("Landing entered without TouchdownReady holding");
      }
      if (s.contact) {
        ++st_.landing_by_contact;
        // the contact the guard saw is the host's newest accepted land detector message, not stale
        if (!(ld_contact_ && t_step_ - ld_t_ <= c_.params().land_detector_timeout_s)) {
          fail("Landing on a contact the land detector did not report");
        }
      }
    }
  }

  Host& h_;
  Controller& c_;
  sim::Rng rng_;
  long index_;
  PropertyStats& st_;
  FsmParams fsm_;
  double t_ = 0.0, t_step_ = 0.0, t_state_ = 0.0, t_frame_ = 0.0;
  double gap_t0_ = kInf, gap_t1_ = kInf;
  bool gap_empty_frames_ = false;
  double ld_t_ = kNaN;
  bool ld_contact_ = false;
  int prev_retries_ = 0;
  Sp prev_sp_{};

 public:
  /// The land detector's newest accepted message in the copied host is not known: start from "none".
  void start_retries(int r) { prev_retries_ = r; }
};

// Under AddressSanitizer (the asan workflow) a tenth of the sequences: the same code paths, 20x
// slower per step; the libFuzzer harness tests/fuzz/fuzz_controller.hpp explores further there.
#if defined(__SANITIZE_ADDRESS__)
#define DECKLAND_TEST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DECKLAND_TEST_UNDER_ASAN 1
#endif
#endif
#if defined(DECKLAND_TEST_UNDER_ASAN)
constexpr long kPropertySequences = 10000;
#else
constexpr long kPropertySequences = 100000;
#endif

TEST(LandingControllerProperty, HundredThousandRandomSequences) {
  // GIVEN hosts copied from scripted flights, in every state
  const std::vector<Host> lib = warm_start_library();
  std::array<int, kLandingStateCount> lib_states{};
  for (const Host& h : lib) ++lib_states[static_cast<std::size_t>(h.c.state())];
  for (std::size_t s = 0; s < kLandingStateCount; ++s) {
    EXPECT_GT(lib_states[s], 0) << "no warm start in " << to_string(static_cast<LandingState>(s));
  }
  // WHEN 100,000 (under ASan 10,000) random input sequences of 30-60 steps are run from them
  constexpr long kSequences = kPropertySequences;
  PropertyStats stats;
  sim::Rng pick(20240601);
  auto work = std::make_unique<Host>(lib[0]);
  for (long i = 0; i < kSequences; ++i) {
    const std::size_t j = static_cast<std::size_t>(pick.below(lib.size()));
    *work = lib[j];
    work->seen.clear();
    RandomSequence seq(*work, 0xD0C0000ull + static_cast<std::uint64_t>(i), i, stats);
    seq.start_retries(work->c.retries());
    seq.run();
  }
  // THEN every property held after every step
  EXPECT_EQ(stats.failures, 0) << stats.first_failures;
  std::printf("%ld sequences, %ld steps (%ld refused), %ld transitions, %ld Landing entries (%ld on contact), "
              "%ld exits on stale vision, %ld retries, %ld aborts, %ld resets\n",
              stats.sequences, stats.steps, stats.refused_steps, stats.transitions, stats.landing_entries,
              stats.landing_by_contact, stats.stale_exits, stats.retry_rows, stats.aborts, stats.resets);
  std::printf("frames: %ld tag frames (%ld fused), %ld pad poses (%ld accepted); steps per state:", stats.tag_frames,
              stats.tag_frames_ok, stats.pose_frames, stats.pose_frames_ok);
  for (std::size_t s = 0; s < kLandingStateCount; ++s) {
    std::printf(" %s %ld", to_string(static_cast<LandingState>(s)), stats.steps_in[s]);
  }
  std::printf("\n");
  // AND the run exercised what it checks (thresholds per 100,000 sequences, scaled)
  const long per = kSequences / 10000;  // 10 for 100,000 sequences
  EXPECT_GT(stats.transitions, 5000 * per);  // 79,257 measured
  EXPECT_GT(stats.landing_entries, 100 * per);
  EXPECT_GT(stats.stale_exits, 100 * per);
  EXPECT_GT(stats.retry_rows, 10 * per);
  EXPECT_GT(stats.aborts, 10 * per);
  EXPECT_GT(stats.tag_frames_ok, 1000 * per);
  EXPECT_GT(stats.pose_frames_ok, 1000 * per);
  for (std::size_t s = 0; s < kLandingStateCount; ++s) {
    EXPECT_GT(stats.steps_in[s], 100 * per) << to_string(static_cast<LandingState>(s));
  }
}


TEST(LandingControllerScenario, OffCentreInCompensationBacksOffWithoutARetry) {
  // GIVEN a vehicle holding 0.3 m over the deck in Compensation
  Host h = host_in_tracking(17);
  reach_compensation(h);
  ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 1; }, 10.0)) << events_string(h.c);
  const double hold = h.c.params().hold_height_m;
  // WHEN a gust throws the vehicle 0.5 m aside (off-centre, the pad still in view)
  h.p.x() += 0.5;
  bool backed_off = false;
  double max_sp_height = 0.0;
  int wrong_reason = 0;
  ASSERT_TRUE(h.run_until([&] {
    const auto& tel = h.c.telemetry();
    if (tel.compensation_phase == 3) backed_off = true;
    // (the telemetry says why, for the whole back-off, and nothing outside it)
    if (tel.backoff_reason != (tel.compensation_phase == 3 ? BackoffReason::OffCentre : BackoffReason::None))
      ++wrong_reason;
    if (backed_off) max_sp_height = std::max(max_sp_height, tel.deck_z_m - (h.sp.position_ned.z() + Host::kGear));
    return backed_off && tel.compensation_phase == 0;
  }, 5.0)) << events_string(h.c);
  // THEN it climbed while re-centring, in Compensation, no retry used, and approached again
  EXPECT_EQ(wrong_reason, 0);
  EXPECT_EQ(h.c.state(), LandingState::Compensation);
  EXPECT_EQ(h.c.retries(), 0);
  EXPECT_GT(max_sp_height, hold + 0.1);
  EXPECT_LE(max_sp_height, h.c.params().min_deck_clearance_m + 1e-9);
  EXPECT_LE(h.c.telemetry().horizontal_error_m, h.c.params().fsm.compensation_radius_m);
  // AND it lands from there
  ASSERT_TRUE(h.run_until_state(LandingState::Landed, 20.0)) << events_string(h.c);
  EXPECT_EQ(h.c.retries(), 0);
  EXPECT_EQ(h.bad_setpoints, 0);
}

TEST(LandingControllerScenario, AVisionDropoutInCompensationBacksOffAndLandsWithoutARetry) {
  // GIVEN a vehicle holding 0.3 m over a heaving deck in Compensation, timing its touchdown
  Host h = host_in_tracking(18);
  h.deck.heave_amp_m = 0.2;
  reach_compensation(h);
  ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 1; }, 10.0)) << events_string(h.c);
  const Params& params = h.c.params();
  // WHEN the camera delivers nothing for 2 s (longer than vision_stale_s, shorter than compensation_coast_s)
  h.camera_on = false;
  const double t_off = h.t();
  bool backed_off = false, final_descent = false;
  double z_sp_backoff = kInf, max_descent_m = 0.0, min_gear = kInf, backoff_age_s = kNaN;
  int other_reason = 0;
  while (h.t() < t_off + 2.0) {
    h.tick();
    const auto& tel = h.c.telemetry();
    EXPECT_EQ(h.c.state(), LandingState::Compensation) << events_string(h.c);
    if (tel.compensation_phase == 2) final_descent = true;
    // (why, for all of it: the rule that started it, though off_pad_vision_age_s also holds after 1 s)
    if (tel.compensation_phase == 3 && tel.backoff_reason != BackoffReason::PadCoasting) ++other_reason;
    if (tel.compensation_phase == 3 && !backed_off) backoff_age_s = h.t() - h.t_vision;
    if (tel.compensation_phase == 3) {
      // while backing off the setpoint never goes down (NED z never grows)
      if (backed_off) max_descent_m = std::max(max_descent_m, h.sp.position_ned.z() - z_sp_backoff);
      z_sp_backoff = backed_off ? std::min(z_sp_backoff, h.sp.position_ned.z()) : h.sp.position_ned.z();
      backed_off = true;
    }
    if (h.t() > t_off + 1.8) min_gear = std::min(min_gear, h.gear_height_m());
    EXPECT_FALSE(h.touching);
  }
  // THEN once the pad was only predicted (no frame for max_pad_extrapolation_s, well before
  // vision_stale_s) it backed off (no final descent on a coasting pad estimate), climbing or
  // holding, clear of the deck, with no retry used
  EXPECT_TRUE(backed_off);
  EXPECT_EQ(other_reason, 0);
  EXPECT_GT(backoff_age_s, params.max_pad_extrapolation_s);
  EXPECT_LE(backoff_age_s, params.max_pad_extrapolation_s + 0.03);
  EXPECT_LT(backoff_age_s, params.fsm.vision_stale_s);
  EXPECT_FALSE(final_descent);
  EXPECT_LE(max_descent_m, 1e-9);
  EXPECT_GT(min_gear, params.hold_height_m + 0.2);
  EXPECT_EQ(h.c.retries(), 0);
  // WHEN the camera is back THEN it re-centres, approaches again and lands, still with no retry
  h.camera_on = true;
  ASSERT_TRUE(h.run_until_state(LandingState::Landed, 30.0)) << events_string(h.c);
  EXPECT_EQ(h.c.retries(), 0);
  EXPECT_EQ(h.bad_setpoints, 0);
}

TEST(LandingControllerScenario, ARangeSensorSilentInTheHoldBacksOffOnTheHeaveFilterAndSaysSo) {
  // GIVEN a vehicle holding 0.3 m over the deck in Compensation, the pad in view
  Host h = host_in_tracking(18);
  reach_compensation(h);
  ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 1; }, 10.0)) << events_string(h.c);
  EXPECT_EQ(h.c.telemetry().backoff_reason, BackoffReason::None);
  // WHEN the range sensor goes silent (the camera still delivering)
  h.range_on = false;
  const double t_off = h.t();
  ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 3; }, 3.0)) << events_string(h.c);
  // THEN it backs off once the heave filter has been unhealthy for heave_backoff_after_s, and the
  // telemetry names that rule (not the pad, which is in view)
  EXPECT_EQ(h.c.telemetry().backoff_reason, BackoffReason::HeaveUnhealthy);
  EXPECT_GT(h.t() - t_off, h.c.params().heave_backoff_after_s);
  EXPECT_STREQ(to_string(h.c.telemetry().backoff_reason), "heave_unhealthy");
  // WHEN the range sensor is back THEN it approaches again (the reason cleared) and lands, no retry
  h.range_on = true;
  ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 0; }, 10.0)) << events_string(h.c);
  EXPECT_EQ(h.c.telemetry().backoff_reason, BackoffReason::None);
  ASSERT_TRUE(h.run_until_state(LandingState::Landed, 30.0)) << events_string(h.c);
  EXPECT_EQ(h.c.retries(), 0);
  EXPECT_EQ(h.bad_setpoints, 0);
}

/// A vehicle that has just started a slow final descent (touchdown_speed_mps 0.1 m/s: vision_stale_s and
/// final_descent_range_timeout_s pass before the gear is down) over a still deck; the caller asserts phase 2.
Host host_in_slow_final_descent(Params params = Params()) {
  params.touchdown_speed_mps = 0.1;
  Host h = host_in_tracking(18, params);
  reach_compensation(h);
  EXPECT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 2; }, 20.0)) << events_string(h.c);
  return h;
}

TEST(LandingControllerScenario, StaleVisionInTheFinalDescentBacksOffAndSaysSo) {
  // GIVEN a vehicle that has started a slow final descent over a still deck, the rule for a coasting
  // pad high in the final descent switched off
  Params params;
  params.final_descent_coast_min_height_m = kInf;
  Host h = host_in_slow_final_descent(params);
  ASSERT_EQ(h.c.telemetry().compensation_phase, 2) << events_string(h.c);
  // WHEN the camera stops
  h.camera_on = false;
  bool backed_off = false;
  while (!backed_off && !h.touching && h.t() < h.t_vision + 2.0) {
    h.tick();
    backed_off = h.c.telemetry().compensation_phase == 3;
  }
  // THEN after vision_stale_s, before any contact, it backs off and says why (stale vision, though the
  // off-pad rule's own vision age, 1 s by default as vision_stale_s, fires on the same tick)
  ASSERT_TRUE(backed_off) << events_string(h.c);
  EXPECT_FALSE(h.touching);
  EXPECT_GT(h.t() - h.t_vision, h.c.params().fsm.vision_stale_s);
  EXPECT_DOUBLE_EQ(h.c.params().off_pad_vision_age_s, h.c.params().fsm.vision_stale_s);
  EXPECT_STREQ(to_string(h.c.telemetry().backoff_reason), "vision_stale");
}

TEST(LandingControllerScenario, AFinalDescentBacksOffOnACoastingPadWhileTheGearIsHigh) {
  // GIVEN a vehicle that has started a slow final descent (0.1 m/s) over a still deck, the gear well
  // above final_descent_coast_min_height_m
  Host h = host_in_slow_final_descent();
  ASSERT_EQ(h.c.telemetry().compensation_phase, 2) << events_string(h.c);
  const Params& params = h.c.params();
  ASSERT_GT(h.gear_height_m(), params.final_descent_coast_min_height_m + 0.1);
  // WHEN the camera stops
  h.camera_on = false;
  bool backed_off = false;
  while (!backed_off && !h.touching && h.t() < h.t_vision + 2.0) {
    h.tick();
    backed_off = h.c.telemetry().compensation_phase == 3;
  }
  // THEN once the pad is only predicted (max_pad_extrapolation_s), before vision is stale and before
  // any contact, with the gear still above that height, it backs off and says why
  ASSERT_TRUE(backed_off) << events_string(h.c);
  EXPECT_FALSE(h.touching);
  EXPECT_GT(h.t() - h.t_vision, params.max_pad_extrapolation_s);
  EXPECT_LT(h.t() - h.t_vision, params.max_pad_extrapolation_s + 0.1);
  EXPECT_LT(h.t() - h.t_vision, params.fsm.vision_stale_s);
  EXPECT_GT(h.gear_height_m(), params.final_descent_coast_min_height_m);
  EXPECT_STREQ(to_string(h.c.telemetry().backoff_reason), "pad_coasting");
  EXPECT_EQ(h.c.state(), LandingState::Compensation);
  EXPECT_EQ(h.bad_setpoints, 0);
}

TEST(LandingControllerScenario, AFinalDescentLowOverTheDeckDoesNotBackOffOnACoastingPad) {
  // GIVEN a vehicle in a slow final descent over a still deck, its gear already under
  // final_descent_coast_min_height_m (the camera too close for most tags)
  Host h = host_in_slow_final_descent();
  const Params& params = h.c.params();
  ASSERT_TRUE(h.run_until([&] { return h.gear_height_m() < params.final_descent_coast_min_height_m - 0.01; }, 5.0));
  ASSERT_EQ(h.c.telemetry().compensation_phase, 2) << events_string(h.c);
  // WHEN the camera stops
  h.camera_on = false;
  bool backed_off = false;
  while (!backed_off && !h.touching && h.t() < h.t_vision + 2.0) {
    h.tick();
    backed_off = h.c.telemetry().compensation_phase == 3;
  }
  // THEN it goes on down on the predicted pad and meets the deck, before vision would be stale
  EXPECT_FALSE(backed_off) << to_string(h.c.telemetry().backoff_reason);
  EXPECT_TRUE(h.touching);
  EXPECT_LT(h.t() - h.t_vision, params.fsm.vision_stale_s);
  EXPECT_EQ(h.bad_setpoints, 0);
}

TEST(LandingControllerScenario, ASilentRangeSensorInTheFinalDescentBacksOffAndSaysSo) {
  // GIVEN a vehicle that has started a slow final descent over a still deck, its gear well above the
  // range sensor's dead zone
  Host h = host_in_slow_final_descent();
  ASSERT_EQ(h.c.telemetry().compensation_phase, 2) << events_string(h.c);
  ASSERT_GT(h.gear_height_m(), 0.2);
  // WHEN the range sensor goes silent (a dropout burst; vision goes on)
  h.range_on = false;
  const double t_off = h.t();
  bool backed_off = false;
  while (!backed_off && !h.touching && h.t() < t_off + 1.0) {
    h.tick();
    backed_off = h.c.telemetry().compensation_phase == 3;
  }
  // THEN once no reading was fused for final_descent_range_timeout_s (plus the reading period and a
  // step: the telemetry lags one), before any contact, it backs off and says why
  ASSERT_TRUE(backed_off) << events_string(h.c);
  EXPECT_FALSE(h.touching);
  const double timeout = h.c.params().final_descent_range_timeout_s;
  EXPECT_GT(h.t() - t_off, timeout - 0.03);
  EXPECT_LT(h.t() - t_off, timeout + 0.03 + 0.04);
  EXPECT_STREQ(to_string(h.c.telemetry().backoff_reason), "range_lost");
  EXPECT_EQ(h.c.state(), LandingState::Compensation);
  EXPECT_EQ(h.bad_setpoints, 0);
}

TEST(LandingControllerScenario, AVehicleHeldBackInTheFinalDescentFindsItsSetpointAtMostTheLeadBelowIt) {
  // (how far the setpoint went below the vehicle, and the vehicle's speed toward the deck at contact)
  struct Outcome {
    double max_lead_m = 0.0, contact_speed_mps = kNaN;
  };
  const auto fly = [](const Params& params) {
    // GIVEN the slow final descent over a still deck
    Host h = host_in_slow_final_descent(params);
    EXPECT_EQ(h.c.telemetry().compensation_phase, 2) << events_string(h.c);
    // WHEN the vehicle is held where it is for 5 s (a deck falling away faster than the vehicle can
    // follow does the same to the height reference, which descends on), then flies its setpoints again
    Outcome o;
    h.follow = false;
    const double t_release = h.t() + 5.0;
    double v_down = 0.0;
    bool backed_off = false;
    EXPECT_TRUE(h.run_until([&] {
      if (h.t() >= t_release) h.follow = true;
      backed_off = backed_off || h.c.telemetry().compensation_phase == 3;
      if (h.touching) return true;
      v_down = h.v.z();  // (touching, the host moves the vehicle with the deck)
      if (h.c.telemetry().compensation_phase == 2) o.max_lead_m = std::max(o.max_lead_m, h.sp.position_ned.z() - h.p.z());
      return false;
    }, 10.0)) << events_string(h.c);
    o.contact_speed_mps = v_down;
    EXPECT_EQ(h.bad_setpoints, 0);
    EXPECT_FALSE(backed_off) << events_string(h.c);  // (the lead was measured in one final descent)
    return o;
  };
  // (held 5 s, past final_descent_overrun_s's deadline: that rule is off, the lead limit is tested)
  Params on;
  on.final_descent_overrun_s = kInf;
  Params off = on;
  off.final_descent_max_lead_m = 0.0;
  const Outcome with = fly(on), without = fly(off);
  std::printf("setpoint lead %.3f m (%.3f without the limit), contact %.2f m/s (%.2f)\n", with.max_lead_m,
              without.max_lead_m, with.contact_speed_mps, without.contact_speed_mps);
  // THEN the setpoint never goes more than final_descent_max_lead_m (0.2 m) below the vehicle (its
  // estimated height is a centimetre off at most)
  EXPECT_LT(with.max_lead_m, Params().final_descent_max_lead_m + 0.02);
  EXPECT_GT(with.max_lead_m, Params().final_descent_max_lead_m - 0.02) << "the limit was reached";
  // AND without the limit it ran on, to the reference's floor 0.2 m under the deck, and the vehicle met
  // the deck faster
  EXPECT_GT(without.max_lead_m, 0.45);
  EXPECT_LT(with.contact_speed_mps, without.contact_speed_mps - 0.1)
      << with.contact_speed_mps << " m/s against " << without.contact_speed_mps;
}

TEST(LandingControllerScenario, AFinalDescentIntoTheDeadZoneDoesNotBackOffNorOnASpikeThere) {
  // GIVEN the slow final descent of the test above, its range sensor on
  Host h = host_in_slow_final_descent();
  ASSERT_EQ(h.c.telemetry().compensation_phase, 2) << events_string(h.c);
  // WHEN it descends into the dead zone, where no reading is fused for seconds (gear under 0.1 m),
  // AND a wrong echo (2.5 m) arrives there between two floor readings, once they have gone unfused for
  // longer than the timeout
  const double timeout = h.c.params().final_descent_range_timeout_s;
  int backoffs = 0;
  bool spiked = false;
  Status spike_status = Status::Ok;
  double t_last_fused = h.t(), longest_unfused_s = 0.0;
  ASSERT_TRUE(h.run_until([&] {
    if (h.c.telemetry().compensation_phase == 3) ++backoffs;
    const double t_fused = h.c.heave_filter().last_range_time();
    if (t_fused > t_last_fused) t_last_fused = t_fused;
    longest_unfused_s = std::max(longest_unfused_s, h.t() - t_last_fused);
    // (the echo replaces a floor reading of the 30 Hz sensor on a tick where the next 50 Hz step comes
    // before the next reading: ticks 6n and 6n + 2)
    if (!spiked && h.range_on && h.t() - t_last_fused > 2.0 * timeout && h.k % 6 == 4) {
      h.range_on = false;
    } else if (!spiked && !h.range_on) {
      spike_status = h.c.push_range(h.t(), 2.5);
      h.range_on = true;
      spiked = true;
    }
    return h.touching;
  }, 20.0)) << events_string(h.c);
  // THEN the gear meets the deck without a back-off, though no reading was fused for far longer than
  // final_descent_range_timeout_s and the echo reached the filter (refused: it resets the dead-zone run)
  EXPECT_GT(longest_unfused_s, 2.0 * timeout);
  ASSERT_TRUE(spiked);
  EXPECT_EQ(spike_status, Status::GateRejected);
  EXPECT_EQ(backoffs, 0) << events_string(h.c);
  EXPECT_EQ(h.bad_setpoints, 0);
}

TEST(LandingControllerScenario, AHoldDoesNotStartTheFinalDescentOnASilentRangeSensor) {
  // GIVEN a vehicle holding over a still deck, its touchdown window opening after max_touchdown_wait_s
  // (3 s), and neither a silent range sensor's back-off nor its blind hold in the approach or the hold
  // (so that only the final descent's rules see the silence)
  Params params;
  params.max_touchdown_wait_s = 3.0;
  params.heave_backoff_after_s = 10.0;
  params.blind_hold_after_s = kInf;
  Host h = host_in_tracking(18, params);
  reach_compensation(h);
  ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 1; }, 20.0)) << events_string(h.c);
  const double t_hold = h.t();
  // WHEN the range sensor goes silent for 0.6 s from 0.3 s before the window opens (0.15 s before
  // it, it is no longer heard: final_descent_range_timeout_s)
  ASSERT_TRUE(h.run_until([&] { return h.t() >= t_hold + params.max_touchdown_wait_s - 0.3; }, 5.0));
  h.range_on = false;
  int final_descent_ticks = 0, backoffs = 0;
  ASSERT_FALSE(h.run_until([&] {
    final_descent_ticks += h.c.telemetry().compensation_phase == 2;
    backoffs += h.c.telemetry().compensation_phase == 3;
    return false;
  }, 0.6));
  // THEN the final descent waits for it (it would back off on its first tick, range_lost),
  EXPECT_EQ(final_descent_ticks, 0) << events_string(h.c);
  EXPECT_EQ(backoffs, 0) << to_string(h.c.telemetry().backoff_reason);
  EXPECT_EQ(h.c.state(), LandingState::Compensation);
  // AND starts once the sensor is heard again, and lands
  h.range_on = true;
  ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 2; }, 1.0)) << events_string(h.c);
  EXPECT_TRUE(h.run_until_state(LandingState::Landed, 20.0)) << events_string(h.c);
  EXPECT_EQ(h.bad_setpoints, 0);
}

TEST(LandingControllerScenario, AFinalDescentThatOverrunsItsPlanOverAFallingDeckGoesBackToTheHold) {
  for (const bool falling : {true, false}) {
    SCOPED_TRACE(falling ? "deck falling" : "deck still");
    // GIVEN a vehicle holding 0.3 m over a still deck, its touchdown window opening after
    // max_touchdown_wait_s (3 s), and its final descent started
    Params params;
    params.max_touchdown_wait_s = 3.0;
    Host h = host_in_tracking(18, params);
    reach_compensation(h);
    ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 1; }, 20.0)) << events_string(h.c);
    ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 2; }, 5.0)) << events_string(h.c);
    const double t_start = h.t();
    // (planned: the 0.3 m reference down to 2 cm under the deck at touchdown_speed_mps)
    const double planned_s = (params.hold_height_m + 0.02) / params.touchdown_speed_mps;
    const double deadline_s = planned_s + params.final_descent_overrun_s;
    // WHEN the vehicle stops descending (its autopilot holds it where it is), and the deck either
    // falls away at 0.2 m/s (past its crest) or stays still (an autopilot lagging the descent)
    h.follow = false;
    if (falling) {
      h.deck.fall_from_s = h.t();
      h.deck.fall_mps = 0.2;
    }
    double t_end = kNaN;
    int backoffs = 0;
    const bool ended = h.run_until([&] {
      backoffs += h.c.telemetry().compensation_phase == 3;
      if (h.c.telemetry().compensation_phase != 2) t_end = h.t();
      return std::isfinite(t_end);
    }, deadline_s + 1.0);
    EXPECT_EQ(backoffs, 0) << to_string(h.c.telemetry().backoff_reason);
    EXPECT_EQ(h.c.state(), LandingState::Compensation);
    EXPECT_EQ(h.c.retries(), 0);
    if (!falling) {
      // THEN over the still deck the final descent goes on past its deadline
      EXPECT_FALSE(ended) << "ended after " << t_end - t_start << " s\n" << events_string(h.c);
      continue;
    }
    // THEN over the falling deck it ends final_descent_overrun_s after its planned end (within a
    // step), back to the hold height (phase 0, then the hold), with no back-off and no retry
    ASSERT_TRUE(ended) << events_string(h.c);
    EXPECT_NEAR(t_end - t_start, deadline_s, 0.03);
    h.follow = true;
    ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 1; }, 3.0)) << events_string(h.c);
    // AND once the vehicle follows again it lands on a later window
    EXPECT_TRUE(h.run_until_state(LandingState::Landed, 20.0)) << events_string(h.c);
    EXPECT_EQ(h.bad_setpoints, 0);
  }
}

TEST(LandingControllerScenario, ABackOffThatEndsCompensationLeavesNoReasonBehind) {
  // GIVEN a vehicle holding 0.3 m over the deck in Compensation
  Host h = host_in_tracking(18);
  reach_compensation(h);
  ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 1; }, 10.0)) << events_string(h.c);
  // WHEN the camera stops until Compensation gives the pad up (a back-off first)
  h.camera_on = false;
  bool backed_off = false;
  ASSERT_TRUE(h.run_until([&] {
    backed_off = backed_off || h.c.telemetry().backoff_reason == BackoffReason::PadCoasting;
    return h.c.state() != LandingState::Compensation;
  }, 20.0)) << events_string(h.c);
  ASSERT_TRUE(backed_off);
  // THEN from the first setpoint made outside Compensation the telemetry has neither a phase nor a
  // reason, while the camera (on again) brings it back, up to the step that enters Compensation again
  h.camera_on = true;
  h.run(0.02);  // (one step: the telemetry of the step that left Compensation is its last setpoint's)
  int stale = 0, steps_outside = 0;
  const double t_out = h.t();
  while (h.t() < t_out + 60.0) {
    if (h.k % 2 == 0) {
      ++steps_outside;
      if (h.c.telemetry().compensation_phase != 0 || h.c.telemetry().backoff_reason != BackoffReason::None) ++stale;
      if (h.c.state() == LandingState::Compensation) break;
    }
    h.tick();
  }
  EXPECT_EQ(stale, 0) << events_string(h.c);
  EXPECT_GT(steps_outside, 10);
  ASSERT_EQ(h.c.state(), LandingState::Compensation) << events_string(h.c);
}

TEST(LandingControllerScenario, WithNoHeightMeasuredTheApproachPausesAtItsWorldHeight) {
  double descent_m[2] = {0.0, 0.0};
  for (const bool hold : {true, false}) {
    const int k = hold ? 0 : 1;
    // GIVEN a vehicle holding 0.3 m over a deck heaving +-0.2 m, the deck starting to fall
    Params params;
    if (!hold) params.blind_hold_after_s = kInf;
    Host h = host_in_tracking(18, params);
    h.deck.heave_amp_m = 0.2;
    reach_compensation(h);
    ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 1; }, 10.0)) << events_string(h.c);
    ASSERT_TRUE(h.run_until([&] { return h.deck.position(h.t() + 0.05).z() - h.deck.position(h.t()).z() > 0.005; },
                            10.0));
    const Params& p = h.c.params();
    // WHEN neither the range sensor nor the camera delivers anything for 0.2 s (shorter than the back-off's 0.25 s)
    h.camera_on = false;
    h.range_on = false;
    const double t_off = h.t();
    bool blind = false, other_phase = false;
    double z_first_blind = kNaN, unmeasured_at_pause_s = kNaN;
    while (h.t() < t_off + 0.2) {
      h.tick();
      const auto& tel = h.c.telemetry();
      if (tel.compensation_phase != 1) other_phase = true;
      if (tel.blind_hold && !blind) unmeasured_at_pause_s = h.t() - h.c.heave_filter().last_accepted_time();
      blind = blind || tel.blind_hold;
      // from the first setpoint after 0.1 s (the default blind_hold_after_s) with nothing measured
      if (h.t() - h.c.heave_filter().last_accepted_time() > 0.11) {
        if (std::isnan(z_first_blind)) z_first_blind = h.sp.position_ned.z();
        descent_m[k] = std::max(descent_m[k], h.sp.position_ned.z() - z_first_blind);
      }
      EXPECT_FALSE(h.touching);
    }
    if (hold) {
      // THEN after blind_hold_after_s without a measurement the approach pauses: still in the hold
      // (no final descent, no back-off), the setpoint never lower in the world than where it paused
      EXPECT_TRUE(blind);
      EXPECT_FALSE(std::isnan(z_first_blind));
      EXPECT_FALSE(other_phase);
      EXPECT_LE(descent_m[k], 1e-9);
      // AND not before blind_hold_after_s without a measurement (the first blind step after it)
      EXPECT_GE(unmeasured_at_pause_s, p.blind_hold_after_s - 1e-9);
      EXPECT_LE(unmeasured_at_pause_s, p.blind_hold_after_s + 0.03);
    }
    // WHEN the sensors are back THEN the pause ends and it lands, with no retry
    h.camera_on = true;
    h.range_on = true;
    h.run(0.2);
    EXPECT_FALSE(h.c.telemetry().blind_hold);
    ASSERT_TRUE(h.run_until_state(LandingState::Landed, 30.0)) << events_string(h.c);
    EXPECT_EQ(h.c.retries(), 0);
    EXPECT_EQ(h.bad_setpoints, 0);
  }
  // (without the pause the setpoint follows the dead-reckoned deck down; with it, it does not)
  EXPECT_GT(descent_m[1], 0.005) << "the case the pause is for: " << descent_m[1];
}

TEST(LandingControllerScenario, WithNoHeightMeasuredTheSetpointClimbsAwayFromTheDeck) {
  // three vehicles: the default climb, none (blind_climb_mps 0), and one too fast to fly, which
  // shows the ceiling
  const double rates[3] = {Params{}.blind_climb_mps, 0.0, 20.0};
  double end_gear_m[3] = {}, end_above_ceiling_m[3] = {};
  for (int k = 0; k < 3; ++k) {
    // GIVEN a vehicle holding 0.3 m over a still deck, the back-off on an unhealthy heave filter
    // off (so that the climb is the only one)
    Params params;
    params.blind_climb_mps = rates[k];
    params.heave_backoff_after_s = 10.0;
    Host h = host_in_tracking(18, params);
    reach_compensation(h);
    ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 1; }, 10.0)) << events_string(h.c);
    const Params& p = h.c.params();
    // WHEN neither the range sensor nor the camera delivers anything for 0.5 s (less than
    // max_pad_extrapolation_s, past which a pad only predicted backs off)
    h.camera_on = false;
    h.range_on = false;
    const double t_off = h.t();
    const double ceiling = h.deck.position(t_off).z() - std::max(p.min_deck_clearance_m, p.hold_height_m) - Host::kGear;
    double z_blind = kNaN, t_blind = kNaN;
    while (h.t() < t_off + 0.5) {
      h.tick();
      EXPECT_FALSE(h.touching);
      EXPECT_EQ(h.c.telemetry().compensation_phase, 1);
      if (h.k % 2 != 0 || !h.c.telemetry().blind_hold) continue;  // a step, blind
      if (std::isnan(z_blind)) {
        z_blind = h.sp.position_ned.z();  // the first blind setpoint
        t_blind = h.t();
        continue;
      }
      // THEN the setpoint climbs at the climb rate from the first blind step until the ceiling, the
      // back-off height over the deck as last measured (by the filter: within a few cm of the truth)
      const double climbed = z_blind - h.sp.position_ned.z();
      const double due = std::min(rates[k] * (h.t() - t_blind), z_blind - ceiling);
      const bool at_ceiling = due > z_blind - ceiling - 0.05;
      EXPECT_NEAR(climbed, due, at_ceiling ? 0.03 : 0.005) << k << " at " << h.t();
      EXPECT_GE(h.sp.position_ned.z(), ceiling - 0.03) << h.t();
      if (!at_ceiling) {
        EXPECT_LE(h.sp.velocity_ff_ned.z(), -rates[k] + 1e-9);
      }
    }
    ASSERT_FALSE(std::isnan(z_blind));
    end_gear_m[k] = h.gear_height_m();
    end_above_ceiling_m[k] = h.sp.position_ned.z() - ceiling;
    // WHEN the sensors are back THEN it goes on from where it is and lands, with no retry
    h.camera_on = true;
    h.range_on = true;
    ASSERT_TRUE(h.run_until_state(LandingState::Landed, 30.0)) << events_string(h.c);
    EXPECT_EQ(h.c.retries(), 0);
    EXPECT_EQ(h.bad_setpoints, 0);
  }
  // by the end of the gap the default has climbed 0.15 m or more (0.5 m/s for the 0.4 s of the gap
  // past blind_hold_after_s, flown by this host's ideal autopilot: 0.19 m measured), without the climb
  // it holds, the fast climb stops at the ceiling
  EXPECT_GT(end_gear_m[0], end_gear_m[1] + 0.15) << end_gear_m[0] << " " << end_gear_m[1];
  EXPECT_GT(end_gear_m[0], end_gear_m[1] + rates[0] * 0.3) << end_gear_m[0] << " " << end_gear_m[1];
  EXPECT_NEAR(end_gear_m[1], Params{}.hold_height_m, 0.03);
  EXPECT_NEAR(end_above_ceiling_m[2], 0.0, 0.03);
  EXPECT_GT(end_gear_m[2], end_gear_m[0]);
}

TEST(LandingControllerScenario, ARangeGapInCompensationIsBridgedByTheWavePrediction) {
  double max_error_m[2] = {0.0, 0.0};
  bool touched[2] = {false, false};
  for (const bool fill : {true, false}) {
    const int k = fill ? 0 : 1;
    // GIVEN a vehicle holding 0.3 m over a deck heaving +-0.2 m, the wave model warmed up
    Params params;
    params.predictor_fills_range_gaps = fill;
    params.deck_predictor.warmup_s = 3.0;
    Host h = host_in_tracking(20, params);
    h.deck.heave_amp_m = 0.2;
    reach_compensation(h);
    ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 1; }, 10.0)) << events_string(h.c);
    ASSERT_TRUE(h.c.telemetry().predictor_healthy);
    // WHEN the range sensor is silent for 1 s
    h.range_on = false;
    int unmeasured = 0;
    for (int i = 0; i < 100; ++i) {
      h.tick();
      touched[k] = touched[k] || h.touching;
      if (h.t() - h.c.heave_filter().last_range_time() <= params.heave.healthy_range_age_s) continue;
      ++unmeasured;
      max_error_m[k] = std::max(max_error_m[k], std::abs(h.c.telemetry().deck_z_m - h.deck.position(h.t()).z()));
    }
    EXPECT_GT(unmeasured, 70);
    EXPECT_EQ(h.bad_setpoints, 0);
  }
  // THEN the deck's height comes from the wave model's prediction (a model fitted on 3 s of data:
  // within 0.15 m over 1 s) and the vehicle keeps clear of the deck. The heave filter's own dead
  // reckoning takes the vehicle's motion for the deck's: with the vehicle following it, it drifts
  // three times as far (here 0.49 m, into the deck)
  EXPECT_LT(max_error_m[0], 0.15);
  EXPECT_FALSE(touched[0]);
  EXPECT_LT(3.0 * max_error_m[0], max_error_m[1]) << "predicted " << max_error_m[0] << " m, dead-reckoned "
                                                  << max_error_m[1] << " m, touched " << touched[1];
}

// A vehicle in the final descent over a deck heaving +-heave_amp_m, the wave model warmed up (3 s), its
// gear just under 0.08 m over the deck (the ultrasonic in its dead zone); the dead-zone bounds
// (Params::dead_zone_floor_age_s) on or off.
Host host_in_dead_zone(bool bounds, double heave_amp_m) {
  Params params;
  if (!bounds) params.dead_zone_floor_age_s = 0.0;
  params.final_descent_overrun_s = kInf;  // the deck falls as fast as the vehicle descends: the bounds are tested
  params.deck_predictor.warmup_s = 3.0;
  Host h = host_in_tracking(20, params);
  h.deck.heave_amp_m = heave_amp_m;
  reach_compensation(h);
  EXPECT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 2; }, 20.0)) << events_string(h.c);
  EXPECT_TRUE(h.run_until([&] { return h.gear_height_m() < 0.08; }, 5.0));
  return h;
}

/// In the final descent with no range reading accepted for heave.healthy_range_age_s: where the
/// dead-zone bounds act.
bool unmeasured_in_final_descent(Host& h) {
  if (h.c.state() != LandingState::Compensation || h.c.telemetry().compensation_phase != 2) return false;
  return !(h.t() - h.c.heave_filter().last_range_time() <= h.c.params().heave.healthy_range_age_s);
}

TEST(LandingControllerScenario, InTheDeadZoneAPredictedDeckAboveTheGearIsPutAtTheGear) {
  double min_height_m[2] = {kInf, kInf}, min_true_m[2] = {kInf, kInf}, max_deck_vz_error[2] = {0.0, 0.0};
  double t_touch[2] = {kNaN, kNaN}, contact_mps[2] = {kNaN, kNaN};
  int floored[2] = {0, 0};
  for (const bool floor : {true, false}) {
    const int k = floor ? 0 : 1;
    // GIVEN a vehicle in the final descent over a deck heaving +-0.2 m, the wave model warmed up
    Host h = host_in_dead_zone(floor, 0.2);
    if (::testing::Test::HasFailure()) return;
    // WHEN, with the gear 0.08 m over it (the ultrasonic in its dead zone, the camera too close to see
    // a whole tag), the deck starts falling off the wave as fast as the vehicle descends: the range
    // readings stay in the dead zone, the heave filter has nothing to fuse, and the deck predictor
    // fills the gap with the wave it knows
    const double t0 = h.t();
    h.deck.fall_from_s = t0;
    h.deck.fall_mps = std::max(0.0, h.v.z() - h.deck.velocity(t0).z());
    h.pad_visible = false;
    while (h.t() < t0 + 1.5 && !h.touching) {
      const double vz_before = h.v.z();
      h.tick();
      if (h.touching) {
        t_touch[k] = h.t() - t0;
        contact_mps[k] = vz_before - h.deck.velocity(h.t()).z();
        break;
      }
      const auto& tel = h.c.telemetry();
      if (!unmeasured_in_final_descent(h)) continue;
      floored[k] += tel.dead_zone_floor ? 1 : 0;
      min_height_m[k] = std::min(min_height_m[k], tel.height_m);
      min_true_m[k] = std::min(min_true_m[k], h.gear_height_m());
      // (with the floor: once it holds)
      if (!floor || tel.dead_zone_floor)
        max_deck_vz_error[k] = std::max(max_deck_vz_error[k], std::abs(tel.deck_vz_mps - h.deck.velocity(h.t()).z()));
    }
    EXPECT_EQ(h.bad_setpoints, 0);
  }
  // THEN the prediction puts the deck above the gear, which has not met it, and its speed 0.2 m/s and
  // more under the truth: the vehicle hovers over the falling deck for most of a second and, its
  // next range reading a jump, dives into it (here 1.06 m/s relative)
  EXPECT_EQ(floored[1], 0);
  EXPECT_LT(min_height_m[1], -0.1);
  EXPECT_GT(min_true_m[1], 0.05);
  EXPECT_GT(max_deck_vz_error[1], 0.2);
  // AND with the floor the deck is put at the gear, falling as fast as the vehicle when the prediction
  // crossed the gear (from then on within 0.1 m/s of the truth), and the gear meets the deck gently
  // within a second
  EXPECT_GT(floored[0], 0);
  EXPECT_GE(min_height_m[0], 0.0);
  EXPECT_LT(max_deck_vz_error[0], 0.1);
  ASSERT_FALSE(std::isnan(t_touch[0]));
  EXPECT_LT(t_touch[0], 1.0);
  EXPECT_LT(contact_mps[0], 0.4);
}

TEST(LandingControllerScenario, InTheDeadZoneAPredictedDeckFartherThanTheDeadZoneIsPutAtItsEdge) {
  const double ceiling_m = Params{}.heave.range_dead_zone_m - (Host::kGear - Host::kSensor);
  double max_height_m[2] = {-kInf, -kInf}, max_true_m[2] = {-kInf, -kInf}, max_deep_m[2] = {-kInf, -kInf};
  int ceiled[2] = {0, 0}, filled[2] = {0, 0};
  for (const bool ceiling : {true, false}) {
    const int k = ceiling ? 0 : 1;
    // GIVEN a vehicle in the final descent over a deck heaving +-0.4 m, the wave model warmed up
    Host h = host_in_dead_zone(ceiling, 0.4);
    if (::testing::Test::HasFailure()) return;
    // WHEN, with the gear 0.08 m over it (the ultrasonic in its dead zone, no tag in view), the deck
    // rises 0.3 m/s faster than its wave and carries the vehicle up with it (the gear stays in the
    // dead zone; its autopilot does not follow the setpoints), while the deck predictor, filling the
    // range gap, goes on with the wave it knows: down and away from the gear
    const double t0 = h.t();
    h.deck.fall_from_s = t0;
    h.deck.fall_mps = -0.3;
    h.pad_visible = false;
    h.follow = false;
    while (h.t() < t0 + 0.9) {
      h.gust_mps.z() = h.deck.velocity(h.t()).z();
      h.tick();
      ASSERT_FALSE(h.touching);
      const auto& tel = h.c.telemetry();
      if (!unmeasured_in_final_descent(h)) continue;
      ++filled[k];
      ceiled[k] += tel.dead_zone_ceiling ? 1 : 0;
      EXPECT_FALSE(tel.dead_zone_floor);
      max_height_m[k] = std::max(max_height_m[k], tel.height_m);
      max_true_m[k] = std::max(max_true_m[k], h.gear_height_m());
      // how far under the real deck the setpoint sends the gear
      max_deep_m[k] = std::max(max_deep_m[k], h.sp.position_ned.z() + Host::kGear - h.deck.position(h.t()).z());
    }
    EXPECT_EQ(h.bad_setpoints, 0);
    EXPECT_GT(filled[k], 50);
    EXPECT_LT(max_true_m[k], ceiling_m);
  }
  // THEN without the ceiling the predicted deck sinks away: the gear, under 0.1 m over the deck all
  // along, is estimated 0.25 m and more over it (until, that high on a pad unseen, it backs off:
  // final_descent_coast_min_height_m), and the setpoint sends it deeper into the deck
  EXPECT_EQ(ceiled[1], 0);
  EXPECT_GT(max_height_m[1], 0.25);
  // AND with it the deck is held at the dead zone's edge, at most 0.1 m under the gear
  EXPECT_GT(ceiled[0], 0);
  EXPECT_LE(max_height_m[0], ceiling_m + 1e-9);
  EXPECT_LT(max_deep_m[0], max_deep_m[1] - 0.04);
}

TEST(LandingControllerScenario, AVehicleBlownOffThePadClimbsClearOfTheDeckFittings) {
  // the reference catamaran's roll-bar: 1.2 m high (+0.05 m tube), 1.95 m aft of the pad centre; the
  // vehicle's frame reaches 0.3 m out from the body origin, 0.15 m above the gear: it clears the bar
  // with the gear more than 1.4 m over the deck
  const double kBarDistance = 1.95 - 0.3, kBarClearGear = 1.25 + 0.3 - Host::kGear;
  double gear_at_bar[2];
  for (const bool keep_clear : {true, false}) {
    // GIVEN a vehicle in Compensation holding 0.3 m over the deck to time the touchdown
    Params params;
    if (!keep_clear) params.off_pad_clearance_m = 0.0;
    params.max_touchdown_wait_s = 30.0;  // (it holds: the deck is still, no crest comes)
    Host h = host_in_tracking(16, params);
    reach_compensation(h);
    ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 1; }, 10.0)) << events_string(h.c);
    EXPECT_FALSE(h.c.telemetry().off_pad_climb);
    // WHEN a 3 m/s gust blows it aft (rising as 1 - cos over 1 s), which its position loop holds off
    // only 2 m downwind
    gear_at_bar[keep_clear ? 0 : 1] = kNaN;
    bool climbed = false;
    double min_sp_height = kInf;
    const double t_gust = h.t();
    while (h.t() < t_gust + 10.0 && std::isnan(gear_at_bar[keep_clear ? 0 : 1])) {
      h.gust_mps.x() = -1.5 * (1.0 - std::cos(kPi<double> * std::min(1.0, h.t() - t_gust)));
      h.tick();
      const double off = (h.p.head<2>() - h.deck.position(h.t()).head<2>()).norm();
      if (off >= kBarDistance) gear_at_bar[keep_clear ? 0 : 1] = h.gear_height_m();
      climbed = climbed || h.c.telemetry().off_pad_climb;
      if (off > params.off_pad_radius_m + 0.1)
        min_sp_height = std::min(min_sp_height, h.c.telemetry().deck_z_m - (h.sp.position_ned.z() + Host::kGear));
      EXPECT_FALSE(h.touching);
    }
    ASSERT_FALSE(std::isnan(gear_at_bar[keep_clear ? 0 : 1])) << "never blown to the bar's distance";
    if (keep_clear) {
      // THEN it climbs to off_pad_clearance_m as it leaves the pad, and is over the bar when there
      EXPECT_TRUE(climbed);
      EXPECT_GE(min_sp_height, params.off_pad_clearance_m - 1e-9);
      EXPECT_GT(gear_at_bar[0], kBarClearGear);
    } else {
      // (switched off, it backs off to min_deck_clearance_m only: into the bar)
      EXPECT_FALSE(climbed);
      EXPECT_LT(gear_at_bar[1], kBarClearGear);
    }
    // AND once the gust is over it comes back over the pad, and the climb ends there
    h.gust_mps.setZero();
    ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().horizontal_error_m < 0.3; }, 10.0)) << events_string(h.c);
    h.run(0.1);
    EXPECT_FALSE(h.c.telemetry().off_pad_climb);
    EXPECT_EQ(h.bad_setpoints, 0);
  }
}

TEST(LandingControllerScenario, APadUnseenForASecondCountsAsOffThePad) {
  for (const bool vision_age_rule : {true, false}) {
    // GIVEN a vehicle in Compensation holding 0.3 m over the deck, centred
    Params params;
    if (!vision_age_rule) params.off_pad_vision_age_s = kInf;
    params.max_touchdown_wait_s = 30.0;  // (it holds: the deck is still, no crest comes)
    Host h = host_in_tracking(16, params);
    reach_compensation(h);
    ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 1; }, 10.0)) << events_string(h.c);
    // WHEN the camera stops for 1.6 s (the pad's position is a prediction from then on)
    h.camera_on = false;
    const double t_off = h.t();
    double t_climb = kNaN, max_sp_height = -kInf;
    while (h.t() < t_off + 1.6) {
      h.tick();
      if (std::isnan(t_climb) && h.c.telemetry().off_pad_climb) t_climb = h.t();
      max_sp_height = std::max(max_sp_height, h.c.telemetry().deck_z_m - (h.sp.position_ned.z() + Host::kGear));
      EXPECT_FALSE(h.touching);
    }
    if (vision_age_rule) {
      // THEN a second after the last frame's exposure the setpoint climbs to off_pad_clearance_m
      ASSERT_FALSE(std::isnan(t_climb));
      EXPECT_GT(t_climb - h.t_vision, params.off_pad_vision_age_s);
      EXPECT_LE(t_climb - h.t_vision, params.off_pad_vision_age_s + 0.021);
      EXPECT_GE(max_sp_height, params.off_pad_clearance_m - 1e-6);
      EXPECT_LT(max_sp_height, params.off_pad_clearance_m + 0.3);
      // AND once frames put it back over the pad the climb ends
      h.camera_on = true;
      ASSERT_TRUE(h.run_until([&] { return !h.c.telemetry().off_pad_climb; }, 3.0)) << events_string(h.c);
      EXPECT_LE(h.c.telemetry().horizontal_error_m, 0.5 * params.off_pad_radius_m);
    } else {
      // (switched off: the back-off to min_deck_clearance_m, 1 m, and a rise of the held world height
      // with the deck estimate: well under the 2 m)
      EXPECT_TRUE(std::isnan(t_climb));
      EXPECT_LT(max_sp_height, params.off_pad_clearance_m - 0.5);
    }
    EXPECT_EQ(h.bad_setpoints, 0);
  }
}

TEST(LandingControllerScenario, ARetryClimbsClearOfAHeavingDeckAtOnce) {
  for (const double clearance : {1.0, 0.0}) {
    // GIVEN a vehicle in Compensation over a deck heaving +-0.25 m (6 s period: up to 0.26 m/s)
    Params params;
    params.min_deck_clearance_m = clearance;
    params.off_pad_clearance_m = 0.0;  // (its 2 m once the camera has been off 1 s: not this test's subject)
    // (blind hold off: when the camera stops, this host's ideal velocity autopilot and its
    // differentiated acceleration make the heave estimate run away for a few tenths of a second,
    // with or without it; the blind hold then keeps the vehicle at the top of the excursion, 1.3 m,
    // and Ascending would not start low, which is what the clearance-0 case checks)
    params.blind_hold_after_s = kInf;
    Host h = host_in_tracking(16, params);
    h.deck.heave_amp_m = 0.25;
    reach_compensation(h);
    ASSERT_TRUE(h.run_until([&] { return h.c.telemetry().compensation_phase == 1; }, 10.0)) << events_string(h.c);
    // WHEN, holding 0.3 m over the deck to time the touchdown, the camera stops: the pad is lost, a retry starts
    h.camera_on = false;
    ASSERT_TRUE(h.run_until_state(LandingState::Ascending, h.c.params().fsm.compensation_coast_s + 1.0))
        << events_string(h.c);
    const double t0 = h.t();
    double min_sp_clearance = kInf, min_gear = kInf;
    int not_climbing_ff = 0, ascending_steps = 0;
    const double step_rate = h.c.params().steps.step_m / h.c.params().steps.min_step_interval_s;
    while (h.t() < t0 + 1.5 && h.c.state() == LandingState::Ascending) {
      h.tick();
      const auto& tel = h.c.telemetry();
      ++ascending_steps;
      if (!(h.sp.velocity_ff_ned.z() <= -step_rate + 1e-9)) ++not_climbing_ff;  // NaN (none) counts
      min_sp_clearance = std::min(min_sp_clearance, tel.deck_z_m - (h.sp.position_ned.z() + Host::kGear));
      if (h.t() > t0 + 1.0) min_gear = std::min(min_gear, h.gear_height_m());
      EXPECT_FALSE(h.touching);
    }
    // THEN the steps' climb rate (at least) is fed forward: the autopilot does not trail the reference
    EXPECT_GT(ascending_steps, 100) << events_string(h.c);
    EXPECT_EQ(not_climbing_ff, 0);
    if (clearance > 0.0) {
      // AND every setpoint of Ascending keeps the gear min_deck_clearance_m over the deck as estimated,
      // and a second later the vehicle is there
      EXPECT_GE(min_sp_clearance, clearance - 1e-9);
      EXPECT_GT(min_gear, 0.8 * clearance);
    } else {
      // (the paper's 0.1 m steps alone, 0.5 m/s: the first setpoints are still low)
      EXPECT_LT(min_sp_clearance, 0.9);
    }
    EXPECT_EQ(h.bad_setpoints, 0);
  }
}

}  // namespace
}  // namespace deckland

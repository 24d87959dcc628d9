// The landing table, row by row: GIVEN a state and a snapshot in which exactly
// that row's guard is the first to hold, WHEN the machine steps, THEN it takes
// the row. Together the cases take every row of kLandingTable.
#include "deckland/fsm/landing_fsm.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <set>
#include <string>

#include "deckland/sim/random.hpp"

namespace deckland {
namespace {

// A snapshot in which no guard of any state holds.
LandingSnapshot neutral(LandingState s) {
  LandingSnapshot n;
  n.state = s;
  n.time_in_state_s = 0.1;
  n.vessel_distance_m = 100.0;
  n.vision_age_s = 0.5;
  n.pad_seen_since_entry = true;
  n.frames_seen = 0;
  n.frames_missed = 0;
  n.tags_seen = 4;
  n.horizontal_error_m = 0.25;
  n.frames_centred = 0;
  n.placed = false;
  n.placement_error_m = 1.0;
  n.time_placed_s = 0.0;
  n.height_m = 2.0;
  n.heave_healthy = true;
  n.rel_vz_mps = 0.0;
  n.contact = false;
  n.retries = 0;
  return n;
}

// Makes guard g hold (and, as the table orders rows, only g among the state's rows).
LandingSnapshot with_guard(LandingState s, LandingGuard g, const FsmParams& p) {
  LandingSnapshot n = neutral(s);
  switch (g) {
    case LandingGuard::NearVessel: n.vessel_distance_m = 1.0; break;
    case LandingGuard::PadSeen: n.frames_seen = p.frames_to_see + 2; break;
    case LandingGuard::PadNotFound:
      n.pad_seen_since_entry = false;
      n.vision_age_s = std::numeric_limits<double>::infinity();
      n.time_in_state_s = p.init_wait_s + 1.0;
      break;
    case LandingGuard::VisionStale: n.vision_age_s = p.vision_stale_s + 1.0; break;
    case LandingGuard::VisionBackPlaced: n.frames_seen = p.frames_to_see; n.placed = true; break;
    case LandingGuard::VisionBackUnplaced: n.frames_seen = p.frames_to_see; break;
    case LandingGuard::Placed: n.time_placed_s = p.placement_hold_s + 0.5; break;
    case LandingGuard::ReadyToCompensate: n.height_m = p.compensation_height_m - 0.2; n.horizontal_error_m = 0.05; break;
    case LandingGuard::CentredHigh: n.frames_centred = p.frames_centred; n.horizontal_error_m = 0.05; break;
    case LandingGuard::LostLow: n.frames_missed = p.frames_missed; break;
    case LandingGuard::AtTrackingHeight: n.height_m = p.tracking_height_m - 0.1; break;
    case LandingGuard::NotCentred: n.horizontal_error_m = p.descend_abort_radius_m + 0.2; break;
    case LandingGuard::TouchdownReady: n.contact = true; break;
    case LandingGuard::TouchdownConfirmed: n.contact = true; n.contact_s = p.landed_confirm_s + 0.1; break;
    case LandingGuard::PadLost: n.vision_age_s = p.compensation_coast_s + 1.0; break;
    case LandingGuard::PadLostNoRetriesLeft:
      n.vision_age_s = p.compensation_coast_s + 1.0;
      n.retries = p.max_retries;
      break;
    case LandingGuard::ReachedSearchHeight: n.at_search_height = true; break;
    case LandingGuard::SearchExhausted: n.search_exhausted = true; break;
    case LandingGuard::Timeout: n.time_in_state_s = 1e4; break;
    case LandingGuard::TimeoutNoRetriesLeft: n.time_in_state_s = 1e4; n.retries = p.max_retries; break;
  }
  return n;
}

std::string row_name(const LandingTransition& r) {
  return std::string(to_string(r.from)) + " --[" + to_string(r.guard) + "]--> " + to_string(r.to);
}

TEST(LandingTable, NoGuardHoldsInTheNeutralSnapshot) {
  const FsmParams p;
  for (const auto& row : kLandingTable) {
    EXPECT_FALSE(guard_holds(row.guard, neutral(row.from), p)) << row_name(row);
  }
}

TEST(LandingTable, EveryRowIsTakenWhenItsGuardIsTheFirstToHold) {
  const FsmParams p;
  for (std::size_t i = 0; i < kLandingTable.size(); ++i) {
    const LandingTransition& row = kLandingTable[i];
    // GIVEN the row's state and a snapshot where its guard holds
    const LandingSnapshot s = with_guard(row.from, row.guard, p);
    ASSERT_TRUE(guard_holds(row.guard, s, p)) << row_name(row);
    // WHEN the machine steps
    fsm::Machine<LandingState> m(row.from);
    const LandingTransition* taken = m.step(kLandingTable, [&](LandingGuard g) { return guard_holds(g, s, p); });
    // THEN exactly this row is taken
    ASSERT_NE(taken, nullptr) << row_name(row);
    EXPECT_EQ(taken, &kLandingTable[i]) << "expected " << row_name(row) << ", took " << row_name(*taken);
    EXPECT_EQ(m.state(), row.to);
  }
}

TEST(LandingTable, TheMachineIsItsStateAndNothingMore) {
  static_assert(sizeof(fsm::Machine<LandingState>) == sizeof(LandingState), "zero overhead");
  constexpr LandingState to = fsm::first_match(kLandingTable, LandingState::Landing, [](LandingGuard g) {
                                return g == LandingGuard::TouchdownConfirmed;
                              })->to;
  static_assert(to == LandingState::Landed, "the table is evaluated at compile time");
  SUCCEED();
}

TEST(LandingTable, RandomSnapshotsTakeTheFirstRowWhoseGuardHolds) {
  // Property: the row taken has a holding guard and no earlier row of the state holds; a state with rows
  // whose time-out has passed always leaves.
  const FsmParams p;
  sim::Rng rng(42);
  int timed_out = 0;
  for (int k = 0; k < 20000; ++k) {
    LandingSnapshot s;
    s.state = static_cast<LandingState>(rng.below(kLandingStateCount));
    s.time_in_state_s = rng.uniform(0, 100);
    s.vessel_distance_m = rng.uniform(0, 10);
    s.vision_age_s = rng.bernoulli(0.1) ? std::numeric_limits<double>::infinity() : rng.uniform(0, 3);
    s.pad_seen_since_entry = rng.bernoulli(0.5);
    s.frames_seen = static_cast<int>(rng.below(6));
    s.frames_missed = static_cast<int>(rng.below(20));
    s.horizontal_error_m = rng.bernoulli(0.1) ? std::numeric_limits<double>::quiet_NaN() : rng.uniform(0, 1);
    s.frames_centred = static_cast<int>(rng.below(20));
    s.placed = rng.bernoulli(0.5);
    s.time_placed_s = rng.uniform(0, 2);
    s.height_m = rng.bernoulli(0.1) ? std::numeric_limits<double>::quiet_NaN() : rng.uniform(-0.1, 8);
    s.heave_healthy = rng.bernoulli(0.5);
    s.height_measured = s.heave_healthy && rng.bernoulli(0.5);
    s.heave_unhealthy_s = rng.bernoulli(0.5) ? 0.0 : rng.uniform(0, 2);
    s.off_centre_s = rng.bernoulli(0.5) ? 0.0 : rng.uniform(0, 4);
    s.rel_vz_mps = rng.uniform(-2, 2);
    s.contact = rng.bernoulli(0.2);
    s.contact_s = rng.uniform(0, 1);
    s.retries = static_cast<int>(rng.below(5));
    s.search_exhausted = rng.bernoulli(0.1);
    s.at_search_height = rng.bernoulli(0.2);
    const auto holds = [&](LandingGuard g) { return guard_holds(g, s, p); };
    const LandingTransition* taken = fsm::first_match(kLandingTable, s.state, holds);
    for (const auto& row : kLandingTable) {
      if (&row == taken) break;
      if (row.from == s.state) {
        ASSERT_FALSE(holds(row.guard)) << row_name(row);
      }
    }
    if (fsm::rows_from(kLandingTable, s.state) > 0 && s.time_in_state_s > p.timeout_s(s.state)) {
      ASSERT_NE(taken, nullptr) << "a timed-out state must leave: " << to_string(s.state);
      ++timed_out;
    }
    if (taken == nullptr) continue;
    ASSERT_TRUE(holds(taken->guard));
    if (taken->to == LandingState::Landing) {
      ASSERT_TRUE(s.contact || (s.height_m <= p.touchdown_height_m && s.heave_healthy && s.height_measured));
    }
  }
  EXPECT_GT(timed_out, 100) << "the snapshots reach the time-outs";
}

TEST(LandingTable, TouchdownOnHeightOnlyWhenTheRangeSensorMeasuredIt) {
  // GIVEN Compensation 2 cm over the pad, slow, centred, the heave filter healthy
  FsmParams p;
  LandingSnapshot s = neutral(LandingState::Compensation);
  s.height_m = 0.02;
  s.rel_vz_mps = 0.1;
  s.horizontal_error_m = 0.05;
  s.heave_healthy = true;
  // WHEN the height is dead-reckoned through the range sensor's dead zone (not measured)
  s.height_measured = false;
  // THEN no touchdown on it: the motors would cut over a drifting estimate (a hard-landing cause
  // in deckland-campaign); contact from the land detector still is one
  EXPECT_FALSE(guard_holds(LandingGuard::TouchdownReady, s, p));
  s.contact = true;
  EXPECT_TRUE(guard_holds(LandingGuard::TouchdownReady, s, p));
  s.contact = false;
  // AND a measured height under touchdown_height_m is one
  s.height_measured = true;
  EXPECT_TRUE(guard_holds(LandingGuard::TouchdownReady, s, p));
  // AND the paper's rule (touchdown_height_measured off) takes the filter's height either way
  s.height_measured = false;
  p.touchdown_height_measured = false;
  EXPECT_TRUE(guard_holds(LandingGuard::TouchdownReady, s, p));
}

TEST(LandingTable, VisionOlderThanTheLimitAlwaysLeavesTrackingDescendingAndCompensation) {
  const FsmParams p;
  for (const LandingState st : {LandingState::Tracking, LandingState::Descending, LandingState::Compensation}) {
    for (int retries = 0; retries <= p.max_retries; ++retries) {
      // (the limit: vision_stale_s; in Compensation, where the vehicle backs off meanwhile, compensation_coast_s)
      LandingSnapshot s = neutral(st);
      const double limit = st == LandingState::Compensation ? p.compensation_coast_s : p.vision_stale_s;
      s.vision_age_s = limit + 0.01;
      s.retries = retries;
      if (st == LandingState::Compensation) {
        LandingSnapshot under = s;
        under.vision_age_s = limit - 0.01;
        EXPECT_FALSE(guard_holds(LandingGuard::PadLost, under, p));
      }
      const auto* row = fsm::first_match(kLandingTable, st, [&](LandingGuard g) { return guard_holds(g, s, p); });
      ASSERT_NE(row, nullptr) << to_string(st);
      EXPECT_NE(row->to, st);
      EXPECT_NE(row->to, LandingState::Landing);
    }
  }
}

TEST(LandingTable, DiagramsArePrintedFromTheTable) {
  std::string mermaid, dot;
  const auto sn = [](LandingState s) { return to_string(s); };
  const auto gn = [](LandingGuard g) { return to_string(g); };
  fsm::write_mermaid(kLandingTable, LandingState::Rendezvous, sn, gn, [&](const char* t) { mermaid += t; });
  fsm::write_dot(kLandingTable, LandingState::Rendezvous, sn, gn, [&](const char* t) { dot += t; });
  EXPECT_EQ(mermaid.rfind("stateDiagram-v2\n", 0), 0u);
  for (const auto& row : kLandingTable) {
    const std::string line = std::string(to_string(row.from)) + " --> " + to_string(row.to) + " : " + to_string(row.guard);
    EXPECT_NE(mermaid.find(line), std::string::npos) << line;
    const std::string edge = std::string(to_string(row.from)) + " -> " + to_string(row.to) + " [label=\"" +
                             to_string(row.guard) + "\"]";
    EXPECT_NE(dot.find(edge), std::string::npos) << edge;
  }
}

TEST(LandingTable, EveryStateSaysWhatItIsWaitingFor) {
  char buf[512];
  for (std::size_t i = 0; i < kLandingStateCount; ++i) {
    const auto s = static_cast<LandingState>(i);
    waiting_for(s, buf, sizeof buf);
    EXPECT_GT(std::strlen(buf), 5u) << to_string(s);
  }
  waiting_for(LandingState::Tracking, buf, sizeof buf);
  EXPECT_NE(std::string(buf).find("vision stale -> Hovering"), std::string::npos) << buf;
  waiting_for(LandingState::Landed, buf, sizeof buf);
  EXPECT_NE(std::string(buf).find("terminal"), std::string::npos) << buf;
  char tiny[8];
  waiting_for(LandingState::Tracking, tiny, sizeof tiny);  // truncates, never overflows
  EXPECT_LT(std::strlen(tiny), sizeof tiny);
}

TEST(LandingTable, EventReasonsAreConcrete) {
  char buf[96];
  LandingEvent e;
  e.reason = LandingGuard::PadSeen;
  e.value = 6;
  EXPECT_STREQ(describe_reason(e, buf, sizeof buf), "pad seen: 6 tags");
  e.reason = LandingGuard::VisionStale;
  e.value = 1.04;
  EXPECT_STREQ(describe_reason(e, buf, sizeof buf), "vision stale: 1.0 s");
  e.reason = LandingGuard::SearchExhausted;
  e.value = std::numeric_limits<double>::quiet_NaN();
  EXPECT_STREQ(describe_reason(e, buf, sizeof buf), "search exhausted");
}

TEST(FsmParams, DefaultsAreValidAndEachBadFieldIsNamed) {
  EXPECT_EQ(FsmParams{}.validate(), nullptr);
  FsmParams p;
  p.vision_stale_s = 0;
  EXPECT_STREQ(p.validate(), "vision_stale_s");
  p = FsmParams{};
  p.max_retries = -1;
  EXPECT_STREQ(p.validate(), "max_retries");
  p = FsmParams{};
  p.compensation_height_m = 1.0;  // below the tracking height: compensation could never start
  EXPECT_STREQ(p.validate(), "compensation_height_m");
}

}  // namespace
}  // namespace deckland

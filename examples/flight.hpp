// examples/flight.hpp — shared by deckland-sim and deckland-campaign: the
// controllers to compare, command-line values, and one simulated flight.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "cli.hpp"
#include "deckland/fsm/landing_fsm.hpp"
#include "deckland/sim/scenario.hpp"
#include "deckland/sim/world.hpp"  // sim::TickRecord (parsed, not instantiated, here)

namespace deckland::examples {

enum class ControllerKind { Deckland, Paper, Baseline };

inline const char* to_string(ControllerKind k) {
  switch (k) {
    case ControllerKind::Deckland: return "deckland";
    case ControllerKind::Paper: return "paper";
    case ControllerKind::Baseline: return "baseline";
  }
  return "?";
}

inline bool parse_controller(const std::string& s, ControllerKind& k) {
  if (s == "deckland") k = ControllerKind::Deckland;
  else if (s == "paper") k = ControllerKind::Paper;
  else if (s == "baseline") k = ControllerKind::Baseline;
  else return false;
  return true;
}

/// "all", "none" or a comma list of fault names (see sim::Faults).
inline bool parse_faults(const std::string& s, sim::Faults& f) {
  f = sim::Faults{};
  if (s == "none") return true;
  if (s == "all") {
    f = sim::Faults::all();
    return true;
  }
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t comma = s.find(',', start);
    const std::string name = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (name == "vision-dropouts") f.vision_dropouts = true;
    else if (name == "false-detections") f.false_detections = true;
    else if (name == "pose-flips") f.pose_flips = true;
    else if (name == "range-spikes") f.range_spike_bursts = true;
    else if (name == "range-dropouts") f.range_dropout_bursts = true;
    else if (name == "latency") f.random_latency = true;
    else if (name == "gnss-jump") f.gnss_jump = true;
    else if (name == "gusts") f.strong_gusts = true;
    else return false;
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return true;
}
/// "off", "deck" or "deck-measured" (see sim::DeckOracle: a diagnostic bound, not a way to land).
inline bool parse_deck_oracle(const std::string& s, sim::DeckOracle& o) {
  for (sim::DeckOracle v : {sim::DeckOracle::Off, sim::DeckOracle::Vertical, sim::DeckOracle::VerticalMeasured}) {
    if (s == sim::to_string(v)) {
      o = v;
      return true;
    }
  }
  return false;
}

inline const char* kFaultNames =
    "vision-dropouts,false-detections,pose-flips,range-spikes,range-dropouts,latency,gnss-jump,gusts";

struct FlightOptions {
  sim::Scenario scenario{};
  ControllerKind controller = ControllerKind::Deckland;
  bool rendered_camera = false;
  /// deckland only: LandingParams::deck_accel_prediction on (the deck acceleration predictor's
  /// acceleration fed forward; off by default)
  bool deck_accel_prediction = false;
  /// deckland only: the heave filter's second-order deck acceleration model
  /// (HeaveFilterParams::deck_accel_model = SecondOrder; Singer by default)
  bool heave_second_order = false;
};

struct FlightOutput {
  sim::FlightResult result{};
  std::vector<LandingEvent> events;
  double wall_s = 0.0;
  double rendered_frame_ms = 0.0;  ///< mean render + detect time per frame (rendered camera)
  /// deckland and paper: positions the pad track took back (PadTracker::retractions()); baseline: 0
  std::uint32_t pad_retractions = 0;
};

/// Flies one landing. `on_tick` is called once per control tick (50 Hz) with
/// the tick's record, `on_event` for each transition as it is taken. Defined
/// in flight.cpp, compiled once for every program that flies.
FlightOutput fly(const FlightOptions& o, const std::function<void(const sim::TickRecord&)>& on_tick,
                 const std::function<void(const LandingEvent&)>& on_event);

}  // namespace deckland::examples

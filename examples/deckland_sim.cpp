// deckland-sim: one simulated landing on a heaving, drifting catamaran.
//
//   deckland-sim [--seed N] [--sea-state S | --hs M] [--drift MPS] [--drift-dir DEG]
//                [--transit MPS] [--wind MPS] [--wind-dir DEG] [--gust MPS] [--latency S]
//                [--start-offset M] [--duration S] [--controller deckland|paper|baseline]
//                [--camera geometric|rendered] [--faults all|none|LIST] [--replay FILE]
//                [--oracle off|deck|deck-measured] [--pad-oracle] [--accel-predictor]
//                [--second-order-heave] [--csv FILE] [--json]
//                [--plot FILE.png] [--quiet] [--help]
//
// Defaults reproduce the paper's reported run: sea state 3, lateral drift
// 0.21 m/s, the pad out of view at the rendezvous so the search runs.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "flight.hpp"

namespace {

using namespace deckland;
using examples::ControllerKind;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

void usage(std::FILE* f) {
  std::fprintf(f,
               "usage: deckland-sim [options]\n"
               "  --seed N              random seed (default 1); the same seed gives the same flight\n"
               "  --sea-state S         WMO sea state 0-6 (default 3), or\n"
               "  --hs M                significant wave height, m\n"
               "  --drift MPS           vessel drift speed, m/s (default 0.21, the paper's run)\n"
               "  --drift-dir DEG       drift direction relative to the heading (default 90: to starboard)\n"
               "  --transit MPS         vessel forward speed, m/s (default 0)\n"
               "  --wind MPS            mean wind, m/s (default 0)\n"
               "  --wind-dir DEG        where the wind blows toward, NED (default 0)\n"
               "  --gust MPS            gust standard deviation, m/s (default 0)\n"
               "  --latency S           camera latency, s (default 0.05)\n"
               "  --start-offset M      vessel GNSS bias: rendezvous this far from the pad (default 6)\n"
               "  --duration S          simulated time limit, s (default 300)\n"
               "  --controller NAME     deckland (default), paper (as published) or baseline (stock precland)\n"
               "  --camera MODE         geometric (default) or rendered (real AprilTag detector on rendered frames)\n"
               "  --faults LIST         all, none, or a comma list of: %s\n"
               "  --replay FILE         vessel telemetry CSV: t,north,east,down,roll,pitch,yaw (rad); heave added\n"
               "  --oracle MODE         off (default), deck or deck-measured: the TRUE deck vertical motion fed\n"
               "                        forward in Compensation (a diagnostic bound; see deckland-campaign --help)\n"
               "  --pad-oracle          the TRUE pad horizontal acceleration fed forward in Compensation (a\n"
               "                        diagnostic bound for the touchdown offset; see deckland-campaign --help)\n"
               "  --accel-predictor     deckland feeds the deck acceleration predictor's acceleration forward\n"
               "                        (LandingParams::deck_accel_prediction, off by default)\n"
               "  --second-order-heave  deckland's heave filter models the deck acceleration as a second-order\n"
               "                        low-pass (HeaveFilterParams::deck_accel_model = SecondOrder; Singer by default)\n"
               "  --csv FILE            one row per control tick\n"
               "  --json                print the result as one JSON object on stdout\n"
               "  --plot FILE.png       draw the paper's Section 5.1 figures (needs /usr/bin/python3 + matplotlib)\n"
               "  --quiet               no per-transition lines\n"
               "  --help                this text\n",
               examples::kFaultNames);
}

[[noreturn]] void fail(const std::string& msg) {
  std::fprintf(stderr, "deckland-sim: %s\n", msg.c_str());
  std::exit(2);
}

std::string cell_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

bool read_replay(const std::string& path, std::vector<sim::TelemetrySample>& out, std::string& err) {
  std::ifstream in(path);
  if (!in) {
    err = "cannot read '" + path + "'";
    return false;
  }
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // a CRLF file
    if (line.empty() || line[0] == '#') continue;
    if (line.find_first_of("abcdfghijklmnopqrsuvwxyz") != std::string::npos && out.empty()) continue;  // header
    std::stringstream ss(line);
    std::string cell;
    double v[7];
    int k = 0;
    while (k < 7 && std::getline(ss, cell, ',')) {
      if (!examples::parse_double(cell, v[k])) break;
      ++k;
    }
    if (k != 7) {
      err = path + ":" + std::to_string(lineno) + ": expected 7 numbers (t,north,east,down,roll,pitch,yaw)";
      return false;
    }
    if (!out.empty() && !(v[0] > out.back().t_s)) {
      err = path + ":" + std::to_string(lineno) + ": time " + cell_text(v[0]) + " s is not after the previous sample's " +
            cell_text(out.back().t_s) + " s (the log's times must increase)";
      return false;
    }
    sim::TelemetrySample s;
    s.t_s = v[0];
    s.north_m = v[1];
    s.east_m = v[2];
    s.down_m = v[3];
    s.roll_rad = v[4];
    s.pitch_rad = v[5];
    s.yaw_rad = v[6];
    out.push_back(s);
  }
  if (out.size() < 2) {
    err = path + ": fewer than two samples";
    return false;
  }
  return true;
}

std::string json_escape(const char* s) {
  std::string o;
  for (; *s; ++s) {
    if (*s == '"' || *s == '\\') o += '\\';
    o += *s;
  }
  return o;
}

std::string num(double v, int prec = 3) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  examples::FlightOptions o;
  std::string csv_path, plot_path, replay_path;
  bool json = false, quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      usage(stdout);
      return 0;
    }
    if (flag == "--json") {
      json = true;
      continue;
    }
    if (flag == "--quiet") {
      quiet = true;
      continue;
    }
    if (flag == "--second-order-heave") {
      o.heave_second_order = true;
      continue;
    }
    if (flag == "--accel-predictor") {
      o.deck_accel_prediction = true;
      continue;
    }
    if (flag == "--pad-oracle") {
      o.scenario.pad_oracle = true;
      continue;
    }
    if (i + 1 >= argc) fail("flag '" + flag + "' is unknown or needs a value (see --help)");
    const std::string val = argv[++i];
    double d = 0.0;
    std::uint64_t u = 0;
    const auto need_double = [&](double lo, double hi) {
      if (!examples::parse_double(val, d) || d < lo || d > hi) {
        fail("bad value '" + val + "' for " + flag + " (a number in [" + num(lo, 2) + ", " + num(hi, 2) + "])");
      }
      return d;
    };
    if (flag == "--seed") {
      if (!examples::parse_uint(val, u)) fail("bad value '" + val + "' for --seed (a non-negative integer)");
      o.scenario.seed = u;
    } else if (flag == "--sea-state") {
      if (!examples::parse_uint(val, u) || u > 6) fail("bad value '" + val + "' for --sea-state (0 to 6)");
      o.scenario.hs_m = sim::significant_wave_height_m(static_cast<int>(u));
    } else if (flag == "--hs") {
      o.scenario.hs_m = need_double(0.0, 6.0);
    } else if (flag == "--drift") {
      o.scenario.drift_mps = need_double(0.0, 3.0);
    } else if (flag == "--drift-dir") {
      o.scenario.drift_direction_rad = need_double(-360.0, 360.0) * kDeg;
    } else if (flag == "--transit") {
      o.scenario.transit_mps = need_double(0.0, 5.0);
    } else if (flag == "--wind") {
      o.scenario.wind_mps = need_double(0.0, 20.0);
    } else if (flag == "--wind-dir") {
      o.scenario.wind_direction_rad = need_double(-360.0, 360.0) * kDeg;
    } else if (flag == "--gust") {
      o.scenario.gust_mps = need_double(0.0, 10.0);
    } else if (flag == "--latency") {
      o.scenario.latency_s = need_double(0.0, 0.45);
    } else if (flag == "--start-offset") {
      o.scenario.start_offset_m = need_double(0.0, 50.0);
    } else if (flag == "--duration") {
      o.scenario.duration_s = need_double(1.0, 3600.0);
    } else if (flag == "--controller") {
      if (!examples::parse_controller(val, o.controller))
        fail("bad value '" + val + "' for --controller (deckland, paper or baseline)");
    } else if (flag == "--camera") {
      if (val == "geometric") {
        o.rendered_camera = false;
      } else if (val == "rendered") {
#if defined(DECKLAND_EXAMPLES_HAVE_APRILTAG)
        o.rendered_camera = true;
#else
        fail("--camera rendered needs libapriltag (this build has none)");
#endif
      } else {
        fail("bad value '" + val + "' for --camera (geometric or rendered)");
      }
    } else if (flag == "--faults") {
      if (!examples::parse_faults(val, o.scenario.faults))
        fail("bad value '" + val + "' for --faults (all, none or a comma list of " + examples::kFaultNames + ")");
    } else if (flag == "--oracle") {
      if (!examples::parse_deck_oracle(val, o.scenario.deck_oracle))
        fail("bad value '" + val + "' for --oracle (off, deck, deck-measured)");
    } else if (flag == "--replay") {
      replay_path = val;
    } else if (flag == "--csv") {
      csv_path = val;
    } else if (flag == "--plot") {
      plot_path = examples::plot_file(val);
    } else {
      fail("unknown flag '" + flag + "' (see --help)");
    }
  }
  if (!replay_path.empty() && o.scenario.deck_oracle != sim::DeckOracle::Off)
    fail("--oracle takes no --replay (a replayed deck's velocity is constant between its log samples)");
  if (!replay_path.empty() && o.scenario.pad_oracle)
    fail("--pad-oracle takes no --replay (a replayed deck's velocity is constant between its log samples)");
  if (!replay_path.empty()) {
    std::string err;
    if (!read_replay(replay_path, o.scenario.replay, err)) fail("--replay: " + err);
  }
  // a plot needs the per-tick log
  std::string csv_file = csv_path;
  if (!plot_path.empty() && csv_file.empty()) csv_file = plot_path + ".csv";
  std::FILE* csv = nullptr;
  if (!csv_file.empty()) {
    csv = std::fopen(csv_file.c_str(), "w");
    if (csv == nullptr) fail("cannot write '" + csv_file + "'");
    std::fprintf(csv,
                 "t,state,uav_n,uav_e,uav_d,uav_vn,uav_ve,uav_vd,sp_n,sp_e,sp_d,sp_vn,sp_ve,sp_vd,deck_n,deck_e,deck_d,"
                 "deck_vn,deck_ve,deck_vd,deck_roll,deck_pitch,deck_yaw,tags_seen,range_m,rel_vz_est,rel_vz_true,"
                 "height_est,height_true,motors_off,deck_vd_est,autopilot_vd_ff,autopilot_ad_ff,deck_oracle,comp_phase,"
                 "blind_hold,deck_accel_pred,autopilot_an_ff,autopilot_ae_ff,backoff_reason,dead_zone_floor,dead_zone_ceiling,"
                 "nav_n,nav_e,pad_est_n,pad_est_e,pad_oracle\n");
  }
  if (!quiet && !json) {
    std::printf("deckland-sim: seed %llu, Hs %.2f m, drift %.2f m/s, controller %s, camera %s\n",
                static_cast<unsigned long long>(o.scenario.seed), o.scenario.hs_m, o.scenario.drift_mps,
                examples::to_string(o.controller), o.rendered_camera ? "rendered" : "geometric");
    if (o.scenario.deck_oracle != sim::DeckOracle::Off)
      std::printf("deck oracle '%s': the TRUE deck vertical motion fed forward (a diagnostic bound, not a landing)\n",
                  sim::to_string(o.scenario.deck_oracle));
    if (o.scenario.pad_oracle)
      std::printf("pad oracle: the TRUE pad horizontal acceleration fed forward (a diagnostic bound, not a landing)\n");
    if (o.heave_second_order) std::printf("heave filter: second-order deck acceleration model\n");
  }
  const auto on_tick = [&](const sim::TickRecord& r) {
    if (csv == nullptr) return;
    std::fprintf(csv,
                 "%.3f,%s,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%s,%s,%s,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,"
                 "%.5f,%d,%s,%s,%.4f,%s,%.4f,%d,%s,%s,%s,%d,%d,%d,%d,%s,%s,%s,%d,%d,%.4f,%.4f,%s,%s,%d\n",
                 r.t_s, to_string(r.state), r.uav_ned.x(), r.uav_ned.y(), r.uav_ned.z(), r.uav_v_ned.x(),
                 r.uav_v_ned.y(), r.uav_v_ned.z(), r.sp_ned.x(), r.sp_ned.y(), r.sp_ned.z(),
                 num(r.sp_v_ff_ned.x(), 4).c_str(), num(r.sp_v_ff_ned.y(), 4).c_str(), num(r.sp_v_ff_ned.z(), 4).c_str(),
                 r.pad_ned.x(), r.pad_ned.y(), r.pad_ned.z(), r.pad_v_ned.x(), r.pad_v_ned.y(), r.pad_v_ned.z(),
                 r.deck_rpy.x(), r.deck_rpy.y(), r.deck_rpy.z(), r.tags_seen, num(r.range_m, 4).c_str(),
                 num(r.rel_vz_est, 4).c_str(), r.rel_vz_true, num(r.height_est, 4).c_str(), r.height_true,
                 r.motors_off ? 1 : 0, num(r.deck_vz_est, 4).c_str(), num(r.autopilot_v_ff_ned.z(), 4).c_str(),
                 num(r.autopilot_a_ff_ned.z(), 4).c_str(), r.deck_oracle_active ? 1 : 0, r.compensation_phase,
                 r.blind_hold ? 1 : 0, r.deck_accel_predicted ? 1 : 0, num(r.autopilot_a_ff_ned.x(), 4).c_str(),
                 num(r.autopilot_a_ff_ned.y(), 4).c_str(), to_string(r.backoff_reason), r.dead_zone_floor ? 1 : 0,
                 r.dead_zone_ceiling ? 1 : 0, r.nav_ned.x(), r.nav_ned.y(), num(r.pad_est_xy.x(), 4).c_str(),
                 num(r.pad_est_xy.y(), 4).c_str(), r.pad_oracle_active ? 1 : 0);
  };
  const auto on_event = [&](const LandingEvent& e) {
    if (quiet || json) return;
    char why[128];
    std::printf("t=%6.1f s  %s -> %s  (%s)\n", e.t, to_string(e.from), to_string(e.to), describe_reason(e, why, sizeof why));
  };
  const examples::FlightOutput out = examples::fly(o, on_tick, on_event);
  if (csv != nullptr && !examples::close_output(csv)) {
    std::fprintf(stderr, "deckland-sim: writing '%s' failed\n", csv_file.c_str());
    return 1;
  }
  const sim::FlightResult& r = out.result;
  const sim::Touchdown& td = r.touchdown;
  const double speedup = out.wall_s > 0.0 ? r.sim_time_s / out.wall_s : 0.0;
  if (json) {
    std::printf("{\"outcome\":\"%s\",\"landed\":%s,\"time_to_land_s\":%s,\"touchdown_offset_m\":%s,"
                "\"touchdown_rel_vz_mps\":%s,\"touchdown_tilt_deg\":%s,\"retries\":%d,\"pad_retractions\":%u,\"sim_time_s\":%s,"
                "\"wall_time_s\":%s,\"speedup\":%s,\"seed\":%llu,\"controller\":\"%s\",\"deck_oracle\":\"%s\",\"pad_oracle\":%s,\"accel_predictor\":%s,\"second_order_heave\":%s,\"transitions\":[",
                sim::to_string(r.outcome), r.landed() ? "true" : "false", num(r.time_to_land_s, 2).c_str(),
                num(td.offset_m, 4).c_str(), num(td.rel_vz_mps, 4).c_str(), num(td.tilt_deg, 2).c_str(), r.retries,
                static_cast<unsigned>(out.pad_retractions), num(r.sim_time_s, 2).c_str(), num(out.wall_s, 4).c_str(), num(speedup, 0).c_str(),
                static_cast<unsigned long long>(o.scenario.seed), examples::to_string(o.controller),
                sim::to_string(o.scenario.deck_oracle), o.scenario.pad_oracle ? "true" : "false",
                o.deck_accel_prediction ? "true" : "false",
                o.heave_second_order ? "true" : "false");
    for (std::size_t i = 0; i < out.events.size(); ++i) {
      const LandingEvent& e = out.events[i];
      char why[128];
      std::printf("%s{\"t\":%s,\"from\":\"%s\",\"to\":\"%s\",\"reason\":\"%s\"}", i ? "," : "", num(e.t, 2).c_str(),
                  to_string(e.from), to_string(e.to), json_escape(describe_reason(e, why, sizeof why)).c_str());
    }
    std::printf("]}\n");
  } else {
    std::printf("outcome: %s\n", sim::to_string(r.outcome));
    if (td.happened) {
      std::printf("  time to land      %s s\n", num(r.time_to_land_s, 1).c_str());
      std::printf("  touchdown offset  %.3f m from the pad centre (%.3f m forward, %.3f m to starboard)\n", td.offset_m,
                  td.gear_platform_m.x(), td.gear_platform_m.y());
      std::printf("  relative vertical speed at contact  %.2f m/s\n", td.rel_vz_mps);
      std::printf("  deck tilt at contact  %.1f deg\n", td.tilt_deg);
    }
    std::printf("  retries  %d\n", r.retries);
    if (o.controller != examples::ControllerKind::Baseline)
      std::printf("  pad track retractions  %u\n", static_cast<unsigned>(out.pad_retractions));
    std::printf("  %.1f s simulated in %.3f s: %.0f x real time%s\n", r.sim_time_s, out.wall_s, speedup,
                o.rendered_camera ? " (rendered frames, real detector)" : "");
  }
  if (!plot_path.empty()) {
    const std::string cmd = examples::plot_command(argv[0], "plot_landing.py", csv_file, plot_path);
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "deckland-sim: plotting failed (%s)\n", cmd.c_str());
      return 1;
    }
    if (!json) std::printf("  plot written to %s\n", plot_path.c_str());
  }
  return 0;
}

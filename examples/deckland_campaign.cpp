// deckland-campaign: many simulated landings over a grid of conditions.
//
//   deckland-campaign [--sea-state LIST] [--hs LIST] [--drift LIST] [--drift-dir LIST(deg)]
//                     [--transit LIST] [--wind LIST] [--wind-max M] [--gust-max M] [--latency LIST]
//                     [--runs N] [--seed-base N] [--controller LIST] [--faults all|none|LIST]
//                     [--oracle off|deck|deck-measured] [--pad-oracle] [--accel-predictor]
//                     [--second-order-heave] [--jobs N] [--json FILE|-] [--plot FILE.png] [--quiet] [--help]
//
// Every cell of the grid (controller x sea state x drift x drift direction x
// transit x wind x latency) is flown with --runs seeds. Per run, with
// --wind-max, the mean wind is drawn in [0, M] toward a random direction (and
// gusts in [0, --gust-max]). One set of Params per controller for every cell.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "flight.hpp"

namespace {

using namespace deckland;
using examples::ControllerKind;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

[[noreturn]] void fail(const std::string& msg) {
  std::fprintf(stderr, "deckland-campaign: %s\n", msg.c_str());
  std::exit(2);
}

void usage() {
  std::printf(
      "usage: deckland-campaign [options]   (LIST = comma-separated values)\n"
      "  --sea-state LIST     WMO sea states 0-6 (default 3)\n"
      "  --hs LIST            significant wave heights, m (instead of --sea-state)\n"
      "  --drift LIST         vessel drift speeds, m/s (default 0.21)\n"
      "  --drift-dir LIST     drift directions relative to the heading, deg (default 90)\n"
      "  --transit LIST       vessel forward speeds, m/s (default 0)\n"
      "  --wind LIST          mean wind speeds, m/s (default 0); or\n"
      "  --wind-max M         per run a mean wind drawn in [0, M] m/s, random direction\n"
      "  --gust-max M         per run a gust sd drawn in [0, M] m/s (default 0)\n"
      "  --latency LIST       camera latencies, s (default 0.05)\n"
      "  --runs N             seeds per cell (default 20)\n"
      "  --seed-base N        first seed (default 1)\n"
      "  --controller LIST    deckland, paper, baseline (default deckland)\n"
      "  --faults LIST        all, none (default) or a comma list of: %s\n"
      "  --oracle MODE        off (default); deck: the TRUE deck vertical velocity and acceleration\n"
      "                       fed forward in Compensation instead of the estimate; deck-measured: the\n"
      "                       same only while the range sensor is beyond its dead zone. A diagnostic\n"
      "                       bound on what estimation costs, not a way to land\n"
      "  --pad-oracle         the TRUE pad horizontal acceleration fed forward in Compensation instead of\n"
      "                       deckland's estimate (times 1 + the simulated autopilot's velocity D gain,\n"
      "                       which it needs to follow it exactly): the same kind of bound, for the\n"
      "                       touchdown offset\n"
      "  --accel-predictor    deckland feeds the deck acceleration predictor's acceleration forward\n"
      "                       (LandingParams::deck_accel_prediction, off by default)\n"
      "  --second-order-heave deckland's heave filter models the deck acceleration as a second-order\n"
      "                       low-pass (HeaveFilterParams::deck_accel_model = SecondOrder; Singer by default)\n"
      "  --jobs N             worker threads (default: all cores)\n"
      "  --json FILE          write every run and every cell as JSON (- = stdout, the table then on\n"
      "                       stderr); each run carries the deckland-sim command that flies it again\n"
      "                       (\"replay\"). The file is opened before any landing is flown\n"
      "  --plot FILE.png      heat map of the success rate per cell and touchdown scatter\n"
      "                       (/usr/bin/python3 with python3-matplotlib)\n"
      "  --quiet              no progress bar\n",
      examples::kFaultNames);
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t c = s.find(',', start);
    out.push_back(s.substr(start, c == std::string::npos ? std::string::npos : c - start));
    if (c == std::string::npos) break;
    start = c + 1;
  }
  return out;
}

std::vector<double> doubles(const std::string& flag, const std::string& s, double lo, double hi) {
  std::vector<double> out;
  for (const std::string& item : split(s)) {
    double v = 0.0;
    if (!examples::parse_double(item, v) || v < lo || v > hi) {
      fail("bad value '" + item + "' in " + flag + " (numbers in [" + std::to_string(lo) + ", " + std::to_string(hi) + "])");
    }
    out.push_back(v);
  }
  return out;
}

struct Cell {
  ControllerKind controller = ControllerKind::Deckland;
  int sea_state = -1;  ///< -1 when given by --hs
  double hs = 0, drift = 0, drift_dir_deg = 0, transit = 0, wind = 0, latency = 0;
};

struct Run {
  std::size_t cell = 0;
  std::uint64_t seed = 0;
  double wind = 0, wind_dir = 0, gust = 0;
  examples::FlightOutput out;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double idx = p * double(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(idx));
  const std::size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (idx - double(lo)) * (v[hi] - v[lo]);
}

/// Wilson score interval for k successes in n trials (95 %).
void wilson(int k, int n, double& lo, double& hi) {
  if (n == 0) {
    lo = 0;
    hi = 1;
    return;
  }
  const double z = 1.959963984540054, p = double(k) / n, z2n = z * z / n;
  const double c = (p + z2n / 2) / (1 + z2n), h = z * std::sqrt(p * (1 - p) / n + z2n / (4.0 * n)) / (1 + z2n);
  lo = std::max(0.0, c - h);
  hi = std::min(1.0, c + h);
}

std::string num(double v, int prec = 3) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sea_states{3};
  std::vector<double> hs_list, drifts{0.21}, drift_dirs{90.0}, transits{0.0}, winds{0.0}, latencies{0.05};
  std::vector<ControllerKind> controllers{ControllerKind::Deckland};
  double wind_max = -1, gust_max = 0;
  int runs = 20;
  std::uint64_t seed_base = 1;
  unsigned jobs = std::max(1u, std::thread::hardware_concurrency());
  sim::Faults faults;
  sim::DeckOracle oracle = sim::DeckOracle::Off;
  std::string json_path, plot_path;
  bool quiet = false, accel_predictor = false, second_order_heave = false, pad_oracle = false;
  std::string faults_arg = "none", oracle_arg = "off";
  bool seen_sea_state = false, seen_hs = false, seen_wind = false;
  // a flag that takes one number, not a list
  const auto one_double = [&](const std::string& flag, const std::string& val, double lo, double hi) {
    const std::vector<double> v = doubles(flag, val, lo, hi);
    if (v.size() != 1) fail("'" + flag + "' takes one value, not a list ('" + val + "')");
    return v.front();
  };
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      usage();
      return 0;
    }
    if (flag == "--quiet") {
      quiet = true;
      continue;
    }
    if (flag == "--accel-predictor") {
      accel_predictor = true;
      continue;
    }
    if (flag == "--pad-oracle") {
      pad_oracle = true;
      continue;
    }
    if (flag == "--second-order-heave") {
      second_order_heave = true;
      continue;
    }
    if (i + 1 >= argc) fail("flag '" + flag + "' is unknown or needs a value (see --help)");
    const std::string val = argv[++i];
    if (flag == "--sea-state") {
      seen_sea_state = true;
      sea_states.clear();
      for (double v : doubles(flag, val, 0, 6)) {
        if (v != std::floor(v)) fail("bad value '" + val + "' in --sea-state (integers 0-6)");
        sea_states.push_back(static_cast<int>(v));
      }
    } else if (flag == "--hs") {
      seen_hs = true;
      hs_list = doubles(flag, val, 0, 6);
    } else if (flag == "--drift") {
      drifts = doubles(flag, val, 0, 3);
    } else if (flag == "--drift-dir") {
      drift_dirs = doubles(flag, val, -360, 360);
    } else if (flag == "--transit") {
      transits = doubles(flag, val, 0, 5);
    } else if (flag == "--wind") {
      seen_wind = true;
      winds = doubles(flag, val, 0, 20);
    } else if (flag == "--wind-max") {
      wind_max = one_double(flag, val, 0, 20);
    } else if (flag == "--gust-max") {
      gust_max = one_double(flag, val, 0, 10);
    } else if (flag == "--latency") {
      latencies = doubles(flag, val, 0, 0.45);
    } else if (flag == "--runs") {
      std::uint64_t u = 0;
      if (!examples::parse_uint(val, u) || u < 1 || u > 100000) fail("bad value '" + val + "' for --runs (1-100000)");
      runs = static_cast<int>(u);
    } else if (flag == "--seed-base") {
      if (!examples::parse_uint(val, seed_base)) fail("bad value '" + val + "' for --seed-base");
    } else if (flag == "--jobs") {
      std::uint64_t u = 0;
      if (!examples::parse_uint(val, u) || u < 1 || u > 256) fail("bad value '" + val + "' for --jobs (1-256)");
      jobs = static_cast<unsigned>(u);
    } else if (flag == "--controller") {
      controllers.clear();
      for (const std::string& c : split(val)) {
        ControllerKind k;
        if (!examples::parse_controller(c, k)) fail("bad value '" + c + "' in --controller (deckland, paper, baseline)");
        controllers.push_back(k);
      }
    } else if (flag == "--faults") {
      if (!examples::parse_faults(val, faults)) fail("bad value '" + val + "' for --faults");
      faults_arg = val;
    } else if (flag == "--oracle") {
      if (!examples::parse_deck_oracle(val, oracle)) fail("bad value '" + val + "' for --oracle (off, deck, deck-measured)");
      oracle_arg = val;
    } else if (flag == "--json") {
      json_path = val;
    } else if (flag == "--plot") {
      plot_path = examples::plot_file(val);
    } else {
      fail("unknown flag '" + flag + "' (see --help)");
    }
  }
  if (seen_sea_state && seen_hs) fail("--sea-state and --hs exclude each other (--hs sets the wave height itself)");
  if (seen_wind && wind_max >= 0) fail("--wind and --wind-max exclude each other (--wind-max draws each run's wind)");
  if (json_path == "-" && !plot_path.empty()) fail("--plot needs the JSON in a file: --json FILE, not -");
  // the outputs are opened before any landing is flown: a path that cannot be written fails now
  std::string json_file = json_path;
  if (!plot_path.empty() && json_file.empty()) json_file = plot_path + ".json";
  std::FILE* json_out = nullptr;
  if (!json_file.empty() && json_file != "-") {
    json_out = std::fopen(json_file.c_str(), "w");
    if (json_out == nullptr) fail("cannot write '" + json_file + "'");
  }
  // with the JSON on stdout the table goes to stderr
  std::FILE* const table = json_file == "-" ? stderr : stdout;
  // the grid
  std::vector<Cell> cells;
  std::vector<std::pair<int, double>> seas;
  if (!hs_list.empty()) {
    for (double h : hs_list) seas.push_back({-1, h});
  } else {
    for (int s : sea_states) seas.push_back({s, sim::significant_wave_height_m(s)});
  }
  for (ControllerKind c : controllers)
    for (const auto& sea : seas)
      for (double d : drifts)
        for (double dd : drift_dirs)
          for (double tr : transits)
            for (double w : winds)
              for (double l : latencies) cells.push_back({c, sea.first, sea.second, d, dd, tr, w, l});
  std::vector<Run> work;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    for (int r = 0; r < runs; ++r) {
      Run run;
      run.cell = c;
      run.seed = seed_base + static_cast<std::uint64_t>(r);
      // per-run wind, drawn from the seed (the same for every controller: a paired comparison)
      sim::Rng wr(run.seed * 7919u + 17u);
      run.wind = wind_max >= 0 ? wr.uniform(0.0, wind_max) : cells[c].wind;
      run.wind_dir = wr.uniform(-3.14159265358979, 3.14159265358979);
      run.gust = gust_max > 0 ? wr.uniform(0.0, gust_max) : 0.0;
      work.push_back(run);
    }
  }
  // fly, in parallel
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex print_mutex;
  const auto t0 = std::chrono::steady_clock::now();
  const auto worker = [&]() {
    while (true) {
      const std::size_t i = next.fetch_add(1);
      if (i >= work.size()) return;
      Run& run = work[i];
      const Cell& c = cells[run.cell];
      examples::FlightOptions o;
      o.controller = c.controller;
      o.scenario.seed = run.seed;
      o.scenario.hs_m = c.hs;
      o.scenario.drift_mps = c.drift;
      o.scenario.drift_direction_rad = c.drift_dir_deg * kDeg;
      o.scenario.transit_mps = c.transit;
      o.scenario.wind_mps = run.wind;
      o.scenario.wind_direction_rad = run.wind_dir;
      o.scenario.gust_mps = run.gust;
      o.scenario.latency_s = c.latency;
      o.scenario.faults = faults;
      o.scenario.deck_oracle = oracle;
      o.scenario.pad_oracle = pad_oracle;
      o.deck_accel_prediction = accel_predictor;
      o.heave_second_order = second_order_heave;
      run.out = examples::fly(o, [](const sim::TickRecord&) {}, [](const LandingEvent&) {});
      const std::size_t n = done.fetch_add(1) + 1;
      if (!quiet) {
        std::lock_guard<std::mutex> lock(print_mutex);
        const int width = 40, filled = static_cast<int>(double(width) * double(n) / double(work.size()));
        std::fprintf(stderr, "\r[%.*s%*s] %zu/%zu", filled, "########################################", width - filled, "",
                     n, work.size());
        std::fflush(stderr);
      }
    }
  };
  std::vector<std::thread> pool;
  const unsigned threads = std::min<unsigned>(jobs, static_cast<unsigned>(work.size()));
  for (unsigned j = 0; j < threads; ++j) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!quiet) std::fprintf(stderr, "\n");
  // per cell
  if (accel_predictor)
    std::fprintf(table, "deckland with the deck acceleration predictor (LandingParams::deck_accel_prediction)\n");
  if (second_order_heave)
    std::fprintf(table, "deckland's heave filter with the second-order deck acceleration model (DeckAccelModel::SecondOrder)\n");
  if (oracle != sim::DeckOracle::Off)
    std::fprintf(table, "deck oracle '%s': the TRUE deck vertical motion fed forward to deckland (a diagnostic bound, not a\n"
                "landing; paper and baseline send no vertical deck feed-forward and are unchanged)\n",
                sim::to_string(oracle));
  if (pad_oracle)
    std::fprintf(table, "pad oracle: the TRUE pad horizontal acceleration fed forward to deckland (a diagnostic bound, not a\n"
                "landing; paper and baseline are unchanged)\n");
  std::fprintf(table, "%-9s %-5s %-5s %-6s %-5s %-5s %-6s | %-6s %-13s | %-4s %-4s %-4s %-4s %-4s %-4s | %-11s | %-11s | %-5s\n",
              "ctrl", "Hs", "drift", "dir", "trans", "wind", "lat", "landed", "95% interval", "land", "hard", "miss",
              "roll", "abrt", "tout", "offset p50/95", "relvz p50/95", "t p50");
  struct CellStats {
    int counts[sim::kOutcomeCount] = {};
    std::vector<double> offset, vz, ttl;
    double lo = 0, hi = 0;
  };
  std::vector<CellStats> stats(cells.size());
  for (const Run& r : work) {
    CellStats& s = stats[r.cell];
    const sim::FlightResult& f = r.out.result;
    ++s.counts[static_cast<int>(f.outcome)];
    if (f.touchdown.happened && f.touchdown.on_pad) {
      s.offset.push_back(f.touchdown.offset_m);
      s.vz.push_back(f.touchdown.rel_vz_mps);
      if (std::isfinite(f.time_to_land_s)) s.ttl.push_back(f.time_to_land_s);
    }
  }
  for (std::size_t c = 0; c < cells.size(); ++c) {
    CellStats& s = stats[c];
    const int n = runs, k = s.counts[0];
    wilson(k, n, s.lo, s.hi);
    const Cell& ce = cells[c];
    std::fprintf(table, "%-9s %-5.2f %-5.2f %-6.0f %-5.2f %-5s %-6.2f | %5.1f%% [%5.1f, %5.1f] | %-4d %-4d %-4d %-4d %-4d %-4d | %5.3f %5.3f | %5.2f %5.2f | %5.1f\n",
                examples::to_string(ce.controller), ce.hs, ce.drift, ce.drift_dir_deg, ce.transit,
                wind_max >= 0 ? ("<=" + num(wind_max, 0)).c_str() : num(ce.wind, 1).c_str(), ce.latency, 100.0 * k / n,
                100.0 * s.lo, 100.0 * s.hi, s.counts[0], s.counts[1], s.counts[2], s.counts[3], s.counts[4], s.counts[5],
                percentile(s.offset, 0.5), percentile(s.offset, 0.95), percentile(s.vz, 0.5), percentile(s.vz, 0.95),
                percentile(s.ttl, 0.5));
  }
  double sim_time = 0;
  for (const Run& r : work) sim_time += r.out.result.sim_time_s;
  std::fprintf(table, "%zu landings in %.1f s on %u threads: %.1f landings/s (%.0f s simulated, %.0f x real time)\n", work.size(),
              wall, threads, double(work.size()) / wall, sim_time, sim_time / wall);
  // JSON
  const auto write_json = [&](std::FILE* f) {
    std::fprintf(f, "{\"landings\":%zu,\"wall_s\":%s,\"landings_per_s\":%s,\"deck_oracle\":\"%s\",\"pad_oracle\":%s,\"accel_predictor\":%s,\"second_order_heave\":%s,\"cells\":[",
                 work.size(), num(wall, 2).c_str(), num(double(work.size()) / wall, 2).c_str(), sim::to_string(oracle),
                 pad_oracle ? "true" : "false",
                 accel_predictor ? "true" : "false", second_order_heave ? "true" : "false");
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const Cell& ce = cells[c];
      const CellStats& s = stats[c];
      std::fprintf(f,
                   "%s{\"controller\":\"%s\",\"sea_state\":%d,\"hs_m\":%s,\"drift_mps\":%s,\"drift_dir_deg\":%s,"
                   "\"transit_mps\":%s,\"wind_mps\":%s,\"latency_s\":%s,\"runs\":%d,\"landed\":%d,\"landed_ci95\":[%s,%s],"
                   "\"outcomes\":{",
                   c ? "," : "", examples::to_string(ce.controller), ce.sea_state, num(ce.hs).c_str(), num(ce.drift).c_str(),
                   num(ce.drift_dir_deg, 1).c_str(), num(ce.transit).c_str(),
                   wind_max >= 0 ? num(wind_max).c_str() : num(ce.wind).c_str(), num(ce.latency).c_str(), runs, s.counts[0],
                   num(s.lo, 4).c_str(), num(s.hi, 4).c_str());
      for (int o = 0; o < sim::kOutcomeCount; ++o) {
        std::fprintf(f, "%s\"%s\":%d", o ? "," : "", sim::to_string(static_cast<sim::Outcome>(o)), s.counts[o]);
      }
      std::fprintf(f, "},\"offset_p50_m\":%s,\"offset_p95_m\":%s,\"rel_vz_p50_mps\":%s,\"rel_vz_p95_mps\":%s,\"time_to_land_p50_s\":%s}",
                   num(percentile(s.offset, 0.5), 4).c_str(), num(percentile(s.offset, 0.95), 4).c_str(),
                   num(percentile(s.vz, 0.5), 4).c_str(), num(percentile(s.vz, 0.95), 4).c_str(),
                   num(percentile(s.ttl, 0.5), 2).c_str());
    }
    std::fprintf(f, "],\"runs\":[");
    for (std::size_t i = 0; i < work.size(); ++i) {
      const Run& r = work[i];
      const sim::FlightResult& fr = r.out.result;
      const Cell& c = cells[r.cell];
      // the deckland-sim command that flies this run again (its inputs to 17 digits)
      char replay[512];
      std::snprintf(replay, sizeof replay,
                    "deckland-sim --seed %llu --hs %.17g --drift %.17g --drift-dir %.17g --transit %.17g --wind %.17g "
                    "--wind-dir %.17g --gust %.17g --latency %.17g --controller %s --faults %s --oracle %s%s%s%s",
                    static_cast<unsigned long long>(r.seed), c.hs, c.drift, c.drift_dir_deg, c.transit, r.wind,
                    r.wind_dir / kDeg, r.gust, c.latency, examples::to_string(c.controller), faults_arg.c_str(),
                    oracle_arg.c_str(), pad_oracle ? " --pad-oracle" : "", accel_predictor ? " --accel-predictor" : "",
                    second_order_heave ? " --second-order-heave" : "");
      std::fprintf(f,
                   "%s{\"cell\":%zu,\"seed\":%llu,\"wind_mps\":%s,\"outcome\":\"%s\",\"offset_m\":%s,\"pad_x_m\":%s,"
                   "\"pad_y_m\":%s,\"rel_vz_mps\":%s,\"time_to_land_s\":%s,\"retries\":%d,\"replay\":\"%s\"}",
                   i ? "," : "", r.cell, static_cast<unsigned long long>(r.seed), num(r.wind, 2).c_str(),
                   sim::to_string(fr.outcome), num(fr.touchdown.offset_m, 4).c_str(),
                   fr.touchdown.happened ? num(fr.touchdown.gear_platform_m.x(), 4).c_str() : "null",
                   fr.touchdown.happened ? num(fr.touchdown.gear_platform_m.y(), 4).c_str() : "null",
                   num(fr.touchdown.rel_vz_mps, 4).c_str(), num(fr.time_to_land_s, 2).c_str(), fr.retries, replay);
    }
    std::fprintf(f, "]}\n");
  };
  if (json_file == "-") write_json(stdout);
  if (json_out != nullptr) {
    write_json(json_out);
    if (!examples::close_output(json_out)) {
      std::fprintf(stderr, "deckland-campaign: writing '%s' failed\n", json_file.c_str());
      return 1;
    }
  }
  if (!plot_path.empty()) {
    const std::string cmd = examples::plot_command(argv[0], "plot_campaign.py", json_file, plot_path);
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "deckland-campaign: plotting failed (%s)\n", cmd.c_str());
      return 1;
    }
    std::fprintf(table, "plot written to %s\n", plot_path.c_str());
  }
  return 0;
}

// deckland-deck-prediction: how well DeckPredictor (estimation/deck_predictor.hpp)
// predicts the deck's heave 1 s and 2 s ahead, in sea states 1..6.
//
//   deckland-deck-prediction [--seeds N] [--minutes M] [--skip S] [--model default|long] [--json]
//   deckland-deck-prediction --sway [--seeds N] [--minutes M]
//
// For every sea state and seed: the simulated catamaran (sim/vessel.hpp,
// default vessel, Pierson–Moskowitz sea of the sea state's representative Hs),
// the pad centre's true NED z sampled at 30 Hz with 1 cm Gaussian noise (as an
// ultrasonic-derived deck estimate would be) pushed into a DeckPredictor.
// After a 60-s warm-up, every 0.1 s, predict(t + 1) and predict(t + 2) are
// compared with the TRUE pad z 1 s and 2 s later; persistence (the current
// measurement held) is the baseline. --skip S starts the evaluation S s in
// instead (a landing has some 20-40 s of deck data when it times the
// touchdown); --model long evaluates a longer model than the controller's
// default (AR(64) on a 0.3-s grid: 19.2 s of history instead of 2.4 s), which
// needs minutes of data to fit. RMSE and std are pooled over the seeds
// (the std is the pad z's, about its per-seed mean, over the evaluated span).
// Dominant period: Tp of the spectrum (2 pi / omega_p) and the mean
// zero-upcrossing period Tz of the true pad z.
//
// --sway: the same for the pad's horizontal motion, as LandingController
// follows a pad lost from view (Params::sway_prediction): the pad centre's
// NED x and y at 30 Hz with 2 cm noise, about its mean drift (0.21 m/s; known
// here, estimated in the controller), each into a DeckPredictor; the 1-s and
// 2-s predictions against the truth, beside the coast the controller used
// before (the TRUE pad velocity extrapolated for 0.6 s, then the mean drift)
// and the mean drift alone.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "deckland/estimation/deck_predictor.hpp"
#include "deckland/landing_params.hpp"
#include "cli.hpp"
#include "deckland/sim/random.hpp"
#include "deckland/sim/sea_state.hpp"
#include "deckland/sim/vessel.hpp"

namespace {

using namespace deckland;

constexpr double kRateHz = 30.0;        // input rate
constexpr int kPerEval = 3;             // evaluate every 3rd input: 0.1 s
constexpr double kNoiseSd_m = 0.01;     // measurement noise
constexpr double kWarmup_s = 60.0;      // skipped before the evaluation (default of --skip)
constexpr int kLongOrder = 64;          // --model long: AR order (the class's largest) ...
constexpr double kLongPeriod_s = 0.3;   // ... and grid period: 19.2 s of history
constexpr int kAhead1 = 30;             // 1 s in inputs
constexpr int kAhead2 = 60;             // 2 s in inputs
constexpr double kVelAhead_s = 0.5;     // the velocity prediction: about the range sensor's blind zone at touchdown
constexpr int kAheadV = 15;             // ... in inputs
constexpr double kGoalRatio = 0.25;     // the aim: 1-s RMSE <= 25 % of the heave std

void usage(std::FILE* f) {
  std::fprintf(f,
               "usage: deckland-deck-prediction [--sway] [--seeds N] [--minutes M] [--skip S] [--model M] [--json]\n"
               "  1-s and 2-s heave prediction error of DeckPredictor on the simulated catamaran's\n"
               "  pad, sea states 1..6, 30 Hz input with 1 cm noise, first 60 s (--skip) skipped.\n"
               "  --seeds N     seeds per sea state, 1..1000 (default 5)\n"
               "  --minutes M   simulated minutes per seed, 2..600 (default 10)\n"
               "  --skip S      seconds of input before the evaluation starts, 5..600 (default 60; heave only)\n"
               "  --model M     default (the controller's DeckPredictor: AR(24), 0.1-s grid) or long\n"
               "                (AR(64), 0.3-s grid: 19.2 s of history; heave only)\n"
               "  --sway        the pad's horizontal motion instead (x, y about the drift, 2 cm noise)\n"
               "  --json        print JSON instead of the table (heave only)\n");
}

struct Row {
  int sea_state = 0;
  double hs_m = 0.0;
  double tp_s = 0.0;         // spectral peak period
  double tz_s = 0.0;         // mean zero-upcrossing period of the pad z
  double std_m = 0.0;        // pooled heave std
  double rmse1_m = 0.0;      // predictor, 1 s
  double rmse2_m = 0.0;      // predictor, 2 s
  double persist1_m = 0.0;   // persistence, 1 s
  double persist2_m = 0.0;   // persistence, 2 s
  double vstd_mps = 0.0;     // pooled sd of the pad's vertical velocity
  double vrmse_mps = 0.0;    // predictor's vertical velocity kVelAhead_s ahead (the blind zone's need)
  double vhold_mps = 0.0;    // the TRUE velocity now held kVelAhead_s
  double worst1_ratio = 0.0; // worst seed's 1-s RMSE / std
  double own1_m = 0.0;       // the predictor's own rmse_1s_m() at the end, mean over seeds
  int unhealthy_evals = 0;   // evaluations at which healthy() was false
  long evals = 0;
};

/// The simulated catamaran of one sea state and seed (the default vessel in a Pierson-Moskowitz sea of
/// the sea state's representative Hs) and the generator of its measurement noise.
struct SeededVessel {
  sim::Rng master;
  sim::VesselMotion vessel;
  sim::Rng noise;
  SeededVessel(int sea_state, long seed)
      : master(static_cast<std::uint64_t>(1000 * sea_state + seed)),
        vessel(params(sea_state), master.split(0)),
        noise(master.split(1)) {}
  static sim::VesselParams params(int sea_state) {
    sim::VesselParams vp;
    vp.waves = sim::WaveParams::from_sea_state(sea_state);
    return vp;
  }
};

template <class Predictor>
Row run_sea_state(int sea_state, long seeds, long minutes, double skip_s, const typename Predictor::Params& params) {
  Row row;
  row.sea_state = sea_state;
  row.hs_m = sim::significant_wave_height_m(sea_state);
  const long n_in = static_cast<long>(static_cast<double>(minutes) * 60.0 * kRateHz);
  std::vector<double> truth(static_cast<std::size_t>(n_in)), truth_vz(static_cast<std::size_t>(n_in));
  double se1 = 0, se2 = 0, sp1 = 0, sp2 = 0, var_sum = 0, own_sum = 0, sev = 0, shv = 0, svv = 0;
  double tz_sum = 0;
  for (long seed = 1; seed <= seeds; ++seed) {
    SeededVessel sv(sea_state, seed);
    const sim::VesselMotion& vessel = sv.vessel;
    sim::Rng& noise = sv.noise;
    row.tp_s = 2.0 * 3.14159265358979323846 / vessel.waves().peak_frequency_radps();
    for (long k = 0; k < n_in; ++k) {
      const sim::VesselState st = vessel.state(static_cast<double>(k) / kRateHz);
      truth[static_cast<std::size_t>(k)] = st.world_T_platform.translation().z();
      truth_vz[static_cast<std::size_t>(k)] = st.v_pad_world_mps.z();
    }
    Predictor pred(params);
    const long k_first = static_cast<long>(skip_s * kRateHz);
    const long k_last = n_in - 1 - kAhead2;  // the last input whose 2-s truth is still simulated
    double s_e1 = 0, s_z = 0, s_z2 = 0;
    long n = 0;
    int upcrossings = 0;
    double t_first_up = -1, t_last_up = -1;
    for (long k = 0; k <= k_last; ++k) {
      const double t = static_cast<double>(k) / kRateHz;
      const double z_true = truth[static_cast<std::size_t>(k)];
      const double z_meas = z_true + noise.normal(0.0, kNoiseSd_m);
      static_cast<void>(pred.push(t, z_meas));
      if (k < k_first || k % kPerEval != 0) continue;
      double z1 = 0, z2 = 0, vz = 0;
      static_cast<void>(pred.predict(t + 1.0, z1, vz));
      static_cast<void>(pred.predict(t + 2.0, z2, vz));
      double zv = 0, vv = 0;
      static_cast<void>(pred.predict(t + kVelAhead_s, zv, vv));
      const double v_now = truth_vz[static_cast<std::size_t>(k)], v_then = truth_vz[static_cast<std::size_t>(k + kAheadV)];
      sev += (vv - v_then) * (vv - v_then);
      shv += (v_now - v_then) * (v_now - v_then);
      svv += v_now * v_now;
      if (!pred.healthy()) ++row.unhealthy_evals;
      const double a1 = truth[static_cast<std::size_t>(k + kAhead1)];
      const double a2 = truth[static_cast<std::size_t>(k + kAhead2)];
      se1 += (z1 - a1) * (z1 - a1);
      se2 += (z2 - a2) * (z2 - a2);
      sp1 += (z_meas - a1) * (z_meas - a1);
      sp2 += (z_meas - a2) * (z_meas - a2);
      s_e1 += (z1 - a1) * (z1 - a1);
      s_z += z_true;
      s_z2 += z_true * z_true;
      ++n;
    }
    // zero-upcrossings of the true pad z about its mean over the evaluated span
    const double mean = s_z / static_cast<double>(n);
    for (long k = k_first + 1; k <= k_last; ++k) {
      const double a = truth[static_cast<std::size_t>(k - 1)] - mean, b = truth[static_cast<std::size_t>(k)] - mean;
      if (a < 0.0 && b >= 0.0) {
        const double t_up = static_cast<double>(k) / kRateHz;
        if (t_first_up < 0) t_first_up = t_up;
        t_last_up = t_up;
        ++upcrossings;
      }
    }
    if (upcrossings > 1) tz_sum += (t_last_up - t_first_up) / (upcrossings - 1);
    const double var = s_z2 / static_cast<double>(n) - mean * mean;
    var_sum += var;
    own_sum += pred.rmse_1s_m();
    const double ratio = std::sqrt(s_e1 / static_cast<double>(n)) / std::sqrt(var);
    if (ratio > row.worst1_ratio) row.worst1_ratio = ratio;
    row.evals += n;
  }
  const double ne = static_cast<double>(row.evals);
  row.std_m = std::sqrt(var_sum / static_cast<double>(seeds));
  row.rmse1_m = std::sqrt(se1 / ne);
  row.rmse2_m = std::sqrt(se2 / ne);
  row.persist1_m = std::sqrt(sp1 / ne);
  row.persist2_m = std::sqrt(sp2 / ne);
  row.own1_m = own_sum / static_cast<double>(seeds);
  row.vrmse_mps = std::sqrt(sev / ne);
  row.vhold_mps = std::sqrt(shv / ne);
  row.vstd_mps = std::sqrt(svv / ne);  // about zero: the pad's mean vertical velocity is zero
  row.tz_s = tz_sum / static_cast<double>(seeds);
  return row;
}

struct SwayRow {
  int sea_state = 0;
  double std_m = 0.0;                  // sway std about the mean drift, x and y pooled
  double ar_m[2] = {0, 0};             // RMSE at 1 s, 2 s: the AR predictors
  double coast_m[2] = {0, 0};          // true velocity for 0.6 s, then the mean drift
  double drift_m[2] = {0, 0};          // the mean drift alone
};

SwayRow run_sway(int sea_state, long seeds, long minutes) {
  constexpr double kSwayNoise_m = 0.02;
  // the controller's own track horizon before it coasts (LandingParams::max_pad_extrapolation_s)
  const double track_horizon_s = static_cast<double>(LandingParams<double>{}.max_pad_extrapolation_s);
  SwayRow row;
  row.sea_state = sea_state;
  const long n_in = static_cast<long>(static_cast<double>(minutes) * 60.0 * kRateHz);
  std::vector<sim::VesselState> truth(static_cast<std::size_t>(n_in));
  double se_ar[2] = {0, 0}, se_coast[2] = {0, 0}, se_drift[2] = {0, 0}, var = 0;
  long n = 0;
  for (long seed = 1; seed <= seeds; ++seed) {
    SeededVessel sv(sea_state, seed);
    const sim::VesselMotion& vessel = sv.vessel;
    sim::Rng& noise = sv.noise;
    for (long k = 0; k < n_in; ++k) truth[static_cast<std::size_t>(k)] = vessel.state(static_cast<double>(k) / kRateHz);
    const auto xy = [&](long k) -> Vec2<double> {
      return truth[static_cast<std::size_t>(k)].world_T_platform.translation().head<2>();
    };
    const double span_s = static_cast<double>(n_in - 1) / kRateHz;
    const Vec2<double> v_mean = (xy(n_in - 1) - xy(0)) / span_s;  // the mean drift over the record
    DeckPredictor<double> pred[2];
    const long k_first = static_cast<long>(kWarmup_s * kRateHz);
    for (long k = 0; k <= n_in - 1 - kAhead2; ++k) {
      const double t = static_cast<double>(k) / kRateHz;
      for (int a = 0; a < 2; ++a) static_cast<void>(pred[a].push(t, xy(k)(a) - v_mean(a) * t + noise.normal(0.0, kSwayNoise_m)));
      if (k < k_first || k % kPerEval != 0) continue;
      const Vec2<double> v_now = truth[static_cast<std::size_t>(k)].v_pad_world_mps.head<2>();
      for (int a = 0; a < 2; ++a) {
        const double q = xy(k)(a) - xy(0)(a) - v_mean(a) * t;
        var += q * q;
        for (int h = 0; h < 2; ++h) {
          const double ahead_s = h == 0 ? 1.0 : 2.0;
          const double actual = xy(k + (h == 0 ? kAhead1 : kAhead2))(a);
          double z = 0, vz = 0;
          static_cast<void>(pred[a].predict(t + ahead_s, z, vz));
          const double ar = z + v_mean(a) * (t + ahead_s);
          const double coast = xy(k)(a) + v_now(a) * track_horizon_s + v_mean(a) * (ahead_s - track_horizon_s);
          const double drift = xy(k)(a) + v_mean(a) * ahead_s;
          se_ar[h] += (ar - actual) * (ar - actual);
          se_coast[h] += (coast - actual) * (coast - actual);
          se_drift[h] += (drift - actual) * (drift - actual);
        }
      }
      n += 2;
    }
  }
  // the std about the per-record mean is close to this RMS about the drift line (the mean offset is small)
  row.std_m = std::sqrt(var / static_cast<double>(n));
  for (int h = 0; h < 2; ++h) {
    row.ar_m[h] = std::sqrt(se_ar[h] / static_cast<double>(n));
    row.coast_m[h] = std::sqrt(se_coast[h] / static_cast<double>(n));
    row.drift_m[h] = std::sqrt(se_drift[h] / static_cast<double>(n));
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  long seeds = 5;
  long minutes = 10;
  long skip_s = static_cast<long>(kWarmup_s);
  bool json = false, sway = false, long_model = false, heave_flags = false;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0) {
      usage(stdout);
      return 0;
    } else if (std::strcmp(a, "--sway") == 0) {
      sway = true;
    } else if (std::strcmp(a, "--json") == 0) {
      json = true;
      heave_flags = true;
    } else if (std::strcmp(a, "--seeds") == 0) {
      if (!deckland::examples::parse_long(v, 1, 1000, seeds)) {
        std::fprintf(stderr, "deckland-deck-prediction: --seeds needs an integer in 1..1000, got '%s'\n", v ? v : "");
        return 2;
      }
      ++i;
    } else if (std::strcmp(a, "--skip") == 0) {
      if (!deckland::examples::parse_long(v, 5, 600, skip_s)) {
        std::fprintf(stderr, "deckland-deck-prediction: --skip needs an integer in 5..600, got '%s'\n", v ? v : "");
        return 2;
      }
      heave_flags = true;
      ++i;
    } else if (std::strcmp(a, "--model") == 0) {
      if (v == nullptr || (std::strcmp(v, "default") != 0 && std::strcmp(v, "long") != 0)) {
        std::fprintf(stderr, "deckland-deck-prediction: --model needs default or long, got '%s'\n", v ? v : "");
        return 2;
      }
      long_model = std::strcmp(v, "long") == 0;
      heave_flags = true;
      ++i;
    } else if (std::strcmp(a, "--minutes") == 0) {
      if (!deckland::examples::parse_long(v, 2, 600, minutes)) {
        std::fprintf(stderr, "deckland-deck-prediction: --minutes needs an integer in 2..600, got '%s'\n", v ? v : "");
        return 2;
      }
      ++i;
    } else {
      std::fprintf(stderr, "deckland-deck-prediction: unknown flag '%s' (see --help)\n", a);
      return 2;
    }
  }

  if (sway && heave_flags) {
    std::fprintf(stderr, "deckland-deck-prediction: --model, --skip and --json are for the heave table, not --sway\n");
    return 2;
  }
  if (sway) {
    std::printf("pad sway prediction (two DeckPredictor AR(%d), 10 Hz grid): pad NED x, y at %g Hz, 2 cm noise,\n"
                "about the mean drift; %ld seed(s) x %ld min per sea state, first %g s skipped; RMSE (m), x and y pooled\n",
                DeckPredictor<double>::Order, kRateHz, seeds, minutes, kWarmup_s);
    std::printf("%-3s %8s | %8s %8s %8s | %8s %8s %8s\n", "SS", "std(m)", "AR 1s", "coast 1s", "drift 1s", "AR 2s",
                "coast 2s", "drift 2s");
    for (int ss = 1; ss <= sim::kMaxSeaState; ++ss) {
      const SwayRow r = run_sway(ss, seeds, minutes);
      std::printf("%-3d %8.4f | %8.4f %8.4f %8.4f | %8.4f %8.4f %8.4f\n", r.sea_state, r.std_m, r.ar_m[0], r.coast_m[0],
                  r.drift_m[0], r.ar_m[1], r.coast_m[1], r.drift_m[1]);
    }
    std::printf("coast: the true pad velocity extrapolated 0.6 s, then the mean drift (the controller without\n"
                "sway_prediction, with a perfect track); drift: the mean drift alone\n");
    return 0;
  }
  // the last input evaluated is 2 s (kAhead2) before the end; at least another 2 s of evaluations after --skip
  if (static_cast<double>(skip_s) + 2.0 * kAhead2 / kRateHz >= 60.0 * static_cast<double>(minutes)) {
    std::fprintf(stderr, "deckland-deck-prediction: --skip %ld leaves nothing of %ld min to evaluate\n", skip_s, minutes);
    return 2;
  }
  const double skip = static_cast<double>(skip_s);
  using LongPredictor = DeckPredictor<double, kLongOrder>;
  LongPredictor::Params long_params;
  long_params.sample_period_s = kLongPeriod_s;
  const int order = long_model ? kLongOrder : DeckPredictor<double>::Order;
  const double grid_hz = 1.0 / (long_model ? kLongPeriod_s : DeckPredictor<double>::Params{}.sample_period_s);
  std::vector<Row> rows;
  for (int ss = 1; ss <= sim::kMaxSeaState; ++ss) {
    rows.push_back(long_model ? run_sea_state<LongPredictor>(ss, seeds, minutes, skip, long_params)
                              : run_sea_state<DeckPredictor<double>>(ss, seeds, minutes, skip, {}));
  }

  if (json) {
    std::printf("{\"seeds\": %ld, \"minutes\": %ld, \"input_rate_hz\": %g, \"noise_sd_m\": %g, \"warmup_s\": %g, "
                "\"ar_order\": %d, \"grid_hz\": %g, \"goal_rmse1_over_std\": %g,\n \"rows\": [",
                seeds, minutes, kRateHz, kNoiseSd_m, skip, order, grid_hz, kGoalRatio);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      std::printf("%s\n  {\"sea_state\": %d, \"hs_m\": %.3f, \"tp_s\": %.3f, \"tz_s\": %.3f, \"heave_std_m\": %.6f, "
                  "\"rmse_1s_m\": %.6f, \"rmse_2s_m\": %.6f, \"rmse_1s_over_std\": %.4f, \"rmse_2s_over_std\": %.4f, "
                  "\"persistence_1s_over_std\": %.4f, \"persistence_2s_over_std\": %.4f, "
                  "\"worst_seed_rmse_1s_over_std\": %.4f, \"own_rmse_1s_m\": %.6f, \"vz_sd_mps\": %.4f, "
                  "\"vz_rmse_0p5s_mps\": %.4f, \"vz_true_held_0p5s_mps\": %.4f, \"evaluations\": %ld, "
                  "\"unhealthy_evaluations\": %d, \"goal_met\": %s}",
                  i == 0 ? "" : ",", r.sea_state, r.hs_m, r.tp_s, r.tz_s, r.std_m, r.rmse1_m, r.rmse2_m,
                  r.rmse1_m / r.std_m, r.rmse2_m / r.std_m, r.persist1_m / r.std_m, r.persist2_m / r.std_m,
                  r.worst1_ratio, r.own1_m, r.vstd_mps, r.vrmse_mps, r.vhold_mps, r.evals, r.unhealthy_evals,
                  r.rmse1_m <= kGoalRatio * r.std_m ? "true" : "false");
    }
    std::printf("\n]}\n");
    return 0;
  }

  std::printf("deck heave prediction (DeckPredictor AR(%d), %g Hz grid): pad NED z at %g Hz, %g cm noise,\n"
              "%ld seed(s) x %ld min per sea state, first %g s skipped, evaluated every 0.1 s against the truth\n",
              order, grid_hz, kRateHz, 100.0 * kNoiseSd_m, seeds, minutes, skip);
  std::printf("%-3s %6s %6s %6s %9s %9s %8s %8s %9s %9s %9s %9s | %7s %7s %7s\n", "SS", "Hs(m)", "Tp(s)", "Tz(s)",
              "std(m)", "rmse1(m)", "rmse1/sd", "rmse2/sd", "pers1/sd", "pers2/sd", "worst1/sd", "own1(m)", "vsd",
              "v0.5", "vhold");
  for (const Row& r : rows) {
    std::printf("%-3d %6.3f %6.2f %6.2f %9.4f %9.4f %8.3f %8.3f %9.3f %9.3f %9.3f %9.4f | %7.3f %7.3f %7.3f\n",
                r.sea_state, r.hs_m, r.tp_s, r.tz_s, r.std_m, r.rmse1_m, r.rmse1_m / r.std_m, r.rmse2_m / r.std_m,
                r.persist1_m / r.std_m, r.persist2_m / r.std_m, r.worst1_ratio, r.own1_m, r.vstd_mps, r.vrmse_mps,
                r.vhold_mps);
  }
  std::printf("goal (issue): aim at 1-s RMSE <= %.0f %% of heave std:", 100.0 * kGoalRatio);
  for (const Row& r : rows) {
    std::printf(" SS%d %s (%.0f %%)%s", r.sea_state, r.rmse1_m <= kGoalRatio * r.std_m ? "met" : "NOT met",
                100.0 * r.rmse1_m / r.std_m, r.sea_state < sim::kMaxSeaState ? "," : "\n");
  }
  long unhealthy = 0;
  for (const Row& r : rows) unhealthy += r.unhealthy_evals;
  if (unhealthy > 0) std::printf("note: healthy() was false at %ld evaluation(s)\n", unhealthy);
  std::printf("Tp: spectral peak period; Tz: mean zero-upcrossing period of the pad z; worst1: worst seed;\n"
              "own1: the predictor's own rmse_1s_m() at the end (vs the noisy input), mean over seeds;\n"
              "vsd: sd of the pad's vertical velocity (m/s); v0.5: RMSE of the predicted vertical velocity 0.5 s\n"
              "ahead (m/s; about the range sensor's blind zone at touchdown); vhold: the TRUE velocity now, held 0.5 s\n");
  return 0;
}

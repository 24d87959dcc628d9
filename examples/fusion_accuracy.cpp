// deckland-fusion-accuracy: the accuracy study of issue 2 — median and 95th
// percentile of the pad-centre position error of each fusion method at 1, 3
// and 6 m, over random views of the reference pad (640x480, fx = fy = 530)
// with Gaussian corner noise. It is the study of the test
// PoseFusionAccuracy.JointBeatsThePaperFourfoldAndRobustIsNeverWorse
// (tests/vision/pose_fusion_test.cpp): same generator (sim/view_sampler.hpp),
// same seed, same draws, so by default the same numbers.
//
//   deckland-fusion-accuracy [--views N] [--seed S] [--noise PX] [--json]
//
// Error: |t_est - t_true| of camera_T_platform (the pad centre in the optical
// camera frame), m. A view enters the study when at least one tag is seen.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "cli.hpp"
#include "deckland/sim/random.hpp"
#include "deckland/sim/view_sampler.hpp"
#include "deckland/vision/pose_fusion.hpp"

namespace {

using namespace deckland;

constexpr FusionMethod kMethods[] = {FusionMethod::PaperLinear, FusionMethod::Robust, FusionMethod::Joint};
constexpr double kAltitudes[] = {1.0, 3.0, 6.0};

void usage(std::FILE* f) {
  std::fprintf(f,
               "usage: deckland-fusion-accuracy [--views N] [--seed S] [--noise PX] [--json]\n"
               "  Pad-centre position error (median, p95) of PaperLinear, Robust and Joint fusion\n"
               "  at 1, 3 and 6 m over random views of the reference pad (640x480, fx = fy = 530).\n"
               "  --views N    views per altitude, 1..1000000 (default 150)\n"
               "  --seed S     Rng seed, unsigned integer (default 2022, the test's)\n"
               "  --noise PX   Gaussian corner noise, px per axis, 0..20 (default 0.5)\n"
               "  --json       print JSON instead of the table\n");
}

}  // namespace

int main(int argc, char** argv) {
  long views = 150;
  std::uint64_t seed = 2022;
  double noise_px = 0.5;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0) {
      usage(stdout);
      return 0;
    } else if (std::strcmp(a, "--json") == 0) {
      json = true;
    } else if (std::strcmp(a, "--views") == 0) {
      if (!deckland::examples::parse_long(v, 1, 1000000, views)) {
        std::fprintf(stderr, "deckland-fusion-accuracy: --views needs an integer in 1..1000000, got '%s'\n",
                     v ? v : "");
        return 2;
      }
      ++i;
    } else if (std::strcmp(a, "--seed") == 0) {
      if (!deckland::examples::parse_uint(v, seed)) {
        std::fprintf(stderr, "deckland-fusion-accuracy: --seed needs an unsigned integer, got '%s'\n", v ? v : "");
        return 2;
      }
      ++i;
    } else if (std::strcmp(a, "--noise") == 0) {
      if (!deckland::examples::parse_double(v, 0.0, 20.0, noise_px)) {
        std::fprintf(stderr, "deckland-fusion-accuracy: --noise needs a number of px in 0..20, got '%s'\n", v ? v : "");
        return 2;
      }
      ++i;
    } else {
      std::fprintf(stderr, "deckland-fusion-accuracy: unknown flag '%s' (see --help)\n", a);
      return 2;
    }
  }

  const PoseFusion<double> fusion(reference_pad(), PinholeCamera<double>{});
  sim::Rng rng(seed);
  struct Row {
    double altitude_m;
    double median[3];
    double p95[3];
    long failed[3];  ///< views the method gave no pose for (its status counted, not an error of the program)
  };
  std::vector<Row> rows;
  StaticVector<TagObservation<double>, PadLayout<double>::Capacity> obs;
  for (const double alt : kAltitudes) {
    std::vector<double> err[3];
    long failed[3] = {0, 0, 0};
    long n = 0;
    long attempts = 0;
    while (n < views) {
      if (++attempts > 100 * views + 1000) {
        std::fprintf(stderr, "deckland-fusion-accuracy: too few views see a tag at %.1f m\n", alt);
        return 1;
      }
      // the test's draws: the view (5 uniforms), then 8 normals per tag seen
      const Transform3<double> truth = sim::random_view(rng, alt, 0.15 * alt, 0.2);
      static_cast<void>(sim::ideal_observations(fusion.layout(), fusion.camera(), truth, noise_px, rng, obs));
      if (obs.empty()) continue;
      ++n;
      for (int m = 0; m < 3; ++m) {
        const auto r = fusion.fuse(obs, kMethods[m]);
        if (!r.ok()) {  // with heavy noise a view can be inconsistent or degenerate: counted, no error
          ++failed[m];
          continue;
        }
        err[m].push_back((r.camera_T_platform.translation() - truth.translation()).norm());
      }
    }
    Row row{alt, {}, {}, {failed[0], failed[1], failed[2]}};
    for (int m = 0; m < 3; ++m) {
      std::sort(err[m].begin(), err[m].end());
      const double nan = std::numeric_limits<double>::quiet_NaN();
      row.median[m] = err[m].empty() ? nan : err[m][err[m].size() / 2];
      row.p95[m] = err[m].empty() ? nan : err[m][err[m].size() * 95 / 100];
    }
    rows.push_back(row);
  }

  if (json) {
    std::printf("{\"views_per_altitude\": %ld, \"seed\": %llu, \"corner_noise_px\": %g, \"camera\": "
                "{\"width\": 640, \"height\": 480, \"fx\": 530, \"fy\": 530},\n \"rows\": [",
                views, static_cast<unsigned long long>(seed), noise_px);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      for (int m = 0; m < 3; ++m) {
        char med[32], p95[32];
        std::snprintf(med, sizeof med, std::isfinite(rows[i].median[m]) ? "%.6f" : "null", rows[i].median[m]);
        std::snprintf(p95, sizeof p95, std::isfinite(rows[i].p95[m]) ? "%.6f" : "null", rows[i].p95[m]);
        std::printf("%s\n  {\"altitude_m\": %.1f, \"method\": \"%s\", \"median_m\": %s, \"p95_m\": %s, \"failed\": %ld}",
                    (i == 0 && m == 0) ? "" : ",", rows[i].altitude_m, to_string(kMethods[m]), med, p95,
                    rows[i].failed[m]);
      }
    }
    std::printf("\n]}\n");
    return 0;
  }
  std::printf("pad-centre position error (m) over %ld random views, %g px corner noise\n", views, noise_px);
  std::printf("%-8s %-12s %10s %10s %8s\n", "alt (m)", "method", "median", "p95", "no pose");
  for (const Row& row : rows) {
    for (int m = 0; m < 3; ++m) {
      std::printf("%-8.1f %-12s %10.4f %10.4f %8ld\n", row.altitude_m, to_string(kMethods[m]), row.median[m], row.p95[m],
                  row.failed[m]);
    }
  }
  std::printf("Joint / PaperLinear median: %.2f at 3 m, %.2f at 6 m (issue 2 asks at most 0.25)\n",
              rows[1].median[2] / rows[1].median[0], rows[2].median[2] / rows[2].median[0]);
  return 0;
}

// deckland-vision: the vision system with rendered frames and the real
// libapriltag detector (issue 6, Sections 3 and 4; the paper's Sec. 5.2,
// Figs. 12-13).
//
//   deckland-vision study     detection range per tag, tags per altitude and pad-pose
//                             error of each fusion method, on clean and on "paper-like"
//                             (noisy, blurred) rendered frames; then the speed comparison
//   deckland-vision speed     frame time of full-frame decimate-1 detection against the
//                             adaptive detector (adapters/adaptive_detector.hpp) over a
//                             rendered, noisy landing sequence
//   deckland-vision calibrate which sensor noise and blur make rendered frames as hard
//                             for libapriltag as the paper's Raspberry Pi 480p video
//   deckland-vision render    writes a rendered landing sequence as PGM frames (+ truth.csv)
//   deckland-vision replay    detection and fusion on every PGM frame of a folder -> CSV,
//                             optionally annotated frames like the paper's Fig. 12
//
// `deckland-vision <command> --help` lists each command's flags. Bad flags or
// values: a one-line error naming the flag, exit status 2.
//
// Frames and units: camera_T_platform (the pad in the optical camera frame,
// x right, y down, z out of the lens), m; rotations reported as Hamilton
// quaternions (w, x, y, z) or angles in degrees; pixels in deckland's
// convention (centre of pixel (u, v) at (u, v)). Times are wall-clock
// milliseconds from std::chrono::steady_clock, single-threaded.
#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "deckland/adapters/adaptive_detector.hpp"
#include "deckland/adapters/apriltag.hpp"
#include "deckland/core/frames.hpp"
#include "deckland/core/so3.hpp"
#include "deckland/sim/pad_renderer.hpp"
#include "deckland/sim/random.hpp"
#include "deckland/sim/view_sampler.hpp"
#include "deckland/vision/camera_model.hpp"
#include "deckland/vision/pad_layout.hpp"
#include "deckland/vision/pose_fusion.hpp"
#include "pgm_io.hpp"

namespace {

using namespace deckland;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using Observations = StaticVector<TagObservation<double>, 32>;
using Fusion = PoseFusion<double>;

constexpr FusionMethod kMethods[3] = {FusionMethod::PaperLinear, FusionMethod::Robust, FusionMethod::Joint};
constexpr double kRadToDeg = 180.0 / 3.141592653589793;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// "Paper-like" frames: the sensor noise and blur that make libapriltag find the
// reference pad's tags at the ranges the paper reports (deckland-vision calibrate).
constexpr double kPaperNoiseGrey = 5.0;
constexpr double kPaperBlurPx = 1.0;

// =====================================================================  command line

int fail(const char* cmd, const std::string& msg) {
  std::fprintf(stderr, "deckland-vision %s: %s\n", cmd, msg.c_str());
  return 2;
}

/// Walks argv of one command; every value parser prints the one-line error itself.
struct Args {
  const char* cmd;
  int argc;
  char** argv;
  int i;
  int rc = 0;  // 2 once an error was printed

  [[nodiscard]] bool done() const { return i >= argc; }
  [[nodiscard]] const char* peek() const { return argv[i]; }
  [[nodiscard]] bool is(const char* flag) const { return std::strcmp(argv[i], flag) == 0; }
  const char* value(const char* flag) {
    if (i + 1 >= argc) {
      rc = fail(cmd, std::string(flag) + " needs a value");
      return nullptr;
    }
    return argv[++i];
  }
  bool number(const char* flag, double lo, double hi, double& out) {
    const char* v = value(flag);
    if (v == nullptr) return false;
    double x = 0.0;
    if (!deckland::examples::parse_double(v, lo, hi, x)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s needs a number in [%g, %g], got '%s'", flag, lo, hi, v);
      rc = fail(cmd, buf);
      return false;
    }
    out = x;
    return true;
  }
  bool integer(const char* flag, long lo, long hi, long& out) {
    const char* v = value(flag);
    if (v == nullptr) return false;
    long x = 0;
    if (!deckland::examples::parse_long(v, lo, hi, x)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s needs an integer in [%ld, %ld], got '%s'", flag, lo, hi, v);
      rc = fail(cmd, buf);
      return false;
    }
    out = x;
    return true;
  }
  bool seed(const char* flag, std::uint64_t& out) {
    const char* v = value(flag);
    if (v == nullptr) return false;
    std::uint64_t x = 0;
    if (!deckland::examples::parse_uint(v, x)) {
      rc = fail(cmd, std::string(flag) + " needs an unsigned integer, got '" + v + "'");
      return false;
    }
    out = x;
    return true;
  }
  bool list(const char* flag, double lo, double hi, std::vector<double>& out) {
    const char* v = value(flag);
    if (v == nullptr) return false;
    out.clear();
    const char* p = v;
    while (true) {
      errno = 0;
      char* end = nullptr;
      const double x = std::strtod(p, &end);
      if (end == p || errno != 0 || !std::isfinite(x) || x < lo || x > hi || (*end != ',' && *end != '\0')) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "%s needs a comma-separated list of numbers in [%g, %g], got '%s'", flag, lo,
                      hi, v);
        rc = fail(cmd, buf);
        return false;
      }
      out.push_back(x);
      if (*end == '\0') break;
      p = end + 1;
    }
    return true;
  }
  int unknown() { return rc = fail(cmd, std::string("unknown flag '") + argv[i] + "' (see --help)"); }
};

// =====================================================================  shared pieces

sim::RenderParams render_params(double noise_grey, double blur_px) {
  sim::RenderParams p;
  p.noise_sd_grey = noise_grey;
  p.blur_sigma_px = blur_px;
  return p;
}

/// Pose of the camera in frame k of n of a landing-like descent: from 10 m to
/// 0.5 m above the pad, weaving laterally (offsets proportional to the
/// altitude so the pad stays in view), slowly yawing, rolling and pitching a
/// few degrees: camera_T_platform.
Transform3<double> landing_pose(int k, int n) {
  const double s = n > 1 ? static_cast<double>(k) / static_cast<double>(n - 1) : 0.0;
  const double t = 10.0 * s;  // "seconds"
  const double h = 10.0 - 9.5 * s;
  const double north = 0.12 * h * std::sin(1.3 * t) + 0.05;
  const double east = 0.10 * h * std::cos(0.9 * t);
  return sim::downward_view(h, north, east, 0.05 * std::sin(2.1 * t), 0.04 * std::cos(1.7 * t), 0.4 + 0.3 * s);
}

double position_error_m(const Transform3<double>& est, const Transform3<double>& truth) {
  return (est.translation() - truth.translation()).norm();
}

double rotation_error_deg(const Transform3<double>& est, const Transform3<double>& truth) {
  return kRadToDeg * rotation_distance<double>(est.linear(), truth.linear());
}

/// Bit mask of the layout ids (< 64) among `obs`.
std::uint64_t id_mask(const Observations& obs, const PadLayout<double>& layout) {
  std::uint64_t m = 0;
  for (const auto& o : obs) {
    if (o.id >= 0 && o.id < 64 && layout.index_of(o.id) >= 0) m |= std::uint64_t{1} << o.id;
  }
  return m;
}

int popcount64(std::uint64_t m) {
  int n = 0;
  for (; m != 0; m &= m - 1) ++n;
  return n;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double percentile_of(std::vector<double> v, double p) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())));
  return v[k];
}

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// A number for JSON (null when not finite).
std::string jnum(double v, int digits = 4) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

/// A number for a text table ("-" when not finite).
std::string tnum(double v, int digits, int width) {
  char buf[64];
  if (!std::isfinite(v)) {
    std::snprintf(buf, sizeof buf, "%*s", width, "-");
  } else {
    std::snprintf(buf, sizeof buf, "%*.*f", width, digits, v);
  }
  return buf;
}

/// Runs job(i, worker) for i in [0, n) on `threads` threads, each with its own worker.
template <typename Worker, typename MakeWorker, typename Job>
void parallel_for(int n, int threads, MakeWorker make, Job job) {
  std::atomic<int> next{0};
  auto run = [&]() {
    std::unique_ptr<Worker> w = make();
    for (int i = next++; i < n; i = next++) job(i, *w);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(run);
  run();
  for (auto& th : pool) th.join();
}

/// What one thread of the study needs: a renderer, a detector, a fusion, a frame.
struct StudyWorker {
  sim::PadRenderer renderer;
  adapters::AprilTagDetector detector;
  Fusion fusion;
  std::vector<std::uint8_t> frame;
  StudyWorker(const sim::RenderParams& rp, const PinholeCamera<double>& cam)
      : renderer(reference_pad<double>(), rp, cam.width, cam.height),
        fusion(reference_pad<double>(), cam),
        frame(static_cast<std::size_t>(cam.width * cam.height)) {}
};

/// A detection is usable when its id is on the pad, every corner is inside the
/// image by 1 px (what the fusion accepts) and its corners are within 3 px
/// (RMS) of where the tag really is. libapriltag also reports tags cut by the
/// image border, with the missing corners extrapolated: usually outside the
/// image, sometimes inside it and many pixels off (bad_corners).
struct DetectionCheck {
  bool on_pad = false;
  bool inside = false;
  double corner_rms_px = 0.0;  ///< against the true corners
  double range_m = 0.0;        ///< camera to tag centre
  [[nodiscard]] bool usable() const { return on_pad && inside && corner_rms_px <= 3.0; }
  [[nodiscard]] bool bad_corners() const { return on_pad && inside && corner_rms_px > 3.0; }
};

DetectionCheck check_detection(const TagObservation<double>& o, const PadLayout<double>& layout,
                               const PinholeCamera<double>& cam, const Transform3<double>& truth) {
  DetectionCheck c;
  const auto* spec = layout.find(o.id);
  if (spec == nullptr) return c;
  c.on_pad = true;
  c.inside = true;
  double ss = 0.0;
  for (int k = 0; k < 4; ++k) {
    const Vec2<double>& px = o.corners_px[static_cast<std::size_t>(k)];
    if (!cam.contains(px, 1.0)) c.inside = false;
    const Vec3<double> P = truth * (spec->platform_T_tag * tag_corner<double>(k, spec->size_m));
    ss += P.z() > 0.0 ? (cam.project(P) - px).squaredNorm() : 1e12;
  }
  c.corner_rms_px = std::sqrt(ss / 4.0);
  c.range_m = (truth * spec->platform_T_tag.translation()).norm();
  return c;
}

// =====================================================================  study

struct StudyConfig {
  double paper_noise = kPaperNoiseGrey;
  double paper_blur = kPaperBlurPx;
  long views = 4;
  std::uint64_t seed = 1;
  long threads = 2;
  double max_alt = 14.0;
  bool json = false;
  bool speed = true;
  long speed_frames = 100;
};

constexpr double kTiltsDeg[3] = {0.0, 10.0, 25.0};

/// 0.5-2 m every 0.25 m (the small tags' limit), 2.5-5 m every 0.5 m (the
/// middle ones'), then every metre to max_alt (the big ones').
std::vector<double> study_altitudes(double max_alt) {
  std::vector<double> a;
  for (int i = 0; i < 6; ++i) a.push_back(0.5 + 0.25 * i);
  for (int i = 0; i < 7 && 2.0 + 0.5 * i <= max_alt + 1e-9; ++i) a.push_back(2.0 + 0.5 * i);
  for (int i = 6; static_cast<double>(i) <= max_alt + 1e-9; ++i) a.push_back(static_cast<double>(i));
  return a;
}

struct StudyFrame {
  int tilt = 0, alt = 0;
  double altitude_m = 0.0, range_m = 0.0;
  std::array<double, 32> tag_range_m{};  // per layout index; NaN = not (usably) detected
  int tags = 0;                          // usable detections
  int unknown_ids = 0;                   // ids not on the pad
  int bad_corners = 0;                   // inside the image, corners > 3 px off
  std::array<double, 3> pos_err_m{kNaN, kNaN, kNaN};
  std::array<double, 3> rot_err_deg{kNaN, kNaN, kNaN};
};

struct StudyResult {
  std::string name;
  double noise = 0.0, blur = 0.0;
  std::vector<StudyFrame> frames;
};

StudyResult run_sweep(const char* name, const sim::RenderParams& rp, const StudyConfig& cfg,
                      const std::vector<double>& alts) {
  const PinholeCamera<double> cam;
  const PadLayout<double> layout = reference_pad<double>();
  const int n_views = static_cast<int>(cfg.views);
  const int n_alt = static_cast<int>(alts.size());
  const int n = 3 * n_alt * n_views;
  StudyResult res;
  res.name = name;
  res.noise = rp.noise_sd_grey;
  res.blur = rp.blur_sigma_px;
  res.frames.resize(static_cast<std::size_t>(n));
  const sim::Rng base(cfg.seed);
  parallel_for<StudyWorker>(
      n, static_cast<int>(cfg.threads), [&]() { return std::make_unique<StudyWorker>(rp, cam); },
      [&](int j, StudyWorker& w) {
        const int tilt = j / (n_alt * n_views);
        const int alt = (j / n_views) % n_alt;
        StudyFrame& f = res.frames[static_cast<std::size_t>(j)];
        f.tilt = tilt;
        f.alt = alt;
        f.altitude_m = alts[static_cast<std::size_t>(alt)];
        f.tag_range_m.fill(kNaN);
        // the same views for every render setting: one sub-stream per frame
        sim::Rng view_rng = base.split(static_cast<std::uint64_t>(2 * j));
        sim::Rng noise_rng = base.split(static_cast<std::uint64_t>(2 * j + 1));
        const Transform3<double> truth =
            sim::random_aimed_view(view_rng, f.altitude_m, kTiltsDeg[tilt] / kRadToDeg, 0.1 * f.altitude_m);
        f.range_m = truth.translation().norm();
        if (w.renderer.render(cam, truth, noise_rng, w.frame.data(), cam.width, cam.height, cam.width) != Status::Ok) {
          return;
        }
        Observations obs;
        static_cast<void>(w.detector.detect(w.frame.data(), cam.width, cam.height, cam.width, obs));
        for (const auto& o : obs) {
          const DetectionCheck c = check_detection(o, layout, cam, truth);
          f.unknown_ids += c.on_pad ? 0 : 1;
          f.bad_corners += c.bad_corners() ? 1 : 0;
          if (c.usable()) {
            ++f.tags;
            f.tag_range_m[static_cast<std::size_t>(layout.index_of(o.id))] = c.range_m;
          }
        }
        for (int m = 0; m < 3; ++m) {
          const auto r = w.fusion.fuse(obs, kMethods[m]);
          if (!r.ok()) continue;
          f.pos_err_m[static_cast<std::size_t>(m)] = position_error_m(r.camera_T_platform, truth);
          f.rot_err_deg[static_cast<std::size_t>(m)] = rotation_error_deg(r.camera_T_platform, truth);
        }
      });
  return res;
}

struct TagRange {
  double farthest = kNaN, nearest = kNaN;
  int frames = 0;
};

/// Farthest/nearest range of layout tag `ti` over the frames of sweep `tilt` (-1 = all).
TagRange tag_range(const StudyResult& r, std::size_t ti, int tilt) {
  TagRange tr;
  for (const auto& f : r.frames) {
    if (tilt >= 0 && f.tilt != tilt) continue;
    const double d = f.tag_range_m[ti];
    if (!std::isfinite(d)) continue;
    tr.farthest = std::isfinite(tr.farthest) ? std::max(tr.farthest, d) : d;
    tr.nearest = std::isfinite(tr.nearest) ? std::min(tr.nearest, d) : d;
    ++tr.frames;
  }
  return tr;
}

struct AltitudeRow {
  double altitude_m = 0.0, range_m = 0.0;
  double tags_mean = 0.0;
  int tags_min = 0, tags_max = 0, views = 0;
  std::array<double, 3> pos{}, rot{};
  std::array<int, 3> poses{};
};

AltitudeRow altitude_row(const StudyResult& r, int tilt, int alt) {
  AltitudeRow row;
  std::array<std::vector<double>, 3> pe, re;
  row.tags_min = 1 << 30;
  for (const auto& f : r.frames) {
    if (f.tilt != tilt || f.alt != alt) continue;
    row.altitude_m = f.altitude_m;
    row.range_m += f.range_m;
    row.tags_mean += f.tags;
    row.tags_min = std::min(row.tags_min, f.tags);
    row.tags_max = std::max(row.tags_max, f.tags);
    ++row.views;
    for (std::size_t m = 0; m < 3; ++m) {
      if (std::isfinite(f.pos_err_m[m])) {
        pe[m].push_back(f.pos_err_m[m]);
        re[m].push_back(f.rot_err_deg[m]);
      }
    }
  }
  if (row.views > 0) {
    row.range_m /= row.views;
    row.tags_mean /= row.views;
  } else {
    row.tags_min = 0;
  }
  for (std::size_t m = 0; m < 3; ++m) {
    row.pos[m] = median_of(pe[m]);
    row.rot[m] = median_of(re[m]);
    row.poses[m] = static_cast<int>(pe[m].size());
  }
  return row;
}

/// The three figures the paper reports (Sec. 5.2), measured on a sweep.
struct PaperCheck {
  double big_far_min = kNaN, big_far_max = kNaN;      // farthest range of ids 10-13 (min and max over the 4)
  double small_far_min = kNaN, small_far_max = kNaN;  // farthest range of ids 6-9
  double medium_far_min = kNaN, medium_far_max = kNaN;  // ids 2-5
  int most_tags_6_7m = 0;                             // most usable tags in one frame at 6-7 m range
  double most_tags_range_m = kNaN;                    // largest range with 8 or more tags
  int unknown_ids = 0, bad_corners = 0, frames = 0;
};

PaperCheck paper_check(const StudyResult& r) {
  const PadLayout<double> layout = reference_pad<double>();
  PaperCheck pc;
  auto group = [&](int id0, int id1, double& lo, double& hi) {
    for (int id = id0; id <= id1; ++id) {
      const TagRange tr = tag_range(r, static_cast<std::size_t>(layout.index_of(id)), -1);
      if (!std::isfinite(tr.farthest)) continue;
      lo = std::isfinite(lo) ? std::min(lo, tr.farthest) : tr.farthest;
      hi = std::isfinite(hi) ? std::max(hi, tr.farthest) : tr.farthest;
    }
  };
  group(10, 13, pc.big_far_min, pc.big_far_max);
  group(6, 9, pc.small_far_min, pc.small_far_max);
  group(2, 5, pc.medium_far_min, pc.medium_far_max);
  for (const auto& f : r.frames) {
    pc.unknown_ids += f.unknown_ids;
    pc.bad_corners += f.bad_corners;
    ++pc.frames;
    if (f.range_m >= 6.0 && f.range_m <= 7.0) pc.most_tags_6_7m = std::max(pc.most_tags_6_7m, f.tags);
    if (f.tags >= 8) {
      const double r8 = pc.most_tags_range_m;
      pc.most_tags_range_m = std::isfinite(r8) ? std::max(r8, f.range_m) : f.range_m;
    }
  }
  return pc;
}

void print_study_text(const StudyResult& r, const std::vector<double>& alts) {
  const PadLayout<double> layout = reference_pad<double>();
  std::printf("\n=== %s frames: sensor noise %.1f grey levels, blur %.2f px ===\n", r.name.c_str(), r.noise, r.blur);
  std::printf("Detection range per tag (m, camera to tag centre): farthest / nearest over the views of each sweep\n"
              "(the sweeps end at %.1f m altitude: a farthest range near it means 'at least')\n",
              alts.empty() ? 0.0 : alts.back());
  std::printf("  id  size(m) | %-14s| %-14s| %-14s\n", "straight down", "tilt 10 deg", "tilt 25 deg");
  for (std::size_t ti = 0; ti < layout.size(); ++ti) {
    std::printf("  %2d   %.2f   ", layout[ti].id, layout[ti].size_m);
    for (int tilt = 0; tilt < 3; ++tilt) {
      const TagRange tr = tag_range(r, ti, tilt);
      std::printf("| %s / %s ", tnum(tr.farthest, 2, 5).c_str(), tnum(tr.nearest, 2, 5).c_str());
    }
    std::printf("\n");
  }
  const PaperCheck pc = paper_check(r);
  std::printf("Against the paper (Sec. 5.2): tags 10-13 seen up to %s-%s m (paper: about 9 m); tags 6-9 up to "
              "%s-%s m (paper: only under about 1.5 m); tags 2-5 up to %s-%s m;\n  most tags in one frame at 6-7 m "
              "range: %d (paper: up to 8); 8 or more tags seen up to %s m range;\n  in %d frames: %d detections "
              "with an id not on the pad, %d inside the image with corners > 3 px off (tags cut by the border)\n",
              tnum(pc.big_far_min, 2, 0).c_str(), tnum(pc.big_far_max, 2, 0).c_str(),
              tnum(pc.small_far_min, 2, 0).c_str(), tnum(pc.small_far_max, 2, 0).c_str(),
              tnum(pc.medium_far_min, 2, 0).c_str(), tnum(pc.medium_far_max, 2, 0).c_str(), pc.most_tags_6_7m,
              tnum(pc.most_tags_range_m, 2, 0).c_str(), pc.frames, pc.unknown_ids, pc.bad_corners);
  for (int tilt = 0; tilt < 3; ++tilt) {
    std::printf("Per altitude, %s: tags detected (mean [min-max]); pad-pose error, median over the views with a "
                "pose: position (m) / rotation (deg)\n",
                tilt == 0 ? "straight down" : (tilt == 1 ? "tilt 10 deg" : "tilt 25 deg"));
    std::printf("  alt(m) range(m)  tags          %-19s %-19s %-19s\n", "PaperLinear", "Robust", "Joint");
    for (int a = 0; a < static_cast<int>(alts.size()); ++a) {
      const AltitudeRow row = altitude_row(r, tilt, a);
      std::printf("  %6.2f  %6.2f  %5.2f [%2d-%2d] ", row.altitude_m, row.range_m, row.tags_mean, row.tags_min,
                  row.tags_max);
      for (std::size_t m = 0; m < 3; ++m) {
        std::printf(" %s / %s ", tnum(row.pos[m], 4, 7).c_str(), tnum(row.rot[m], 2, 6).c_str());
      }
      std::printf("\n");
    }
  }
}

std::string study_json(const StudyResult& r, const std::vector<double>& alts) {
  const PadLayout<double> layout = reference_pad<double>();
  std::string s = "{\"name\": \"" + r.name + "\", \"noise_sd_grey\": " + jnum(r.noise, 2) +
                  ", \"blur_sigma_px\": " + jnum(r.blur, 2) + ",\n   \"tags\": [";
  for (std::size_t ti = 0; ti < layout.size(); ++ti) {
    s += std::string(ti ? "," : "") + "\n    {\"id\": " + std::to_string(layout[ti].id) +
         ", \"size_m\": " + jnum(layout[ti].size_m, 2) + ", \"sweeps\": [";
    for (int tilt = 0; tilt < 3; ++tilt) {
      const TagRange tr = tag_range(r, ti, tilt);
      s += std::string(tilt ? ", " : "") + "{\"tilt_deg\": " + jnum(kTiltsDeg[tilt], 0) +
           ", \"farthest_m\": " + jnum(tr.farthest, 3) + ", \"nearest_m\": " + jnum(tr.nearest, 3) +
           ", \"frames\": " + std::to_string(tr.frames) + "}";
    }
    s += "]}";
  }
  const PaperCheck pc = paper_check(r);
  s += "],\n   \"paper_check\": {\"big_10_13_farthest_m\": [" + jnum(pc.big_far_min, 3) + ", " +
       jnum(pc.big_far_max, 3) + "], \"small_6_9_farthest_m\": [" + jnum(pc.small_far_min, 3) + ", " +
       jnum(pc.small_far_max, 3) + "], \"medium_2_5_farthest_m\": [" + jnum(pc.medium_far_min, 3) + ", " +
       jnum(pc.medium_far_max, 3) + "], \"most_tags_at_6_7m\": " + std::to_string(pc.most_tags_6_7m) +
       ", \"eight_tags_up_to_m\": " + jnum(pc.most_tags_range_m, 3) +
       ", \"frames\": " + std::to_string(pc.frames) + ", \"unknown_ids\": " + std::to_string(pc.unknown_ids) +
       ", \"bad_corners\": " + std::to_string(pc.bad_corners) + "},\n   \"altitudes\": [";
  bool first = true;
  for (int tilt = 0; tilt < 3; ++tilt) {
    for (int a = 0; a < static_cast<int>(alts.size()); ++a) {
      const AltitudeRow row = altitude_row(r, tilt, a);
      s += std::string(first ? "" : ",") + "\n    {\"tilt_deg\": " + jnum(kTiltsDeg[tilt], 0) +
           ", \"altitude_m\": " + jnum(row.altitude_m, 2) + ", \"range_m\": " + jnum(row.range_m, 3) +
           ", \"views\": " + std::to_string(row.views) + ", \"tags_mean\": " + jnum(row.tags_mean, 2) +
           ", \"tags_min\": " + std::to_string(row.tags_min) + ", \"tags_max\": " + std::to_string(row.tags_max) +
           ", \"methods\": [";
      for (std::size_t m = 0; m < 3; ++m) {
        s += std::string(m ? ", " : "") + "{\"method\": \"" + to_string(kMethods[m]) +
             "\", \"position_median_m\": " + jnum(row.pos[m], 5) + ", \"rotation_median_deg\": " +
             jnum(row.rot[m], 3) + ", \"poses\": " + std::to_string(row.poses[m]) + "}";
      }
      s += "]}";
      first = false;
    }
  }
  s += "]}";
  return s;
}

// =====================================================================  speed

struct SpeedConfig {
  double noise = kPaperNoiseGrey;
  double blur = kPaperBlurPx;
  long frames = 200;
  std::uint64_t seed = 7;
  bool json = false;
};

struct SpeedBand {
  double hi_m, lo_m;
  int frames = 0;
  double full_ms = 0.0, adaptive_ms = 0.0, roi_fraction = 0.0, decimate = 0.0;
};

struct SpeedResult {
  SpeedConfig cfg;
  int frames = 0;
  std::vector<double> full_ms, adaptive_ms;  // wall clock (std::chrono::steady_clock)
  double full_cpu_ms = 0.0, adaptive_cpu_ms = 0.0;  // process CPU time (std::clock), one thread
  int identical = 0, within_one = 0;
  int full_tags = 0, adaptive_tags = 0;
  int mode_full = 0, mode_roi = 0, mode_fallback = 0;
  double detected_fraction = 0.0;
  std::vector<SpeedBand> bands;
  double pos_med_full = kNaN, pos_med_adaptive = kNaN;  // Joint position error, median, m
  int poses_full = 0, poses_adaptive = 0;
};

SpeedResult run_speed(const SpeedConfig& cfg) {
  SpeedResult res;
  res.cfg = cfg;
  const PinholeCamera<double> cam;
  const PadLayout<double> layout = reference_pad<double>();
  sim::PadRenderer renderer(layout, render_params(cfg.noise, cfg.blur));
  adapters::AprilTagDetector full;  // quad_decimate 1, the whole frame
  adapters::AdaptiveTagDetector<> adaptive(layout, cam);
  const Fusion fusion(layout, cam);
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(cam.width * cam.height));
  sim::Rng rng(cfg.seed);
  res.bands = {{10.0, 6.0}, {6.0, 3.0}, {3.0, 1.5}, {1.5, 0.0}};
  Transform3<double> prior_full = Transform3<double>::Identity(), prior_adaptive = Transform3<double>::Identity();
  bool have_full = false, have_adaptive = false;
  std::vector<double> err_full, err_adaptive;
  const int n = static_cast<int>(cfg.frames);
  for (int k = 0; k < n; ++k) {
    const Transform3<double> truth = landing_pose(k, n);
    if (renderer.render(cam, truth, rng, frame.data(), cam.width, cam.height, cam.width) != Status::Ok) continue;
    Observations of, oa;
    adapters::AdaptiveDetectionInfo info;
    double t_full = 0.0, t_adaptive = 0.0;
    auto run_full = [&]() {
      const std::clock_t c0 = std::clock();
      const auto t0 = Clock::now();
      static_cast<void>(full.detect(frame.data(), cam.width, cam.height, cam.width, of));
      const auto r = fusion.fuse(of, FusionMethod::Joint, have_full ? &prior_full : nullptr);
      t_full = ms_since(t0);
      res.full_cpu_ms += 1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      have_full = r.ok();
      if (r.ok()) {
        prior_full = r.camera_T_platform;
        err_full.push_back(position_error_m(r.camera_T_platform, truth));
      }
    };
    auto run_adaptive = [&]() {
      const std::clock_t c0 = std::clock();
      const auto t0 = Clock::now();
      static_cast<void>(adaptive.detect(frame.data(), cam.width, cam.height, cam.width,
                                        have_adaptive ? &prior_adaptive : nullptr, oa, &info));
      const auto r = fusion.fuse(oa, FusionMethod::Joint, have_adaptive ? &prior_adaptive : nullptr);
      t_adaptive = ms_since(t0);
      res.adaptive_cpu_ms += 1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      have_adaptive = r.ok();
      if (r.ok()) {
        prior_adaptive = r.camera_T_platform;
        err_adaptive.push_back(position_error_m(r.camera_T_platform, truth));
      }
    };
    // alternate the order so neither mode always runs with a warm cache
    if (k % 2 == 0) {
      run_full();
      run_adaptive();
    } else {
      run_adaptive();
      run_full();
    }
    ++res.frames;
    res.full_ms.push_back(t_full);
    res.adaptive_ms.push_back(t_adaptive);
    const std::uint64_t mf = id_mask(of, layout), ma = id_mask(oa, layout);
    const int diff = popcount64(mf ^ ma);
    res.identical += diff == 0 ? 1 : 0;
    res.within_one += diff <= 1 ? 1 : 0;
    res.full_tags += popcount64(mf);
    res.adaptive_tags += popcount64(ma);
    res.mode_full += info.mode == adapters::DetectionMode::FullFrame ? 1 : 0;
    res.mode_roi += info.mode == adapters::DetectionMode::Roi ? 1 : 0;
    res.mode_fallback += (info.mode == adapters::DetectionMode::RoiThenFullFrame ||
                          info.mode == adapters::DetectionMode::FullFrameRetried)
                             ? 1
                             : 0;
    res.detected_fraction += info.detected_fraction;
    const double h = -inverse<double>(truth).translation().z();
    for (auto& b : res.bands) {
      if (h <= b.hi_m + 1e-9 && h > b.lo_m) {
        ++b.frames;
        b.full_ms += t_full;
        b.adaptive_ms += t_adaptive;
        b.roi_fraction += info.detected_fraction;
        b.decimate += static_cast<double>(info.final_decimate);
      }
    }
  }
  res.pos_med_full = median_of(err_full);
  res.pos_med_adaptive = median_of(err_adaptive);
  res.poses_full = static_cast<int>(err_full.size());
  res.poses_adaptive = static_cast<int>(err_adaptive.size());
  return res;
}

double sum_of(const std::vector<double>& v) {
  double s = 0.0;
  for (const double x : v) s += x;
  return s;
}

void print_speed_text(const SpeedResult& r) {
  const double total_full = sum_of(r.full_ms), total_adaptive = sum_of(r.adaptive_ms);
  const double n = std::max(1, r.frames);
  std::printf("\n=== Frame time: detection + Joint fusion, full frame at quad_decimate 1 vs adaptive ===\n");
  std::printf("%d rendered frames of a landing from 10 m to 0.5 m with lateral motion, sensor noise %.1f grey, "
              "blur %.2f px (seed %llu); wall clock, one thread\n",
              r.frames, r.cfg.noise, r.cfg.blur, static_cast<unsigned long long>(r.cfg.seed));
  std::printf("  %-22s %9s %9s %9s %9s %10s\n", "mode", "mean ms", "median", "p95", "max", "total ms");
  std::printf("  %-22s %9.2f %9.2f %9.2f %9.2f %10.1f\n", "full frame, decimate 1", total_full / n,
              median_of(r.full_ms), percentile_of(r.full_ms, 0.95), percentile_of(r.full_ms, 1.0), total_full);
  std::printf("  %-22s %9.2f %9.2f %9.2f %9.2f %10.1f\n", "adaptive (ROI + decim.)", total_adaptive / n,
              median_of(r.adaptive_ms), percentile_of(r.adaptive_ms, 0.95), percentile_of(r.adaptive_ms, 1.0),
              total_adaptive);
  std::printf("  speed-up (total wall time): %.2fx (issue 6 asks at least 3x); in CPU time (std::clock): %.1f ms vs "
              "%.1f ms, %.2fx\n",
              total_full / total_adaptive, r.full_cpu_ms, r.adaptive_cpu_ms, r.full_cpu_ms / r.adaptive_cpu_ms);
  std::printf("  same tag ids in %d of %d frames (%.1f %%), within one tag in %d (%.1f %%; issue 6 asks 95 %%)\n",
              r.identical, r.frames, 100.0 * r.identical / n, r.within_one, 100.0 * r.within_one / n);
  std::printf("  tags per frame: full %.2f, adaptive %.2f; adaptive frames: ROI only %d, full frame %d, a second "
              "pass %d; mean detected area %.1f %% of the frame\n",
              r.full_tags / n, r.adaptive_tags / n, r.mode_roi, r.mode_full, r.mode_fallback,
              100.0 * r.detected_fraction / n);
  std::printf("  Joint position error, median: full %.4f m (%d poses), adaptive %.4f m (%d poses)\n",
              r.pos_med_full, r.poses_full, r.pos_med_adaptive, r.poses_adaptive);
  std::printf("  by altitude:  band(m)   frames  full ms  adaptive ms  speed-up  area %%  decimate\n");
  for (const auto& b : r.bands) {
    if (b.frames == 0) continue;
    const double bf = b.frames;
    std::printf("            %4.1f-%-4.1f  %6d  %7.2f  %11.2f  %7.2fx  %6.1f  %8.2f\n", b.lo_m, b.hi_m, b.frames,
                b.full_ms / bf, b.adaptive_ms / bf, b.full_ms / b.adaptive_ms, 100.0 * b.roi_fraction / bf,
                b.decimate / bf);
  }
}

std::string speed_json(const SpeedResult& r) {
  const double total_full = sum_of(r.full_ms), total_adaptive = sum_of(r.adaptive_ms);
  const double n = std::max(1, r.frames);
  std::string s = "{\"frames\": " + std::to_string(r.frames) + ", \"noise_sd_grey\": " + jnum(r.cfg.noise, 2) +
                  ", \"blur_sigma_px\": " + jnum(r.cfg.blur, 2) + ", \"seed\": " + std::to_string(r.cfg.seed) +
                  ",\n   \"full_ms\": {\"mean\": " + jnum(total_full / n, 3) + ", \"median\": " +
                  jnum(median_of(r.full_ms), 3) + ", \"p95\": " + jnum(percentile_of(r.full_ms, 0.95), 3) +
                  ", \"max\": " + jnum(percentile_of(r.full_ms, 1.0), 3) + "},\n   \"adaptive_ms\": {\"mean\": " +
                  jnum(total_adaptive / n, 3) + ", \"median\": " + jnum(median_of(r.adaptive_ms), 3) +
                  ", \"p95\": " + jnum(percentile_of(r.adaptive_ms, 0.95), 3) + ", \"max\": " +
                  jnum(percentile_of(r.adaptive_ms, 1.0), 3) + "},\n   \"speedup\": " +
                  jnum(total_full / total_adaptive, 3) + ", \"cpu_ms\": {\"full\": " + jnum(r.full_cpu_ms, 1) +
                  ", \"adaptive\": " + jnum(r.adaptive_cpu_ms, 1) +
                  "}, \"identical_frames\": " + std::to_string(r.identical) +
                  ", \"within_one_frames\": " + std::to_string(r.within_one) +
                  ", \"within_one_fraction\": " + jnum(r.within_one / n, 4) +
                  ", \"adaptive_modes\": {\"roi\": " + std::to_string(r.mode_roi) +
                  ", \"full_frame\": " + std::to_string(r.mode_full) +
                  ", \"second_pass\": " + std::to_string(r.mode_fallback) +
                  "}, \"mean_detected_fraction\": " + jnum(r.detected_fraction / n, 4) + ",\n   \"bands\": [";
  bool first = true;
  for (const auto& b : r.bands) {
    if (b.frames == 0) continue;
    const double bf = b.frames;
    s += std::string(first ? "" : ", ") + "{\"from_m\": " + jnum(b.hi_m, 1) + ", \"to_m\": " + jnum(b.lo_m, 1) +
         ", \"frames\": " + std::to_string(b.frames) + ", \"full_ms\": " + jnum(b.full_ms / bf, 3) +
         ", \"adaptive_ms\": " + jnum(b.adaptive_ms / bf, 3) + ", \"mean_decimate\": " + jnum(b.decimate / bf, 2) +
         "}";
    first = false;
  }
  s += "]}";
  return s;
}

bool speed_passes(const SpeedResult& r) {
  return r.frames > 0 && sum_of(r.full_ms) >= 3.0 * sum_of(r.adaptive_ms) &&
         r.within_one >= 0.95 * static_cast<double>(r.frames);
}

// =====================================================================  calibrate

struct CalibrateConfig {
  std::vector<double> noises{0.0, 5.0};
  std::vector<double> blurs{0.0, 0.7, 1.0, 1.4};
  long views = 2;
  long threads = 2;
  std::uint64_t seed = 3;
  bool json = false;
};

struct CalibrateRow {
  double noise, blur;
  double big_px = kNaN, small_px = kNaN;  // smallest edge (px) from which on half the tags or more are found
};

// Smallest px edge e of the grid with a detection rate >= 0.5 at e and every larger e.
double threshold_px(const std::vector<int>& hit, const std::vector<int>& seen, int px0) {
  double t = kNaN;
  for (int i = static_cast<int>(hit.size()) - 1; i >= 0; --i) {
    const std::size_t k = static_cast<std::size_t>(i);
    if (seen[k] == 0) continue;
    if (2 * hit[k] < seen[k]) break;
    t = px0 + i;
  }
  return t;
}

int run_calibrate(const CalibrateConfig& cfg) {
  const PinholeCamera<double> cam;
  const PadLayout<double> layout = reference_pad<double>();
  constexpr int kPx0 = 8, kPx1 = 30;  // tag edges probed, px
  constexpr int kSteps = kPx1 - kPx0 + 1;
  const double sizes[2] = {0.30, 0.05};
  std::vector<CalibrateRow> rows;
  for (const double noise : cfg.noises) {
    for (const double blur : cfg.blurs) {
      const sim::RenderParams rp = render_params(noise, blur);
      const int views = static_cast<int>(cfg.views);
      const int n = 2 * kSteps * views;
      std::vector<int> hit(static_cast<std::size_t>(n), 0), seen(static_cast<std::size_t>(n), 0);
      const sim::Rng base(cfg.seed);
      parallel_for<StudyWorker>(
          n, static_cast<int>(cfg.threads), [&]() { return std::make_unique<StudyWorker>(rp, cam); },
          [&](int j, StudyWorker& w) {
            const int cls = j / (kSteps * views);
            const int step = (j / views) % kSteps;
            const double size = sizes[cls];
            const double altitude = cam.fx * size / static_cast<double>(kPx0 + step);
            sim::Rng view_rng = base.split(static_cast<std::uint64_t>(2 * j));
            sim::Rng noise_rng = base.split(static_cast<std::uint64_t>(2 * j + 1));
            const Transform3<double> truth = sim::random_aimed_view(view_rng, altitude, 0.0, 0.03 * altitude);
            if (w.renderer.render(cam, truth, noise_rng, w.frame.data(), cam.width, cam.height, cam.width) !=
                Status::Ok) {
              return;
            }
            Observations obs;
            static_cast<void>(w.detector.detect(w.frame.data(), cam.width, cam.height, cam.width, obs));
            for (const auto& t : layout) {
              if (std::abs(t.size_m - size) > 1e-9) continue;
              bool in_view = true;  // with its white margin, 2 px inside the image
              for (int c = 0; c < 4; ++c) {
                const Vec3<double> P = truth * (t.platform_T_tag * tag_corner<double>(c, 1.25 * t.size_m));
                if (!(P.z() > 0.0) || !cam.contains(cam.project(P), 2.0)) in_view = false;
              }
              if (!in_view) continue;
              ++seen[static_cast<std::size_t>(j)];
              for (const auto& o : obs) {
                if (o.id == t.id && check_detection(o, layout, cam, truth).usable()) {
                  ++hit[static_cast<std::size_t>(j)];
                }
              }
            }
          });
      CalibrateRow row{noise, blur, kNaN, kNaN};
      for (int cls = 0; cls < 2; ++cls) {
        std::vector<int> h(kSteps, 0), s(kSteps, 0);
        for (int j = 0; j < n; ++j) {
          if (j / (kSteps * views) != cls) continue;
          const std::size_t step = static_cast<std::size_t>((j / views) % kSteps);
          h[step] += hit[static_cast<std::size_t>(j)];
          s[step] += seen[static_cast<std::size_t>(j)];
        }
        (cls == 0 ? row.big_px : row.small_px) = threshold_px(h, s, kPx0);
      }
      rows.push_back(row);
    }
  }
  // The paper: big tags up to about 9.0 m, tags 6-9 up to about 1.5 m.
  auto range_of = [&](double px, double size) { return std::isfinite(px) ? cam.fx * size / px : kNaN; };
  auto mismatch = [&](const CalibrateRow& r) {
    const double big = range_of(r.big_px, 0.30), small = range_of(r.small_px, 0.05);
    if (!std::isfinite(big) || !std::isfinite(small)) return 1e9;
    return std::abs(big - 9.0) / 9.0 + std::abs(small - 1.5) / 1.5;
  };
  std::size_t best = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (mismatch(rows[i]) < mismatch(rows[best])) best = i;
  }
  if (cfg.json) {
    std::printf("{\"views\": %ld, \"seed\": %llu, \"rows\": [", cfg.views, static_cast<unsigned long long>(cfg.seed));
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const CalibrateRow& r = rows[i];
      std::printf("%s\n  {\"noise_sd_grey\": %s, \"blur_sigma_px\": %s, \"big_min_px\": %s, \"big_range_m\": %s, "
                  "\"small_min_px\": %s, \"small_range_m\": %s, \"mismatch\": %s}",
                  i ? "," : "", jnum(r.noise, 2).c_str(), jnum(r.blur, 2).c_str(), jnum(r.big_px, 0).c_str(),
                  jnum(range_of(r.big_px, 0.30), 2).c_str(), jnum(r.small_px, 0).c_str(),
                  jnum(range_of(r.small_px, 0.05), 2).c_str(), jnum(mismatch(r), 3).c_str());
    }
    std::printf("\n], \"best\": %zu}\n", best);
    return 0;
  }
  std::printf("Which rendered frames are as hard as the paper's? Straight-down views, %ld per tag size and edge "
              "length, edges %d..%d px;\nsmallest edge from which on at least half of the tags in view are found "
              "(libapriltag 3.3, tag36h11, quad_decimate 1), and the range it means.\n",
              cfg.views, kPx0, kPx1);
  std::printf("  noise(grey) blur(px) | tags 10-13 (0.30 m): px  range(m) | tags 6-9 (0.05 m): px  range(m) | "
              "mismatch\n");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const CalibrateRow& r = rows[i];
    std::printf("  %11.1f %8.2f | %25s %9s | %22s %9s | %7.3f%s\n", r.noise, r.blur, tnum(r.big_px, 0, 2).c_str(),
                tnum(range_of(r.big_px, 0.30), 2, 0).c_str(), tnum(r.small_px, 0, 2).c_str(),
                tnum(range_of(r.small_px, 0.05), 2, 0).c_str(), mismatch(r),
                mismatch(r) <= mismatch(rows[best]) + 1e-9 ? "  <- closest" : "");
  }
  std::printf("Paper (Sec. 5.2): tags 10-13 up to about 9.0 m, tags 6-9 only under about 1.5 m (both about 17.7 px "
              "at fx = 530).\nmismatch = |range_big - 9| / 9 + |range_small - 1.5| / 1.5. deckland-vision uses "
              "noise %.1f, blur %.2f as its paper-like setting.\n",
              kPaperNoiseGrey, kPaperBlurPx);
  return 0;
}

// =====================================================================  render

struct RenderConfig {
  std::string out_dir;
  long frames = 60;
  double noise = kPaperNoiseGrey;
  double blur = kPaperBlurPx;
  double shadow = 1.0;
  std::uint64_t seed = 5;
};

int run_render(const RenderConfig& cfg) {
  std::error_code ec;
  fs::create_directories(cfg.out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "deckland-vision render: cannot create %s: %s\n", cfg.out_dir.c_str(), ec.message().c_str());
    return 1;
  }
  const PinholeCamera<double> cam;
  sim::RenderParams rp = render_params(cfg.noise, cfg.blur);
  rp.shadow_factor = cfg.shadow;
  sim::PadRenderer renderer(reference_pad<double>(), rp);
  if (renderer.status() != Status::Ok) {
    std::fprintf(stderr, "deckland-vision render: renderer: %s\n", to_string(renderer.status()));
    return 1;
  }
  sim::Rng rng(cfg.seed);
  examples::GrayImage img;
  img.width = cam.width;
  img.height = cam.height;
  img.pixels.resize(static_cast<std::size_t>(cam.width * cam.height));
  std::string truth = "frame,x,y,z,qw,qx,qy,qz\n";
  std::string err;
  const int n = static_cast<int>(cfg.frames);
  for (int k = 0; k < n; ++k) {
    const Transform3<double> T = landing_pose(k, n);
    if (renderer.render(cam, T, rng, img.pixels.data(), cam.width, cam.height, cam.width) != Status::Ok) return 1;
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04d.pgm", k);
    if (!examples::write_file((fs::path(cfg.out_dir) / name).string(), examples::encode_pgm(img), err)) {
      std::fprintf(stderr, "deckland-vision render: %s\n", err.c_str());
      return 1;
    }
    const Quat<double> q(T.linear());
    char row[256];
    std::snprintf(row, sizeof row, "%s,%.6f,%.6f,%.6f,%.7f,%.7f,%.7f,%.7f\n", name, T.translation().x(),
                  T.translation().y(), T.translation().z(), q.w(), q.x(), q.y(), q.z());
    truth += row;
  }
  const std::string truth_path = (fs::path(cfg.out_dir) / "truth.csv").string();
  if (!examples::write_file(truth_path, std::vector<std::uint8_t>(truth.begin(), truth.end()), err)) {
    std::fprintf(stderr, "deckland-vision render: %s\n", err.c_str());
    return 1;
  }
  std::printf("wrote %d frames (640x480 PGM, landing from 10 m to 0.5 m, noise %.1f grey, blur %.2f px, shadow "
              "factor %.2f) and truth.csv (camera_T_platform per frame) to %s\n",
              n, cfg.noise, cfg.blur, cfg.shadow, cfg.out_dir.c_str());
  std::printf("replay them with:\n  deckland-vision replay %s --fx %.1f --fy %.1f --cx %.1f --cy %.1f --truth %s "
              "--out replay.csv --annotate annotated\n",
              cfg.out_dir.c_str(), cam.fx, cam.fy, cam.cx, cam.cy, truth_path.c_str());
  return 0;
}

// =====================================================================  replay

struct ReplayConfig {
  std::string dir;
  double fx = kNaN, fy = kNaN, cx = kNaN, cy = kNaN;
  std::string layout = "reference";
  FusionMethod method = FusionMethod::Joint;
  std::string out;       // CSV file ("" = stdout)
  std::string annotate;  // folder for annotated frames ("" = none)
  std::string truth;     // truth CSV ("" = none)
  bool adaptive = false;
};

/// A layout CSV: one tag per line, `id,size,x,y,z,qw,qx,qy,qz` (m; the tag's
/// pose in deckland's platform frame), '#' comments and a header line allowed.
bool load_layout(const std::string& path, PadLayout<double>& layout, std::string& error) {
  if (path == "reference") {
    layout = reference_pad<double>();
    return true;
  }
  std::vector<std::uint8_t> bytes;
  if (!examples::read_file(path, bytes, error)) {
    error = "--layout: " + path + ": " + error;
    return false;
  }
  layout = PadLayout<double>();
  const std::string text(bytes.begin(), bytes.end());
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t\r")] == '#') continue;
    double v[9];
    int id = 0;
    const int got = std::sscanf(line.c_str(), "%d , %lf , %lf , %lf , %lf , %lf , %lf , %lf , %lf", &id, &v[1],
                                &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8]);
    if (got != 9) {
      if (line_no == 1) continue;  // a header
      error = "--layout: " + path + ":" + std::to_string(line_no) + ": need id,size,x,y,z,qw,qx,qy,qz";
      return false;
    }
    const Status s = layout.add(id, v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8]);
    if (s != Status::Ok) {
      error = "--layout: " + path + ":" + std::to_string(line_no) + ": tag " + std::to_string(id) + ": " + to_string(s);
      return false;
    }
  }
  if (layout.empty()) {
    error = "--layout: " + path + ": no tags";
    return false;
  }
  return true;
}

struct TruthRow {
  std::string frame;
  Transform3<double> camera_T_platform;
};

bool load_truth(const std::string& path, std::vector<TruthRow>& rows, std::string& error) {
  std::vector<std::uint8_t> bytes;
  if (!examples::read_file(path, bytes, error)) {
    error = "--truth: " + path + ": " + error;
    return false;
  }
  const std::string text(bytes.begin(), bytes.end());
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    const std::size_t comma = line.find(',');
    if (comma == std::string::npos) continue;
    double v[7];
    if (std::sscanf(line.c_str() + comma + 1, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                    &v[6]) != 7) {
      continue;  // the header
    }
    const Quat<double> q = Quat<double>(v[3], v[4], v[5], v[6]).normalized();
    rows.push_back(
        {line.substr(0, comma), make_transform<double>(q.toRotationMatrix(), Vec3<double>(v[0], v[1], v[2]))});
  }
  if (rows.empty()) {
    error = "--truth: " + path + ": no rows frame,x,y,z,qw,qx,qy,qz";
    return false;
  }
  return true;
}

// --- annotation (the paper's Fig. 12: tags outlined in magenta, ids in blue)

constexpr std::array<std::array<std::uint8_t, 5>, 10> kDigits3x5{{
    {0b111, 0b101, 0b101, 0b101, 0b111},  // 0
    {0b010, 0b110, 0b010, 0b010, 0b111},  // 1
    {0b111, 0b001, 0b111, 0b100, 0b111},  // 2
    {0b111, 0b001, 0b111, 0b001, 0b111},  // 3
    {0b101, 0b101, 0b111, 0b001, 0b001},  // 4
    {0b111, 0b100, 0b111, 0b001, 0b111},  // 5
    {0b111, 0b100, 0b111, 0b101, 0b111},  // 6
    {0b111, 0b001, 0b001, 0b001, 0b001},  // 7
    {0b111, 0b101, 0b111, 0b101, 0b111},  // 8
    {0b111, 0b101, 0b111, 0b001, 0b111},  // 9
}};

struct Rgb {
  std::uint8_t r, g, b;
};

void put(examples::RgbImage& img, int u, int v, Rgb c) {
  if (u < 0 || v < 0 || u >= img.width || v >= img.height) return;
  std::uint8_t* p = &img.rgb[static_cast<std::size_t>(3 * (v * img.width + u))];
  p[0] = c.r;
  p[1] = c.g;
  p[2] = c.b;
}

void draw_line(examples::RgbImage& img, const Vec2<double>& a, const Vec2<double>& b, Rgb c, int thickness) {
  const double len = (b - a).norm();
  if (!std::isfinite(len)) return;
  const int steps = std::max(1, static_cast<int>(std::ceil(2.0 * len)));
  for (int s = 0; s <= steps; ++s) {
    const Vec2<double> p = a + (b - a) * (static_cast<double>(s) / steps);
    const int u = static_cast<int>(std::lround(p.x())), v = static_cast<int>(std::lround(p.y()));
    for (int dv = 0; dv < thickness; ++dv) {
      for (int du = 0; du < thickness; ++du) put(img, u + du - thickness / 2, v + dv - thickness / 2, c);
    }
  }
}

/// Draws the decimal `number` centred on `centre`, 3x5 cells of `scale` px, on a white box.
void draw_number(examples::RgbImage& img, int number, const Vec2<double>& centre, int scale, Rgb c) {
  const std::string s = std::to_string(number);
  const int w = static_cast<int>(s.size()) * 4 * scale - scale, h = 5 * scale;
  const int u0 = static_cast<int>(std::lround(centre.x())) - w / 2;
  const int v0 = static_cast<int>(std::lround(centre.y())) - h / 2;
  for (int v = -scale; v < h + scale; ++v) {
    for (int u = -scale; u < w + scale; ++u) put(img, u0 + u, v0 + v, Rgb{255, 255, 255});
  }
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto& glyph = kDigits3x5[static_cast<std::size_t>(s[k] - '0')];
    for (int row = 0; row < 5; ++row) {
      for (int col = 0; col < 3; ++col) {
        if (((glyph[static_cast<std::size_t>(row)] >> (2 - col)) & 1) == 0) continue;
        for (int dv = 0; dv < scale; ++dv) {
          for (int du = 0; du < scale; ++du) {
            put(img, u0 + static_cast<int>(k) * 4 * scale + col * scale + du, v0 + row * scale + dv, c);
          }
        }
      }
    }
  }
}

examples::RgbImage annotate(const examples::GrayImage& gray, const Observations& obs,
                            const FusionResult<double>* fused, const PinholeCamera<double>& cam) {
  examples::RgbImage img;
  img.width = gray.width;
  img.height = gray.height;
  img.rgb.resize(static_cast<std::size_t>(3 * gray.width * gray.height));
  for (std::size_t i = 0; i < gray.pixels.size(); ++i) {
    img.rgb[3 * i] = img.rgb[3 * i + 1] = img.rgb[3 * i + 2] = gray.pixels[i];
  }
  const Rgb magenta{255, 0, 255}, blue{0, 0, 255}, green{0, 200, 0};
  for (const auto& o : obs) {
    for (std::size_t k = 0; k < 4; ++k) draw_line(img, o.corners_px[k], o.corners_px[(k + 1) & 3], magenta, 2);
    Vec2<double> centre = Vec2<double>::Zero();
    double edge = 0.0;
    for (std::size_t k = 0; k < 4; ++k) {
      centre += 0.25 * o.corners_px[k];
      edge += 0.25 * (o.corners_px[k] - o.corners_px[(k + 1) & 3]).norm();
    }
    draw_number(img, o.id, centre, std::clamp(static_cast<int>(edge / 16.0), 1, 4), blue);
  }
  if (fused != nullptr && fused->ok()) {
    // the fused pad frame: origin and its x axis (toward the bow), 0.25 m
    const Transform3<double>& T = fused->camera_T_platform;
    const Vec3<double> o = T * Vec3<double>::Zero(), x = T * Vec3<double>(0.25, 0.0, 0.0);
    const Vec3<double> y = T * Vec3<double>(0.0, 0.25, 0.0);
    if (o.z() > 0.05 && x.z() > 0.05 && y.z() > 0.05) {
      draw_line(img, cam.project(o), cam.project(x), green, 2);
      draw_line(img, cam.project(o), cam.project(y), Rgb{0, 160, 255}, 1);
    }
  }
  return img;
}

std::string lower_ext(const fs::path& p) {
  std::string e = p.extension().string();
  for (char& ch : e) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return e;
}

int run_replay(const ReplayConfig& cfg) {
  PadLayout<double> layout;
  std::string err;
  if (!load_layout(cfg.layout, layout, err)) return fail("replay", err);
  std::vector<TruthRow> truth;
  if (!cfg.truth.empty() && !load_truth(cfg.truth, truth, err)) return fail("replay", err);
  std::error_code ec;
  if (!fs::is_directory(cfg.dir, ec)) return fail("replay", "DIR '" + cfg.dir + "' is not a folder");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(cfg.dir, ec)) {
    const std::string e = lower_ext(entry.path());
    if (e == ".pgm" || e == ".pnm" || e == ".ppm" || e == ".png") files.push_back(entry.path());
  }
  if (ec) return fail("replay", "cannot list '" + cfg.dir + "': " + ec.message());
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return a.filename().string() < b.filename().string();
  });
  if (!cfg.annotate.empty()) {
    fs::create_directories(cfg.annotate, ec);
    if (ec) return fail("replay", "--annotate: cannot create '" + cfg.annotate + "': " + ec.message());
  }
  std::FILE* out = stdout;
  if (!cfg.out.empty()) {
    out = std::fopen(cfg.out.c_str(), "w");
    if (out == nullptr) return fail("replay", "--out: cannot create '" + cfg.out + "'");
  }
  bool write_failed = false;  // an output that could not be written: exit 1 after the summary
  std::fprintf(out, "frame,tags_seen,ids,method,n_used,x,y,z,qw,qx,qy,qz,reproj_rms_px,status%s\n",
               truth.empty() ? "" : ",err_pos_m,err_rot_deg");

  std::unique_ptr<Fusion> fusion;
  std::unique_ptr<adapters::AdaptiveTagDetector<>> adaptive;
  adapters::AprilTagDetector detector;
  int width = -1, height = -1;
  Transform3<double> prior = Transform3<double>::Identity();
  bool have_prior = false;
  int n_frames = 0, n_pose = 0, n_unreadable = 0, tags_total = 0, min_tags = 1 << 30, max_tags = 0;
  std::vector<double> pos_err, rot_err;
  for (const fs::path& file : files) {
    const std::string name = file.filename().string();
    ++n_frames;
    examples::GrayImage img;
    std::string why;
    bool readable = false;
    if (lower_ext(file) == ".png") {
      why = "PNG is not supported (convert to PGM)";
    } else {
      readable = examples::read_pnm_file(file.string(), img, why);
    }
    if (readable && (img.width != width || img.height != height)) {
      PinholeCamera<double> cam{cfg.fx, cfg.fy, cfg.cx, cfg.cy, img.width, img.height};
      fusion = std::make_unique<Fusion>(layout, cam);
      if (cfg.adaptive) adaptive = std::make_unique<adapters::AdaptiveTagDetector<>>(layout, cam);
      width = img.width;
      height = img.height;
      have_prior = false;
      if (fusion->config_status() != Status::Ok || (adaptive && adaptive->status() != Status::Ok)) {
        readable = false;
        why = "frame size unusable";
      }
    }
    if (!readable) {
      ++n_unreadable;
      std::string status = "unreadable: " + why;
      for (char& ch : status) {
        if (ch == ',' || ch == '"') ch = ';';
      }
      std::fprintf(out, "%s,0,,%s,0,,,,,,,,,%s%s\n", name.c_str(), to_string(cfg.method), status.c_str(),
                   truth.empty() ? "" : ",,");
      continue;
    }
    Observations obs;
    Status det_status;
    if (cfg.adaptive) {
      det_status = adaptive->detect(img.pixels.data(), img.width, img.height, img.width,
                                    have_prior ? &prior : nullptr, obs);
    } else {
      det_status = detector.detect(img.pixels.data(), img.width, img.height, img.width, obs);
    }
    std::string ids;
    for (const auto& o : obs) ids += (ids.empty() ? "" : " ") + std::to_string(o.id);
    tags_total += static_cast<int>(obs.size());
    min_tags = std::min(min_tags, static_cast<int>(obs.size()));
    max_tags = std::max(max_tags, static_cast<int>(obs.size()));
    const FusionResult<double> r = fusion->fuse(obs, cfg.method, have_prior ? &prior : nullptr);
    have_prior = r.ok();
    if (r.ok()) prior = r.camera_T_platform;
    std::string status = r.ok() ? "ok" : (r.status == Status::EmptyInput ? "no_tags" : to_string(r.status));
    if (det_status != Status::Ok && det_status != Status::CapacityExceeded) {
      status += std::string(" (detector: ") + to_string(det_status) + ")";
    }
    if (r.ok()) {
      ++n_pose;
      const Vec3<double> t = r.camera_T_platform.translation();
      const Quat<double> q(r.camera_T_platform.linear());
      std::fprintf(out, "%s,%zu,%s,%s,%d,%.5f,%.5f,%.5f,%.6f,%.6f,%.6f,%.6f,%.3f,%s", name.c_str(), obs.size(),
                   ids.c_str(), to_string(r.method), r.n_used, t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z(),
                   r.reproj_rms_px, status.c_str());
    } else {
      std::fprintf(out, "%s,%zu,%s,%s,0,,,,,,,,,%s", name.c_str(), obs.size(), ids.c_str(), to_string(cfg.method),
                   status.c_str());
    }
    if (!truth.empty()) {
      const TruthRow* tr = nullptr;
      for (const auto& row : truth) {
        if (row.frame == name) tr = &row;
      }
      if (tr != nullptr && r.ok()) {
        const double pe = position_error_m(r.camera_T_platform, tr->camera_T_platform);
        const double re = rotation_error_deg(r.camera_T_platform, tr->camera_T_platform);
        pos_err.push_back(pe);
        rot_err.push_back(re);
        std::fprintf(out, ",%.5f,%.4f", pe, re);
      } else {
        std::fprintf(out, ",,");
      }
    }
    std::fprintf(out, "\n");
    if (!cfg.annotate.empty()) {
      const examples::RgbImage ann = annotate(img, obs, &r, fusion->camera());
      const std::string path = (fs::path(cfg.annotate) / (file.stem().string() + ".ppm")).string();
      std::string werr;
      if (!examples::write_file(path, examples::encode_ppm(ann), werr)) {
        std::fprintf(stderr, "deckland-vision replay: %s\n", werr.c_str());
        write_failed = true;
      }
    }
  }
  if (out != stdout && !examples::close_output(out)) {
    std::fprintf(stderr, "deckland-vision replay: writing '%s' failed\n", cfg.out.c_str());
    write_failed = true;
  }
  if (out == stdout && std::fflush(stdout) != 0) write_failed = true;
  const int readable_frames = n_frames - n_unreadable;
  std::fprintf(stderr,
               "deckland-vision replay: %d frames (%d unreadable), a pose in %d; tags per readable frame: mean %.2f, "
               "min %d, max %d; method %s%s\n",
               n_frames, n_unreadable, n_pose, readable_frames > 0 ? double(tags_total) / readable_frames : 0.0,
               readable_frames > 0 ? min_tags : 0, max_tags, to_string(cfg.method),
               cfg.adaptive ? " (adaptive detector)" : "");
  if (!pos_err.empty()) {
    std::fprintf(stderr,
                 "  against --truth: position error median %.4f m, p95 %.4f m; rotation error median %.3f deg\n",
                 median_of(pos_err), percentile_of(pos_err, 0.95), median_of(rot_err));
  }
  return write_failed ? 1 : 0;
}

// =====================================================================  commands

void usage_main(std::FILE* f) {
  std::fprintf(f,
               "usage: deckland-vision <command> [flags]   (deckland-vision <command> --help for its flags)\n"
               "  study      detection range per tag, tags per altitude and pad-pose error per fusion method,\n"
               "             on clean and paper-like rendered frames, then the speed comparison\n"
               "  speed      frame time: full-frame decimate-1 detection vs the adaptive detector\n"
               "  calibrate  which render noise and blur match the paper's detection ranges\n"
               "  render     write a rendered landing sequence as PGM frames (+ truth.csv)\n"
               "  replay     detection and fusion on every PGM frame of a folder -> CSV (+ annotated frames)\n");
}

void usage_study(std::FILE* f) {
  std::fprintf(f,
               "usage: deckland-vision study [--json] [--noise SD] [--blur PX] [--views N] [--seed S] [--threads N]\n"
               "                             [--max-alt M] [--no-speed] [--speed-frames N]\n"
               "  Sweeps the camera straight down and tilted 10 and 25 deg (line of sight through the pad) from\n"
               "  0.5 m to --max-alt above the reference pad, renders 640x480 frames (fx = fy = 530), detects with\n"
               "  libapriltag (full frame, quad_decimate 1) and fuses with PaperLinear, Robust and Joint; twice:\n"
               "  clean frames, and paper-like frames (sensor noise and blur).\n"
               "  --noise SD        paper-like sensor noise, grey levels, 0..64 (default %.1f)\n"
               "  --blur PX         paper-like Gaussian blur sigma, px, 0..8 (default %.2f)\n"
               "  --views N         random views (azimuth, yaw, offset) per altitude and tilt, 1..100 (default 4)\n"
               "  --seed S          Rng seed (default 1)\n"
               "  --threads N       worker threads of the sweeps, 1..64 (default 2; the speed part uses one)\n"
               "  --max-alt M       highest altitude, 2..30 m (default 14)\n"
               "  --no-speed        skip the speed comparison\n"
               "  --speed-frames N  frames of the speed comparison, 10..10000 (default 100)\n"
               "  --json            JSON instead of text\n",
               kPaperNoiseGrey, kPaperBlurPx);
}

void usage_speed(std::FILE* f) {
  std::fprintf(f,
               "usage: deckland-vision speed [--frames N] [--noise SD] [--blur PX] [--seed S] [--json]\n"
               "  Frame time (detection + Joint fusion) of full-frame quad_decimate-1 detection against the adaptive\n"
               "  detector over a rendered landing from 10 m to 0.5 m; exit 1 unless the adaptive mode is at least\n"
               "  3x faster and finds the same tags within one on at least 95 %% of frames.\n"
               "  --frames N  frames, 10..10000 (default 200)\n"
               "  --noise SD  sensor noise, grey levels, 0..64 (default %.1f)\n"
               "  --blur PX   blur sigma, px, 0..8 (default %.2f)\n"
               "  --seed S    Rng seed of the sensor noise (default 7)\n"
               "  --json      JSON instead of text\n",
               kPaperNoiseGrey, kPaperBlurPx);
}

void usage_calibrate(std::FILE* f) {
  std::fprintf(f,
               "usage: deckland-vision calibrate [--noise-list A,B,..] [--blur-list A,B,..] [--views N] [--threads N]\n"
               "                                 [--seed S] [--json]\n"
               "  For every (noise, blur) pair: the smallest tag edge (px) libapriltag finds on rendered frames,\n"
               "  for the 0.30 m and the 0.05 m tags, as a range, against the paper's 9 m and 1.5 m.\n"
               "  --noise-list  sensor noise values, grey levels, 0..64 (default 0,5)\n"
               "  --blur-list   blur sigmas, px, 0..8 (default 0,0.7,1,1.4)\n"
               "  --views N     views per tag size and edge length, 1..50 (default 2)\n"
               "  --threads N   worker threads, 1..64 (default 2)\n"
               "  --seed S      Rng seed (default 3)\n"
               "  --json        JSON instead of text\n");
}

void usage_render(std::FILE* f) {
  std::fprintf(f,
               "usage: deckland-vision render OUTDIR [--frames N] [--noise SD] [--blur PX] [--shadow F] [--seed S]\n"
               "                                     [--clean]\n"
               "  Writes frame_0000.pgm ... of a rendered landing from 10 m to 0.5 m (640x480, fx = fy = 530,\n"
               "  cx = 319.5, cy = 239.5) and truth.csv (camera_T_platform per frame) to OUTDIR.\n"
               "  --frames N  frames, 1..10000 (default 60)\n"
               "  --noise SD  sensor noise, grey levels, 0..64 (default %.1f)\n"
               "  --blur PX   blur sigma, px, 0..8 (default %.2f)\n"
               "  --shadow F  radiance factor of a shadow band over tags 12 and 13, 0..1 (default 1 = none;\n"
               "              the paper's Fig. 12b lost tag 12 to the roll-bar's shadow)\n"
               "  --seed S    Rng seed of the sensor noise (default 5)\n"
               "  --clean     no noise, no blur\n",
               kPaperNoiseGrey, kPaperBlurPx);
}

void usage_replay(std::FILE* f) {
  std::fprintf(f,
               "usage: deckland-vision replay DIR --fx F --fy F --cx C --cy C [--layout reference|FILE.csv]\n"
               "                              [--method joint|robust|paper] [--out FILE.csv] [--annotate OUTDIR]\n"
               "                              [--adaptive] [--truth FILE.csv]\n"
               "  Detects (libapriltag, tag36h11) and fuses every PGM/PPM frame of DIR in name order and writes one\n"
               "  CSV row per frame: frame,tags_seen,ids,method,n_used,x,y,z,qw,qx,qy,qz,reproj_rms_px,status\n"
               "  (tags_seen: libapriltag's detections, any id; ids: theirs, space-separated; n_used: tags the fusion\n"
               "  used; x..qz = camera_T_platform, optical frame, m; reproj_rms_px over the used corners; status: ok,\n"
               "  no_tags or the fusion's status). Unreadable frames (PNG included) get a row with\n"
               "  status 'unreadable: ...' and the run goes on. A summary goes to stderr.\n"
               "  --fx --fy --cx --cy  pinhole intrinsics, px (undistorted frames; centre of pixel (u, v) at (u, v))\n"
               "  --layout   'reference' (default) or a CSV of id,size,x,y,z,qw,qx,qy,qz (platform frame, m)\n"
               "  --method   joint (default), robust or paper (PaperLinear, the paper's Eqs. 1-3)\n"
               "  --out      CSV file (default: stdout)\n"
               "  --annotate write each frame as OUTDIR/<name>.ppm with the tags outlined in magenta, their ids in\n"
               "             blue and the fused pad axes (bow green, starboard light blue), like the paper's Fig. 12\n"
               "  --adaptive use the adaptive detector (ROI + decimation from the previous pose)\n"
               "  --truth    truth.csv from 'deckland-vision render': adds err_pos_m, err_rot_deg\n");
}

bool wants_help(const Args& a) { return a.is("--help") || a.is("-h"); }

int cmd_study(Args a) {
  StudyConfig cfg;
  for (; !a.done(); ++a.i) {
    if (wants_help(a)) {
      usage_study(stdout);
      return 0;
    }
    if (a.is("--json")) {
      cfg.json = true;
    } else if (a.is("--no-speed")) {
      cfg.speed = false;
    } else if (a.is("--noise")) {
      if (!a.number("--noise", 0.0, 64.0, cfg.paper_noise)) return a.rc;
    } else if (a.is("--blur")) {
      if (!a.number("--blur", 0.0, 8.0, cfg.paper_blur)) return a.rc;
    } else if (a.is("--views")) {
      if (!a.integer("--views", 1, 100, cfg.views)) return a.rc;
    } else if (a.is("--seed")) {
      if (!a.seed("--seed", cfg.seed)) return a.rc;
    } else if (a.is("--threads")) {
      if (!a.integer("--threads", 1, 64, cfg.threads)) return a.rc;
    } else if (a.is("--max-alt")) {
      if (!a.number("--max-alt", 2.0, 30.0, cfg.max_alt)) return a.rc;
    } else if (a.is("--speed-frames")) {
      if (!a.integer("--speed-frames", 10, 10000, cfg.speed_frames)) return a.rc;
    } else {
      return a.unknown();
    }
  }
  const std::vector<double> alts = study_altitudes(cfg.max_alt);
  const auto t0 = Clock::now();
  const StudyResult clean = run_sweep("clean", render_params(0.0, 0.0), cfg, alts);
  const StudyResult paper = run_sweep("paper-like", render_params(cfg.paper_noise, cfg.paper_blur), cfg, alts);
  SpeedResult speed;
  if (cfg.speed) {
    SpeedConfig sc;
    sc.noise = cfg.paper_noise;
    sc.blur = cfg.paper_blur;
    sc.frames = cfg.speed_frames;
    speed = run_speed(sc);
  }
  const double seconds = ms_since(t0) / 1000.0;
  if (cfg.json) {
    std::printf("{\"camera\": {\"width\": 640, \"height\": 480, \"fx\": 530, \"fy\": 530}, \"views\": %ld, \"seed\": "
                "%llu, \"tilts_deg\": [0, 10, 25],\n \"settings\": [\n  %s,\n  %s]",
                cfg.views, static_cast<unsigned long long>(cfg.seed), study_json(clean, alts).c_str(),
                study_json(paper, alts).c_str());
    if (cfg.speed) std::printf(",\n \"speed\": %s", speed_json(speed).c_str());
    std::printf(",\n \"seconds\": %.1f}\n", seconds);
    return 0;
  }
  std::printf("deckland-vision study: reference pad, 640x480, fx = fy = 530, libapriltag 3.3 tag36h11 (full frame, "
              "quad_decimate 1, hamming <= 1);\n%ld random views (azimuth, yaw, offset up to 10 %% of the altitude) "
              "per altitude and sweep, seed %llu.\nA tag counts as detected when its id is on the pad and its corners "
              "lie inside the image (what the fusion uses).\n",
              cfg.views, static_cast<unsigned long long>(cfg.seed));
  print_study_text(clean, alts);
  print_study_text(paper, alts);
  if (cfg.speed) print_speed_text(speed);
  std::printf("\n(%.1f s)\n", seconds);
  return 0;
}

int cmd_speed(Args a) {
  SpeedConfig cfg;
  for (; !a.done(); ++a.i) {
    if (wants_help(a)) {
      usage_speed(stdout);
      return 0;
    }
    if (a.is("--json")) {
      cfg.json = true;
    } else if (a.is("--frames")) {
      if (!a.integer("--frames", 10, 10000, cfg.frames)) return a.rc;
    } else if (a.is("--noise")) {
      if (!a.number("--noise", 0.0, 64.0, cfg.noise)) return a.rc;
    } else if (a.is("--blur")) {
      if (!a.number("--blur", 0.0, 8.0, cfg.blur)) return a.rc;
    } else if (a.is("--seed")) {
      if (!a.seed("--seed", cfg.seed)) return a.rc;
    } else {
      return a.unknown();
    }
  }
  const SpeedResult r = run_speed(cfg);
  if (cfg.json) {
    std::printf("%s\n", speed_json(r).c_str());
  } else {
    print_speed_text(r);
  }
  return speed_passes(r) ? 0 : 1;
}

int cmd_calibrate(Args a) {
  CalibrateConfig cfg;
  for (; !a.done(); ++a.i) {
    if (wants_help(a)) {
      usage_calibrate(stdout);
      return 0;
    }
    if (a.is("--json")) {
      cfg.json = true;
    } else if (a.is("--noise-list")) {
      if (!a.list("--noise-list", 0.0, 64.0, cfg.noises)) return a.rc;
    } else if (a.is("--blur-list")) {
      if (!a.list("--blur-list", 0.0, 8.0, cfg.blurs)) return a.rc;
    } else if (a.is("--views")) {
      if (!a.integer("--views", 1, 50, cfg.views)) return a.rc;
    } else if (a.is("--threads")) {
      if (!a.integer("--threads", 1, 64, cfg.threads)) return a.rc;
    } else if (a.is("--seed")) {
      if (!a.seed("--seed", cfg.seed)) return a.rc;
    } else {
      return a.unknown();
    }
  }
  return run_calibrate(cfg);
}

int cmd_render(Args a) {
  RenderConfig cfg;
  for (; !a.done(); ++a.i) {
    if (wants_help(a)) {
      usage_render(stdout);
      return 0;
    }
    if (a.is("--frames")) {
      if (!a.integer("--frames", 1, 10000, cfg.frames)) return a.rc;
    } else if (a.is("--noise")) {
      if (!a.number("--noise", 0.0, 64.0, cfg.noise)) return a.rc;
    } else if (a.is("--blur")) {
      if (!a.number("--blur", 0.0, 8.0, cfg.blur)) return a.rc;
    } else if (a.is("--shadow")) {
      if (!a.number("--shadow", 0.0, 1.0, cfg.shadow)) return a.rc;
    } else if (a.is("--seed")) {
      if (!a.seed("--seed", cfg.seed)) return a.rc;
    } else if (a.is("--clean")) {
      cfg.noise = 0.0;
      cfg.blur = 0.0;
    } else if (a.peek()[0] == '-' && a.peek()[1] != '\0') {
      return a.unknown();
    } else if (cfg.out_dir.empty()) {
      cfg.out_dir = a.peek();
    } else {
      return fail("render", std::string("unexpected argument '") + a.peek() + "' (one OUTDIR only)");
    }
  }
  if (cfg.out_dir.empty()) return fail("render", "OUTDIR missing (see --help)");
  return run_render(cfg);
}

int cmd_replay(Args a) {
  ReplayConfig cfg;
  for (; !a.done(); ++a.i) {
    if (wants_help(a)) {
      usage_replay(stdout);
      return 0;
    }
    if (a.is("--fx")) {
      if (!a.number("--fx", 1e-3, 1e6, cfg.fx)) return a.rc;
    } else if (a.is("--fy")) {
      if (!a.number("--fy", 1e-3, 1e6, cfg.fy)) return a.rc;
    } else if (a.is("--cx")) {
      if (!a.number("--cx", -1e6, 1e6, cfg.cx)) return a.rc;
    } else if (a.is("--cy")) {
      if (!a.number("--cy", -1e6, 1e6, cfg.cy)) return a.rc;
    } else if (a.is("--layout")) {
      const char* v = a.value("--layout");
      if (v == nullptr) return a.rc;
      cfg.layout = v;
    } else if (a.is("--method")) {
      const char* v = a.value("--method");
      if (v == nullptr) return a.rc;
      if (std::strcmp(v, "joint") == 0) {
        cfg.method = FusionMethod::Joint;
      } else if (std::strcmp(v, "robust") == 0) {
        cfg.method = FusionMethod::Robust;
      } else if (std::strcmp(v, "paper") == 0) {
        cfg.method = FusionMethod::PaperLinear;
      } else {
        return fail("replay", std::string("--method needs joint, robust or paper, got '") + v + "'");
      }
    } else if (a.is("--out")) {
      const char* v = a.value("--out");
      if (v == nullptr) return a.rc;
      cfg.out = v;
    } else if (a.is("--annotate")) {
      const char* v = a.value("--annotate");
      if (v == nullptr) return a.rc;
      cfg.annotate = v;
    } else if (a.is("--truth")) {
      const char* v = a.value("--truth");
      if (v == nullptr) return a.rc;
      cfg.truth = v;
    } else if (a.is("--adaptive")) {
      cfg.adaptive = true;
    } else if (a.peek()[0] == '-' && a.peek()[1] != '\0') {
      return a.unknown();
    } else if (cfg.dir.empty()) {
      cfg.dir = a.peek();
    } else {
      return fail("replay", std::string("unexpected argument '") + a.peek() + "' (one DIR only)");
    }
  }
  if (cfg.dir.empty()) return fail("replay", "DIR missing (see --help)");
  if (!std::isfinite(cfg.fx)) return fail("replay", "--fx is required");
  if (!std::isfinite(cfg.fy)) return fail("replay", "--fy is required");
  if (!std::isfinite(cfg.cx)) return fail("replay", "--cx is required");
  if (!std::isfinite(cfg.cy)) return fail("replay", "--cy is required");
  return run_replay(cfg);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage_main(stderr);
    return 2;
  }
  const char* cmd = argv[1];
  if (std::strcmp(cmd, "--help") == 0 || std::strcmp(cmd, "-h") == 0 || std::strcmp(cmd, "help") == 0) {
    usage_main(stdout);
    return 0;
  }
  if (std::strcmp(cmd, "study") == 0) return cmd_study(Args{"study", argc, argv, 2});
  if (std::strcmp(cmd, "speed") == 0) return cmd_speed(Args{"speed", argc, argv, 2});
  if (std::strcmp(cmd, "calibrate") == 0) return cmd_calibrate(Args{"calibrate", argc, argv, 2});
  if (std::strcmp(cmd, "render") == 0) return cmd_render(Args{"render", argc, argv, 2});
  if (std::strcmp(cmd, "replay") == 0) return cmd_replay(Args{"replay", argc, argv, 2});
  std::fprintf(stderr, "deckland-vision: unknown command '%s' (study, speed, calibrate, render, replay; see --help)\n",
               cmd);
  return 2;
}

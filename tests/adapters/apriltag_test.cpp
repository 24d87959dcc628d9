// Tests of adapters/apriltag.hpp: libapriltag's pixel convention and corner
// order measured on rendered frames, the conversions, and the RAII detector.
#if DECKLAND_TEST_HAVE_APRILTAG

#include "shared_constants.hpp"
#include "deckland/adapters/apriltag.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <utility>
#include <vector>

#include "alloc_counter.hpp"
#include "deckland/core/frames.hpp"
#include "deckland/sim/pad_renderer.hpp"
#include "deckland/vision/pad_layout.hpp"

namespace {

using deckland::PinholeCamera;
using deckland::Status;
using deckland::StaticVector;
using deckland::TagObservation;
using deckland::Transform3;
using deckland::Vec2;
using deckland::Vec3;
using deckland::adapters::AprilTagDetector;
using deckland::adapters::AprilTagDetectorParams;
using deckland::adapters::DetectionCounts;
using deckland::adapters::DetectionFilter;
using deckland::adapters::from_apriltag;
using deckland::adapters::from_apriltag_detections;

using ::deckland::test_constants::kW;
using ::deckland::test_constants::kH;

apriltag_detection_t make_detection(int id, int hamming = 0, float margin = 50.0f, double x0 = 100.0) {
  apriltag_detection_t d{};
  d.id = id;
  d.hamming = hamming;
  d.decision_margin = margin;
  // A 20 px square, counter-clockwise in the image (y down) like libapriltag's.
  const double p[4][2] = {{x0, 120.0}, {x0 + 20.0, 120.0}, {x0 + 20.0, 100.0}, {x0, 100.0}};
  for (int k = 0; k < 4; ++k) {
    d.p[k][0] = p[k][0];
    d.p[k][1] = p[k][1];
  }
  d.c[0] = x0 + 10.0;
  d.c[1] = 110.0;
  return d;
}

/// A zarray of pointers to caller-owned detections (freed with zarray_destroy
/// only: the detections are not libapriltag's to free).
struct DetectionArray {
  zarray_t* za = zarray_create(sizeof(apriltag_detection_t*));
  ~DetectionArray() { zarray_destroy(za); }
  void add(apriltag_detection_t* d) { zarray_add(za, &d); }
};

Transform3<double> camera_over(double x, double y, double h, double yaw, double tilt_x, double tilt_y) {
  const deckland::Mat3<double> platform_R_body =
      deckland::rotation_z(yaw) * Eigen::AngleAxisd(tilt_y, Vec3<double>::UnitY()).toRotationMatrix() *
      Eigen::AngleAxisd(tilt_x, Vec3<double>::UnitX()).toRotationMatrix();
  return deckland::inverse(deckland::make_transform<double>(platform_R_body * deckland::body_R_camera_down<double>(),
                                                            Vec3<double>(x, y, -h)));
}

bool fully_visible(const PinholeCamera<double>& cam, const Transform3<double>& camera_T_platform,
                   const deckland::TagSpec<double>& tag) {
  for (int c = 0; c < 4; ++c) {
    const Vec3<double> p = tag.platform_T_tag * deckland::tag_corner<double>(c, tag.size_m * 10.0 / 8.0);
    if (!cam.contains(cam.project(camera_T_platform * p), 2.0)) return false;
  }
  return true;
}

// ------------------------------------------------------------------ conversion

TEST(AprilTagAdapter, FromAprilTagRemovesTheHalfPixelAndKeepsTheOrder) {
  const apriltag_detection_t d = make_detection(7, 0, 42.5f);
  const TagObservation<double> o = from_apriltag(d);
  EXPECT_EQ(o.id, 7);
  EXPECT_DOUBLE_EQ(o.decision_margin, 42.5);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_DOUBLE_EQ(o.corners_px[k].x(), d.p[k][0] - 0.5) << k;
    EXPECT_DOUBLE_EQ(o.corners_px[k].y(), d.p[k][1] - 0.5) << k;
  }
  // libapriltag's counter-clockwise order is deckland's: a positive signed area.
  EXPECT_NEAR(deckland::signed_area_px(o.corners_px), 400.0, 1e-9);
  const TagObservation<float> f = from_apriltag<float>(d);
  EXPECT_FLOAT_EQ(f.corners_px[2].x(), 119.5f);
  EXPECT_FLOAT_EQ(f.corners_px[2].y(), 99.5f);
}

TEST(AprilTagAdapter, ConvertsAnArrayOfDetectionsInOrder) {
  apriltag_detection_t a = make_detection(3, 0, 50.0f, 10.0), b = make_detection(11, 1, 60.0f, 200.0);
  DetectionArray arr;
  arr.add(&a);
  arr.add(&b);
  StaticVector<TagObservation<double>, 8> out;
  TagObservation<double> stale;
  stale.id = 99;
  for (auto& c : stale.corners_px) c.setZero();
  ASSERT_TRUE(out.push_back(stale));  // cleared first
  DetectionCounts counts;
  EXPECT_EQ(from_apriltag_detections(arr.za, out, DetectionFilter{}, &counts), Status::Ok);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].id, 3);
  EXPECT_EQ(out[1].id, 11);
  EXPECT_DOUBLE_EQ(out[1].corners_px[0].x(), 199.5);
  EXPECT_EQ(counts.total, 2);
  EXPECT_EQ(counts.converted, 2);
  // An empty array is fine: nothing was seen.
  DetectionArray empty;
  EXPECT_EQ(from_apriltag_detections(empty.za, out), Status::Ok);
  EXPECT_TRUE(out.empty());
}

TEST(AprilTagAdapter, TooManyDetectionsKeepTheFirstAndSaySo) {
  std::array<apriltag_detection_t, 5> d{};
  DetectionArray arr;
  for (int i = 0; i < 5; ++i) {
    d[static_cast<std::size_t>(i)] = make_detection(i + 1);
    arr.add(&d[static_cast<std::size_t>(i)]);
  }
  StaticVector<TagObservation<double>, 3> out;
  DetectionCounts counts;
  EXPECT_EQ(from_apriltag_detections(arr.za, out, DetectionFilter{}, &counts), Status::CapacityExceeded);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].id, 1);
  EXPECT_EQ(out[2].id, 3);
  EXPECT_EQ(counts.converted, 3);
  EXPECT_EQ(counts.dropped_capacity, 2);
}

TEST(AprilTagAdapter, HammingAndMarginFiltersSkipDetections) {
  apriltag_detection_t h0 = make_detection(1, 0), h1 = make_detection(2, 1), h2 = make_detection(3, 2),
                       weak = make_detection(4, 0, 5.0f);
  DetectionArray arr;
  arr.add(&h0);
  arr.add(&h1);
  arr.add(&h2);
  arr.add(&weak);
  StaticVector<TagObservation<double>, 8> out;
  DetectionCounts counts;
  // Default: up to 1 corrected bit, any margin.
  EXPECT_EQ(from_apriltag_detections(arr.za, out, DetectionFilter{}, &counts), Status::Ok);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[2].id, 4);
  EXPECT_EQ(counts.rejected_hamming, 1);
  // Strict: no corrected bit, margin at least 10.
  DetectionFilter strict;
  strict.max_hamming = 0;
  strict.min_decision_margin = 10.0;
  EXPECT_EQ(from_apriltag_detections(arr.za, out, strict, &counts), Status::Ok);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 1);
  EXPECT_EQ(counts.rejected_hamming, 2);
  EXPECT_EQ(counts.rejected_margin, 1);
  // Lenient: everything the detector reports with 2 corrected bits.
  DetectionFilter lenient;
  lenient.max_hamming = 2;
  EXPECT_EQ(from_apriltag_detections(arr.za, out, lenient), Status::Ok);
  EXPECT_EQ(out.size(), 4u);
}

TEST(AprilTagAdapter, InvalidEntriesAreSkippedAndReported) {
  apriltag_detection_t good = make_detection(1), nan_corner = make_detection(2), negative = make_detection(-3);
  nan_corner.p[2][1] = std::nan("");
  DetectionArray arr;
  arr.add(&good);
  arr.add(&nan_corner);
  arr.add(nullptr);
  arr.add(&negative);
  StaticVector<TagObservation<double>, 8> out;
  DetectionCounts counts;
  EXPECT_EQ(from_apriltag_detections(arr.za, out, DetectionFilter{}, &counts), Status::NonFinite);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 1);
  EXPECT_EQ(counts.rejected_invalid, 3);
  // No array, or a filter out of range: nothing converted.
  EXPECT_EQ(from_apriltag_detections(nullptr, out), Status::InvalidArgument);
  EXPECT_TRUE(out.empty());
  DetectionFilter bad;
  bad.max_hamming = 5;
  EXPECT_STREQ(bad.validate(), "max_hamming");
  EXPECT_EQ(from_apriltag_detections(arr.za, out, bad), Status::InvalidArgument);
  bad = DetectionFilter{};
  bad.min_decision_margin = -1.0;
  EXPECT_STREQ(bad.validate(), "min_decision_margin");
}

TEST(AprilTagAdapter, ConversionAllocatesNothing) {
  std::array<apriltag_detection_t, 6> d{};
  DetectionArray arr;
  for (int i = 0; i < 6; ++i) {
    d[static_cast<std::size_t>(i)] = make_detection(i + 1, i % 3);
    arr.add(&d[static_cast<std::size_t>(i)]);
  }
  StaticVector<TagObservation<double>, 16> out;
  deckland::test::NoAllocScope guard;
  const Status s = from_apriltag_detections(arr.za, out);
  const TagObservation<double> one = from_apriltag(d[0]);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(s, Status::Ok);
  EXPECT_EQ(out.size(), 4u);
  EXPECT_EQ(one.id, 1);
}

// ------------------------------------------------------------------ the measured convention

TEST(AprilTagAdapter, MeasuredPixelOffsetIsHalfAPixelAndCornerOrderIsDecklands) {
  // GIVEN frames of the reference pad rendered in deckland's pixel
  // convention (centre of pixel (u, v) at (u, v)) from 12 random poses at
  // about 2 m (any yaw, tilt up to 0.1 rad, random sub-pixel phase)
  deckland::sim::PadRenderer renderer;
  ASSERT_EQ(renderer.status(), Status::Ok);
  const auto pad = deckland::reference_pad<double>();
  const PinholeCamera<double> cam;
  apriltag_family_t* family = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family_bits(td, family, 2);
  td->nthreads = 1;
  deckland::sim::Rng rng(2024);
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(kW * kH));
  double raw_sum[2] = {0.0, 0.0};
  double conv_sum[2] = {0.0, 0.0}, conv_worst = 0.0;
  int n = 0, n_order = 0, order_matches = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const Transform3<double> camera_T_platform =
        camera_over(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(1.8, 2.2), rng.uniform(-3.14, 3.14),
                    rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
    ASSERT_EQ(renderer.render(cam, camera_T_platform, rng, frame.data(), kW, kH, kW), Status::Ok);
    // WHEN the raw libapriltag detector reads them
    image_u8_t im{kW, kH, kW, frame.data()};
    zarray_t* detections = apriltag_detector_detect(td, &im);
    for (int i = 0; i < zarray_size(detections); ++i) {
      apriltag_detection_t* det = nullptr;
      zarray_get(detections, i, &det);
      const auto* tag = pad.find(det->id);
      ASSERT_NE(tag, nullptr) << det->id;
      if (!fully_visible(cam, camera_T_platform, *tag)) continue;  // cut tags get extrapolated corners
      std::array<Vec2<double>, 4> truth;
      for (int c = 0; c < 4; ++c) {
        truth[static_cast<std::size_t>(c)] =
            cam.project(camera_T_platform * (tag->platform_T_tag * deckland::tag_corner<double>(c, tag->size_m)));
      }
      const TagObservation<double> obs = from_apriltag(*det);
      // Offsets are measured on tags of 20 px or more (ids 2-5 and 10-13 here):
      // the 13 px ids 6-9 sit at libapriltag's limit, with corner errors up to ~1.3 px.
      const bool big = (truth[0] - truth[1]).norm() >= 20.0;
      for (int k = 0; k < 4; ++k) {
        // which true corner is p[k] nearest to (no offset assumed)?
        int nearest = -1;
        double best = 1e9;
        for (int c = 0; c < 4; ++c) {
          const double e = (Vec2<double>(det->p[k][0], det->p[k][1]) - truth[static_cast<std::size_t>(c)]).norm();
          if (e < best) {
            best = e;
            nearest = c;
          }
        }
        order_matches += nearest == k ? 1 : 0;
        ++n_order;
        if (!big) continue;
        raw_sum[0] += det->p[k][0] - truth[static_cast<std::size_t>(k)].x();
        raw_sum[1] += det->p[k][1] - truth[static_cast<std::size_t>(k)].y();
        const Vec2<double> e = obs.corners_px[static_cast<std::size_t>(k)] - truth[static_cast<std::size_t>(k)];
        conv_sum[0] += e.x();
        conv_sum[1] += e.y();
        conv_worst = std::max(conv_worst, e.norm());
        ++n;
      }
    }
    apriltag_detections_destroy(detections);
  }
  apriltag_detector_destroy(td);
  tag36h11_destroy(family);
  std::printf("  %d corners of tags >= 20 px: libapriltag - true = (%+.4f, %+.4f) px; after the adapter "
              "(%+.4f, %+.4f), worst %.3f px; order p[k] = corner k for %d of %d corners\n",
              n, raw_sum[0] / n, raw_sum[1] / n, conv_sum[0] / n, conv_sum[1] / n, conv_worst, order_matches, n_order);
  ASSERT_GT(n, 250);
  // THEN libapriltag's corners sit +0.5 px right of and below the true ones
  EXPECT_NEAR(raw_sum[0] / n, 0.5, 0.03);
  EXPECT_NEAR(raw_sum[1] / n, 0.5, 0.03);
  EXPECT_DOUBLE_EQ(deckland::adapters::kAprilTagPixelOffset, 0.5);
  // AND p[k] is deckland's corner k, for every corner of every tag (small ones too)
  EXPECT_EQ(order_matches, n_order);
  EXPECT_GT(n_order, n);
  // AND once converted the corners are unbiased and well under a pixel off
  EXPECT_NEAR(conv_sum[0] / n, 0.0, 0.03);
  EXPECT_NEAR(conv_sum[1] / n, 0.0, 0.03);
  EXPECT_LT(conv_worst, 0.6);
}

// ------------------------------------------------------------------ detector

TEST(AprilTagAdapter, DetectorFindsThePadFrom2mStraightDown) {
  // GIVEN a rendered frame of the reference pad from 2 m straight down
  deckland::sim::PadRenderer renderer;
  const PinholeCamera<double> cam;
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(kW * kH));
  deckland::sim::Rng rng(1);
  const Transform3<double> camera_T_platform = camera_over(0.0, 0.0, 2.0, 0.0, 0.0, 0.0);
  ASSERT_EQ(renderer.render(cam, camera_T_platform, rng, frame.data(), kW, kH, kW), Status::Ok);
  const std::vector<std::uint8_t> before = frame;
  // WHEN the wrapper detects it
  AprilTagDetector detector;
  ASSERT_EQ(detector.status(), Status::Ok);
  StaticVector<TagObservation<double>, 32> obs;
  DetectionCounts counts;
  ASSERT_EQ(detector.detect(frame.data(), kW, kH, kW, obs, &counts), Status::Ok);
  // THEN the big (10-13) and middle (2-5) tags are found, with pad ids only, each once
  std::array<int, 14> seen{};
  for (const auto& o : obs) {
    ASSERT_GE(o.id, 1);
    ASSERT_LE(o.id, 13);
    ++seen[static_cast<std::size_t>(o.id)];
  }
  for (const int id : {2, 3, 4, 5, 10, 11, 12, 13}) EXPECT_EQ(seen[static_cast<std::size_t>(id)], 1) << id;
  for (const int s : seen) EXPECT_LE(s, 1);
  EXPECT_EQ(counts.converted, static_cast<int>(obs.size()));
  const StaticVector<TagObservation<double>, 32> obs_first = obs;
  // AND the frame is untouched
  EXPECT_EQ(frame, before);
  // AND with a coarser quad decimation the big tags are still found
  AprilTagDetectorParams p = detector.params();
  p.quad_decimate = 2.0f;
  ASSERT_EQ(detector.set_params(p), Status::Ok);
  ASSERT_EQ(detector.detect(frame.data(), kW, kH, kW, obs), Status::Ok);
  std::array<int, 14> seen2{};
  for (const auto& o : obs) ++seen2[static_cast<std::size_t>(o.id)];
  for (const int id : {10, 11, 12, 13}) EXPECT_EQ(seen2[static_cast<std::size_t>(id)], 1) << id;
  // AND a frame in a larger buffer (stride > width) gives the same detections
  std::vector<std::uint8_t> wide(static_cast<std::size_t>((kW + 64) * kH), 0);
  for (int v = 0; v < kH; ++v) {
    std::copy_n(frame.begin() + v * kW, kW, wide.begin() + v * (kW + 64));
  }
  p.quad_decimate = 1.0f;
  ASSERT_EQ(detector.set_params(p), Status::Ok);
  StaticVector<TagObservation<double>, 32> obs_wide;
  ASSERT_EQ(detector.detect(wide.data(), kW, kH, kW + 64, obs_wide), Status::Ok);
  ASSERT_EQ(obs_wide.size(), obs_first.size());
  for (const auto& w : obs_wide) {
    const auto same_id = std::find_if(obs_first.begin(), obs_first.end(), [&](const auto& o) { return o.id == w.id; });
    ASSERT_NE(same_id, obs_first.end()) << w.id;
    for (std::size_t i = 0; i < 4; ++i)
      EXPECT_LT((w.corners_px[i] - same_id->corners_px[i]).norm(), 1e-9) << "tag " << w.id << " corner " << i;
  }
}

TEST(AprilTagAdapter, DetectorRejectsBadFramesAndParams) {
  AprilTagDetector detector;
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(kW * kH), 128);
  StaticVector<TagObservation<double>, 8> obs;
  EXPECT_EQ(detector.min_frame_side_px(), 16);
  EXPECT_EQ(detector.detect(nullptr, kW, kH, kW, obs), Status::InvalidArgument);
  EXPECT_EQ(detector.detect(frame.data(), kW, kH, kW - 1, obs), Status::InvalidArgument);
  // libapriltag 3.3 crashes on frames this small; the wrapper refuses them.
  EXPECT_EQ(detector.detect(frame.data(), 3, 3, 3, obs), Status::InvalidArgument);
  EXPECT_EQ(detector.detect(frame.data(), kW, 2, kW, obs), Status::InvalidArgument);
  EXPECT_EQ(detector.detect(frame.data(), 16, 16, 16, obs), Status::Ok);  // the smallest accepted
  EXPECT_TRUE(obs.empty());
  EXPECT_EQ(detector.detect(frame.data(), kW, kH, kW, obs), Status::Ok);  // a grey frame: nothing
  EXPECT_TRUE(obs.empty());

  AprilTagDetectorParams p;
  EXPECT_EQ(p.validate(), nullptr);
  p.quad_decimate = 0.5f;
  EXPECT_STREQ(p.validate(), "quad_decimate");
  p = AprilTagDetectorParams{};
  p.nthreads = 0;
  EXPECT_STREQ(p.validate(), "nthreads");
  p = AprilTagDetectorParams{};
  p.max_bits_corrected = 4;
  EXPECT_STREQ(p.validate(), "max_bits_corrected");
  p = AprilTagDetectorParams{};
  p.decode_sharpening = -0.1;
  EXPECT_STREQ(p.validate(), "decode_sharpening");
  p = AprilTagDetectorParams{};
  p.filter.max_hamming = -1;
  EXPECT_STREQ(p.validate(), "max_hamming");

  // Settings fixed at construction cannot change afterwards.
  p = detector.params();
  p.family = deckland::adapters::TagFamily::Tag25h9;
  EXPECT_EQ(detector.set_params(p), Status::InvalidParams);
  p = detector.params();
  p.quad_sigma = std::nanf("");
  EXPECT_EQ(detector.set_params(p), Status::InvalidParams);
  EXPECT_EQ(detector.params().quad_sigma, 0.0f);

  // A detector built from bad params says so, and so does its detect().
  AprilTagDetectorParams bad;
  bad.quad_decimate = 0.0f;
  AprilTagDetector broken(bad);
  EXPECT_EQ(broken.status(), Status::InvalidParams);
  EXPECT_EQ(broken.raw(), nullptr);
  EXPECT_EQ(broken.detect(frame.data(), kW, kH, kW, obs), Status::InvalidParams);
}

TEST(AprilTagAdapter, DetectorMovesOwnership) {
  AprilTagDetector a;
  ASSERT_EQ(a.status(), Status::Ok);
  apriltag_detector_t* raw = a.raw();
  AprilTagDetector b(std::move(a));
  EXPECT_EQ(b.raw(), raw);
  EXPECT_EQ(b.status(), Status::Ok);
  EXPECT_EQ(a.raw(), nullptr);  // NOLINT(bugprone-use-after-move): the moved-from state is defined
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(64 * 64), 200);
  StaticVector<TagObservation<double>, 4> obs;
  EXPECT_EQ(a.detect(frame.data(), 64, 64, 64, obs), Status::NotInitialized);
  EXPECT_EQ(b.detect(frame.data(), 64, 64, 64, obs), Status::Ok);
  AprilTagDetector c(AprilTagDetectorParams{});
  c = std::move(b);
  EXPECT_EQ(c.raw(), raw);
  EXPECT_EQ(c.detect(frame.data(), 64, 64, 64, obs), Status::Ok);
}

}  // namespace

#endif  // DECKLAND_TEST_HAVE_APRILTAG

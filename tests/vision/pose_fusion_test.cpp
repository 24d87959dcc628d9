#include "deckland/vision/pose_fusion.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <vector>

#include "alloc_counter.hpp"
#include "synthetic_pad.hpp"
#include "test_helpers.hpp"

namespace deckland {
namespace {

using test::matrices_near;
using Fusion = PoseFusion<double>;
constexpr FusionMethod kMethods[] = {FusionMethod::PaperLinear, FusionMethod::Robust, FusionMethod::Joint};

Transform3<double> looking_down_from(double altitude, double yaw = 0.3, double roll = 0.05) {
  const Transform3<double> world_T_camera = make_transform<double>(
      rotation_from_euler(roll, -0.04, yaw) * body_R_camera_down<double>(), Vec3<double>(0.05, -0.03, -altitude));
  return inverse<double>(world_T_camera);
}

double position_error(const Transform3<double>& a, const Transform3<double>& b) {
  return (a.translation() - b.translation()).norm();
}

TEST(PoseFusion, EveryMethodRecoversThePadFromExactCorners) {
  // GIVEN exact corners of the reference pad seen from 2.5 m
  const Fusion fusion(reference_pad(), PinholeCamera<double>{});
  sim::Rng rng(1);
  const Transform3<double> truth = looking_down_from(2.5);
  const auto obs = test::observe(fusion.layout(), fusion.camera(), truth, 0.0, rng);
  ASSERT_GE(obs.size(), 8u);
  for (const FusionMethod m : kMethods) {
    // WHEN fused
    const auto r = fusion.fuse(obs, m);
    // THEN the pose is the truth and every tag was used
    ASSERT_EQ(r.status, Status::Ok) << to_string(m);
    EXPECT_EQ(r.method, m);
    EXPECT_LT(position_error(r.camera_T_platform, truth), 1e-6) << to_string(m);
    EXPECT_LT(rotation_distance<double>(r.camera_T_platform.linear(), truth.linear()), 1e-6) << to_string(m);
    EXPECT_EQ(r.n_used, static_cast<int>(obs.size())) << to_string(m);
    EXPECT_LT(r.reproj_rms_px, 1e-4) << to_string(m);
    EXPECT_TRUE(r.covariance.allFinite());
  }
}

TEST(PoseFusion, Eq1CarriesATagsPoseToThePadCentre) {
  // GIVEN the pad seen from 2.5 m, and an off-centre, turned tag of the reference pad
  const PadLayout<double> pad = reference_pad();
  const Transform3<double> camera_T_platform = looking_down_from(2.5);
  ASSERT_GT(pad.size(), 3u);
  const auto& spec = pad[3];
  ASSERT_GT(spec.platform_T_tag.translation().norm(), 0.1);
  // WHEN the tag's own pose in the camera, camera_T_platform * platform_T_tag, goes through Eq. 1
  const Transform3<double> back = pad_pose_from_tag_eq1(camera_T_platform * spec.platform_T_tag, pad.tag_T_platform(3));
  // THEN it is the pad's pose again
  EXPECT_TRUE(matrices_near(back.matrix(), camera_T_platform.matrix(), 1e-12));
}

TEST(PoseFusion, PaperLinearIsTheAreaWeightedMeanOfTheFourByFourMatrices) {
  // Eqs. 1-3 by hand on two tags
  const Fusion fusion(reference_pad(), PinholeCamera<double>{});
  sim::Rng rng(2);
  const auto obs = test::observe(fusion.layout(), fusion.camera(), looking_down_from(3.0), 0.7, rng);
  ASSERT_GE(obs.size(), 2u);
  const std::vector<TagObservation<double>> two(obs.begin(), obs.begin() + 2);
  Mat4<double> sum = Mat4<double>::Zero();
  double wsum = 0;
  for (const auto& o : two) {
    const auto* spec = fusion.layout().find(o.id);
    const auto pp = solve_planar_pose<double>(o.corners_px, spec->size_m, fusion.camera());
    const double a = signed_area_px<double>(o.corners_px);
    sum += a * (pp.solutions[0].camera_T_tag * inverse<double>(spec->platform_T_tag)).matrix();  // Eq. 1
    wsum += a;
  }
  const auto r = fusion.fuse(two, FusionMethod::PaperLinear);
  ASSERT_EQ(r.status, Status::Ok);
  EXPECT_TRUE(matrices_near(r.paper_matrix, sum / wsum, 1e-12));
  EXPECT_TRUE(matrices_near(r.camera_T_platform.translation(), (sum / wsum).block<3, 1>(0, 3), 1e-12));
  EXPECT_TRUE(is_rotation<double>(r.camera_T_platform.linear()));
}

TEST(PoseFusion, RobustAndJointDropATagWhosePoseDisagreesWithTheRest) {
  // GIVEN a clean view and one detection with a valid id whose corners are those of another place
  const Fusion fusion(reference_pad(), PinholeCamera<double>{});
  sim::Rng rng(3);
  const Transform3<double> truth = looking_down_from(3.0);
  auto obs = test::observe(fusion.layout(), fusion.camera(), truth, 0.3, rng);
  ASSERT_GE(obs.size(), 6u);
  // the liar is the biggest tag in the image: the one the paper's area weights trust most
  std::size_t k = 0;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (signed_area_px<double>(obs[i].corners_px) > signed_area_px<double>(obs[k].corners_px)) k = i;
  }
  const int liar = obs[k].id;
  for (auto& q : obs[k].corners_px) q += Vec2<double>(60.0, -35.0);  // a false detection, 70 px off
  for (const FusionMethod m : {FusionMethod::Robust, FusionMethod::Joint}) {
    // WHEN fused
    const auto r = fusion.fuse(obs, m);
    // THEN the liar is rejected as inconsistent and the pose stays accurate
    ASSERT_EQ(r.status, Status::Ok);
    EXPECT_FALSE(r.used(liar)) << to_string(m);
    EXPECT_EQ(r.tags[k].status, Status::InconsistentPose) << to_string(m);
    EXPECT_LT(position_error(r.camera_T_platform, truth), 0.03) << to_string(m);
  }
  // AND the paper's linear mean, which rejects nothing, is dragged off by it
  const auto paper = fusion.fuse(obs, FusionMethod::PaperLinear);
  ASSERT_EQ(paper.status, Status::Ok);
  EXPECT_TRUE(paper.used(liar));
  EXPECT_GT(position_error(paper.camera_T_platform, truth), 0.03);
}

TEST(PoseFusion, BadObservationsGetTheirOwnStatusAndTheRestAreUsed) {
  const Fusion fusion(reference_pad(), PinholeCamera<double>{});
  sim::Rng rng(4);
  const Transform3<double> truth = looking_down_from(2.0);
  auto obs = test::observe(fusion.layout(), fusion.camera(), truth, 0.2, rng);
  ASSERT_GE(obs.size(), 6u);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  obs[0].id = 99;                                   // unknown id
  obs[1].corners_px[2].y() = nan;                   // NaN corner
  for (auto& q : obs[2].corners_px) q = obs[2].corners_px[0];  // zero area
  obs[3].corners_px[2] = obs[3].corners_px[1] + (obs[3].corners_px[1] - obs[3].corners_px[0]);  // collinear
  std::swap(obs[4].corners_px[1], obs[4].corners_px[2]);  // self-intersecting
  for (const FusionMethod m : kMethods) {
    const auto r = fusion.fuse(obs, m);
    ASSERT_EQ(r.status, Status::Ok) << to_string(m);
    EXPECT_EQ(r.tags[0].status, Status::UnknownTagId);
    EXPECT_EQ(r.tags[1].status, Status::NonFinite);
    EXPECT_EQ(r.tags[2].status, Status::ZeroArea);
    EXPECT_EQ(r.tags[3].status, Status::DegenerateGeometry);
    EXPECT_NE(r.tags[4].status, Status::Ok);
    EXPECT_EQ(r.n_used, static_cast<int>(obs.size()) - 5);
    EXPECT_LT(position_error(r.camera_T_platform, truth), 0.05) << to_string(m);
  }
}

TEST(PoseFusion, DuplicateIdsAreBothRejected) {
  const Fusion fusion(reference_pad(), PinholeCamera<double>{});
  sim::Rng rng(5);
  auto obs = test::observe(fusion.layout(), fusion.camera(), looking_down_from(2.0), 0.2, rng);
  ASSERT_GE(obs.size(), 4u);
  obs[2].id = obs[0].id;
  const auto r = fusion.fuse(obs);
  ASSERT_EQ(r.status, Status::Ok);
  EXPECT_EQ(r.tags[0].status, Status::DuplicateTagId);
  EXPECT_EQ(r.tags[2].status, Status::DuplicateTagId);
}

TEST(PoseFusion, NothingUsableGivesAStatusAndAFiniteIdentityPose) {
  const Fusion fusion(reference_pad(), PinholeCamera<double>{});
  for (const FusionMethod m : kMethods) {
    const auto empty = fusion.fuse(Span<TagObservation<double>>(), m);
    EXPECT_EQ(empty.status, Status::EmptyInput);
    TagObservation<double> o;
    o.id = 5;
    for (auto& q : o.corners_px) q = Vec2<double>(std::numeric_limits<double>::infinity(), 1.0);
    const std::vector<TagObservation<double>> one{o};
    const auto r = fusion.fuse(one, m);
    EXPECT_EQ(r.status, Status::NonFinite);
    EXPECT_EQ(r.n_used, 0);
    EXPECT_TRUE(r.camera_T_platform.matrix().allFinite());
    EXPECT_TRUE(r.camera_T_platform.matrix().isIdentity());
  }
}

TEST(PoseFusion, ALoneTagIsFlaggedAmbiguousUnlessAPriorDecides) {
  // GIVEN only the centre tag, seen small and tilted, so both planar solutions fit
  PadLayout<double> pad;
  ASSERT_EQ(pad.add(*reference_pad().find(2)), Status::Ok);
  const Fusion fusion(pad, PinholeCamera<double>{});
  const Transform3<double> truth = looking_down_from(4.0, 0.2, 0.3);
  sim::Rng rng(6);
  const auto obs = test::observe(pad, fusion.camera(), truth, 0.0, rng, 5.0);
  ASSERT_EQ(obs.size(), 1u);
  const auto blind = fusion.fuse(obs, FusionMethod::Robust);
  ASSERT_EQ(blind.status, Status::Ok);
  EXPECT_TRUE(blind.ambiguous);
  // WHEN the previous pose is given as a prior THEN the right solution is chosen and not flagged
  for (const FusionMethod m : {FusionMethod::Robust, FusionMethod::Joint}) {
    const auto r = fusion.fuse(obs, m, &truth);
    ASSERT_EQ(r.status, Status::Ok);
    EXPECT_FALSE(r.ambiguous);
    // (a lone tag never takes Joint's direct path: the consensus chooses between its poses)
    if (m == FusionMethod::Joint) {
      EXPECT_EQ(r.seed, JointSeed::Consensus);
    }
    EXPECT_LT(rotation_distance<double>(r.camera_T_platform.linear(), truth.linear()), 1e-3);
  }
}

// A prior as the controller passes it: the previous frame's pose, 3 cm and 0.02 rad off.
Transform3<double> frame_old(const Transform3<double>& truth) {
  Transform3<double> prior = truth;
  prior.linear() = so3_exp<double>(Vec3<double>(0.01, -0.015, 0.005)) * prior.linear();
  prior.translation() += Vec3<double>(0.03, -0.02, 0.01);
  return prior;
}

TEST(PoseFusion, JointsDirectPathFromThePriorOrTheLargestTagIsAsAccurateAsTheConsensus) {
  // GIVEN random views from 1 to 6 m with 0.5 px corner noise, with and without a frame-old prior
  const Fusion fusion(reference_pad(), PinholeCamera<double>{});
  FusionParams<double> consensus_params;
  consensus_params.joint_direct_seed = false;
  const Fusion consensus(reference_pad(), PinholeCamera<double>{}, consensus_params);
  for (const bool with_prior : {true, false}) {
    sim::Rng rng(12);
    const JointSeed expected = with_prior ? JointSeed::Prior : JointSeed::LargestTag;
    std::vector<double> err_direct, err_consensus;
    int direct = 0, views = 0;
    for (const double alt : {1.0, 3.0, 6.0}) {
      for (int k = 0; k < 60; ++k) {
        const Transform3<double> truth = test::random_view(rng, alt, 0.15 * alt, 0.2);
        const auto obs = test::observe(fusion.layout(), fusion.camera(), truth, 0.5, rng);
        if (obs.size() < 2) continue;
        ++views;
        const Transform3<double> prior_pose = frame_old(truth);
        const Transform3<double>* prior = with_prior ? &prior_pose : nullptr;
        // WHEN Joint fuses the frame, and the consensus path alone (the direct seed switched off)
        const auto r = fusion.fuse(obs, FusionMethod::Joint, prior);
        const auto c = consensus.fuse(obs, FusionMethod::Joint, prior);
        ASSERT_EQ(r.status, Status::Ok);
        ASSERT_EQ(c.status, Status::Ok);
        EXPECT_EQ(c.seed, JointSeed::Consensus);
        if (r.seed != expected) continue;
        ++direct;
        // THEN it uses the same tags, reports no planar solution, and lands where the consensus does
        EXPECT_EQ(r.n_used, c.n_used);
        for (const auto& t : r.tags) EXPECT_EQ(t.solution, -1);
        EXPECT_FALSE(r.ambiguous);
        const Vec6<double> sd = r.covariance.diagonal().cwiseSqrt();
        EXPECT_LT(position_error(r.camera_T_platform, c.camera_T_platform), sd.head<3>().norm()) << alt << " m";
        EXPECT_TRUE(is_covariance(r.covariance));
        err_direct.push_back(position_error(r.camera_T_platform, truth));
        err_consensus.push_back(position_error(c.camera_T_platform, truth));
      }
    }
    // AND nearly every frame takes the direct path, with the consensus path's accuracy
    EXPECT_GE(direct, views * 95 / 100) << to_string(expected);
    std::sort(err_direct.begin(), err_direct.end());
    std::sort(err_consensus.begin(), err_consensus.end());
    const std::size_t mid = err_direct.size() / 2, p95 = err_direct.size() * 95 / 100;
    std::printf("Joint seeded by %s: %d of %d frames direct; error median %.4f / %.4f m, p95 %.4f / %.4f m "
                "(direct / consensus)\n",
                to_string(expected), direct, views, err_direct[mid], err_consensus[mid], err_direct[p95],
                err_consensus[p95]);
    EXPECT_LE(err_direct[mid], 1.05 * err_consensus[mid]) << to_string(expected);
    EXPECT_LE(err_direct[p95], 1.05 * err_consensus[p95]) << to_string(expected);
  }
}

TEST(PoseFusion, JointFallsBackToTheConsensusWhenATagDoesNotFitFromItsSeed) {
  // GIVEN a clean view with one false detection (valid id, corners 70 px off) and a frame-old prior
  const Fusion fusion(reference_pad(), PinholeCamera<double>{});
  FusionParams<double> cold_params;
  cold_params.joint_direct_seed = false;
  const Fusion cold(reference_pad(), PinholeCamera<double>{}, cold_params);
  sim::Rng rng(13);
  const Transform3<double> truth = looking_down_from(3.0);
  auto obs = test::observe(fusion.layout(), fusion.camera(), truth, 0.3, rng);
  ASSERT_GE(obs.size(), 6u);
  for (auto& q : obs[0].corners_px) q += Vec2<double>(60.0, -35.0);
  const Transform3<double> prior = frame_old(truth);
  // WHEN Joint fuses it with the prior
  const auto r = fusion.fuse(obs, FusionMethod::Joint, &prior);
  // THEN the direct path is refused and the consensus gives exactly its own answer: the liar dropped
  ASSERT_EQ(r.status, Status::Ok);
  EXPECT_EQ(r.seed, JointSeed::Consensus);
  const auto c = cold.fuse(obs, FusionMethod::Joint, &prior);
  EXPECT_TRUE(matrices_near(r.camera_T_platform.matrix(), c.camera_T_platform.matrix(), 0.0));
  EXPECT_EQ(r.tags[0].status, Status::InconsistentPose);
  EXPECT_GE(r.tags[1].solution, 0);
  EXPECT_LT(position_error(r.camera_T_platform, truth), 0.03);
  // AND the same without a prior, also when the liar is the largest tag (the seed): both of its
  //     planar poses fail the fit check
  for (const bool liar_is_largest : {false, true}) {
    auto lied = test::observe(fusion.layout(), fusion.camera(), truth, 0.3, rng);
    std::size_t k = 0;
    if (liar_is_largest) {
      for (std::size_t i = 0; i < lied.size(); ++i) {
        if (signed_area_px<double>(lied[i].corners_px) > signed_area_px<double>(lied[k].corners_px)) k = i;
      }
    }
    for (auto& q : lied[k].corners_px) q += Vec2<double>(60.0, -35.0);
    const auto n = fusion.fuse(lied, FusionMethod::Joint);
    const auto nc = cold.fuse(lied, FusionMethod::Joint);
    ASSERT_EQ(n.status, Status::Ok);
    EXPECT_EQ(n.seed, JointSeed::Consensus) << liar_is_largest;
    EXPECT_TRUE(matrices_near(n.camera_T_platform.matrix(), nc.camera_T_platform.matrix(), 0.0));
    EXPECT_EQ(n.tags[k].status, Status::InconsistentPose);
    EXPECT_LT(position_error(n.camera_T_platform, truth), 0.03);
  }
  // AND a prior that is far wrong (1 m and 1 rad off) still ends at the right pose, direct or not
  Transform3<double> wrong = truth;
  wrong.linear() = so3_exp<double>(Vec3<double>(0.0, 0.0, 1.0)) * wrong.linear();
  wrong.translation() += Vec3<double>(1.0, 0.0, 0.0);
  obs = test::observe(fusion.layout(), fusion.camera(), truth, 0.3, rng);
  const auto w = fusion.fuse(obs, FusionMethod::Joint, &wrong);
  ASSERT_EQ(w.status, Status::Ok);
  EXPECT_LT(position_error(w.camera_T_platform, truth), 0.03) << to_string(w.seed);
  // AND a prior behind the camera is refused by the LM, not followed
  Transform3<double> behind = truth;
  behind.translation().z() = -truth.translation().z();
  const auto b = fusion.fuse(obs, FusionMethod::Joint, &behind);
  ASSERT_EQ(b.status, Status::Ok);
  EXPECT_NE(b.seed, JointSeed::Prior);
  EXPECT_LT(position_error(b.camera_T_platform, truth), 0.03);
}

TEST(PoseFusion, MoreObservationsThanCapacityAreCountedNotExamined) {
  PoseFusion<double, 4> fusion(PadLayout<double, 4>(), PinholeCamera<double>{});
  EXPECT_EQ(fusion.config_status(), Status::InvalidLayout);  // empty layout
  PadLayout<double, 4> pad;
  for (int id = 2; id <= 5; ++id) ASSERT_EQ(pad.add(*reference_pad().find(id)), Status::Ok);
  const PoseFusion<double, 4> f4(pad, PinholeCamera<double>{});
  sim::Rng rng(8);
  auto obs = test::observe(reference_pad(), f4.camera(), looking_down_from(1.5), 0.1, rng);
  ASSERT_GT(obs.size(), 4u);
  const auto r = f4.fuse(obs);
  EXPECT_EQ(r.n_dropped, obs.size() - 4);
  EXPECT_EQ(r.tags.size(), 4u);
}

TEST(PoseFusion, InvalidConfigurationIsReportedByEveryCall) {
  FusionParams<double> p;
  p.consensus_angle_rad = -1;
  EXPECT_STREQ(p.validate(), "consensus_angle_rad");
  const Fusion fusion(reference_pad(), PinholeCamera<double>{}, p);
  EXPECT_EQ(fusion.config_status(), Status::InvalidParams);
  sim::Rng rng(9);
  const auto obs = test::observe(fusion.layout(), fusion.camera(), looking_down_from(2.0), 0.2, rng);
  EXPECT_EQ(fusion.fuse(obs).status, Status::InvalidParams);
  EXPECT_EQ(FusionParams<double>{}.validate(), nullptr);
  for (const double tol : {-1e-9, 1.0, std::numeric_limits<double>::quiet_NaN()}) {
    FusionParams<double> q;
    q.joint_cost_tolerance = tol;
    EXPECT_STREQ(q.validate(), "joint_cost_tolerance") << tol;
  }
}

TEST(PoseFusion, FuseAllocatesNothing) {
  const Fusion fusion(reference_pad(), PinholeCamera<double>{});
  sim::Rng rng(10);
  const auto obs = test::observe(fusion.layout(), fusion.camera(), looking_down_from(2.0), 0.5, rng);
  const Transform3<double> prior = looking_down_from(2.0);
  for (const FusionMethod m : kMethods) {
    for (const Transform3<double>* p : {&prior, static_cast<const Transform3<double>*>(nullptr)}) {
      test::NoAllocScope guard;
      const auto r = fusion.fuse(obs, m, p);
      EXPECT_EQ(guard.allocations(), 0u) << to_string(m);
      EXPECT_EQ(r.status, Status::Ok);
    }
  }
}

TEST(PoseFusion, JointCovarianceIsConsistentWithItsErrors) {
  // the normalised estimation error squared of a consistent 6-dof estimate averages 6
  const Fusion fusion(reference_pad(), PinholeCamera<double>{});
  sim::Rng rng(11);
  double nees = 0;
  int n = 0;
  for (int k = 0; k < 200; ++k) {
    const Transform3<double> truth = test::random_view(rng, 2.5, 0.3, 0.15);
    const auto obs = test::observe(fusion.layout(), fusion.camera(), truth, 0.5, rng);
    if (obs.size() < 3) continue;
    const auto r = fusion.fuse(obs, FusionMethod::Joint);
    ASSERT_EQ(r.status, Status::Ok);
    Vec6<double> e;
    e.head<3>() = r.camera_T_platform.translation() - truth.translation();
    e.tail<3>() = so3_log<double>(Mat3<double>(r.camera_T_platform.linear() * truth.linear().transpose()));
    nees += e.dot(r.covariance.ldlt().solve(e));
    ++n;
  }
  ASSERT_GT(n, 150);
  nees /= n;
  std::printf("Joint: mean NEES %.2f over %d views (6 = consistent)\n", nees, n);
  EXPECT_GT(nees, 3.0);
  EXPECT_LT(nees, 12.0);
}

// The accuracy study of issue 2: 150 random views at 1, 3 and 6 m, 0.5 px corner noise. Joint's median
// error is at most a quarter of PaperLinear's from 3 m up; Robust's median is no worse than
// PaperLinear's anywhere, and its p95 within 5 % of it.
TEST(PoseFusionAccuracy, JointBeatsThePaperFourfoldFrom3mAndRobustsMedianIsNoWorse) {
  const Fusion fusion(reference_pad(), PinholeCamera<double>{});
  sim::Rng rng(2022);
  std::printf("pad-centre position error (m) over 150 random views, 0.5 px corner noise\n");
  std::printf("%-8s %-12s %10s %10s\n", "alt (m)", "method", "median", "p95");
  for (const double alt : {1.0, 3.0, 6.0}) {
    std::vector<double> err[3];
    int views = 0;
    while (views < 150) {
      const Transform3<double> truth = test::random_view(rng, alt, 0.15 * alt, 0.2);
      const auto obs = test::observe(fusion.layout(), fusion.camera(), truth, 0.5, rng);
      if (obs.empty()) continue;
      ++views;
      for (int m = 0; m < 3; ++m) {
        const auto r = fusion.fuse(obs, kMethods[m]);
        ASSERT_EQ(r.status, Status::Ok);
        err[m].push_back(position_error(r.camera_T_platform, truth));
      }
    }
    double med[3], p95[3];
    for (int m = 0; m < 3; ++m) {
      std::sort(err[m].begin(), err[m].end());
      med[m] = err[m][err[m].size() / 2];
      p95[m] = err[m][err[m].size() * 95 / 100];
      std::printf("%-8.1f %-12s %10.4f %10.4f\n", alt, to_string(kMethods[m]), med[m], p95[m]);
    }
    if (alt >= 3.0) {
      EXPECT_LE(med[2], 0.25 * med[0]) << "Joint vs PaperLinear at " << alt << " m";
    }
    EXPECT_LE(med[1], med[0]) << "Robust vs PaperLinear at " << alt << " m";
    EXPECT_LE(p95[1], p95[0] * 1.05) << "Robust vs PaperLinear p95 at " << alt << " m";
  }
}

}  // namespace
}  // namespace deckland

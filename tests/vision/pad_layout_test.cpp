#include "deckland/vision/pad_layout.hpp"

#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <vector>

#include "test_helpers.hpp"

namespace deckland {
namespace {

using test::matrices_near;

TEST(ReferencePad, HasTheThirteenTagsOfTheDesign) {
  const PadLayout<double> pad = reference_pad();
  ASSERT_EQ(pad.status(), Status::Ok);
  ASSERT_EQ(pad.size(), 13u);
  for (int id = 1; id <= 13; ++id) ASSERT_NE(pad.find(id), nullptr) << id;
  EXPECT_EQ(pad.find(0), nullptr);
  EXPECT_EQ(pad.find(14), nullptr);
  EXPECT_DOUBLE_EQ(pad.find(1)->size_m, 0.03);
  EXPECT_DOUBLE_EQ(pad.find(7)->size_m, 0.05);
  EXPECT_DOUBLE_EQ(pad.find(12)->size_m, 0.30);
  EXPECT_TRUE(matrices_near(pad.find(2)->platform_T_tag.translation(), Vec3<double>(0.20, 0, 0), 0));
  EXPECT_TRUE(matrices_near(pad.find(13)->platform_T_tag.translation(), Vec3<double>(-0.30, 0.30, 0), 0));
}

TEST(ReferencePad, EveryTagWithItsWhiteMarginFitsOnTheOneMetrePadWithoutOverlap) {
  const PadLayout<double> pad = reference_pad();
  // tag36h11: 8 cells across the black border plus one white cell each side
  auto half_with_margin = [](double s) { return s / 2.0 + s / 8.0; };
  for (const auto& t : pad) {
    const Vec3<double> c = t.platform_T_tag.translation();
    const double h = half_with_margin(t.size_m);
    EXPECT_LE(std::abs(c.x()) + h, 0.5) << t.id;
    EXPECT_LE(std::abs(c.y()) + h, 0.5) << t.id;
    for (const auto& u : pad) {
      if (u.id <= t.id) continue;
      const Vec3<double> d = (u.platform_T_tag.translation() - c).cwiseAbs();
      const double reach = h + half_with_margin(u.size_m);
      EXPECT_TRUE(d.x() >= reach - 1e-12 || d.y() >= reach - 1e-12) << t.id << " overlaps " << u.id;
    }
  }
  EXPECT_NEAR(pad.radius_m(), std::sqrt(2.0) * 0.45, 1e-12);
}

TEST(ReferencePad, TagAxesFollowThePrintedOrientation) {
  const PadLayout<double> pad = reference_pad();
  const Mat3<double> R = pad.find(10)->platform_T_tag.linear();
  EXPECT_TRUE(matrices_near(R * Vec3<double>::UnitX(), Vec3<double>(0, 1, 0), 0));   // tag x = starboard
  EXPECT_TRUE(matrices_near(R * Vec3<double>::UnitY(), Vec3<double>(-1, 0, 0), 0));  // tag y = stern-ward
}

TEST(PadLayout, RejectsBadTagsWithAClearStatusAndStaysUnchanged) {
  PadLayout<double> pad;
  TagSpec<double> good;
  good.id = 4;
  good.size_m = 0.1;
  ASSERT_EQ(pad.add(good), Status::Ok);

  TagSpec<double> t = good;
  EXPECT_EQ(pad.add(t), Status::DuplicateTagId);
  t.id = 5;
  t.size_m = 0.0;
  EXPECT_EQ(pad.add(t), Status::InvalidArgument);
  t.size_m = -0.1;
  EXPECT_EQ(pad.add(t), Status::InvalidArgument);
  t.size_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(pad.add(t), Status::InvalidArgument);
  t.size_m = 0.1;
  t.id = -3;
  EXPECT_EQ(pad.add(t), Status::InvalidArgument);
  t.id = 5;
  t.platform_T_tag.linear() = 1.2 * Mat3<double>::Identity();  // scaled, not a rotation
  EXPECT_EQ(pad.add(t), Status::InvalidRotation);
  t.platform_T_tag.linear() = Vec3<double>(1, 1, -1).asDiagonal();  // a reflection
  EXPECT_EQ(pad.add(t), Status::InvalidRotation);
  t.platform_T_tag.linear().setIdentity();
  t.platform_T_tag.translation().x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(pad.add(t), Status::NonFinite);
  EXPECT_EQ(pad.size(), 1u);
}

TEST(PadLayout, ConstructionFromAListRecordsTheFirstFailure) {
  std::vector<TagSpec<double>> tags(3);
  for (int i = 0; i < 3; ++i) {
    tags[static_cast<std::size_t>(i)].id = i;
    tags[static_cast<std::size_t>(i)].size_m = 0.1;
  }
  tags[2].id = 0;  // duplicate of the first
  const PadLayout<double> pad{Span<TagSpec<double>>(tags)};
  EXPECT_EQ(pad.status(), Status::DuplicateTagId);
  EXPECT_EQ(pad.error_index(), 2);
  EXPECT_EQ(pad.size(), 2u);
}

TEST(PadLayout, CapacityIsBounded) {
  PadLayout<double, 2> pad;
  TagSpec<double> t;
  t.size_m = 0.1;
  t.id = 1;
  ASSERT_EQ(pad.add(t), Status::Ok);
  t.id = 2;
  ASSERT_EQ(pad.add(t), Status::Ok);
  t.id = 3;
  EXPECT_EQ(pad.add(t), Status::CapacityExceeded);
}

TEST(PadLayout, QuaternionEntriesAreNormalisedAndZeroIsRejected) {
  PadLayout<double> pad;
  EXPECT_EQ(pad.add(1, 0.1, 0.1, 0.2, 0.0, 2.0, 0.0, 0.0, 0.0), Status::Ok);  // |q| = 2: normalised
  EXPECT_TRUE(matrices_near(pad.find(1)->platform_T_tag.linear(), Mat3<double>::Identity(), 1e-12));
  EXPECT_EQ(pad.add(2, 0.1, 0, 0, 0, 0, 0, 0, 0), Status::InvalidRotation);
}

TEST(PadLayout, AprilTagRosBundleEntriesAreConvertedToDecklandFrames) {
  // apriltag_ros: a tag lying flat with identity orientation in its bundle frame
  // (both z up out of the deck), 0.2 m along bundle +y (up in the bundle frame).
  PadLayout<double> pad;
  ASSERT_EQ(pad.add_from_apriltag_ros_bundle(3, 0.1, 0.0, 0.2, 0.0, 1, 0, 0, 0), Status::Ok);
  const auto& T = pad.find(3)->platform_T_tag;
  EXPECT_TRUE(matrices_near(T.linear(), Mat3<double>::Identity(), 1e-12));
  EXPECT_TRUE(matrices_near(T.translation(), Vec3<double>(0, -0.2, 0), 1e-12));
}

TEST(PadLayout, KeepsEachTagsInverseForEq1) {
  // GIVEN the reference pad and a turned, off-centre tag added to a layout of its own
  const PadLayout<double> ref = reference_pad();
  PadLayout<double> pad;
  ASSERT_EQ(pad.add(20, 0.1, 0.3, -0.2, 0.01, 0.9, 0.1, -0.2, 0.3), Status::Ok);
  // THEN tag_T_platform(i) * platform_T_tag is the identity for every tag
  const std::array<const PadLayout<double>*, 2> layouts = {&ref, &pad};
  for (const PadLayout<double>* l : layouts) {
    for (std::size_t i = 0; i < l->size(); ++i) {
      const Transform3<double> I = l->tag_T_platform(i) * (*l)[i].platform_T_tag;
      EXPECT_TRUE(matrices_near(I.matrix(), Eigen::Matrix4d::Identity(), 1e-12)) << "tag " << (*l)[i].id;
    }
  }
}

}  // namespace
}  // namespace deckland

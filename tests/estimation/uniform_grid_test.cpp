// Tests of estimation/uniform_grid.hpp: the grid points an input stream emits (interpolated, counted
// from the history's first input), restarts on a gap, refused stamps, and the bound on one push's
// work at stamps too large for the grid. Built in one unity TU with the other estimation tests:
// every helper here is prefixed ug_.
#include "deckland/estimation/uniform_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace deckland {
namespace {

struct UgLog {
  std::vector<double> t, z;
  int starts = 0;
};

Status ug_push(UniformGrid& g, UgLog& log, double t, double z) {
  return g.push(
      t, z, [&log](double) { ++log.starts; },
      [&log, &g](double zg) {
        log.t.push_back(g.newest_s());
        log.z.push_back(zg);
      });
}

TEST(UniformGrid, EmitsEveryGridPointBetweenInputsByLinearInterpolation) {
  // GIVEN a 0.1-s grid and inputs of z = 2 t at 0.25 s spacing from t = 1
  UniformGrid g(0.1, 1.0);
  UgLog log;
  for (int k = 0; k < 5; ++k) ASSERT_EQ(ug_push(g, log, 1.0 + 0.25 * k, 2.0 * (1.0 + 0.25 * k)), Status::Ok);
  // THEN one history started, on the first input, and the grid points 1.0, 1.1, ..., 2.0 carry the line
  EXPECT_EQ(log.starts, 1);
  ASSERT_EQ(log.t.size(), 11u);
  for (std::size_t i = 0; i < log.t.size(); ++i) {
    EXPECT_NEAR(log.t[i], 1.0 + 0.1 * double(i), 1e-12) << i;
    EXPECT_NEAR(log.z[i], 2.0 * log.t[i], 1e-12) << i;
  }
  EXPECT_DOUBLE_EQ(g.first_s(), 1.0);
  EXPECT_DOUBLE_EQ(g.last_input_s(), 2.0);
  EXPECT_NEAR(g.newest_s(), 2.0, 1e-12);
}

TEST(UniformGrid, AGapLongerThanMaxGapStartsANewHistoryAnchoredAtTheInput) {
  // GIVEN a grid fed for a while
  UniformGrid g(0.1, 0.5);
  UgLog log;
  ASSERT_EQ(ug_push(g, log, 0.0, 0.0), Status::Ok);
  ASSERT_EQ(ug_push(g, log, 0.3, 0.3), Status::Ok);
  const std::size_t before = log.t.size();
  // WHEN the next input comes 0.6 s later
  // THEN it is TimeGap: one new start, one sample at the input itself, nothing interpolated across the gap
  EXPECT_EQ(ug_push(g, log, 0.9, 5.0), Status::TimeGap);
  EXPECT_EQ(log.starts, 2);
  ASSERT_EQ(log.t.size(), before + 1);
  EXPECT_DOUBLE_EQ(log.t.back(), 0.9);
  EXPECT_DOUBLE_EQ(log.z.back(), 5.0);
  EXPECT_DOUBLE_EQ(g.first_s(), 0.9);
  // AND a gap of exactly max_gap_s is still bridged
  EXPECT_EQ(ug_push(g, log, 1.4, 5.0), Status::Ok);
  EXPECT_EQ(log.starts, 2);
}

TEST(UniformGrid, RefusedStampsChangeNothingAndCallNothing) {
  UniformGrid g(0.1, 1.0);
  UgLog log;
  ASSERT_EQ(ug_push(g, log, 5.0, 1.0), Status::Ok);
  const std::size_t n = log.t.size();
  EXPECT_EQ(ug_push(g, log, std::numeric_limits<double>::quiet_NaN(), 1.0), Status::TimeNonFinite);
  EXPECT_EQ(ug_push(g, log, std::numeric_limits<double>::infinity(), 1.0), Status::TimeNonFinite);
  EXPECT_EQ(ug_push(g, log, 4.0, 1.0), Status::TimeOutOfOrder);
  EXPECT_EQ(ug_push(g, log, 5.0, 1.0), Status::TimeRepeated);
  EXPECT_EQ(ug_push(g, log, 6.0, std::numeric_limits<double>::quiet_NaN()), Status::NonFinite);
  UniformGrid bounded(0.1, 1.0, 100.0);
  UgLog blog;
  EXPECT_EQ(ug_push(bounded, blog, 1.0, -100.5), Status::OutOfRange);
  EXPECT_EQ(blog.starts, 0);
  EXPECT_EQ(ug_push(bounded, blog, 1.0, -100.0), Status::Ok);
  EXPECT_EQ(log.t.size(), n);
  EXPECT_EQ(log.starts, 1);
  EXPECT_DOUBLE_EQ(g.last_input_s(), 5.0);
  // AND a reset forgets the stamps: the next input starts a history, even an earlier one
  g.reset();
  EXPECT_TRUE(std::isnan(g.last_input_s()));
  EXPECT_EQ(ug_push(g, log, 1.0, 1.0), Status::Ok);
  EXPECT_EQ(log.starts, 2);
}

TEST(UniformGrid, AStampTooLargeForTheGridIsRefusedAndEveryPushTerminates) {
  // GIVEN a 0.1-s grid at stamps where t + 0.1 == t in double
  UniformGrid g(0.1, 1.0);
  UgLog log;
  const double t0 = 4e15;
  ASSERT_EQ(t0 + 0.1, t0);
  // WHEN a history starts there and the next representable stamps follow
  EXPECT_EQ(ug_push(g, log, t0, 1.0), Status::Ok);
  const double t1 = std::nextafter(t0, 1e300);
  // THEN the grid cannot advance: InvalidArgument, nothing emitted
  const std::size_t n = log.t.size();
  EXPECT_EQ(ug_push(g, log, t1, 1.0), Status::InvalidArgument);
  EXPECT_EQ(log.t.size(), n);
  // AND at a scale where the grid advances by rounding, every push emits a bounded number of points
  UniformGrid h(0.1, 1.0);
  UgLog hl;
  double t = 1e14;
  for (int k = 0; k < 50; ++k, t += 0.05) {
    const std::size_t m = hl.t.size();
    const Status s = ug_push(h, hl, t, 0.0);
    EXPECT_TRUE(s == Status::Ok || s == Status::TimeGap || s == Status::InvalidArgument || s == Status::TimeRepeated)
        << to_string(s);
    EXPECT_LE(hl.t.size() - m, 2u * 10u + 2u);
  }
}

TEST(UniformGrid, WorksWithFloatSamples) {
  // GIVEN float samples of z = 3 - t on a 0.5-s grid
  UniformGrid g(0.5, 2.0);
  std::vector<float> z;
  auto push = [&](double t, float v) {
    return g.push(t, v, [](float) {}, [&z](float zg) { z.push_back(zg); });
  };
  ASSERT_EQ(push(0.0, 3.0f), Status::Ok);
  ASSERT_EQ(push(1.2, 1.8f), Status::Ok);
  // THEN the interpolated grid points are the line's, in float
  ASSERT_EQ(z.size(), 3u);
  EXPECT_FLOAT_EQ(z[1], 2.5f);
  EXPECT_FLOAT_EQ(z[2], 2.0f);
}

}  // namespace
}  // namespace deckland

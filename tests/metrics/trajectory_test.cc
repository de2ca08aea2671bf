#include "colonsim/metrics/trajectory.h"

#include <gtest/gtest.h>

#include "colonsim/common/error.h"

namespace colonsim::metrics {
namespace {

TEST(EndNameTest, RoundTripsEveryReason) {
  for (EpisodeEnd e : AllEnds()) EXPECT_EQ(ParseEnd(EndName(e)), e);
  EXPECT_STREQ(EndName(EpisodeEnd::kCaecum), "caecum");
  EXPECT_STREQ(EndName(EpisodeEnd::kBackAtStart), "back_at_start");
  EXPECT_EQ(AllEnds().size(), 5u);
}

TEST(EndNameTest, UnknownNameThrows) { EXPECT_THROW(ParseEnd("rectum"), Error); }

}  // namespace
}  // namespace colonsim::metrics

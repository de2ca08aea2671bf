// The wall's anchoring along the centreline, from the landmarks.
#include "wall_model.h"

#include <gtest/gtest.h>

#include "tube_model.h"

namespace colonsim::physics {
namespace {

TEST(WallModelTest, AFlexureAnchorsItsBendAndTheTransverseColonAfterItIsMobile) {
  geometry::ColonModel m = testing::StraightTube(1000, 20);
  m.landmarks = {{"rectum", 0},           {"sigmoid", 100},         {"descending", 300},
                 {"splenic_flexure", 500}, {"hepatic_flexure", 800}, {"caecum", 990}};
  EXPECT_EQ(AnchorWeight(m, 50, 0), 1.0);   // rectum
  EXPECT_EQ(AnchorWeight(m, 200, 0), 0.0);  // sigmoid
  EXPECT_EQ(AnchorWeight(m, 400, 0), 1.0);  // descending
  EXPECT_EQ(AnchorWeight(m, 530, 0), 1.0);  // the splenic flexure's bend
  EXPECT_EQ(AnchorWeight(m, 650, 0), 0.0);  // the transverse colon the landmarks do not name
  EXPECT_EQ(AnchorWeight(m, 900, 0), 1.0);  // the ascending colon after the hepatic flexure
  EXPECT_EQ(AnchorWeight(m, 995, 0), 0.0);  // caecum
  // named, the transverse colon is mobile from its landmark on
  m.landmarks.insert(m.landmarks.begin() + 4, geometry::Landmark{"transverse", 540});
  EXPECT_EQ(AnchorWeight(m, 545, 0), 0.0);
  // blended over 40 mm: half anchored on a boundary, a ramp across it
  EXPECT_NEAR(AnchorWeight(m, 300, 40), 0.5, 1e-9);
  EXPECT_NEAR(AnchorWeight(m, 290, 40), 0.25, 1e-9);
  // no landmarks: mobile everywhere
  m.landmarks.clear();
  EXPECT_EQ(AnchorWeight(m, 50, 0), 0.0);
}

}  // namespace
}  // namespace colonsim::physics

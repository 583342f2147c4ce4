// The robustness grid (sim/robustness_grid.h): sweep parsing and its refusals, the cells
// of single sweeps and of the product, the worst cell.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "trpo_ros/sim/robustness_grid.h"

namespace trpo_ros {
namespace {

std::string refusal(const std::string& text) {
  try {
    parseSweep(text);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "";
}

TEST(RobustnessGrid, ParsesASweepIntoEvenlySpacedValues) {
  const Sweep sweep = parseSweep("mass_scale=0.8:1.2:5");
  EXPECT_EQ(sweep.key, "mass_scale");
  const std::vector<double> values = sweep.values();
  ASSERT_EQ(values.size(), 5u);
  EXPECT_EQ(values.front(), 0.8);
  EXPECT_EQ(values.back(), 1.2);
  EXPECT_NEAR(values[1], 0.9, 1e-15);
  EXPECT_NEAR(values[2], 1.0, 1e-15);
  EXPECT_EQ(parseSweep("push=0.5:0.5:1").values(), std::vector<double>{0.5});
}

TEST(RobustnessGrid, RefusesBadSweepsNamingTheProblem) {
  const std::string unknown = refusal("mass=0.8:1.2:5");
  EXPECT_NE(unknown.find("unknown key 'mass'"), std::string::npos) << unknown;
  for (const std::string& key : sweepKeys()) {
    EXPECT_NE(unknown.find(key), std::string::npos) << "the known keys are listed: " << unknown;
  }
  EXPECT_NE(refusal("mass_scale=1.2:0.8:5").find("LOW > HIGH"), std::string::npos);
  EXPECT_NE(refusal("mass_scale=0.8:1.2:0").find("N must be an integer >= 1"), std::string::npos);
  EXPECT_NE(refusal("mass_scale=0.8:1.2:2.5").find("N must be an integer >= 1"),
            std::string::npos);
  EXPECT_NE(refusal("mass_scale=0.8:1.2:1").find("N = 1 needs LOW = HIGH"), std::string::npos);
  EXPECT_NE(refusal("mass_scale=0:1.2:3").find("> 0"), std::string::npos);
  EXPECT_NE(refusal("action_delay=-0.01:0.02:3").find(">= 0"), std::string::npos);
  EXPECT_NE(refusal("push=0:x:3").find("HIGH 'x' is not a finite number"), std::string::npos);
  EXPECT_NE(refusal("push=0:1").find("LOW:HIGH:N"), std::string::npos);
  EXPECT_NE(refusal("push").find("KEY=LOW:HIGH:N"), std::string::npos);
  EXPECT_EQ(refusal("observation_noise=0:1:3"), "");
  // Finite but impossible: no robot is its model scaled by 1e300 or a second late.
  EXPECT_NE(refusal("friction_scale=0.8:1e308:2").find("friction_scale must be at most 100"),
            std::string::npos);
  EXPECT_NE(refusal("action_delay=0:2:3").find("action_delay must be at most 1 s"),
            std::string::npos);
  for (const std::string& key : sweepKeys()) {
    const std::string top = std::to_string(knobMaximum(key));
    EXPECT_EQ(refusal(key + "=" + top + ":" + top + ":1"), "") << key << " at its maximum";
    EXPECT_NE(refusal(key + "=1e300:1e300:1").find("at most"), std::string::npos) << key;
  }
}

TEST(RobustnessGrid, SingleSweepsVaryOneKnobAroundTheNominalCell) {
  const std::vector<GridCell> cells =
      robustnessGrid({parseSweep("mass_scale=0.8:1.2:3"), parseSweep("action_delay=0:0.02:3")},
                     false);
  // nominal, mass 0.8 and 1.2 (1.0 is the nominal cell), delay 0.01 and 0.02.
  ASSERT_EQ(cells.size(), 5u);
  EXPECT_EQ(cells[0].swept, "nominal");
  EXPECT_TRUE(cells[0].world.isNominal());
  EXPECT_EQ(cells[1].swept, "mass_scale");
  EXPECT_EQ(cells[1].world.mass_scale, 0.8);
  EXPECT_EQ(cells[2].world.mass_scale, 1.2);
  EXPECT_EQ(cells[2].world.action_delay, 0.0);
  EXPECT_EQ(cells[3].swept, "action_delay");
  EXPECT_EQ(cells[3].world.action_delay, 0.01);
  EXPECT_EQ(cells[3].world.mass_scale, 1.0);
  EXPECT_EQ(cells[4].world.action_delay, 0.02);
}

TEST(RobustnessGrid, ProductHoldsEveryCombinationOnce) {
  const std::vector<GridCell> cells =
      robustnessGrid({parseSweep("mass_scale=0.8:1.2:3"), parseSweep("push=0:1:2")}, true);
  ASSERT_EQ(cells.size(), 6u);  // 3 x 2, the nominal combination first
  EXPECT_TRUE(cells[0].world.isNominal());
  for (std::size_t i = 1; i < cells.size(); ++i) {
    EXPECT_EQ(cells[i].swept, "product");
    EXPECT_FALSE(cells[i].world.isNominal());
    for (std::size_t j = 0; j < i; ++j) EXPECT_FALSE(cells[i].world == cells[j].world);
  }
  // Without the nominal value among the sweep's, the nominal cell is still there.
  const std::vector<GridCell> away = robustnessGrid({parseSweep("mass_scale=1.1:1.2:2")}, true);
  ASSERT_EQ(away.size(), 3u);
  EXPECT_TRUE(away[0].world.isNominal());
}

TEST(RobustnessGrid, RefusesNoSweepAndAKeyTwice) {
  EXPECT_THROW(robustnessGrid({}, false), std::invalid_argument);
  EXPECT_THROW(robustnessGrid({parseSweep("push=0:1:2"), parseSweep("push=0:2:2")}, false),
               std::invalid_argument);
}

TEST(RobustnessGrid, WorstCellIsTheLowestMean) {
  EXPECT_EQ(worstCell({3.0, 1.0, 2.0, 1.0}), 1u);
  EXPECT_THROW(worstCell({}), std::invalid_argument);
  WorldPerturbation world;
  EXPECT_THROW(world.get("gravity"), std::invalid_argument);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

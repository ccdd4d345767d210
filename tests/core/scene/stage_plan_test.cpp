// The stage plan: a scene's pipeline has only the stages the scene uses.
#include "scene/stage_plan.h"

#include <gtest/gtest.h>

#include "scene/scene.h"

namespace hdrcast {
namespace {

TEST(StagePlan, LeavesOutWhatASceneDoesNotNeed) {
  Scene s;
  EXPECT_EQ(plan_stages(s, 10).describe(), "decode -> key -> adapt -> tonemap -> encode");
  s.adaptation.mode = AdaptMode::none;
  EXPECT_EQ(plan_stages(s, 10).describe(), "decode -> tonemap -> encode");
  EXPECT_EQ(plan_stages(s, 1).describe(), "decode_once -> tonemap -> encode");
  s.view = ViewKind::envmap;
  EXPECT_EQ(plan_stages(s, 5).describe(), "decode -> cubemap -> shade -> encode");
  s.adaptation.mode = AdaptMode::clamp;
  EXPECT_EQ(plan_stages(s, 5).describe(), "decode -> key -> adapt -> cubemap -> shade -> encode");
  EXPECT_FALSE(plan_stages(s, 5).has(Stage::tonemap));
  s.view = ViewKind::direct;
  s.bloom = BloomSettings{};
  EXPECT_TRUE(plan_stages(s, 5).has(Stage::bloom));
  EXPECT_FALSE(plan_stages(s, 5).has(Stage::blue_shift));
}

}  // namespace
}  // namespace hdrcast

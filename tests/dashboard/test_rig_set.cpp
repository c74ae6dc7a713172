// The rigs of one gateway: the first is the default, a name is served once, /api/rigs nests each
// rig's latest plant info and state (null before any), an unknown rig's 404 names the rigs there
// are, and only plain rig names — never a partition wildcard — are accepted or discovered.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "dashboard/gateway/rig_set.h"

namespace maglev::dashboard {
namespace {

using nlohmann::json;

TEST(RigSet, TheFirstRigIsTheDefaultAndANameIsServedOnce) {
  RigSet rigs;
  EXPECT_EQ(rigs.find(""), nullptr) << "no rig yet";
  EXPECT_TRUE(rigs.add(std::make_shared<LiveRig>("ball")));
  EXPECT_TRUE(rigs.add(std::make_shared<LiveRig>("plate")));
  EXPECT_FALSE(rigs.add(std::make_shared<LiveRig>("ball")));
  EXPECT_EQ(rigs.names(), (std::vector<std::string>{"ball", "plate"}));
  EXPECT_EQ(rigs.find("")->name, "ball");
  EXPECT_EQ(rigs.find("plate")->name, "plate");
  EXPECT_EQ(rigs.find("nope"), nullptr);
  EXPECT_TRUE(rigs.contains("plate"));
  EXPECT_FALSE(rigs.contains(""));
}

TEST(RigSet, ApiRigsNestsEachRigsLatestPlantInfoAndStateOrNull) {
  RigSet rigs;
  auto ball = std::make_shared<LiveRig>("ball");
  rigs.add(ball);
  rigs.add(std::make_shared<LiveRig>("ghost"));
  ball->feed.broadcast(R"({"type":"plant_info","rig":"ball","channels":1})", "plant_info");
  ball->feed.broadcast(R"({"type":"state","state":"IDLE"})", "state");
  ball->feed.broadcast(R"({"type":"state","state":"ARMED"})", "state");
  auto client = ball->feed.connect(Role::kViewer);
  const json j = json::parse(rigs.rigs_json());
  ASSERT_EQ(j["rigs"].size(), 2u) << j.dump();
  EXPECT_EQ(j["rigs"][0]["name"], "ball");
  EXPECT_EQ(j["rigs"][0]["plant_info"]["channels"], 1) << j.dump();
  EXPECT_EQ(j["rigs"][0]["state"]["state"], "ARMED") << "the newest state";
  EXPECT_EQ(j["rigs"][0]["clients"], 1);
  EXPECT_EQ(j["rigs"][1]["name"], "ghost");
  EXPECT_TRUE(j["rigs"][1]["plant_info"].is_null()) << j.dump();
  EXPECT_TRUE(j["rigs"][1]["state"].is_null());
  EXPECT_EQ(j["rigs"][1]["clients"], 0);
  EXPECT_EQ(rigs.clients(), 1u);
}

TEST(RigSet, AnUnknownRigIsNamedWithTheRigsThereAre) {
  RigSet rigs;
  EXPECT_NE(rigs.unknown_rig_text("nope").find("none yet"), std::string::npos);
  rigs.add(std::make_shared<LiveRig>("ball"));
  rigs.add(std::make_shared<LiveRig>("ghost"));
  const std::string text = rigs.unknown_rig_text("nope");
  EXPECT_NE(text.find("'nope'"), std::string::npos) << text;
  EXPECT_NE(text.find("'ball', 'ghost'"), std::string::npos) << text;
}

TEST(RigSet, OnlyPlainNamesAreRigsAndOnlyRigPartitionsName) {
  EXPECT_TRUE(RigSet::valid_name("ball"));
  EXPECT_TRUE(RigSet::valid_name("plate-2_b.v1"));
  EXPECT_FALSE(RigSet::valid_name(""));
  EXPECT_FALSE(RigSet::valid_name("*")) << "a partition wildcard would match every rig";
  EXPECT_FALSE(RigSet::valid_name("b?ll"));
  EXPECT_FALSE(RigSet::valid_name("[ab]"));
  EXPECT_FALSE(RigSet::valid_name("a/b"));
  EXPECT_FALSE(RigSet::valid_name("a b"));
  EXPECT_FALSE(RigSet::valid_name(std::string(65, 'a')));
  EXPECT_EQ(RigSet::rig_of_partition("rig/plate"), "plate");
  EXPECT_EQ(RigSet::rig_of_partition("rig/"), std::nullopt);
  EXPECT_EQ(RigSet::rig_of_partition("rig/*"), std::nullopt);
  EXPECT_EQ(RigSet::rig_of_partition("lab/plate"), std::nullopt);
  EXPECT_EQ(RigSet::rig_of_partition("rig/a/b"), std::nullopt);
}

TEST(RigSet, AClientsHelloNamesItsRigAndEveryRig) {
  LiveRig plate("plate");
  auto c = plate.feed.connect(Role::kOperator, {"ball", "plate"});
  const auto n = c->outbox.take();
  ASSERT_TRUE(n.control);
  const json hello = json::parse(*n.control);
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["rig"], "plate");
  EXPECT_EQ(hello["rigs"], (json{"ball", "plate"}));
  LiveFeed alone("ball");
  auto d = alone.connect(Role::kViewer);
  EXPECT_EQ(json::parse(*d->outbox.take().control)["rigs"], (json{"ball"})) << "just its own";
  EXPECT_EQ(alone.latest("state"), "") << "nothing kept yet";
}

}  // namespace
}  // namespace maglev::dashboard

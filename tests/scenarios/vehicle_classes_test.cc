#include "scenarios/vehicle_classes.h"

#include <gtest/gtest.h>

namespace gtrs::scenarios {
namespace {

using Classes = std::vector<std::string>;

TEST(VehicleClasses, AllowedListFollowsSumosAttributes) {
  EXPECT_TRUE(AllowedClasses(nullptr, nullptr).empty());  // no attribute: everyone
  EXPECT_TRUE(AllowedClasses("all", nullptr).empty());
  EXPECT_EQ(AllowedClasses("bus taxi", nullptr), (Classes{"bus", "taxi"}));
  const Classes no_walkers = AllowedClasses(nullptr, "pedestrian bicycle");
  EXPECT_EQ(no_walkers.size(), SumoVehicleClasses().size() - 2);
  EXPECT_EQ(std::count(no_walkers.begin(), no_walkers.end(), "pedestrian"), 0);
  EXPECT_FALSE(PassengerCarMayUse(AllowedClasses(nullptr, "all")));
  EXPECT_FALSE(IsRoadLane(AllowedClasses(nullptr, "all")));
}

// The suite checker (from .net.xml attributes) and the simulator (from
// libsumo's list) reach the same answer for the same lane.
TEST(VehicleClasses, RoadAndPassengerRules) {
  EXPECT_TRUE(IsRoadLane({}));
  EXPECT_TRUE(PassengerCarMayUse({}));
  EXPECT_FALSE(IsRoadLane({"pedestrian"}));  // sidewalk
  EXPECT_FALSE(IsRoadLane({"bicycle"}));
  EXPECT_FALSE(IsRoadLane({"tram", "rail_urban"}));
  EXPECT_TRUE(IsRoadLane({"bus"}));           // a bus lane is road (drivable area)
  EXPECT_FALSE(PassengerCarMayUse({"bus"}));  // but the ego may not depart on it
  EXPECT_TRUE(PassengerCarMayUse(AllowedClasses(nullptr, "pedestrian")));
  EXPECT_FALSE(PassengerCarMayUse(AllowedClasses(nullptr, "passenger private")));
  EXPECT_TRUE(IsRoadLane(AllowedClasses(nullptr, "passenger private")));  // still a truck road
}

}  // namespace
}  // namespace gtrs::scenarios

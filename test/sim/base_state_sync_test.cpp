// A floating-base controller's base state without ROS (base_state_sync.h): which messages
// a task's observation needs, and when a joint state is answered: once each needed base
// message is stamped no more than max_lag before it, whichever arrives first; a joint state
// waits at most the timeout; a base source is stale past the timeout.
#include "trpo_ros/sim/base_state_sync.h"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace trpo_ros {
namespace {

Task observing(std::initializer_list<Quantity> quantities) {
  Task task;
  task.name = "floating";
  for (const Quantity q : quantities) {
    ObservationEntry entry;
    entry.quantity = q;
    entry.key = "observation[" + std::to_string(task.observation.size()) + "]";
    task.observation.push_back(entry);
  }
  return task;
}

TEST(BaseStateNeeds, FollowTheObservationAndTheOrientationSource) {
  const Task joints = observing({Quantity::kJointPosition, Quantity::kJointVelocity});
  const BaseStateNeeds none = baseStateNeeds(joints, BaseOrientationSource::kOdometry);
  EXPECT_FALSE(none.odometry);
  EXPECT_FALSE(none.imu);

  const Task base = observing({Quantity::kBaseHeight, Quantity::kBaseGravity,
                               Quantity::kBaseAngularVelocity});
  const BaseStateNeeds odometry = baseStateNeeds(base, BaseOrientationSource::kOdometry);
  EXPECT_TRUE(odometry.odometry);
  EXPECT_FALSE(odometry.imu);
  EXPECT_NE(odometry.description.find("base_height from nav_msgs/Odometry pose.pose.position.z"),
            std::string::npos);
  const BaseStateNeeds imu = baseStateNeeds(base, BaseOrientationSource::kImu);
  EXPECT_TRUE(imu.odometry);  // the height only odometry carries
  EXPECT_TRUE(imu.imu);
  EXPECT_NE(imu.description.find("base_orientation from sensor_msgs/Imu orientation"),
            std::string::npos);

  const Task orientation_only = observing({Quantity::kBaseTilt});
  const BaseStateNeeds tilt = baseStateNeeds(orientation_only, BaseOrientationSource::kImu);
  EXPECT_FALSE(tilt.odometry);
  EXPECT_TRUE(tilt.imu);
}

TEST(BaseStateNeeds, WhatNoEstimatorGivesIsRefusedByName) {
  for (const Quantity q : {Quantity::kContactForce, Quantity::kBaseQposQuaternion,
                           Quantity::kBaseWorldLinearVelocity}) {
    try {
      baseStateNeeds(observing({Quantity::kJointPosition, q}), BaseOrientationSource::kOdometry);
      FAIL() << "quantity " << static_cast<int>(q) << " accepted";
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("observation[1]"), std::string::npos) << error.what();
    }
  }
  EXPECT_THROW(parseBaseOrientationSource("gps"), std::invalid_argument);
  EXPECT_EQ(parseBaseOrientationSource("imu"), BaseOrientationSource::kImu);
}

BaseStateNeeds odometryOnly() {
  BaseStateNeeds needs;
  needs.odometry = true;
  return needs;
}

BaseStateSync odometrySync() {
  return BaseStateSync(odometryOnly(), "nav_msgs/Odometry on /odom", "sensor_msgs/Imu on /imu",
                       /*max_lag=*/0.004, /*timeout=*/0.5);
}

TEST(BaseStateSync, AJointStateWaitsForTheBaseStateOfItsInstant) {
  BaseStateSync sync = odometrySync();
  EXPECT_TRUE(sync.active());
  sync.odometryReceived(0.992, 1.0);  // an older base state: 8 ms before, beyond the 4 ms lag
  sync.hold(1.0, 1.0);
  EXPECT_FALSE(sync.takeReady(1.0));
  EXPECT_TRUE(sync.pending());
  sync.odometryReceived(0.997, 1.001);  // 3 ms before: the same instant
  EXPECT_TRUE(sync.takeReady(1.001));
  EXPECT_FALSE(sync.pending());
  EXPECT_FALSE(sync.takeReady(1.001));  // answered once
}

TEST(BaseStateSync, TheBaseStateMayArriveFirst) {
  BaseStateSync sync = odometrySync();
  sync.odometryReceived(2.0, 2.0);
  sync.hold(2.0, 2.0005);
  EXPECT_TRUE(sync.takeReady(2.0005));
  // A later base message completes an earlier joint state too.
  sync.odometryReceived(2.02, 2.02);
  sync.hold(2.01, 2.021);
  EXPECT_TRUE(sync.takeReady(2.021));
}

TEST(BaseStateSync, EveryNeededSourceMustBeThere) {
  BaseStateNeeds needs = odometryOnly();
  needs.imu = true;
  BaseStateSync sync(needs, "odometry", "imu", 0.004, 0.5);
  sync.hold(1.0, 1.0);
  sync.odometryReceived(1.0, 1.0);
  EXPECT_TRUE(sync.waitingForFirst());
  EXPECT_FALSE(sync.takeReady(1.0));
  sync.imuReceived(0.999, 1.0);
  EXPECT_FALSE(sync.waitingForFirst());
  EXPECT_TRUE(sync.takeReady(1.0));
}

TEST(BaseStateSync, AJointStateWaitsAtMostTheTimeout) {
  BaseStateSync sync = odometrySync();
  sync.hold(1.0, 1.0);
  EXPECT_FALSE(sync.takeReady(1.5));  // still waiting at the timeout itself
  EXPECT_TRUE(sync.pending());
  EXPECT_FALSE(sync.takeReady(1.5001));  // then dropped
  EXPECT_FALSE(sync.pending());
  sync.odometryReceived(1.0, 1.6);
  EXPECT_FALSE(sync.takeReady(1.6));  // nothing left to answer
}

TEST(BaseStateSync, BeforeTheClockStartsNothingAges) {
  // Under /use_sim_time before the first /clock, now reads 0.
  BaseStateSync sync = odometrySync();
  sync.hold(5.0, 5.0);
  EXPECT_FALSE(sync.takeReady(0.0));
  EXPECT_TRUE(sync.pending());
  EXPECT_NE(sync.stale(0.0).find("no good nav_msgs/Odometry on /odom yet"), std::string::npos);
  sync.odometryReceived(5.0, 5.0);
  EXPECT_EQ(sync.stale(0.0), "");
  EXPECT_TRUE(sync.takeReady(0.0));
}

TEST(BaseStateSync, AnUnstampedJointStateIsTakenAsOfNow) {
  BaseStateSync sync = odometrySync();
  sync.odometryReceived(3.0, 3.0);
  sync.hold(0.0, 3.0);
  EXPECT_TRUE(sync.takeReady(3.003));  // now - 3 ms: within the lag
  sync.hold(0.0, 3.01);
  EXPECT_FALSE(sync.takeReady(3.01));  // 10 ms: waits for a newer base state
}

TEST(BaseStateSync, ABaseSourceIsStaleAfterTheTimeoutAndSaysSo) {
  BaseStateSync sync = odometrySync();
  EXPECT_EQ(sync.stale(1.0), "no good nav_msgs/Odometry on /odom yet (the policy observes the base)");
  sync.odometryReceived(1.0, 1.0);
  EXPECT_EQ(sync.stale(1.5), "");
  const std::string stale = sync.stale(1.75);
  EXPECT_NE(stale.find("base state stale: the last good nav_msgs/Odometry on /odom is 0.75 s old"),
            std::string::npos)
      << stale;
  EXPECT_NE(stale.find("watchdog_timeout 0.5 s"), std::string::npos) << stale;
}

TEST(BaseStateSync, AFixedBaseNeedsNothingAndBadLimitsAreRefused) {
  EXPECT_FALSE(BaseStateSync().active());
  EXPECT_FALSE(BaseStateSync(BaseStateNeeds(), "o", "i", 0.01, 0.5).active());
  EXPECT_EQ(BaseStateSync(BaseStateNeeds(), "o", "i", 0.01, 0.5).stale(9.0), "");
  EXPECT_THROW(BaseStateSync(odometryOnly(), "o", "i", 0.0, 0.5), std::invalid_argument);
  EXPECT_THROW(BaseStateSync(odometryOnly(), "o", "i", 0.01, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

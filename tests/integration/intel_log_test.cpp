// The planner over a real robot's data: every scan of the Intel Research Lab log (180 beams
// over the front 180 degrees), a target 3 m ahead of each pose, the previous command fed back
// as the velocity.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "colav/core/planner.hpp"
#include "colav/io/carmen_log.hpp"
#include "fixtures/shared_data.hpp"

namespace colav {
namespace {

TEST(IntelLog, EveryCommandCanBrakeAndOnlyBackwardStampsAreBadInput) {
  COLAV_REQUIRE_SHARED_DATA(shared);
  const auto log = io::readCarmenLog(shared / "carmen" / "intel-corrected.log.gz");
  ASSERT_TRUE(log.ok()) << log.error().message;
  ASSERT_EQ(log->lasers.size(), 910u);

  // The planner works in the odometry frame: it gets the raw odometry poses, which move
  // smoothly from scan to scan (the corrected ones jump where the scan matcher corrected them).
  const core::Params params;
  core::Planner planner(params);
  core::Command last;
  double newest = -1e300;
  int expected_bad = 0, bad = 0, moving = 0, driving = 0;
  for (const io::CarmenLaser& laser : log->lasers) {
    const core::LaserScan scan = io::toScan(laser);
    const core::Pose2& pose = laser.odom;
    const core::Target target{
        {pose.x + 3.0 * std::cos(pose.theta), pose.y + 3.0 * std::sin(pose.theta), 0.0}, false};
    const bool backwards = laser.ipc_timestamp < newest;
    newest = std::max(newest, laser.ipc_timestamp);
    expected_bad += backwards;
    const core::StepResult& r = planner.step(laser.ipc_timestamp, scan, pose, last, target);
    if (r.outcome == core::Outcome::kBadInput) {
      ++bad;
      EXPECT_TRUE(backwards) << "line " << laser.line << ": " << r.message;
      EXPECT_TRUE(r.command.isZero());
    } else {
      EXPECT_FALSE(backwards) << "line " << laser.line << " went back in time unnoticed";
    }
    driving += r.outcome == core::Outcome::kDriving;
    const core::Command c = r.command;
    ASSERT_TRUE(c.finite());

    // The braking check against this scan, worked out here from the raw ranges: the robot
    // must stop before the first hit in the corridor its footprint (and l_sec) sweeps ahead.
    if (c.v > 0.0) {
      ++moving;
      double free_ahead = 1e9;
      for (size_t i = 0; i < scan.ranges.size(); ++i) {
        const double range = scan.ranges[i];
        if (!std::isfinite(range) || range <= 0.0 || range > scan.max_range_m) continue;
        const double along = range * std::cos(scan.angles[i]);
        const double across = range * std::sin(scan.angles[i]);
        if (along > 0 && std::abs(across) <= params.halfWidth() + params.l_sec_m) {
          free_ahead = std::min(free_ahead, along - params.halfLength());
        }
      }
      EXPECT_LE(core::brakingDistance(c.v, params.reactionTime(), params.max_acc_v_mps2),
                free_ahead - params.margin_m + params.cell_size_m)
          << "line " << laser.line;
    }
    last = c;
  }
  EXPECT_EQ(bad, expected_bad);
  EXPECT_EQ(expected_bad, 4);  // the log's four steps back in time
  EXPECT_GT(moving, 300);      // a planner that always says stop fails here
  EXPECT_GT(driving, 800);
}

}  // namespace
}  // namespace colav

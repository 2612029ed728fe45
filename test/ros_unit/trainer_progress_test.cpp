// trainer_node's progress line shows the return of the last episodes that ended and how many
// iterations ago, not "nan" for every iteration in which no episode ended (TORCS episodes of
// 4000 steps span two iterations of 2048).
#include <gtest/gtest.h>

#include <cmath>

#include "rcbc/ros/trainer_node.h"

TEST(TrainerProgress, LastEpisodeReturnAndItsAge) {
  rcbc_ros::LastEpisodeReturn r;
  r.update(1, 0, std::nan(""));
  EXPECT_EQ(r.text(1), "return - (no episode ended yet)");
  r.update(2, 3, 85.3);
  EXPECT_EQ(r.text(2), "return 85.3");
  r.update(3, 0, std::nan(""));  // an iteration in which no episode ended: no NaN shown
  EXPECT_EQ(r.text(3), "return 85.3 (1 it ago)");
  r.update(4, 0, std::nan(""));
  EXPECT_EQ(r.text(4), "return 85.3 (2 it ago)");
  r.update(5, 1, 139189.4);
  EXPECT_EQ(r.text(5), "return 139189.4");
}

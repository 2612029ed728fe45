// vehicle/state at 50 Hz of simulated time, measured on this node's /clock (use_sim_time).
#include <atomic>
#include <mutex>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/VehicleState.h>

namespace {

struct Sample {
  std::uint64_t tick;
  double stamp;    // header stamp (s, simulated)
  double receipt;  // ros::Time::now() at receipt: this node's /clock
};

TEST(StateRate, FiftyHertzOfSimulatedTime) {
  ros::NodeHandle nh;
  bool use_sim_time = false;
  ASSERT_TRUE(nh.getParam("/use_sim_time", use_sim_time) && use_sim_time)
      << "the test needs /use_sim_time true";
  constexpr double kWindow = 10.0;  // s of simulated time
  std::mutex m;
  std::vector<Sample> samples;
  std::atomic<bool> full{false};
  auto sub = nh.subscribe<rcbc::VehicleState>(
      "vehicle/state", 100000,
      [&](const rcbc::VehicleState::ConstPtr& s) {
        const double now = ros::Time::now().toSec();
        std::lock_guard<std::mutex> lock(m);
        if (full || now <= 0) return;  // before the first /clock ros::Time is 0
        samples.push_back({s->tick, s->header.stamp.toSec(), now});
        if (samples.back().receipt - samples.front().receipt >= kWindow) full = true;
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(45.0);
  while (!full && ros::ok() && ros::WallTime::now() < give_up) ros::WallDuration(0.05).sleep();
  std::lock_guard<std::mutex> lock(m);
  ASSERT_TRUE(full) << "did not see " << kWindow << " s of simulated time within 45 s of wall time ("
                    << samples.size() << " states)";
  ASSERT_GT(samples.size(), 100u);
  // Rate on this node's clock (what a use_sim_time node sees).
  const double span = samples.back().receipt - samples.front().receipt;
  const double rate = (samples.size() - 1) / span;
  std::printf("%zu states over %.3f s of /clock: %.2f Hz\n", samples.size(), span, rate);
  EXPECT_NEAR(rate, 50.0, 2.5);
  // Every tick once, 20 ms apart in the stamps: nothing dropped, nothing doubled.
  std::size_t gaps = 0, bad_steps = 0;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    if (samples[i].tick != samples[i - 1].tick + 1) ++gaps;
    if (std::abs(samples[i].stamp - samples[i - 1].stamp - 0.02) > 1e-6) ++bad_steps;
  }
  EXPECT_EQ(gaps, 0u);
  EXPECT_EQ(bad_steps, 0u);
  // The stamps are the clock: receipt time never lags a state's stamp by much.
  EXPECT_NEAR(samples.back().receipt, samples.back().stamp, 0.5);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "state_rate_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}

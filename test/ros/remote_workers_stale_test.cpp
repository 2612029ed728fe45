// rostest: a remote rollout worker that stalls (SIGSTOP) while it collects is dropped after
// ~worker_timeout and the iteration completes without it; continued (SIGCONT), the slice it
// then sends was collected with an older policy version and is refused (counted on ~status as
// stale_batches); the broadcast that leaves it out makes it join again, and it is used again.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/PolicyBroadcast.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <string>

#include "node_process.h"
#include "rostest_main.h"
#include "trainer_status_recorder.h"
#include "wait_until.h"

namespace fs = std::filesystem;

TEST(RemoteWorkersStale, StalledWorkersLateSliceIsRefusedAndItJoinsAgain) {
  ros::NodeHandle nh;
  TrainerStatusRecorder statuses(nh);
  const fs::path log =
      fs::temp_directory_path() / ("rcbc_remote_stale_" + std::to_string(::getpid()) + ".log");
  NodeProcess worker(packageExecutable("rollout_worker_node"), {"__name:=rollout_worker_0"}, log.string());
  const auto last = [&] { return statuses.all().back(); };
  // Two iterations in a row with the worker's slice (none collected in its place).
  ASSERT_TRUE(statuses.waitFor(
      [](const auto& s) {
        const std::size_t n = s.size();
        return n >= 3 && s[n - 1].remote_workers_joined == 1 &&
               s[n - 1].slices_collected_locally == s[n - 3].slices_collected_locally;
      },
      90))
      << worker.output();
  const rcbc::TrainingStatus before = last();
  // Stopped 0.05 s after a broadcast asked it for a slice: it is collecting (a slice takes 0.3 s
  // or more), so it has a slice of that version to send when it continues.
  std::atomic<bool> asked{false};
  ros::Subscriber policy = nh.subscribe<rcbc::PolicyBroadcast>(
      "/trainer/policy", 10,
      [&](const rcbc::PolicyBroadcast::ConstPtr& b) { asked = asked || !b->workers.empty(); });
  ros::WallDuration(1.0).sleep();  // connected, and the latched broadcast of the running iteration is in
  asked = false;
  ASSERT_TRUE(waitUntil([&] { return asked.load(); }, 30));
  ros::WallDuration(0.05).sleep();
  worker.signalGroup(SIGSTOP);
  ASSERT_TRUE(statuses.waitFor(
      [&](const auto& s) { return s.back().workers_dropped == before.workers_dropped + 1; }, 30));
  EXPECT_EQ(last().slices_collected_locally, before.slices_collected_locally + 1);
  EXPECT_EQ(last().remote_workers_joined, 0u);
  EXPECT_EQ(last().stale_batches, 0u);
  worker.signalGroup(SIGCONT);
  ASSERT_TRUE(statuses.waitFor(
      [&](const auto& s) {
        return s.back().stale_batches >= 1 && s.back().worker_joins == before.worker_joins + 1 &&
               s.back().remote_workers_joined == 1;
      },
      30))
      << "stale " << last().stale_batches << ", joins " << last().worker_joins << "\n"
      << worker.output();
  // Used again: three more iterations and nothing more collected in its place.
  const rcbc::TrainingStatus rejoined = last();
  ASSERT_TRUE(
      statuses.waitFor([&](const auto& s) { return s.back().iteration >= rejoined.iteration + 3; }, 30));
  EXPECT_EQ(last().slices_collected_locally, rejoined.slices_collected_locally);
  EXPECT_EQ(last().workers_dropped, rejoined.workers_dropped);
  worker.signalGroup(SIGINT);
  EXPECT_TRUE(worker.waitExit(10).has_value());
  fs::remove(log);
}

int main(int argc, char** argv) { return runRostests(argc, argv, "remote_workers_stale_test"); }

// rostest: a remote rollout worker that stalls (SIGSTOP) while it collects is dropped after
// ~worker_timeout and the iteration completes without it; continued (SIGCONT), the slice it
// then sends was collected with an older policy version and is refused (counted on ~status as
// stale_batches); the broadcast that leaves it out makes it join again, and it is used again.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/PolicyBroadcast.h>
#include <rcbc/RolloutBatch.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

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
  // How long the worker takes from a broadcast that asks it for a slice to the slice's first
  // batch, as this test sees both: the stop below lands halfway through, so it stops the worker
  // while it collects on a fast machine (a slice in ~0.1 s) and on a slow one alike.
  std::mutex m;
  std::map<std::uint64_t, ros::WallTime> asked_at;
  std::vector<double> slice_s;
  std::atomic<bool> asked{false};
  ros::Subscriber policy = nh.subscribe<rcbc::PolicyBroadcast>(
      "/trainer/policy", 10, [&](const rcbc::PolicyBroadcast::ConstPtr& b) {
        if (b->workers.empty()) return;
        std::lock_guard<std::mutex> lock(m);
        asked_at.emplace(b->version, ros::WallTime::now());
        asked = true;
      });
  ros::Subscriber batches =
      nh.subscribe<rcbc::RolloutBatch>("/trainer/rollout", 1000, [&](const rcbc::RolloutBatch::ConstPtr& b) {
        if (b->begin != b->slice_begin) return;  // its first batch: sent once the slice is collected
        std::lock_guard<std::mutex> lock(m);
        const auto it = asked_at.find(b->version);
        if (it != asked_at.end()) slice_s.push_back((ros::WallTime::now() - it->second).toSec());
      });
  ASSERT_TRUE(waitLocked(m, 60, [&] { return slice_s.size() >= 5; }));
  double half_slice_s = 0;
  {
    std::lock_guard<std::mutex> lock(m);
    std::nth_element(slice_s.begin(), slice_s.begin() + slice_s.size() / 2, slice_s.end());
    half_slice_s = 0.5 * slice_s[slice_s.size() / 2];
  }
  ROS_INFO("a slice takes the worker %.0f ms; stopping it %.0f ms after a broadcast asks for one",
           2e3 * half_slice_s, 1e3 * half_slice_s);
  const rcbc::TrainingStatus before = last();
  asked = false;
  ASSERT_TRUE(waitUntil([&] { return asked.load(); }, 30, 0.001));
  ros::WallDuration(half_slice_s).sleep();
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
      << "stale " << last().stale_batches << ", joins " << last().worker_joins << ", stopped " << half_slice_s
      << " s after the broadcast\n"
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

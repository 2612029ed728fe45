// rostest: trainer_node on TORCS with ~remote_workers 2. Both workers join and their slices are
// used; worker 1, killed with SIGKILL as soon as a policy broadcast asks it for a slice, is
// dropped after ~worker_timeout and the iteration completes with its steps collected by the
// trainer (counted on ~status); training goes on; the worker, started again, joins and collects
// again (later broadcasts list it, no more drops).
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/PolicyBroadcast.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "node_process.h"
#include "rostest_main.h"
#include "trainer_status_recorder.h"
#include "wait_until.h"

namespace fs = std::filesystem;

namespace {

// The workers each PolicyBroadcast on /trainer/policy asked, by version.
class BroadcastRecorder {
 public:
  explicit BroadcastRecorder(ros::NodeHandle& nh)
      : sub_(nh.subscribe("/trainer/policy", 100, &BroadcastRecorder::callback, this)) {}
  std::vector<std::vector<int>> all() {
    std::lock_guard<std::mutex> lock(mutex_);
    return asked_;
  }
  std::function<void(const std::vector<int>&)> on_broadcast;  // runs in the spinner thread

 private:
  void callback(const rcbc::PolicyBroadcast::ConstPtr& msg) {
    std::function<void(const std::vector<int>&)> f;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      asked_.push_back(msg->workers);
      f = on_broadcast;
    }
    if (f) f(msg->workers);
  }
  std::mutex mutex_;
  std::vector<std::vector<int>> asked_;
  ros::Subscriber sub_;
};

bool asks(const std::vector<int>& workers, int k) {
  return std::find(workers.begin(), workers.end(), k) != workers.end();
}

}  // namespace

TEST(RemoteWorkersTorcs, KilledWorkerIsDroppedTrainingGoesOnAndRestartedWorkerIsUsedAgain) {
  ros::NodeHandle nh;
  TrainerStatusRecorder statuses(nh);
  BroadcastRecorder broadcasts(nh);
  const std::string stem =
      (fs::temp_directory_path() / ("rcbc_remote_torcs_" + std::to_string(::getpid()))).string();
  const auto worker = [&](int k, const std::string& run) {
    return std::make_unique<NodeProcess>(
        packageExecutable("rollout_worker_node"),
        std::vector<std::string>{"__name:=rollout_worker_" + std::to_string(k)},
        stem + "_worker" + std::to_string(k) + run + ".log");
  };
  auto w0 = worker(0, "a");
  auto w1 = worker(1, "a");

  // Both joined and two iterations collected with both, none dropped.
  const auto last = [&] { return statuses.all().back(); };
  ASSERT_TRUE(statuses.waitFor(
      [](const auto& s) {
        return s.size() >= 3 && s.back().remote_workers_joined == 2 && s.back().workers_dropped == 0;
      },
      120))
      << w0->output() << w1->output();
  ASSERT_TRUE(waitUntil(
      [&] {
        const auto b = broadcasts.all();
        return b.size() >= 2 && asks(b.back(), 0) && asks(b.back(), 1);
      },
      30));
  const unsigned before_kill = statuses.lastIteration();
  EXPECT_EQ(last().slices_collected_locally, 0u);

  // Kill worker 1 as soon as a broadcast asks it for a slice: it dies mid-iteration.
  std::mutex m;
  bool killed = false;
  broadcasts.on_broadcast = [&](const std::vector<int>& workers) {
    std::lock_guard<std::mutex> lock(m);
    if (!killed && asks(workers, 1)) {
      w1->signalGroup(SIGKILL);
      killed = true;
    }
  };
  ASSERT_TRUE(waitLocked(m, 30, [&] { return killed; }));
  broadcasts.on_broadcast = nullptr;
  ASSERT_TRUE(w1->waitExit(5).has_value());
  // Dropped after ~worker_timeout (5 s), its slice collected here, and training goes on.
  ASSERT_TRUE(statuses.waitFor(
      [&](const auto& s) {
        return s.back().iteration >= before_kill + 3 && s.back().workers_dropped == 1 &&
               s.back().slices_collected_locally >= 1 && s.back().remote_workers_joined == 1;
      },
      60))
      << "last status: iteration " << last().iteration << ", dropped " << last().workers_dropped
      << ", collected locally " << last().slices_collected_locally << ", joined "
      << last().remote_workers_joined;
  EXPECT_TRUE(w0->running()) << w0->output();

  // Started again: it joins, the next broadcasts ask it, and nothing more is dropped.
  auto w1b = worker(1, "b");
  ASSERT_TRUE(statuses.waitFor([](const auto& s) { return s.back().remote_workers_joined == 2; }, 60))
      << w1b->output();
  const std::size_t seen = broadcasts.all().size();
  ASSERT_TRUE(waitUntil(
      [&] {
        const auto b = broadcasts.all();
        return b.size() >= seen + 3 && asks(b.back(), 1) && asks(b[b.size() - 2], 1);
      },
      60))
      << w1b->output();
  const unsigned locally = last().slices_collected_locally;
  const unsigned at = last().iteration;
  ASSERT_TRUE(statuses.waitFor([&](const auto& s) { return s.back().iteration >= at + 2; }, 60));
  EXPECT_EQ(last().workers_dropped, 1u);
  EXPECT_EQ(last().slices_collected_locally, locally) << "the restarted worker's slices were not used";
  EXPECT_GE(last().worker_joins, 3u);
  EXPECT_EQ(last().stale_batches, 0u);
  w0->signalGroup(SIGINT);
  w1b->signalGroup(SIGINT);
  EXPECT_TRUE(w0->waitExit(10).has_value());
  EXPECT_TRUE(w1b->waitExit(10).has_value());
  for (const char* run : {"0a", "1a", "1b"}) fs::remove(stem + "_worker" + run + ".log");
}

int main(int argc, char** argv) { return runRostests(argc, argv, "remote_workers_torcs_test"); }

// rostest: with the worker count fixed (3 slots), trainer_node with 2 remote rollout workers
// (train_distributed.launch, worker processes on localhost) trains exactly the run of trainer_node
// with 3 threaded envs (train.launch): every tensor of the final checkpoints (policy, normaliser,
// Adam moments, multiplier, reward normaliser) is the same bit for bit, and so are the CSV's
// learning columns.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "node_process.h"
#include "rcbc/nn/checkpoint.h"
#include "rostest_main.h"

namespace fs = std::filesystem;

namespace {

std::vector<std::string> launchArgs(const std::string& launch_file, const std::string& name,
                                    const fs::path& out, const std::vector<std::string>& extra) {
  std::vector<std::string> args{"rcbc",          launch_file,     "config:=inverted_pendulum",
                                "name:=" + name, "iterations:=3", "checkpoint_every:=0",
                                "run_name:=run", "seed:=7",       "output:=" + out.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// The CSV without the timing columns (they differ between any two runs).
std::vector<std::vector<std::string>> learningColumns(const fs::path& csv) {
  std::ifstream in(csv);
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> header;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (header.empty()) {
      header = cells;
      continue;
    }
    std::vector<std::string> kept;
    for (std::size_t i = 0; i < cells.size() && i < header.size(); ++i) {
      const std::string& h = header[i];
      if (h.find("seconds") == std::string::npos && h.find("per_second") == std::string::npos)
        kept.push_back(cells[i]);
    }
    rows.push_back(kept);
  }
  return rows;
}

}  // namespace

TEST(RemoteWorkers, RunIsBitIdenticalToThreadedRunWithAsManyWorkers) {
  const fs::path dir = fs::temp_directory_path() / ("rcbc_remote_identical_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // One after the other: the remote run's workers must not see the other trainer.
  const ProcessOutcome remote =
      runToEnd("roslaunch",
               launchArgs("train_distributed.launch", "trainer_remote", dir / "remote",
                          {"num_workers:=1", "remote_workers:=2", "worker_timeout:=60"}),
               (dir / "remote.log").string(), 150);
  ASSERT_EQ(remote.code, 0) << remote.output;
  const ProcessOutcome threaded = runToEnd(
      "roslaunch", launchArgs("train.launch", "trainer_threaded", dir / "threaded", {"num_workers:=3"}),
      (dir / "threaded.log").string(), 60);
  ASSERT_EQ(threaded.code, 0) << threaded.output;
  // The workers did collect (their slices were not all made up for by the trainer).
  EXPECT_NE(remote.output.find("rollout worker 0 joined"), std::string::npos) << remote.output;
  EXPECT_NE(remote.output.find("rollout worker 1 joined"), std::string::npos) << remote.output;
  EXPECT_EQ(remote.output.find("dropped"), std::string::npos) << remote.output;

  const auto a = rcbc::nn::Checkpoint::load((dir / "remote" / "run.ckpt").string());
  const auto b = rcbc::nn::Checkpoint::load((dir / "threaded" / "run.ckpt").string());
  EXPECT_EQ(a.meta("iteration"), "3");
  ASSERT_EQ(a.tensors().size(), b.tensors().size());
  for (const auto& [name, t] : a.tensors()) {
    ASSERT_TRUE(b.hasTensor(name)) << name;
    const auto& u = b.tensor(name);
    ASSERT_EQ(t.data.size(), u.data.size()) << name;
    EXPECT_EQ(std::memcmp(t.data.data(), u.data.data(), t.data.size() * sizeof(double)), 0)
        << "tensor " << name << " differs";
  }
  const auto rows_a = learningColumns(dir / "remote" / "run.csv");
  const auto rows_b = learningColumns(dir / "threaded" / "run.csv");
  ASSERT_EQ(rows_a.size(), 3u);
  EXPECT_EQ(rows_a, rows_b);
  fs::remove_all(dir);
}

int main(int argc, char** argv) { return runRostests(argc, argv, "remote_workers_identical_test"); }

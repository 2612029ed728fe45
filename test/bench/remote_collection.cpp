// Remote collection (trainer_node's ~remote_workers): env steps per second with 1, 2 and 4
// rollout_worker_node processes against the threaded collectors with as many workers, and the
// bytes on the wire per env step, in one run on this machine.
//
//   remote_collection [iterations = 4] [env = both | inverted_pendulum | torcs]
//
// Every run has the trainer's own env (slot 0) plus W workers: W threads (threaded) or W
// rollout_worker_node processes on loopback (remote), so both have 1 + W slots, as the bit-identity
// of the two needs. The program starts what it needs and stops it again: a private rosmaster on
// the first free port of 11411..11420 and the worker processes (the executable next to this one);
// TORCS envs (each its own TORCS in console mode) use ports 5101.. . Trainer: PPO, 64-64 tanh,
// 32768 (InvertedPendulum) or 4096 (TORCS) steps per iteration, one epoch (the collection is measured, not
// the update); one warm-up iteration (TORCS start-up, joins) is not timed. Prints per env and W: collection
// steps/s (IterationStats::collect_seconds), the update's seconds per iteration, the remote/threaded ratio,
// the PolicyBroadcast size, and bytes per remote env step (RolloutBatch bytes received plus the broadcast
// once per worker, over the steps the workers collected). The machine is shared: the load average is printed
// before and after.
#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <ros/ros.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "rcbc/common/loopback_port.h"
#include "rcbc/envs/env_factory.h"
#include "rcbc/rl/trainer.h"
#include "rcbc/rl/trainer_options.h"
#include "rcbc/ros/remote_rollout_workers.h"
#include "rcbc/ros/rollout_messages.h"

namespace fs = std::filesystem;

namespace {

// Per env: cheap MuJoCo steps need long iterations to time anything.
int stepsPerIteration(const std::string& env) { return env == "torcs" ? 4096 : 32768; }
constexpr int kTorcsBasePort = 5101;

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

pid_t spawn(const std::vector<std::string>& cmd, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    for (const auto& a : cmd) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

void stop(pid_t pid) {
  ::kill(-pid, SIGINT);
  for (int i = 0; i < 100; ++i) {
    if (::waitpid(pid, nullptr, WNOHANG) == pid) return;
    ::usleep(50000);
  }
  ::kill(-pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
}

rcbc::rl::TrainerConfig config(const std::string& env) {
  rcbc::rl::TrainerConfig c;
  for (const auto& [k, v] :
       std::vector<std::pair<std::string, std::string>>{{"algorithm", "ppo"},
                                                        {"seed", "1"},
                                                        {"policy.hidden_sizes", "64,64"},
                                                        {"ppo.minibatch_size", "256"},
                                                        {"ppo.epochs", "1"},
                                                        {"ppo.normalize_rewards", "true"}})
    rcbc::rl::setTrainerOption(c, k, v);
  c.ppo.steps_per_iteration = stepsPerIteration(env);
  return c;
}

rcbc::envs::EnvOptions envOptions(const std::string& env, int slot) {
  if (env != "torcs") return {};
  return {{"track", "g-track-1"},
          {"max_laps", "0"},
          {"max_steps", "4000"},
          {"port", std::to_string(kTorcsBasePort + slot)}};
}

struct Figures {
  double collect_rate = 0, update_seconds = 0, broadcast_bytes = 0, bytes_per_step = 0;
  long long collected_locally = 0;
};

Figures timeIterations(rcbc::rl::Trainer& trainer, int iterations, rcbc_ros::RemoteRolloutWorkers* remote,
                       int workers) {
  trainer.iterate();  // warm-up: TORCS start-up, first broadcast
  const rcbc_ros::RemoteWorkersCounts before = remote ? remote->counts() : rcbc_ros::RemoteWorkersCounts{};
  const long long local_before = trainer.slicesCollectedLocally();
  double collect = 0, update = 0;
  for (int i = 0; i < iterations; ++i) {
    const auto s = trainer.iterate();
    collect += s.collect_seconds;
    update += s.update_seconds;
  }
  Figures f;
  const int steps = trainer.config().ppo.steps_per_iteration;
  f.collect_rate = iterations * steps / collect;
  f.update_seconds = update / iterations;
  f.collected_locally = trainer.slicesCollectedLocally() - local_before;
  if (remote) {
    const rcbc_ros::RemoteWorkersCounts after = remote->counts();
    f.broadcast_bytes = static_cast<double>(after.bytes_sent - before.bytes_sent) / iterations;
    const double remote_steps = static_cast<double>(iterations) * steps * workers / (workers + 1);
    f.bytes_per_step = (static_cast<double>(after.bytes_received - before.bytes_received) +
                        f.broadcast_bytes * iterations * workers) /
                       remote_steps;
  }
  return f;
}

Figures threaded(const std::string& env, int workers, int iterations) {
  std::vector<std::unique_ptr<rcbc::envs::Env>> owned;
  std::vector<rcbc::envs::Env*> envs;
  for (int i = 0; i <= workers; ++i) {
    owned.push_back(rcbc::envs::makeEnv(env, envOptions(env, i), RCBC_SOURCE_DIR));
    envs.push_back(owned.back().get());
  }
  rcbc::rl::Trainer trainer(envs, config(env));
  return timeIterations(trainer, iterations, nullptr, workers);
}

Figures remote(const std::string& env, int workers, int iterations, const fs::path& dir) {
  const fs::path worker_exe = fs::read_symlink("/proc/self/exe").parent_path() / "rollout_worker_node";
  std::vector<pid_t> pids;
  for (int k = 0; k < workers; ++k) {
    std::vector<std::string> cmd{worker_exe.string(),
                                 "__name:=bench_worker_" + std::to_string(k),
                                 "_index:=" + std::to_string(k),
                                 "_env:=" + env,
                                 "_trainer_name:=" + ros::this_node::getName(),
                                 "_package_dir:=" + std::string(RCBC_SOURCE_DIR)};
    for (const auto& [key, value] : envOptions(env, 1 + k))
      cmd.push_back("_env_options/" + key + ":=" + value);
    pids.push_back(spawn(cmd, (dir / ("worker_" + std::to_string(k) + ".log")).string()));
  }
  auto env0 = rcbc::envs::makeEnv(env, envOptions(env, 0), RCBC_SOURCE_DIR);
  const rcbc::rl::TrainerConfig cfg = config(env);
  Figures f;
  {
    ros::NodeHandle private_nh("~");
    rcbc_ros::RemoteRolloutWorkers remote_workers(
        private_nh, rcbc_ros::remoteWorkersOptions(cfg, *env0, 1, workers, 120));
    rcbc::rl::Trainer trainer({env0.get()}, cfg, nullptr, &remote_workers);
    remote_workers.setPolicyLayout(trainer.policy());
    if (remote_workers.waitForJoins(60) < workers)
      std::fprintf(stderr, "remote_collection: not every worker joined\n");
    f = timeIterations(trainer, iterations, &remote_workers, workers);
  }
  for (pid_t p : pids) stop(p);
  return f;
}

// CPU cost of one TORCS-sized remote step (29 observations, 3 actions) on each side, outside
// the transport: the worker's batching and serialization, the trainer's deserialization and
// reassembly (in its one spinner thread). Best of 5 rounds of a 4096-step slice.
void wireCosts(double& worker_us, double& trainer_us) {
  constexpr int kSteps = 4096;
  rcbc::rl::RolloutSlice slice;
  slice.reset(0, kSteps, 29, 3, 29, 1, false);
  slice.steps.inputs.setRandom();
  slice.observations.setRandom();
  slice.observed = kSteps;
  using Clock = std::chrono::steady_clock;
  worker_us = trainer_us = 1e300;
  for (int round = 0; round < 5; ++round) {
    const auto t0 = Clock::now();
    std::vector<ros::SerializedMessage> wire;
    for (const rcbc::RolloutBatch& b : rcbc_ros::sliceBatches(slice, 1024))
      wire.push_back(ros::serialization::serializeMessage(b));
    const auto t1 = Clock::now();
    rcbc_ros::SliceAssembly assembly(0, kSteps, 29, 3, 29, 1);
    for (const ros::SerializedMessage& m : wire) {
      rcbc::RolloutBatch b;
      ros::serialization::deserializeMessage(m, b);
      assembly.add(b);
    }
    const auto t2 = Clock::now();
    worker_us = std::min(worker_us, std::chrono::duration<double, std::micro>(t1 - t0).count() / kSteps);
    trainer_us = std::min(trainer_us, std::chrono::duration<double, std::micro>(t2 - t1).count() / kSteps);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int iterations = argc > 1 ? std::stoi(argv[1]) : 4;
  const std::string which = argc > 2 ? argv[2] : "both";
  // A private master on 11411..11420, so the benchmark never meets another roscore.
  int port = 0;
  for (int p = 11411; p <= 11420 && port == 0; ++p)
    if (rcbc::loopbackPortFree(p, SOCK_STREAM)) port = p;
  if (port == 0) {
    std::fprintf(stderr, "remote_collection: no free port in 11411..11420 for the ROS master\n");
    return 1;
  }
  const std::string uri = "http://127.0.0.1:" + std::to_string(port);
  ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
  ::setenv("ROS_IP", "127.0.0.1", 1);
  ::unsetenv("ROS_HOSTNAME");
  const fs::path dir = fs::temp_directory_path() / ("remote_collection_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const pid_t master =
      spawn({"rosmaster", "--core", "-p", std::to_string(port)}, (dir / "rosmaster.log").string());
  ros::init(argc, argv, "remote_bench_trainer", ros::init_options::NoSigintHandler);
  for (int i = 0; i < 200 && !ros::master::check(); ++i) ::usleep(50000);
  if (!ros::master::check()) {
    std::fprintf(stderr, "remote_collection: the ROS master did not come up (%s)\n",
                 (dir / "rosmaster.log").c_str());
    stop(master);
    return 1;
  }
  ros::AsyncSpinner spinner(1);
  spinner.start();
  std::printf(
      "remote_collection: %d timed iterations of %d (inverted_pendulum) or %d (torcs) steps, PPO 64-64, 1 "
      "epoch; "
      "load %s\n",
      iterations, stepsPerIteration("inverted_pendulum"), stepsPerIteration("torcs"), loadAverage().c_str());
  std::printf("%-18s %3s %6s | %15s %15s %7s | %10s %10s | %12s %13s\n", "env", "W", "slots", "threaded st/s",
              "remote st/s", "ratio", "upd s (t)", "upd s (r)", "bcast bytes", "bytes/r-step");
  std::vector<std::string> envs;
  if (which == "both" || which == "inverted_pendulum") envs.push_back("inverted_pendulum");
  if (which == "both" || which == "torcs") envs.push_back("torcs");
  for (const std::string& env : envs) {
    for (int workers : {1, 2, 4}) {
      const Figures t = threaded(env, workers, iterations);
      const Figures r = remote(env, workers, iterations, dir);
      std::printf("%-18s %3d %6d | %15.0f %15.0f %7.2f | %10.3f %10.3f | %12.0f %13.1f%s\n", env.c_str(),
                  workers, workers + 1, t.collect_rate, r.collect_rate, r.collect_rate / t.collect_rate,
                  t.update_seconds, r.update_seconds, r.broadcast_bytes, r.bytes_per_step,
                  r.collected_locally ? "  (some slices collected locally!)" : "");
      std::fflush(stdout);
    }
  }
  double worker_us = 0, trainer_us = 0;
  wireCosts(worker_us, trainer_us);
  std::printf(
      "per TORCS-sized remote step, CPU outside the transport: worker (batch + serialize) %.3f us, trainer "
      "(deserialize + reassemble, its one spinner thread) %.3f us\n",
      worker_us, trainer_us);
  std::printf("load after: %s\n", loadAverage().c_str());
  spinner.stop();
  ros::shutdown();
  stop(master);
  fs::remove_all(dir);
  return 0;
}

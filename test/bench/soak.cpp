// Soak run: many short TORCS episodes through the trainer (RCBC on TorcsEnv, TORCS in console
// mode, synchronous), with a `meta 1` restart for every episode and a kill -9 of torcs-bin
// every `kill_every` episodes (TorcsEnv then ends the episode and relaunches TORCS, as it does
// in trainer_node). Checks at the end and prints the figures:
//   - resident memory of this process at the end within 10 % of its value after episode 50;
//   - no hang (a watchdog aborts when no step completes for 60 s);
//   - no leaked processes (exactly one torcs-bin child while the env lives, none after), file
//     descriptors (same count at the end as after episode 50) or UDP ports (the base port is
//     free again after the env is gone), and the run dir removed.
// Not a test (not in CI): a benchmark program, built with the others.
//
//   soak [episodes = 1000] [steps per episode = 300] [kill_every = 25] [base_port = 3390]
//
// Exit status 0 when every check holds, 1 otherwise.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "proc_scan.h"
#include "rcbc/common/loopback_port.h"
#include "rcbc/data/demonstration_dataset.h"
#include "rcbc/envs/torcs_env.h"
#include "rcbc/rl/trainer.h"

using Clock = std::chrono::steady_clock;

namespace {

std::atomic<long long> g_steps{0};

// Counts episodes, samples memory after episode 50, and kills torcs-bin mid-episode every
// kill_every episodes.
class SoakEnv : public rcbc::envs::Env {
 public:
  SoakEnv(rcbc::envs::TorcsEnv& env, int kill_every, int kill_step)
      : env_(env), kill_every_(kill_every), kill_step_(kill_step) {}
  rcbc::envs::Space observationSpace() const override { return env_.observationSpace(); }
  rcbc::envs::Space actionSpace() const override { return env_.actionSpace(); }
  std::vector<std::string> metricNames() const override { return env_.metricNames(); }
  void reset(rcbc::Rng& rng, rcbc::envs::Step& step) override {
    const auto t0 = Clock::now();
    if (episodes_ == 50) {
      rss_at_50_kb = statusKb("self", "VmRSS");
      fds_at_50 = countFds("self");
    }
    env_.reset(rng, step);
    ++episodes_;
    max_reset_s = std::max(max_reset_s, std::chrono::duration<double>(Clock::now() - t0).count());
    step_in_episode_ = 0;
  }
  void step(const Eigen::VectorXd& action, rcbc::envs::Step& step) override {
    if (kill_every_ > 0 && episodes_ % kill_every_ == 0 && ++step_in_episode_ == kill_step_) {
      ::kill(env_.launcher()->pid(), SIGKILL);
      ++kills;
    }
    env_.step(action, step);
    ++g_steps;
  }
  std::string name() const override { return env_.name(); }
  int episodes() const { return episodes_; }

  long rss_at_50_kb = -1;
  int fds_at_50 = -1;
  int kills = 0;
  double max_reset_s = 0.0;

 private:
  rcbc::envs::TorcsEnv& env_;
  int kill_every_, kill_step_;
  int episodes_ = 0;
  int step_in_episode_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const int episodes = argc > 1 ? std::atoi(argv[1]) : 1000;
  const int steps = argc > 2 ? std::atoi(argv[2]) : 300;
  const int kill_every = argc > 3 ? std::atoi(argv[3]) : 25;
  const int base_port = argc > 4 ? std::atoi(argv[4]) : 3390;
  if (episodes < 60 || steps < 20 || kill_every < 0 || base_port < 1024) {
    std::fprintf(stderr,
                 "usage: soak [episodes >= 60] [steps per episode >= 20] [kill_every >= 0] [base_port]\n");
    return 2;
  }
  std::printf("soak: %d episodes of up to %d steps, kill -9 of torcs-bin every %d episodes, base port %d\n",
              episodes, steps, kill_every, base_port);
  std::fflush(stdout);

  // A hang is a failure: no step for 60 s ends the run.
  std::atomic<bool> finished{false};
  std::thread watchdog([&] {
    long long last = -1;
    auto since = Clock::now();
    while (!finished) {
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      const long long now = g_steps;
      if (now != last) {
        last = now;
        since = Clock::now();
      } else if (Clock::now() - since > std::chrono::seconds(60)) {
        std::fprintf(stderr, "soak: HANG: no step for 60 s after %lld steps\n", now);
        std::_Exit(3);
      }
    }
  });

  const auto t0 = Clock::now();
  bool ok = true;
  std::string run_dir;
  std::vector<pid_t> seen_pids;
  long rss_end_kb = 0, rss_50_kb = 0, torcs_rss_kb = 0;
  int fds_50 = 0, fds_end = 0, children_running = 0, failures = 0, relaunches = 0, done_episodes = 0,
      kills = 0;
  long long lost = 0, env_steps = 0;
  double max_reset_s = 0.0;
  const int fds_before = countFds("self");
  {
    rcbc::envs::TorcsEnvConfig config;
    rcbc::torcs::TorcsLaunchOptions launch;
    launch.base_port = base_port;
    launch.laps = 1000;  // never the race end: every episode is a meta 1 restart or a relaunch
    config.launch = launch;
    config.max_steps = steps;
    config.max_laps = 0;
    rcbc::envs::TorcsEnv torcs(config);
    run_dir = torcs.launcher()->runDir();
    SoakEnv env(torcs, kill_every, steps / 2);

    rcbc::data::DemonstrationDataset demos(rcbc::envs::kTorcsObservationSize, rcbc::envs::kTorcsActionSize);
    for (int i = 0; i < 500; ++i) {
      Eigen::VectorXd obs = Eigen::VectorXd::Zero(rcbc::envs::kTorcsObservationSize);
      obs.segment(1, 19).setConstant(0.25);
      obs[21] = 0.0005 * i;
      demos.add(obs, Eigen::Vector3d(0.0, 0.6, 0.0), 0.0, i % 100 == 99);
    }
    rcbc::rl::TrainerConfig tc;
    tc.algorithm = "rcbc";
    tc.seed = 7;
    tc.ppo.steps_per_iteration = 2048;
    tc.ppo.epochs = 2;
    tc.rcbc.r_max = 5000.0;
    rcbc::rl::Trainer trainer(env, tc, &demos);
    while (env.episodes() < episodes) {
      const rcbc::rl::IterationStats s = trainer.iterate();
      if (s.iteration % 10 == 0)
        std::printf(
            "  it %d: %d episodes, %lld steps, RSS %ld kB, %d fds, %zu torcs-bin, %d relaunches, %.0f s\n",
            s.iteration, env.episodes(), s.env_steps, statusKb("self", "VmRSS"), countFds("self"),
            childrenNamed("torcs-bin", ::getpid()).size(), torcs.relaunches(),
            std::chrono::duration<double>(Clock::now() - t0).count());
      std::fflush(stdout);
    }
    rss_end_kb = statusKb("self", "VmRSS");
    rss_50_kb = env.rss_at_50_kb;
    fds_50 = env.fds_at_50;
    fds_end = countFds("self");
    const auto children = childrenNamed("torcs-bin", ::getpid());
    children_running = static_cast<int>(children.size());
    if (!children.empty()) torcs_rss_kb = statusKb(std::to_string(children[0]), "VmRSS");
    failures = torcs.serverFailures();
    lost = torcs.lostSteps();
    relaunches = torcs.relaunches();
    done_episodes = env.episodes();
    kills = env.kills;
    env_steps = trainer.envSteps();
    max_reset_s = env.max_reset_s;
  }
  finished = true;
  watchdog.join();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const int children_after = static_cast<int>(childrenNamed("torcs-bin", ::getpid()).size());
  const bool port_free = rcbc::loopbackPortFree(base_port, SOCK_DGRAM);
  const bool dir_gone = !std::filesystem::exists(run_dir);
  const int fds_after = countFds("self");
  const double growth = rss_50_kb > 0 ? 100.0 * (rss_end_kb - rss_50_kb) / rss_50_kb : 0.0;

  std::printf("episodes %d, env steps %lld, wall %.1f s (%.0f steps/s, %.1f episodes/s)\n", done_episodes,
              env_steps, wall, env_steps / wall, done_episodes / wall);
  std::printf(
      "kill -9 of torcs-bin: %d; server failures seen by TorcsEnv: %d; relaunches: %d; lost steps: %lld; "
      "slowest reset (incl. relaunch): %.2f s\n",
      kills, failures, relaunches, lost, max_reset_s);
  std::printf(
      "resident memory: %ld kB after episode 50, %ld kB at the end (%+.1f %%); torcs-bin at the end %ld kB\n",
      rss_50_kb, rss_end_kb, growth, torcs_rss_kb);
  std::printf("file descriptors: %d before, %d after episode 50, %d at the end, %d after the env\n",
              fds_before, fds_50, fds_end, fds_after);
  std::printf(
      "torcs-bin children: %d while the env lives, %d after; UDP port %d free after: %s; run dir removed: "
      "%s\n",
      children_running, children_after, base_port, port_free ? "yes" : "no", dir_gone ? "yes" : "no");
  auto check = [&](bool holds, const char* what) {
    std::printf("  %s: %s\n", holds ? "ok  " : "FAIL", what);
    ok = ok && holds;
  };
  check(done_episodes >= episodes, "all episodes ran");
  check(rss_50_kb > 0 && growth <= 10.0,
        "resident memory at the end within 10 % of the value after episode 50");
  check(failures == kills && relaunches == kills, "every kill noticed and relaunched");
  check(fds_end == fds_50 && fds_after <= fds_before, "no file descriptor leaked");
  check(children_running == 1 && children_after == 0, "one torcs-bin while running, none after");
  check(port_free, "UDP port free after the env");
  check(dir_gone, "run dir removed");
  std::printf("soak: %s\n", ok ? "PASSED" : "FAILED");
  return ok ? 0 : 1;
}

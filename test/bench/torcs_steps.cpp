// Control steps per second against real TORCS 1.3.7 (console mode, synchronous: TORCS waits
// for every action) through ScrClient, and through TorcsEnv (observation, reward, gears on
// top). One step = one SCR state received + one action sent = 20 ms of simulated time.
// Each instance's torcs-bin and its client thread run on one CPU (--no-pin: anywhere): the
// step is a ping-pong of two processes, and on this 2-vCPU VM a wake-up across CPUs (an idle
// vCPU woken by an IPI) costs about 4x the CPU time per step of a hand-over on one CPU. Left to
// the kernel, a run keeps whichever placement it started with, hence the two clusters of
// steps/s between runs (measured: forced apart 3,450-4,040 steps/s, 60 + 72 us CPU per step;
// on one CPU 12,700-16,100, 15 + 28 us, on the same busy machine).
// Target: >= 20,000 synchronous steps/s per TORCS instance (400x real time) on an idle machine.
//
//   torcs_steps [steps per instance = 30000] [instances = 1] [--runs N] [--no-env] [--no-pin]
//
// Prints wall-clock steps/s, and CPU time per step of this process and of torcs-bin (from
// /proc), since the machine is shared and wall-clock figures move with its load.
#include <CLI/CLI.hpp>

#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "rcbc/envs/torcs_env.h"
#include "rcbc/torcs/scr_client.h"
#include "rcbc/torcs/torcs_launcher.h"

using namespace rcbc::torcs;
using Clock = std::chrono::steady_clock;

namespace {

// utime + stime of a process in seconds (fields 14 and 15 of /proc/<pid>/stat).
double processCpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t close = text.rfind(')');
  if (close == std::string::npos) return 0.0;
  std::istringstream rest(text.substr(close + 2));
  std::string field;
  double ticks = 0.0;
  for (int i = 3; i <= 15 && rest >> field; ++i)
    if (i == 14 || i == 15) ticks += std::stod(field);
  return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

double threadCpuSeconds() {
  rusage u{};
  ::getrusage(RUSAGE_THREAD, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

ScrAction followAxis(const ScrState& s) {
  ScrAction a;
  a.steering = std::clamp((s.angle_rad - 0.5 * s.track_position) / kScrSteerFullLockRad, -1.0, 1.0);
  a.throttle = s.speed_x_mps < 25.0 ? 1.0 : 0.0;
  a.gear = rcbc::torcs::Gearbox::shiftPoint(s.gear, s.engine_rpm);
  return a;
}

// cpu >= 0: torcs-bin and the calling (client) thread both run on that CPU only.
TorcsLaunchOptions launchOptions(int port, int cpu) {
  if (cpu >= 0) pinCallingThreadToCpu(cpu);
  TorcsLaunchOptions o;
  o.cpu = cpu;
  o.base_port = port;
  o.laps = 1000;  // never ends during the benchmark
  o.synchronous = true;
  return o;
}

ScrClientConfig clientConfig(int port) {
  ScrClientConfig c;
  c.port = port;
  c.handshake_timeout_s = 30.0;
  c.init_retry_interval_s = 0.2;
  c.receive_timeout_s = 10.0;
  return c;
}

struct Result {
  long steps = 0;
  double wall_s = 0, client_cpu_s = 0, torcs_cpu_s = 0;
  std::uint64_t timeouts = 0, parse_errors = 0, stale = 0, restarts = 0;
};

// Bare ScrClient loop.
Result runClient(int port, long steps, int cpu) {
  TorcsLauncher launcher(launchOptions(port, cpu));
  launcher.start();
  ScrClient client(clientConfig(port));
  client.connect();
  ScrState s;
  Result r;
  if (client.receive(s) != ScrClient::Event::State) throw std::runtime_error("no first state");
  for (int i = 0; i < 200; ++i) {  // warm-up: TORCS's first ticks load and settle
    client.sendAction(followAxis(s));
    client.receive(s);
  }
  const double torcs0 = processCpuSeconds(launcher.pid());
  const double cpu0 = threadCpuSeconds();
  const auto t0 = Clock::now();
  for (long i = 0; i < steps; ++i) {
    client.sendAction(followAxis(s));
    const auto ev = client.receive(s);
    if (ev != ScrClient::Event::State) throw std::runtime_error(std::string("unexpected ") + toString(ev));
    if (std::fabs(s.track_position) > 1.0) {  // off track: restart from the grid
      if (!client.requestRestart(10.0)) throw std::runtime_error("restart not confirmed");
      client.connect();
      client.receive(s);
      ++r.restarts;
    }
  }
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.client_cpu_s = threadCpuSeconds() - cpu0;
  r.torcs_cpu_s = processCpuSeconds(launcher.pid()) - torcs0;
  r.steps = steps;
  r.timeouts = client.stats().timeouts;
  r.parse_errors = client.stats().parse_errors;
  r.stale = client.stats().stale_drops;
  return r;
}

// The same through TorcsEnv (caller-owned Step, no allocation per step).
Result runEnv(int port, long steps, int cpu) {
  TorcsLauncher launcher(launchOptions(port, cpu));
  launcher.start();
  rcbc::envs::TorcsEnvConfig config;
  config.client = clientConfig(port);
  config.max_laps = 0;
  config.max_steps = 0;
  config.relaunch = [&] { launcher.relaunch(); };
  rcbc::envs::TorcsEnv env(config);
  rcbc::Rng rng(1);
  rcbc::envs::Step step;
  env.reset(rng, step);
  Eigen::VectorXd action(3);
  Result r;
  auto act = [&] {
    const ScrAction a = followAxis(env.state());
    action << a.steering, a.throttle, a.brake;
    env.step(action, step);
    if (step.done()) {
      env.reset(rng, step);
      ++r.restarts;
    }
  };
  for (int i = 0; i < 200; ++i) act();
  r.restarts = 0;
  const double torcs0 = processCpuSeconds(launcher.pid());
  const double cpu0 = threadCpuSeconds();
  const auto t0 = Clock::now();
  for (long i = 0; i < steps; ++i) act();
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.client_cpu_s = threadCpuSeconds() - cpu0;
  r.torcs_cpu_s = processCpuSeconds(launcher.pid()) - torcs0;
  r.steps = steps;
  r.timeouts = env.client().stats().timeouts;
  r.parse_errors = env.client().stats().parse_errors;
  r.stale = env.client().stats().stale_drops;
  return r;
}

// Steps per second per instance of one run (the slowest instance's wall time).
double stepsPerInstance(const std::vector<Result>& results) {
  long steps = 0;
  double wall = 0;
  for (const Result& r : results) {
    steps += r.steps;
    wall = std::max(wall, r.wall_s);
  }
  return steps / wall / static_cast<double>(results.size());
}

void print(const char* what, int instances, const std::vector<Result>& results) {
  long steps = 0;
  double wall = 0, client = 0, torcs = 0;
  std::uint64_t timeouts = 0, errors = 0, stale = 0, restarts = 0;
  for (const Result& r : results) {
    steps += r.steps;
    wall = std::max(wall, r.wall_s);
    client += r.client_cpu_s;
    torcs += r.torcs_cpu_s;
    timeouts += r.timeouts;
    errors += r.parse_errors;
    stale += r.stale;
    restarts += r.restarts;
  }
  std::printf(
      "%-10s %d instance(s): %ld steps in %.3f s = %.0f steps/s total, %.0f steps/s per instance "
      "(%.0fx real time); CPU per step: client %.1f us, torcs-bin %.1f us; timeouts %llu, parse errors "
      "%llu, stale %llu, restarts %llu\n",
      what, instances, steps, wall, steps / wall, steps / wall / instances, steps / wall * 0.02,
      1e6 * client / steps, 1e6 * torcs / steps, static_cast<unsigned long long>(timeouts),
      static_cast<unsigned long long>(errors), static_cast<unsigned long long>(stale),
      static_cast<unsigned long long>(restarts));
}

template <typename Run>
std::vector<Result> parallel(int instances, long steps, int port0, bool pin, Run run) {
  const int cpus = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // Instance 0 on the CPU the kernel runs us on now (the one it found free), the others next.
  const int first_cpu = std::max(::sched_getcpu(), 0);
  std::vector<Result> results(instances);
  std::vector<std::thread> threads;
  std::atomic<bool> failed{false};
  for (int k = 0; k < instances; ++k)
    threads.emplace_back([&, k] {
      try {
        results[k] = run(port0 + 10 * k, steps, pin ? (first_cpu + k) % cpus : -1);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "instance %d: %s\n", k, e.what());
        failed = true;
      }
    });
  for (auto& t : threads) t.join();
  if (failed) std::exit(1);
  return results;
}

}  // namespace

int main(int argc, char** argv) {
  long steps = 30000;
  int instances = 1, runs = 1;
  bool env = true, pin = true;
  CLI::App app{
      "Synchronous SCR steps per second against real TORCS 1.3.7 (console mode), through ScrClient "
      "and through TorcsEnv; every run is printed",
      "torcs_steps"};
  app.add_option("steps", steps, "steps per instance and run")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("instances", instances, "TORCS instances side by side")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--runs", runs, "repeat the measurement this many times (fresh TORCS each time)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_flag("!--no-env", env, "measure only the bare ScrClient loop");
  app.add_flag(
      "!--no-pin", pin,
      "let the kernel place torcs-bin and its client (default: instance k and its client thread on one "
      "CPU, instance 0 on the CPU the benchmark started on, the next ones on the following CPUs)");
  CLI11_PARSE(app, argc, argv);
  const int port0 = 21000 + static_cast<int>(::getpid() % 1000) * 10;
  std::printf("TORCS 1.3.7 console mode, synchronous, g-track-1, car1-trb1, %u CPU cores%s\n",
              std::thread::hardware_concurrency(), pin ? ", each instance pinned to one CPU" : "");
  std::vector<double> per_instance;
  try {
    for (int run = 1; run <= runs; ++run) {
      if (runs > 1) std::printf("run %d of %d\n", run, runs);
      const std::vector<Result> results = parallel(instances, steps, port0, pin, runClient);
      print("ScrClient", instances, results);
      per_instance.push_back(stepsPerInstance(results));
      if (env) print("TorcsEnv", instances, parallel(instances, steps, port0 + 5000, pin, runEnv));
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "torcs_steps: %s\n", e.what());
    return 1;
  }
  if (runs > 1) {
    const auto [lo, hi] = std::minmax_element(per_instance.begin(), per_instance.end());
    std::printf("ScrClient steps/s per instance over %d runs: min %.0f, max %.0f:", runs, *lo, *hi);
    for (double x : per_instance) std::printf(" %.0f", x);
    std::printf("\n");
  }
  return 0;
}

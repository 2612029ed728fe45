// Latency of the driving loop's ROS leg: vehicle/state published -> vehicle/command received,
// one message in flight at a time (as the bridge's synchronous mode runs it), on two paths:
//   node:    through a real ROS master on loopback and the real policy_node (TCP);
//   nodelet: rcbc/PolicyNodelet loaded into this process (nodelet::Loader), states and commands
//            handed over as shared pointers (no socket, no serialization), as
//            drive.launch nodelet:=true runs the bridge and the policy;
// and the policy's inference time per call.
//
//   rosrun rcbc policy_latency [--messages N] [--policy CKPT] [--no-nodelay] [--answer-spin US]
//
// The program starts what it needs and stops it again: its own rosmaster (`rosmaster --core`
// on a free TCP port of 127.0.0.1, so it never meets another roscore) and policy_node (the
// executable next to this one, else `rosrun rcbc policy_node`) driving with CKPT (default: the
// lap-driving fixture test/data/torcs_lap_policy.ckpt). The states are the real ones of
// bags/torcs_expert_demo.bag, replayed in order. Both subscriptions use TCP_NODELAY
// (policy_node subscribes vehicle/state with ros::TransportHints().tcpNoDelay(); this program
// subscribes vehicle/command with it; --no-nodelay drops it on the command leg to show what
// Nagle's algorithm costs). Prints p50/p90/p99/p99.9/max of the round trip over N messages
// (default 20,000, after 1,000 warm-up messages), the inference time per call timed here
// around Policy::actDeterministic (the call policy_node times; each call, and the best of 10
// batches timed as a whole), and the mean and max inference_time_us that policy_node reported
// on ~status during the run. On a shared machine the tail of the round trip is the scheduler's:
// a round trip is four thread hand-offs (roscpp's receive thread -> the spinning thread, in
// policy_node and here), each waiting for a core. On the nodelet path this thread polls for the
// answer for --answer-spin us (default 100) before blocking, as the bridge does there.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nodelet/loader.h>
#include <rcbc/PolicyStatus.h>
#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <boost/make_shared.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "rcbc/common/loopback_port.h"
#include "rcbc/envs/torcs_env.h"
#include "rcbc/ros/demonstration_bag_file.h"
#include "rcbc/ros/policy_node.h"
#include "rcbc/ros/vehicle_conversions.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  int messages = 20000;
  int warmup = 1000;
  std::string policy = std::string(RCBC_SOURCE_DIR) + "/test/data/torcs_lap_policy.ckpt";
  std::string bag = std::string(RCBC_SOURCE_DIR) + "/bags/torcs_expert_demo.bag";
  bool nodelay = true;
  // Nodelet path: wall time the waiting thread polls for the answer before it blocks, as the
  // bridge waits with drive.launch nodelet:=true (~answer_spin): a blocked thread's wake-up costs
  // ~25 us on these cores. The node path blocks at once, as the bridge does by default: its
  // answers take longer than any useful spin, which would only take a core from policy_node.
  double answer_spin_us = 100.0;
};

[[noreturn]] void usage(const char* what) {
  std::fprintf(stderr,
               "policy_latency: %s\nusage: policy_latency [--messages N (>= 1)] [--policy CHECKPOINT] "
               "[--no-nodelay] [--answer-spin MICROSECONDS (nodelet path, >= 0; 0: block at once)]\n",
               what);
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--messages" && i + 1 < argc) {
      o.messages = std::atoi(argv[++i]);
      if (o.messages < 1) usage("--messages must be a positive number");
    } else if (a == "--policy" && i + 1 < argc) {
      o.policy = argv[++i];
    } else if (a == "--answer-spin" && i + 1 < argc) {
      o.answer_spin_us = std::atof(argv[++i]);
      if (!(o.answer_spin_us >= 0 && o.answer_spin_us <= 1e6))
        usage("--answer-spin must be between 0 and 1000000 microseconds");
    } else if (a == "--no-nodelay") {
      o.nodelay = false;
    } else if (a.rfind("__", 0) == 0 || a.find(":=") != std::string::npos) {
      // ROS remapping arguments (rosrun / roslaunch): ros::init handles them.
    } else {
      usage(("unknown argument '" + a + "'").c_str());
    }
  }
  if (!fs::exists(o.policy))
    usage(("checkpoint " + o.policy + " does not exist; give --policy (a checkpoint of env torcs)").c_str());
  return o;
}

// fork + exec with stdout/stderr to `log`; the child dies with this process.
pid_t spawn(const std::vector<std::string>& argv, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork(): ") + std::strerror(errno));
  if (pid == 0) {
    ::setpgid(0, 0);
    if (FILE* f = std::fopen(log.c_str(), "w")) {
      ::dup2(fileno(f), 1);
      ::dup2(fileno(f), 2);
    }
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    std::fprintf(stderr, "exec %s: %s\n", args[0], std::strerror(errno));
    ::_exit(127);
  }
  return pid;
}

void stop(pid_t pid) {
  if (pid <= 0) return;
  ::kill(pid, SIGINT);
  for (int i = 0; i < 100; ++i) {
    if (::waitpid(pid, nullptr, WNOHANG) == pid) return;
    ::usleep(50000);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
}

bool exited(pid_t pid) { return ::waitpid(pid, nullptr, WNOHANG) == pid; }

std::vector<rcbc::VehicleState> readStates(const std::string& path) {
  rosbag::Bag bag;
  rcbc_ros::openDemonstrationBag(bag, path);
  std::vector<rcbc::VehicleState> out;
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{"vehicle/state", "/vehicle/state"}));
  for (const auto& m : view) {
    if (auto s = m.instantiate<rcbc::VehicleState>()) out.push_back(*s);
  }
  if (out.empty()) throw std::runtime_error(path + " holds no rcbc/VehicleState on vehicle/state");
  return out;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const std::size_t i =
      std::min(v.size() - 1, static_cast<std::size_t>(p / 100.0 * static_cast<double>(v.size())));
  return v[i];
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

// Publishes warmup + messages states one at a time and waits for each answer (its stamp's
// nsec carries the index back); round trips of the measured ones go to round_trip_us.
template <typename AtWarmupEnd>
void measure(ros::Publisher& pub, ros::CallbackQueue& queue, const std::vector<rcbc::VehicleState>& states,
             const Options& opt, double answer_spin_us, const bool& answered_ref,
             const std::uint32_t& answered_nsec, const Clock::time_point& received,
             std::vector<double>& round_trip_us, int& lost, AtWarmupEnd at_warmup_end) {
  bool& answered = const_cast<bool&>(answered_ref);
  for (int i = 0; ros::ok() && i < opt.warmup + opt.messages; ++i) {
    if (i == opt.warmup) {
      queue.callAvailable();
      at_warmup_end();
    }
    // A new message each time, published as a shared pointer: an in-process subscriber (the
    // nodelet) gets it as it is; a remote one gets it serialized, as before.
    const rcbc::VehicleStatePtr msg =
        boost::make_shared<rcbc::VehicleState>(states[static_cast<std::size_t>(i) % states.size()]);
    msg->header.stamp = ros::Time(1000, static_cast<std::uint32_t>(i));  // the answer carries it back
    answered = false;
    const auto sent = Clock::now();
    pub.publish(msg);
    const auto give_up = sent + std::chrono::seconds(1);
    const auto spin_until = sent + std::chrono::duration<double, std::micro>(answer_spin_us);
    while (!(answered && answered_nsec == static_cast<std::uint32_t>(i)) && Clock::now() < spin_until)
      queue.callOne(ros::WallDuration(0)), std::this_thread::yield();  // callOne(0): never blocks
    while (ros::ok() && !(answered && answered_nsec == static_cast<std::uint32_t>(i)) &&
           Clock::now() < give_up)
      queue.callOne(ros::WallDuration(0.1));
    if (!(answered && answered_nsec == static_cast<std::uint32_t>(i))) {
      ++lost;
      continue;
    }
    if (i >= opt.warmup)
      round_trip_us.push_back(std::chrono::duration<double, std::micro>(received - sent).count());
  }
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  const std::vector<rcbc::VehicleState> states = readStates(opt.bag);

  // 1. Inference in this process, on the same checkpoint and the same observations.
  rcbc_ros::LoadedPolicy loaded = rcbc_ros::loadVehiclePolicy(opt.policy);
  std::vector<Eigen::VectorXd> observations;
  for (const auto& s : states) {
    Eigen::VectorXd obs(rcbc::envs::kTorcsObservationSize);
    rcbc::envs::torcsObservation(rcbc_ros::fromMsg(s), obs.data());
    observations.push_back(obs);
  }
  std::vector<double> inference_us;
  double checksum = 0;
  for (int i = 0; i < opt.warmup + opt.messages; ++i) {
    const auto& obs = observations[static_cast<std::size_t>(i) % observations.size()];
    const auto t0 = Clock::now();
    const Eigen::VectorXd a = loaded.policy.actDeterministic(obs);
    const auto t1 = Clock::now();
    checksum += a[0];
    if (i >= opt.warmup) inference_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }

  // The compute time alone: batches of calls timed as a whole (no clock per call), the best of
  // 10 (a batch that another process preempted does not show the policy's cost).
  double best_batch_us = 1e300;
  for (int b = 0; b < 10; ++b) {
    constexpr int kBatch = 2000;
    const auto t0 = Clock::now();
    for (int i = 0; i < kBatch; ++i)
      checksum +=
          loaded.policy.actDeterministic(observations[static_cast<std::size_t>(i) % observations.size()])[0];
    best_batch_us = std::min(best_batch_us,
                             std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / kBatch);
  }

  // 2. A private master and the real policy_node.
  const int master_port = rcbc::freeLoopbackPort(SOCK_STREAM);
  const std::string master_uri = "http://127.0.0.1:" + std::to_string(master_port);
  ::setenv("ROS_MASTER_URI", master_uri.c_str(), 1);
  ::setenv("ROS_IP", "127.0.0.1", 1);
  ::unsetenv("ROS_HOSTNAME");
  const std::string log_dir = fs::temp_directory_path() / ("policy_latency_" + std::to_string(::getpid()));
  fs::create_directories(log_dir);
  const pid_t master =
      spawn({"rosmaster", "--core", "-p", std::to_string(master_port)}, log_dir + "/rosmaster.log");

  ros::init(argc, argv, "policy_latency", ros::init_options::AnonymousName);
  const auto master_deadline = Clock::now() + std::chrono::seconds(20);
  while (!ros::master::check()) {
    if (exited(master) || Clock::now() > master_deadline) {
      std::fprintf(stderr, "policy_latency: the ROS master did not come up on %s (log %s/rosmaster.log)\n",
                   master_uri.c_str(), log_dir.c_str());
      return 1;
    }
    ::usleep(50000);
  }
  const fs::path self = fs::read_symlink("/proc/self/exe").parent_path();
  std::vector<std::string> node_cmd;
  if (fs::exists(self / "policy_node"))
    node_cmd = {(self / "policy_node").string()};
  else
    node_cmd = {"rosrun", "rcbc", "policy_node"};
  for (const std::string& a :
       std::vector<std::string>{"__name:=policy", "_policy:=" + opt.policy, "_status_period:=0.5"})
    node_cmd.push_back(a);
  const pid_t node = spawn(node_cmd, log_dir + "/policy_node.log");

  int failures = 0;
  {
    ros::NodeHandle nh;
    ros::CallbackQueue queue;  // answers are taken one at a time in this thread
    nh.setCallbackQueue(&queue);
    ros::Publisher pub = nh.advertise<rcbc::VehicleState>("vehicle/state", 10);
    std::uint32_t answered_nsec = 0;
    bool answered = false;
    Clock::time_point received;
    ros::TransportHints hints;
    if (opt.nodelay) hints = ros::TransportHints().tcpNoDelay();
    ros::Subscriber sub = nh.subscribe<rcbc::VehicleCommand>(
        "vehicle/command", 10,
        [&](const rcbc::VehicleCommand::ConstPtr& c) {
          received = Clock::now();
          answered_nsec = c->header.stamp.nsec;
          answered = true;
        },
        ros::VoidConstPtr(), hints);
    std::vector<rcbc::PolicyStatus> statuses;
    ros::Subscriber status_sub = nh.subscribe<rcbc::PolicyStatus>(
        "policy/status", 100, [&](const rcbc::PolicyStatus::ConstPtr& s) { statuses.push_back(*s); });

    const auto connect_deadline = Clock::now() + std::chrono::seconds(30);
    while (ros::ok() && (pub.getNumSubscribers() == 0 || sub.getNumPublishers() == 0)) {
      if (exited(node) || Clock::now() > connect_deadline) {
        std::fprintf(stderr, "policy_latency: policy_node did not connect (log %s/policy_node.log)\n",
                     log_dir.c_str());
        stop(master);
        return 1;
      }
      queue.callAvailable(ros::WallDuration(0.01));
    }
    ros::WallDuration(0.2).sleep();  // both connections complete on both sides

    std::vector<double> round_trip_us;
    int lost = 0;
    const auto run_start = Clock::now();
    std::size_t status_start = 0;
    measure(pub, queue, states, opt, 0.0, answered, answered_nsec, received, round_trip_us, lost,
            [&] { status_start = statuses.size(); });
    const double run_s = std::chrono::duration<double>(Clock::now() - run_start).count();
    ros::WallDuration(0.6).sleep();  // one more ~status period
    queue.callAvailable();

    if (round_trip_us.empty()) {
      std::fprintf(stderr, "policy_latency: no answers (log %s/policy_node.log)\n", log_dir.c_str());
      failures = 1;
    } else {
      // policy_node's own figures: the mean of each ~status window, weighted by its commands.
      double node_sum = 0, node_max = 0;
      std::uint64_t node_n = 0, prev = status_start ? statuses[status_start - 1].commands : 0;
      for (std::size_t k = status_start; k < statuses.size(); ++k) {
        const std::uint64_t n = statuses[k].commands - prev;
        prev = statuses[k].commands;
        node_sum += statuses[k].inference_time_us * static_cast<double>(n);
        node_n += n;
        node_max = std::max(node_max, statuses[k].max_inference_time_us);
      }
      const double p99 = percentile(round_trip_us, 99), inf_mean = mean(inference_us);
      std::printf(
          "policy_latency: %s (%d-%d MLP), states of %s\n", opt.policy.c_str(),
          loaded.policy.config().hidden_sizes.empty() ? 0 : loaded.policy.config().hidden_sizes.front(),
          loaded.policy.config().hidden_sizes.empty() ? 0 : loaded.policy.config().hidden_sizes.back(),
          fs::path(opt.bag).filename().c_str());
      std::printf(
          "vehicle/state -> policy_node -> vehicle/command through rosmaster on 127.0.0.1 (TCP_NODELAY %s): "
          "%zu round trips in %.2f s (%.0f/s), %d lost\n",
          opt.nodelay ? "on both legs" : "on the state leg only", round_trip_us.size(), run_s,
          static_cast<double>(round_trip_us.size() + static_cast<std::size_t>(opt.warmup)) / run_s, lost);
      std::printf(
          "  round trip us: p50 %.1f  p90 %.1f  p99 %.1f  p99.9 %.1f  max %.1f  mean %.1f   (target p99 < "
          "300: %s)\n",
          percentile(round_trip_us, 50), percentile(round_trip_us, 90), p99, percentile(round_trip_us, 99.9),
          percentile(round_trip_us, 100), mean(round_trip_us), p99 < 300 ? "met" : "MISSED");
      std::printf(
          "  inference us per call (Policy::actDeterministic, this process, %zu calls, each timed): mean "
          "%.2f  "
          "p50 %.2f  p99 %.2f  max %.1f   (target < 5: %s)\n",
          inference_us.size(), inf_mean, percentile(inference_us, 50), percentile(inference_us, 99),
          percentile(inference_us, 100), inf_mean < 5 ? "met" : "MISSED");
      std::printf("  inference us per call, best of 10 batches of 2,000 calls timed as a whole: %.2f\n",
                  best_batch_us);
      if (node_n > 0)
        std::printf(
            "  inference us per call reported by policy_node ~status over %llu commands: mean %.2f  max "
            "%.1f\n",
            static_cast<unsigned long long>(node_n), node_sum / static_cast<double>(node_n), node_max);
      else
        std::printf("  policy_node published no ~status during the run\n");
      if (checksum == 12345.678) std::printf(" ");  // keeps the timed calls from being optimised away
    }
  }
  bool node_stopped = false;
  if (!failures) {
    // The nodelet path: policy_node goes, rcbc/PolicyNodelet comes into this process.
    stop(node);
    node_stopped = true;
    ros::param::set("/policy/policy", opt.policy);
    ros::param::set("/policy/status_period", 0.5);
    nodelet::Loader loader(false);  // no ROS API: this process loads it itself
    const bool loaded_nodelet =
        loader.load("/policy", "rcbc/PolicyNodelet", nodelet::M_string(), nodelet::V_string());
    ros::NodeHandle nh;
    ros::CallbackQueue queue;
    nh.setCallbackQueue(&queue);
    ros::Publisher pub = nh.advertise<rcbc::VehicleState>("vehicle/state", 10);
    std::uint32_t answered_nsec = 0;
    bool answered = false;
    Clock::time_point received;
    ros::Subscriber sub = nh.subscribe<rcbc::VehicleCommand>("vehicle/command", 10,
                                                             [&](const rcbc::VehicleCommand::ConstPtr& c) {
                                                               received = Clock::now();
                                                               answered_nsec = c->header.stamp.nsec;
                                                               answered = true;
                                                             });
    const auto connect_deadline = Clock::now() + std::chrono::seconds(30);
    while (loaded_nodelet && ros::ok() && (pub.getNumSubscribers() == 0 || sub.getNumPublishers() == 0) &&
           Clock::now() < connect_deadline)
      queue.callAvailable(ros::WallDuration(0.01));
    std::vector<double> round_trip_us;
    int lost = 0;
    if (!loaded_nodelet || pub.getNumSubscribers() == 0) {
      std::fprintf(stderr,
                   "policy_latency: rcbc/PolicyNodelet did not load or connect (is the workspace's "
                   "devel/setup.bash sourced, so pluginlib finds nodelet_plugins.xml?)\n");
      failures = 1;
    } else {
      const auto run_start = Clock::now();
      measure(pub, queue, states, opt, opt.answer_spin_us, answered, answered_nsec, received, round_trip_us,
              lost, [] {});
      const double run_s = std::chrono::duration<double>(Clock::now() - run_start).count();
      const double p99 = percentile(round_trip_us, 99);
      std::printf(
          "vehicle/state -> rcbc/PolicyNodelet (this process, shared pointers) -> vehicle/command: %zu round "
          "trips in %.2f s (%.0f/s), %d lost; the waiting thread polls %.0f us before it blocks\n",
          round_trip_us.size(), run_s,
          static_cast<double>(round_trip_us.size() + static_cast<std::size_t>(opt.warmup)) / run_s, lost,
          opt.answer_spin_us);
      std::printf(
          "  round trip us: p50 %.1f  p90 %.1f  p99 %.1f  p99.9 %.1f  max %.1f  mean %.1f   (target p99 <= "
          "100: %s)\n",
          percentile(round_trip_us, 50), percentile(round_trip_us, 90), p99, percentile(round_trip_us, 99.9),
          percentile(round_trip_us, 100), mean(round_trip_us), p99 <= 100 ? "met" : "MISSED");
    }
    loader.clear();
  }
  ros::shutdown();
  if (!node_stopped) stop(node);
  stop(master);
  std::error_code ec;
  if (!failures) fs::remove_all(log_dir, ec);
  return failures;
}

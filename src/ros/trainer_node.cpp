#include "rcbc/ros/trainer_node.h"

#include <glob.h>

#include <rcbc/TrainingStatus.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "rcbc/common/number_format.h"
#include "rcbc/common/writable_directory.h"
#include "rcbc/envs/env_factory.h"
#include "rcbc/envs/torcs_env.h"
#include "rcbc/rl/algorithm.h"
#include "rcbc/rl/trainer_options.h"
#include "rcbc/rl_io/iteration_csv.h"
#include "rcbc/ros/private_parameters.h"
#include "rcbc/ros/transition_bag.h"
#include "rcbc/ros/vehicle_demonstrations.h"
#include "rcbc/torcs/torcs_launcher.h"

namespace fs = std::filesystem;

namespace rcbc_ros {

std::atomic<bool> TrainerNode::stop_requested_{false};

namespace {

constexpr const char* kWhere = "config/train_*.yaml or the launch file";
constexpr int kMaxWorkers = 16;
constexpr int kMaxRemoteWorkers = 256;

std::string xmlRpcScalar(XmlRpc::XmlRpcValue& v, const std::string& name) {
  std::ostringstream os;
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return static_cast<bool>(v) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt:
      return std::to_string(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble:
      os << std::setprecision(17) << static_cast<double>(v);
      return os.str();
    case XmlRpc::XmlRpcValue::TypeString:
      return static_cast<std::string>(v);
    default:
      throw std::invalid_argument("parameter " + name + " must be a number, boolean or string");
  }
}

// {ppo: {gamma: 0.9}, policy: {hidden_sizes: [64, 64]}} -> "ppo.gamma" = "0.9",
// "policy.hidden_sizes" = "64,64" (the layout setTrainerOption expects).
void flatten(XmlRpc::XmlRpcValue& v, const std::string& key, const std::string& name,
             std::map<std::string, std::string>& out) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeStruct) {
    for (auto& kv : v)
      flatten(kv.second, key.empty() ? kv.first : key + "." + kv.first, name + "/" + kv.first, out);
  } else if (v.getType() == XmlRpc::XmlRpcValue::TypeArray) {
    std::string joined;
    for (int i = 0; i < v.size(); ++i) joined += (i ? "," : "") + xmlRpcScalar(v[i], name);
    out[key] = joined;
  } else {
    out[key] = xmlRpcScalar(v, name);
  }
}

std::string resolvePath(const std::string& path, const std::string& base) {
  if (path.empty() || fs::path(path).is_absolute() || base.empty()) return path;
  return (fs::path(base) / path).string();
}

using rcbc::formatNumber;

// Before anything is trained: a directory the node cannot write to stops it with the reason.
void requireWritableDirectory(const ros::NodeHandle& nh, const std::string& parameter,
                              const std::string& dir) {
  const std::string why = rcbc::directoryUnwritableReason(dir);
  if (!why.empty())
    throw std::invalid_argument("parameter " + nh.resolveName(parameter) + " = '" + dir + "': " + why +
                                "; give a directory this node can write to (nothing was trained)");
}

// The UDP port of the trainer's own TORCS (~env_options/port, train.launch's port:=), checked
// here with the name the user gave it: worker i uses port + i.
int torcsPort(const ros::NodeHandle& nh, const TrainerNodeParameters& p) {
  const auto it = p.env_options.find("port");
  if (it == p.env_options.end()) return rcbc::torcs::TorcsLaunchOptions{}.base_port;
  std::size_t used = 0;
  long port = -1;
  try {
    port = std::stol(it->second, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  const long last = port + p.num_workers - 1;
  if (used != it->second.size() || port < 1024 || last > 65535)
    throw std::invalid_argument(
        "parameter " + nh.resolveName("env_options/port") + " (train.launch port:=) = '" + it->second +
        "': use a UDP port in 1024.." + std::to_string(65536 - p.num_workers) +
        (p.num_workers > 1
             ? " (the " + std::to_string(p.num_workers) + " workers use it and the ports after it)"
             : std::string()) +
        " that no bridge or other trainer uses");
  return static_cast<int>(port);
}

// TORCS deaths the env survived (it relaunches TORCS itself), summed over the workers' envs.
int torcsServerFailures(const std::vector<rcbc::envs::Env*>& envs) {
  int failures = 0;
  for (const auto* env : envs)
    if (const auto* torcs = dynamic_cast<const rcbc::envs::TorcsEnv*>(env))
      failures += torcs->serverFailures();
  return failures;
}

std::string duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  std::ostringstream os;
  if (s >= 3600) os << s / 3600 << "h";
  os << std::setw(s >= 3600 ? 2 : 1) << std::setfill('0') << (s / 60) % 60 << "m" << std::setw(2) << s % 60
     << "s";
  return os.str();
}

}  // namespace

std::vector<std::string> expandDemonstrationPaths(const std::vector<std::string>& entries,
                                                  const std::string& package_dir) {
  std::vector<std::string> out;
  for (const auto& entry : entries) {
    const std::string pattern = resolvePath(entry, package_dir);
    if (pattern.find_first_of("*?[") == std::string::npos) {
      out.push_back(pattern);
      continue;
    }
    glob_t g{};
    if (::glob(pattern.c_str(), 0, nullptr, &g) == 0) {
      for (std::size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);  // glob sorts
    } else {
      out.push_back(pattern);  // reported by the reader as "no such file"
    }
    ::globfree(&g);
  }
  return out;
}

std::map<std::string, std::string> readEnvOptions(const ros::NodeHandle& nh) {
  std::map<std::string, std::string> options;
  if (!nh.hasParam("env_options")) return options;
  XmlRpc::XmlRpcValue v;
  nh.getParam("env_options", v);
  if (v.getType() != XmlRpc::XmlRpcValue::TypeStruct)
    throw std::invalid_argument("parameter " + nh.resolveName("env_options") +
                                " must be a map of env options");
  flatten(v, "", nh.resolveName("env_options"), options);
  return options;
}

TrainerNodeParameters readTrainerNodeParameters(const ros::NodeHandle& nh) {
  TrainerNodeParameters p;
  p.package_dir = readParameter(nh, "package_dir", std::string());
  if (p.package_dir.empty()) {
    const char* dir = std::getenv("RCBC_PACKAGE_DIR");
    p.package_dir = dir ? dir : fs::current_path().string();
  }
  p.env = readParameter(nh, "env", p.env);
  p.env_options = readEnvOptions(nh);
  p.algorithm = readParameter(nh, "algorithm", p.algorithm);
  if (nh.hasParam("trainer")) {
    XmlRpc::XmlRpcValue v;
    nh.getParam("trainer", v);
    if (v.getType() != XmlRpc::XmlRpcValue::TypeStruct)
      throw std::invalid_argument("parameter " + nh.resolveName("trainer") +
                                  " must be a map of trainer options (see rcbc/rl/trainer_options.h)");
    flatten(v, "", nh.resolveName("trainer"), p.trainer_options);
  }
  if (nh.hasParam("demonstrations")) {
    XmlRpc::XmlRpcValue v;
    nh.getParam("demonstrations", v);
    if (v.getType() == XmlRpc::XmlRpcValue::TypeString) {
      const std::string s = v;
      if (!s.empty()) p.demonstrations.push_back(s);
    } else if (v.getType() == XmlRpc::XmlRpcValue::TypeArray) {
      for (int i = 0; i < v.size(); ++i) {
        if (v[i].getType() != XmlRpc::XmlRpcValue::TypeString)
          throw std::invalid_argument("parameter " + nh.resolveName("demonstrations") +
                                      " must list bag paths (strings)");
        p.demonstrations.push_back(static_cast<std::string>(v[i]));
      }
    } else {
      throw std::invalid_argument("parameter " + nh.resolveName("demonstrations") +
                                  " must be a bag path, a glob or a list of them");
    }
  }
  p.transition_topic = readParameter(nh, "transition_topic", p.transition_topic);
  p.state_topic = readParameter(nh, "state_topic", p.state_topic);
  p.command_topic = readParameter(nh, "command_topic", p.command_topic);
  p.pairing_tolerance = readParameter(nh, "pairing_tolerance", p.pairing_tolerance);
  requireInRange(nh, "pairing_tolerance", p.pairing_tolerance, 0.0, 10.0, "s", kWhere);
  p.pairing_clock = readParameter(nh, "pairing_clock", p.pairing_clock);
  if (p.pairing_clock != "header" && p.pairing_clock != "receive")
    throw std::invalid_argument(
        "parameter " + nh.resolveName("pairing_clock") + " = '" + p.pairing_clock +
        "': use header (pair by the messages' stamps) or receive (by the time the bag "
        "received them, for a bag recorded on mixed clocks)");
  p.iterations = readParameter(nh, "iterations", p.iterations);
  requireInRange(nh, "iterations", p.iterations, 0, 1e9, "", kWhere);
  p.checkpoint_every = readParameter(nh, "checkpoint_every", p.checkpoint_every);
  requireInRange(nh, "checkpoint_every", p.checkpoint_every, 0, 1e9, "", kWhere);
  p.checkpoint_dir = readParameter(nh, "checkpoint_dir", p.checkpoint_dir);
  if (p.checkpoint_dir.empty())
    throw std::invalid_argument("parameter " + nh.resolveName("checkpoint_dir") +
                                " is not set: give the directory for checkpoints");
  p.checkpoint_dir = resolvePath(p.checkpoint_dir, p.package_dir);
  p.run_name = readParameter(nh, "run_name", p.run_name);
  p.log_dir = resolvePath(readParameter(nh, "log_dir", p.log_dir), p.package_dir);
  p.alpha_min = readParameter(nh, "alpha_min", p.alpha_min);
  p.alpha_max = readParameter(nh, "alpha_max", p.alpha_max);
  requireInRange(nh, "alpha_min", p.alpha_min, 0.0, 1e6, "", kWhere);
  requireInRange(nh, "alpha_max", p.alpha_max, p.alpha_min, 1e6, "(and >= ~alpha_min)", kWhere);
  p.init_checkpoint = resolvePath(readParameter(nh, "init_checkpoint", p.init_checkpoint), p.package_dir);
  p.init_mode = readParameter(nh, "init_mode", p.init_mode);
  if (p.init_mode != "correct" && p.init_mode != "resume" && p.init_mode != "start")
    throw std::invalid_argument("parameter " + nh.resolveName("init_mode") + " = '" + p.init_mode +
                                "': use correct (model correction, Eq. 7), resume (continue the same run) or "
                                "start (this run's objective from that network)");
  p.num_workers = readParameter(nh, "num_workers", p.num_workers);
  if (p.num_workers < 1 || p.num_workers > kMaxWorkers)
    throw std::invalid_argument("parameter " + nh.resolveName("num_workers") + " = " +
                                std::to_string(p.num_workers) + ": use 1 .. " + std::to_string(kMaxWorkers) +
                                " (envs collecting in parallel, one thread each)");
  readInRange(nh, "eval_every", p.eval_every, 0, 1e9, "iterations (0: no evaluation)", kWhere);
  readInRange(nh, "eval_episodes", p.eval_episodes, 1, 1000, "episodes per alpha", kWhere);
  p.eval_alphas = readParameter(nh, "eval_alphas", p.eval_alphas);
  for (double a : p.eval_alphas) requireInRange(nh, "eval_alphas", a, 0.0, 1e6, "(each alpha)", kWhere);
  readInRange(nh, "remote_workers", p.remote_workers, 0, kMaxRemoteWorkers, "", kWhere);
  readInRange(nh, "worker_timeout", p.worker_timeout, 0.1, 86400.0, "s", kWhere);
  return p;
}

TrainerNode::TrainerNode(ros::NodeHandle nh, ros::NodeHandle private_nh)
    : nh_(std::move(nh)),
      private_nh_(std::move(private_nh)),
      params_(readTrainerNodeParameters(private_nh_)) {
  requireWritableDirectory(private_nh_, "checkpoint_dir", params_.checkpoint_dir);
  if (!params_.log_dir.empty()) requireWritableDirectory(private_nh_, "log_dir", params_.log_dir);
  // Trainer options: ~trainer/..., then ~algorithm, each through the one mapping.
  for (const auto& [key, value] : params_.trainer_options) {
    try {
      rcbc::rl::setTrainerOption(config_, key, value);
    } catch (const std::invalid_argument& e) {
      // The parameter's own name: "rcbc.alpha" -> ~trainer/rcbc/alpha (resolveName refuses dots).
      std::string name = key;
      std::replace(name.begin(), name.end(), '.', '/');
      throw std::invalid_argument("parameter " + private_nh_.resolveName("trainer/" + name) + ": " +
                                  e.what() + "; fix it in " + kWhere);
    }
  }
  if (!params_.algorithm.empty()) {
    try {
      rcbc::rl::setTrainerOption(config_, "algorithm", params_.algorithm);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("parameter " + private_nh_.resolveName("algorithm") + ": " + e.what() +
                                  " (use ppo, ppo_rs, ppo_gail, rcbc or constrain2)");
    }
  }
  const double alpha = config_.rcbc.alpha;
  if (!(alpha >= params_.alpha_min && alpha <= params_.alpha_max))
    throw std::invalid_argument("parameter " + private_nh_.resolveName("trainer/rcbc/alpha") + " = " +
                                formatNumber(alpha) + " is outside [~alpha_min, ~alpha_max] = [" +
                                formatNumber(params_.alpha_min) + ", " + formatNumber(params_.alpha_max) +
                                "]");
  if (!params_.init_checkpoint.empty()) {
    if (!fs::exists(params_.init_checkpoint))
      throw std::invalid_argument("parameter " + private_nh_.resolveName("init_checkpoint") +
                                  ": no such file " + params_.init_checkpoint);
    if (params_.init_mode == "correct") {
      if (config_.algorithm != "rcbc")
        throw std::invalid_argument(
            "parameter " + private_nh_.resolveName("init_checkpoint") +
            " with ~init_mode correct needs ~algorithm rcbc (model correction, Eq. 7); "
            "use ~init_mode resume to continue a " +
            config_.algorithm + " run");
      config_.rcbc.correction_checkpoint = params_.init_checkpoint;
    } else if (params_.init_mode == "start") {
      config_.start_checkpoint = params_.init_checkpoint;
    }
  }
  if (params_.run_name.empty()) params_.run_name = config_.algorithm + "_" + params_.env;

  // ~num_workers envs; TORCS ones each start their own TORCS on ports base + i (base: the
  // env_options port, default 3001), so the instances never share a port.
  const int base_port = params_.env == "torcs" ? torcsPort(private_nh_, params_) : 0;
  for (int i = 0; i < params_.num_workers; ++i) {
    rcbc::envs::EnvOptions options = params_.env_options;
    if (params_.env == "torcs" && i > 0) options["port"] = std::to_string(base_port + i);
    try {
      auto env = rcbc::envs::makeEnv(params_.env, options, params_.package_dir);
      if (i == 0) {
        env_ = std::move(env);
      } else {
        extra_envs_.push_back(std::move(env));
      }
    } catch (const std::exception& e) {
      throw std::invalid_argument(
          "parameter " + private_nh_.resolveName("env") + " / " + private_nh_.resolveName("env_options") +
          (i > 0 ? " (worker " + std::to_string(i) + ")" : std::string()) + ": " + e.what());
    }
  }

  loadDemonstrations();
  if (rcbc::rl::needsDemonstrations(config_.algorithm) && !has_demonstrations_)
    throw std::invalid_argument("~algorithm " + config_.algorithm +
                                " needs demonstrations, and none could be read: set parameter " +
                                private_nh_.resolveName("demonstrations") + " to usable bags");
  std::vector<rcbc::envs::Env*> envs{env_.get()};
  for (auto& e : extra_envs_) envs.push_back(e.get());
  if (params_.remote_workers > 0) {
    remote_workers_ = std::make_unique<RemoteRolloutWorkers>(
        private_nh_, remoteWorkersOptions(config_, *env_, params_.num_workers, params_.remote_workers,
                                          params_.worker_timeout));
  }
  try {
    trainer_ = std::make_unique<rcbc::rl::Trainer>(
        envs, config_, has_demonstrations_ ? &demonstrations_ : nullptr, remote_workers_.get());
  } catch (const std::invalid_argument& e) {
    if (!remote_workers_) throw;
    throw std::invalid_argument("parameter " + private_nh_.resolveName("remote_workers") + " = " +
                                std::to_string(params_.remote_workers) + ": " + e.what());
  }
  if (remote_workers_) {
    remote_workers_->setPolicyLayout(trainer_->policy());
    ROS_INFO(
        "trainer: %d remote rollout worker(s) (slots %d .. %d after %d local env(s)): start "
        "rollout_worker_node "
        "with ~index 0 .. %d and this env; each is used from the iteration after it joins",
        params_.remote_workers, params_.num_workers, params_.num_workers + params_.remote_workers - 1,
        params_.num_workers, params_.remote_workers - 1);
  }
  if (!params_.init_checkpoint.empty() && params_.init_mode == "resume") {
    trainer_->load(params_.init_checkpoint);
    ROS_INFO("trainer: resumed from %s at iteration %d", params_.init_checkpoint.c_str(),
             trainer_->iteration());
  } else if (params_.init_mode == "start") {
    ROS_INFO("trainer: starting from the network in %s", params_.init_checkpoint.c_str());
  } else if (!params_.init_checkpoint.empty()) {
    ROS_INFO("trainer: correcting the model in %s (Eq. 7: threshold = alpha x Q_old)",
             params_.init_checkpoint.c_str());
  }
  alpha_ = trainer_->alpha();
  private_nh_.setParam("alpha", alpha_);

  fs::create_directories(params_.checkpoint_dir);  // writable: checked at the start
  if (!params_.log_dir.empty()) {
    fs::create_directories(params_.log_dir);
    csv_path_ = (fs::path(params_.log_dir) / (params_.run_name + ".csv")).string();
    errno = 0;
    csv_.open(csv_path_);
    if (!csv_)
      throw std::runtime_error("cannot write the training log " + csv_path_ + " (~log_dir): " +
                               (errno ? std::strerror(errno) : "cannot open it for writing"));
    csv_ << rcbc::rl_io::iterationCsvHeader(env_->metricNames()) << "\n" << std::flush;
  }
  if (params_.eval_every > 0) {
    if (params_.eval_alphas.empty())
      params_.eval_alphas =
          config_.rcbc.alpha_samples.empty() ? std::vector<double>{alpha_} : config_.rcbc.alpha_samples;
    if (!params_.log_dir.empty()) {
      const std::string path = (fs::path(params_.log_dir) / (params_.run_name + "_eval.csv")).string();
      eval_csv_.open(path);
      if (!eval_csv_) throw std::runtime_error("cannot write the evaluation log " + path + " (~log_dir)");
      eval_csv_ << rcbc::rl_io::evaluationCsvHeader() << "\n" << std::flush;
    }
  }

  status_pub_ = private_nh_.advertise<rcbc::TrainingStatus>("status", 10, true);
  checkpoint_pub_ = private_nh_.advertise<std_msgs::String>("checkpoint", 10, true);
  set_alpha_srv_ = private_nh_.advertiseService("set_alpha", &TrainerNode::setAlphaCallback, this);
  ROS_INFO("trainer: %s on %s, alpha %s in [%s, %s], %s iterations, checkpoints in %s%s",
           config_.algorithm.c_str(), params_.env.c_str(), formatNumber(alpha_).c_str(),
           formatNumber(params_.alpha_min).c_str(), formatNumber(params_.alpha_max).c_str(),
           params_.iterations ? std::to_string(params_.iterations).c_str() : "unlimited",
           params_.checkpoint_dir.c_str(), csv_path_.empty() ? "" : (", log " + csv_path_).c_str());
}

TrainerNode::~TrainerNode() = default;

void TrainerNode::loadDemonstrations() {
  const auto paths = expandDemonstrationPaths(params_.demonstrations, params_.package_dir);
  const bool vehicle = params_.env == "torcs";
  const int obs_size = env_->observationSpace().size;
  const int act_size = env_->actionSpace().vectorSize();
  int used = 0;
  std::vector<std::string> errors;  // also on ~demonstration_errors: /rosout is not latched
  for (const auto& path : paths) {
    try {
      if (path.find_first_of("*?[") != std::string::npos && !fs::exists(path))
        throw std::runtime_error("demonstration glob " + path + " matches no file");
      rcbc::data::DemonstrationDataset d;
      if (vehicle) {
        VehiclePairingOptions o;
        o.state_topic = params_.state_topic;
        o.command_topic = params_.command_topic;
        o.tolerance = params_.pairing_tolerance;
        o.clock = params_.pairing_clock == "receive" ? PairingClock::Receive : PairingClock::Header;
        VehicleBagReport report;
        d = readVehicleBag(path, o, &report);
        for (const auto& w : report.warnings)
          ROS_WARN("trainer: demonstrations %s: %s", path.c_str(), w.c_str());
        ROS_INFO("trainer: demonstrations %s: %s", path.c_str(), report.summary().c_str());
      } else {
        BagReadReport report;
        d = readTransitionBag(path, params_.transition_topic, &report);
        ROS_INFO(
            "trainer: demonstrations %s: kept %d of %d Transition messages (%d episode(s))%s", path.c_str(),
            report.kept, report.messages, d.numEpisodes(),
            report.skipped
                ? ("; skipped " + std::to_string(report.skipped) + ": " + report.first_skip_reason).c_str()
                : "");
      }
      if (d.observationSize() != obs_size || d.actionSize() != act_size)
        throw std::runtime_error("demonstration bag " + path + ": observation/action sizes " +
                                 std::to_string(d.observationSize()) + "/" + std::to_string(d.actionSize()) +
                                 " do not match env '" + params_.env + "' (" + std::to_string(obs_size) +
                                 "/" + std::to_string(act_size) + ")");
      if (!has_demonstrations_) {
        demonstrations_ = d;
        has_demonstrations_ = true;
      } else {
        demonstrations_.append(d);
      }
      ++used;
    } catch (const std::exception& e) {
      errors.push_back(std::string(e.what()) + "; continuing with the other bags");
      ROS_ERROR("trainer: %s", errors.back().c_str());
    }
  }
  std::string summary;
  if (!paths.empty()) {
    summary = std::to_string(has_demonstrations_ ? demonstrations_.size() : 0) + " demonstration pairs in " +
              std::to_string(has_demonstrations_ ? demonstrations_.numEpisodes() : 0) + " episode(s) from " +
              std::to_string(used) + " of " + std::to_string(paths.size()) + " bag(s)";
    ROS_INFO("trainer: %s", summary.c_str());
  }
  // The same report where a tool or test can read it at any time.
  private_nh_.setParam("demonstration_errors", errors);
  private_nh_.setParam("demonstration_summary", summary);
}

bool TrainerNode::setAlphaCallback(rcbc::SetAlpha::Request& req, rcbc::SetAlpha::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  res.previous = alpha_;
  std::ostringstream why;
  if (!std::isfinite(req.alpha)) {
    why << "alpha " << formatNumber(req.alpha) << " is not finite";
  } else if (req.alpha < params_.alpha_min || req.alpha > params_.alpha_max) {
    why << "alpha " << formatNumber(req.alpha) << " is outside [" << formatNumber(params_.alpha_min) << ", "
        << formatNumber(params_.alpha_max) << "] (~alpha_min, ~alpha_max)";
  }
  if (!why.str().empty()) {
    res.success = false;
    res.message = why.str() + "; alpha stays " + formatNumber(alpha_);
    ROS_WARN("trainer: set_alpha refused: %s", res.message.c_str());
    return true;
  }
  const double old = alpha_;
  alpha_ = req.alpha;
  alpha_pending_ = true;
  private_nh_.setParam("alpha", alpha_);
  res.success = true;
  const std::string threshold =
      config_.rcbc.correction_checkpoint.empty()
          ? "threshold " + formatNumber(rcbc::rl::rewardThreshold(config_.rcbc, alpha_))
          : "threshold alpha x Q_old";
  res.message = "alpha " + formatNumber(old) + " -> " + formatNumber(alpha_) + " (" + threshold +
                "), applied from the next iteration (the one in progress finishes with the old value)";
  ROS_INFO("trainer: set_alpha %s", res.message.c_str());
  return true;
}

void TrainerNode::applyPendingAlpha() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!alpha_pending_) return;
  const double old = trainer_->alpha();
  trainer_->setAlpha(alpha_);
  alpha_pending_ = false;
  ROS_INFO("trainer: alpha %s -> %s from iteration %d", formatNumber(old).c_str(),
           formatNumber(alpha_).c_str(), trainer_->iteration() + 1);
}

void TrainerNode::publishStatus(const rcbc::rl::IterationStats& s) {
  rcbc::TrainingStatus msg;
  msg.header.stamp = ros::Time::now();
  msg.iteration = static_cast<std::uint32_t>(s.iteration);
  msg.env_steps = static_cast<std::uint64_t>(s.env_steps);
  msg.alpha = s.alpha;
  msg.threshold = s.threshold;
  msg.lambda = s.lambda;
  msg.mu = s.mu;
  msg.constraint_value = s.constraint;
  msg.episode_return = s.mean_episode_return;
  msg.bc_loss = s.bc_loss;
  msg.smoothness = std::nan("");
  for (std::size_t i = 0; i < s.metric_names.size() && i < s.metric_means.size(); ++i) {
    if (s.metric_names[i] == "steering_change") msg.smoothness = s.metric_means[i];
  }
  msg.steps_per_second = s.steps_per_second;
  msg.checkpoint_error = checkpoint_error_;
  if (remote_workers_) {
    const RemoteWorkersCounts c = remote_workers_->counts();
    msg.remote_workers_joined = static_cast<std::uint32_t>(c.joined);
    msg.worker_joins = static_cast<std::uint64_t>(c.joins);
    msg.workers_dropped = static_cast<std::uint64_t>(c.dropped);
    msg.slices_collected_locally = static_cast<std::uint64_t>(trainer_->slicesCollectedLocally());
    msg.stale_batches = static_cast<std::uint64_t>(c.stale_batches);
    msg.refused_batches = static_cast<std::uint64_t>(c.refused_batches);
  }
  status_pub_.publish(msg);
}

void TrainerNode::writeCsv(const rcbc::rl::IterationStats& s) {
  if (!csv_.is_open()) return;
  csv_ << rcbc::rl_io::iterationCsvRow(s) << "\n" << std::flush;
}

void LastEpisodeReturn::update(int iteration, int episodes, double mean_return) {
  if (episodes <= 0) return;
  mean_return_ = mean_return;
  iteration_ = iteration;
}

std::string LastEpisodeReturn::text(int iteration) const {
  if (iteration_ == 0) return "return - (no episode ended yet)";
  const int ago = iteration - iteration_;
  return "return " + rcbc::formatFixed(mean_return_, 1) +
         (ago > 0 ? " (" + std::to_string(ago) + " it ago)" : "");
}

void TrainerNode::logProgress(const rcbc::rl::IterationStats& s, double seconds_per_iteration) {
  last_return_.update(s.iteration, s.episodes, s.mean_episode_return);
  const std::string of = last_iteration_ ? "/" + std::to_string(last_iteration_) : "";
  const double left = last_iteration_ ? (last_iteration_ - s.iteration) * seconds_per_iteration : NAN;
  // An alpha-conditioned run has one multiplier per listed alpha: show each, since the mean
  // lambda over the iteration's pairs and the deployment alpha say little about them.
  std::string per_alpha;
  const std::vector<double> lambdas = trainer_->lambdaPerAlpha();
  if (!lambdas.empty()) per_alpha = " | lambda per alpha";
  for (std::size_t k = 0; k < lambdas.size(); ++k)
    per_alpha += " " + formatNumber(config_.rcbc.alpha_samples[k], 3) + ":" + formatNumber(lambdas[k], 3);
  ROS_INFO(
      "trainer: it %d%s | steps %lld | %s | lambda %s | mu %s | constraint %s | alpha %s%s | %.0f steps/s | "
      "%s "
      "left",
      s.iteration, of.c_str(), s.env_steps, last_return_.text(s.iteration).c_str(),
      formatNumber(s.lambda, 4).c_str(), formatNumber(s.mu, 4).c_str(), formatNumber(s.constraint, 4).c_str(),
      formatNumber(s.alpha, 3).c_str(), per_alpha.c_str(), s.steps_per_second,
      params_.iterations ? duration(left).c_str() : "unlimited, Ctrl-C to stop,");
}

std::string TrainerNode::saveCheckpoint() {
  std::ostringstream name;
  name << params_.run_name << "_iter" << std::setw(6) << std::setfill('0') << trainer_->iteration()
       << ".ckpt";
  const std::string path = (fs::path(params_.checkpoint_dir) / name.str()).string();
  const std::map<std::string, std::string> extra = {{"run_name", params_.run_name},
                                                    {"source", "trainer_node"}};
  try {
    trainer_->save(path, extra);  // atomic: Checkpoint::save writes <file>.tmp and renames it
    // The latest one under a fixed name too, for drive.launch's default.
    trainer_->save((fs::path(params_.checkpoint_dir) / (params_.run_name + ".ckpt")).string(), extra);
  } catch (const std::exception& e) {
    // Training goes on: the previous checkpoint is intact (the save is atomic) and the next
    // one tries again. Reported on /rosout and in every ~status until a save works.
    checkpoint_error_ =
        "checkpoint at iteration " + std::to_string(trainer_->iteration()) + " not saved: " + e.what();
    ROS_ERROR("trainer: %s; training goes on, %s; the next checkpoint tries again", checkpoint_error_.c_str(),
              last_good_checkpoint_.empty() ? "no checkpoint was saved yet"
                                            : ("the last good one is " + last_good_checkpoint_).c_str());
    return "";
  }
  checkpoint_error_.clear();
  last_good_checkpoint_ = path;
  last_saved_iteration_ = trainer_->iteration();
  std_msgs::String msg;
  msg.data = path;
  checkpoint_pub_.publish(msg);
  ROS_INFO("trainer: checkpoint %s", path.c_str());
  return path;
}

void TrainerNode::evaluateAndKeepBest() {
  const rcbc::rl::EvaluationRound round =
      rcbc::rl::evaluateTrainer(*trainer_, params_.eval_alphas, params_.eval_episodes,
                                rcbc::deriveSeed(config_.seed, 9), config_.ppo.max_episode_steps);
  last_evaluated_iteration_ = round.iteration;
  const bool best = best_.offer(round);
  if (eval_csv_.is_open())
    eval_csv_ << rcbc::rl_io::evaluationCsvRows(round, trainer_->envSteps(), best) << std::flush;
  if (!best) return;
  const std::string path = (fs::path(params_.checkpoint_dir) / (params_.run_name + "_best.ckpt")).string();
  try {
    trainer_->save(path, {{"run_name", params_.run_name},
                          {"source", "trainer_node"},
                          {"best_iteration", std::to_string(round.iteration)},
                          {"best_score", formatNumber(round.score)}});
    ROS_INFO("trainer: evaluation at iteration %d: score %s, the best so far -> %s", round.iteration,
             formatNumber(round.score).c_str(), path.c_str());
  } catch (const std::exception& e) {
    ROS_ERROR("trainer: the best checkpoint (iteration %d) was not saved: %s; training goes on",
              round.iteration, e.what());
  }
}

void TrainerNode::reportTorcsDeaths(int iteration) {
  std::vector<rcbc::envs::Env*> envs{env_.get()};
  for (auto& e : extra_envs_) envs.push_back(e.get());
  const int failures = torcsServerFailures(envs);
  if (failures > torcs_failures_reported_)
    ROS_ERROR(
        "trainer: TORCS died %d time(s) during iteration %d (%d in this run): the env relaunched it "
        "and training goes on; each lost the episode in progress",
        failures - torcs_failures_reported_, iteration, failures);
  torcs_failures_reported_ = failures;
}

int TrainerNode::run() {
  ros::AsyncSpinner spinner(1);
  spinner.start();
  int done = 0;
  double total_seconds = 0.0;
  // ~iterations more than the trainer has done (a resumed run continues its count).
  last_iteration_ = params_.iterations ? trainer_->iteration() + params_.iterations : 0;
  if (remote_workers_) {
    const int joined = remote_workers_->waitForJoins(params_.worker_timeout);
    if (joined < params_.remote_workers)
      ROS_WARN(
          "trainer: %d of %d rollout worker(s) joined within ~worker_timeout %s s; starting, the trainer's "
          "own "
          "envs collect the missing slices until they join",
          joined, params_.remote_workers, formatNumber(params_.worker_timeout).c_str());
  }
  while (!stop_requested_ && ros::ok() && (last_iteration_ == 0 || trainer_->iteration() < last_iteration_)) {
    applyPendingAlpha();
    const auto start = std::chrono::steady_clock::now();
    const rcbc::rl::IterationStats stats = trainer_->iterate();
    total_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++done;
    // Saved first, so this iteration's ~status says whether its checkpoint was written.
    if (params_.checkpoint_every > 0 && stats.iteration % params_.checkpoint_every == 0) saveCheckpoint();
    publishStatus(stats);
    writeCsv(stats);
    logProgress(stats, total_seconds / done);
    reportTorcsDeaths(stats.iteration);
    if (params_.eval_every > 0 && stats.iteration % params_.eval_every == 0) evaluateAndKeepBest();
  }
  if (params_.eval_every > 0 && last_evaluated_iteration_ != trainer_->iteration() && !stop_requested_)
    evaluateAndKeepBest();
  if (stop_requested_) ROS_INFO("trainer: stop requested; saving after iteration %d", trainer_->iteration());
  if (last_saved_iteration_ != trainer_->iteration() && saveCheckpoint().empty()) {
    spinner.stop();
    throw std::runtime_error("the final " + checkpoint_error_ +
                             (last_good_checkpoint_.empty()
                                  ? std::string()
                                  : "; the last good checkpoint is " + last_good_checkpoint_));
  }
  // Give latched subscribers a moment to receive the last announcement before shutdown.
  ros::WallDuration(0.2).sleep();
  spinner.stop();
  return done;
}

void TrainerNode::requestStop() { stop_requested_ = true; }

void TrainerNode::installSignalHandlers() {
  std::signal(SIGINT, [](int) { requestStop(); });
  std::signal(SIGTERM, [](int) { requestStop(); });
}

}  // namespace rcbc_ros

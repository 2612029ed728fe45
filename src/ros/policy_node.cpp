#include "rcbc/ros/policy_node.h"

#include <boost/make_shared.hpp>

#include <rcbc/PolicyStatus.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "rcbc/common/number_format.h"
#include "rcbc/envs/torcs_env.h"
#include "rcbc/nn/checkpoint.h"
#include "rcbc/ros/private_parameters.h"
#include "rcbc/ros/vehicle_conversions.h"

namespace fs = std::filesystem;

namespace rcbc_ros {

namespace {

constexpr const char* kWhere = "config/policy.yaml or the launch file";
constexpr double kCommandListenerWait = 5.0;  // s (wall) for a subscriber of the commands at start

using rcbc::formatNumber;

std::string list(const std::vector<double>& v) {
  std::string out;
  for (double x : v) out += (out.empty() ? "" : ", ") + formatNumber(x);
  return out;
}

std::string resolvePath(const std::string& path, const std::string& base) {
  if (path.empty() || fs::path(path).is_absolute() || base.empty()) return path;
  return (fs::path(base) / path).string();
}

std::vector<double> parseList(const std::string& s) {
  std::vector<double> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      out.push_back(std::stod(item));
    } catch (const std::exception&) {
    }
  }
  return out;
}

bool finiteState(const rcbc::VehicleState& s) {
  auto ok = [](double v) { return std::isfinite(v); };
  return ok(s.angle) && ok(s.track_position) && ok(s.speed_x) && ok(s.speed_y) && ok(s.speed_z) &&
         ok(s.rpm) && std::all_of(s.track_edges.begin(), s.track_edges.end(), ok) &&
         std::all_of(s.wheel_spin.begin(), s.wheel_spin.end(), ok);
}

}  // namespace

PolicyNodeParameters readPolicyNodeParameters(const ros::NodeHandle& nh) {
  PolicyNodeParameters p;
  p.package_dir = readParameter(nh, "package_dir", std::string());
  if (p.package_dir.empty()) {
    const char* dir = std::getenv("RCBC_PACKAGE_DIR");
    p.package_dir = dir ? dir : fs::current_path().string();
  }
  p.policy = resolvePath(readParameter(nh, "policy", p.policy), p.package_dir);
  if (nh.hasParam("policy_library")) {
    std::vector<std::string> entries;
    if (!nh.getParam("policy_library", entries))
      throw std::invalid_argument("parameter " + nh.resolveName("policy_library") +
                                  " must be a list of checkpoint paths");
    for (const auto& e : entries) p.policy_library.push_back(resolvePath(e, p.package_dir));
  }
  if (p.policy.empty() && p.policy_library.empty())
    throw std::invalid_argument("parameter " + nh.resolveName("policy") +
                                " is not set: give the checkpoint to drive with (or ~policy_library)");
  if (p.policy.empty()) p.policy = p.policy_library.front();
  p.state_topic = readParameter(nh, "state_topic", p.state_topic);
  p.command_topic = readParameter(nh, "command_topic", p.command_topic);
  p.checkpoint_topic = readParameter(nh, "checkpoint_topic", p.checkpoint_topic);
  p.deterministic = readParameter(nh, "deterministic", p.deterministic);
  p.alpha = readParameter(nh, "alpha", p.alpha);
  if (!std::isfinite(p.alpha))
    throw std::invalid_argument("parameter " + nh.resolveName("alpha") +
                                " must be finite (< 0: the checkpoint's)");
  p.seed = readParameter(nh, "seed", p.seed);
  p.status_period = readParameter(nh, "status_period", p.status_period);
  requireInRange(nh, "status_period", p.status_period, 0.01, 3600.0, "s", kWhere);
  return p;
}

LoadedPolicy loadVehiclePolicy(const std::string& path) {
  const rcbc::nn::Checkpoint cp = rcbc::nn::Checkpoint::load(path);  // throws naming the file
  LoadedPolicy out{path, rcbc::rl::Policy::load(cp, "policy/"), 0.0, {}};
  const auto& pol = out.policy;
  const std::string env = cp.hasMeta("env") ? cp.meta("env") : "unknown";
  const bool box = !pol.discrete();
  if (env != "torcs" || pol.observationSize() != rcbc::envs::kTorcsObservationSize || !box ||
      pol.actionSpace().size != rcbc::envs::kTorcsActionSize) {
    std::ostringstream os;
    os << "checkpoint " << path << " does not fit the vehicle topics: it was trained on env '" << env
       << "' with " << pol.observationSize() << " observation values and a " << (box ? "box" : "discrete")
       << " action of " << pol.actionSpace().size << (box ? " values" : " choices")
       << ", but vehicle/state gives the " << rcbc::envs::kTorcsObservationSize
       << "-value TorcsEnv observation and vehicle/command carries a box action of "
       << rcbc::envs::kTorcsActionSize << " values (steering, throttle, brake) from env 'torcs'; "
       << "train on ~env torcs or point ~policy at another checkpoint";
    throw std::runtime_error(os.str());
  }
  out.trained_alpha = cp.hasMeta("alpha") ? cp.metaDouble("alpha") : pol.alpha();
  if (cp.hasMeta("alpha_samples")) out.alpha_samples = parseList(cp.meta("alpha_samples"));
  return out;
}

PolicyNode::PolicyNode(ros::NodeHandle nh, ros::NodeHandle private_nh)
    : nh_(std::move(nh)), private_nh_(std::move(private_nh)), params_(readPolicyNodeParameters(private_nh_)) {
  rng_.seed(rcbc::deriveSeed(static_cast<std::uint64_t>(params_.seed), 2));
  for (const auto& path : params_.policy_library) {
    library_.push_back(std::make_shared<LoadedPolicy>(loadVehiclePolicy(path)));
    if (library_.back()->alpha_conditioned())
      ROS_WARN(
          "policy: library entry %s is alpha-conditioned; ~set_alpha picks library entries by their trained "
          "alpha %s",
          path.c_str(), formatNumber(library_.back()->trained_alpha).c_str());
  }
  std::shared_ptr<LoadedPolicy> first;
  for (const auto& entry : library_) {
    if (entry->path == params_.policy) first = entry;
  }
  if (!first) first = std::make_shared<LoadedPolicy>(loadVehiclePolicy(params_.policy));
  alpha_ = params_.alpha >= 0.0 ? params_.alpha : first->trained_alpha;
  if (params_.alpha >= 0.0 && !first->alpha_conditioned() && params_.alpha != first->trained_alpha)
    throw std::invalid_argument(
        "parameter " + private_nh_.resolveName("alpha") + " = " + formatNumber(params_.alpha) + ", but " +
        first->path + " is a fixed-alpha policy trained for alpha " + formatNumber(first->trained_alpha) +
        "; leave ~alpha unset or use an alpha-conditioned checkpoint");
  activate(first);

  command_pub_ = nh_.advertise<rcbc::VehicleCommand>(params_.command_topic, 10);
  status_pub_ = private_nh_.advertise<rcbc::PolicyStatus>("status", 1, true);
  // States are subscribed only once the bridge listens to the commands: it starts the race when
  // the states have their subscribers, and answers that cannot reach it yet would leave the car
  // held at the grid for as long as the connection takes, a time that depends on the load.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(kCommandListenerWait);
  while (command_pub_.getNumSubscribers() == 0 && ros::ok() && ros::WallTime::now() < give_up)
    ros::WallDuration(0.005).sleep();
  if (command_pub_.getNumSubscribers() == 0)
    ROS_WARN(
        "policy: nobody listens on %s after %.0f s (is torcs_bridge_node running?); answering states anyway",
        command_pub_.getTopic().c_str(), kCommandListenerWait);
  if (!params_.checkpoint_topic.empty())
    checkpoint_sub_ = nh_.subscribe(params_.checkpoint_topic, 10, &PolicyNode::checkpointCallback, this);
  reload_srv_ = private_nh_.advertiseService("reload", &PolicyNode::reloadCallback, this);
  set_alpha_srv_ = private_nh_.advertiseService("set_alpha", &PolicyNode::setAlphaCallback, this);
  status_timer_ = nh_.createWallTimer(ros::WallDuration(params_.status_period),
                                      [this](const ros::WallTimerEvent&) { publishStatus(); });
  publishStatus();
  ROS_INFO("policy: driving with %s (alpha %s, %s), %s -> %s", active_->path.c_str(),
           formatNumber(alpha_).c_str(), active_->alpha_conditioned() ? "alpha-conditioned" : "fixed alpha",
           params_.state_topic.c_str(), params_.command_topic.c_str());
  // Last, right before the caller spins: the first state (the race starts at this subscription)
  // is answered at once, not after the service registrations above, which a loaded machine can
  // stretch beyond the bridge's wait.
  state_sub_ = nh_.subscribe(params_.state_topic, 10, &PolicyNode::stateCallback, this,
                             ros::TransportHints().tcpNoDelay());
}

void PolicyNode::activate(std::shared_ptr<LoadedPolicy> policy) {
  active_ = std::move(policy);
  if (!active_->alpha_conditioned()) alpha_ = active_->trained_alpha;
  active_->policy.setAlpha(alpha_);
}

void PolicyNode::stateCallback(const rcbc::VehicleState::ConstPtr& msg) {
  // Published as a shared pointer: a bridge in this process (nodelets) gets it as it is.
  const rcbc::VehicleCommandPtr out = boost::make_shared<rcbc::VehicleCommand>();
  rcbc::VehicleCommand& cmd = *out;
  cmd.header = msg->header;
  rcbc::torcs::ScrState scr;
  bool ok = finiteState(*msg);
  if (ok) {
    try {
      scr = fromMsg(*msg);
    } catch (const std::invalid_argument& e) {
      ok = false;
      ROS_ERROR_THROTTLE(5.0, "policy: %s (TorcsEnv needs 19 range finders and 4 wheels); braking", e.what());
    }
  } else {
    ROS_ERROR_THROTTLE(5.0, "policy: vehicle/state with a non-finite value; braking");
  }
  if (!ok) {
    ++rejected_states_;
    cmd.steering = 0.0;
    cmd.throttle = 0.0;
    cmd.brake = 1.0;
    cmd.gear = static_cast<std::int8_t>(msg->gear);
  } else {
    observation_.resize(rcbc::envs::kTorcsObservationSize);
    rcbc::envs::torcsObservation(scr, observation_.data());
    const auto start = std::chrono::steady_clock::now();
    Eigen::VectorXd action;
    if (params_.deterministic) {
      action = active_->policy.actDeterministic(observation_);
    } else {
      rcbc::rl::Policy::Mat input;
      active_->policy.makeInputs(observation_, input);
      rcbc::rl::Policy::Vec raw(active_->policy.actionSize());
      double log_prob = 0, value = 0;
      active_->policy.act(input, rng_, false, action, raw, log_prob, value);
    }
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    inference_sum_us_ += us;
    inference_max_us_ = std::max(inference_max_us_, us);
    ++inference_count_;
    cmd.steering = action[0];
    cmd.throttle = action[1];
    cmd.brake = action[2];
    cmd.gear = 0;  // the bridge's gearbox shifts: the one TorcsEnv trained with
  }
  cmd.clutch = 0.0;
  command_pub_.publish(out);
  ++commands_;
}

bool PolicyNode::switchTo(const std::string& path, std::string& error) {
  try {
    auto loaded = std::make_shared<LoadedPolicy>(loadVehiclePolicy(path));
    const double before = alpha_;
    activate(loaded);
    ROS_INFO("policy: now driving with %s (alpha %s%s)", path.c_str(), formatNumber(alpha_).c_str(),
             alpha_ != before ? (", was " + formatNumber(before)).c_str() : "");
    publishStatus();
    return true;
  } catch (const std::exception& e) {
    error = e.what();
    ROS_ERROR("policy: %s; still driving with %s", error.c_str(), active_->path.c_str());
    return false;
  }
}

void PolicyNode::checkpointCallback(const std_msgs::String::ConstPtr& msg) {
  std::string error;
  switchTo(resolvePath(msg->data, params_.package_dir), error);
}

bool PolicyNode::reloadCallback(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::string error;
  res.success = switchTo(active_->path, error);
  res.message = res.success ? "reloaded " + active_->path : error;
  return true;
}

bool PolicyNode::setAlphaCallback(rcbc::SetAlpha::Request& req, rcbc::SetAlpha::Response& res) {
  res.previous = alpha_;
  res.success = false;
  const double a = req.alpha;
  if (!std::isfinite(a) || a < 0.0) {
    res.message =
        "alpha " + formatNumber(a) + " must be finite and >= 0; alpha stays " + formatNumber(alpha_);
  } else if (!library_.empty()) {
    std::shared_ptr<LoadedPolicy> best;
    std::vector<double> alphas;
    for (const auto& entry : library_) {
      alphas.push_back(entry->trained_alpha);
      if (!best || std::abs(entry->trained_alpha - a) < std::abs(best->trained_alpha - a)) best = entry;
    }
    const auto [lo, hi] = std::minmax_element(alphas.begin(), alphas.end());
    if (a < *lo || a > *hi) {
      // Beyond the library the nearest entry is not what was asked for: refuse, as for an
      // alpha-conditioned policy outside its trained alphas.
      res.message = "alpha " + formatNumber(a) + " is outside the alphas of ~policy_library (" +
                    list(alphas) + "); alpha stays " + formatNumber(alpha_);
      ROS_WARN("policy: set_alpha refused: %s", res.message.c_str());
      return true;
    }
    alpha_ = best->trained_alpha;
    activate(best);
    res.success = true;
    res.message = "asked alpha " + formatNumber(a) + "; the nearest trained alpha in ~policy_library (" +
                  list(alphas) + ") is " + formatNumber(best->trained_alpha) + ": now driving with " +
                  best->path;
  } else if (active_->alpha_conditioned()) {
    const auto& s = active_->alpha_samples;
    if (!s.empty() &&
        (a < *std::min_element(s.begin(), s.end()) || a > *std::max_element(s.begin(), s.end()))) {
      res.message = "alpha " + formatNumber(a) + " is outside the alphas " + active_->path +
                    " was trained on (" + list(s) + "); alpha stays " + formatNumber(alpha_);
    } else {
      alpha_ = a;
      active_->policy.setAlpha(alpha_);
      res.success = true;
      res.message = "alpha " + formatNumber(res.previous) + " -> " + formatNumber(alpha_) +
                    " (alpha-conditioned policy " + active_->path + ", from the next state)";
    }
  } else if (a == active_->trained_alpha) {
    res.success = true;
    res.message =
        "alpha " + formatNumber(a) + " is the one " + active_->path + " was trained for; nothing to change";
  } else {
    res.message = "cannot switch to alpha " + formatNumber(a) + ": " + active_->path +
                  " is a fixed-alpha policy trained for alpha " + formatNumber(active_->trained_alpha) +
                  " only; use an alpha-conditioned checkpoint or give ~policy_library";
  }
  if (res.success) {
    ROS_INFO("policy: set_alpha: %s", res.message.c_str());
    publishStatus();
  } else {
    ROS_WARN("policy: set_alpha refused: %s", res.message.c_str());
  }
  return true;
}

void PolicyNode::publishStatus() {
  rcbc::PolicyStatus s;
  s.header.stamp = ros::Time::now();
  s.policy_id = active_->path;
  s.alpha = alpha_;
  s.alpha_conditioned = active_->alpha_conditioned();
  for (const auto& entry : library_) s.available_alphas.push_back(entry->trained_alpha);
  s.commands = commands_;
  s.rejected_states = rejected_states_;
  s.inference_time_us = inference_count_ ? inference_sum_us_ / inference_count_ : 0.0;
  s.max_inference_time_us = inference_max_us_;
  inference_sum_us_ = inference_max_us_ = 0.0;
  inference_count_ = 0;
  if (status_pub_) status_pub_.publish(s);
}

}  // namespace rcbc_ros

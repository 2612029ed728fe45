#include "rcbc/ros/torcs_bridge.h"
#include "rcbc/common/loopback_port.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <geometry_msgs/TransformStamped.h>
#include <rosgraph_msgs/Clock.h>
#include <boost/make_shared.hpp>

#include "rcbc/ros/master_watch.h"
#include "rcbc/ros/private_parameters.h"
#include "rcbc/ros/vehicle_conversions.h"
#include "rcbc/torcs/torcs_launcher.h"

namespace rcbc_ros {

using rcbc::torcs::ScrAction;
using rcbc::torcs::ScrClient;
using rcbc::torcs::ScrState;
using rcbc::torcs::TorcsSession;

namespace {

constexpr double kTickSeconds = 0.02;  // one SCR game tick of simulated time
// A TORCS launched here is checked for having died this often while no state comes (s, wall).
constexpr double kDeathCheckPeriod = 0.1;
// roscore lost: brake until the car is this slow (m/s), for at most this long (s, wall).
constexpr double kStandstill_mps = 0.1;
constexpr double kMasterLossBrakeLimit = 10.0;

constexpr const char* kWhere = "config/torcs_bridge.yaml or the launch file";

}  // namespace

TorcsBridgeParameters readTorcsBridgeParameters(const ros::NodeHandle& nh) {
  TorcsBridgeParameters p;
  p.launch_torcs = readParameter(nh, "launch_torcs", p.launch_torcs);
  p.track = readParameter(nh, "track", p.track);
  p.track_category = readParameter(nh, "track_category", p.track_category);
  p.laps = readParameter(nh, "laps", p.laps);
  p.headless = readParameter(nh, "headless", p.headless);
  p.host = readParameter(nh, "host", p.host);
  p.port = readParameter(nh, "port", p.port);
  p.synchronous = readParameter(nh, "synchronous", p.synchronous);
  p.handshake_timeout = readParameter(nh, "handshake_timeout", p.handshake_timeout);
  p.receive_timeout = readParameter(nh, "receive_timeout", p.receive_timeout);
  p.sync_command_wait = readParameter(nh, "sync_command_wait", p.sync_command_wait);
  p.answer_spin = readParameter(nh, "answer_spin", p.answer_spin);
  p.real_time_factor = readParameter(nh, "real_time_factor", p.real_time_factor);
  p.command_timeout = readParameter(nh, "command_timeout", p.command_timeout);
  p.timeout_brake = readParameter(nh, "timeout_brake", p.timeout_brake);
  p.automatic_gear = readParameter(nh, "automatic_gear", p.automatic_gear);
  p.publish_clock = readParameter(nh, "publish_clock", p.publish_clock);
  p.publish_tf = readParameter(nh, "publish_tf", p.publish_tf);
  p.odom_frame = readParameter(nh, "odom_frame", p.odom_frame);
  p.base_frame = readParameter(nh, "base_frame", p.base_frame);
  p.diagnostic_period = readParameter(nh, "diagnostic_period", p.diagnostic_period);
  p.exit_at_race_end = readParameter(nh, "exit_at_race_end", p.exit_at_race_end);
  p.wait_for_subscribers = readParameter(nh, "wait_for_subscribers", p.wait_for_subscribers);
  p.subscriber_wait_timeout = readParameter(nh, "subscriber_wait_timeout", p.subscriber_wait_timeout);
  requireInRange(nh, "wait_for_subscribers", p.wait_for_subscribers, 0, 1000, "", kWhere);
  requireInRange(nh, "subscriber_wait_timeout", p.subscriber_wait_timeout, 0, 3600, "s (wall)", kWhere);

  if (p.launch_torcs && p.track.empty())
    throw std::invalid_argument(
        "parameter " + nh.resolveName("track") +
        " is empty; name a TORCS track, e.g. g-track-1 (ls /usr/share/games/torcs/tracks/*)");
  requireInRange(nh, "laps", p.laps, 1, 1000, "laps", kWhere);
  requireInRange(nh, "port", p.port, p.launch_torcs ? 0 : 1, 65535,
                 p.launch_torcs ? "(0 = any free port)" : "", kWhere);
  if (!p.launch_torcs && p.host.empty())
    throw std::invalid_argument("parameter " + nh.resolveName("host") +
                                " is empty; give the SCR server's address");
  requireInRange(nh, "handshake_timeout", p.handshake_timeout, 0.1, 600, "s", kWhere);
  requireInRange(nh, "receive_timeout", p.receive_timeout, 0.01, 600, "s", kWhere);
  requireInRange(nh, "sync_command_wait", p.sync_command_wait, 0, 5, "s (wall time)", kWhere);
  requireInRange(nh, "answer_spin", p.answer_spin, 0, 0.01, "s (wall time; 0 = block at once)", kWhere);
  requireInRange(nh, "real_time_factor", p.real_time_factor, 0, 1e6, "(0 = no limit)", kWhere);
  requireInRange(nh, "command_timeout", p.command_timeout, kTickSeconds, 60,
                 "s (simulated time, at least one tick)", kWhere);
  requireInRange(nh, "timeout_brake", p.timeout_brake, 0, 1, "", kWhere);
  requireInRange(nh, "diagnostic_period", p.diagnostic_period, 0.01, 60, "s", kWhere);
  if (p.odom_frame.empty() || p.base_frame.empty() || p.odom_frame == p.base_frame)
    throw std::invalid_argument("parameters " + nh.resolveName("odom_frame") + " and " +
                                nh.resolveName("base_frame") +
                                " must be two distinct, non-empty frame names");
  return p;
}

TorcsBridge::TorcsBridge(ros::NodeHandle nh, ros::NodeHandle private_nh)
    : nh_(nh),
      private_nh_(private_nh),
      params_(readTorcsBridgeParameters(private_nh)),
      updater_(nh, private_nh),
      arbiter_(rcbc::torcs::CommandArbiterConfig{params_.command_timeout, 0.5, params_.timeout_brake}) {
  state_pub_ = nh_.advertise<rcbc::VehicleState>("vehicle/state", 100);
  applied_pub_ = nh_.advertise<rcbc::VehicleCommand>("vehicle/applied_command", 100);
  if (params_.publish_clock) clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 100);
  // tcpNoDelay: in synchronous mode every state waits for its answer, so latency is speed.
  command_sub_ = nh_.subscribe("vehicle/command", 10, &TorcsBridge::commandCallback, this,
                               ros::TransportHints().tcpNoDelay());
  restart_srv_ = private_nh_.advertiseService("restart", &TorcsBridge::restartCallback, this);

  if (params_.launch_torcs && params_.port == 0) {
    try {
      params_.port = rcbc::freeLoopbackPort(SOCK_DGRAM);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string(e.what()) + "; set ~port explicitly");
    }
  }
  rcbc::torcs::ScrClientConfig cc;
  cc.host = params_.launch_torcs ? "127.0.0.1" : params_.host;
  cc.port = params_.port;
  cc.client_id = "SCR";
  cc.handshake_timeout_s = params_.handshake_timeout;
  cc.init_retry_interval_s = 0.1;  // a relaunched TORCS listens within tens of ms: reconnect fast
  cc.receive_timeout_s = params_.receive_timeout;
  rcbc::torcs::TorcsSessionConfig session;
  session.client = cc;
  session.death_check_s = kDeathCheckPeriod;
  if (params_.launch_torcs) {
    rcbc::torcs::TorcsLaunchOptions lo;
    lo.track_name = params_.track;
    lo.track_category = params_.track_category;
    lo.laps = params_.laps;
    lo.graphics = !params_.headless;
    lo.base_port = params_.port;  // one car, robot idx 0
    lo.synchronous = params_.synchronous;
    // The bridge checks and clamps every command itself: anything else reaching TORCS is a
    // bug, which the strict module shows (the car brakes, the module logs it).
    lo.strict_actions = true;
    // The bridge answers every state; a longer stall (a loaded machine) keeps the race
    // synchronous rather than running on in timed mode after the stock 1 s.
    lo.client_timeout_s = 5.0;
    lo.validate();  // throws naming the option
    session.launch = lo;
  }
  session_ = std::make_unique<rcbc::torcs::TorcsSession>(session);
  launcher_ = session_->launcher();
  client_ = &session_->client();

  updater_.setHardwareIDf("scr://%s:%d", cc.host.c_str(), cc.port);
  updater_.add("SCR link", this, &TorcsBridge::diagnoseLink);
  updater_.add("vehicle/state rate", this, &TorcsBridge::diagnoseRate);
  updater_.add("vehicle/command", this, &TorcsBridge::diagnoseCommands);
  // run() brakes the car to a standstill and returns when roscore goes away.
  master_watch_ =
      std::make_unique<MasterWatch>("torcs_bridge", "braking the car to a standstill, then exiting",
                                    std::function<void()>{}, MasterWatch::Ending::ByCaller);
}

bool TorcsBridge::masterLost() const { return master_watch_->lost(); }

TorcsBridge::~TorcsBridge() {
  master_watch_.reset();
  session_.reset();  // stops TORCS when this node started it
}

void TorcsBridge::commandCallback(const ros::MessageEvent<rcbc::VehicleCommand const>& event) {
  const rcbc::VehicleCommand::ConstPtr& msg = event.getConstMessage();
  std::lock_guard<std::mutex> lock(mutex_);
  if (dropping_commands_) {
    // No car to command: nothing of it may carry over into the relaunched race.
    ++counters_.dropped_while_down;
    return;
  }
  const CommandCheck check = arbiter_.receive(toDriveCommand(*msg), event.getPublisherName(),
                                              published_sim_s_, ros::WallTime::now().toSec());
  if (check == CommandCheck::Rejected)
    ROS_WARN_THROTTLE(1.0, "vehicle/command rejected: %s (%llu rejected so far); braking",
                      arbiter_.lastRejectReason().c_str(),
                      static_cast<unsigned long long>(arbiter_.counters().rejected));
  else if (check == CommandCheck::Clamped)
    ROS_WARN_THROTTLE(5.0, "vehicle/command clamped: %s", arbiter_.lastClampReason().c_str());
  if (awaiting_answer_ && msg->header.stamp >= awaited_stamp_) {
    answered_ = true;
    answer_cv_.notify_all();
  }
}

bool TorcsBridge::restartCallback(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::unique_lock<std::mutex> lock(mutex_);
  restart_requested_ = true;
  restart_done_ = false;
  answer_cv_.notify_all();  // do not let a pending answer wait delay the restart
  const auto limit = std::chrono::duration<double>(params_.handshake_timeout + 10.0);
  if (!restart_cv_.wait_for(lock, limit, [this] { return restart_done_ || !ros::ok(); })) {
    res.success = false;
    res.message = "the SCR loop did not complete the restart within " + std::to_string(limit.count()) + " s";
    return true;
  }
  res.success = restart_ok_;
  res.message = restart_message_;
  return true;
}

bool TorcsBridge::establishLink(bool relaunch) {
  int failed_handshakes = 0;
  while (ros::ok() && !stop_ && !master_watch_->lost()) {
    try {
      if (launcher_ && (relaunch || !launcher_->isRunning())) {
        link_state_ = "relaunching TORCS";
        ROS_WARN("torcs_bridge: relaunching TORCS");
        session_->relaunch();
        ++counters_.relaunches;
      }
      link_state_ = "handshake";
      client_->connect();
      link_state_ = "connected";
      last_sim_session_start_pending_ = true;
      pace_sim_start_ = -1.0;
      ROS_INFO("torcs_bridge: identified by the SCR server at %s:%d", client_->config().host.c_str(),
               client_->config().port);
      return true;
    } catch (const std::exception& e) {
      link_state_ = std::string("link down: ") + e.what();
      ROS_ERROR("torcs_bridge: %s%s", e.what(),
                launcher_ ? (" (TORCS log tail: " + launcher_->logTail(600) + ")").c_str() : "");
      updater_.force_update();
      if (launcher_) {
        // A loaded machine can take longer than one handshake to start TORCS: keep waiting
        // while it runs, relaunch when it died or after three silent handshakes.
        relaunch = ++failed_handshakes >= 3;
        if (relaunch) failed_handshakes = 0;
      } else {
        ros::WallDuration(0.5).sleep();
      }
    }
  }
  return false;
}

ros::Time TorcsBridge::publishState(const ScrState& state) {
  const std::uint64_t tick = state.has_tick ? state.tick : ++own_tick_;
  if (last_sim_session_start_pending_) {
    // A new race counts its ticks from the start again; /clock must not go backwards.
    const double wanted_first =
        last_sim_s_ < 0 ? std::max(kTickSeconds, tick * kTickSeconds) : last_sim_s_ + kTickSeconds;
    sim_offset_s_ = wanted_first - tick * kTickSeconds;
    last_sim_session_start_pending_ = false;
  }
  double sim_s = sim_offset_s_ + tick * kTickSeconds;
  if (sim_s <= last_sim_s_) sim_s = last_sim_s_ + kTickSeconds;  // never backwards
  last_sim_s_ = sim_s;
  const ros::Time stamp(sim_s);

  // Published as a shared pointer: subscribers in this process (nodelets) get it as it is,
  // without serialization.
  const rcbc::VehicleStatePtr msg = boost::make_shared<rcbc::VehicleState>();
  toMsg(state, *msg, tick);
  msg->header.stamp = stamp;
  msg->header.frame_id = params_.base_frame;
  {
    // Armed before publishing: the answer may arrive before publish() returns.
    std::lock_guard<std::mutex> lock(mutex_);
    published_sim_s_ = sim_s;
    awaited_stamp_ = stamp;
    answered_ = false;
    awaiting_answer_ = true;
    dropping_commands_ = false;  // a car again: commands from now on count
    ++counters_.states;
  }
  if (params_.publish_clock) {
    rosgraph_msgs::Clock clock;
    clock.clock = stamp;
    clock_pub_.publish(clock);
  }
  state_pub_.publish(msg);
  if (params_.publish_tf && state.has_pose) {
    geometry_msgs::TransformStamped t;
    t.header.stamp = stamp;
    t.header.frame_id = params_.odom_frame;
    t.child_frame_id = params_.base_frame;
    t.transform.translation.x = state.pose_x_m;
    t.transform.translation.y = state.pose_y_m;
    t.transform.translation.z = 0.0;
    t.transform.rotation.x = 0.0;
    t.transform.rotation.y = 0.0;
    t.transform.rotation.z = std::sin(state.pose_yaw_rad / 2);
    t.transform.rotation.w = std::cos(state.pose_yaw_rad / 2);
    tf_broadcaster_.sendTransform(t);
  }
  return stamp;
}

void TorcsBridge::waitForAnswer(const ros::Time&) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (params_.answer_spin > 0) {
    const auto spin_until =
        std::chrono::steady_clock::now() +
        std::chrono::duration<double>(std::min(params_.answer_spin, params_.sync_command_wait));
    while (!answered_ && !restart_requested_ && std::chrono::steady_clock::now() < spin_until) {
      lock.unlock();
      std::this_thread::yield();
      lock.lock();
    }
  }
  const bool got = answer_cv_.wait_for(lock, std::chrono::duration<double>(params_.sync_command_wait),
                                       [this] { return answered_ || restart_requested_; });
  if (got && answered_)
    ++counters_.answered_in_time;
  else
    ++counters_.answer_waits_expired;
}

ScrAction TorcsBridge::chooseAction(const ScrState& state, const ros::Time& now) {
  rcbc::torcs::CommandArbiter::Decision d;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    awaiting_answer_ = false;
    // Two controllers at once (e.g. teleop and the policy) would take turns at the wheel: the
    // arbiter holds the car until only one is heard. roscore gone: hold it whatever comes.
    d = arbiter_.decide(now.toSec(), ros::WallTime::now().toSec(), state.gear, master_watch_->lost());
  }
  if (d.conflict_changed) {
    report_now_ = true;  // operators see it at once
    if (d.conflict)
      ROS_ERROR(
          "torcs_bridge: vehicle/command from more than one publisher at once (%s): braking until only one "
          "is heard for %.2f s (simulated) and %.1f s (wall)",
          d.heard.c_str(), params_.command_timeout, arbiter_.config().publisher_memory_wall_s);
    else
      ROS_WARN("torcs_bridge: only one vehicle/command publisher left (%s): following it", d.heard.c_str());
  }
  if (!d.held && params_.automatic_gear && d.action.gear == 0)
    d.action.gear = gearbox_.gearFor(state, own_tick_);
  return d.action;
}

void TorcsBridge::paceRealTime(const ros::Time& sim_now) {
  if (!(params_.real_time_factor > 0)) return;
  const ros::WallTime wall = ros::WallTime::now();
  if (pace_sim_start_ < 0) {
    pace_sim_start_ = sim_now.toSec();
    pace_wall_start_ = wall;
    return;
  }
  const ros::WallTime due =
      pace_wall_start_ + ros::WallDuration((sim_now.toSec() - pace_sim_start_) / params_.real_time_factor);
  if (due > wall) {
    (due - wall).sleep();
  } else if ((wall - due).toSec() > 0.5) {
    // Far behind (a stall): start a new pacing window instead of racing to catch up.
    pace_sim_start_ = sim_now.toSec();
    pace_wall_start_ = wall;
  }
}

void TorcsBridge::performRestart() {
  ++counters_.restarts;
  bool ok = false;
  std::string message;
  try {
    ok = client_->requestRestart(5.0);
    message = ok ? "the SCR server restarted the race" : "the SCR server did not confirm the restart";
  } catch (const std::exception& e) {
    message = std::string("restart failed: ") + e.what();
  }
  if (!ok && launcher_) {
    message += "; relaunching TORCS";
    ok = establishLink(true);
  } else if (ok) {
    ok = establishLink(false);
  }
  ROS_INFO("torcs_bridge: ~restart: %s", message.c_str());
  std::lock_guard<std::mutex> lock(mutex_);
  arbiter_.expire(false);  // the new race starts expired, like the first one
  restart_requested_ = false;
  restart_done_ = true;
  restart_ok_ = ok;
  restart_message_ = message;
  restart_cv_.notify_all();
}

bool TorcsBridge::recoverFromTorcsDeath(std::uint64_t race_ticks) {
  ++counters_.torcs_deaths;
  lost_ticks_ = race_ticks;
  last_torcs_death_ = session_->lastDeath() + " at tick " + std::to_string(race_ticks) + " of the race";
  torcs_down_ = true;
  outage_start_ = last_state_wall_.isZero() ? ros::WallTime::now() : last_state_wall_;
  {
    // No car now; nothing received meanwhile may steer the relaunched one, which starts
    // braked (inputs start expired) until a fresh command arrives.
    std::lock_guard<std::mutex> lock(mutex_);
    dropping_commands_ = true;
    arbiter_.expire(true);
    awaiting_answer_ = false;
  }
  link_state_ = "TORCS died: " + last_torcs_death_ + "; relaunching";
  ROS_ERROR("torcs_bridge: %s; relaunching it (TORCS log tail: %s)", last_torcs_death_.c_str(),
            launcher_->logTail(300).c_str());
  updater_.force_update();
  return establishLink(true);
}

void TorcsBridge::reportRecovery() {
  torcs_down_ = false;
  outage_wall_s_ = (ros::WallTime::now() - outage_start_).toSec();
  ROS_WARN(
      "torcs_bridge: TORCS is back (pid %d), %.2f s (wall) without states since %s: lost the race in "
      "progress (%llu ticks = %.2f s simulated); the new race starts from the grid, braked until a fresh "
      "command",
      static_cast<int>(launcher_->pid()), outage_wall_s_, last_torcs_death_.c_str(),
      static_cast<unsigned long long>(lost_ticks_), lost_ticks_ * kTickSeconds);
}

void TorcsBridge::run() {
  if (launcher_) {
    // A launch that fails here is a set-up error (missing track, module, busy port): fail.
    launcher_->start();
    ROS_INFO("torcs_bridge: TORCS started (pid %d, track %s, %d laps, run dir %s, log %s)",
             static_cast<int>(launcher_->pid()), params_.track.c_str(), params_.laps,
             launcher_->runDir().c_str(), launcher_->logPath().c_str());
  }
  if (params_.wait_for_subscribers > 0) {
    // The race starts when the client identifies: hold it until the recorder and the driver
    // listen, so a recording holds the race from its first tick.
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(params_.subscriber_wait_timeout);
    while (ros::ok() && !stop_ &&
           state_pub_.getNumSubscribers() < static_cast<std::uint32_t>(params_.wait_for_subscribers) &&
           ros::WallTime::now() < give_up)
      ros::WallDuration(0.01).sleep();
    if (state_pub_.getNumSubscribers() < static_cast<std::uint32_t>(params_.wait_for_subscribers))
      ROS_WARN(
          "torcs_bridge: only %u of the %d vehicle/state subscribers awaited after %.1f s; starting anyway",
          state_pub_.getNumSubscribers(), params_.wait_for_subscribers, params_.subscriber_wait_timeout);
  }
  rate_wall_prev_ = ros::WallTime::now();
  if (!establishLink(false)) return;

  ScrState state;
  int consecutive_timeouts = 0;
  double silent_s = 0.0;         // wall time without a state, in receive slices
  std::uint64_t race_ticks = 0;  // ticks of the race in progress
  // A TORCS of our own is checked for having died between short receive slices.
  const double slice =
      launcher_ ? std::min(params_.receive_timeout, kDeathCheckPeriod) : params_.receive_timeout;
  ros::WallTime next_report = ros::WallTime::now();
  ros::WallTime brake_since;
  double brake_from_mps = 0.0;
  std::uint64_t brake_from_tick = 0;
  while (ros::ok() && !stop_) {
    if (master_watch_->lost()) {
      // roscore is gone and the node will exit: leave the car braked and still, not coasting on
      // the last command (a stock SCR server keeps applying the last action it got).
      if (brake_since.isZero()) {
        brake_since = ros::WallTime::now();
        brake_from_mps = state.speed_x_mps;
        brake_from_tick = race_ticks;
      }
      const bool still = std::abs(state.speed_x_mps) < kStandstill_mps;
      if (still || (ros::WallTime::now() - brake_since).toSec() > kMasterLossBrakeLimit || torcs_down_) {
        ROS_FATAL(
            "torcs_bridge: roscore gone: braked from %.1f m/s to %.2f m/s in %llu ticks (%.2f s simulated, "
            "%.2f s "
            "wall)%s; exiting",
            brake_from_mps, state.speed_x_mps, static_cast<unsigned long long>(race_ticks - brake_from_tick),
            (race_ticks - brake_from_tick) * kTickSeconds, (ros::WallTime::now() - brake_since).toSec(),
            still ? "" : " (not yet at a standstill)");
        return;
      }
    }
    bool restart = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      restart = restart_requested_;
    }
    if (restart) performRestart();

    // The session notices our own TORCS dying within kDeathCheckPeriod (Event::Died).
    const TorcsSession::Event event = session_->receive(state, slice);
    switch (event) {
      case TorcsSession::Event::State: {
        consecutive_timeouts = 0;
        silent_s = 0.0;
        race_ticks = state.has_tick ? state.tick : race_ticks + 1;
        last_state_wall_ = ros::WallTime::now();
        link_state_ = "connected";
        const ros::Time stamp = publishState(state);
        if (torcs_down_) reportRecovery();
        if (params_.synchronous && params_.sync_command_wait > 0 && command_sub_.getNumPublishers() > 0 &&
            !master_watch_->lost())
          waitForAnswer(stamp);
        const ScrAction action = chooseAction(state, stamp);
        if (report_now_) {
          report_now_ = false;
          updater_.force_update();
        }
        client_->sendAction(action);
        rcbc::VehicleCommand applied;
        applied.header.stamp = stamp;
        applied.header.frame_id = params_.base_frame;
        applied.steering = action.steering;
        applied.throttle = action.throttle;
        applied.brake = action.brake;
        applied.clutch = action.clutch;
        applied.gear = static_cast<std::int8_t>(action.gear);
        applied_pub_.publish(applied);
        paceRealTime(stamp);
        break;
      }
      case TorcsSession::Event::Died:
        if (!recoverFromTorcsDeath(race_ticks)) return;
        consecutive_timeouts = 0;
        silent_s = 0.0;
        race_ticks = 0;
        break;
      case TorcsSession::Event::Timeout:
        silent_s += slice;
        if (silent_s + 1e-9 < params_.receive_timeout) break;  // not yet a receive timeout
        silent_s = 0.0;
        ++consecutive_timeouts;
        ++counters_.receive_timeouts;
        link_state_ = "no state for " + std::to_string(consecutive_timeouts * params_.receive_timeout) + " s";
        ROS_WARN_THROTTLE(5.0, "torcs_bridge: %s from %s:%d", link_state_.c_str(),
                          client_->config().host.c_str(), client_->config().port);
        if (consecutive_timeouts >= 3 || !session_->serverRunning()) {
          ++counters_.reconnects;
          if (!establishLink(launcher_ != nullptr)) return;
          consecutive_timeouts = 0;
          race_ticks = 0;
        }
        break;
      case TorcsSession::Event::Restart:
        ROS_INFO("torcs_bridge: the SCR server restarted the race");
        ++counters_.reconnects;
        if (!establishLink(false)) return;
        race_ticks = 0;
        break;
      case TorcsSession::Event::Shutdown:
        ROS_INFO("torcs_bridge: race over (***shutdown***)");
        link_state_ = "race over";
        if (params_.exit_at_race_end) {
          updater_.force_update();
          ros::requestShutdown();
          return;
        }
        ++counters_.reconnects;
        if (!establishLink(launcher_ != nullptr)) return;
        race_ticks = 0;
        break;
    }
    const ros::WallTime wall = ros::WallTime::now();
    if (wall >= next_report) {
      updater_.force_update();
      next_report = wall + ros::WallDuration(params_.diagnostic_period);
    }
  }
}

void TorcsBridge::diagnoseLink(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  const auto& s = client_->stats();
  if (torcs_down_)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR,
                 "TORCS died: " + last_torcs_death_ + "; relaunching" +
                     (link_state_.rfind("TORCS died", 0) == 0 ? "" : " (" + link_state_ + ")"));
  else if (master_watch_->lost())
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "roscore gone: braking, then exiting");
  else if (link_state_ == "connected")
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "connected");
  else if (link_state_ == "race over" || link_state_ == "handshake" || link_state_ == "relaunching TORCS" ||
           link_state_ == "launching TORCS")
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, link_state_);
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, link_state_);
  stat.add("server", client_->config().host + ":" + std::to_string(client_->config().port));
  stat.add("launched by this node", launcher_ ? "yes" : "no");
  if (launcher_) stat.add("TORCS pid", static_cast<int>(launcher_->pid()));
  stat.add("synchronous", params_.synchronous ? "yes" : "no");
  stat.add("states received", s.states);
  stat.add("receive timeouts",
           counters_.receive_timeouts);  // ~receive_timeout each (the client waits in slices)
  stat.add("stale states dropped", s.stale_drops);
  stat.add("parse errors", s.parse_errors);
  if (!s.last_parse_error.empty()) stat.add("last parse error", s.last_parse_error);
  stat.add("link errors", s.link_errors);
  stat.add("reconnects", counters_.reconnects);
  stat.add("relaunches", counters_.relaunches);
  stat.add("restarts", counters_.restarts);
  stat.add("TORCS deaths", counters_.torcs_deaths);
  if (!last_torcs_death_.empty()) {
    stat.add("last TORCS death", last_torcs_death_);
    stat.add("ticks lost (last TORCS death)", lost_ticks_);
    stat.add("wall time without states (s, last TORCS death)", outage_wall_s_);
  }
}

void TorcsBridge::diagnoseRate(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  std::uint64_t states;
  double sim;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    states = counters_.states;
    sim = published_sim_s_;
  }
  const ros::WallTime wall = ros::WallTime::now();
  const double dwall = (wall - rate_wall_prev_).toSec();
  const double dsim = rate_sim_prev_ >= 0 ? sim - rate_sim_prev_ : 0.0;
  const double n = static_cast<double>(states - rate_states_prev_);
  const double sim_rate = dsim > 0 ? n / dsim : 0.0;
  const double wall_rate = dwall > 0 ? n / dwall : 0.0;
  rate_states_prev_ = states;
  rate_sim_prev_ = sim;
  rate_wall_prev_ = wall;
  const double expected = 1.0 / kTickSeconds;
  if (n == 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "no state published");
  else if (std::abs(sim_rate - expected) > 0.05 * expected)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "state rate differs from one per simulated tick");
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "one state per simulated tick");
  stat.add("rate (Hz, simulated time)", sim_rate);
  stat.add("expected rate (Hz, simulated time)", expected);
  stat.add("rate (Hz, wall time)", wall_rate);
  stat.add("real-time factor", dwall > 0 ? dsim / dwall : 0.0);
  stat.add("states published", states);
}

void TorcsBridge::diagnoseCommands(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  std::lock_guard<std::mutex> lock(mutex_);
  const rcbc::torcs::CommandArbiterCounters& c = arbiter_.counters();
  if (!arbiter_.conflict().empty())
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR,
                 "vehicle/command from more than one publisher (" + arbiter_.conflict() + "): braking");
  else if (dropping_commands_)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "TORCS gone: commands dropped");
  else if (!arbiter_.hasCommand())
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no command yet: braking");
  else if (!arbiter_.commandValid())
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "latest command rejected (non-finite): braking");
  else if (arbiter_.watchdogActive())
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "command timed out: braking");
  else if (c.rejected > 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "commands flowing; some were rejected");
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "commands flowing");
  stat.add("command age (s, simulated time)", arbiter_.commandAge());
  stat.add("command timeout (s, simulated time)", params_.command_timeout);
  stat.add("watchdog holding the car", arbiter_.watchdogActive() ? "yes" : "no");
  stat.add("commands received", c.commands + counters_.dropped_while_down);
  stat.add("rejected commands", c.rejected);
  if (!arbiter_.lastRejectReason().empty()) stat.add("last rejection", arbiter_.lastRejectReason());
  stat.add("clamped commands", c.clamped);
  if (!arbiter_.lastClampReason().empty()) stat.add("last clamp", arbiter_.lastClampReason());
  stat.add("watchdog actions", c.watchdog_actions);
  stat.add("actions braked for a publisher conflict", c.conflict_actions);
  if (!arbiter_.conflict().empty()) stat.add("conflicting publishers", arbiter_.conflict());
  stat.add("commands dropped while TORCS was gone", counters_.dropped_while_down);
  stat.add("answers within sync_command_wait", counters_.answered_in_time);
  stat.add("waits expired", counters_.answer_waits_expired);
}

}  // namespace rcbc_ros

#include "rcbc/ros/vehicle_demonstrations.h"

#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "rcbc/common/number_format.h"
#include "rcbc/envs/torcs_env.h"
#include "rcbc/ros/demonstration_bag_file.h"
#include "rcbc/ros/vehicle_conversions.h"

namespace rcbc_ros {

namespace {

bool sameTopic(const std::string& a, const std::string& b) {
  auto strip = [](const std::string& s) { return !s.empty() && s[0] == '/' ? s.substr(1) : s; };
  return strip(a) == strip(b);
}

double timeOf(const std_msgs::Header& header, const ros::Time& bag_time, PairingClock clock) {
  return clock == PairingClock::Receive || header.stamp.isZero() ? bag_time.toSec() : header.stamp.toSec();
}

// stamp - receive time of each message, per topic: on one clock both topics' offsets are the
// transport's delays (milliseconds); on two clocks they differ by the clocks' distance.
struct StampOffsets {
  std::vector<double> states, commands;
};

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::string clockName(double stamp) {
  // Wall-clock stamps count seconds since 1970 (1e9 s is 2001); simulated ones since the start.
  return stamp > 1e8 ? "wall-clock time" : "simulated time";
}

constexpr double kMixedClockOffset = 10.0;  // s between the topics' stamp offsets

bool finiteState(const rcbc::VehicleState& s) {
  auto ok = [](double v) { return std::isfinite(v); };
  if (!ok(s.angle) || !ok(s.track_position) || !ok(s.speed_x) || !ok(s.speed_y) || !ok(s.speed_z) ||
      !ok(s.rpm) || !ok(s.distance_raced))
    return false;
  return std::all_of(s.track_edges.begin(), s.track_edges.end(), ok) &&
         std::all_of(s.wheel_spin.begin(), s.wheel_spin.end(), ok);
}

struct TimedState {
  double time;
  int order;  // bag order, to keep the sort stable on equal times
  rcbc::VehicleState::ConstPtr msg;
};
struct TimedCommand {
  double time;
  int order;
  rcbc::VehicleCommand::ConstPtr msg;
};

void skip(VehicleBagReport& r, const std::string& reason) { ++r.skipped_states[reason]; }

}  // namespace

int VehicleBagReport::skipped() const {
  int n = 0;
  for (const auto& [reason, count] : skipped_states) n += count;
  return n;
}

std::string VehicleBagReport::summary() const {
  std::ostringstream os;
  os << "kept " << kept << " of " << states << " states (" << episodes << " episode(s), " << commands
     << " commands)";
  if (clamped) os << ", " << clamped << " with a command clamped into range";
  if (!skipped_states.empty()) {
    os << "; skipped:";
    bool first = true;
    for (const auto& [reason, count] : skipped_states) {
      os << (first ? " " : ", ") << count << " " << reason;
      first = false;
    }
  }
  if (unpaired_commands) os << "; " << unpaired_commands << " command(s) answered no state";
  if (extra_answers) os << "; " << extra_answers << " extra answer(s) ignored";
  return os.str();
}

rcbc::data::DemonstrationDataset readVehicleBag(const std::string& path, const VehiclePairingOptions& options,
                                                VehicleBagReport* report) {
  VehicleBagReport local;
  VehicleBagReport& r = report ? *report : local;
  r = VehicleBagReport{};
  if (!(options.tolerance >= 0.0) || !std::isfinite(options.tolerance))
    throw std::invalid_argument("vehicle demonstration pairing: tolerance must be finite and >= 0");
  rosbag::Bag bag;
  openDemonstrationBag(bag, path);

  std::vector<TimedState> states;
  std::vector<TimedCommand> commands;
  StampOffsets stamp_offsets;
  try {
    std::vector<std::string> topics = demonstrationTopicForms(options.state_topic);
    for (const auto& t : demonstrationTopicForms(options.command_topic)) topics.push_back(t);
    rosbag::View view(bag, rosbag::TopicQuery(topics));
    int order = 0;
    for (const rosbag::MessageInstance& m : view) {
      if (sameTopic(m.getTopic(), options.state_topic)) {
        const auto s = m.instantiate<rcbc::VehicleState>();
        if (!s) throw std::runtime_error(wrongMessageTypeMessage<rcbc::VehicleState>(path, m));
        states.push_back({timeOf(s->header, m.getTime(), options.clock), order++, s});
        stamp_offsets.states.push_back(timeOf(s->header, m.getTime(), PairingClock::Header) -
                                       m.getTime().toSec());
      } else {
        const auto c = m.instantiate<rcbc::VehicleCommand>();
        if (!c) throw std::runtime_error(wrongMessageTypeMessage<rcbc::VehicleCommand>(path, m));
        commands.push_back({timeOf(c->header, m.getTime(), options.clock), order++, c});
        stamp_offsets.commands.push_back(timeOf(c->header, m.getTime(), PairingClock::Header) -
                                         m.getTime().toSec());
      }
    }
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error(corruptDemonstrationBagMessage(path, e.what()));
  }
  r.states = static_cast<int>(states.size());
  r.commands = static_cast<int>(commands.size());
  if (states.empty())
    throw std::runtime_error("demonstration bag " + path + ": no messages on the state topic '" +
                             options.state_topic + "'");
  if (commands.empty())
    throw std::runtime_error("demonstration bag " + path + ": no messages on the command topic '" +
                             options.command_topic + "' (" + std::to_string(r.states) +
                             " states, none answered)");

  const double offset_gap = median(stamp_offsets.commands) - median(stamp_offsets.states);
  if (std::abs(offset_gap) > kMixedClockOffset) {
    const double state_stamp = states.front().msg->header.stamp.toSec();
    const double command_stamp = commands.front().msg->header.stamp.toSec();
    std::ostringstream os;
    os << "states on '" << options.state_topic << "' are stamped in " << clockName(state_stamp) << " (first "
       << rcbc::formatNumber(state_stamp, 10) << " s), commands on '" << options.command_topic << "' in "
       << clockName(command_stamp) << " (first " << rcbc::formatNumber(command_stamp, 10) << " s), "
       << rcbc::formatNumber(std::abs(offset_gap), 4) << " s apart";
    if (options.clock == PairingClock::Header)
      throw std::runtime_error(
          "demonstration bag " + path + ": mixed clocks: " + os.str() +
          ", so no command can be paired with the state it answered. Record with every node on the "
          "simulated clock: roslaunch rcbc torcs.launch use_sim_time:=true (its default) before starting the "
          "drivers, or roslaunch rcbc record_demo.launch; or pair this bag by the time it received each "
          "message (trainer_node ~pairing_clock receive), which is less exact");
    r.warnings.push_back("mixed clocks (" + os.str() + "): paired by the time the bag received each message");
  }
  if (options.clock == PairingClock::Receive)
    r.warnings.push_back(
        "paired by receive time (~pairing_clock receive): a command answers the state received before it "
        "within the tolerance; the transport's delays, not the stamps, decide, so a late answer may be taken "
        "for the next state");

  auto byTime = [](const auto& a, const auto& b) {
    return a.time < b.time || (a.time == b.time && a.order < b.order);
  };
  std::sort(states.begin(), states.end(), byTime);
  std::sort(commands.begin(), commands.end(), byTime);

  rcbc::data::DemonstrationDataset dataset(rcbc::envs::kTorcsObservationSize, rcbc::envs::kTorcsActionSize);
  Eigen::VectorXd obs(rcbc::envs::kTorcsObservationSize), act(rcbc::envs::kTorcsActionSize);
  std::vector<double> kept_times, kept_distance;
  std::size_t c = 0;
  std::ostringstream tol;
  tol << options.tolerance;
  const std::string no_answer = "no answering command within " + tol.str() + " s";
  for (std::size_t i = 0; i < states.size(); ++i) {
    const double t = states[i].time;
    const double window_end = std::min(
        t + options.tolerance, i + 1 < states.size() ? std::nextafter(states[i + 1].time, -1e300) : 1e300);
    while (c < commands.size() && commands[c].time < t) {  // before this state's window: answered nothing
      ++r.unpaired_commands;
      ++c;
    }
    if (c >= commands.size() || commands[c].time > window_end) {
      skip(r, no_answer);
      continue;
    }
    const rcbc::VehicleCommand& command = *commands[c].msg;
    ++c;
    while (c < commands.size() && commands[c].time <= window_end) {
      ++r.extra_answers;
      ++c;
    }
    const rcbc::VehicleState& state = *states[i].msg;
    if (!finiteState(state)) {
      skip(r, "state with a non-finite value");
      continue;
    }
    rcbc::torcs::ScrState scr;
    try {
      scr = fromMsg(state);
    } catch (const std::invalid_argument&) {
      skip(r, "state with the wrong number of range finders or wheels (TorcsEnv needs 19 and 4)");
      continue;
    }
    rcbc::torcs::ScrAction action;
    const CommandCheck check = checkCommand(command, action);
    if (check == CommandCheck::Rejected) {
      skip(r, "answering command with a non-finite value");
      continue;
    }
    if (check == CommandCheck::Clamped) ++r.clamped;
    rcbc::envs::torcsObservation(scr, obs.data());
    act << action.steering, action.throttle, action.brake;
    kept_times.push_back(t);
    kept_distance.push_back(state.distance_raced);
    dataset.add(obs, act, 0.0, false);
    ++r.kept;
  }
  r.unpaired_commands += static_cast<int>(commands.size() - c);
  if (dataset.empty())
    throw std::runtime_error("demonstration bag " + path + ": no usable state/command pair (" + r.summary() +
                             ")");

  // Episode boundaries need the next kept pair, so the flags are set in a second pass.
  rcbc::data::DemonstrationDataset out(dataset.observationSize(), dataset.actionSize());
  for (int k = 0; k < dataset.size(); ++k) {
    const bool last = k + 1 == dataset.size();
    const bool done = last || kept_times[k + 1] - kept_times[k] > options.episode_gap ||
                      kept_distance[k + 1] < kept_distance[k];
    out.add(dataset.observations().col(k), dataset.actions().col(k), 0.0, done);
    if (done) ++r.episodes;
  }
  return out;
}

}  // namespace rcbc_ros

#include "rcbc/ros/transition_bag.h"

#include <rcbc/Transition.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "rcbc/ros/demonstration_bag_file.h"

namespace rcbc_ros {

namespace {
bool allFinite(const std::vector<float>& v) {
  for (float x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}
}  // namespace

rcbc::data::DemonstrationDataset readTransitionBag(const std::string& path, const std::string& topic,
                                                   BagReadReport* report) {
  BagReadReport local;
  BagReadReport& r = report ? *report : local;
  r = BagReadReport{};
  rosbag::Bag bag;
  openDemonstrationBag(bag, path);
  rcbc::data::DemonstrationDataset dataset;
  try {
    rosbag::View view(bag, rosbag::TopicQuery(demonstrationTopicForms(topic)));
    if (view.size() == 0) {
      throw std::runtime_error("demonstration bag " + path + ": no messages on topic '" + topic + "'");
    }
    for (const rosbag::MessageInstance& m : view) {
      ++r.messages;
      const rcbc::Transition::ConstPtr t = m.instantiate<rcbc::Transition>();
      if (!t) {
        throw std::runtime_error(
            wrongMessageTypeMessage(path, topic, m.getDataType(), m.getMD5Sum(),
                                    ros::message_traits::DataType<rcbc::Transition>::value(),
                                    ros::message_traits::MD5Sum<rcbc::Transition>::value()));
      }
      const int obs = static_cast<int>(t->observation.size());
      const int act = static_cast<int>(t->action.size());
      std::string reason;
      if (obs == 0 || act == 0) {
        reason = "empty observation or action";
      } else if (!dataset.empty() && (obs != dataset.observationSize() || act != dataset.actionSize())) {
        reason = "observation/action sizes " + std::to_string(obs) + "/" + std::to_string(act) +
                 " differ from the first message's";
      } else if (!allFinite(t->observation) || !allFinite(t->action) || !std::isfinite(t->reward)) {
        reason = "non-finite value";
      }
      if (!reason.empty()) {
        if (r.skipped++ == 0) r.first_skip_reason = reason;
        continue;
      }
      if (dataset.empty() && dataset.observationSize() == 0)
        dataset = rcbc::data::DemonstrationDataset(obs, act);
      dataset.add(Eigen::VectorXf::Map(t->observation.data(), obs).cast<double>(),
                  Eigen::VectorXf::Map(t->action.data(), act).cast<double>(), t->reward, t->done);
      ++r.kept;
    }
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error(corruptDemonstrationBagMessage(path, e.what()));
  }
  if (dataset.empty()) {
    throw std::runtime_error("demonstration bag " + path + ": no usable Transition on '" + topic + "' (" +
                             std::to_string(r.skipped) + " skipped: " + r.first_skip_reason + ")");
  }
  return dataset;
}

void writeTransitionBag(const std::string& path, const rcbc::data::DemonstrationDataset& dataset,
                        const std::string& topic) {
  const std::string tmp = path + ".tmp";
  {
    rosbag::Bag bag(tmp, rosbag::bagmode::Write);
    bag.setCompression(rosbag::compression::BZ2);
    rcbc::Transition t;
    for (int i = 0; i < dataset.size(); ++i) {
      const ::ros::Time stamp(1.0 + 1e-3 * i);
      t.header.stamp = stamp;
      t.header.seq = i;
      const auto o = dataset.observations().col(i).cast<float>().eval();
      const auto a = dataset.actions().col(i).cast<float>().eval();
      t.observation.assign(o.data(), o.data() + o.size());
      t.action.assign(a.data(), a.data() + a.size());
      t.reward = static_cast<float>(dataset.rewards()[i]);
      t.done = dataset.dones()[i];
      bag.write(topic, stamp, t);
    }
    bag.close();
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace rcbc_ros

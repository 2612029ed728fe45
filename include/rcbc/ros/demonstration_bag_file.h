#pragma once
// Opening demonstration bags for reading, with the errors a user can act on: one home for the
// messages of every demonstration reader (Transition bags, vehicle state/command bags).
#include <ros/message_traits.h>
#include <rosbag/bag.h>
#include <rosbag/message_instance.h>

#include <string>
#include <vector>

namespace rcbc_ros {

// Opens `path` read-only. Throws std::runtime_error naming the file for a missing file, a
// directory, an empty file, a file that is no bag, an unindexed bag (a recorder was killed: the
// `rosbag reindex` hint) or one that cannot be read (cut short: the same hint).
void openDemonstrationBag(rosbag::Bag& bag, const std::string& path);

// The names a recorded topic may carry: rosbag record stores the name as it was typed
// ("demonstration" or "/demonstration"), rosbag::Bag::write whatever it was given; a reader asks
// for both.
std::vector<std::string> demonstrationTopicForms(const std::string& topic);

// The error for a message on `topic` that is not `expected_type` with `expected_md5`: another
// type ("holds std_msgs/String, expected rcbc/Transition"), or the same type name with another
// definition (recorded with another version of the message).
std::string wrongMessageTypeMessage(const std::string& path, const std::string& topic,
                                    const std::string& data_type, const std::string& md5,
                                    const std::string& expected_type, const std::string& expected_md5);

// The error for a rosbag::BagException met while reading messages of an open bag.
std::string corruptDemonstrationBagMessage(const std::string& path, const std::string& what);

// wrongMessageTypeMessage for message type M.
template <class M>
std::string wrongMessageTypeMessage(const std::string& path, const rosbag::MessageInstance& m) {
  return wrongMessageTypeMessage(path, m.getTopic(), m.getDataType(), m.getMD5Sum(),
                                 ros::message_traits::DataType<M>::value(),
                                 ros::message_traits::MD5Sum<M>::value());
}

}  // namespace rcbc_ros

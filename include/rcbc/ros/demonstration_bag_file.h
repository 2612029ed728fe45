#pragma once
// Opening demonstration bags for reading, with the errors a user can act on: one home for the
// messages of every demonstration reader (Transition bags, vehicle state/command bags).
#include <rosbag/bag.h>

#include <string>
#include <vector>

namespace rcbc_ros {

// Opens `path` read-only. Throws std::runtime_error naming the file for a missing file, an
// unindexed bag (a recorder was killed: the `rosbag reindex` hint) or one that cannot be read.
void openDemonstrationBag(rosbag::Bag& bag, const std::string& path);

// The names a recorded topic may carry: rosbag record stores resolved names ("/demonstration"),
// rosbag::Bag::write whatever it was given ("demonstration"); a reader asks for both.
std::vector<std::string> demonstrationTopicForms(const std::string& topic);

// The error for a rosbag::BagException met while reading messages of an open bag.
std::string corruptDemonstrationBagMessage(const std::string& path, const std::string& what);

}  // namespace rcbc_ros

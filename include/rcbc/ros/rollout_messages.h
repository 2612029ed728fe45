#pragma once
// Conversions between the learning core's rollout pieces and the messages of remote collection:
// the policy each iteration (rcbc/PolicyBroadcast), a worker's slice in batches
// (rcbc/RolloutBatch). Every value crosses as it is stored (float32 where the core keeps float,
// float64 where it keeps double), so a slice collected remotely is bit-identical to one collected
// in the trainer's process.
#include <string>
#include <vector>

#include <rcbc/PolicyBroadcast.h>
#include <rcbc/RolloutBatch.h>

#include "rcbc/rl/actor_critic.h"
#include "rcbc/rl/rollout.h"

namespace rcbc_ros {

using Policy = rcbc::rl::Policy;

// The policy's layout as a checkpoint image (network sizes, spaces, normaliser clip): sent once
// to a joining worker; policyFromLayout() rebuilds it there (std::runtime_error if damaged).
std::vector<std::uint8_t> policyLayout(const Policy& policy);
Policy policyFromLayout(const std::vector<std::uint8_t>& image);

// The iteration's parameters and normaliser statistics into msg (the rest of msg is left as is),
// and back into a policy of the same layout (std::invalid_argument naming what does not fit).
void fillPolicyState(const Policy& policy, rcbc::PolicyBroadcast& msg);
void applyPolicyState(const rcbc::PolicyBroadcast& msg, Policy& policy);

// A slice in batches of at most batch_steps steps (the last carries the episodes and sums).
std::vector<rcbc::RolloutBatch> sliceBatches(const rcbc::rl::RolloutSlice& slice, int batch_steps);

// Reassembles one slice from its batches, checking each against the sizes the trainer expects.
class SliceAssembly {
 public:
  SliceAssembly() = default;
  // For steps [begin, end) of a policy with these sizes.
  SliceAssembly(int begin, int end, int input_size, int action_size, int observation_size,
                std::size_t metrics);
  // Adds the next batch; std::invalid_argument naming the field when it does not fit (out of
  // order, wrong sizes). True once the slice is complete.
  bool add(const rcbc::RolloutBatch& batch);
  bool complete() const { return complete_; }
  rcbc::rl::RolloutSlice& slice() { return slice_; }

 private:
  rcbc::rl::RolloutSlice slice_;
  int next_ = 0;  // the first step not received yet
  int input_size_ = 0, action_size_ = 0, observation_size_ = 0;
  bool complete_ = false;
};

}  // namespace rcbc_ros

// The messages of remote collection: a slice cut into RolloutBatch messages, serialized as ROS
// sends them and reassembled, is the slice bit for bit (whatever the batch size, with the
// tabular multipliers' observation states); batches out of order or of the wrong size are
// refused; the policy state survives the broadcast exactly.
#include <gtest/gtest.h>
#include <ros/serialization.h>

#include <cstring>
#include <stdexcept>

#include "rcbc/common/random.h"
#include "rcbc/envs/env_factory.h"
#include "rcbc/ros/rollout_messages.h"

namespace {

constexpr int kInput = 5, kAction = 2, kObservation = 5;

template <typename A, typename B>
bool sameBits(const A& a, const B& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a.data()[0])) == 0;
}

// A slice of steps [100, 100 + n) with every field filled with distinct values.
rcbc::rl::RolloutSlice filledSlice(int n) {
  rcbc::rl::RolloutSlice s;
  s.reset(100, 100 + n, kInput, kAction, kObservation, 2, false);
  s.steps.inputs.setRandom();
  s.steps.actions.setRandom();
  for (auto* r :
       {&s.steps.log_probs, &s.steps.values, &s.steps.next_values, &s.steps.rewards, &s.steps.env_rewards})
    r->head(n).setRandom();
  s.observations.setRandom();
  s.observed = n;
  for (int t = 0; t < n; ++t) {
    s.steps.terminated[t] = t % 7 == 0;
    s.steps.truncated[t] = t % 11 == 0;
    s.steps.discrete_states[t] = t % 3 == 0 ? -1 : t;  // some steps without a state
    s.steps.episode_ids[t] = 1000 + t / 9;
    s.pair_alpha[t] = 0.1 * t;
    if (s.steps.discrete_states[t] >= 0)
      s.observation_states.emplace_back(rcbc::rl::observationKey(s.observations.col(t)), t);
  }
  s.finished.push_back({1000, -3.5, -2.25, 9, 0.4, 0.0});
  s.finished.push_back({1001, 7.0, 6.5, 9, 0.6, 1.5});
  s.metric_sums = {0.125, -4.0};
  s.divergences = 2;
  return s;
}

// Through ROS's serialization, as a subscriber receives it.
rcbc::RolloutBatch overTheWire(const rcbc::RolloutBatch& b) {
  const ros::SerializedMessage m = ros::serialization::serializeMessage(b);
  rcbc::RolloutBatch out;
  ros::serialization::deserializeMessage(m, out);
  return out;
}

}  // namespace

TEST(RolloutMessages, SliceSurvivesBatchingAndSerializationBitForBit) {
  const rcbc::rl::RolloutSlice in = filledSlice(37);
  for (int batch_steps : {1, 10, 37, 1024}) {
    const auto batches = rcbc_ros::sliceBatches(in, batch_steps);
    EXPECT_EQ(batches.size(), static_cast<std::size_t>((37 + batch_steps - 1) / batch_steps));
    rcbc_ros::SliceAssembly assembly(100, 137, kInput, kAction, kObservation, 2);
    for (std::size_t i = 0; i < batches.size(); ++i)
      EXPECT_EQ(assembly.add(overTheWire(batches[i])), i + 1 == batches.size()) << "batch " << i;
    const rcbc::rl::RolloutSlice& out = assembly.slice();
    SCOPED_TRACE("batch_steps " + std::to_string(batch_steps));
    EXPECT_TRUE(sameBits(in.steps.inputs, out.steps.inputs));
    EXPECT_TRUE(sameBits(in.steps.actions, out.steps.actions));
    EXPECT_TRUE(sameBits(in.steps.log_probs, out.steps.log_probs));
    EXPECT_TRUE(sameBits(in.steps.values, out.steps.values));
    EXPECT_TRUE(sameBits(in.steps.next_values, out.steps.next_values));
    EXPECT_TRUE(sameBits(in.steps.rewards, out.steps.rewards));
    EXPECT_TRUE(sameBits(in.steps.env_rewards, out.steps.env_rewards));
    EXPECT_EQ(in.steps.terminated, out.steps.terminated);
    EXPECT_EQ(in.steps.truncated, out.steps.truncated);
    EXPECT_EQ(in.steps.discrete_states, out.steps.discrete_states);
    EXPECT_EQ(in.steps.episode_ids, out.steps.episode_ids);
    EXPECT_EQ(in.pair_alpha, out.pair_alpha);
    EXPECT_EQ(out.observed, 37);
    EXPECT_TRUE(sameBits(in.observations, out.observations));
    EXPECT_EQ(in.observation_states, out.observation_states);
    ASSERT_EQ(out.finished.size(), 2u);
    EXPECT_EQ(out.finished[1].id, 1001);
    EXPECT_EQ(out.finished[1].discounted_return, 6.5);
    EXPECT_EQ(out.finished[1].old_start_value, 1.5);
    EXPECT_EQ(in.metric_sums, out.metric_sums);
    EXPECT_EQ(out.divergences, 2);
  }
}

TEST(RolloutMessages, BatchesOutOfOrderOrOfTheWrongSizeAreRefused) {
  const auto batches = rcbc_ros::sliceBatches(filledSlice(20), 10);
  ASSERT_EQ(batches.size(), 2u);
  {
    rcbc_ros::SliceAssembly assembly(100, 120, kInput, kAction, kObservation, 2);
    EXPECT_THROW(assembly.add(batches[1]), std::invalid_argument);  // the second first
  }
  {
    rcbc_ros::SliceAssembly assembly(100, 120, kInput, kAction, kObservation, 2);
    rcbc::RolloutBatch short_inputs = batches[0];
    short_inputs.inputs.pop_back();
    EXPECT_THROW(assembly.add(short_inputs), std::invalid_argument);
  }
  {
    rcbc_ros::SliceAssembly other_slice(0, 20, kInput, kAction, kObservation, 2);
    EXPECT_THROW(other_slice.add(batches[0]), std::invalid_argument);
  }
  {
    rcbc_ros::SliceAssembly assembly(100, 120, kInput, kAction, kObservation, 3);  // the env has 3 metrics
    EXPECT_FALSE(assembly.add(batches[0]));
    EXPECT_THROW(assembly.add(batches[1]), std::invalid_argument);
  }
}

TEST(RolloutMessages, PolicyStateCrossesTheBroadcastExactly) {
  auto env = rcbc::envs::makeEnv("inverted_pendulum", {}, RCBC_SOURCE_DIR);
  rcbc::Rng rng(3);
  rcbc::rl::Policy trained(env->observationSpace(), env->actionSpace(), {}, rng);
  trained.parameters().setRandom();
  for (int i = 0; i < 50; ++i) trained.normalizer().update(Eigen::VectorXd::Random(4));
  rcbc::rl::Policy worker = rcbc_ros::policyFromLayout(rcbc_ros::policyLayout(trained));
  rcbc::PolicyBroadcast msg;
  rcbc_ros::fillPolicyState(trained, msg);
  const ros::SerializedMessage m = ros::serialization::serializeMessage(msg);
  rcbc::PolicyBroadcast received;
  ros::serialization::deserializeMessage(m, received);
  rcbc_ros::applyPolicyState(received, worker);
  EXPECT_TRUE(sameBits(trained.parameters(), worker.parameters()));
  EXPECT_EQ(trained.normalizer().count(), worker.normalizer().count());
  EXPECT_TRUE(sameBits(trained.normalizer().mean(), worker.normalizer().mean()));
  EXPECT_TRUE(sameBits(trained.normalizer().m2(), worker.normalizer().m2()));
  // The same action and value from the same input and stream.
  Eigen::MatrixXf input;
  trained.makeInputs(Eigen::VectorXd::Constant(4, 0.3), 1.0, input);
  Eigen::MatrixXf input_w;
  worker.makeInputs(Eigen::VectorXd::Constant(4, 0.3), 1.0, input_w);
  EXPECT_TRUE(sameBits(input, input_w));
  msg.parameters.pop_back();
  EXPECT_THROW(rcbc_ros::applyPolicyState(msg, worker), std::invalid_argument);
}

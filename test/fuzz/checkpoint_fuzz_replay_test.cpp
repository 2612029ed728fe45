// Feeds every file of the checkpoint seed corpus (and every crash input kept there) to the
// checkpoint fuzz target, plus checkpoints freshly written by the real classes in both of the
// target's input forms, so the corpus runs with each test build, with or without libFuzzer.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "corpus_replay.h"
#include "rcbc/envs/env_factory.h"
#include "rcbc/rl/actor_critic.h"
#include "rcbc/rl/trainer.h"

namespace {
// The target's second form: [metadata count, tensor count] + the body of a file image.
std::string bodyForm(const rcbc::nn::Checkpoint& cp) {
  const std::string image = cp.serialize();
  std::string out;
  out.push_back(static_cast<char>(cp.metadata().size()));
  out.push_back(static_cast<char>(cp.tensors().size()));
  return out + image.substr(32);
}
}  // namespace

TEST(CheckpointLoaderFuzzCorpus, EveryInputKeepsTheInvariants) {
  const std::filesystem::path dir = RCBC_FUZZ_CORPUS_DIR;
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  const int files = replayCorpus(dir);
  EXPECT_GE(files, 6) << "the seed corpus in " << dir << " looks incomplete";
}

TEST(CheckpointLoaderFuzzCorpus, FreshCheckpointsOfEveryKindKeepTheInvariants) {
  // A real Trainer checkpoint (policy, multiplier, Adam state) and a bare Box policy, in both
  // input forms; the body form's counts fit a byte for these small checkpoints.
  auto env = rcbc::envs::makeEnv("gridworld", {}, RCBC_SOURCE_DIR);
  rcbc::rl::TrainerConfig config;
  config.policy.hidden_sizes = {4};
  rcbc::rl::Trainer trainer(*env, config);
  const auto path = std::filesystem::temp_directory_path() / "rcbc_fuzz_replay_trainer.ckpt";
  trainer.save(path.string());
  const auto trainer_cp = rcbc::nn::Checkpoint::load(path.string());
  std::filesystem::remove(path);

  rcbc::Rng rng(1);
  rcbc::rl::ActorCriticConfig pc;
  pc.hidden_sizes = {3, 2};
  pc.alpha_conditioned = true;
  rcbc::rl::Policy policy(
      rcbc::envs::Space::box(Eigen::VectorXd::Constant(5, -1), Eigen::VectorXd::Constant(5, 1)),
      rcbc::envs::Space::box(Eigen::Vector2d(-1, 0), Eigen::Vector2d(1, 1)), pc, rng);
  rcbc::nn::Checkpoint policy_cp;
  policy.save(policy_cp, "policy/");

  for (const rcbc::nn::Checkpoint* cp : {&trainer_cp, static_cast<const rcbc::nn::Checkpoint*>(&policy_cp)}) {
    ASSERT_LT(cp->metadata().size(), 256u);
    feedFuzzTarget(cp->serialize(), "fresh file image");
    feedFuzzTarget(bodyForm(*cp), "fresh body form");
  }
}

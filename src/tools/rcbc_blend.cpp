// rcbc_blend: one alpha-conditioned policy from two fixed-alpha ones (ActorNetwork's alpha
// blend): the actor's alpha = 0 head is ALPHA0's actor, its alpha = 1 head, the critic, the
// log-std and the observation normaliser are ALPHA1's (ALPHA0's normaliser is folded into its
// head). At alpha 0 the policy drives as ALPHA0, at 1 as ALPHA1, in between it mixes their
// actions. The threshold of each alpha is ALPHA1's r_base + alpha (r_max - r_base).
//
//   rosrun rcbc rcbc_blend runs/rcbc_best.ckpt runs/rcbc_speed_best.ckpt -o runs/rcbc_conditioned.ckpt
#include <iostream>
#include <string>
#include <vector>

#include "rcbc/nn/checkpoint.h"
#include "rcbc/rl/actor_critic.h"
#include "rcbc/tools/command_line.h"

int main(int argc, char** argv) {
  CLI::App app{
      "One alpha-conditioned policy from two fixed-alpha checkpoints of the same env and network: "
      "alpha 0 drives as the first, alpha 1 as the second, an alpha between them mixes their actions.",
      "rcbc_blend"};
  std::string alpha0_path, alpha1_path, output;
  std::vector<double> alphas{0.0, 0.2, 0.4, 0.6, 0.8, 1.0};
  double start_alpha = 0.0;
  app.add_option("alpha0", alpha0_path, "checkpoint for alpha = 0 (e.g. the comfort end)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("alpha1", alpha1_path, "checkpoint for alpha = 1 (e.g. the speed end)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("-o,--output", output, "checkpoint to write")->required();
  app.add_option("--alphas", alphas, "alphas listed as the policy's (policy_node ~status available_alphas)")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--alpha", start_alpha, "alpha the policy starts at (policy_node without ~alpha)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  if (const int status = rcbc::tools::parseCommandLine(app, argc, argv); status >= 0) return status;
  try {
    const rcbc::nn::Checkpoint cp0 = rcbc::nn::Checkpoint::load(alpha0_path);
    const rcbc::nn::Checkpoint cp1 = rcbc::nn::Checkpoint::load(alpha1_path);
    const rcbc::rl::Policy p0 = rcbc::rl::Policy::load(cp0);
    const rcbc::rl::Policy p1 = rcbc::rl::Policy::load(cp1);
    const std::string env0 = cp0.hasMeta("env") ? cp0.meta("env") : "",
                      env1 = cp1.hasMeta("env") ? cp1.meta("env") : "";
    if (env0 != env1)
      throw std::invalid_argument("the checkpoints are of different envs ('" + env0 + "' and '" + env1 +
                                  "')");
    for (const auto* p : {&p0, &p1})
      if (p->config().alpha_conditioned)
        throw std::invalid_argument("give two fixed-alpha checkpoints; " +
                                    std::string(p == &p0 ? alpha0_path : alpha1_path) +
                                    " is alpha-conditioned");
    rcbc::rl::ActorCriticConfig config = p1.config();
    config.alpha_conditioned = true;
    config.alpha_blend = true;
    rcbc::Rng rng(0);  // every weight is copied below
    rcbc::rl::Policy blend(p1.observationSpace(), p1.actionSpace(), config, rng);
    blend.copyNetworkFrom(p1);
    try {
      blend.copyHeadFrom(p0, 0);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(alpha0_path + " does not fit " + alpha1_path + ": " + e.what());
    }
    blend.setAlpha(start_alpha);

    rcbc::nn::Checkpoint out;
    blend.save(out, "policy/");
    for (const char* key : {"env", "algorithm", "seed", "r_base", "r_max", "multiplier_kind"})
      if (cp1.hasMeta(key)) out.setMeta(key, cp1.meta(key));
    const double r_base = cp1.hasMeta("r_base") ? cp1.metaDouble("r_base") : 0.0;
    const double r_max = cp1.hasMeta("r_max") ? cp1.metaDouble("r_max") : 0.0;
    out.setMeta("alpha", start_alpha);
    out.setMeta("threshold", r_base + start_alpha * (r_max - r_base));
    out.setMeta("alpha_conditioned", "true");
    std::string list;
    for (double a : alphas) list += (list.empty() ? "" : ",") + std::to_string(a);
    out.setMeta("alpha_samples", list);
    out.setMeta("alpha_sampling", "list");
    out.setMeta("blend_alpha0", alpha0_path);
    out.setMeta("blend_alpha1", alpha1_path);
    out.save(output);
    std::cout << "rcbc_blend: wrote " << output << ": alpha 0 = " << alpha0_path
              << ", alpha 1 = " << alpha1_path << "; threshold " << r_base << " + alpha x "
              << (r_max - r_base) << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "rcbc_blend: " << e.what() << "\n";
    return 1;
  }
}

// Runs a paper-reproduction experiment from a YAML file: methods x demonstration variants x
// seeds, one trainer per run, runs spread over the machine's cores. Writes per run a CSV of
// per-iteration statistics, a checkpoint, and one row of summary.csv with the final
// deterministic evaluation (return, metrics and, for discrete envs, the visited path).
//
//   rosrun rcbc rcbc_experiment config/experiments/gridworld.yaml [--output DIR] [--jobs N]
//          [--seeds 1,2] [--methods ppo,rcbc_a0.4] [--iterations N] [--quiet]
//
// The YAML layout is documented in config/experiments/gridworld.yaml; a method may also carry
// `shaping: {metric, weight, scale}` (the PPO+RS bonus, rcbc::envs::makeDistanceShaping).
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "rcbc/common/writable_directory.h"
#include "rcbc/envs/env_factory.h"
#include "rcbc/rl/algorithm.h"
#include "rcbc/rl/trainer.h"
#include "rcbc/rl/trainer_options.h"
#include "rcbc/rl_io/iteration_csv.h"
#include "rcbc/ros/transition_bag.h"
#include "rcbc/tools/command_line.h"
#include "rcbc/tools/yaml_options.h"

namespace fs = std::filesystem;
using rcbc::rl_io::csvNumber;

namespace {

struct Variant {
  std::string name = "clean";
  int negate = 0;  // pairs whose actions are negated (the paper's noisy demonstration)
};

struct Method {
  std::string name;
  std::map<std::string, std::string> options;  // dotted trainer options
  std::string pretrained;                      // method whose checkpoint this one corrects (Eq. 7)
  // PPO+RS bonus (rcbc::envs::makeDistanceShaping); empty metric: none.
  std::string shaping_metric;
  double shaping_weight = 1.0;
  double shaping_scale = 1.0;
  bool uses_demonstrations = false;
  int iterations = 0;  // > 0: this method's own budget (e.g. the alpha-conditioned policy's)
};

struct Run {
  const Method* method;
  const Variant* variant;
  std::uint64_t seed;
  std::string id() const { return method->name + "__" + variant->name + "__seed" + std::to_string(seed); }
};

struct Experiment {
  std::string name;
  std::string env_name;
  rcbc::envs::EnvOptions env_options;
  std::string bag;
  std::string topic = rcbc_ros::kDefaultTransitionTopic;
  std::vector<Variant> variants;
  std::vector<std::uint64_t> seeds;
  std::vector<Method> methods;
  int iterations = 10;
  int eval_every = 0;  // > 0: deterministic evaluation every N iterations (CSV columns eval_*)
  int eval_episodes = 1;
  int eval_max_steps = 0;
  // Frontier: after training, an alpha-conditioned policy is evaluated at each of
  // these alphas, a fixed-alpha RCBC policy at its own; one row each in frontier.csv.
  std::vector<double> eval_alphas;
};

Experiment loadExperiment(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("experiment file " + path + ": " + e.what());
  }
  auto need = [&](const char* key) {
    if (!root[key])
      throw std::runtime_error("experiment file " + path + ": missing required key '" + key + "'");
    return root[key];
  };
  Experiment x;
  x.name = need("name").as<std::string>();
  const YAML::Node env = need("env");
  x.env_name = env["name"].as<std::string>();
  for (const auto& kv : env) {
    if (kv.first.as<std::string>() != "name")
      x.env_options[kv.first.as<std::string>()] = kv.second.as<std::string>();
  }
  if (root["demonstrations"]) {
    x.bag = root["demonstrations"]["bag"].as<std::string>();
    if (root["demonstrations"]["topic"]) x.topic = root["demonstrations"]["topic"].as<std::string>();
    if (root["demonstrations"]["variants"]) {
      for (const auto& v : root["demonstrations"]["variants"]) {
        x.variants.push_back({v["name"].as<std::string>(), v["negate"] ? v["negate"].as<int>() : 0});
      }
    }
  }
  if (x.variants.empty()) x.variants.push_back(Variant{});
  for (const auto& s : need("seeds")) x.seeds.push_back(s.as<std::uint64_t>());
  x.iterations = need("iterations").as<int>();
  if (root["evaluation"]) {
    const auto e = root["evaluation"];
    if (e["every"]) x.eval_every = e["every"].as<int>();
    if (e["episodes"]) x.eval_episodes = e["episodes"].as<int>();
    if (e["max_steps"]) x.eval_max_steps = e["max_steps"].as<int>();
    if (e["alphas"]) {
      for (const auto& a : e["alphas"]) {
        const double v = a.as<double>();
        if (!std::isfinite(v) || v < 0)
          throw std::runtime_error("experiment file " + path + ": evaluation.alphas holds " +
                                   a.as<std::string>() + "; each alpha must be finite and >= 0");
        x.eval_alphas.push_back(v);
      }
    }
  }
  std::map<std::string, std::string> common;
  if (root["common"]) rcbc::tools::flattenYaml(root["common"], "", common);
  for (const auto& m : need("methods")) {
    Method method;
    method.name = m["name"].as<std::string>();
    method.options = common;
    for (const auto& kv : m) {
      const std::string key = kv.first.as<std::string>();
      if (key == "name") continue;
      if (key == "iterations") {
        method.iterations = kv.second.as<int>();
        continue;
      }
      if (key == "pretrained") {
        method.pretrained = kv.second.as<std::string>();
        continue;
      }
      if (key == "shaping") {
        method.shaping_metric = kv.second["metric"].as<std::string>();
        if (kv.second["weight"]) method.shaping_weight = kv.second["weight"].as<double>();
        if (kv.second["scale"]) method.shaping_scale = kv.second["scale"].as<double>();
        continue;
      }
      std::map<std::string, std::string> own;
      rcbc::tools::flattenYaml(kv.second, key + ".", own);
      for (auto& [k, v] : own) method.options[k] = v;
    }
    // Validate now: a typo fails before hours of training, naming the method.
    rcbc::rl::TrainerConfig probe;
    for (const auto& [k, v] : method.options) {
      try {
        rcbc::rl::setTrainerOption(probe, k, v);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error("experiment file " + path + ", method '" + method.name + "': " + e.what());
      }
    }
    method.uses_demonstrations = rcbc::rl::needsDemonstrations(probe.algorithm);
    x.methods.push_back(method);
  }
  for (const auto& m : x.methods) {
    if (m.pretrained.empty()) continue;
    bool found = false;
    for (const auto& other : x.methods) found |= other.name == m.pretrained && other.pretrained.empty();
    if (!found) {
      throw std::runtime_error("experiment file " + path + ", method '" + m.name + "': pretrained method '" +
                               m.pretrained + "' is not a method of this file (or corrects another itself)");
    }
  }
  if (x.bag.empty()) {
    for (const auto& m : x.methods) {
      if (m.uses_demonstrations) {
        throw std::runtime_error("experiment file " + path + ": method '" + m.name +
                                 "' needs demonstrations: add demonstrations.bag");
      }
    }
  }
  return x;
}

class ExperimentRunner {
 public:
  ExperimentRunner(Experiment x, std::string base_dir, fs::path out, bool quiet)
      : x_(std::move(x)), base_dir_(std::move(base_dir)), out_(std::move(out)), quiet_(quiet) {}

  int run(int jobs) {
    fs::create_directories(out_ / "runs");
    if (!x_.bag.empty()) {
      const std::string bag =
          fs::path(x_.bag).is_absolute() ? x_.bag : (fs::path(base_dir_) / x_.bag).string();
      rcbc_ros::BagReadReport report;
      clean_ = rcbc_ros::readTransitionBag(bag, x_.topic, &report);
      std::cout << "demonstrations: " << report.kept << " pairs in " << clean_.numEpisodes()
                << " episode(s) from " << bag
                << (report.skipped
                        ? ", skipped " + std::to_string(report.skipped) + ": " + report.first_skip_reason
                        : "")
                << "\n";
      for (const auto& v : x_.variants) {
        demos_[v.name] = v.negate > 0 ? clean_.withNegatedActions(v.negate, 12345) : clean_;
      }
    }
    std::vector<Run> first, second;
    for (const auto& m : x_.methods) {
      for (const auto& v : x_.variants) {
        // A method that ignores demonstrations runs once, under the first variant.
        if (!m.uses_demonstrations && &v != &x_.variants.front()) continue;
        for (auto s : x_.seeds) (m.pretrained.empty() ? first : second).push_back({&m, &v, s});
      }
    }
    total_ = static_cast<int>(first.size() + second.size());
    std::cout << "experiment " << x_.name << ": " << total_ << " runs (" << x_.methods.size() << " methods, "
              << x_.variants.size() << " demonstration variants, " << x_.seeds.size() << " seeds, "
              << x_.iterations << " iterations each) on " << jobs << " worker(s); output in " << out_.string()
              << std::endl;
    summary_.open(out_ / "summary.csv");
    summary_ << "method,variant,seed,iterations,env_steps,seconds,run_seconds,final_train_return,eval_return,"
                "eval_length";
    if (!x_.eval_alphas.empty()) frontier_.open(out_ / "frontier.csv");
    start_ = std::chrono::steady_clock::now();
    runAll(first, jobs);
    runAll(second, jobs);
    const double seconds = elapsed();
    std::cout << "experiment " << x_.name << ": " << done_ << "/" << total_ << " runs finished, " << failed_
              << " failed, in " << std::fixed << std::setprecision(1) << seconds << " s; summary "
              << (out_ / "summary.csv").string() << std::endl;
    return failed_ == 0 ? 0 : 1;
  }

 private:
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  void runAll(const std::vector<Run>& runs, int jobs) {
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> workers;
    for (int j = 0; j < std::max(1, jobs); ++j) {
      workers.emplace_back([&] {
        for (std::size_t i = next++; i < runs.size(); i = next++) {
          try {
            runOne(runs[i]);
          } catch (const std::exception& e) {
            std::lock_guard<std::mutex> lock(mutex_);
            ++failed_;
            std::cerr << "run " << runs[i].id() << " failed: " << e.what() << std::endl;
          }
        }
      });
    }
    for (auto& w : workers) w.join();
  }

  void runOne(const Run& run) {
    rcbc::rl::TrainerConfig config;
    for (const auto& [k, v] : run.method->options) rcbc::rl::setTrainerOption(config, k, v);
    config.seed = run.seed;
    if (!run.method->pretrained.empty()) {
      config.rcbc.correction_checkpoint = (out_ / "runs" /
                                           (run.method->pretrained + "__" + x_.variants.front().name +
                                            "__seed" + std::to_string(run.seed) + ".ckpt"))
                                              .string();
    }
    auto env = rcbc::envs::makeEnv(x_.env_name, x_.env_options, base_dir_);
    auto eval_env = rcbc::envs::makeEnv(x_.env_name, x_.env_options, base_dir_);
    if (!run.method->shaping_metric.empty()) {
      config.reward_shaping = rcbc::envs::makeDistanceShaping(
          *env, run.method->shaping_metric, run.method->shaping_weight, run.method->shaping_scale);
    }
    const rcbc::data::DemonstrationDataset* demo =
        run.method->uses_demonstrations ? &demos_.at(run.variant->name) : nullptr;
    rcbc::rl::Trainer trainer(*env, config, demo);
    const auto run_start = std::chrono::steady_clock::now();

    const std::string id = run.id();
    std::ofstream csv(out_ / "runs" / (id + ".csv"));
    const auto metric_names = env->metricNames();
    csv << rcbc::rl_io::iterationCsvHeader(metric_names);
    if (x_.eval_every > 0) {
      csv << ",eval_return";
      for (const auto& m : metric_names) csv << ",eval_" << m;
    }
    csv << "\n";
    rcbc::rl::IterationStats stats;
    const int iterations = run.method->iterations > 0 ? run.method->iterations : x_.iterations;
    for (int it = 1; it <= iterations; ++it) {
      stats = trainer.iterate();
      csv << rcbc::rl_io::iterationCsvRow(stats);
      if (x_.eval_every > 0) {
        if (it % x_.eval_every == 0 || it == iterations) {
          const auto e = trainer.evaluate(*eval_env, x_.eval_episodes, rcbc::deriveSeed(run.seed, 1000 + it),
                                          x_.eval_max_steps);
          csv << "," << csvNumber(e.meanReturn());
          for (std::size_t m = 0; m < metric_names.size(); ++m) {
            double sum = 0;
            for (const auto& ep : e.metric_means) sum += ep[m];
            csv << "," << csvNumber(e.metric_means.empty() ? NAN : sum / e.metric_means.size());
          }
        } else {
          for (std::size_t m = 0; m <= metric_names.size(); ++m) csv << ",";
        }
      }
      csv << "\n";
    }
    csv.close();
    // This run's training time (wall; with --jobs N runs share the cores).
    const double run_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
    trainer.save((out_ / "runs" / (id + ".ckpt")).string(),
                 {{"experiment", x_.name}, {"method", run.method->name}, {"variant", run.variant->name}});
    const std::uint64_t final_seed = rcbc::deriveSeed(run.seed, 999);
    const auto final_eval = trainer.evaluate(*eval_env, x_.eval_episodes, final_seed, x_.eval_max_steps);
    const auto frontier = evaluateFrontier(trainer, config, *eval_env, final_seed, final_eval);

    std::lock_guard<std::mutex> lock(mutex_);
    if (frontier_.is_open()) {
      if (!frontier_header_done_) {
        frontier_ << "method,variant,seed,alpha,threshold,eval_return";
        for (const auto& m : metric_names) frontier_ << ",eval_" << m;
        frontier_ << ",path\n";
        frontier_header_done_ = true;
      }
      for (const auto& [alpha, e] : frontier) {
        frontier_ << run.method->name << "," << run.variant->name << "," << run.seed << ","
                  << csvNumber(alpha) << "," << csvNumber(rcbc::rl::rewardThreshold(config.rcbc, alpha)) << ","
                  << csvNumber(e.meanReturn());
        writeMetricMeans(frontier_, e, metric_names.size());
        writePath(frontier_, e, *eval_env);
        frontier_ << "\n";
      }
      frontier_ << std::flush;
    }
    if (!header_done_) {
      for (const auto& m : metric_names) summary_ << ",eval_" << m;
      summary_ << ",path\n";
      header_done_ = true;
    }
    summary_ << run.method->name << "," << run.variant->name << "," << run.seed << "," << stats.iteration
             << "," << stats.env_steps << "," << csvNumber(elapsed()) << "," << csvNumber(run_seconds) << ","
             << csvNumber(stats.mean_episode_return) << "," << csvNumber(final_eval.meanReturn()) << ","
             << (final_eval.lengths.empty() ? 0 : final_eval.lengths.front());
    writeMetricMeans(summary_, final_eval, metric_names.size());
    writePath(summary_, final_eval, *eval_env);
    summary_ << "\n" << std::flush;
    ++done_;
    if (!quiet_) {
      std::cout << "[" << std::setw(3) << done_ << "/" << total_ << "] " << std::left << std::setw(36) << id
                << std::right << " eval return " << std::setw(8) << csvNumber(final_eval.meanReturn())
                << "  lambda " << std::setw(8) << csvNumber(stats.lambda) << "  " << std::fixed
                << std::setprecision(1) << elapsed() << " s" << std::defaultfloat << std::endl;
    }
  }

  // (alpha, evaluation) pairs of the frontier: every evaluation.alphas entry for an
  // alpha-conditioned policy, the own alpha for a fixed-alpha RCBC run, nothing otherwise.
  std::vector<std::pair<double, rcbc::rl::EvaluationResult>> evaluateFrontier(
      rcbc::rl::Trainer& trainer, const rcbc::rl::TrainerConfig& config, rcbc::envs::Env& env,
      std::uint64_t eval_seed, const rcbc::rl::EvaluationResult& final_eval) {
    std::vector<std::pair<double, rcbc::rl::EvaluationResult>> out;
    if (x_.eval_alphas.empty() || config.algorithm != "rcbc") return out;
    // The final evaluation's seed at every alpha (the frontier compares policies, not resets),
    // so the evaluation at the trained alpha is the final one.
    const double trained_alpha = trainer.alpha();
    if (!trainer.policy().config().alpha_conditioned) {
      out.emplace_back(trained_alpha, final_eval);
      return out;
    }
    for (double a : x_.eval_alphas) {
      if (a == trained_alpha) {
        out.emplace_back(a, final_eval);
        continue;
      }
      trainer.setAlpha(a);
      out.emplace_back(a, trainer.evaluate(env, x_.eval_episodes, eval_seed, x_.eval_max_steps));
    }
    trainer.setAlpha(trained_alpha);
    return out;
  }

  static void writeMetricMeans(std::ostream& out, const rcbc::rl::EvaluationResult& e, std::size_t metrics) {
    for (std::size_t m = 0; m < metrics; ++m) {
      double sum = 0;
      for (const auto& ep : e.metric_means) sum += ep[m];
      out << "," << csvNumber(e.metric_means.empty() ? NAN : sum / e.metric_means.size());
    }
  }

  // Paths only for discrete envs (a continuous env's path is all -1 and marks no cell).
  static void writePath(std::ostream& out, const rcbc::rl::EvaluationResult& e, const rcbc::envs::Env& env) {
    out << ",";
    if (e.paths.empty() || env.numDiscreteStates() <= 0) return;
    for (std::size_t i = 0; i < e.paths.front().size(); ++i) out << (i ? " " : "") << e.paths.front()[i];
  }

  Experiment x_;
  std::string base_dir_;
  fs::path out_;
  bool quiet_;
  rcbc::data::DemonstrationDataset clean_;
  std::map<std::string, rcbc::data::DemonstrationDataset> demos_;
  std::ofstream summary_;
  bool header_done_ = false;
  std::ofstream frontier_;
  bool frontier_header_done_ = false;
  std::mutex mutex_;
  int total_ = 0, done_ = 0, failed_ = 0;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Runs a paper-reproduction experiment: methods x demonstration variants x seeds from one YAML "
      "file, one trainer per run, spread over the cores; writes runs/*.csv, checkpoints and "
      "summary.csv.",
      "rcbc_experiment"};
  std::string file, output;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int iterations = 0;
  std::vector<std::uint64_t> seeds;
  std::vector<std::string> methods;
  bool quiet = false;
  app.add_option("experiment", file,
                 "experiment YAML (layout documented in config/experiments/gridworld.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--output", output, "output directory (default: results/NAME)");
  app.add_option("--jobs", jobs, "runs at once")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--iterations", iterations, "one iteration budget for every method (a quick run)")
      ->check(CLI::PositiveNumber);
  app.add_option("--seeds", seeds, "seeds to run, e.g. 1,2")->delimiter(',')->check(CLI::NonNegativeNumber);
  app.add_option("--methods", methods, "methods to run, e.g. ppo,rcbc_a0.4")->delimiter(',');
  app.add_flag("--quiet", quiet, "no line per finished run");
  if (const int status = rcbc::tools::parseCommandLine(app, argc, argv); status >= 0) return status;
  try {
    Experiment x = loadExperiment(file);
    // Package directory: relative paths in the YAML (layouts, bags) are taken from it.
    std::string base_dir = fs::absolute(file).parent_path().parent_path().parent_path().string();
    if (const char* dir = std::getenv("RCBC_PACKAGE_DIR")) base_dir = dir;
    const fs::path out = output.empty() ? fs::path("results") / x.name : fs::path(output);
    if (iterations > 0) {
      x.iterations = iterations;
      for (auto& m : x.methods) m.iterations = 0;  // one budget for a quick run
    }
    if (!seeds.empty()) x.seeds = seeds;
    if (!methods.empty()) {
      std::vector<Method> kept;
      for (const auto& m : x.methods) {
        if (std::find(methods.begin(), methods.end(), m.name) != methods.end()) kept.push_back(m);
      }
      if (kept.empty()) throw std::runtime_error("--methods matches no method of " + file);
      x.methods = kept;
    }
    if (const std::string why = rcbc::directoryUnwritableReason(out.string()); !why.empty())
      throw std::runtime_error("--output " + out.string() + ": " + why +
                               "; give a directory you can write to");
    ExperimentRunner runner(std::move(x), base_dir, out, quiet);
    return runner.run(jobs);
  } catch (const std::exception& e) {
    std::cerr << "rcbc_experiment: " << e.what() << std::endl;
    return 1;
  }
}

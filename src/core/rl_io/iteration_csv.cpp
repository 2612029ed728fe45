#include "rcbc/rl_io/iteration_csv.h"

#include <cmath>
#include <functional>
#include <utility>

#include "rcbc/common/number_format.h"

namespace rcbc::rl_io {

namespace {

using Stats = rcbc::rl::IterationStats;

std::string count(long long v) { return std::to_string(v); }

// Column name and how its value is written, in file order.
const std::vector<std::pair<const char*, std::function<std::string(const Stats&)>>>& columns() {
  static const std::vector<std::pair<const char*, std::function<std::string(const Stats&)>>> kColumns = {
      {"iteration", [](const Stats& s) { return count(s.iteration); }},
      {"env_steps", [](const Stats& s) { return count(s.env_steps); }},
      {"episodes", [](const Stats& s) { return count(s.episodes); }},
      {"return", [](const Stats& s) { return csvNumber(s.mean_episode_return); }},
      {"length", [](const Stats& s) { return csvNumber(s.mean_episode_length); }},
      {"alpha", [](const Stats& s) { return csvNumber(s.alpha); }},
      {"threshold", [](const Stats& s) { return csvNumber(s.threshold); }},
      {"lambda", [](const Stats& s) { return csvNumber(s.lambda); }},
      {"constraint", [](const Stats& s) { return csvNumber(s.constraint); }},
      {"bc_loss", [](const Stats& s) { return csvNumber(s.bc_loss); }},
      {"policy_loss", [](const Stats& s) { return csvNumber(s.policy_loss); }},
      {"value_loss", [](const Stats& s) { return csvNumber(s.value_loss); }},
      {"entropy", [](const Stats& s) { return csvNumber(s.entropy); }},
      {"approx_kl", [](const Stats& s) { return csvNumber(s.approx_kl); }},
      {"divergences", [](const Stats& s) { return count(s.divergences); }},
      {"steps_per_second", [](const Stats& s) { return csvNumber(s.steps_per_second); }},
      {"mu", [](const Stats& s) { return csvNumber(s.mu); }},
  };
  return kColumns;
}

}  // namespace

std::string csvNumber(double value) { return rcbc::formatNumber(value, 7); }

std::string iterationCsvHeader(const std::vector<std::string>& metric_names) {
  std::string line;
  for (const auto& column : columns()) line += (line.empty() ? "" : ",") + std::string(column.first);
  for (const auto& m : metric_names) line += "," + m;
  return line;
}

std::string iterationCsvRow(const Stats& stats) {
  std::string line;
  for (const auto& column : columns()) line += (line.empty() ? "" : ",") + column.second(stats);
  for (double v : stats.metric_means) line += "," + csvNumber(v);
  return line;
}

std::string evaluationCsvHeader() {
  return "iteration,env_steps,alpha,threshold,return,length,score,best,lap_steering_sm";
}

std::string evaluationCsvRows(const rcbc::rl::EvaluationRound& round, long long env_steps, bool best) {
  std::string rows;
  for (std::size_t k = 0; k < round.alphas.size(); ++k) {
    rows += std::to_string(round.iteration) + "," + std::to_string(env_steps) + "," +
            csvNumber(round.alphas[k]) + "," + csvNumber(round.thresholds[k]) + "," +
            csvNumber(round.returns[k]) + "," + csvNumber(round.results[k].meanLength()) + "," +
            csvNumber(round.score) + "," + (best ? "1" : "0") + "," +
            csvNumber(k < round.smoothness.size() ? round.smoothness[k] : std::nan("")) + "\n";
  }
  return rows;
}

}  // namespace rcbc::rl_io

#pragma once
// The one schema of the per-iteration CSV (trainer_node's ~log_dir file, rcbc_experiment's
// runs/<id>.csv): a row per rcbc::rl::IterationStats, the fixed columns first, then one column
// per env metric. Tools that add columns (rcbc_experiment's eval_*) append them after these.
#include <string>
#include <vector>

#include "rcbc/rl/checkpoint_selection.h"
#include "rcbc/rl/trainer.h"

namespace rcbc::rl_io {

// The header line (no newline) for an env with these metric names.
std::string iterationCsvHeader(const std::vector<std::string>& metric_names);

// One row (no newline); metric values in the order of stats.metric_means.
std::string iterationCsvRow(const rcbc::rl::IterationStats& stats);

// The evaluation CSV (trainer_node's <run>_eval.csv): one row per evaluated alpha of each round;
// best = 1 on the rows of a round that became the best checkpoint. Header: no newline; rows: each
// ends in a newline.
std::string evaluationCsvHeader();
std::string evaluationCsvRows(const rcbc::rl::EvaluationRound& round, long long env_steps, bool best);

// How every number in these files is written: 7 significant digits, NaN as "nan".
std::string csvNumber(double value);

}  // namespace rcbc::rl_io

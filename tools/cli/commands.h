// Sub-commands of the affordflow CLI. Each adds itself to the app and returns the exit code
// through *exit_code when it runs.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "affordflow/engine/graph.h"

namespace affordflow::cli {

void add_run_command(CLI::App& app, int* exit_code);
void add_validate_command(CLI::App& app, int* exit_code);
void add_graph_command(CLI::App& app, int* exit_code);
void add_nodes_command(CLI::App& app, int* exit_code);
void add_features_command(CLI::App& app, int* exit_code);
void add_sim_command(CLI::App& app, int* exit_code);
void add_learn_command(CLI::App& app, int* exit_code);
void add_predict_command(CLI::App& app, int* exit_code);
void add_topics_command(CLI::App& app, int* exit_code);
void add_incorporate_command(CLI::App& app, int* exit_code);
void add_bag_command(CLI::App& app, int* exit_code);
void add_record_command(CLI::App& app, int* exit_code);
void add_replay_command(CLI::App& app, int* exit_code);

/// Problems in the registered node declarations (printed and fatal: a build bug).
bool check_registry_or_report();

/// Parses --set values; prints an error and returns false on a malformed one.
bool parse_overrides(const std::vector<std::string>& sets, std::vector<Override>& out);

/// check_write_paths for a run of `graph` (from `file`) in `run_dir`: prints the diagnostics and
/// returns false when a node would write outside it and every --allow-write directory.
bool writes_stay_inside(const Graph& graph, const std::string& file, const std::string& run_dir,
                        const std::vector<std::string>& allowed);

}  // namespace affordflow::cli

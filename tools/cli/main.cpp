// affordflow: run, validate and inspect dataflow graphs.
#include <spdlog/spdlog.h>

#include <iostream>

#include "cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"affordflow: a dataflow engine for learning what tools afford"};
  app.set_version_flag("--version", std::string("affordflow ") + AFFORDFLOW_VERSION);
  app.require_subcommand(1);
  spdlog::set_pattern("[%^%l%$] %v");
  int exit_code = 0;
  affordflow::cli::add_run_command(app, &exit_code);
  affordflow::cli::add_validate_command(app, &exit_code);
  affordflow::cli::add_graph_command(app, &exit_code);
  affordflow::cli::add_nodes_command(app, &exit_code);
  // Each area's sub-commands, when the area is built (AFFORDFLOW_SKIP_AREAS).
#ifdef AFFORDFLOW_WITH_FEATURES
  affordflow::cli::add_features_command(app, &exit_code);
#endif
#ifdef AFFORDFLOW_WITH_SIM
  affordflow::cli::add_sim_command(app, &exit_code);
#endif
#ifdef AFFORDFLOW_WITH_LEARNING
  affordflow::cli::add_learn_command(app, &exit_code);
#endif
#ifdef AFFORDFLOW_WITH_PREDICT
  affordflow::cli::add_predict_command(app, &exit_code);
#endif
#ifdef AFFORDFLOW_WITH_DDS
  affordflow::cli::add_topics_command(app, &exit_code);
#endif
#ifdef AFFORDFLOW_WITH_SIM
  affordflow::cli::add_incorporate_command(app, &exit_code);
#endif
#ifdef AFFORDFLOW_WITH_MCAP
  affordflow::cli::add_bag_command(app, &exit_code);
#endif
#ifdef AFFORDFLOW_WITH_MCAP_CODECS
  affordflow::cli::add_record_command(app, &exit_code);
  affordflow::cli::add_replay_command(app, &exit_code);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;  // usage error
  }
  return exit_code;
}

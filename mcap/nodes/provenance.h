// Provenance of a recording made by affordflow: the resolved graph YAML as an attachment
// (graph.resolved.yaml, application/yaml) and a metadata record "affordflow" with the command
// line, the software version, the graph's parameters and every seed parameter of its nodes.
#pragma once

#include <string>

#include "affordflow/mcap/writer.h"

namespace affordflow::mcap_nodes {

/// This process's command line, arguments separated by spaces (quoted where needed).
std::string process_command_line();
/// The affordflow version this library was built from.
const char* software_version();

/// Writes the attachment (when `graph_yaml` is not empty) and the metadata record.
/// `extra` entries are added to the metadata (e.g. recorder settings).
mcap::Result write_provenance(mcap::Writer& writer, const std::string& graph_yaml,
                              const mcap::KeyValues& extra);

}  // namespace affordflow::mcap_nodes

// `affordflow nodes [TYPE] [--json | --markdown]`: every registered node's contract, from the
// registry. `--markdown` is the node reference docs/nodes.md (the test docs_nodes_up_to_date
// compares the two; tools/nodes_markdown.py writes the same text from `--json`).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <iostream>

#include "affordflow/engine/registry.h"
#include "cli/commands.h"

namespace affordflow::cli {

namespace {

nlohmann::json contract_json(const PortContract& c) {
  nlohmann::json j = nlohmann::json::object();
  if (!c.frame.empty()) j["frame"] = c.frame;
  if (!c.frame_param.empty()) j["frame_from_param"] = c.frame_param;
  if (!c.fields.empty()) j["fields"] = c.fields;
  return j;
}

nlohmann::json node_json(const NodeTypeInfo& info) {
  const NodeDecl& d = info.decl;
  nlohmann::json j;
  j["type"] = info.name;
  j["category"] = d.category();
  j["doc"] = d.doc();
  j["sync"] = sync_policy_name(d.sync());
  j["inputs"] = nlohmann::json::array();
  for (const auto& in : d.inputs()) {
    j["inputs"].push_back({{"name", in.name},
                           {"type", in.type},
                           {"doc", in.doc},
                           {"optional", in.optional},
                           {"collect", in.collect},
                           {"fan_in", in.fan_in},
                           {"queue", in.queue_capacity},
                           {"policy", queue_policy_name(in.queue_policy)},
                           {"contract", contract_json(in.contract)}});
  }
  j["outputs"] = nlohmann::json::array();
  for (const auto& out : d.outputs()) {
    nlohmann::json o{
        {"name", out.name}, {"doc", out.doc}, {"contract", contract_json(out.contract)}};
    if (out.same_as.empty())
      o["type"] = out.type;
    else
      o["same_type_as"] = out.same_as;
    j["outputs"].push_back(o);
  }
  j["params"] = nlohmann::json::array();
  for (const auto& p : info.params) {
    nlohmann::json pj{{"name", p.name},
                      {"kind", param_kind_name(p.kind)},
                      {"default", param_value_text(p.default_value)},
                      {"doc", p.doc}};
    if (p.constraint.min) pj["min"] = *p.constraint.min;
    if (p.constraint.max) pj["max"] = *p.constraint.max;
    if (!p.constraint.one_of.empty()) pj["one_of"] = p.constraint.one_of;
    if (p.constraint.min_size) pj["min_size"] = *p.constraint.min_size;
    if (p.constraint.max_size) pj["max_size"] = *p.constraint.max_size;
    if (p.constraint.written_path) pj["written_path"] = true;
    j["params"].push_back(pj);
  }
  return j;
}

std::string constraint_text(const ParamInfo& p) {
  std::string s;
  const auto& c = p.constraint;
  auto num = [](double v) {
    std::string t = param_value_text(ParamValue(v));
    if (t.size() > 2 && t.compare(t.size() - 2, 2, ".0") == 0) t.resize(t.size() - 2);
    return t;
  };
  if (c.min && c.max)
    s = "range [" + num(*c.min) + ", " + num(*c.max) + "]";
  else if (c.min)
    s = ">= " + num(*c.min);
  else if (c.max)
    s = "<= " + num(*c.max);
  if (!c.one_of.empty()) {
    s += "one of:";
    for (const auto& v : c.one_of) s += " " + v;
  }
  bool required =
      p.kind == ParamKind::kString && c.min_size && std::get<std::string>(p.default_value).empty();
  if (required) s += (s.empty() ? "" : ", ") + std::string("required");
  if (c.written_path) s += (s.empty() ? "" : ", ") + std::string("written, in the run directory");
  return s;
}

void print_node(const NodeTypeInfo& info) {
  const NodeDecl& d = info.decl;
  std::cout << info.name << "  [" << d.category() << "]\n  " << d.doc() << "\n";
  std::cout << "  sync: " << sync_policy_name(d.sync()) << "\n";
  if (!d.inputs().empty()) std::cout << "  inputs:\n";
  for (const auto& in : d.inputs()) {
    std::cout << "    " << in.name << " : " << in.type;
    if (!in.contract.frame.empty()) std::cout << " @" << in.contract.frame;
    for (const auto& f : in.contract.fields) std::cout << " +" << f;
    std::cout << "  (queue " << in.queue_capacity << ", " << queue_policy_name(in.queue_policy);
    if (in.optional) std::cout << ", optional";
    if (in.collect) std::cout << ", collect";
    if (in.fan_in) std::cout << ", fan-in";
    std::cout << ")\n      " << in.doc << "\n";
  }
  if (!d.outputs().empty()) std::cout << "  outputs:\n";
  for (const auto& out : d.outputs()) {
    std::cout << "    " << out.name << " : "
              << (out.same_as.empty() ? out.type : "same as input '" + out.same_as + "'");
    if (!out.contract.frame.empty()) std::cout << " @" << out.contract.frame;
    if (!out.contract.frame_param.empty())
      std::cout << " @<param " << out.contract.frame_param << ">";
    for (const auto& f : out.contract.fields) std::cout << " +" << f;
    std::cout << "\n      " << out.doc << "\n";
  }
  if (!info.params.empty()) std::cout << "  params:\n";
  for (const auto& p : info.params) {
    std::cout << "    " << p.name << " : " << param_kind_name(p.kind) << " = "
              << param_value_text(p.default_value);
    std::string c = constraint_text(p);
    if (!c.empty()) std::cout << "  (" << c << ")";
    std::cout << "\n      " << p.doc << "\n";
  }
}

// ---- Markdown (docs/nodes.md) ----------------------------------------------------------------
// The text is a list of blocks separated by one blank line and ended by one newline, with no
// trailing spaces; table cells escape '|' as '\|' and turn line breaks into spaces; doc texts
// escape '<' as '\<' (so that "<prefix>" is not read as an HTML tag). Keep
// tools/nodes_markdown.py in step with any change here.

std::string md_text(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += '\\';
    out += c;
  }
  return out;
}

std::string md_cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n')
      out += ' ';
    else
      out += c;
  }
  return out;
}

std::string md_table(const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows) {
  auto row_text = [](const std::vector<std::string>& cells) {
    std::string r = "|";
    for (const auto& c : cells) r += " " + md_cell(c) + " |";
    return r;
  };
  std::string t = row_text(header) + "\n|";
  for (size_t i = 0; i < header.size(); ++i) t += " --- |";
  for (const auto& r : rows) t += "\n" + row_text(r);
  return t;
}

std::string contract_text(const PortContract& c) {
  std::string s;
  if (!c.frame.empty()) s += " @" + c.frame;
  if (!c.frame_param.empty()) s += " @<param " + c.frame_param + ">";
  for (const auto& f : c.fields) s += " +" + f;
  return s;
}

std::vector<std::string> markdown_node(const NodeTypeInfo& info) {
  const NodeDecl& d = info.decl;
  std::vector<std::string> blocks;
  blocks.push_back("### `" + info.name + "`");
  if (!d.doc().empty()) blocks.push_back(md_text(d.doc()));
  blocks.push_back(std::string("Sync policy: `") + sync_policy_name(d.sync()) + "`.");
  if (!d.inputs().empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& in : d.inputs()) {
      std::string flags;
      if (in.optional) flags += "optional";
      if (in.collect) flags += (flags.empty() ? "" : ", ") + std::string("collect");
      if (in.fan_in) flags += (flags.empty() ? "" : ", ") + std::string("fan-in");
      rows.push_back({"`" + in.name + "`", "`" + in.type + contract_text(in.contract) + "`",
                      std::to_string(in.queue_capacity) + ", " + queue_policy_name(in.queue_policy),
                      flags, md_text(in.doc)});
    }
    blocks.push_back(md_table({"input", "type", "queue", "flags", "doc"}, rows));
  }
  if (!d.outputs().empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& out : d.outputs()) {
      std::string contract = contract_text(out.contract);
      std::string type;
      if (out.same_as.empty())
        type = "`" + out.type + contract + "`";
      else
        type = "same as `" + out.same_as + "`" +
               (contract.empty() ? "" : " `" + contract.substr(1) + "`");
      rows.push_back({"`" + out.name + "`", type, md_text(out.doc)});
    }
    blocks.push_back(md_table({"output", "type", "doc"}, rows));
  }
  if (!info.params.empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& p : info.params)
      rows.push_back({"`" + p.name + "`", param_kind_name(p.kind),
                      "`" + param_value_text(p.default_value) + "`", constraint_text(p),
                      md_text(p.doc)});
    blocks.push_back(md_table({"parameter", "kind", "default", "constraints", "doc"}, rows));
  }
  return blocks;
}

/// The whole registry: port types, an index by category, then one section per node type sorted
/// by category, then name.
std::vector<std::string> markdown_registry(std::vector<const NodeTypeInfo*> infos) {
  std::stable_sort(infos.begin(), infos.end(), [](const NodeTypeInfo* a, const NodeTypeInfo* b) {
    return a->decl.category() < b->decl.category();
  });
  auto category_name = [](const NodeTypeInfo* i) {
    return i->decl.category().empty() ? std::string("uncategorised") : i->decl.category();
  };
  std::vector<std::string> blocks;
  blocks.push_back("# Node reference");
  blocks.push_back(
      "Every node type of the `affordflow` build, read from the node registry: ports with their "
      "types and contracts (`@frame`, `+field`), queues, sync policy and parameters with their "
      "defaults and constraints. Generated by `affordflow nodes --markdown`; do not edit by "
      "hand. After changing a node's declaration, regenerate it with `build/bin/affordflow nodes "
      "--markdown > docs/nodes.md` (the test `docs_nodes_up_to_date` fails until then).");
  std::vector<std::vector<std::string>> types;
  for (const auto* t : PortTypeRegistry::instance().all())
    types.push_back({"`" + t->name + "`", md_text(t->doc)});
  blocks.push_back("## Port types");
  blocks.push_back(md_table({"type", "what it carries"}, types));
  blocks.push_back("## Node types by category");
  std::string listing;
  for (size_t i = 0; i < infos.size(); ++i) {
    bool first = i == 0 || category_name(infos[i]) != category_name(infos[i - 1]);
    if (first) listing += (i == 0 ? "- " : "\n- ") + category_name(infos[i]) + ":";
    listing += (first ? " `" : ", `") + infos[i]->name + "`";
  }
  if (!listing.empty()) blocks.push_back(listing);
  for (size_t i = 0; i < infos.size(); ++i) {
    if (i == 0 || category_name(infos[i]) != category_name(infos[i - 1]))
      blocks.push_back("## " + category_name(infos[i]));
    std::vector<std::string> node = markdown_node(*infos[i]);
    blocks.insert(blocks.end(), node.begin(), node.end());
  }
  return blocks;
}

void print_blocks(const std::vector<std::string>& blocks) {
  for (size_t i = 0; i < blocks.size(); ++i) std::cout << (i ? "\n\n" : "") << blocks[i];
  std::cout << "\n";
}

}  // namespace

void add_nodes_command(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("nodes", "list node types with their ports and parameters");
  auto type = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto markdown = std::make_shared<bool>(false);
  cmd->add_option("type", *type, "show one node type in full");
  auto* json_flag = cmd->add_flag("--json", *json, "machine-readable output");
  cmd->add_flag("--markdown", *markdown,
                "the reference as Markdown: every node type, or TYPE's section (docs/nodes.md)")
      ->excludes(json_flag);
  cmd->callback([=]() {
    if (!check_registry_or_report()) {
      *exit_code = 3;
      return;
    }
    const auto& registry = NodeRegistry::instance();
    std::vector<const NodeTypeInfo*> infos;
    if (!type->empty()) {
      const NodeTypeInfo* info = registry.find(*type);
      if (!info) {
        std::vector<std::string> names;
        for (const auto* i : registry.all()) names.push_back(i->name);
        std::string near = nearest_name(*type, names);
        std::cerr << "error: unknown node type '" << *type << "'"
                  << (near.empty() ? "" : "; did you mean '" + near + "'?") << "\n";
        *exit_code = 1;
        return;
      }
      infos.push_back(info);
    } else {
      infos = registry.all();
    }
    if (*json) {
      nlohmann::json arr = nlohmann::json::array();
      for (const auto* i : infos) arr.push_back(node_json(*i));
      nlohmann::json types = nlohmann::json::array();
      for (const auto* t : PortTypeRegistry::instance().all())
        types.push_back({{"name", t->name}, {"doc", t->doc}});
      std::cout << (type->empty() ? nlohmann::json{{"nodes", arr}, {"port_types", types}} : arr[0])
                       .dump(2)
                << "\n";
    } else if (*markdown) {
      print_blocks(type->empty() ? markdown_registry(infos) : markdown_node(*infos[0]));
    } else if (!type->empty()) {
      print_node(*infos[0]);
    } else {
      for (const auto* i : infos) {
        print_node(*i);
        std::cout << "\n";
      }
      std::cout << "port types:\n";
      for (const auto* t : PortTypeRegistry::instance().all())
        std::cout << "  " << t->name << ": " << t->doc << "\n";
    }
    *exit_code = 0;
  });
}

}  // namespace affordflow::cli

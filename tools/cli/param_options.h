// Command-line options derived from a parameter struct's visit() (engine/params.h): one option
// per parameter, named `--kebab-case`, with the parameter's doc and default in the help; checked
// with the same check_param_value() and validate() as in a graph. A command built on the same
// struct as a node type therefore has the node's defaults, ranges and messages.
//
// Lists take comma-separated values; a bool parameter is a flag that flips its default
// (`--no-NAME` when it defaults to true, `--NAME` when false).
#pragma once

#include <CLI/CLI.hpp>

#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "affordflow/engine/params.h"

namespace affordflow::cli {

template <class P>
class ParamOptions {
 public:
  /// `extra_names`: further spellings of a parameter's option (e.g. {"splits", "--split"}).
  void add_to(CLI::App* cmd, const std::map<std::string, std::string>& extra_names = {}) {
    infos_ = describe_params<P>();
    for (const ParamInfo& info : infos_) {
      std::string kebab = info.name;
      for (char& c : kebab)
        if (c == '_') c = '-';
      const bool is_bool = info.kind == ParamKind::kBool;
      const bool flips_to_false = is_bool && std::get<bool>(info.default_value);
      std::string names = (flips_to_false ? "--no-" : "--") + kebab;
      if (auto it = extra_names.find(info.name); it != extra_names.end()) names += "," + it->second;
      const std::string help = info.doc + " (default " + param_value_text(info.default_value) + ")";
      switch (info.kind) {
        case ParamKind::kBool: {
          // A flag only: `--no-x=true` or `--x=false` would read the opposite of what it says.
          options_[info.name] =
              cmd->add_flag(names, flags_[info.name],
                            info.doc + (flips_to_false ? " (default true; this flag: false)"
                                                       : " (this flag: true)"))
                  ->disable_flag_override();
          break;
        }
        case ParamKind::kStringList:
        case ParamKind::kDoubleList:
          options_[info.name] = cmd->add_option(names, lists_[info.name], help)->delimiter(',');
          break;
        default:
          options_[info.name] = cmd->add_option(names, scalars_[info.name], help)
                                    ->type_name(info.kind == ParamKind::kInt      ? "INT"
                                                : info.kind == ParamKind::kDouble ? "NUMBER"
                                                                                  : "TEXT");
      }
    }
  }

  /// After parsing: whether the option of parameter `name` was given.
  bool given(const std::string& name) const {
    auto it = options_.find(name);
    return it != options_.end() && it->second->count() > 0;
  }

  /// After parsing: the struct with the given options over its defaults, or "" replaced by
  /// the first problem (naming the option) in `error`.
  P resolve(std::string* error) const {
    ParamValues values;
    for (const ParamInfo& info : infos_) {
      const CLI::Option* opt = options_.at(info.name);
      if (opt->count() == 0) continue;
      ParamValue v;
      if (std::string e = parse(info, &v); !e.empty()) {
        *error = opt->get_name() + ": " + e;
        return P{};
      }
      if (std::string e = check_param_value(info, v); !e.empty()) {
        *error = opt->get_name() + ": " + e;
        return P{};
      }
      values[info.name] = std::move(v);
    }
    P p = assign_params<P>(values);
    if constexpr (requires { p.validate(); }) {
      if (std::string e = p.validate(); !e.empty()) *error = e;
    }
    return p;
  }

 private:
  std::string parse(const ParamInfo& info, ParamValue* out) const {
    switch (info.kind) {
      case ParamKind::kBool:
        *out = !std::get<bool>(info.default_value);
        return "";
      case ParamKind::kInt: {
        const std::string& s = scalars_.at(info.name);
        int64_t v = 0;
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        if (r.ec != std::errc() || r.ptr != s.data() + s.size())
          return "expected an integer, got '" + s + "'";
        *out = v;
        return "";
      }
      case ParamKind::kDouble: {
        double v = 0;
        if (!number(scalars_.at(info.name), &v))
          return "expected a number, got '" + scalars_.at(info.name) + "'";
        *out = v;
        return "";
      }
      case ParamKind::kString:
        *out = scalars_.at(info.name);
        return "";
      case ParamKind::kStringList:
        *out = lists_.at(info.name);
        return "";
      case ParamKind::kDoubleList: {
        std::vector<double> v;
        for (const std::string& s : lists_.at(info.name)) {
          double d = 0;
          if (!number(s, &d)) return "expected numbers, got '" + s + "'";
          v.push_back(d);
        }
        *out = std::move(v);
        return "";
      }
    }
    return "unsupported parameter kind";
  }

  static bool number(const std::string& s, double* v) {
    if (s.empty()) return false;
    char* end = nullptr;
    errno = 0;
    *v = std::strtod(s.c_str(), &end);
    return errno == 0 && end == s.c_str() + s.size();
  }

  std::vector<ParamInfo> infos_;
  std::map<std::string, CLI::Option*> options_;
  // std::map: the option bindings keep pointing at their elements.
  std::map<std::string, std::string> scalars_;
  std::map<std::string, std::vector<std::string>> lists_;
  std::map<std::string, bool> flags_;
};

}  // namespace affordflow::cli

// Node parameters: one struct per node type, described once by a visit() member.
//
//   struct ScaleParams {
//     double factor = 1.0;
//     template <class V> void visit(V& v) {
//       v("factor", factor, "multiplier applied to every coordinate", range(1e-6, 1e6));
//     }
//   };
//
// The same visit() gives the registry the parameter schema (names, kinds, defaults, docs,
// constraints) and assigns loaded values. The loader checks kinds and constraints and rejects
// unknown keys before a node is built.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace affordflow {

enum class ParamKind { kBool, kInt, kDouble, kString, kDoubleList, kStringList };

const char* param_kind_name(ParamKind kind);

using ParamValue =
    std::variant<bool, int64_t, double, std::string, std::vector<double>, std::vector<std::string>>;
using ParamValues = std::map<std::string, ParamValue>;

/// Text form of a value as YAML would write it (used for defaults, docs and resolved graphs).
std::string param_value_text(const ParamValue& value);

struct Constraint {
  std::optional<double> min;  ///< inclusive; numbers and every element of number lists
  std::optional<double> max;  ///< inclusive
  std::vector<std::string> one_of;
  std::optional<size_t> min_size;  ///< lists: minimum element count; strings: minimum length
  std::optional<size_t> max_size;
  /// Strings: a path the node writes, relative to the run directory. A value that leads outside
  /// it (absolute, `..`) is an error at validation unless the run allows that directory
  /// (check_write_paths); NodeEnvironment::write_path checks it again, symlinks included.
  bool written_path = false;

  /// The same constraint on a written path (e.g. `non_empty().written()`).
  Constraint written() const {
    Constraint c = *this;
    c.written_path = true;
    return c;
  }
};

inline Constraint range(double lo, double hi) {
  Constraint c;
  c.min = lo;
  c.max = hi;
  return c;
}
inline Constraint at_least(double lo) {
  Constraint c;
  c.min = lo;
  return c;
}
inline Constraint one_of(std::vector<std::string> values) {
  Constraint c;
  c.one_of = std::move(values);
  return c;
}
inline Constraint list_size(size_t lo, size_t hi) {
  Constraint c;
  c.min_size = lo;
  c.max_size = hi;
  return c;
}
inline Constraint written_path() {
  Constraint c;
  c.written_path = true;
  return c;
}
inline Constraint non_empty() {
  Constraint c;
  c.min_size = 1;
  return c;
}

struct ParamInfo {
  std::string name;
  ParamKind kind = ParamKind::kString;
  std::string doc;
  Constraint constraint;
  ParamValue default_value;
};

/// Describes an error in a value against a ParamInfo, or "" when it is acceptable.
std::string check_param_value(const ParamInfo& info, const ParamValue& value);

namespace params_detail {

template <class T>
constexpr ParamKind kind_of();
template <>
constexpr ParamKind kind_of<bool>() {
  return ParamKind::kBool;
}
template <>
constexpr ParamKind kind_of<int64_t>() {
  return ParamKind::kInt;
}
template <>
constexpr ParamKind kind_of<int>() {
  return ParamKind::kInt;
}
template <>
constexpr ParamKind kind_of<double>() {
  return ParamKind::kDouble;
}
template <>
constexpr ParamKind kind_of<std::string>() {
  return ParamKind::kString;
}
template <>
constexpr ParamKind kind_of<std::vector<double>>() {
  return ParamKind::kDoubleList;
}
template <>
constexpr ParamKind kind_of<std::vector<std::string>>() {
  return ParamKind::kStringList;
}

template <class T>
ParamValue to_value(const T& field) {
  if constexpr (std::is_same_v<T, int>) {
    return ParamValue(static_cast<int64_t>(field));
  } else {
    return ParamValue(field);
  }
}

/// Collects the schema from a default-constructed struct.
struct DescribeVisitor {
  std::vector<ParamInfo> infos;
  template <class T>
  void operator()(const char* name, T& field, const char* doc, Constraint c = {}) {
    infos.push_back(ParamInfo{name, kind_of<T>(), doc, std::move(c), to_value(field)});
  }
};

/// Assigns checked values (already validated by the loader) into a struct.
struct AssignVisitor {
  const ParamValues* values;
  template <class T>
  void operator()(const char* name, T& field, const char*, Constraint = {}) {
    auto it = values->find(name);
    if (it == values->end()) return;
    if constexpr (std::is_same_v<T, int>) {
      field = static_cast<int>(std::get<int64_t>(it->second));
    } else {
      field = std::get<T>(it->second);
    }
  }
};

}  // namespace params_detail

/// Parameter struct of node types that take none.
struct NoParams {
  template <class V>
  void visit(V&) {}
};

template <class P>
std::vector<ParamInfo> describe_params() {
  P defaults{};
  params_detail::DescribeVisitor v;
  defaults.visit(v);
  return v.infos;
}

template <class P>
P assign_params(const ParamValues& values) {
  P p{};
  params_detail::AssignVisitor v{&values};
  p.visit(v);
  return p;
}

}  // namespace affordflow

// The simulator's evaluation nodes (incorporation_accuracy, recognition_report,
// affordance_prediction_report) share one shape: collect inputs, compare them with the truth at
// the end of the streams, and write a JSON summary, a Markdown table and a directory of
// pictures or tables into the run directory.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "affordflow/engine/node.h"

namespace affordflow::sim {

class ReportNode : public Node {
 protected:
  /// Resolves the output paths in the run directory; "" stays "" (that output is off).
  void resolve_paths(const NodeEnvironment& env, const std::string& json, const std::string& table,
                     const std::string& directory) {
    json_ = env.write_path(json);
    table_ = table.empty() ? "" : env.write_path(table);
    directory_ = directory.empty() ? "" : env.write_path(directory);
  }
  /// The evaluation, once every collected input has arrived; an exception is the node's error.
  virtual Status evaluate(ProcessContext& ctx) = 0;
  /// Writes `text` to `path`: an error naming the path when it cannot.
  static Status write_text(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    return out ? Status::Ok() : Status::Error(path + ": write failed");
  }

  std::string json_, table_, directory_;

 public:
  Status process(ProcessContext& ctx) final {
    try {
      return evaluate(ctx);
    } catch (const std::exception& e) {
      return Status::Error(e.what());
    }
  }
};

/// `v` with `decimals` digits after the point, for the reports' tables and keys.
inline std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

/// The q-quantile of `v` (nearest rank), 0 for an empty `v`.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

/// The packets a collect input gathered, by timestamp (the port's type says what they hold).
template <class T>
std::map<int64_t, const T*> by_timestamp(const std::vector<Packet>& packets, InputPort<T>) {
  std::map<int64_t, const T*> m;
  for (const Packet& p : packets) m[p.timestamp_ns] = &p.get<T>();
  return m;
}

/// The value at `ts`, or null.
template <class T>
const T* find_at(const std::map<int64_t, const T*>& m, int64_t ts) {
  auto it = m.find(ts);
  return it == m.end() ? nullptr : it->second;
}

}  // namespace affordflow::sim

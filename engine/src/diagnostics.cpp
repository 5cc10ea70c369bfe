#include "affordflow/engine/diagnostics.h"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace affordflow {

std::string format_diagnostic(const Diagnostic& d) {
  std::string out = d.where.file.empty() ? "<input>" : d.where.file;
  if (d.where.line > 0) {
    out += ":" + std::to_string(d.where.line);
    if (d.where.column > 0) out += ":" + std::to_string(d.where.column);
  }
  out += ": error: " + d.message + " [" + d.code + "]";
  if (!d.hint.empty()) out += "\n  hint: " + d.hint;
  return out;
}

std::string format_diagnostics(const std::vector<Diagnostic>& ds) {
  std::string out;
  for (const auto& d : ds) out += format_diagnostic(d) + "\n";
  return out;
}

std::string diagnostics_json(const std::vector<Diagnostic>& ds, int indent) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& d : ds) {
    arr.push_back({{"file", d.where.file},
                   {"line", d.where.line},
                   {"column", d.where.column},
                   {"code", d.code},
                   {"message", d.message},
                   {"hint", d.hint}});
  }
  return arr.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t subst = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, subst});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string nearest_name(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_d = SIZE_MAX;
  for (const auto& c : candidates) {
    size_t d = edit_distance(name, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  // Useful only when the two share most of their letters.
  size_t limit = std::max<size_t>(2, std::max(name.size(), best.size()) / 3);
  if (best.empty() || best_d > limit) return "";
  return best;
}

}  // namespace affordflow

// Diagnostics of graph loading and validation: every one names file:line:col.
#pragma once

#include <string>
#include <vector>

namespace affordflow {

struct SourceLocation {
  std::string file;  ///< as given (relative paths stay relative); "<command line>" for --set
  int line = 0;      ///< 1-based; 0 = unknown
  int column = 0;    ///< 1-based; 0 = unknown
};

struct Diagnostic {
  SourceLocation where;
  std::string code;  ///< stable identifier, e.g. "unknown-node-type"
  std::string message;
  std::string hint;  ///< may be empty
};

/// "file:line:col: error: message [code]" plus "\n  hint: ..." when there is a hint.
std::string format_diagnostic(const Diagnostic& d);
std::string format_diagnostics(const std::vector<Diagnostic>& ds);
/// JSON array of {file, line, column, code, message, hint}.
std::string diagnostics_json(const std::vector<Diagnostic>& ds, int indent = 2);

/// Levenshtein distance, and the nearest candidate within a useful distance ("" if none).
size_t edit_distance(const std::string& a, const std::string& b);
std::string nearest_name(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace affordflow

// Record: one row of a table (named columns, numbers or text). Rows of one stream share
// their column list, so a stream of records is a table (CSV/JSON sinks write it as one).
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace affordflow {

using RecordValue = std::variant<double, int64_t, std::string>;

struct Record {
  std::shared_ptr<const std::vector<std::string>> columns;
  std::vector<RecordValue> values;  ///< one per column

  int column_index(const std::string& name) const {
    if (!columns) return -1;
    for (size_t i = 0; i < columns->size(); ++i)
      if ((*columns)[i] == name) return static_cast<int>(i);
    return -1;
  }

  /// Column `name` as a number (a double, or an int64 widened). Throws std::invalid_argument
  /// "<where>: no column 'name'" or "<where>: column 'name' is not a number".
  double number(const std::string& name, const std::string& where = "record") const;
  /// Column `name` as text; throws like number() when it is missing or not text.
  const std::string& text(const std::string& name, const std::string& where = "record") const;
};

/// The number a value holds (a double, or an int64 widened); false for text.
inline bool record_number(const RecordValue& v, double* out) {
  if (const double* d = std::get_if<double>(&v)) {
    *out = *d;
    return true;
  }
  if (const int64_t* n = std::get_if<int64_t>(&v)) {
    *out = static_cast<double>(*n);
    return true;
  }
  return false;
}

inline double Record::number(const std::string& name, const std::string& where) const {
  const int i = column_index(name);
  if (i < 0) throw std::invalid_argument(where + ": no column '" + name + "'");
  double out = 0.0;
  if (!record_number(values[static_cast<size_t>(i)], &out)) {
    throw std::invalid_argument(where + ": column '" + name + "' is not a number");
  }
  return out;
}

inline const std::string& Record::text(const std::string& name, const std::string& where) const {
  const int i = column_index(name);
  if (i < 0) throw std::invalid_argument(where + ": no column '" + name + "'");
  const std::string* s = std::get_if<std::string>(&values[static_cast<size_t>(i)]);
  if (!s) throw std::invalid_argument(where + ": column '" + name + "' is not text");
  return *s;
}

}  // namespace affordflow

// Record: one row of a table (named columns, numbers or text). Rows of one stream share
// their column list, so a stream of records is a table (CSV/JSON sinks write it as one).
#pragma once

#include <cstdint>
#include <memory>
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
};

}  // namespace affordflow

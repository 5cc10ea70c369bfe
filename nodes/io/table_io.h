// Tables as CSV and JSON files: readers returning rows of RecordValues, and streaming writers
// of Records. Plain functions: no engine or JSON-library types.
#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "affordflow/types/record.h"

namespace affordflow {

struct TableReadResult {
  std::shared_ptr<const std::vector<std::string>> columns;  ///< shared by every row
  std::vector<std::vector<RecordValue>> rows;               ///< one value per column
  std::string error;  ///< "" on success, else "<name>: line N: what is wrong"
};

/// Parses RFC 4180 CSV: a header row naming the columns, then rows of as many cells. Quoted
/// cells may hold commas, doubled quotes and newlines; CRLF or LF line ends; blank lines are
/// skipped. Unquoted cells that are integral text become int64, other numbers (including nan,
/// inf) double, anything else (and every quoted cell) string. `name` prefixes errors.
TableReadResult parse_csv(std::string_view text, const std::string& name);
TableReadResult read_csv_file(const std::string& path);

/// Parses a JSON array of objects, or JSON lines (one object per line). The columns are the
/// keys of the first object in order; every object must have the same keys. Integers become
/// int64, other numbers double, null a NaN double (as the writer stores non-finite numbers);
/// strings stay strings; other values are an error.
TableReadResult parse_json_table(std::string_view text, const std::string& name);
TableReadResult read_json_file(const std::string& path);

/// "" when the record's columns equal `first`'s (a null `first` accepts any), else an error
/// naming both column lists. Also checks that the record has one value per column.
std::string check_record_columns(const std::shared_ptr<const std::vector<std::string>>& first,
                                 const Record& record);

/// Writes Records as CSV: the header from the first record, cells quoted where needed (and
/// text that would read back as a number), doubles in the shortest form that round-trips.
class CsvWriter {
 public:
  CsvWriter() = default;
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// Creates (truncates) the file. "" or an error naming the path.
  std::string open(const std::string& path);
  /// Appends one row; a record whose columns differ from the first record's is an error.
  std::string write(const Record& record);
  /// Flushes and closes; "" or an error. Safe to call twice.
  std::string close();

 private:
  std::string path_;
  std::ofstream out_;
  std::shared_ptr<const std::vector<std::string>> columns_;
};

/// Writes Records as a JSON array of objects (keys in column order; non-finite doubles as null).
class JsonWriter {
 public:
  JsonWriter() = default;
  JsonWriter(const JsonWriter&) = delete;
  JsonWriter& operator=(const JsonWriter&) = delete;

  /// Creates (truncates) the file. "" or an error naming the path.
  std::string open(const std::string& path);
  /// Appends one object; a record whose columns differ from the first record's is an error.
  std::string write(const Record& record);
  /// Closes the array, flushes and closes the file; "" or an error. Safe to call twice.
  std::string close();

 private:
  std::string path_;
  std::ofstream out_;
  std::shared_ptr<const std::vector<std::string>> columns_;
  uint64_t count_ = 0;
};

/// A double as the shortest text that reads back to the same value, always with a '.', 'e',
/// "nan" or "inf" so that it never reads back as an integer (2.0 -> "2.0", 1e20 -> "1e+20").
std::string format_double(double value);

}  // namespace affordflow

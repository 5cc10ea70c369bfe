// CSV (RFC 4180) and JSON table reading and writing.
#include "io/table_io.h"

#include "affordflow/types/text.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <variant>
#include <vector>

#include "affordflow/types/text.h"

namespace affordflow {
namespace {

using Columns = std::shared_ptr<const std::vector<std::string>>;
using Json = nlohmann::ordered_json;

/// Reads a whole file; "" or an error naming the path.
std::string read_text(const std::string& path, std::string& text) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) return path + ": no such file";
  if (std::filesystem::is_directory(status)) return path + ": is a directory, not a file";
  // A device or a pipe (/dev/zero) would be read without end.
  if (!std::filesystem::is_regular_file(status)) return path + ": not a regular file";
  std::ifstream in(path, std::ios::binary);
  if (!in) return path + ": cannot open the file for reading";
  text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) return path + ": read error";
  return "";
}

/// "" or "line N: what is wrong" for text no table should hold: NUL bytes (a binary file), a
/// carriage return without a line feed (old Mac line ends, which would read as one line) when
/// `bare_cr` is an error, bytes that are not UTF-8 (the JSON writers cannot write them back).
std::string text_problem(std::string_view text, bool bare_cr) {
  const size_t bad_utf8 = first_invalid_utf8(text);
  const size_t nul = text.find('\0');
  size_t cr = std::string_view::npos;
  if (bare_cr) {
    for (size_t i = text.find('\r'); i != std::string_view::npos; i = text.find('\r', i + 1)) {
      if (i + 1 >= text.size() || text[i + 1] != '\n') {
        cr = i;
        break;
      }
    }
  }
  const size_t first = std::min({bad_utf8, nul, cr});
  if (first == std::string_view::npos) return "";
  const auto line =
      1 + std::count(text.begin(), text.begin() + static_cast<ptrdiff_t>(first), '\n');
  const std::string where = "line " + std::to_string(line) + ": ";
  if (first == nul) return where + "a NUL byte: not a text file";
  if (first == cr)
    return where + "a carriage return without a line feed (use LF or CRLF line ends)";
  static const char* hex = "0123456789abcdef";
  const auto byte = static_cast<unsigned char>(text[first]);
  return where + "byte 0x" + std::string(1, hex[byte >> 4]) + std::string(1, hex[byte & 15]) +
         " is not UTF-8 text";
}

TableReadResult failure(std::string message) {
  TableReadResult r;
  r.error = std::move(message);
  return r;
}

std::string join(const std::vector<std::string>& names) {
  std::string s = "[";
  for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s + "]";
}

/// Parses the whole of `text` as a number: int64 for integral text, else double.
bool parse_number(std::string_view text, RecordValue& out) {
  if (text.empty()) return false;
  std::string_view body = text;
  if (body.front() == '+') {
    body.remove_prefix(1);
    if (body.empty() || body.front() == '-' || body.front() == '+') return false;
  }
  const char* first = body.data();
  const char* last = body.data() + body.size();
  const bool integral = [&] {
    std::string_view digits = body;
    if (!digits.empty() && digits.front() == '-') digits.remove_prefix(1);
    if (digits.empty()) return false;
    for (char c : digits)
      if (c < '0' || c > '9') return false;
    return true;
  }();
  if (integral) {
    int64_t i = 0;
    const auto [ptr, ec] = std::from_chars(first, last, i);
    if (ec == std::errc() && ptr == last) {
      out = i;
      return true;
    }
    // out of int64 range: fall through to double
  }
  double d = 0.0;
  const auto [ptr, ec] = std::from_chars(first, last, d);
  if (ec != std::errc() || ptr != last) return false;
  out = d;
  return true;
}

struct CsvCell {
  std::string text;
  bool quoted = false;
};

/// Splits CSV text into records of cells, each with the line it starts on.
class CsvScanner {
 public:
  explicit CsvScanner(std::string_view text) : text_(text) {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // UTF-8 byte order mark
  }

  /// Next non-blank record into `cells`; false at the end. On a syntax error sets `error`.
  bool next(std::vector<CsvCell>& cells, int& line, std::string& error) {
    cells.clear();
    while (pos_ < text_.size() && at_line_end()) skip_line_end();  // blank lines
    if (pos_ >= text_.size()) return false;
    line = line_;
    for (;;) {
      CsvCell cell;
      if (pos_ < text_.size() && text_[pos_] == '"') {
        cell.quoted = true;
        const int start_line = line_;
        ++pos_;
        for (;;) {
          if (pos_ >= text_.size()) {
            error = "line " + std::to_string(start_line) + ": unterminated quoted field";
            return false;
          }
          const char c = text_[pos_++];
          if (c == '"') {
            if (pos_ < text_.size() && text_[pos_] == '"') {
              cell.text += '"';
              ++pos_;
              continue;
            }
            break;
          }
          if (c == '\n') ++line_;
          cell.text += c;
        }
        if (pos_ < text_.size() && text_[pos_] != ',' && !at_line_end()) {
          error = "line " + std::to_string(line_) + ": unexpected text after a closing quote";
          return false;
        }
      } else {
        while (pos_ < text_.size() && text_[pos_] != ',' && text_[pos_] != '\n') {
          if (text_[pos_] == '"') {
            error = "line " + std::to_string(line_) +
                    ": quote inside an unquoted field (quote the whole field, doubling quotes)";
            return false;
          }
          cell.text += text_[pos_++];
        }
        if (!cell.text.empty() && cell.text.back() == '\r') cell.text.pop_back();  // CRLF
      }
      cells.push_back(std::move(cell));
      if (pos_ < text_.size() && text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      if (pos_ < text_.size()) skip_line_end();
      return true;
    }
  }

 private:
  bool at_line_end() const {
    return text_[pos_] == '\n' ||
           (text_[pos_] == '\r' && (pos_ + 1 == text_.size() || text_[pos_ + 1] == '\n'));
  }
  void skip_line_end() {
    if (text_[pos_] == '\r') ++pos_;
    if (pos_ < text_.size() && text_[pos_] == '\n') {
      ++pos_;
      ++line_;
    }
  }

  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
};

RecordValue csv_value(CsvCell& cell) {
  RecordValue v;
  if (!cell.quoted && parse_number(cell.text, v)) return v;
  return RecordValue(std::move(cell.text));
}

std::string csv_quote(const std::string& text) {
  RecordValue ignored;
  bool quote = text.empty() || parse_number(text, ignored) || text.front() == ' ' ||
               text.back() == ' ' || text.front() == '\t' || text.back() == '\t';
  for (char c : text) {
    if (c == ',' || c == '"' || c == '\n' || c == '\r') quote = true;
  }
  if (!quote) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string csv_cell(const RecordValue& value) {
  if (const auto* i = std::get_if<int64_t>(&value)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&value)) return format_double(*d);
  return csv_quote(std::get<std::string>(value));
}

/// Converts one JSON value; "" or an error.
std::string json_value(const Json& j, RecordValue& out) {
  switch (j.type()) {
    case Json::value_t::number_integer:
      out = j.get<int64_t>();
      return "";
    case Json::value_t::number_unsigned: {
      const auto u = j.get<uint64_t>();
      if (u <= static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
        out = static_cast<int64_t>(u);
      } else {
        out = static_cast<double>(u);
      }
      return "";
    }
    case Json::value_t::number_float:
      out = j.get<double>();
      return "";
    case Json::value_t::string:
      out = j.get<std::string>();
      return "";
    case Json::value_t::null:
      out = std::numeric_limits<double>::quiet_NaN();
      return "";
    default:
      return std::string("unsupported value type ") + j.type_name() +
             " (expected a number or a string)";
  }
}

/// Appends one JSON object as a row; "" or an error (without location).
std::string json_row(const Json& object, TableReadResult& r) {
  if (!object.is_object()) {
    return std::string("expected an object, found ") + object.type_name();
  }
  if (!r.columns) {
    std::vector<std::string> names;
    for (const auto& item : object.items()) names.push_back(item.key());
    r.columns = std::make_shared<const std::vector<std::string>>(std::move(names));
  }
  const std::vector<std::string>& columns = *r.columns;
  std::vector<RecordValue> row(columns.size());
  for (size_t c = 0; c < columns.size(); ++c) {
    const auto it = object.find(columns[c]);
    if (it == object.end())
      return "missing key '" + columns[c] + "' (columns are " + join(columns) + ")";
    if (std::string e = json_value(*it, row[c]); !e.empty()) {
      return "key '" + columns[c] + "': " + e;
    }
  }
  if (object.size() != columns.size()) {
    for (const auto& item : object.items()) {
      bool known = false;
      for (const auto& c : columns) known = known || c == item.key();
      if (!known) {
        return "unexpected key '" + item.key() + "' (columns are " + join(columns) + ")";
      }
    }
  }
  r.rows.push_back(std::move(row));
  return "";
}

/// Writes a record's values as a JSON object in column order.
Json json_object(const Record& record) {
  Json object = Json::object();
  for (size_t c = 0; c < record.columns->size(); ++c) {
    const std::string& key = (*record.columns)[c];
    const RecordValue& value = record.values[c];
    if (const auto* i = std::get_if<int64_t>(&value)) {
      object[key] = *i;
    } else if (const auto* d = std::get_if<double>(&value)) {
      if (std::isfinite(*d)) {
        object[key] = *d;
      } else {
        object[key] = nullptr;
      }
    } else {
      object[key] = std::get<std::string>(value);
    }
  }
  return object;
}

std::string open_output(const std::string& path, std::ofstream& out) {
  if (out.is_open()) out.close();
  out.clear();
  out.open(path, std::ios::binary | std::ios::trunc);
  if (!out) return path + ": cannot open the file for writing";
  return "";
}

}  // namespace

std::string format_double(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value);
  if (ec != std::errc()) return "nan";  // cannot happen: 64 bytes hold any double
  std::string text(buf, ptr);
  if (text.find_first_of(".en") == std::string::npos) text += ".0";
  return text;
}

TableReadResult parse_csv(std::string_view text, const std::string& name) {
  if (std::string e = text_problem(text, true); !e.empty()) return failure(name + ": " + e);
  CsvScanner scanner(text);
  std::vector<CsvCell> cells;
  int line = 0;
  std::string error;
  if (!scanner.next(cells, line, error)) {
    if (!error.empty()) return failure(name + ": " + error);
    return failure(name + ": empty file: expected a header row naming the columns");
  }

  std::vector<std::string> names;
  std::set<std::string> seen;
  bool all_numbers = true;
  for (size_t c = 0; c < cells.size(); ++c) {
    RecordValue ignored;
    all_numbers = all_numbers && !cells[c].quoted && parse_number(cells[c].text, ignored);
    if (cells[c].text.empty()) {
      return failure(name + ": line " + std::to_string(line) + ": header: column " +
                     std::to_string(c + 1) + " has an empty name");
    }
    if (!seen.insert(cells[c].text).second) {
      return failure(name + ": line " + std::to_string(line) + ": header: duplicate column '" +
                     cells[c].text + "'");
    }
    names.push_back(std::move(cells[c].text));
  }
  if (all_numbers) {
    return failure(name + ": line " + std::to_string(line) +
                   ": missing header: the first row is all numbers; it must name the columns");
  }

  TableReadResult r;
  r.columns = std::make_shared<const std::vector<std::string>>(std::move(names));
  const size_t width = r.columns->size();
  while (scanner.next(cells, line, error)) {
    if (cells.size() != width) {
      return failure(name + ": line " + std::to_string(line) + ": expected " +
                     std::to_string(width) + " columns, found " + std::to_string(cells.size()));
    }
    std::vector<RecordValue> row;
    row.reserve(width);
    for (CsvCell& cell : cells) row.push_back(csv_value(cell));
    r.rows.push_back(std::move(row));
  }
  if (!error.empty()) return failure(name + ": " + error);
  return r;
}

TableReadResult read_csv_file(const std::string& path) {
  std::string text;
  if (std::string e = read_text(path, text); !e.empty()) return failure(e);
  return parse_csv(text, path);
}

TableReadResult parse_json_table(std::string_view text, const std::string& name) {
  if (std::string e = text_problem(text, false); !e.empty()) return failure(name + ": " + e);
  const size_t start = text.find_first_not_of(" \t\r\n");
  if (start == std::string_view::npos) return failure(name + ": empty file");
  TableReadResult r;
  if (text[start] == '[') {
    Json doc;
    try {
      doc = Json::parse(text.begin(), text.end());
    } catch (const std::exception& e) {
      return failure(name + ": invalid JSON: " + e.what());
    }
    for (size_t i = 0; i < doc.size(); ++i) {
      if (std::string e = json_row(doc[i], r); !e.empty()) {
        return failure(name + ": record " + std::to_string(i) + ": " + e);
      }
    }
  } else if (text[start] == '{') {
    size_t pos = 0;
    int line = 0;
    while (pos < text.size()) {
      size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      const std::string_view row_text = text.substr(pos, end - pos);
      pos = end + 1;
      ++line;
      if (row_text.find_first_not_of(" \t\r") == std::string_view::npos) continue;
      const std::string where = name + ": line " + std::to_string(line) + ": ";
      Json object;
      try {
        object = Json::parse(row_text.begin(), row_text.end());
      } catch (const std::exception& e) {
        return failure(where + "invalid JSON: " + e.what());
      }
      if (std::string e = json_row(object, r); !e.empty()) return failure(where + e);
    }
  } else {
    return failure(name + ": expected a JSON array of objects or JSON lines (one object a line)");
  }
  if (!r.columns) r.columns = std::make_shared<const std::vector<std::string>>();
  return r;
}

TableReadResult read_json_file(const std::string& path) {
  std::string text;
  if (std::string e = read_text(path, text); !e.empty()) return failure(e);
  return parse_json_table(text, path);
}

std::string check_record_columns(const Columns& first, const Record& record) {
  if (!record.columns) return "record has no column list";
  if (record.values.size() != record.columns->size()) {
    return "record has " + std::to_string(record.values.size()) + " values for " +
           std::to_string(record.columns->size()) + " columns " + join(*record.columns);
  }
  if (first && first != record.columns && *first != *record.columns) {
    return "record columns " + join(*record.columns) + " differ from the first record's " +
           join(*first);
  }
  return "";
}

std::string CsvWriter::open(const std::string& path) {
  path_ = path;
  columns_.reset();
  return open_output(path, out_);
}

std::string CsvWriter::write(const Record& record) {
  if (!out_.is_open()) return path_ + ": writer is not open";
  if (std::string e = check_record_columns(columns_, record); !e.empty()) {
    return path_ + ": " + e;
  }
  std::string line;
  if (!columns_) {
    columns_ = record.columns;
    for (size_t c = 0; c < columns_->size(); ++c) {
      line += (c ? "," : "") + csv_quote((*columns_)[c]);
    }
    line += '\n';
  }
  for (size_t c = 0; c < record.values.size(); ++c) {
    line += (c ? "," : "") + csv_cell(record.values[c]);
  }
  line += '\n';
  out_ << line;
  if (!out_) return path_ + ": write failed";
  return "";
}

std::string CsvWriter::close() {
  if (!out_.is_open()) return "";
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || !out_) return path_ + ": write failed";
  return "";
}

std::string JsonWriter::open(const std::string& path) {
  path_ = path;
  columns_.reset();
  count_ = 0;
  return open_output(path, out_);
}

std::string JsonWriter::write(const Record& record) {
  if (!out_.is_open()) return path_ + ": writer is not open";
  if (std::string e = check_record_columns(columns_, record); !e.empty()) {
    return path_ + ": " + e;
  }
  if (!columns_) columns_ = record.columns;
  out_ << (count_ == 0 ? "[\n  " : ",\n  ")
       << json_object(record).dump(-1, ' ', false, Json::error_handler_t::replace);
  ++count_;
  if (!out_) return path_ + ": write failed";
  return "";
}

std::string JsonWriter::close() {
  if (!out_.is_open()) return "";
  out_ << (count_ == 0 ? "[]\n" : "\n]\n");
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || !out_) return path_ + ": write failed";
  return "";
}

}  // namespace affordflow

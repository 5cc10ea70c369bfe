// csv_source / json_source / csv_sink / json_sink: tables of Records from and to files.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/record.h"
#include "io/table_io.h"

namespace affordflow {
namespace {

struct CsvFormat {
  static constexpr const char* kSource = "csv_source";
  static constexpr const char* kSink = "csv_sink";
  static constexpr const char* kDefaultPath = "table.csv";
  static constexpr const char* kName = "CSV";
  using Writer = CsvWriter;
  static TableReadResult read(const std::string& path) { return read_csv_file(path); }
};

struct JsonFormat {
  static constexpr const char* kSource = "json_source";
  static constexpr const char* kSink = "json_sink";
  static constexpr const char* kDefaultPath = "table.json";
  static constexpr const char* kName = "JSON";
  using Writer = JsonWriter;
  static TableReadResult read(const std::string& path) { return read_json_file(path); }
};

struct TableSourceParams {
  std::string path;
  double period_s = 0.0;

  template <class V>
  void visit(V& v) {
    v("path", path, "table file to read (relative to the graph file)", non_empty());
    v("period_s", period_s, "timestamp step in seconds: row i has timestamp i * period_s",
      at_least(0.0));
  }
};

/// Emits one Record per table row; all rows share one column list.
template <class Format>
class TableSource : public Node {
 public:
  static constexpr const char* kType = Format::kSource;
  using Params = TableSourceParams;

  struct Ports {
    OutputPort<Record> record;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("io");
    d.doc(std::string("Reads a ") + Format::kName +
          " table and emits one record per row; row i has timestamp i * period_s.");
    return {d.output<Record>("record", "one table row; columns from the file")};
  }

  TableSource(const Params& p, Ports ports)
      : p_(p), ports_(ports), period_ns_(static_cast<int64_t>(std::llround(p.period_s * 1e9))) {}

  Status open(const NodeEnvironment& env) override {
    table_ = Format::read(env.read_path(p_.path));
    next_ = 0;
    if (!table_.error.empty()) return Status::Error(table_.error);
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    if (ctx.stop_requested() || next_ >= table_.rows.size()) {
      ctx.end_of_stream();
      return Status::Ok();
    }
    auto record = std::make_shared<Record>();
    record->columns = table_.columns;
    record->values = std::move(table_.rows[next_]);
    ctx.emit(ports_.record, std::move(record), static_cast<int64_t>(next_) * period_ns_);
    ++next_;
    if (next_ >= table_.rows.size()) ctx.end_of_stream();
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  int64_t period_ns_;
  TableReadResult table_;
  size_t next_ = 0;
};

template <class Format>
struct TableSinkParams {
  std::string path = Format::kDefaultPath;

  template <class V>
  void visit(V& v) {
    v("path", path, "table file to write (relative to the run directory)", non_empty().written());
  }
};

/// Writes every Record as a table row; all records must have the first one's columns.
template <class Format>
class TableSink : public Node {
 public:
  static constexpr const char* kType = Format::kSink;
  using Params = TableSinkParams<Format>;

  struct Ports {
    InputPort<Record> record;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("io");
    d.doc(std::string("Writes records as one ") + Format::kName +
          " table; every record must have the first record's columns. Flushed at the end.");
    return {d.input<Record>("record", "rows to write")};
  }

  TableSink(const Params& p, Ports ports) : p_(p), ports_(ports) {}
  ~TableSink() override { writer_.close(); }

  Status open(const NodeEnvironment& env) override {
    const std::string path = env.write_path(p_.path);
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (!parent.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(parent, ec);
      if (ec) {
        return Status::Error(parent.string() + ": cannot create the directory: " + ec.message());
      }
    }
    return status_of(writer_.open(path));
  }

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.record)) return Status::Ok();
    return status_of(writer_.write(ctx.get(ports_.record)));
  }

  Status finish(ProcessContext&) override { return status_of(writer_.close()); }

 private:
  static Status status_of(const std::string& error) {
    return error.empty() ? Status::Ok() : Status::Error(error);
  }

  Params p_;
  Ports ports_;
  typename Format::Writer writer_;
};

using CsvSource = TableSource<CsvFormat>;
using JsonSource = TableSource<JsonFormat>;
using CsvSink = TableSink<CsvFormat>;
using JsonSink = TableSink<JsonFormat>;

}  // namespace

AFFORDFLOW_REGISTER_NODE(CsvSource);
AFFORDFLOW_REGISTER_NODE(JsonSource);
AFFORDFLOW_REGISTER_NODE(CsvSink);
AFFORDFLOW_REGISTER_NODE(JsonSink);

}  // namespace affordflow

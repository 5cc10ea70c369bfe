#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <system_error>
#include <variant>
#include <vector>

#include "io/table_io.h"

namespace affordflow {
namespace {

namespace fs = std::filesystem;

class TableTempDir {
 public:
  TableTempDir() {
    std::random_device rd;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("affordflow_table_io_") + (info ? info->name() : "test") + "_" +
                       std::to_string(rd()) + std::to_string(rd());
    for (char& c : name)
      if (c == '/') c = '_';
    path_ = fs::temp_directory_path() / name;
    fs::create_directories(path_);
  }
  ~TableTempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

using Columns = std::shared_ptr<const std::vector<std::string>>;

Columns columns(std::vector<std::string> names) {
  return std::make_shared<const std::vector<std::string>>(std::move(names));
}

Record record(const Columns& cols, std::vector<RecordValue> values) {
  Record r;
  r.columns = cols;
  r.values = std::move(values);
  return r;
}

/// Values equal, with NaN equal to NaN.
void expect_same_value(const RecordValue& expected, const RecordValue& actual) {
  ASSERT_EQ(expected.index(), actual.index());
  if (const auto* d = std::get_if<double>(&expected); d && std::isnan(*d)) {
    EXPECT_TRUE(std::isnan(std::get<double>(actual)));
    return;
  }
  EXPECT_EQ(expected, actual);
}

std::vector<std::vector<RecordValue>> sample_rows() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {
      {int64_t{0}, std::string("plain"), 0.1, std::string("")},
      {int64_t{-7}, std::string("comma, inside"), 2.0, std::string("say \"hi\"")},
      {std::numeric_limits<int64_t>::max(), std::string("two\nlines"), 1e300,
       std::string("  padded  ")},
      {std::numeric_limits<int64_t>::min(), std::string("42"), -1.0 / 3.0, std::string("1.5")},
      {int64_t{3}, std::string("crlf\r\nend"), 1.5e-300, std::string("nan")},
      {int64_t{4}, std::string("\"quoted\""), nan, std::string(",")},
  };
}

TEST(Csv, QuotingRoundTrip) {
  TableTempDir dir;
  const std::string path = dir.file("table.csv");
  const Columns cols = columns({"id", "name, with comma", "value", "note"});
  const auto rows = sample_rows();
  {
    CsvWriter writer;
    ASSERT_EQ(writer.open(path), "");
    for (const auto& row : rows) ASSERT_EQ(writer.write(record(cols, row)), "");
    ASSERT_EQ(writer.close(), "");
  }
  const TableReadResult read = read_csv_file(path);
  ASSERT_EQ(read.error, "");
  ASSERT_TRUE(read.columns);
  EXPECT_EQ(*read.columns, *cols);
  ASSERT_EQ(read.rows.size(), rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    ASSERT_EQ(read.rows[r].size(), rows[r].size());
    for (size_t c = 0; c < rows[r].size(); ++c) {
      SCOPED_TRACE("row " + std::to_string(r) + " column " + std::to_string(c));
      expect_same_value(rows[r][c], read.rows[r][c]);
    }
  }
}

TEST(Csv, ParsesQuotedFieldsAndTypes) {
  const TableReadResult t = parse_csv(
      "a,b,c\r\n1,\"x,\"\"y\"\"\nz\",1.0\r\n-3,abc,1e3\r\n\"5\",,99999999999999999999\r\n",
      "t.csv");
  ASSERT_EQ(t.error, "");
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[0][0], RecordValue(int64_t{1}));
  EXPECT_EQ(t.rows[0][1], RecordValue(std::string("x,\"y\"\nz")));
  EXPECT_EQ(t.rows[0][2], RecordValue(1.0));
  EXPECT_EQ(t.rows[1][0], RecordValue(int64_t{-3}));
  EXPECT_EQ(t.rows[1][1], RecordValue(std::string("abc")));
  EXPECT_EQ(t.rows[1][2], RecordValue(1000.0));
  EXPECT_EQ(t.rows[2][0], RecordValue(std::string("5")));  // quoted: stays text
  EXPECT_EQ(t.rows[2][1], RecordValue(std::string("")));
  EXPECT_TRUE(std::holds_alternative<double>(t.rows[2][2]));  // beyond int64
}

TEST(Csv, HeaderOnlyHasNoRows) {
  const TableReadResult t = parse_csv("a,b\n", "t.csv");
  ASSERT_EQ(t.error, "");
  EXPECT_EQ(t.columns->size(), 2u);
  EXPECT_TRUE(t.rows.empty());
}

TEST(Csv, WrongColumnCountNamesTheLine) {
  const TableReadResult t = parse_csv("a,b\n1,2\n3\n4,5\n", "t.csv");
  EXPECT_NE(t.error.find("t.csv: line 3"), std::string::npos) << t.error;
  EXPECT_NE(t.error.find("expected 2 columns, found 1"), std::string::npos) << t.error;

  // A quoted newline counts as a line.
  const TableReadResult q = parse_csv("a,b\n\"x\ny\",2\n1,2,3\n", "q.csv");
  EXPECT_NE(q.error.find("q.csv: line 4"), std::string::npos) << q.error;
}

TEST(Csv, EmptyFileAndMissingHeaderAreErrors) {
  EXPECT_NE(parse_csv("", "e.csv").error.find("e.csv"), std::string::npos);
  EXPECT_NE(parse_csv("\n\n", "e.csv").error, "");
  EXPECT_NE(parse_csv("1,2\n3,4\n", "h.csv").error.find("header"), std::string::npos);
  EXPECT_NE(parse_csv("a,,c\n1,2,3\n", "h.csv").error, "");
  EXPECT_NE(parse_csv("a,a\n1,2\n", "h.csv").error, "");
}

TEST(Csv, MalformedQuotesAreErrors) {
  const TableReadResult u = parse_csv("a,b\n1,\"open\n2,3\n", "u.csv");
  EXPECT_NE(u.error.find("u.csv: line 2"), std::string::npos) << u.error;
  EXPECT_NE(parse_csv("a,b\n1,\"x\"y\n", "u.csv").error, "");
  EXPECT_NE(parse_csv("a,b\n1,x\"y\n", "u.csv").error, "");
}

TEST(Csv, MissingFileIsAnError) {
  TableTempDir dir;
  const std::string path = dir.file("missing.csv");
  EXPECT_NE(read_csv_file(path).error.find(path), std::string::npos);
}

TEST(Csv, WriterRejectsDifferentColumns) {
  TableTempDir dir;
  CsvWriter writer;
  ASSERT_EQ(writer.open(dir.file("t.csv")), "");
  ASSERT_EQ(writer.write(record(columns({"a", "b"}), {int64_t{1}, int64_t{2}})), "");
  const std::string error = writer.write(record(columns({"a", "c"}), {int64_t{1}, int64_t{2}}));
  EXPECT_NE(error.find("[a, b]"), std::string::npos) << error;
  EXPECT_NE(error.find("[a, c]"), std::string::npos) << error;
  EXPECT_EQ(writer.close(), "");
}

TEST(FormatDouble, ShortestAndNeverIntegral) {
  EXPECT_EQ(format_double(2.0), "2.0");
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(format_double(-1.5), "-1.5");
  EXPECT_EQ(format_double(1e20), "1e+20");
  EXPECT_EQ(format_double(std::numeric_limits<double>::infinity()), "inf");
  const double third = 1.0 / 3.0;
  EXPECT_EQ(std::stod(format_double(third)), third);
}

TEST(Json, RoundTrip) {
  TableTempDir dir;
  const std::string path = dir.file("table.json");
  const Columns cols = columns({"z_id", "a_name", "m_value", "note"});  // not sorted
  const auto rows = sample_rows();
  {
    JsonWriter writer;
    ASSERT_EQ(writer.open(path), "");
    for (const auto& row : rows) ASSERT_EQ(writer.write(record(cols, row)), "");
    ASSERT_EQ(writer.close(), "");
  }
  const TableReadResult read = read_json_file(path);
  ASSERT_EQ(read.error, "");
  ASSERT_TRUE(read.columns);
  EXPECT_EQ(*read.columns, *cols);
  ASSERT_EQ(read.rows.size(), rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    for (size_t c = 0; c < rows[r].size(); ++c) {
      SCOPED_TRACE("row " + std::to_string(r) + " column " + std::to_string(c));
      expect_same_value(rows[r][c], read.rows[r][c]);
    }
  }
}

TEST(Json, EmptyArrayHasNoRows) {
  TableTempDir dir;
  const std::string path = dir.file("empty.json");
  {
    JsonWriter writer;
    ASSERT_EQ(writer.open(path), "");
    ASSERT_EQ(writer.close(), "");
  }
  const TableReadResult read = read_json_file(path);
  ASSERT_EQ(read.error, "");
  EXPECT_TRUE(read.rows.empty());
}

TEST(Json, ReadsJsonLines) {
  const TableReadResult t =
      parse_json_table("{\"b\": 1, \"a\": \"x\"}\n\n{\"a\": \"y\", \"b\": 2.5}\n", "t.jsonl");
  ASSERT_EQ(t.error, "");
  EXPECT_EQ(*t.columns, (std::vector<std::string>{"b", "a"}));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0][0], RecordValue(int64_t{1}));
  EXPECT_EQ(t.rows[1][0], RecordValue(2.5));
  EXPECT_EQ(t.rows[1][1], RecordValue(std::string("y")));
}

TEST(Json, ErrorsNameTheProblem) {
  EXPECT_NE(parse_json_table("", "e.json").error, "");
  EXPECT_NE(parse_json_table("[{\"a\": true}]", "b.json").error.find("boolean"), std::string::npos);
  EXPECT_NE(parse_json_table("[{\"a\": 1}, {\"b\": 2}]", "k.json").error.find("'a'"),
            std::string::npos);
  EXPECT_NE(parse_json_table("[{\"a\": 1}, 3]", "o.json").error, "");
  EXPECT_NE(parse_json_table("[{\"a\": 1,]", "s.json").error.find("s.json"), std::string::npos);
  const TableReadResult l = parse_json_table("{\"a\": 1}\n{\"a\": }\n", "l.jsonl");
  EXPECT_NE(l.error.find("l.jsonl: line 2"), std::string::npos) << l.error;
  EXPECT_NE(parse_json_table("42", "n.json").error, "");
}

}  // namespace
}  // namespace affordflow

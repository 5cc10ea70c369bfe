#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "affordflow/engine/graph.h"
#include "affordflow/engine/registry.h"
#include "affordflow/engine/scheduler.h"

namespace affordflow {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::path(::testing::TempDir()) / ("write_paths_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(WritePaths, InsideTheRunDirectoryIsFine) {
  for (const char* p : {"", "a.csv", "sub/a.csv", "sub/../a.csv", "./a.csv", "a/b/../../c.csv"})
    EXPECT_EQ(write_path_problem(p, "runs/x", {}, false), "") << p;
  // An absolute path inside the run directory is inside it.
  const std::string run = fs::absolute("runs/x").string();
  EXPECT_EQ(write_path_problem(run + "/a.csv", "runs/x", {}, false), "");
  EXPECT_EQ(write_path_problem(run + "/a.csv", run + "/", {}, false), "");
}

TEST(WritePaths, LeavingItIsAProblemUnlessTheDirectoryIsAllowed) {
  for (const char* p :
       {"../a.csv", "../../../../tmp/x.csv", "sub/../../a.csv", "/tmp/x.csv", "/", ".."}) {
    const std::string why = write_path_problem(p, "runs/x", {}, false);
    EXPECT_NE(why.find("leads outside the run directory"), std::string::npos) << p << ": " << why;
  }
  EXPECT_EQ(write_path_problem("/tmp/x.csv", "runs/x", {"/tmp"}, false), "");
  EXPECT_EQ(write_path_problem("/tmp/x.csv", "runs/x", {"/tmp/"}, false), "");
  EXPECT_EQ(write_path_problem("../shared/a.csv", "runs/x", {"runs/shared"}, false), "");
  // A directory whose name only starts like the allowed one is another directory.
  EXPECT_NE(write_path_problem("/tmpx/a.csv", "runs/x", {"/tmp"}, false), "");
  EXPECT_NE(write_path_problem("../x2/a.csv", "runs/x", {}, false), "");
}

TEST(WritePaths, SymlinksOutOfTheRunDirectoryAreCaughtWhenFollowed) {
  const fs::path run = fresh_dir("links_run");
  const fs::path outside = fresh_dir("links_outside");
  fs::create_directory_symlink(outside, run / "out");
  fs::create_directory_symlink(run / "in_target", run / "in");
  fs::create_directories(run / "in_target");
  EXPECT_EQ(write_path_problem("out/a.csv", run.string(), {}, false), "") << "lexically inside";
  const std::string why = write_path_problem("out/a.csv", run.string(), {}, true);
  EXPECT_NE(why.find("through a symlink"), std::string::npos) << why;
  EXPECT_NE(why.find(outside.string()), std::string::npos) << why;
  EXPECT_EQ(write_path_problem("out/a.csv", run.string(), {outside.string()}, true), "");
  EXPECT_EQ(write_path_problem("in/a.csv", run.string(), {}, true), "") << "a link inside";
  EXPECT_EQ(write_path_problem("new/dir/a.csv", run.string(), {}, true), "") << "not there yet";
}

TEST(WritePaths, ValidationNamesTheNodeTheParameterAndTheLine) {
  LoadResult r = load_graph_text(R"(nodes:
  count: {type: counter, params: {count: 3}}
  fine: {type: csv_sink, params: {path: sub/counts.csv}}
  up: {type: csv_sink, params: {path: ../../x.csv}}
edges:
  - {from: count.record, to: fine.record}
  - {from: count.record, to: up.record}
)",
                                 "escape.yaml");
  ASSERT_TRUE(r.ok()) << format_diagnostics(r.diagnostics);
  auto ds = check_write_paths(*r.graph, "runs/x");
  ASSERT_EQ(ds.size(), 1u) << format_diagnostics(ds);
  EXPECT_EQ(ds[0].code, "write-outside-run");
  EXPECT_EQ(ds[0].where.file, "escape.yaml");
  EXPECT_EQ(ds[0].where.line, 4);
  EXPECT_NE(ds[0].message.find("node 'up': parameter 'path': '../../x.csv'"), std::string::npos)
      << ds[0].message;
  EXPECT_TRUE(check_write_paths(*r.graph, "runs/x", {"."}).empty()) << "cwd allowed";
}

TEST(WritePaths, ARunThatSkipsValidationIsRefusedWhenTheNodeOpens) {
  // The scheduler's own check: a graph built or loaded without check_write_paths writes nothing
  // outside its run directory either.
  const fs::path run = fresh_dir("open_run");
  const fs::path target = fresh_dir("open_outside") / "x.csv";
  LoadResult r = load_graph_text(
      "nodes:\n  count: {type: counter, params: {count: 3}}\n"
      "  table: {type: csv_sink, params: {path: '" +
          target.string() +
          "'}}\n"
          "edges:\n  - {from: count.record, to: table.record}\n",
      "absolute.yaml");
  ASSERT_TRUE(r.ok()) << format_diagnostics(r.diagnostics);
  RunOptions o;
  o.run_dir = run.string();
  RunSummary s = run_graph(*r.graph, o);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.error.find("node 'table' (csv_sink) failed to open"), std::string::npos) << s.error;
  EXPECT_NE(s.error.find("leads outside the run directory"), std::string::npos) << s.error;
  EXPECT_NE(s.error.find("--allow-write DIR"), std::string::npos) << s.error;
  EXPECT_FALSE(fs::exists(target));
  o.allowed_write_dirs = {target.parent_path().string()};
  s = run_graph(*r.graph, o);
  EXPECT_TRUE(s.ok) << s.error;
  EXPECT_TRUE(fs::exists(target));
}

TEST(WritePaths, EveryParameterDocumentedAsWrittenIsChecked) {
  // A node that writes says so in its parameter's doc ("relative to the run directory", "in the
  // run directory"); each such parameter must carry the written-path constraint, or the loader
  // would let it leave the run directory.
  int written = 0;
  for (const NodeTypeInfo* t : NodeRegistry::instance().all()) {
    for (const ParamInfo& p : t->params) {
      if (p.kind != ParamKind::kString) continue;
      const bool says = p.doc.find("relative to the run directory") != std::string::npos ||
                        p.doc.find("in the run directory") != std::string::npos;
      if (says) {
        EXPECT_TRUE(p.constraint.written_path) << t->name << "." << p.name << ": " << p.doc;
      }
      written += p.constraint.written_path;
    }
  }
  // Builds that skip areas register fewer (16 in the asan preset, 27 with every area).
  EXPECT_GT(written, 10) << "too few written parameters: the check above saw almost none";
}

}  // namespace
}  // namespace affordflow

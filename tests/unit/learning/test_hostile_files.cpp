// The learning readers on hostile files (tests/data/hostile/{dataset,npy,model}): each is a
// clear error naming the file, within a second and 100 MB.
#include <gtest/gtest.h>

#include "../hostile_files.h"
#include "learning/dataset_io.h"
#include "learning/model.h"
#include "learning/npy.h"

namespace affordflow::learning {
namespace {

using testing::check_hostile_inputs;

TEST(HostileFiles, DatasetTablesAreClearErrors) {
  check_hostile_inputs("dataset", [](const std::string& p) { return read_dataset(p).error; });
}

TEST(HostileFiles, NpyArraysAreClearErrors) {
  check_hostile_inputs("npy", [](const std::string& p) { return read_npy(p).error; });
}

// Each case is a model directory; the error names the directory or the file in it.
TEST(HostileFiles, ModelDirectoriesAreClearErrors) {
  EXPECT_EQ(load_model("tests/data/hostile/model/seed_model").error, "") << "the cases' seed";
  check_hostile_inputs("model", [](const std::string& p) { return load_model(p).error; });
}

}  // namespace
}  // namespace affordflow::learning

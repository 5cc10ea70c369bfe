// Model files: save -> load -> predict equals the in-memory model bit for bit, for each
// architecture; damaged, truncated, mismatched and foreign model files are
// errors naming the file and the field.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "learning/dataset_io.h"
#include "learning/experiment.h"
#include "learning/model.h"
#include "learning/npy.h"

namespace affordflow::learning {
namespace {

namespace fs = std::filesystem;

AffordanceDataset dataset() {
  SyntheticDatasetOptions o;
  o.augmented_per_pose = 5;
  o.canonical_presets = true;
  o.presets = {"BALAN", "EGI"};
  return make_synthetic_dataset(o);  // 240 trials
}

ExperimentOptions small(Method method) {
  ExperimentOptions o;
  o.method = method;
  o.seed = 4;
  o.som_grnn.tool_pose_som = SomShape{6, 8, Lattice::kHexagonal};
  o.som_grnn.affordance_som = SomShape{5, 6, Lattice::kRectangular};
  o.som_grnn.som_training.epochs = 15;
  o.multi_model.som = SomShape{5, 6, Lattice::kHexagonal};
  o.multi_model.som_training.epochs = 15;
  return o;
}

/// A fresh directory of this test's own: CTest runs the tests of one fixture in parallel
/// processes, so the name carries the test's name.
std::string scratch(const std::string& name) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path p = fs::temp_directory_path() /
                     ("affordflow_model_test_" + name + "_" + (test ? test->name() : ""));
  fs::remove_all(p);
  return p.string();
}

std::vector<char> bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::string& path, const std::vector<char>& b) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(b.data(), static_cast<std::streamsize>(b.size()));
}

/// save -> load -> the same predictions, bit for bit, on every trial.
void expect_round_trip(const AffordanceDataset& ds, const ExperimentOptions& o,
                       const std::string& preset, const std::string& name) {
  const AffordanceModel m = train_affordance_model(ds, o, preset);
  const std::string dir = scratch(name);
  ASSERT_EQ(save_model(m, dir), "");
  const ModelLoadResult r = load_model(dir);
  ASSERT_EQ(r.error, "") << r.error;
  const std::string column = m.info().preset;
  const Eigen::MatrixXd& x = ds.features.at(column);
  const Eigen::MatrixXd a = m.predict(x, ds.trials);
  const Eigen::MatrixXd b = r.model->predict(x, ds.trials);
  ASSERT_EQ(a.rows(), b.rows());
  EXPECT_TRUE(a == b) << name << ": max difference " << (a - b).cwiseAbs().maxCoeff();
  EXPECT_EQ(r.model->info().architecture, m.info().architecture);
  EXPECT_EQ(r.model->info().preset, column);
  EXPECT_EQ(r.model->info().action_values, ds.action_values);
  EXPECT_EQ(r.model->info().tool_poses.size(), 60u);  // 20 tools x 3 grasps
  EXPECT_EQ(r.model->info().dataset_fingerprint, dataset_fingerprint(ds, column));
  EXPECT_EQ(r.model->info().seed, 4u);
  // Saving the loaded model gives the same files.
  const std::string again = scratch(name + "_again");
  ASSERT_EQ(save_model(*r.model, again), "");
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(bytes_of(e.path().string()),
              bytes_of((fs::path(again) / e.path().filename()).string()))
        << e.path().filename();
}

TEST(ModelFiles, SomGrnnRoundTripIsBitExact) {
  const AffordanceDataset ds = dataset();
  expect_round_trip(ds, small(Method::kSomGrnn), "BALAN", "som_grnn");
}

TEST(ModelFiles, MultiModelRoundTripIsBitExact) {
  const AffordanceDataset ds = dataset();
  expect_round_trip(ds, small(Method::kMultiModel), "BALAN", "multi_oriented");
  ExperimentOptions canonical = small(Method::kMultiModel);
  canonical.multi_model.variant = MultiModelVariant::kCanonical;
  expect_round_trip(ds, canonical, "BALAN", "multi_canonical");
}

TEST(ModelFiles, TheTrainedModelIsTheExperimentsAllTrialsModel) {
  const AffordanceDataset ds = dataset();
  const ExperimentOptions o = small(Method::kSomGrnn);
  const AffordanceModel m = train_affordance_model(ds, o, "BALAN");
  const SomGrnnModel ref = train_on_all(ds, o, "BALAN");
  EXPECT_TRUE(m.predict(ds.features.at("BALAN")) == ref.predict(ds.features.at("BALAN")));
}

TEST(ModelFiles, EffectCategoriesRoundTripIsBitExact) {
  const AffordanceDataset ds = dataset();
  const ExperimentOptions o = small(Method::kEffectCategories);
  expect_round_trip(ds, o, "BALAN", "effect_categories");
  // The model tells tool-poses apart (a round trip of a constant would prove little), and its
  // SVMs are OpenCV's YAML files beside the arrays.
  const AffordanceModel m = train_affordance_model(ds, o, "BALAN");
  const Eigen::MatrixXd y = m.predict(ds.features.at("BALAN"));
  EXPECT_GT((y.rowwise() - y.row(0)).cwiseAbs().maxCoeff(), 0.0);
  ASSERT_NE(m.effect_categories(), nullptr);
  const std::string dir = scratch("effect_categories");
  ASSERT_EQ(save_model(m, dir), "");
  EXPECT_TRUE(fs::exists(fs::path(dir) / "svm_0.yml"));
  EXPECT_TRUE(fs::exists(fs::path(dir) / "centroids.npy"));
  // A changed SVM file fails its checksum, naming the file.
  std::vector<char> b = bytes_of((fs::path(dir) / "svm_0.yml").string());
  b[b.size() / 2] ^= 0x20;
  write_bytes((fs::path(dir) / "svm_0.yml").string(), b);
  const ModelLoadResult r = load_model(dir);
  EXPECT_EQ(r.model, nullptr);
  EXPECT_NE(r.error.find("svm_0.yml: checksum"), std::string::npos) << r.error;
  fs::remove(fs::path(dir) / "svm_0.yml");
  EXPECT_NE(load_model(dir).error.find("svm_0.yml: missing"), std::string::npos);
}

TEST(ModelFiles, TheModelRefusesAnotherFeatureLayout) {
  const AffordanceDataset ds = dataset();
  const AffordanceModel m = train_affordance_model(ds, small(Method::kSomGrnn), "BALAN");
  const size_t dim = static_cast<size_t>(ds.features.at("BALAN").cols());
  EXPECT_EQ(m.check_input("omsegi:BALAN", dim), "");
  const std::string e = m.check_input("omsegi:EGI", dim);
  EXPECT_NE(e.find("the model reads BALAN feature vectors (omsegi:BALAN"), std::string::npos) << e;
  EXPECT_NE(m.check_input("omsegi:BALAN", dim + 1), "");
  EXPECT_NE(m.check_input("omsegi:BALAN:canonical", dim), "");
  EXPECT_THROW(m.predict(Eigen::MatrixXd::Zero(1, static_cast<Eigen::Index>(dim) - 1)),
               std::invalid_argument);
  Eigen::MatrixXd nan = ds.features.at("BALAN").topRows(1);
  nan(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(m.predict(nan), std::invalid_argument);
  EXPECT_EQ(preset_of_descriptor("omsegi:EGI:canonical"), "EGI_CANON");
  EXPECT_EQ(preset_of_descriptor("shape2d"), "SHAPE2D");
}

class DamagedModel : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch("damaged");
    const AffordanceModel m = train_affordance_model(dataset(), small(Method::kSomGrnn), "BALAN");
    ASSERT_EQ(save_model(m, dir_), "");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (fs::path(dir_) / name).string(); }
  std::string load_error() const { return load_model(dir_).error; }
  void edit_manifest(const std::string& from, const std::string& to) {
    std::vector<char> b = bytes_of(file("model.json"));
    std::string s(b.begin(), b.end());
    const size_t at = s.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    write_bytes(file("model.json"), {s.begin(), s.end()});
  }
  std::string dir_;
};

TEST_F(DamagedModel, TruncatedArrayNamesTheFile) {
  std::vector<char> b = bytes_of(file("tool_pose_som.npy"));
  b.resize(b.size() - 9);
  write_bytes(file("tool_pose_som.npy"), b);
  const std::string e = load_error();
  EXPECT_NE(e.find("tool_pose_som.npy"), std::string::npos) << e;
  EXPECT_NE(e.find("bytes of data"), std::string::npos) << e;
}

TEST_F(DamagedModel, FlippedBytesFailTheChecksum) {
  for (const char* name : {"tool_pose_som.npy", "grnn_targets.npy"}) {
    SetUp();
    std::vector<char> b = bytes_of(file(name));
    b[b.size() - 3] ^= 0x5A;
    write_bytes(file(name), b);
    const std::string e = load_error();
    EXPECT_NE(e.find(name), std::string::npos) << e;
    EXPECT_NE(e.find("checksum"), std::string::npos) << e;
  }
}

TEST_F(DamagedModel, AHeaderThatLiesIsAnError) {
  std::vector<char> b = bytes_of(file("grnn_inputs.npy"));
  std::string s(b.begin(), b.end());
  const size_t at = s.find("'shape': (");
  ASSERT_NE(at, std::string::npos);
  s.replace(at, 10, "'shape': (9");  // 9xxx rows: far more than the file holds
  write_bytes(file("grnn_inputs.npy"), {s.begin(), s.end()});
  const std::string e = load_error();
  EXPECT_NE(e.find("grnn_inputs.npy"), std::string::npos) << e;
}

TEST_F(DamagedModel, WrongVersionFormatAndArchitecture) {
  edit_manifest("\"version\": 1", "\"version\": 7");
  std::string e = load_error();
  EXPECT_NE(e.find("model.json: field 'version': format version 7"), std::string::npos) << e;
  SetUp();
  edit_manifest("\"architecture\": \"som-grnn\"", "\"architecture\": \"svm-forest\"");
  e = load_error();
  EXPECT_NE(e.find("field 'architecture'"), std::string::npos) << e;
  SetUp();
  // Another architecture's name over a som-grnn model's files: its own section is missing.
  edit_manifest("\"architecture\": \"som-grnn\"", "\"architecture\": \"effect-categories\"");
  e = load_error();
  EXPECT_NE(e.find("field 'effect_categories': missing"), std::string::npos) << e;
  SetUp();
  edit_manifest("\"format\": \"affordflow-affordance-model\"", "\"format\": \"something\"");
  EXPECT_NE(load_error().find("field 'format'"), std::string::npos);
}

TEST_F(DamagedModel, DimensionsThatDisagreeNameTheField) {
  edit_manifest("\"dim\": 24", "\"dim\": 25");
  const std::string e = load_error();
  EXPECT_NE(e.find("tool_pose_som.npy"), std::string::npos) << e;
  EXPECT_NE(e.find("the model needs 48 x 25"), std::string::npos) << e;
}

TEST_F(DamagedModel, MissingFieldsAndFiles) {
  edit_manifest("\"sigma\"", "\"sigma_\"");
  EXPECT_NE(load_error().find("field 'som_grnn.sigma': missing"), std::string::npos)
      << load_error();
  SetUp();
  fs::remove(file("affordance_som.npy"));
  EXPECT_NE(load_error().find("affordance_som.npy: cannot open"), std::string::npos)
      << load_error();
  SetUp();
  write_bytes(file("model.json"), {'{', '"'});
  EXPECT_NE(load_error().find("model.json: not valid JSON"), std::string::npos) << load_error();
  SetUp();
  fs::remove(file("model.json"));
  EXPECT_NE(load_error().find("model.json: missing"), std::string::npos) << load_error();
  EXPECT_NE(load_model(file("nothing_here")).error.find("not a model directory"),
            std::string::npos);
}

TEST(Npy, WritesWhatNumpyReadsAndReadsItBack) {
  const std::string dir = scratch("npy");
  fs::create_directories(dir);
  Eigen::MatrixXd m(3, 4);
  for (int i = 0; i < 12; ++i) m(i / 4, i % 4) = 0.25 * i - 1.0;
  const std::string path = (fs::path(dir) / "m.npy").string();
  ASSERT_EQ(write_npy(path, m), "");
  const std::vector<char> b = bytes_of(path);
  const std::string head(b.begin(), b.begin() + 128);
  EXPECT_EQ(head.substr(0, 6), "\x93NUMPY");
  EXPECT_NE(head.find("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }"),
            std::string::npos);
  EXPECT_EQ((b.size() - 12 * 8) % 64, 0u);  // header padded to 64 bytes
  double second = 0;                        // row-major: the second value is m(0, 1)
  std::memcpy(&second, b.data() + (b.size() - 12 * 8) + 8, 8);
  EXPECT_EQ(second, m(0, 1));
  const NpyReadResult r = read_npy(path);
  ASSERT_EQ(r.error, "");
  EXPECT_TRUE(r.matrix == m);
  EXPECT_EQ(r.crc32, npy_crc32(m));
}

/// A .npy file with `header` as its dict and `values` doubles of data.
std::string crafted_npy(const std::string& dir, const std::string& header, size_t values) {
  std::string h = header;
  while ((10 + h.size() + 1) % 64) h += ' ';
  h += '\n';
  std::string b = std::string("\x93NUMPY\x01\x00", 8);
  b += static_cast<char>(h.size() & 0xFF);
  b += static_cast<char>(h.size() >> 8);
  b += h;
  b.append(values * 8, '\0');
  const std::string path = (fs::path(dir) / "c.npy").string();
  write_bytes(path, {b.begin(), b.end()});
  return path;
}

TEST(Npy, ShapesAreReadAsNumpyWritesThem) {
  const std::string dir = scratch("npy_shapes");
  fs::create_directories(dir);
  const auto shape_of = [&](const std::string& shape, size_t values) {
    const NpyReadResult r = read_npy(crafted_npy(
        dir, "{'descr': '<f8', 'fortran_order': False, 'shape': " + shape + ", }", values));
    return r.error.empty() ? std::to_string(r.matrix.rows()) + "x" + std::to_string(r.matrix.cols())
                           : std::string("error");
  };
  EXPECT_EQ(shape_of("(3, 4)", 12), "3x4");
  EXPECT_EQ(shape_of("(5,)", 5), "1x5");
  EXPECT_EQ(shape_of("()", 1), "1x1");
  EXPECT_EQ(shape_of("(0, 4)", 0), "0x4");
  EXPECT_EQ(shape_of("(5)", 5), "error");                       // not a tuple
  EXPECT_EQ(shape_of("(,5)", 5), "error");                      // empty element
  EXPECT_EQ(shape_of("(1 2, 3)", 36), "error");                 // digits split by a space
  EXPECT_EQ(shape_of("(2, 3, 2)", 12), "error");                // 3-D
  EXPECT_EQ(shape_of("(4611686018427387904, 4)", 4), "error");  // overflow when multiplied
  EXPECT_EQ(shape_of("(3, 4)", 11), "error");                   // fewer values than promised
  const NpyReadResult big =
      read_npy(crafted_npy(dir, "{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }", 2));
  EXPECT_NE(big.error.find("dtype '<f4'"), std::string::npos) << big.error;
  EXPECT_NE(read_npy(dir).error.find("not a regular file"), std::string::npos);
}

}  // namespace
}  // namespace affordflow::learning

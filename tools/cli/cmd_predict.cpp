// `affordflow predict --model DIR (--cloud CLOUD | --features CSV) [--phi DEG --delta CM]
// [--json]`: a saved affordance model's predictions for a tool cloud (its OMS-EGI computed as the
// model's preset says) or for feature vectors read from a table.

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "features/omsegi.h"
#include "io/cloud_io.h"
#include "io/table_io.h"
#include "learning/model.h"

namespace affordflow::cli {

namespace {

using namespace affordflow::learning;

struct PredictArgs {
  std::string model;
  std::string cloud;
  std::string features;
  std::string descriptor;
  double phi = 0.0;
  double delta = 0.0;
  bool grasp_given = false;
  bool json = false;
};

/// The OMS-EGI of a cloud file in the model's preset and variant; "" or the error.
std::string cloud_features(const AffordanceModel& m, const std::string& path, Eigen::MatrixXd* x,
                           std::string* descriptor) {
  OmsEgiSpec spec;
  OmsEgiVariant variant = OmsEgiVariant::kOriented;
  if (!omsegi_dataset_preset(m.info().preset, &spec, &variant))
    return "the model reads " + m.info().preset +
           " features, which are not OMS-EGI: give them with --features CSV";
  CloudReadResult read = read_cloud_file(path, true);
  if (!read.error.empty()) return read.error;
  read.cloud.frame = omsegi_frame(variant);  // files carry no frame: the model states it
  const OmsEgiResult r = compute_omsegi(read.cloud, spec, omsegi_frame(variant), NormalOptions{});
  if (!r.error.empty()) return path + ": " + r.error;
  x->resize(1, static_cast<Eigen::Index>(r.values.size()));
  for (size_t i = 0; i < r.values.size(); ++i) (*x)(0, static_cast<Eigen::Index>(i)) = r.values[i];
  *descriptor = omsegi_descriptor(spec, variant);
  return "";
}

/// Feature vectors from a CSV: the columns PRESET_0 .. PRESET_{S-1} when the table has them
/// (a dataset's trials.csv: the column names state the preset), else every column
/// (`affordflow features omsegi` output), whose preset only the user can state (`descriptor`,
/// from --descriptor). One prediction per row.
std::string table_features(const AffordanceModel& m, const std::string& path,
                           const std::string& given_descriptor, Eigen::MatrixXd* x,
                           std::string* descriptor) {
  const TableReadResult t = read_csv_file(path);
  if (!t.error.empty()) return t.error;
  const auto dim = static_cast<size_t>(m.info().feature_dim);
  std::vector<size_t> cols;
  for (size_t i = 0; i < dim; ++i) {
    const std::string want = m.info().preset + "_" + std::to_string(i);
    for (size_t c = 0; c < t.columns->size(); ++c)
      if ((*t.columns)[c] == want) cols.push_back(c);
  }
  if (cols.size() != dim) {
    if (t.columns->size() != dim)
      return path + ": neither columns " + m.info().preset + "_0 .. " + m.info().preset + "_" +
             std::to_string(dim - 1) + " nor exactly " + std::to_string(dim) + " columns (it has " +
             std::to_string(t.columns->size()) + "): the model reads " + m.descriptor() +
             " vectors of " + std::to_string(dim) + " values";
    if (given_descriptor.empty())
      return path + ": its columns are not named " + m.info().preset +
             "_0 ..: say which features they are with --descriptor (the model reads " +
             m.descriptor() + ")";
    *descriptor = given_descriptor;
    cols.clear();
    for (size_t c = 0; c < dim; ++c) cols.push_back(c);
  } else {
    *descriptor = m.descriptor();
  }
  if (t.rows.empty()) return path + ": no rows";
  x->resize(static_cast<Eigen::Index>(t.rows.size()), static_cast<Eigen::Index>(dim));
  for (size_t r = 0; r < t.rows.size(); ++r) {
    for (size_t i = 0; i < dim; ++i) {
      double v = 0.0;
      if (!record_number(t.rows[r][cols[i]], &v) || !std::isfinite(v))
        return path + ": line " + std::to_string(r + 2) + ": column '" + (*t.columns)[cols[i]] +
               "' is not a finite number";
      (*x)(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(i)) = v;
    }
  }
  return "";
}

int run_predict(const PredictArgs& a) {
  if (a.cloud.empty() == a.features.empty()) {
    std::cerr << "error: give one of --cloud CLOUD or --features CSV\n";
    return 2;
  }
  const ModelLoadResult loaded = load_model(a.model);
  if (!loaded.error.empty()) {
    std::cerr << "error: " << loaded.error << "\n";
    return 1;
  }
  const AffordanceModel& m = *loaded.model;
  const bool canonical =
      m.multi_model() && m.multi_model()->variant() == MultiModelVariant::kCanonical;
  if (canonical != a.grasp_given) {
    std::cerr << "error: " << a.model
              << (canonical ? " is a canonical multi-model: give the grasp with --phi and --delta"
                            : " takes no grasp: --phi and --delta are for canonical multi-models")
              << "\n";
    return 2;
  }
  Eigen::MatrixXd x;
  std::string descriptor;
  const std::string e = a.cloud.empty()
                            ? table_features(m, a.features, a.descriptor, &x, &descriptor)
                            : cloud_features(m, a.cloud, &x, &descriptor);
  if (!e.empty()) {
    std::cerr << "error: " << e << "\n";
    return 1;
  }
  if (std::string c = m.check_input(descriptor, static_cast<size_t>(x.cols())); !c.empty()) {
    std::cerr << "error: " << c << "\n";
    return 1;
  }
  TrialInfo grasp;
  grasp.phi_deg = a.phi;
  grasp.delta_cm = a.delta;
  Eigen::MatrixXd y;
  try {
    y = m.predict(x, std::vector<TrialInfo>(static_cast<size_t>(x.rows()), grasp));
  } catch (const std::exception& ex) {
    std::cerr << "error: " << ex.what() << "\n";
    return 1;
  }
  const ModelInfo& info = m.info();
  nlohmann::ordered_json out;
  out["model"] = a.model;
  out["architecture"] = info.architecture;
  out["features"] = descriptor;
  out["action"] = info.action;
  out["action_values"] = info.action_values;
  out["action_unit"] = info.action_unit;
  out["effect_unit"] = info.effect_unit;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (Eigen::Index r = 0; r < y.rows(); ++r) {
    Eigen::Index best = 0;
    y.row(r).maxCoeff(&best);
    std::vector<double> effects;
    for (Eigen::Index k = 0; k < y.cols(); ++k) effects.push_back(y(r, k));
    rows.push_back({{"effects", effects},
                    {"best_action", info.action_values[static_cast<size_t>(best)]},
                    {"best_effect", y(r, best)}});
  }
  out["predictions"] = rows;
  if (a.json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("%s model (%s, %s): predicted %s effect in %s per %s value (%s)\n",
              info.architecture.c_str(), info.preset.c_str(), a.model.c_str(), info.action.c_str(),
              info.effect_unit.c_str(), info.action.c_str(), info.action_unit.c_str());
  for (Eigen::Index r = 0; r < y.rows(); ++r) {
    Eigen::Index best = 0;
    y.row(r).maxCoeff(&best);
    if (y.rows() > 1) std::printf("row %ld:\n", static_cast<long>(r + 1));
    for (Eigen::Index k = 0; k < y.cols(); ++k)
      std::printf("  %8g  %.4f%s\n", info.action_values[static_cast<size_t>(k)], y(r, k),
                  k == best ? "  <- best" : "");
  }
  return 0;
}

}  // namespace

void add_predict_command(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand(
      "predict", "predict a tool-pose's affordances (effect of every action) with a saved model");
  auto a = std::make_shared<PredictArgs>();
  cmd->add_option("--model", a->model,
                  "model directory (affordflow learn --save-model, learn_affordances models:)")
      ->required();
  cmd->add_option("--cloud", a->cloud,
                  "tool cloud (.pcd/.ply, metres) in the model's frame (oriented: hand)");
  cmd->add_option("--features", a->features,
                  "CSV of feature vectors: columns PRESET_0.. (a dataset's trials.csv) or exactly "
                  "the model's values; one prediction per row");
  cmd->add_option("--descriptor", a->descriptor,
                  "what the --features columns are when they are not named PRESET_i (e.g. "
                  "omsegi:BALAN); checked against the model");
  auto* phi = cmd->add_option("--phi", a->phi, "canonical multi-model: grasp orientation, degrees");
  auto* delta =
      cmd->add_option("--delta", a->delta, "canonical multi-model: grasp displacement, cm");
  phi->needs(delta);
  delta->needs(phi);
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([=]() {
    a->grasp_given = phi->count() > 0;
    *exit_code = run_predict(*a);
  });
}

}  // namespace affordflow::cli

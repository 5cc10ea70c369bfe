// predict_affordance: a saved affordance model (model.h) applied to feature vectors.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/feature_vector.h"
#include "affordflow/types/record.h"
#include "learning/model.h"

namespace affordflow {
namespace {

using namespace affordflow::learning;

struct PredictParams {
  std::string model;

  template <class V>
  void visit(V& v) {
    v("model", model,
      "model directory (model.json + arrays), written by learn_affordances `models:` or "
      "`affordflow learn --save-model`; relative to the graph file",
      non_empty());
  }
};

/// The prediction table's columns: the best action, its predicted effect, then every action's.
std::shared_ptr<const std::vector<std::string>> prediction_columns(size_t actions) {
  std::vector<std::string> c = {"descriptor", "best_action", "best_effect"};
  for (size_t i = 0; i < actions; ++i) c.push_back("eff_" + std::to_string(i));
  return std::make_shared<const std::vector<std::string>>(std::move(c));
}

class PredictAffordance : public Node {
 public:
  static constexpr const char* kType = "predict_affordance";
  using Params = PredictParams;
  struct Ports {
    InputPort<FeatureVector> features;
    OutputPort<Record> prediction;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("learning");
    d.doc(
        "Predicts the affordance vector of a tool-pose from its feature vector with a saved "
        "model: the effect of every action value of the model (eff_i for model.json's "
        "action.values[i], in its effect_unit, metres) and the action with the largest "
        "predicted effect. A vector of another preset or length than the model's is an error.");
    return {d.input<FeatureVector>("features",
                                   "feature vector of the model's preset (e.g. omsegi:BALAN)"),
            d.output<Record>("prediction",
                             "descriptor, best_action (an action value, in the model's action "
                             "unit), best_effect, eff_0 .. eff_K-1 (effect_unit)")};
  }
  PredictAffordance(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status open(const NodeEnvironment& env) override {
    name_ = env.name;
    const ModelLoadResult r = load_model(env.read_path(p_.model));
    if (!r.error.empty()) return Status::Error("node '" + name_ + "': " + r.error);
    if (const MultiModel* mm = r.model->multi_model();
        mm && mm->variant() == MultiModelVariant::kCanonical)
      return Status::Error("node '" + name_ + "': " + p_.model +
                           " is a canonical multi-model, which needs each tool-pose's grasp; "
                           "predict with `affordflow predict --phi --delta` instead");
    model_ = r.model;
    columns_ = prediction_columns(model_->info().action_values.size());
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    if (!ctx.has(ports_.features)) return Status::Ok();
    const FeatureVector& fv = ctx.get(ports_.features);
    if (std::string e = model_->check_input(fv.descriptor, fv.values.size()); !e.empty())
      return Status::Error("node '" + name_ + "', input features: " + e);
    Eigen::MatrixXd x(1, static_cast<Eigen::Index>(fv.values.size()));
    for (size_t i = 0; i < fv.values.size(); ++i) x(0, static_cast<Eigen::Index>(i)) = fv.values[i];
    if (!x.allFinite())
      return Status::Error("node '" + name_ + "', input features: non-finite values");
    const Eigen::MatrixXd y = model_->predict(x);
    Eigen::Index best = 0;
    y.row(0).maxCoeff(&best);
    auto rec = std::make_shared<Record>();
    rec->columns = columns_;
    rec->values = {fv.descriptor, model_->info().action_values[static_cast<size_t>(best)],
                   y(0, best)};
    for (Eigen::Index k = 0; k < y.cols(); ++k) rec->values.emplace_back(y(0, k));
    ctx.emit(ports_.prediction, std::shared_ptr<const Record>(std::move(rec)),
             ctx.packet(ports_.features).timestamp_ns);
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  std::string name_;
  std::shared_ptr<const AffordanceModel> model_;
  std::shared_ptr<const std::vector<std::string>> columns_;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(PredictAffordance);

}  // namespace affordflow

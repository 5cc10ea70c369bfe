// predict_affordance: a saved affordance model (model.h) applied to feature vectors.

#include <Eigen/Core>
#include <cstdint>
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
  int64_t average = 1;

  template <class V>
  void visit(V& v) {
    v("model", model,
      "model directory (model.json + arrays), written by learn_affordances `models:` or "
      "`affordflow learn --save-model`; relative to the graph file",
      non_empty());
    v("average", average,
      "N: the predictions of N consecutive vectors of one timestamp (e.g. omsegi_augment's "
      "samples + 1 turns of one perceived model) are averaged into one, so a feature that a "
      "turn of a degree changes does not decide the action alone",
      range(1, 100000));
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
        "predicted effect. A vector of another preset or length than the model's is an error. "
        "With `average` N it emits one record per N vectors of one timestamp, their predicted "
        "affordance vectors' mean; fewer than N before the timestamp changes or the stream "
        "ends is an error.");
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
    const int64_t t = ctx.packet(ports_.features).timestamp_ns;
    if (count_ > 0 && t != timestamp_) return incomplete("at timestamp " + std::to_string(t));
    if (count_ == 0) {
      sum_ = y.row(0);
      timestamp_ = t;
      descriptor_ = fv.descriptor;
    } else {
      sum_ += y.row(0);
    }
    if (++count_ < p_.average) return Status::Ok();
    const Eigen::RowVectorXd mean = sum_ / static_cast<double>(count_);
    count_ = 0;
    Eigen::Index best = 0;
    mean.maxCoeff(&best);
    auto rec = std::make_shared<Record>();
    rec->columns = columns_;
    rec->values = {descriptor_, model_->info().action_values[static_cast<size_t>(best)],
                   mean(best)};
    for (Eigen::Index k = 0; k < mean.size(); ++k) rec->values.emplace_back(mean(k));
    ctx.emit(ports_.prediction, std::shared_ptr<const Record>(std::move(rec)), timestamp_);
    return Status::Ok();
  }

  Status finish(ProcessContext&) override {
    return count_ > 0 ? incomplete("when the stream ended") : Status::Ok();
  }

 private:
  Status incomplete(const std::string& when) const {
    return Status::Error("node '" + name_ + "': average " + std::to_string(p_.average) +
                         " expects that many vectors of one timestamp; timestamp " +
                         std::to_string(timestamp_) + " had " + std::to_string(count_) + " " +
                         when);
  }

  Params p_;
  Ports ports_;
  std::string name_;
  std::shared_ptr<const AffordanceModel> model_;
  std::shared_ptr<const std::vector<std::string>> columns_;
  Eigen::RowVectorXd sum_;
  int64_t count_ = 0;
  int64_t timestamp_ = 0;
  std::string descriptor_;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(PredictAffordance);

}  // namespace affordflow

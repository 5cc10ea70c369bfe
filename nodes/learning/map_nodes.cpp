// som_map and grnn_regressor: the two learning stages of the parallel-SOMs architecture (thesis
// 6.4) as graph nodes, so that a graph resizes a map, swaps the regressor or reuses a trained
// stage without C++. learn_affordances stays the evaluation harness over the same algorithms.

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/feature_vector.h"
#include "learning/grnn.h"
#include "learning/npy.h"
#include "learning/som.h"

namespace affordflow {
namespace {

using namespace affordflow::learning;
namespace fs = std::filesystem;

/// The collected vectors as matrix rows; "" or what is wrong (naming the port and the packet).
std::string matrix_of(const std::vector<Packet>& packets, const std::string& port,
                      Eigen::MatrixXd* m, std::string* descriptor = nullptr) {
  if (packets.empty()) return port + ": no vectors";
  const FeatureVector& first = packets.front().get<FeatureVector>();
  m->resize(static_cast<Eigen::Index>(packets.size()),
            static_cast<Eigen::Index>(first.values.size()));
  for (size_t i = 0; i < packets.size(); ++i) {
    const FeatureVector& f = packets[i].get<FeatureVector>();
    if (f.values.size() != first.values.size() || f.descriptor != first.descriptor)
      return port + ": vector " + std::to_string(i) + " is " + f.descriptor + " of " +
             std::to_string(f.values.size()) + " values, the first " + first.descriptor + " of " +
             std::to_string(first.values.size());
    for (size_t k = 0; k < f.values.size(); ++k) {
      if (!std::isfinite(f.values[k]))
        return port + ": vector " + std::to_string(i) + " has a non-finite value at " +
               std::to_string(k);
      (*m)(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = f.values[k];
    }
  }
  if (descriptor) *descriptor = first.descriptor;
  return "";
}

std::shared_ptr<const FeatureVector> vector_of(const std::string& descriptor,
                                               const Eigen::RowVectorXd& v) {
  auto f = std::make_shared<FeatureVector>();
  f->descriptor = descriptor;
  for (Eigen::Index i = 0; i < v.size(); ++i) f->values.push_back(static_cast<float>(v(i)));
  return f;
}

// ---- som_map ---------------------------------------------------------------------------------

struct SomMapParams {
  int rows = 15;
  int cols = 20;
  std::string lattice = "hexagonal";
  int epochs = SomTrainOptions{}.epochs;
  int seed = 1;
  std::string load;
  std::string save;

  template <class V>
  void visit(V& v) {
    v("rows", rows, "lattice rows (the thesis: 15)", range(1, 1000));
    v("cols", cols, "lattice columns (the thesis: 20)", range(1, 1000));
    v("lattice", lattice, "hexagonal or rectangular", one_of({"hexagonal", "rectangular"}));
    v("epochs", epochs, "batch training epochs", range(1, 100000));
    v("seed", seed, "seed of the initialisation", at_least(0));
    v("load", load,
      "prototypes to use instead of training: a .npy of rows*cols x dim values (relative to the "
      "graph file; written by `save`); empty = train on the input vectors");
    v("save", save, "write the prototypes to this .npy (relative to the run directory)");
  }
};

class SomMap : public Node {
 public:
  static constexpr const char* kType = "som_map";
  using Params = SomMapParams;
  struct Ports {
    InputPort<FeatureVector> vectors;
    OutputPort<FeatureVector> coordinates;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("learning");
    d.doc(
        "A self-organising map (batch training, linear initialisation, thesis 6.4.2): trains on "
        "every input vector (or loads saved prototypes) and maps each vector to the lattice "
        "position of its best-matching unit, in input order and with its timestamp.");
    return {
        d.input<FeatureVector>("vectors", "vectors of one descriptor and length").make_collect(),
        d.output<FeatureVector>("coordinates",
                                "BMU lattice position (x, y; descriptor som:RxC) per vector")};
  }
  SomMap(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status open(const NodeEnvironment& env) override {
    name_ = env.name;
    if (!p_.load.empty()) load_path_ = env.read_path(p_.load);
    if (!p_.save.empty()) save_path_ = env.write_path(p_.save);
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    const std::vector<Packet>& in = ctx.collected(ports_.vectors);
    Eigen::MatrixXd x;
    if (std::string e = matrix_of(in, "vectors", &x); !e.empty())
      return Status::Error("node '" + name_ + "': " + e);
    SomShape shape{p_.rows, p_.cols, Lattice::kHexagonal};
    parse_lattice(p_.lattice, shape.lattice);
    Som som;
    try {
      if (!load_path_.empty()) {
        const NpyReadResult r = read_npy(load_path_);
        if (!r.error.empty()) return Status::Error("node '" + name_ + "': load: " + r.error);
        if (r.matrix.rows() != shape.units() || r.matrix.cols() != x.cols())
          return Status::Error("node '" + name_ + "': load: " + load_path_ + " holds " +
                               std::to_string(r.matrix.rows()) + " x " +
                               std::to_string(r.matrix.cols()) + " prototypes, the map needs " +
                               std::to_string(shape.units()) + " x " + std::to_string(x.cols()));
        som = Som(shape, r.matrix);
      } else {
        SomTrainOptions o;
        o.epochs = p_.epochs;
        o.seed = static_cast<uint64_t>(p_.seed);
        som = train_som(x, shape, o).som;
      }
    } catch (const std::exception& e) {
      return Status::Error("node '" + name_ + "': " + e.what());
    }
    if (!save_path_.empty()) {
      std::error_code ec;
      fs::create_directories(fs::path(save_path_).parent_path(), ec);
      if (std::string e = write_npy(save_path_, som.prototypes()); !e.empty())
        return Status::Error("node '" + name_ + "': save: " + e);
    }
    const std::string descriptor =
        "som:" + std::to_string(shape.rows) + "x" + std::to_string(shape.cols);
    const Eigen::MatrixX2d pos = som.bmu_positions(x);
    for (size_t i = 0; i < in.size(); ++i)
      ctx.emit(ports_.coordinates, vector_of(descriptor, pos.row(static_cast<Eigen::Index>(i))),
               in[i].timestamp_ns);
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  std::string name_, load_path_, save_path_;
};

// ---- grnn_regressor --------------------------------------------------------------------------

struct GrnnParams {
  double sigma = 0.0;
  int folds = SigmaSearchOptions{}.folds;
  int seed = 1;
  std::string load;
  std::string save;

  template <class V>
  void visit(V& v) {
    v("sigma", sigma,
      "kernel width; 0 = chosen by k-fold cross-validation and recursive line search (thesis "
      "6.4.2.b)",
      at_least(0));
    v("folds", folds, "cross-validation folds of the sigma search", range(2, 100));
    v("seed", seed, "seed of the fold assignment", at_least(0));
    v("load", load,
      "a trained regressor to use (a directory written by `save`, relative to the graph file); "
      "then the node has no inputs/targets ports");
    v("save", save,
      "write the trained regressor (grnn.json, inputs.npy, targets.npy) to this directory "
      "(relative to the run directory)");
  }
};

class GrnnRegressor : public Node {
 public:
  static constexpr const char* kType = "grnn_regressor";
  using Params = GrnnParams;
  struct Ports {
    InputPort<FeatureVector> inputs;
    InputPort<FeatureVector> targets;
    InputPort<FeatureVector> queries;
    OutputPort<FeatureVector> predictions;
  };
  static Ports declare(NodeDecl& d, const Params& p) {
    d.category("learning");
    d.doc(
        "A general regression neural network (Nadaraya-Watson, Gaussian kernel): trained on the "
        "pairs of `inputs` and `targets` (in order), or loaded; predicts a target vector for "
        "every vector of `queries`, in order and with its timestamp.");
    Ports ports;
    if (p.load.empty()) {
      ports.inputs = d.input<FeatureVector>("inputs", "training inputs").make_collect();
      ports.targets =
          d.input<FeatureVector>("targets", "training targets, one per input").make_collect();
    }
    ports.queries = d.input<FeatureVector>("queries", "vectors to predict for").make_collect();
    ports.predictions = d.output<FeatureVector>(
        "predictions", "one per query (descriptor: the targets', or grnn when loaded)");
    return ports;
  }
  GrnnRegressor(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status open(const NodeEnvironment& env) override {
    name_ = env.name;
    if (!p_.save.empty()) save_dir_ = env.write_path(p_.save);
    if (p_.load.empty()) return Status::Ok();
    const std::string dir = env.read_path(p_.load);
    std::ifstream f((fs::path(dir) / "grnn.json").string());
    if (!f) return Status::Error("node '" + name_ + "': load: " + dir + "/grnn.json: missing");
    std::stringstream text;
    text << f.rdbuf();
    try {
      const nlohmann::json j = nlohmann::json::parse(text.str());
      if (j.value("format", "") != "affordflow-grnn" || j.value("version", 0) != 1)
        return Status::Error("node '" + name_ + "': load: " + dir +
                             "/grnn.json: not an affordflow-grnn version 1 file");
      const double sigma = j.at("sigma").get<double>();
      descriptor_ = j.value("descriptor", std::string("grnn"));
      const NpyReadResult in = read_npy((fs::path(dir) / "inputs.npy").string());
      const NpyReadResult out = read_npy((fs::path(dir) / "targets.npy").string());
      if (!in.error.empty() || !out.error.empty())
        return Status::Error("node '" + name_ +
                             "': load: " + (in.error.empty() ? out.error : in.error));
      grnn_ = std::make_shared<const Grnn>(in.matrix, out.matrix, sigma);
    } catch (const std::exception& e) {
      return Status::Error("node '" + name_ + "': load: " + dir + ": " + e.what());
    }
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    const auto fail = [&](const std::string& e) {
      return Status::Error("node '" + name_ + "': " + e);
    };
    try {
      if (!grnn_) {
        Eigen::MatrixXd x, y;
        if (std::string e = matrix_of(ctx.collected(ports_.inputs), "inputs", &x); !e.empty())
          return fail(e);
        if (std::string e = matrix_of(ctx.collected(ports_.targets), "targets", &y, &descriptor_);
            !e.empty())
          return fail(e);
        if (x.rows() != y.rows())
          return fail(std::to_string(x.rows()) + " inputs but " + std::to_string(y.rows()) +
                      " targets (they pair in order)");
        if (p_.sigma > 0.0) {
          grnn_ = std::make_shared<const Grnn>(x, y, p_.sigma);
        } else {
          SigmaSearchOptions so;
          so.folds = p_.folds;
          so.seed = static_cast<uint64_t>(p_.seed);
          grnn_ = std::make_shared<const Grnn>(fit_grnn(x, y, so));
        }
        if (!save_dir_.empty()) {
          std::error_code ec;
          fs::create_directories(save_dir_, ec);
          for (const auto& [file, m] :
               {std::pair<const char*, const Eigen::MatrixXd*>{"inputs.npy", &grnn_->inputs()},
                {"targets.npy", &grnn_->targets()}})
            if (std::string e = write_npy((fs::path(save_dir_) / file).string(), *m); !e.empty())
              return fail("save: " + e);
          std::ofstream j((fs::path(save_dir_) / "grnn.json").string(), std::ios::trunc);
          j << nlohmann::json{{"format", "affordflow-grnn"},
                              {"version", 1},
                              {"sigma", grnn_->sigma()},
                              {"descriptor", descriptor_}}
                   .dump(2)
            << "\n";
          if (!j) return fail("save: " + save_dir_ + "/grnn.json: cannot write");
        }
      }
      const std::vector<Packet>& queries = ctx.collected(ports_.queries);
      if (queries.empty()) return Status::Ok();
      Eigen::MatrixXd q;
      if (std::string e = matrix_of(queries, "queries", &q); !e.empty()) return fail(e);
      if (q.cols() != grnn_->inputs().cols())
        return fail("queries have " + std::to_string(q.cols()) +
                    " values, the regressor's inputs " + std::to_string(grnn_->inputs().cols()));
      const Eigen::MatrixXd pred = grnn_->predict(q);
      for (size_t i = 0; i < queries.size(); ++i)
        ctx.emit(ports_.predictions, vector_of(descriptor_, pred.row(static_cast<Eigen::Index>(i))),
                 queries[i].timestamp_ns);
    } catch (const std::exception& e) {
      return fail(e.what());
    }
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  std::string name_, save_dir_, descriptor_ = "grnn";
  std::shared_ptr<const Grnn> grnn_;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(SomMap);
AFFORDFLOW_REGISTER_NODE(GrnnRegressor);

}  // namespace affordflow

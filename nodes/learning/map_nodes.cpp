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
      "a trained map to use instead of training (a directory written by `save`: som.json with "
      "its lattice, prototypes.npy; relative to the graph file); its lattice replaces rows, "
      "cols and lattice; empty = train on the input vectors");
    v("save", save,
      "write the trained map (som.json, prototypes.npy) to this directory (relative to the run "
      "directory)",
      written_path());
  }

  std::string validate() const {
    if (!load.empty() && !save.empty()) return "load, save: a loaded map is not saved again";
    return "";
  }
};

/// A small JSON file of a saved stage, read with every field checked; "" or the error.
std::string read_json_file(const std::string& path, nlohmann::json* out) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return path + ": missing or not a regular file";
  if (fs::file_size(path, ec) > (1u << 20)) return path + ": larger than 1 MiB";
  std::ifstream f(path);
  std::stringstream text;
  text << f.rdbuf();
  try {
    *out = nlohmann::json::parse(text.str());
  } catch (const std::exception& e) {
    return path + ": not valid JSON (" + e.what() + ")";
  }
  if (!out->is_object()) return path + ": not a JSON object";
  return "";
}

std::string check_header(const nlohmann::json& j, const std::string& path, const char* format) {
  if (!j.contains("format") || j["format"] != format)
    return path + ": field 'format': not \"" + format + "\"";
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"] != 1)
    return path + ": field 'version': not 1";
  return "";
}

/// A saved array that must be finite and, when `cols` >= 0, have that many columns.
std::string read_array(const std::string& path, Eigen::Index rows, Eigen::Index cols,
                       Eigen::MatrixXd* out) {
  NpyReadResult r = read_npy(path);
  if (!r.error.empty()) return r.error;
  if (r.matrix.size() == 0) return path + ": holds no values";
  if ((rows >= 0 && r.matrix.rows() != rows) || (cols >= 0 && r.matrix.cols() != cols))
    return path + ": " + std::to_string(r.matrix.rows()) + " x " + std::to_string(r.matrix.cols()) +
           " values, expected " + (rows >= 0 ? std::to_string(rows) : std::string("any")) + " x " +
           (cols >= 0 ? std::to_string(cols) : std::string("any"));
  if (!r.matrix.allFinite()) return path + ": holds non-finite values";
  *out = std::move(r.matrix);
  return "";
}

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
    if (!p_.save.empty()) save_dir_ = env.write_path(p_.save);
    if (p_.load.empty()) return Status::Ok();
    const std::string dir = env.read_path(p_.load);
    const std::string json_path = (fs::path(dir) / "som.json").string();
    nlohmann::json j;
    std::string e = read_json_file(json_path, &j);
    if (e.empty()) e = check_header(j, json_path, "affordflow-som");
    SomShape shape;
    if (e.empty()) {
      for (const char* k : {"rows", "cols", "dim"})
        if (e.empty() && (!j.contains(k) || !j[k].is_number_integer() || j[k] < 1 || j[k] > 100000))
          e = json_path + ": field '" + k + "': not an integer in 1 .. 100000";
      if (e.empty() && (!j.contains("lattice") || !j["lattice"].is_string() ||
                        !parse_lattice(j["lattice"].get<std::string>(), shape.lattice)))
        e = json_path + ": field 'lattice': not hexagonal or rectangular";
    }
    Eigen::MatrixXd prototypes;
    if (e.empty()) {
      shape.rows = j["rows"].get<int>();
      shape.cols = j["cols"].get<int>();
      if (shape.rows > 1000 || shape.cols > 1000)
        e = json_path + ": a lattice of " + std::to_string(shape.rows) + " x " +
            std::to_string(shape.cols) + " (at most 1000 x 1000)";
    }
    if (e.empty())
      e = read_array((fs::path(dir) / "prototypes.npy").string(), shape.units(),
                     j["dim"].get<int>(), &prototypes);
    if (!e.empty()) return Status::Error("node '" + name_ + "': load: " + e);
    loaded_ = std::make_shared<const Som>(shape, std::move(prototypes));
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    const std::vector<Packet>& in = ctx.collected(ports_.vectors);
    Eigen::MatrixXd x;
    if (std::string e = matrix_of(in, "vectors", &x); !e.empty())
      return Status::Error("node '" + name_ + "': " + e);
    Som som;
    if (loaded_) {
      if (loaded_->dim() != x.cols())
        return Status::Error("node '" + name_ + "': the loaded map's prototypes have " +
                             std::to_string(loaded_->dim()) + " values, the vectors " +
                             std::to_string(x.cols()));
      som = *loaded_;
    } else {
      SomShape shape{p_.rows, p_.cols, Lattice::kHexagonal};
      parse_lattice(p_.lattice, shape.lattice);
      SomTrainOptions o;
      o.epochs = p_.epochs;
      o.seed = static_cast<uint64_t>(p_.seed);
      try {
        som = train_som(x, shape, o).som;
      } catch (const std::exception& e) {
        return Status::Error("node '" + name_ + "': " + e.what());
      }
      if (!save_dir_.empty()) {
        std::error_code ec;
        fs::create_directories(save_dir_, ec);
        if (std::string e =
                write_npy((fs::path(save_dir_) / "prototypes.npy").string(), som.prototypes());
            !e.empty())
          return Status::Error("node '" + name_ + "': save: " + e);
        std::ofstream j((fs::path(save_dir_) / "som.json").string(), std::ios::trunc);
        j << nlohmann::json{{"format", "affordflow-som"},
                            {"version", 1},
                            {"rows", shape.rows},
                            {"cols", shape.cols},
                            {"lattice", lattice_name(shape.lattice)},
                            {"dim", som.dim()}}
                 .dump(2)
          << "\n";
        if (!j) return Status::Error("node '" + name_ + "': save: " + save_dir_ + "/som.json");
      }
    }
    const SomShape& shape = som.shape();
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
  std::string name_, save_dir_;
  std::shared_ptr<const Som> loaded_;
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
      "(relative to the run directory)",
      written_path());
  }

  std::string validate() const {
    if (!load.empty() && !save.empty()) return "load, save: a loaded regressor is not saved again";
    return "";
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
        "predictions", "one per query (descriptor: the targets' descriptor, also when loaded)");
    return ports;
  }
  GrnnRegressor(const Params& p, Ports ports) : p_(p), ports_(ports) {}

  Status open(const NodeEnvironment& env) override {
    name_ = env.name;
    if (!p_.save.empty()) save_dir_ = env.write_path(p_.save);
    if (p_.load.empty()) return Status::Ok();
    const std::string dir = env.read_path(p_.load);
    const std::string json_path = (fs::path(dir) / "grnn.json").string();
    nlohmann::json j;
    std::string e = read_json_file(json_path, &j);
    if (e.empty()) e = check_header(j, json_path, "affordflow-grnn");
    if (e.empty() && (!j.contains("sigma") || !j["sigma"].is_number() ||
                      !(j["sigma"].get<double>() > 0) || !std::isfinite(j["sigma"].get<double>())))
      e = json_path + ": field 'sigma': not a positive number";
    if (e.empty() && j.contains("descriptor") && !j["descriptor"].is_string())
      e = json_path + ": field 'descriptor': not a string";
    Eigen::MatrixXd in, out;
    if (e.empty()) e = read_array((fs::path(dir) / "inputs.npy").string(), -1, -1, &in);
    if (e.empty()) e = read_array((fs::path(dir) / "targets.npy").string(), in.rows(), -1, &out);
    if (!e.empty()) return Status::Error("node '" + name_ + "': load: " + e);
    descriptor_ = j.value("descriptor", std::string("grnn"));
    grnn_ = std::make_shared<const Grnn>(in, out, j["sigma"].get<double>());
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

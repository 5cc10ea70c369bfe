#include "learning/model.h"

#include <zlib.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "learning/npy.h"

#ifndef AFFORDFLOW_VERSION
#define AFFORDFLOW_VERSION "unknown"
#endif

namespace affordflow::learning {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* lattice_text(Lattice l) {
  return lattice_name(l);
}

json shape_json(const SomShape& s) {
  return {{"rows", s.rows}, {"cols", s.cols}, {"lattice", lattice_text(s.lattice)}};
}

std::string hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08x", v);
  return buf;
}

/// Errors while reading a manifest: the first one is kept, with the file and the field.
struct ManifestReader {
  std::string file;
  std::string error;

  bool fail(const std::string& field, const std::string& what) {
    if (error.empty()) error = file + ": field '" + field + "': " + what;
    return false;
  }
  const json* at(const json& j, const std::string& key, const std::string& field) {
    if (!j.is_object() || !j.contains(key)) {
      fail(field, "missing");
      return nullptr;
    }
    return &j.at(key);
  }
  bool integer(const json& j, const std::string& key, const std::string& field, int64_t lo,
               int64_t hi, int64_t* out) {
    const json* v = at(j, key, field);
    if (!v) return false;
    if (!v->is_number_integer()) return fail(field, "not an integer");
    const int64_t x = v->get<int64_t>();
    if (x < lo || x > hi)
      return fail(field, std::to_string(x) + " is outside " + std::to_string(lo) + " .. " +
                             std::to_string(hi));
    *out = x;
    return true;
  }
  bool number(const json& j, const std::string& key, const std::string& field, double* out) {
    const json* v = at(j, key, field);
    if (!v) return false;
    if (!v->is_number()) return fail(field, "not a number");
    *out = v->get<double>();
    if (!std::isfinite(*out)) return fail(field, "not finite");
    return true;
  }
  bool text(const json& j, const std::string& key, const std::string& field, std::string* out) {
    const json* v = at(j, key, field);
    if (!v) return false;
    if (!v->is_string()) return fail(field, "not a string");
    *out = v->get<std::string>();
    return true;
  }
  bool shape(const json& j, const std::string& key, const std::string& field, SomShape* out) {
    const json* v = at(j, key, field);
    if (!v) return false;
    int64_t rows = 0, cols = 0;
    std::string lattice;
    if (!integer(*v, "rows", field + ".rows", 1, 1000, &rows) ||
        !integer(*v, "cols", field + ".cols", 1, 1000, &cols) ||
        !text(*v, "lattice", field + ".lattice", &lattice))
      return false;
    out->rows = static_cast<int>(rows);
    out->cols = static_cast<int>(cols);
    if (!parse_lattice(lattice, out->lattice))
      return fail(field + ".lattice", "'" + lattice + "' is not hexagonal or rectangular");
    return true;
  }
};

/// Arrays of a model directory, checked against the manifest's record of them.
class ArrayReader {
 public:
  ArrayReader(std::string dir, const json* arrays, ManifestReader* m)
      : dir_(std::move(dir)), arrays_(arrays), m_(m) {}

  /// The array `name`, which must have `rows` x `cols` values (-1: any).
  bool read(const std::string& name, Eigen::Index rows, Eigen::Index cols, Eigen::MatrixXd* out) {
    if (!m_->error.empty()) return false;
    const std::string field = "arrays." + name;
    const json* a = m_->at(*arrays_, name, field);
    if (!a) return false;
    std::string file;
    int64_t crc = 0;
    if (!m_->text(*a, "file", field + ".file", &file) ||
        !m_->integer(*a, "crc32", field + ".crc32", 0, 0xFFFFFFFFll, &crc))
      return false;
    if (file.empty() || file.find('/') != std::string::npos || file == "." || file == "..")
      return m_->fail(field + ".file", "'" + file + "' is not a file name in the model directory");
    const json* shape = m_->at(*a, "shape", field + ".shape");
    if (!shape) return false;
    if (!shape->is_array() || shape->size() != 2 || !(*shape)[0].is_number_integer() ||
        !(*shape)[1].is_number_integer())
      return m_->fail(field + ".shape", "not [rows, cols]");
    const auto want_rows = (*shape)[0].get<int64_t>(), want_cols = (*shape)[1].get<int64_t>();
    const std::string path = (fs::path(dir_) / file).string();
    NpyReadResult r = read_npy(path);
    if (!r.error.empty()) {
      m_->error = r.error;
      return false;
    }
    if (r.crc32 != static_cast<uint32_t>(crc)) {
      m_->error = path + ": checksum " + hex32(r.crc32) + " differs from model.json's " +
                  hex32(static_cast<uint32_t>(crc)) + " (" + field +
                  ".crc32): the file is corrupt or belongs to another model";
      return false;
    }
    if (r.matrix.rows() != want_rows || r.matrix.cols() != want_cols) {
      m_->error = path + ": " + std::to_string(r.matrix.rows()) + " x " +
                  std::to_string(r.matrix.cols()) + " values, model.json (" + field +
                  ".shape) says " + std::to_string(want_rows) + " x " + std::to_string(want_cols);
      return false;
    }
    if ((rows >= 0 && r.matrix.rows() != rows) || (cols >= 0 && r.matrix.cols() != cols)) {
      m_->error = path + ": " + std::to_string(r.matrix.rows()) + " x " +
                  std::to_string(r.matrix.cols()) + " values, the model needs " +
                  (rows >= 0 ? std::to_string(rows) : std::string("any")) + " x " +
                  (cols >= 0 ? std::to_string(cols) : std::string("any"));
      return false;
    }
    if (r.matrix.size() == 0) {
      m_->error = path + ": holds no values";
      return false;
    }
    if (!r.matrix.allFinite()) {
      m_->error = path + ": holds non-finite values";
      return false;
    }
    *out = std::move(r.matrix);
    return true;
  }

 private:
  std::string dir_;
  const json* arrays_;
  ManifestReader* m_;
};

/// Writes an array and records it in the manifest.
std::string put_array(const std::string& dir, json& arrays, const std::string& name,
                      const Eigen::MatrixXd& m) {
  const std::string file = name + ".npy";
  if (std::string e = write_npy((fs::path(dir) / file).string(), m); !e.empty()) return e;
  arrays[name] = {{"file", file}, {"shape", {m.rows(), m.cols()}}, {"crc32", npy_crc32(m)}};
  return "";
}

}  // namespace

// ---- descriptors -----------------------------------------------------------------------------

std::string preset_of_descriptor(const std::string& descriptor) {
  std::string d = descriptor;
  if (d.rfind("omsegi:", 0) == 0) d = d.substr(7);
  const std::string canonical = ":canonical";
  if (d.size() > canonical.size() &&
      d.compare(d.size() - canonical.size(), canonical.size(), canonical) == 0) {
    d = d.substr(0, d.size() - canonical.size()) + "_CANON";
  }
  for (char& c : d) {
    c = std::isalnum(static_cast<unsigned char>(c))
            ? static_cast<char>(std::toupper(static_cast<unsigned char>(c)))
            : '_';
  }
  return d;
}

std::string dataset_fingerprint(const AffordanceDataset& ds, const std::string& preset) {
  uLong crc = crc32(0L, Z_NULL, 0);
  const auto add = [&](const void* p, size_t n) {
    crc = crc32(crc, static_cast<const Bytef*>(p), static_cast<uInt>(n));
  };
  const auto add_matrix = [&](const Eigen::MatrixXd& m) {
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = m;
    const int64_t dims[2] = {rm.rows(), rm.cols()};
    add(dims, sizeof dims);
    for (Eigen::Index r = 0; r < rm.rows(); ++r)
      add(rm.row(r).data(), sizeof(double) * static_cast<size_t>(rm.cols()));
  };
  if (auto it = ds.features.find(preset); it != ds.features.end()) add_matrix(it->second);
  if (auto it = ds.augmented_features.find(preset); it != ds.augmented_features.end())
    add_matrix(it->second);
  add_matrix(ds.effects);
  for (const TrialInfo& t : ds.trials) {
    add(t.tool.data(), t.tool.size() + 1);
    add(&t.phi_deg, sizeof t.phi_deg);
    add(&t.delta_cm, sizeof t.delta_cm);
  }
  return "crc32:" + hex32(static_cast<uint32_t>(crc));
}

// ---- the model -------------------------------------------------------------------------------

AffordanceModel::AffordanceModel(ModelInfo info, SomGrnnModel model)
    : info_(std::move(info)), model_(std::move(model)) {
  info_.architecture = "som-grnn";
}

AffordanceModel::AffordanceModel(ModelInfo info, MultiModel model)
    : info_(std::move(info)), model_(std::move(model)) {
  info_.architecture = "multi-model";
}

AffordanceModel::AffordanceModel(ModelInfo info, EffectCategoriesModel model)
    : info_(std::move(info)), model_(std::move(model)) {
  info_.architecture = "effect-categories";
}

std::string AffordanceModel::descriptor() const {
  const std::string& p = info_.preset;
  if (p == "SHAPE2D") return "shape2d";
  const std::string canon = "_CANON";
  if (p.size() > canon.size() && p.compare(p.size() - canon.size(), canon.size(), canon) == 0)
    return "omsegi:" + p.substr(0, p.size() - canon.size()) + ":canonical";
  return "omsegi:" + p;
}

std::string AffordanceModel::check_input(const std::string& descriptor, size_t dim) const {
  const std::string preset = preset_of_descriptor(descriptor);
  if (preset != info_.preset || dim != static_cast<size_t>(info_.feature_dim))
    return "the model reads " + info_.preset + " feature vectors (" + this->descriptor() + ", " +
           std::to_string(info_.feature_dim) + " values), got " +
           (descriptor.empty() ? std::string("a vector without descriptor") : descriptor) +
           " with " + std::to_string(dim) + " values";
  return "";
}

Eigen::MatrixXd AffordanceModel::predict(const Eigen::MatrixXd& features,
                                         const std::vector<TrialInfo>& grasps) const {
  if (features.cols() != info_.feature_dim)
    throw std::invalid_argument("the model reads " + std::to_string(info_.feature_dim) +
                                " feature values, got " + std::to_string(features.cols()));
  if (!features.allFinite()) throw std::invalid_argument("non-finite feature values");
  if (const auto* m = std::get_if<SomGrnnModel>(&model_)) return m->predict(features);
  if (const auto* m = std::get_if<EffectCategoriesModel>(&model_)) return m->predict(features);
  const auto& mm = std::get<MultiModel>(model_);
  if (mm.variant() == MultiModelVariant::kCanonical) {
    if (static_cast<Eigen::Index>(grasps.size()) != features.rows())
      throw std::invalid_argument(
          "the canonical multi-model needs the grasp (phi, delta) of every feature vector");
    return mm.predict(features, grasps);
  }
  return mm.predict(features, std::vector<TrialInfo>(static_cast<size_t>(features.rows())));
}

// ---- saving ----------------------------------------------------------------------------------

std::string save_model(const AffordanceModel& model, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return dir + ": cannot create the model directory (" + ec.message() + ")";
  const ModelInfo& info = model.info();
  json j;
  j["format"] = kModelFormat;
  j["version"] = kModelFormatVersion;
  j["architecture"] = info.architecture;
  j["features"] = {
      {"preset", info.preset}, {"descriptor", model.descriptor()}, {"dim", info.feature_dim}};
  j["action"] = {{"name", info.action}, {"values", info.action_values}, {"unit", info.action_unit}};
  j["effect_unit"] = info.effect_unit;
  json poses = json::array();
  for (const TrialInfo& t : info.tool_poses)
    poses.push_back(
        {{"tool", t.tool}, {"family", t.family}, {"phi_deg", t.phi_deg}, {"delta_cm", t.delta_cm}});
  j["tool_poses"] = poses;
  j["provenance"] = {{"dataset_fingerprint", info.dataset_fingerprint},
                     {"trials", info.trials},
                     {"seed", info.seed},
                     {"parameters", info.parameters},
                     {"software", info.software}};
  json arrays = json::object();
  std::string e;
  if (const SomGrnnModel* m = model.som_grnn()) {
    j["som_grnn"] = {{"tool_pose_som", shape_json(m->tool_pose_som().shape())},
                     {"affordance_som", shape_json(m->affordance_som().shape())},
                     {"sigma", m->grnn().sigma()}};
    for (const auto& [name, a] :
         {std::pair<const char*, Eigen::MatrixXd>{"tool_pose_som", m->tool_pose_som().prototypes()},
          {"affordance_som", m->affordance_som().prototypes()},
          {"grnn_inputs", m->x_som()},
          {"grnn_targets", m->y_som()}}) {
      if (e = put_array(dir, arrays, name, a); !e.empty()) return e;
    }
  } else if (const EffectCategoriesModel* cats = model.effect_categories()) {
    const EffectCategoriesModel::Parts p = cats->parts();
    if (e = put_array(dir, arrays, "centroids", p.centroids); !e.empty()) return e;
    if (e = put_array(dir, arrays, "feature_mean", p.mean); !e.empty()) return e;
    if (e = put_array(dir, arrays, "feature_scale", p.scale); !e.empty()) return e;
    json svms = json::array();
    for (size_t k = 0; k < p.svm.models.size(); ++k) {
      if (p.svm.models[k].empty()) {
        svms.push_back(nullptr);
        continue;
      }
      // OpenCV's own YAML of the binary SVM (support vectors, coefficients, kernel): read back
      // by OpenCV it predicts bit for bit as the model that wrote it.
      const std::string file = "svm_" + std::to_string(k) + ".yml";
      const std::string fp = (fs::path(dir) / file).string();
      std::ofstream out(fp, std::ios::binary | std::ios::trunc);
      out << p.svm.models[k];
      out.close();
      if (!out) return fp + ": cannot write";
      const std::string& t = p.svm.models[k];
      const uLong crc = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(t.data()),
                              static_cast<uInt>(t.size()));
      svms.push_back({{"file", file}, {"crc32", static_cast<uint32_t>(crc)}});
    }
    j["effect_categories"] = {
        {"categories", p.svm.classes}, {"svm_c", p.svm.c},
        {"svm_gamma", p.svm.gamma},    {"constant_category", p.svm.constant_class},
        {"svm_sign", p.svm.sign},      {"svms", svms}};
  } else {
    const MultiModel::Parts p = model.multi_model()->parts();
    json grnns = json::array();
    Eigen::MatrixXd categories(1, static_cast<Eigen::Index>(p.unit_category.size()));
    for (size_t u = 0; u < p.unit_category.size(); ++u)
      categories(0, static_cast<Eigen::Index>(u)) = p.unit_category[u];
    if (e = put_array(dir, arrays, "som", p.som.prototypes()); !e.empty()) return e;
    if (e = put_array(dir, arrays, "unit_category", categories); !e.empty()) return e;
    if (e = put_array(dir, arrays, "input_scale", p.input_scale); !e.empty()) return e;
    if (e = put_array(dir, arrays, "fallback", p.fallback); !e.empty()) return e;
    for (size_t c = 0; c < p.grnns.size(); ++c) {
      if (!p.grnns[c]) {
        grnns.push_back(nullptr);
        continue;
      }
      const std::string n = "grnn_" + std::to_string(c);
      if (e = put_array(dir, arrays, n + "_inputs", p.grnns[c]->inputs()); !e.empty()) return e;
      if (e = put_array(dir, arrays, n + "_targets", p.grnns[c]->targets()); !e.empty()) return e;
      grnns.push_back({{"sigma", p.grnns[c]->sigma()}});
    }
    j["multi_model"] = {
        {"variant", p.variant == MultiModelVariant::kCanonical ? "canonical" : "oriented"},
        {"som", shape_json(p.som.shape())},
        {"quality", std::isfinite(p.quality) ? json(p.quality) : json(nullptr)},
        {"categories", grnns}};
  }
  j["arrays"] = arrays;
  // The manifest last: a directory whose writing was interrupted has no (new) manifest to trust.
  const std::string path = (fs::path(dir) / "model.json").string();
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << j.dump(2) << "\n";
  f.close();
  if (!f) return path + ": cannot write";
  return "";
}

// ---- loading ---------------------------------------------------------------------------------

ModelLoadResult load_model(const std::string& dir) {
  ModelLoadResult out;
  const std::string path = (fs::path(dir) / "model.json").string();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    out.error = dir + ": not a model directory";
    return out;
  }
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    out.error = path + ": missing (not a model directory, or an interrupted save)";
    return out;
  }
  std::stringstream text;
  text << f.rdbuf();
  json j;
  try {
    j = json::parse(text.str());
  } catch (const std::exception& e) {
    out.error = path + ": not valid JSON (" + e.what() + ")";
    return out;
  }
  ManifestReader m{path, ""};
  std::string format;
  int64_t version = 0;
  if (!m.text(j, "format", "format", &format)) return {nullptr, m.error};
  if (format != kModelFormat) {
    m.fail("format", "'" + format + "' is not " + kModelFormat);
    return {nullptr, m.error};
  }
  if (!m.integer(j, "version", "version", 1, 1'000'000, &version)) return {nullptr, m.error};
  if (version != kModelFormatVersion) {
    m.fail("version", "format version " + std::to_string(version) + "; this affordflow reads " +
                          std::to_string(kModelFormatVersion));
    return {nullptr, m.error};
  }
  ModelInfo info;
  int64_t dim = 0;
  const json* features = m.at(j, "features", "features");
  const json* action = m.at(j, "action", "action");
  if (!m.text(j, "architecture", "architecture", &info.architecture) || !features || !action ||
      !m.text(*features, "preset", "features.preset", &info.preset) ||
      !m.integer(*features, "dim", "features.dim", 1, 1'000'000, &dim) ||
      !m.text(*action, "name", "action.name", &info.action) ||
      !m.text(*action, "unit", "action.unit", &info.action_unit) ||
      !m.text(j, "effect_unit", "effect_unit", &info.effect_unit))
    return {nullptr, m.error};
  info.feature_dim = static_cast<int>(dim);
  {
    std::string descriptor;
    if (!m.text(*features, "descriptor", "features.descriptor", &descriptor))
      return {nullptr, m.error};
    if (preset_of_descriptor(descriptor) != info.preset) {
      m.fail("features.descriptor",
             "'" + descriptor + "' does not describe preset '" + info.preset + "'");
      return {nullptr, m.error};
    }
  }
  const json* values = m.at(*action, "values", "action.values");
  if (!values) return {nullptr, m.error};
  if (!values->is_array() || values->empty()) {
    m.fail("action.values", "not a non-empty list of numbers");
    return {nullptr, m.error};
  }
  for (const auto& v : *values) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      m.fail("action.values", "not a non-empty list of finite numbers");
      return {nullptr, m.error};
    }
    info.action_values.push_back(v.get<double>());
  }
  const auto k = static_cast<Eigen::Index>(info.action_values.size());
  if (const json* poses = m.at(j, "tool_poses", "tool_poses")) {
    if (!poses->is_array()) {
      m.fail("tool_poses", "not a list");
      return {nullptr, m.error};
    }
    for (size_t i = 0; i < poses->size(); ++i) {
      const std::string field = "tool_poses[" + std::to_string(i) + "]";
      TrialInfo t;
      if (!m.text((*poses)[i], "tool", field + ".tool", &t.tool) ||
          !m.text((*poses)[i], "family", field + ".family", &t.family) ||
          !m.number((*poses)[i], "phi_deg", field + ".phi_deg", &t.phi_deg) ||
          !m.number((*poses)[i], "delta_cm", field + ".delta_cm", &t.delta_cm))
        return {nullptr, m.error};
      info.tool_poses.push_back(std::move(t));
    }
  } else {
    return {nullptr, m.error};
  }
  if (const json* p = m.at(j, "provenance", "provenance")) {
    int64_t trials = 0;
    if (!m.text(*p, "dataset_fingerprint", "provenance.dataset_fingerprint",
                &info.dataset_fingerprint) ||
        !m.integer(*p, "trials", "provenance.trials", 0, INT64_MAX, &trials) ||
        !m.text(*p, "software", "provenance.software", &info.software))
      return {nullptr, m.error};
    info.trials = static_cast<size_t>(trials);
    const json* seed = m.at(*p, "seed", "provenance.seed");
    if (!seed) return {nullptr, m.error};
    if (!seed->is_number_unsigned()) {
      m.fail("provenance.seed", "not a non-negative integer");
      return {nullptr, m.error};
    }
    info.seed = seed->get<uint64_t>();
    const json* params = m.at(*p, "parameters", "provenance.parameters");
    if (!params) return {nullptr, m.error};
    if (!params->is_object()) {
      m.fail("provenance.parameters", "not an object");
      return {nullptr, m.error};
    }
    for (const auto& [key, v] : params->items())
      info.parameters[key] = v.is_string() ? v.get<std::string>() : v.dump();
  } else {
    return {nullptr, m.error};
  }
  const json* arrays = m.at(j, "arrays", "arrays");
  if (!arrays) return {nullptr, m.error};
  ArrayReader a(dir, arrays, &m);
  try {
    if (info.architecture == "som-grnn") {
      const json* s = m.at(j, "som_grnn", "som_grnn");
      SomShape tp, af;
      double sigma = 0;
      if (!s || !m.shape(*s, "tool_pose_som", "som_grnn.tool_pose_som", &tp) ||
          !m.shape(*s, "affordance_som", "som_grnn.affordance_som", &af) ||
          !m.number(*s, "sigma", "som_grnn.sigma", &sigma))
        return {nullptr, m.error};
      Eigen::MatrixXd tpw, afw, x, y;
      if (!a.read("tool_pose_som", tp.units(), dim, &tpw) ||
          !a.read("affordance_som", af.units(), k, &afw) || !a.read("grnn_inputs", -1, 2, &x) ||
          !a.read("grnn_targets", x.rows(), 2, &y))
        return {nullptr, m.error};
      out.model = std::make_shared<const AffordanceModel>(
          info, SomGrnnModel::from_parts(Som(tp, tpw), Som(af, afw), x, y, sigma));
    } else if (info.architecture == "multi-model") {
      const json* s = m.at(j, "multi_model", "multi_model");
      MultiModel::Parts p;
      std::string variant;
      SomShape shape;
      if (!s || !m.text(*s, "variant", "multi_model.variant", &variant) ||
          !m.shape(*s, "som", "multi_model.som", &shape))
        return {nullptr, m.error};
      // The clustering's quality is informative only (infinite when it is undefined): null then.
      if (s->contains("quality") && !s->at("quality").is_null() &&
          !m.number(*s, "quality", "multi_model.quality", &p.quality))
        return {nullptr, m.error};
      if (variant != "oriented" && variant != "canonical") {
        m.fail("multi_model.variant", "'" + variant + "' is not oriented or canonical");
        return {nullptr, m.error};
      }
      p.variant =
          variant == "canonical" ? MultiModelVariant::kCanonical : MultiModelVariant::kOriented;
      const Eigen::Index inputs = p.variant == MultiModelVariant::kCanonical ? 3 : 1;
      Eigen::MatrixXd som, categories, scale, fallback;
      if (!a.read("som", shape.units(), dim, &som) ||
          !a.read("unit_category", 1, shape.units(), &categories) ||
          !a.read("input_scale", 1, inputs, &scale) || !a.read("fallback", 1, k, &fallback))
        return {nullptr, m.error};
      p.som = Som(shape, som);
      for (Eigen::Index u = 0; u < categories.cols(); ++u) {
        const double c = categories(0, u);
        if (c != std::floor(c) || c < 0 || c > 1e6) {
          m.error = (fs::path(dir) / "unit_category.npy").string() + ": holds " +
                    std::to_string(c) + ", not a category index";
          return {nullptr, m.error};
        }
        p.unit_category.push_back(static_cast<int>(c));
      }
      p.action_values = info.action_values;
      if ((scale.array() <= 0.0).any()) {
        m.error = (fs::path(dir) / "input_scale.npy").string() + ": scales must be > 0";
        return {nullptr, m.error};
      }
      p.input_scale = scale.row(0);
      p.fallback = fallback.row(0);
      const json* cats = m.at(*s, "categories", "multi_model.categories");
      if (!cats || !cats->is_array()) {
        m.fail("multi_model.categories", "not a list");
        return {nullptr, m.error};
      }
      for (size_t c = 0; c < cats->size(); ++c) {
        if ((*cats)[c].is_null()) {
          p.grnns.push_back(nullptr);
          continue;
        }
        const std::string n = "grnn_" + std::to_string(c);
        double sigma = 0;
        Eigen::MatrixXd x, y;
        if (!m.number((*cats)[c], "sigma",
                      "multi_model.categories[" + std::to_string(c) + "].sigma", &sigma) ||
            !a.read(n + "_inputs", -1, inputs, &x) || !a.read(n + "_targets", x.rows(), 1, &y))
          return {nullptr, m.error};
        p.grnns.push_back(std::make_shared<const Grnn>(x, y, sigma));
      }
      out.model = std::make_shared<const AffordanceModel>(info, MultiModel::from_parts(p));
    } else if (info.architecture == "effect-categories") {
      const json* s = m.at(j, "effect_categories", "effect_categories");
      EffectCategoriesModel::Parts p;
      int64_t classes = 0, constant = 0;
      if (!s || !m.integer(*s, "categories", "effect_categories.categories", 1, 1000, &classes) ||
          !m.number(*s, "svm_c", "effect_categories.svm_c", &p.svm.c) ||
          !m.number(*s, "svm_gamma", "effect_categories.svm_gamma", &p.svm.gamma) ||
          !m.integer(*s, "constant_category", "effect_categories.constant_category", -1,
                     classes - 1, &constant))
        return {nullptr, m.error};
      p.svm.classes = static_cast<int>(classes);
      p.svm.constant_class = static_cast<int>(constant);
      Eigen::MatrixXd centroids, mean, scale;
      if (!a.read("centroids", classes, k, &centroids) || !a.read("feature_mean", 1, dim, &mean) ||
          !a.read("feature_scale", 1, dim, &scale))
        return {nullptr, m.error};
      p.centroids = centroids;
      p.mean = mean.row(0);
      p.scale = scale.row(0);
      const json* sign = m.at(*s, "svm_sign", "effect_categories.svm_sign");
      const json* svms = m.at(*s, "svms", "effect_categories.svms");
      if (!sign || !svms) return {nullptr, m.error};
      if (!sign->is_array() || static_cast<int64_t>(sign->size()) != classes) {
        m.fail("effect_categories.svm_sign", "not a list of " + std::to_string(classes) + " signs");
        return {nullptr, m.error};
      }
      for (const auto& v : *sign) {
        if (!v.is_number() || (v.get<double>() != 1.0 && v.get<double>() != -1.0)) {
          m.fail("effect_categories.svm_sign", "not a list of +1 / -1");
          return {nullptr, m.error};
        }
        p.svm.sign.push_back(v.get<double>());
      }
      if (!svms->is_array() || static_cast<int64_t>(svms->size()) != classes) {
        m.fail("effect_categories.svms", "not a list of " + std::to_string(classes) + " entries");
        return {nullptr, m.error};
      }
      for (size_t c = 0; c < svms->size(); ++c) {
        const std::string field = "effect_categories.svms[" + std::to_string(c) + "]";
        if ((*svms)[c].is_null()) {
          p.svm.models.emplace_back();
          continue;
        }
        std::string file;
        int64_t crc = 0;
        if (!m.text((*svms)[c], "file", field + ".file", &file) ||
            !m.integer((*svms)[c], "crc32", field + ".crc32", 0, 0xFFFFFFFFll, &crc))
          return {nullptr, m.error};
        if (file.empty() || file.find('/') != std::string::npos || file == "." || file == "..") {
          m.fail(field + ".file", "'" + file + "' is not a file name in the model directory");
          return {nullptr, m.error};
        }
        const std::string fp = (fs::path(dir) / file).string();
        std::ifstream in(fp, std::ios::binary);
        if (!in) return {nullptr, fp + ": missing"};
        std::stringstream t;
        t << in.rdbuf();
        const std::string yaml = t.str();
        const uLong got = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(yaml.data()),
                                static_cast<uInt>(yaml.size()));
        if (static_cast<uint32_t>(got) != static_cast<uint32_t>(crc))
          return {nullptr, fp + ": checksum " + hex32(static_cast<uint32_t>(got)) +
                               " differs from model.json's " + hex32(static_cast<uint32_t>(crc)) +
                               " (" + field +
                               ".crc32): the file is corrupt or belongs to another "
                               "model"};
        p.svm.models.push_back(yaml);
      }
      out.model =
          std::make_shared<const AffordanceModel>(info, EffectCategoriesModel::from_parts(p));
    } else {
      m.fail("architecture", "'" + info.architecture +
                                 "' has no model files (known: som-grnn, multi-model, "
                                 "effect-categories)");
      return {nullptr, m.error};
    }
  } catch (const std::exception& e) {
    // Consistency checks of the parts (every array was read and checked above).
    out.error = dir + ": the model's arrays do not fit together: " + e.what();
    out.model = nullptr;
  }
  return out;
}

}  // namespace affordflow::learning

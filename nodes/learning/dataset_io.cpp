#include "learning/dataset_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <system_error>
#include <tuple>
#include <variant>

#include "learning/random.h"

namespace affordflow::learning {
namespace {

namespace fs = std::filesystem;

struct ColumnLayout {
  int tool = -1;
  int family = -1;
  int phi = -1;
  int delta = -1;
  int index = -1;
  std::vector<int> effects;
  std::map<std::string, std::vector<int>> features;
};

/// "BALAN_12" -> ("BALAN", 12); false when the name does not end in _DIGITS.
bool split_indexed(const std::string& name, std::string& prefix, int& index) {
  const size_t us = name.rfind('_');
  if (us == std::string::npos || us == 0 || us + 1 >= name.size()) return false;
  const std::string digits = name.substr(us + 1);
  if (digits.size() > 7) return false;
  for (char c : digits)
    if (c < '0' || c > '9') return false;
  if (digits.size() > 1 && digits[0] == '0') return false;
  prefix = name.substr(0, us);
  index = std::stoi(digits);
  return true;
}

/// Columns P_0 .. P_n-1 by index; "" or "missing column 'P_i'".
std::string contiguous(const std::string& prefix, const std::map<int, int>& by_index,
                       std::vector<int>& out) {
  out.clear();
  const int last = by_index.rbegin()->first;
  for (int i = 0; i <= last; ++i) {
    auto it = by_index.find(i);
    if (it == by_index.end()) {
      return "missing column '" + prefix + "_" + std::to_string(i) + "' (columns " + prefix +
             "_0 .. " + prefix + "_" + std::to_string(last) + " must all be present)";
    }
    out.push_back(it->second);
  }
  return "";
}

std::string layout_of(const std::vector<std::string>& columns, bool with_effects,
                      const char* index_column, ColumnLayout& out) {
  std::map<std::string, std::map<int, int>> indexed;
  for (size_t c = 0; c < columns.size(); ++c) {
    const std::string& name = columns[c];
    const int ci = static_cast<int>(c);
    if (name == "tool") {
      out.tool = ci;
    } else if (name == "family") {
      out.family = ci;
    } else if (name == "phi") {
      out.phi = ci;
    } else if (name == "delta") {
      out.delta = ci;
    } else if (name == index_column) {
      out.index = ci;
    } else {
      std::string prefix;
      int index = 0;
      if (split_indexed(name, prefix, index)) indexed[prefix][index] = ci;
    }
  }
  const std::string required = std::string("required: tool, family, phi, delta, ") + index_column +
                               (with_effects ? ", eff_0 .. eff_K-1" : "");
  const std::pair<int, const char*> needed[] = {{out.tool, "tool"},
                                                {out.family, "family"},
                                                {out.phi, "phi"},
                                                {out.delta, "delta"},
                                                {out.index, index_column}};
  for (const auto& [col, name] : needed) {
    if (col < 0) return std::string("missing column '") + name + "' (" + required + ")";
  }
  for (const auto& [prefix, by_index] : indexed) {
    if (prefix == "eff") {
      if (!with_effects) continue;
      if (std::string e = contiguous(prefix, by_index, out.effects); !e.empty()) return e;
    } else {
      std::vector<int> cols;
      if (std::string e = contiguous(prefix, by_index, cols); !e.empty()) return e;
      out.features[prefix] = std::move(cols);
    }
  }
  if (with_effects && out.effects.empty()) {
    return "missing column 'eff_0' (the affordance vector eff_0 .. eff_K-1, one effect per "
           "action, metres; " +
           required + ")";
  }
  return "";
}

std::string cell_text(const RecordValue& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  if (const auto* i = std::get_if<int64_t>(&v)) return std::to_string(*i);
  return format_double(std::get<double>(v));
}

bool cell_number(const RecordValue& v, double& out) {
  return record_number(v, &out);
}

std::string where(const std::string& name, size_t row, const std::string& tool) {
  std::string s = name + ": data row " + std::to_string(row + 1);
  if (!tool.empty()) s += " (tool " + tool + ")";
  return s + ": ";
}

/// Reads the identity columns of one row into `info`; "" or an error.
std::string read_info(const std::vector<RecordValue>& row, const ColumnLayout& layout,
                      const std::vector<std::string>& columns, const std::string& name, size_t r,
                      TrialInfo& info) {
  info.tool = cell_text(row[layout.tool]);
  info.family = cell_text(row[layout.family]);
  if (info.tool.empty()) return where(name, r, "") + "empty tool name";
  double phi = 0.0;
  double delta = 0.0;
  double index = 0.0;
  if (!cell_number(row[layout.phi], phi) || !std::isfinite(phi)) {
    return where(name, r, info.tool) + "phi must be a finite number (degrees), found '" +
           cell_text(row[layout.phi]) + "'";
  }
  if (!cell_number(row[layout.delta], delta) || !std::isfinite(delta)) {
    return where(name, r, info.tool) + "delta must be a finite number (cm), found '" +
           cell_text(row[layout.delta]) + "'";
  }
  if (!cell_number(row[layout.index], index) || !std::isfinite(index) ||
      index != std::floor(index)) {
    return where(name, r, info.tool) + columns[layout.index] + " must be an integer, found '" +
           cell_text(row[layout.index]) + "'";
  }
  info.phi_deg = phi;
  info.delta_cm = delta;
  info.trial = static_cast<int64_t>(index);
  return "";
}

std::string read_features(const std::vector<RecordValue>& row, const ColumnLayout& layout,
                          const std::vector<std::string>& columns, const std::string& name,
                          size_t r, const std::string& tool,
                          std::map<std::string, Eigen::MatrixXd>& features) {
  for (const auto& [preset, cols] : layout.features) {
    Eigen::MatrixXd& m = features[preset];
    for (size_t c = 0; c < cols.size(); ++c) {
      double v = 0.0;
      if (!cell_number(row[cols[c]], v)) {
        return where(name, r, tool) + columns[cols[c]] + " must be a number, found '" +
               cell_text(row[cols[c]]) + "'";
      }
      if (!std::isfinite(v)) {
        return where(name, r, tool) + "feature " + columns[cols[c]] + " is " +
               cell_text(row[cols[c]]) + "; features must be finite numbers";
      }
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = v;
    }
  }
  return "";
}

DatasetReadResult failure(std::string error) {
  DatasetReadResult r;
  r.error = std::move(error);
  return r;
}

std::string read_meta(const std::string& path, std::string& action, std::vector<double>& values,
                      AffordanceDataset::AimMap& aims) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return path + ": cannot open the file for reading";
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    return path + ": invalid JSON: " + e.what();
  }
  if (!j.is_object()) return path + ": expected a JSON object";
  for (const auto& item : j.items()) {
    const std::string& key = item.key();
    if (key == "action") {
      if (!item.value().is_string()) return path + ": 'action' must be a string";
      action = item.value().get<std::string>();
    } else if (key == "action_values") {
      if (!item.value().is_array()) return path + ": 'action_values' must be an array of numbers";
      values.clear();
      for (const auto& v : item.value()) {
        if (!v.is_number()) return path + ": 'action_values' must be an array of numbers";
        values.push_back(v.get<double>());
      }
    } else if (key == "effect_unit") {
      if (!item.value().is_string() || item.value().get<std::string>() != "m") {
        return path + ": 'effect_unit' must be \"m\" (effects are stored in metres)";
      }
    } else if (key == "aims") {
      const char* what =
          ": 'aims' must be an array of {tool, phi_deg, delta_cm, tooltip_m: [x, y, z]} with a "
          "finite tooltip within 1 m of the hand";
      if (!item.value().is_array()) return path + what;
      for (const auto& a : item.value()) {
        if (!a.is_object() || !a.contains("tool") || !a["tool"].is_string() ||
            !a.contains("phi_deg") || !a["phi_deg"].is_number() || !a.contains("delta_cm") ||
            !a["delta_cm"].is_number() || !a.contains("tooltip_m") || !a["tooltip_m"].is_array() ||
            a["tooltip_m"].size() != 3)
          return path + what;
        Eigen::Vector3d tip;
        for (int k = 0; k < 3; ++k) {
          if (!a["tooltip_m"][k].is_number()) return path + what;
          tip[k] = a["tooltip_m"][k].get<double>();
        }
        if (!tip.allFinite() || tip.norm() > 1.0) return path + what;
        aims[{a["tool"].get<std::string>(), a["phi_deg"].get<double>(),
              a["delta_cm"].get<double>()}] = tip;
      }
    } else if (key != "columns" && key != "description") {
      return path + ": unknown key '" + key +
             "' (known: action, action_values, effect_unit, aims, columns, description)";
    }
  }
  return "";
}

std::shared_ptr<const std::vector<std::string>> info_columns(const char* index_column) {
  return std::make_shared<const std::vector<std::string>>(
      std::vector<std::string>{"tool", "family", "phi", "delta", index_column});
}

std::string write_rows(const std::string& path, const std::vector<TrialInfo>& info,
                       const Eigen::MatrixXd* effects,
                       const std::map<std::string, Eigen::MatrixXd>& features,
                       const char* index_column) {
  std::vector<std::string> names = *info_columns(index_column);
  if (effects) {
    for (Eigen::Index k = 0; k < effects->cols(); ++k) names.push_back("eff_" + std::to_string(k));
  }
  for (const auto& [preset, m] : features) {
    for (Eigen::Index k = 0; k < m.cols(); ++k) names.push_back(preset + "_" + std::to_string(k));
  }
  auto columns = std::make_shared<const std::vector<std::string>>(std::move(names));
  CsvWriter writer;
  if (std::string e = writer.open(path); !e.empty()) return e;
  Record record;
  record.columns = columns;
  for (size_t r = 0; r < info.size(); ++r) {
    const auto i = static_cast<Eigen::Index>(r);
    record.values.clear();
    record.values.reserve(columns->size());
    record.values.emplace_back(info[r].tool);
    record.values.emplace_back(info[r].family);
    record.values.emplace_back(info[r].phi_deg);
    record.values.emplace_back(info[r].delta_cm);
    record.values.emplace_back(info[r].trial);
    if (effects) {
      for (Eigen::Index k = 0; k < effects->cols(); ++k)
        record.values.emplace_back((*effects)(i, k));
    }
    for (const auto& [preset, m] : features) {
      for (Eigen::Index k = 0; k < m.cols(); ++k) record.values.emplace_back(m(i, k));
    }
    if (std::string e = writer.write(record); !e.empty()) return e;
  }
  if (info.empty()) {
    // A header-only file: CsvWriter writes the header with the first record, so write it here.
    writer.close();
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    for (size_t c = 0; c < columns->size(); ++c) out << (c ? "," : "") << (*columns)[c];
    out << "\n";
    if (!out) return path + ": write failed";
    return "";
  }
  return writer.close();
}

}  // namespace

std::vector<double> default_action_values(int actions) {
  std::vector<double> v(std::max(0, actions));
  for (int k = 0; k < actions; ++k) v[k] = 360.0 * k / actions;
  return v;
}

size_t count_tool_poses(const std::vector<TrialInfo>& trials) {
  std::set<std::tuple<std::string, double, double>> poses;
  for (const auto& t : trials) poses.emplace(t.tool, t.phi_deg, t.delta_cm);
  return poses.size();
}

size_t count_tools(const std::vector<TrialInfo>& trials) {
  std::set<std::string> tools;
  for (const auto& t : trials) tools.insert(t.tool);
  return tools.size();
}

DatasetReadResult dataset_from_tables(const TableReadResult& trials,
                                      const TableReadResult* augmented,
                                      const std::string& trials_name,
                                      const std::string& augmented_name, const std::string& action,
                                      const std::vector<double>& action_values) {
  if (!trials.error.empty()) return failure(trials.error);
  if (!trials.columns) return failure(trials_name + ": no columns");
  ColumnLayout layout;
  if (std::string e = layout_of(*trials.columns, true, "trial", layout); !e.empty()) {
    return failure(trials_name + ": " + e);
  }
  if (trials.rows.empty()) return failure(trials_name + ": no trials (only a header row)");
  const auto n = static_cast<Eigen::Index>(trials.rows.size());
  const auto k = static_cast<Eigen::Index>(layout.effects.size());
  DatasetReadResult out;
  AffordanceDataset& ds = out.dataset;
  ds.action = action.empty() ? "drag" : action;
  ds.action_values =
      action_values.empty() ? default_action_values(static_cast<int>(k)) : action_values;
  if (static_cast<Eigen::Index>(ds.action_values.size()) != k) {
    return failure(trials_name + ": " + std::to_string(k) + " effect columns (eff_0 .. eff_" +
                   std::to_string(k - 1) + ") but " + std::to_string(ds.action_values.size()) +
                   " action_values in dataset.json");
  }
  ds.effects.resize(n, k);
  for (const auto& [preset, cols] : layout.features) {
    ds.features[preset].resize(n, static_cast<Eigen::Index>(cols.size()));
  }
  const std::vector<std::string>& columns = *trials.columns;
  ds.trials.resize(trials.rows.size());
  for (size_t r = 0; r < trials.rows.size(); ++r) {
    const auto& row = trials.rows[r];
    TrialInfo& info = ds.trials[r];
    if (std::string e = read_info(row, layout, columns, trials_name, r, info); !e.empty()) {
      return failure(e);
    }
    for (Eigen::Index c = 0; c < k; ++c) {
      double v = 0.0;
      const int col = layout.effects[c];
      if (!cell_number(row[col], v)) {
        return failure(where(trials_name, r, info.tool) + columns[col] +
                       " must be a number (metres), found '" + cell_text(row[col]) + "'");
      }
      if (!std::isfinite(v)) {
        return failure(where(trials_name, r, info.tool) + "effect " + columns[col] + " is " +
                       cell_text(row[col]) +
                       "; every effect must be a finite displacement in metres (re-run or drop "
                       "trials with failed actions)");
      }
      ds.effects(static_cast<Eigen::Index>(r), c) = v;
    }
    if (std::string e = read_features(row, layout, columns, trials_name, r, info.tool, ds.features);
        !e.empty()) {
      return failure(e);
    }
  }
  if (augmented) {
    if (!augmented->error.empty()) return failure(augmented->error);
    if (!augmented->columns) return failure(augmented_name + ": no columns");
    ColumnLayout al;
    if (std::string e = layout_of(*augmented->columns, false, "sample", al); !e.empty()) {
      return failure(augmented_name + ": " + e);
    }
    for (const auto& [preset, cols] : al.features) {
      auto it = ds.features.find(preset);
      if (it != ds.features.end() && it->second.cols() != static_cast<Eigen::Index>(cols.size())) {
        return failure(augmented_name + ": preset " + preset + " has " +
                       std::to_string(cols.size()) + " values, in the trials " +
                       std::to_string(it->second.cols()));
      }
      ds.augmented_features[preset].resize(static_cast<Eigen::Index>(augmented->rows.size()),
                                           static_cast<Eigen::Index>(cols.size()));
    }
    ds.augmented.resize(augmented->rows.size());
    for (size_t r = 0; r < augmented->rows.size(); ++r) {
      const auto& row = augmented->rows[r];
      if (std::string e =
              read_info(row, al, *augmented->columns, augmented_name, r, ds.augmented[r]);
          !e.empty()) {
        return failure(e);
      }
      if (std::string e = read_features(row, al, *augmented->columns, augmented_name, r,
                                        ds.augmented[r].tool, ds.augmented_features);
          !e.empty()) {
        return failure(e);
      }
    }
  }
  if (std::string e = check_dataset(ds); !e.empty()) return failure(trials_name + ": " + e);
  return out;
}

DatasetReadResult read_dataset(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) return failure(path + ": no such file or directory");
  if (!fs::is_directory(status)) {
    const TableReadResult t = read_csv_file(path);
    return dataset_from_tables(t, nullptr, path, "", "", {});
  }
  const fs::path dir(path);
  const std::string trials_path = (dir / "trials.csv").string();
  if (!fs::exists(trials_path)) {
    return failure(path + ": not a dataset directory: trials.csv is missing");
  }
  std::string action;
  std::vector<double> values;
  AffordanceDataset::AimMap aims;
  const std::string meta = (dir / "dataset.json").string();
  if (fs::exists(meta)) {
    if (std::string e = read_meta(meta, action, values, aims); !e.empty()) return failure(e);
  }
  const TableReadResult trials = read_csv_file(trials_path);
  const std::string aug_path = (dir / "augmented.csv").string();
  DatasetReadResult r;
  if (fs::exists(aug_path)) {
    const TableReadResult aug = read_csv_file(aug_path);
    r = dataset_from_tables(trials, &aug, trials_path, aug_path, action, values);
  } else {
    r = dataset_from_tables(trials, nullptr, trials_path, "", action, values);
  }
  if (r.error.empty()) r.dataset.aims = std::move(aims);
  return r;
}

std::string check_dataset(const AffordanceDataset& ds) {
  const auto n = static_cast<Eigen::Index>(ds.trials.size());
  if (n == 0) return "the dataset has no trials";
  if (ds.effects.rows() != n) {
    return "effects have " + std::to_string(ds.effects.rows()) + " rows for " + std::to_string(n) +
           " trials";
  }
  if (ds.effects.cols() < 1) return "no effect columns (eff_0 ..)";
  if (static_cast<Eigen::Index>(ds.action_values.size()) != ds.effects.cols()) {
    return "action_values has " + std::to_string(ds.action_values.size()) + " values for " +
           std::to_string(ds.effects.cols()) + " effect columns";
  }
  for (Eigen::Index r = 0; r < n; ++r) {
    for (Eigen::Index c = 0; c < ds.effects.cols(); ++c) {
      if (!std::isfinite(ds.effects(r, c))) {
        return "trial " + std::to_string(r + 1) + " (tool " + ds.trials[r].tool + "): effect eff_" +
               std::to_string(c) + " is not a finite number";
      }
    }
  }
  for (const auto& [preset, m] : ds.features) {
    if (m.rows() != n) {
      return "features " + preset + " have " + std::to_string(m.rows()) + " rows for " +
             std::to_string(n) + " trials";
    }
    if (!m.allFinite()) return "features " + preset + " contain NaN or infinite values";
  }
  for (const auto& [preset, m] : ds.augmented_features) {
    if (m.rows() != static_cast<Eigen::Index>(ds.augmented.size())) {
      return "augmented features " + preset + " have " + std::to_string(m.rows()) + " rows for " +
             std::to_string(ds.augmented.size()) + " augmented samples";
    }
    if (!m.allFinite()) return "augmented features " + preset + " contain NaN or infinite values";
  }
  return "";
}

std::string write_dataset(const AffordanceDataset& ds, const std::string& dir) {
  if (std::string e = check_dataset(ds); !e.empty()) return dir + ": " + e;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return dir + ": cannot create the directory: " + ec.message();
  const fs::path d(dir);
  if (std::string e =
          write_rows((d / "trials.csv").string(), ds.trials, &ds.effects, ds.features, "trial");
      !e.empty()) {
    return e;
  }
  const std::string aug = (d / "augmented.csv").string();
  if (!ds.augmented.empty()) {
    if (std::string e = write_rows(aug, ds.augmented, nullptr, ds.augmented_features, "sample");
        !e.empty()) {
      return e;
    }
  } else if (fs::exists(aug)) {
    fs::remove(aug, ec);
  }
  nlohmann::ordered_json meta;
  meta["action"] = ds.action;
  meta["action_values"] = ds.action_values;
  meta["effect_unit"] = "m";
  if (!ds.aims.empty()) {
    nlohmann::ordered_json aims = nlohmann::ordered_json::array();
    for (const auto& [key, tip] : ds.aims)
      aims.push_back({{"tool", std::get<0>(key)},
                      {"phi_deg", std::get<1>(key)},
                      {"delta_cm", std::get<2>(key)},
                      {"tooltip_m", {tip.x(), tip.y(), tip.z()}}});
    meta["aims"] = std::move(aims);
  }
  meta["description"] =
      "trials.csv: tool, family, phi (deg), delta (cm), trial, eff_0..eff_K-1 (m, one per "
      "action value), feature presets P_0..P_S-1";
  const std::string meta_path = (d / "dataset.json").string();
  std::ofstream out(meta_path, std::ios::binary | std::ios::trunc);
  out << meta.dump(2) << "\n";
  if (!out) return meta_path + ": write failed";
  return "";
}

AffordanceDataset make_synthetic_dataset(const SyntheticDatasetOptions& o) {
  static const char* kFamilies[] = {"rake", "hoe", "hook", "shovel", "stick"};
  Rng rng(derive_seed(o.seed, {0xDA7A}));
  AffordanceDataset ds;
  ds.action = "drag";
  ds.action_values = default_action_values(o.actions);
  // Hidden description of a tool-pose: family one-hot, effector size s in [0, 1], grasp
  // (cos phi, sin phi). Features: tanh of a fixed random linear map of it, plus noise.
  const int latent = o.families + 3;
  Eigen::MatrixXd mix(latent, o.feature_length * static_cast<int>(o.presets.size()));
  for (Eigen::Index i = 0; i < mix.size(); ++i) mix.data()[i] = standard_normal(rng);
  struct Pose {
    TrialInfo info;
    Eigen::VectorXd latent;
    double size = 0.0;
    int family = 0;
  };
  std::vector<Pose> poses;
  for (int f = 0; f < o.families; ++f) {
    for (int t = 0; t < o.tools_per_family; ++t) {
      const double size = uniform01(rng);
      std::string family = f < 5 ? std::string(kFamilies[f]) : std::string("f");
      if (f >= 5) family += std::to_string(f);
      for (double phi : o.phi_deg) {
        Pose p;
        p.info.tool = family + std::to_string(t);
        p.info.family = family;
        p.info.phi_deg = phi;
        p.family = f;
        p.size = size;
        p.latent = Eigen::VectorXd::Zero(latent);
        p.latent(f) = 1.0;
        p.latent(o.families) = 2.0 * size - 1.0;
        p.latent(o.families + 1) = std::cos(phi * 3.14159265358979323846 / 180.0);
        p.latent(o.families + 2) = std::sin(phi * 3.14159265358979323846 / 180.0);
        poses.push_back(std::move(p));
      }
    }
  }
  auto features_of = [&](const Pose& p, bool canonical = false) {
    Eigen::VectorXd z = p.latent;
    if (canonical) {
      z(o.families + 1) = 1.0;  // cos 0
      z(o.families + 2) = 0.0;  // sin 0
    }
    Eigen::RowVectorXd v = (z.transpose() * mix).array().tanh().matrix();
    for (Eigen::Index i = 0; i < v.size(); ++i) v(i) += o.feature_noise * standard_normal(rng);
    return v;
  };
  const auto total = static_cast<Eigen::Index>(poses.size() * std::max(0, o.trials));
  ds.effects.resize(total, o.actions);
  Eigen::MatrixXd all_features(total, mix.cols());
  Eigen::MatrixXd canonical_features(total, mix.cols());
  Eigen::Index row = 0;
  for (const Pose& p : poses) {
    // Each family pushes best towards its own direction, rotated with the grasp; bigger
    // effectors push further.
    const double peak = 72.0 * p.family + p.info.phi_deg;
    const double reach = 0.04 + 0.10 * p.size;
    for (int t = 0; t < o.trials; ++t) {
      TrialInfo info = p.info;
      info.trial = t;
      ds.trials.push_back(info);
      for (int k = 0; k < o.actions; ++k) {
        const double angle = (ds.action_values[k] - peak) * 3.14159265358979323846 / 180.0;
        const double profile = std::pow(std::max(0.0, std::cos(angle)), 2.0);
        const double e = reach * profile + 0.01 + o.effect_noise_m * standard_normal(rng);
        ds.effects(row, k) = std::max(0.0, e);
      }
      all_features.row(row) = features_of(p);
      if (o.canonical_presets) canonical_features.row(row) = features_of(p, true);
      ++row;
    }
  }
  for (size_t q = 0; q < o.presets.size(); ++q) {
    const Eigen::Index first = static_cast<Eigen::Index>(q) * o.feature_length;
    ds.features[o.presets[q]] = all_features.middleCols(first, o.feature_length);
    if (o.canonical_presets) {
      ds.features[o.presets[q] + "_CANON"] = canonical_features.middleCols(first, o.feature_length);
    }
  }
  if (o.augmented_per_pose > 0) {
    Eigen::MatrixXd aug(static_cast<Eigen::Index>(poses.size()) * o.augmented_per_pose, mix.cols());
    Eigen::Index a = 0;
    for (const Pose& p : poses) {
      for (int s = 0; s < o.augmented_per_pose; ++s) {
        TrialInfo info = p.info;
        info.trial = s;
        ds.augmented.push_back(info);
        aug.row(a++) = features_of(p);
      }
    }
    for (size_t q = 0; q < o.presets.size(); ++q) {
      ds.augmented_features[o.presets[q]] =
          aug.middleCols(static_cast<Eigen::Index>(q) * o.feature_length, o.feature_length);
    }
  }
  if (o.shuffle_effects && total > 1) {
    const std::vector<size_t> perm = random_permutation(static_cast<size_t>(total), rng);
    Eigen::MatrixXd shuffled(ds.effects.rows(), ds.effects.cols());
    for (Eigen::Index r = 0; r < total; ++r)
      shuffled.row(r) = ds.effects.row(static_cast<Eigen::Index>(perm[r]));
    ds.effects = std::move(shuffled);
  }
  return ds;
}

}  // namespace affordflow::learning

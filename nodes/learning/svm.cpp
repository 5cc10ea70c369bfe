#include "learning/svm.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <stdexcept>
#include <string>
#include <utility>

#include "learning/random.h"

namespace affordflow::learning {

struct OneVsAllSvm::Impl {
  int classes = 0;
  double c = 1.0;
  double gamma = 1.0;
  int constant_class = -1;                   // >= 0 when a single class was present in training
  std::vector<cv::Ptr<cv::ml::SVM>> models;  // null for classes without samples
  std::vector<double> sign;                  // turns OpenCV's raw output into "larger = class"
};

namespace {

cv::Mat to_mat(const Eigen::MatrixXd& samples) {
  cv::Mat m(static_cast<int>(samples.rows()), static_cast<int>(samples.cols()), CV_32F);
  for (int i = 0; i < m.rows; ++i) {
    float* row = m.ptr<float>(i);
    for (int j = 0; j < m.cols; ++j) row[j] = static_cast<float>(samples(i, j));
  }
  return m;
}

void check_labels(const Eigen::MatrixXd& samples, const std::vector<int>& labels, int classes) {
  if (classes < 1) throw std::invalid_argument("SVM: needs at least one class");
  if (static_cast<Eigen::Index>(labels.size()) != samples.rows() || samples.rows() == 0) {
    throw std::invalid_argument("SVM: needs one label per sample and at least one sample (" +
                                std::to_string(samples.rows()) + " samples, " +
                                std::to_string(labels.size()) + " labels)");
  }
  for (int l : labels) {
    if (l < 0 || l >= classes) {
      throw std::invalid_argument("SVM: label " + std::to_string(l) + " outside [0, " +
                                  std::to_string(classes) + ")");
    }
  }
  if (!samples.allFinite()) throw std::invalid_argument("SVM: samples contain NaN or inf");
}

std::shared_ptr<OneVsAllSvm::Impl> train_impl(const cv::Mat& x, const std::vector<int>& labels,
                                              int classes, double c, double gamma) {
  auto impl = std::make_shared<OneVsAllSvm::Impl>();
  impl->classes = classes;
  impl->c = c;
  impl->gamma = gamma;
  impl->models.resize(classes);
  impl->sign.assign(classes, 1.0);
  std::vector<int> counts(classes, 0);
  for (int l : labels) ++counts[l];
  int present = 0;
  for (int k = 0; k < classes; ++k) {
    if (counts[k] > 0) {
      ++present;
      impl->constant_class = k;
    }
  }
  if (present == 1) return impl;
  impl->constant_class = -1;
  for (int k = 0; k < classes; ++k) {
    if (counts[k] == 0) continue;
    cv::Mat y(x.rows, 1, CV_32S);
    for (int i = 0; i < x.rows; ++i) y.at<int>(i) = labels[i] == k ? 1 : -1;
    cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
    svm->setType(cv::ml::SVM::C_SVC);
    svm->setKernel(cv::ml::SVM::RBF);
    svm->setC(c);
    svm->setGamma(gamma);
    svm->setTermCriteria(
        cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 20000, 1e-6));
    svm->train(x, cv::ml::ROW_SAMPLE, y);
    // OpenCV's raw output is signed by its internal class order; calibrate once on a training
    // sample whose raw value is not zero.
    for (int i = 0; i < x.rows; ++i) {
      const float raw = svm->predict(x.row(i), cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
      if (raw == 0.0f) continue;
      const float label = svm->predict(x.row(i));
      impl->sign[k] = ((label > 0.0f) == (raw > 0.0f)) ? 1.0 : -1.0;
      break;
    }
    impl->models[k] = svm;
  }
  return impl;
}

Eigen::MatrixXd decisions(const OneVsAllSvm::Impl& impl, const cv::Mat& x) {
  Eigen::MatrixXd out =
      Eigen::MatrixXd::Constant(x.rows, impl.classes, -std::numeric_limits<double>::infinity());
  if (impl.constant_class >= 0) {
    out.col(impl.constant_class).setZero();
    return out;
  }
  for (int k = 0; k < impl.classes; ++k) {
    if (!impl.models[k]) continue;
    cv::Mat raw;
    impl.models[k]->predict(x, raw, cv::ml::StatModel::RAW_OUTPUT);
    for (int i = 0; i < x.rows; ++i) out(i, k) = impl.sign[k] * raw.at<float>(i);
  }
  return out;
}

std::vector<int> argmax_rows(const Eigen::MatrixXd& d) {
  std::vector<int> out(d.rows(), 0);
  for (Eigen::Index i = 0; i < d.rows(); ++i) {
    Eigen::Index j = 0;
    d.row(i).maxCoeff(&j);
    out[i] = static_cast<int>(j);
  }
  return out;
}

/// Stratified folds: each class's samples shuffled and dealt round-robin, continuing the deal
/// across classes so that fold sizes stay within one of each other.
std::vector<int> stratified_folds(const std::vector<int>& labels, int classes, int folds,
                                  uint64_t seed) {
  Rng rng(derive_seed(seed, {0x57F}));
  std::vector<int> fold_of(labels.size(), 0);
  int next = 0;
  for (int k = 0; k < classes; ++k) {
    std::vector<size_t> members;
    for (size_t i = 0; i < labels.size(); ++i)
      if (labels[i] == k) members.push_back(i);
    shuffle_in_place(members, rng);
    for (size_t i : members) {
      fold_of[i] = next;
      next = (next + 1) % folds;
    }
  }
  return fold_of;
}

double cv_accuracy(const cv::Mat& x, const std::vector<int>& labels, int classes, double c,
                   double gamma, const std::vector<int>& fold_of, int folds) {
  int correct = 0;
  int total = 0;
  for (int f = 0; f < folds; ++f) {
    std::vector<int> train_rows;
    std::vector<int> test_rows;
    for (int i = 0; i < x.rows; ++i) (fold_of[i] == f ? test_rows : train_rows).push_back(i);
    if (test_rows.empty() || train_rows.empty()) continue;
    cv::Mat xt(static_cast<int>(train_rows.size()), x.cols, CV_32F);
    std::vector<int> yt;
    for (size_t r = 0; r < train_rows.size(); ++r) {
      x.row(train_rows[r]).copyTo(xt.row(static_cast<int>(r)));
      yt.push_back(labels[train_rows[r]]);
    }
    cv::Mat xs(static_cast<int>(test_rows.size()), x.cols, CV_32F);
    for (size_t r = 0; r < test_rows.size(); ++r) {
      x.row(test_rows[r]).copyTo(xs.row(static_cast<int>(r)));
    }
    const auto impl = train_impl(xt, yt, classes, c, gamma);
    const std::vector<int> pred = argmax_rows(decisions(*impl, xs));
    for (size_t r = 0; r < test_rows.size(); ++r) {
      correct += pred[r] == labels[test_rows[r]] ? 1 : 0;
      ++total;
    }
  }
  return total > 0 ? static_cast<double>(correct) / total : 0.0;
}

double grid_step(const std::vector<double>& values) {
  if (values.size() < 2) return 1.0;
  return std::abs(values[1] - values[0]);
}

}  // namespace

OneVsAllSvm::OneVsAllSvm() = default;
OneVsAllSvm::~OneVsAllSvm() = default;
OneVsAllSvm::OneVsAllSvm(const OneVsAllSvm&) = default;
OneVsAllSvm& OneVsAllSvm::operator=(const OneVsAllSvm&) = default;
OneVsAllSvm::OneVsAllSvm(OneVsAllSvm&&) noexcept = default;
OneVsAllSvm& OneVsAllSvm::operator=(OneVsAllSvm&&) noexcept = default;

OneVsAllSvm OneVsAllSvm::train(const Eigen::MatrixXd& samples, const std::vector<int>& labels,
                               int classes, double c, double gamma) {
  check_labels(samples, labels, classes);
  OneVsAllSvm s;
  s.impl_ = train_impl(to_mat(samples), labels, classes, c, gamma);
  return s;
}

OneVsAllSvm OneVsAllSvm::train_with_grid_search(const Eigen::MatrixXd& samples,
                                                const std::vector<int>& labels, int classes,
                                                const SvmGridOptions& options,
                                                SvmGridReport* report) {
  check_labels(samples, labels, classes);
  if (options.log2_c.empty() || options.log2_gamma.empty()) {
    throw std::invalid_argument("SVM grid search: empty grid");
  }
  const cv::Mat x = to_mat(samples);
  const int folds = std::clamp(options.folds, 2, std::max(2, static_cast<int>(labels.size())));
  const std::vector<int> fold_of = stratified_folds(labels, classes, folds, options.seed);
  std::map<std::pair<double, double>, double> seen;
  double best_c = options.log2_c.front();
  double best_g = options.log2_gamma.front();
  double best_acc = -1.0;
  auto evaluate = [&](double lc, double lg) {
    if (seen.count({lc, lg})) return;
    const double acc =
        cv_accuracy(x, labels, classes, std::exp2(lc), std::exp2(lg), fold_of, folds);
    seen[{lc, lg}] = acc;
    if (acc > best_acc) {
      best_acc = acc;
      best_c = lc;
      best_g = lg;
    }
  };
  for (double lc : options.log2_c)
    for (double lg : options.log2_gamma) evaluate(lc, lg);
  double step_c = grid_step(options.log2_c);
  double step_g = grid_step(options.log2_gamma);
  for (int r = 0; r < options.refinements; ++r) {
    step_c /= 2.0;
    step_g /= 2.0;
    const double cc = best_c;
    const double cg = best_g;
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j) evaluate(cc + i * step_c, cg + j * step_g);
  }
  if (report) {
    report->c = std::exp2(best_c);
    report->gamma = std::exp2(best_g);
    report->cv_accuracy = best_acc;
    report->evaluated = static_cast<int>(seen.size());
  }
  OneVsAllSvm s;
  s.impl_ = train_impl(x, labels, classes, std::exp2(best_c), std::exp2(best_g));
  return s;
}

Eigen::MatrixXd OneVsAllSvm::decision_values(const Eigen::MatrixXd& samples) const {
  if (!impl_) throw std::logic_error("SVM: not trained");
  return decisions(*impl_, to_mat(samples));
}

std::vector<int> OneVsAllSvm::predict(const Eigen::MatrixXd& samples) const {
  return argmax_rows(decision_values(samples));
}

int OneVsAllSvm::classes() const {
  return impl_ ? impl_->classes : 0;
}
double OneVsAllSvm::c() const {
  return impl_ ? impl_->c : 0.0;
}
double OneVsAllSvm::gamma() const {
  return impl_ ? impl_->gamma : 0.0;
}

OneVsAllSvm::Saved OneVsAllSvm::save() const {
  if (!impl_) throw std::logic_error("SVM: not trained");
  Saved s;
  s.classes = impl_->classes;
  s.c = impl_->c;
  s.gamma = impl_->gamma;
  s.constant_class = impl_->constant_class;
  s.sign = impl_->sign;
  for (const auto& m : impl_->models) {
    if (!m) {
      s.models.emplace_back();
      continue;
    }
    cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << m->getDefaultName() << "{";
    m->write(fs);
    fs << "}";
    s.models.push_back(fs.releaseAndGetString());
  }
  return s;
}

OneVsAllSvm OneVsAllSvm::load(const Saved& saved) {
  if (saved.classes < 1) throw std::invalid_argument("SVM: fewer than one class");
  if (static_cast<int>(saved.sign.size()) != saved.classes ||
      static_cast<int>(saved.models.size()) != saved.classes)
    throw std::invalid_argument("SVM: " + std::to_string(saved.classes) + " classes, but " +
                                std::to_string(saved.sign.size()) + " signs and " +
                                std::to_string(saved.models.size()) + " models");
  if (saved.constant_class >= saved.classes)
    throw std::invalid_argument("SVM: constant class " + std::to_string(saved.constant_class) +
                                " of " + std::to_string(saved.classes));
  auto impl = std::make_shared<Impl>();
  impl->classes = saved.classes;
  impl->c = saved.c;
  impl->gamma = saved.gamma;
  impl->constant_class = saved.constant_class;
  impl->sign = saved.sign;
  impl->models.resize(static_cast<size_t>(saved.classes));
  int trained = 0;
  for (int k = 0; k < saved.classes; ++k) {
    if (saved.sign[static_cast<size_t>(k)] != 1.0 && saved.sign[static_cast<size_t>(k)] != -1.0)
      throw std::invalid_argument("SVM: sign of class " + std::to_string(k) + " is not +-1");
    const std::string& text = saved.models[static_cast<size_t>(k)];
    if (text.empty()) continue;
    cv::Ptr<cv::ml::SVM> m;
    try {
      m = cv::Algorithm::loadFromString<cv::ml::SVM>(text);
    } catch (const cv::Exception& e) {
      throw std::invalid_argument("SVM of class " + std::to_string(k) + ": " + e.what());
    }
    if (!m || m->empty() || !m->isTrained())
      throw std::invalid_argument("SVM of class " + std::to_string(k) + ": not a trained SVM");
    impl->models[static_cast<size_t>(k)] = m;
    ++trained;
  }
  if (impl->constant_class < 0 && trained == 0)
    throw std::invalid_argument("SVM: no class has a model");
  OneVsAllSvm out;
  out.impl_ = impl;
  return out;
}

double svm_cv_accuracy(const Eigen::MatrixXd& samples, const std::vector<int>& labels, int classes,
                       double c, double gamma, int folds, uint64_t seed) {
  check_labels(samples, labels, classes);
  folds = std::max(2, folds);
  return cv_accuracy(to_mat(samples), labels, classes, c, gamma,
                     stratified_folds(labels, classes, folds, seed), folds);
}

}  // namespace affordflow::learning

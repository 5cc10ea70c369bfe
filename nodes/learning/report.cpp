#include "learning/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>

#include "learning/evaluation.h"

namespace affordflow::learning {
namespace {

namespace fs = std::filesystem;

// ---- The thesis's figures (thesis 6.4: Tables 6.4.1 and 6.4.3, simulation) ---------------

struct ThesisPrediction {
  double mae_cm, mae_bl_cm, pi_pct;
};
const std::map<std::string, std::map<std::string, ThesisPrediction>>& thesis_prediction() {
  static const std::map<std::string, std::map<std::string, ThesisPrediction>> t = {
      {"RAND",
       {{"BALAN", {2.77, 5.00, 44.6}}, {"EGI", {2.85, 4.99, 42.9}}, {"OCCUP", {2.66, 5.02, 47.0}}}},
      {"1OUT",
       {{"BALAN", {3.51, 5.12, 31.4}},
        {"EGI", {3.28, 5.09, 35.6}},
        {"OCCUP", {3.26, 5.09, 35.9}}}}};
  return t;
}
struct ThesisSelection {
  double s_pct, g_pct;
};
const std::map<std::string, ThesisSelection>& thesis_selection() {
  static const std::map<std::string, ThesisSelection> t = {
      {"hoe", {100.0, 100.0}}, {"hook", {90.0, 63.3}},   {"rake", {96.7, 86.7}},
      {"stick", {50.0, 0.0}},  {"shovel", {66.7, 40.0}}, {"total", {80.67, 56.7}}};
  return t;
}

std::string num(double v, int decimals = 2) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string grasp_name(double phi) {
  std::string s = "phi " + num(phi, 0);
  if (phi == -90.0) s += " (right)";
  if (phi == 0.0) s += " (front)";
  if (phi == 90.0) s += " (left)";
  return s;
}

// ---- Drawing ------------------------------------------------------------------------------------

const cv::Scalar kBlack(0, 0, 0), kWhite(255, 255, 255), kGrey(150, 150, 150),
    kLight(230, 230, 230);
const int kFont = cv::FONT_HERSHEY_SIMPLEX;

/// Okabe-Ito colours (BGR), friendly to colour-blind readers.
cv::Scalar family_colour(size_t i) {
  static const cv::Scalar c[] = {{0, 159, 230},   {233, 180, 86}, {115, 158, 0},  {0, 94, 213},
                                 {167, 121, 204}, {178, 114, 0},  {66, 228, 240}, {60, 60, 60}};
  return c[i % (sizeof c / sizeof c[0])];
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45,
          const cv::Scalar& colour = kBlack, int thickness = 1) {
  cv::putText(img, s, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

int text_width(const std::string& s, double scale = 0.45, int thickness = 1) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &base).width;
}

void text_centred(cv::Mat& img, const std::string& s, cv::Point centre, double scale = 0.45,
                  int thickness = 1) {
  text(img, s, {centre.x - text_width(s, scale, thickness) / 2, centre.y}, scale, kBlack,
       thickness);
}

/// A marker per grasp index: circle, square, triangle, diamond, ...
void marker(cv::Mat& img, cv::Point p, size_t shape, int r, const cv::Scalar& colour) {
  std::vector<cv::Point> poly;
  switch (shape % 4) {
    case 0:
      cv::circle(img, p, r, colour, cv::FILLED, cv::LINE_AA);
      cv::circle(img, p, r, kBlack, 1, cv::LINE_AA);
      return;
    case 1:
      poly = {{p.x - r, p.y - r}, {p.x + r, p.y - r}, {p.x + r, p.y + r}, {p.x - r, p.y + r}};
      break;
    case 2:
      poly = {{p.x, p.y - r - 1}, {p.x + r + 1, p.y + r}, {p.x - r - 1, p.y + r}};
      break;
    default:
      poly = {{p.x, p.y - r - 1}, {p.x + r + 1, p.y}, {p.x, p.y + r + 1}, {p.x - r - 1, p.y}};
      break;
  }
  cv::fillConvexPoly(img, poly, colour, cv::LINE_AA);
  cv::polylines(img, poly, true, kBlack, 1, cv::LINE_AA);
}

/// Data -> pixel mapping of one plot area.
struct Axes {
  cv::Rect area;
  double x0, x1, y0, y1;
  cv::Point at(double x, double y) const {
    const double u = (x - x0) / (x1 - x0);
    const double v = (y - y0) / (y1 - y0);
    return {area.x + static_cast<int>(std::lround(u * area.width)),
            area.y + area.height - static_cast<int>(std::lround(v * area.height))};
  }
};

void draw_axes(cv::Mat& img, const Axes& ax, const std::vector<double>& xticks,
               const std::vector<double>& yticks, const std::string& xlabel,
               const std::string& ylabel) {
  for (double y : yticks) {
    const cv::Point a = ax.at(ax.x0, y), b = ax.at(ax.x1, y);
    cv::line(img, a, b, kLight, 1);
    const std::string s = num(y, std::fabs(y - std::round(y)) < 1e-9 ? 0 : 1);
    text(img, s, {a.x - 6 - text_width(s, 0.35), a.y + 4}, 0.35);
  }
  for (double x : xticks) {
    const cv::Point a = ax.at(x, ax.y0);
    cv::line(img, a, {a.x, a.y + 4}, kBlack, 1);
    text_centred(img, num(x, 0), {a.x, a.y + 16}, 0.35);
  }
  cv::rectangle(img, ax.area, kBlack, 1);
  text_centred(img, xlabel, {ax.area.x + ax.area.width / 2, ax.area.y + ax.area.height + 32}, 0.38);
  // Vertical y label: drawn into a small image and rotated.
  const int w = text_width(ylabel, 0.38) + 4;
  cv::Mat label(18, w, CV_8UC3, kWhite);
  text(label, ylabel, {2, 13}, 0.38);
  cv::Mat rotated;
  cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int x = std::max(0, ax.area.x - 52);
  const int y = std::max(0, ax.area.y + ax.area.height / 2 - rotated.rows / 2);
  if (x + rotated.cols <= img.cols && y + rotated.rows <= img.rows) {
    rotated.copyTo(img(cv::Rect(x, y, rotated.cols, rotated.rows)));
  }
}

void dashed(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const int pieces = std::max(1, static_cast<int>(len / 6.0));
  for (int i = 0; i < pieces; i += 2) {
    const double t0 = static_cast<double>(i) / pieces, t1 = static_cast<double>(i + 1) / pieces;
    cv::line(img,
             {a.x + static_cast<int>((b.x - a.x) * t0), a.y + static_cast<int>((b.y - a.y) * t0)},
             {a.x + static_cast<int>((b.x - a.x) * t1), a.y + static_cast<int>((b.y - a.y) * t1)},
             colour, thickness, cv::LINE_AA);
  }
}

void write_png(const cv::Mat& img, const std::string& path) {
  if (!cv::imwrite(path, img)) throw std::runtime_error(path + ": could not write the picture");
}

// ---- Picture 1: affordance vectors per family and grasp -----------------------------------------

void affordance_vectors_png(const ExperimentResults& r, const AffordanceDataset& ds,
                            const std::string& preset, const std::string& path) {
  const SplitMetrics* m = nullptr;
  if (r.splits.count("1OUT") && r.splits.at("1OUT").count(preset))
    m = &r.splits.at("1OUT").at(preset);
  std::set<std::string> families;
  std::set<double> phis;
  for (const TrialInfo& t : ds.trials) {
    families.insert(t.family);
    phis.insert(t.phi_deg);
  }
  const Eigen::Index k = ds.actions();
  // (family, phi) -> sums
  struct Acc {
    Eigen::VectorXd sum, sq, pred, base;
    int n = 0, np = 0;
  };
  std::map<std::pair<std::string, double>, Acc> acc;
  auto cell = [&](const TrialInfo& t) -> Acc& {
    Acc& a = acc[{t.family, t.phi_deg}];
    if (a.sum.size() == 0) {
      a.sum = a.sq = a.pred = a.base = Eigen::VectorXd::Zero(k);
    }
    return a;
  };
  for (size_t i = 0; i < ds.size(); ++i) {
    Acc& a = cell(ds.trials[i]);
    const Eigen::VectorXd e = ds.effects.row(static_cast<Eigen::Index>(i)).transpose() * 100.0;
    a.sum += e;
    a.sq += e.cwiseProduct(e);
    ++a.n;
  }
  if (m) {
    for (const TrialPrediction& p : m->predictions) {
      Acc& a = cell(ds.trials[p.trial]);
      a.pred += p.predicted * 100.0;
      a.base += p.baseline * 100.0;
      ++a.np;
    }
  }
  double ymax = 1.0, ymin = 0.0;
  for (auto& [key, a] : acc) {
    const Eigen::VectorXd mean = a.sum / std::max(1, a.n);
    const Eigen::VectorXd var = (a.sq / std::max(1, a.n) - mean.cwiseProduct(mean)).cwiseMax(0.0);
    ymax = std::max(ymax, (mean + var.cwiseSqrt()).maxCoeff());
    ymin = std::min(ymin, (mean - var.cwiseSqrt()).minCoeff());
    if (a.np) ymax = std::max(ymax, (a.pred / a.np).maxCoeff());
  }
  ymax = std::ceil(ymax / 5.0) * 5.0;
  ymin = ymin < 0.0 ? -std::ceil(-ymin / 5.0) * 5.0 : 0.0;

  const int cw = 300, ch = 200, left = 80, top = 90, gapx = 75, gapy = 70;
  const int cols = static_cast<int>(phis.size()), rows = static_cast<int>(families.size());
  cv::Mat img(top + rows * (ch + gapy) + 10, left + cols * (cw + gapx) + 10, CV_8UC3, kWhite);
  std::string action = ds.action;
  if (!action.empty()) action[0] = static_cast<char>(std::toupper(action[0]));
  text(img, action + " affordance vectors per tool family and grasp (" + preset + " features)",
       {left, 28}, 0.6, kBlack, 2);
  const std::string xlabel = ds.action == "drag"   ? std::string("drag direction theta (deg)")
                             : ds.action == "pull" ? std::string("pull offset alpha (cm)")
                                                   : ds.action + " parameter";
  // Legend
  int lx = left;
  const int ly = 58;
  cv::rectangle(img, {lx, ly - 8}, {lx + 24, ly + 2}, {245, 215, 170}, cv::FILLED);
  cv::line(img, {lx, ly - 3}, {lx + 24, ly - 3}, {180, 110, 30}, 2, cv::LINE_AA);
  text(img, "recorded, mean +/- 1 std over the family's trials", {lx + 30, ly + 2}, 0.4);
  lx += 30 + text_width("recorded, mean +/- 1 std over the family's trials", 0.4) + 24;
  cv::line(img, {lx, ly - 3}, {lx + 24, ly - 3}, {0, 100, 230}, 2, cv::LINE_AA);
  text(img, "predicted, 1OUT models (tool never seen)", {lx + 30, ly + 2}, 0.4);
  lx += 30 + text_width("predicted, 1OUT models (tool never seen)", 0.4) + 24;
  dashed(img, {lx, ly - 3}, {lx + 24, ly - 3}, kGrey, 2);
  text(img, "no learning (shuffled-pairing baseline)", {lx + 30, ly + 2}, 0.4);

  std::vector<double> xticks;
  for (double v : ds.action_values) xticks.push_back(v);
  std::vector<double> yticks;
  const double ystep = ymax - ymin > 20 ? 10.0 : 5.0;
  for (double y = ymin; y <= ymax + 1e-9; y += ystep) yticks.push_back(y);
  const double x0 = ds.action_values.front(), x1 = ds.action_values.back();
  const double pad = (x1 - x0) * 0.04 + 1e-9;

  int row = 0;
  for (const std::string& family : families) {
    int col = 0;
    for (double phi : phis) {
      const cv::Rect area(left + col * (cw + gapx), top + row * (ch + gapy), cw, ch);
      const Axes ax{area, x0 - pad, x1 + pad, ymin, ymax};
      draw_axes(img, ax, xticks, yticks, xlabel, "effect (cm)");
      text(img, family + ", " + grasp_name(phi), {area.x, area.y - 8}, 0.45, kBlack, 1);
      auto it = acc.find({family, phi});
      if (it != acc.end() && it->second.n > 0) {
        const Acc& a = it->second;
        const Eigen::VectorXd mean = a.sum / a.n;
        const Eigen::VectorXd sd = (a.sq / a.n - mean.cwiseProduct(mean)).cwiseMax(0.0).cwiseSqrt();
        std::vector<cv::Point> band;
        for (Eigen::Index j = 0; j < k; ++j)
          band.push_back(ax.at(ds.action_values[j], mean(j) + sd(j)));
        for (Eigen::Index j = k - 1; j >= 0; --j)
          band.push_back(ax.at(ds.action_values[j], mean(j) - sd(j)));
        cv::fillPoly(img, std::vector<std::vector<cv::Point>>{band}, {245, 215, 170}, cv::LINE_AA);
        for (Eigen::Index j = 0; j + 1 < k; ++j) {
          cv::line(img, ax.at(ds.action_values[j], mean(j)),
                   ax.at(ds.action_values[j + 1], mean(j + 1)), {180, 110, 30}, 2, cv::LINE_AA);
        }
        if (a.np > 0) {
          const Eigen::VectorXd pred = a.pred / a.np, base = a.base / a.np;
          for (Eigen::Index j = 0; j + 1 < k; ++j) {
            dashed(img, ax.at(ds.action_values[j], base(j)),
                   ax.at(ds.action_values[j + 1], base(j + 1)), kGrey, 2);
            cv::line(img, ax.at(ds.action_values[j], pred(j)),
                     ax.at(ds.action_values[j + 1], pred(j + 1)), {0, 100, 230}, 2, cv::LINE_AA);
          }
          for (Eigen::Index j = 0; j < k; ++j) {
            cv::circle(img, ax.at(ds.action_values[j], pred(j)), 3, {0, 100, 230}, cv::FILLED,
                       cv::LINE_AA);
          }
        }
        cv::rectangle(img, area, kBlack, 1);
      } else {
        text_centred(img, "no trials", {area.x + cw / 2, area.y + ch / 2});
      }
      ++col;
    }
    ++row;
  }
  write_png(img, path);
}

// ---- Pictures 2-3: SOMs -------------------------------------------------------------------------

/// Lattice geometry of a SOM picture: unit centres in pixels.
struct LatticeView {
  const Som* som;
  cv::Point origin;
  double scale;  ///< pixels per lattice unit
  cv::Point centre(int unit) const {
    const Eigen::Vector2d p = som->position(unit);
    return {origin.x + static_cast<int>(std::lround(p.x() * scale)),
            origin.y + static_cast<int>(std::lround(p.y() * scale))};
  }
  std::vector<cv::Point> cell(int unit) const {
    const cv::Point c = centre(unit);
    std::vector<cv::Point> poly;
    if (som->shape().lattice == Lattice::kHexagonal) {
      const double r = scale / std::sqrt(3.0);
      for (int i = 0; i < 6; ++i) {
        const double a = (60.0 * i + 30.0) * M_PI / 180.0;
        poly.push_back({c.x + static_cast<int>(std::lround(r * std::cos(a))),
                        c.y + static_cast<int>(std::lround(r * std::sin(a)))});
      }
    } else {
      const int h = static_cast<int>(scale / 2.0);
      poly = {{c.x - h, c.y - h}, {c.x + h, c.y - h}, {c.x + h, c.y + h}, {c.x - h, c.y + h}};
    }
    return poly;
  }
  cv::Size size() const {
    const Eigen::MatrixX2d& p = som->positions();
    return {static_cast<int>((p.col(0).maxCoeff() + 1.0) * scale),
            static_cast<int>((p.col(1).maxCoeff() + 1.0) * scale)};
  }
};

LatticeView lattice_view(const Som& som, cv::Point origin, int width) {
  const double extent = som.positions().col(0).maxCoeff() + 1.0;
  return LatticeView{&som, origin, width / extent};
}

/// One SOM with samples on their BMUs, coloured by family, shaped by grasp.
void som_samples_png(const Som& som, const Eigen::MatrixXd& samples,
                     const std::vector<TrialInfo>& info, const std::string& title,
                     const std::string& what, const std::string& path) {
  std::vector<std::string> families;
  std::vector<double> phis;
  for (const TrialInfo& t : info) {
    if (std::find(families.begin(), families.end(), t.family) == families.end())
      families.push_back(t.family);
    if (std::find(phis.begin(), phis.end(), t.phi_deg) == phis.end()) phis.push_back(t.phi_deg);
  }
  std::sort(families.begin(), families.end());
  std::sort(phis.begin(), phis.end());
  const int left = 30, top = 70, width = 900;
  const LatticeView view = lattice_view(som, {left + 20, top + 20}, width);
  const cv::Size lattice = view.size();
  const int legend_w = 210;
  cv::Mat img(top + lattice.height + 60, left + width + 40 + legend_w, CV_8UC3, kWhite);
  text(img, title, {left, 28}, 0.6, kBlack, 2);
  text(img, what + "; colour = tool family, marker = grasp", {left, 52}, 0.42);
  for (int u = 0; u < som.units(); ++u) {
    const auto poly = view.cell(u);
    cv::fillConvexPoly(img, poly, {240, 240, 240}, cv::LINE_AA);
    cv::polylines(img, poly, true, {200, 200, 200}, 1, cv::LINE_AA);
  }
  const std::vector<int> bmu = som.bmus(samples);
  std::map<int, std::vector<size_t>> at_unit;
  for (size_t i = 0; i < bmu.size(); ++i) at_unit[bmu[i]].push_back(i);
  const int r = std::max(3, static_cast<int>(view.scale * 0.11));
  for (const auto& [unit, list] : at_unit) {
    const cv::Point c = view.centre(unit);
    const size_t n = list.size();
    for (size_t j = 0; j < n; ++j) {
      const TrialInfo& t = info[list[j]];
      const double ring = n == 1 ? 0.0 : view.scale * (n <= 6 ? 0.22 : 0.3);
      const double a = 2.0 * M_PI * static_cast<double>(j) / static_cast<double>(n);
      const cv::Point p(c.x + static_cast<int>(ring * std::cos(a)),
                        c.y + static_cast<int>(ring * std::sin(a)));
      const size_t f = static_cast<size_t>(std::find(families.begin(), families.end(), t.family) -
                                           families.begin());
      const size_t g =
          static_cast<size_t>(std::find(phis.begin(), phis.end(), t.phi_deg) - phis.begin());
      marker(img, p, g, r, family_colour(f));
    }
  }
  int y = top + 30;
  const int x = left + width + 50;
  text(img, "tool family", {x, y}, 0.45, kBlack, 1);
  for (size_t f = 0; f < families.size(); ++f) {
    y += 24;
    marker(img, {x + 8, y - 5}, 0, 7, family_colour(f));
    text(img, families[f], {x + 24, y}, 0.45);
  }
  y += 40;
  text(img, "grasp", {x, y}, 0.45, kBlack, 1);
  for (size_t g = 0; g < phis.size(); ++g) {
    y += 24;
    marker(img, {x + 8, y - 5}, g, 7, {255, 255, 255});
    text(img, grasp_name(phis[g]), {x + 24, y}, 0.45);
  }
  y += 40;
  text(img,
       std::to_string(som.shape().rows) + " x " + std::to_string(som.shape().cols) + " " +
           lattice_name(som.shape().lattice),
       {x, y}, 0.42);
  text(img, std::to_string(samples.rows()) + " samples", {x, y + 20}, 0.42);
  write_png(img, path);
}

cv::Scalar viridis(double t) {
  cv::Mat v(1, 1, CV_8UC1, cv::Scalar(std::clamp(t, 0.0, 1.0) * 255.0));
  cv::Mat c;
  cv::applyColorMap(v, c, cv::COLORMAP_VIRIDIS);
  const cv::Vec3b p = c.at<cv::Vec3b>(0, 0);
  return {static_cast<double>(p[0]), static_cast<double>(p[1]), static_cast<double>(p[2])};
}

/// Both U-matrices side by side, each with its colour bar.
void umatrix_png(const Som& a, const std::string& a_name, const Som& b, const std::string& b_name,
                 const std::string& path) {
  const int panel = 560, top = 80, left = 30, bar = 70;
  const LatticeView va = lattice_view(a, {left + 10, top + 10}, panel);
  const LatticeView vb = lattice_view(b, {left + panel + bar + 60, top + 10}, panel);
  const int h = std::max(va.size().height, vb.size().height);
  cv::Mat img(top + h + 70, left + 2 * (panel + bar + 60), CV_8UC3, kWhite);
  text(img, "U-matrices: mean distance of each unit's prototype to its lattice neighbours'",
       {left, 28}, 0.6, kBlack, 2);
  text(img, "light = far apart (cluster borders), dark = similar prototypes", {left, 52}, 0.42);
  for (const auto& [view, name] : {std::pair{va, a_name}, std::pair{vb, b_name}}) {
    const Eigen::MatrixXd u = view.som->u_matrix();
    const double lo = u.minCoeff(), hi = u.maxCoeff();
    for (int unit = 0; unit < view.som->units(); ++unit) {
      const double value = u(unit / view.som->shape().cols, unit % view.som->shape().cols);
      cv::fillConvexPoly(img, view.cell(unit), viridis(hi > lo ? (value - lo) / (hi - lo) : 0.0),
                         cv::LINE_AA);
    }
    const cv::Size s = view.size();
    text(img, name, {view.origin.x, view.origin.y + s.height + 30}, 0.45, kBlack, 1);
    const int bx = view.origin.x + s.width + 20, by = view.origin.y, bh = s.height - 20;
    for (int i = 0; i < bh; ++i) {
      cv::line(img, {bx, by + i}, {bx + 16, by + i}, viridis(1.0 - static_cast<double>(i) / bh), 1);
    }
    cv::rectangle(img, {bx, by}, {bx + 16, by + bh}, kBlack, 1);
    text(img, num(hi, 3), {bx + 20, by + 10}, 0.35);
    text(img, num(lo, 3), {bx + 20, by + bh}, 0.35);
  }
  write_png(img, path);
}

// ---- report.md ----------------------------------------------------------------------------------

std::string extras_text(const std::map<std::string, double>& extra) {
  std::string s;
  for (const auto& [k, v] : extra) s += (s.empty() ? "" : ", ") + k + " " + num(v, 3);
  return s.empty() ? "-" : s;
}

std::string prediction_table(const ExperimentResults& r, bool thesis) {
  std::string s = "| split | features | MAE (cm) | MAE_BL (cm) | PI (%) | ";
  s += thesis ? "thesis MAE | thesis MAE_BL | thesis PI (%) | runs |\n"
                "|---|---|---:|---:|---:|---:|---:|---:|---:|\n"
              : "runs | other (means over runs) |\n|---|---|---:|---:|---:|---:|---|\n";
  for (const char* split : {"RAND", "1OUT", "LOFO", "LOPO"}) {
    if (!r.splits.count(split)) continue;
    for (const auto& [preset, m] : r.splits.at(split)) {
      s += std::string("| ") + split + " | " + preset + " | " + num(m.mae_cm) + " ± " +
           num(m.mae_cm_std) + " | " + num(m.mae_bl_cm) + " ± " + num(m.mae_bl_cm_std) + " | **" +
           num(m.pi_pct, 1) + "** | ";
      if (thesis) {
        const ThesisPrediction* t = nullptr;
        auto ts = thesis_prediction().find(split);
        if (ts != thesis_prediction().end() && ts->second.count(preset)) {
          t = &ts->second.at(preset);
        }
        s += (t ? num(t->mae_cm) : "-") + " | " + (t ? num(t->mae_bl_cm) : "-") + " | " +
             (t ? num(t->pi_pct, 1) : "-") + " | " + std::to_string(m.runs) + " |\n";
      } else {
        s += std::to_string(m.runs) + " | " + extras_text(m.extra) + " |\n";
      }
    }
  }
  return s;
}

/// "+1.5" / "-3.0": a difference in points.
std::string signed_num(double v, int decimals = 1) {
  if (!std::isfinite(v)) return "-";
  return (v > 0 ? "+" : "") + num(v, decimals);
}

/// The comparison with the thesis that the figures alone do not make: the differences in
/// points, what they say about the tool set and the simulator (from this run's figures), and
/// how this run's set-up differs from the thesis's.
std::string against_thesis(const ExperimentResults& r,
                           const std::map<std::string, std::string>& setup) {
  const auto& t = thesis_prediction();
  if (!r.splits.count("RAND") || !r.splits.count("1OUT")) return "";
  const auto& rand = r.splits.at("RAND");
  const auto& out = r.splits.at("1OUT");
  std::string md =
      "## Against the thesis\n\nPI in points, ours minus the thesis's, and what "
      "leaving a tool out costs (RAND PI - 1OUT PI):\n\n"
      "| features | RAND | 1OUT | RAND - 1OUT, ours | RAND - 1OUT, thesis |\n"
      "|---|---:|---:|---:|---:|\n";
  double gap_ours = 0, gap_thesis = 0;
  int n = 0;
  for (const auto& [preset, m] : rand) {
    if (!out.count(preset) || !t.at("RAND").count(preset)) continue;
    const double o = out.at(preset).pi_pct;
    const double tr = t.at("RAND").at(preset).pi_pct, to = t.at("1OUT").at(preset).pi_pct;
    md += "| " + preset + " | " + signed_num(m.pi_pct - tr) + " | " + signed_num(o - to) + " | " +
          num(m.pi_pct - o, 1) + " | " + num(tr - to, 1) + " |\n";
    gap_ours += m.pi_pct - o;
    gap_thesis += tr - to;
    ++n;
  }
  if (n == 0) return "";
  gap_ours /= n;
  gap_thesis /= n;
  md += "\nWhat this run's figures say:\n\n";
  if (rand.count("BALAN")) {
    const double bl = rand.at("BALAN").mae_bl_cm, tbl = t.at("RAND").at("BALAN").mae_bl_cm;
    md += "- **No-learning baseline**: RAND BALAN MAE_BL " + num(bl) + " cm against the thesis's " +
          num(tbl) + " cm: " +
          (bl < 0.8 * tbl ? "this run's effects differ less between tool-poses than the thesis's"
           : bl > 1.25 * tbl
               ? "this run's effects differ more between tool-poses than the thesis's"
               : "the effects differ between tool-poses about as much as the thesis's") +
          "; PI is relative to the baseline, so it compares across that difference.\n";
  }
  md += "- **Generalisation to a new tool**: leaving one tool out costs " + num(gap_ours, 1) +
        " points of PI on average over the presets, against the thesis's " + num(gap_thesis, 1) +
        (gap_ours < gap_thesis / 3
             ? ": a held-out tool's siblings in its family predict it almost as well as its own "
               "trials do (compare the MAEs of RAND and 1OUT above, which PI's baseline "
               "normalises).\n"
         : gap_ours > 2 * gap_thesis
             ? ": a held-out tool is harder to predict here than in the thesis.\n"
             : ": of the thesis's order.\n");
  if (r.splits.count("LOFO") && r.splits.at("LOFO").count("BALAN"))
    md += "- **A family never seen** (LOFO, a split the thesis did not run): BALAN PI " +
          num(r.splits.at("LOFO").at("BALAN").pi_pct, 1) +
          " %; near 0 means the features of one family say nothing about another's effects.\n";
  if (r.action_selection) {
    std::string above;
    for (const auto& [family, sc] : r.action_selection->per_family) {
      auto ts = thesis_selection().find(family);
      if (ts != thesis_selection().end() && sc.s_pct > ts->second.s_pct + 20)
        above += (above.empty() ? "" : ", ") + family + " (S " + num(sc.s_pct, 1) + " against " +
                 num(ts->second.s_pct, 1) + " %)";
    }
    if (!above.empty())
      md += "- **Action selection above the thesis's by more than 20 points**: " + above +
            ". The thesis put its stick and shovel figures down to contact glitches of the iCub "
            "simulator; ODE's contacts here have none, so those tools' best drags are found.\n";
  }
  auto get = [&](const char* k) {
    auto it = setup.find(k);
    return it == setup.end() ? std::string() : it->second;
  };
  std::string lines;
  const std::string tools = get("tools"), models = get("models"), effect = get("effect");
  if (tools == "thesis")
    lines +=
        "- tools: the thesis's own 50 meshes, with its names and families, held as its "
        "simulator held them (tilt " +
        (get("tilt").empty() ? std::string("0") : get("tilt")) +
        " deg; the thesis's drag data used 45).\n";
  else if (tools == "procedural")
    lines +=
        "- tools: the procedural library (50 box tools in the thesis's five families, as "
        "different within a family as the thesis's tools by their shape descriptors), not "
        "the thesis's tools; `tools=thesis` runs the thesis's own.\n";
  if (models == "estimated")
    lines +=
        "- features: of the tool's known model posed by pose estimation from simulated "
        "depth views; the thesis computed them on clouds reconstructed from its stereo "
        "views, whose normals are noisier.\n";
  else if (models == "reconstructed")
    lines +=
        "- features: of models reconstructed from five simulated depth views, as the "
        "thesis's were from its stereo views.\n";
  else if (models == "truth")
    lines +=
        "- features: of the simulator's exact models, which the thesis's robot never had; "
        "the drags aim the true tooltip.\n";
  if (effect == "seen_effect_m")
    lines +=
        "- effects: the object's displacement as the head camera's depth views before and "
        "after each drag show it (the records hold the true one beside it).\n";
  else if (effect == "effect_m")
    lines += "- effects: the simulator's true displacement of the object.\n";
  if (!get("observation_deg").empty())
    lines +=
        "- each trial perceives the tool anew: its features are of the model turned by up "
        "to " +
        get("observation_deg") + " deg about each hand axis.\n";
  lines +=
      "- the simulator: ODE with a 5 cm cube and the hand's actuation noise, not the iCub "
      "simulator.\n";
  md +=
      "\nHow this run's set-up differs from the thesis's (Mar, 2017, section 6.4; each "
      "difference is measured in the project's docs/experiments.md):\n\n" +
      lines + "\n";
  return md;
}

std::string selection_table(const ActionSelectionResults& a, bool thesis) {
  std::string s =
      "| family | S (%) | G (%) | S_BL (%) | G_BL (%) | thesis S (%) | thesis G (%) | goal (%) | "
      "goal_BL (%) | executions |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  auto row = [&](const std::string& family, const ActionSelectionScore& sc,
                 const ActionSelectionScore& bl) {
    auto t = thesis_selection().find(family);
    const bool has = thesis && t != thesis_selection().end();
    const bool total = family == "total";
    s += "| " + std::string(total ? "**total**" : family) + " | " + (total ? "**" : "") +
         num(sc.s_pct, 1) + (total ? "**" : "") + " | " + (total ? "**" : "") + num(sc.g_pct, 1) +
         (total ? "**" : "") + " | " + num(bl.s_pct, 1) + " | " + num(bl.g_pct, 1) + " | " +
         (has ? num(t->second.s_pct, 1) : "-") + " | " + (has ? num(t->second.g_pct, 1) : "-") +
         " | " + num(sc.goal_pct, 1) + " | " + num(bl.goal_pct, 1) + " | " +
         std::to_string(sc.trials) + " |\n";
  };
  for (const auto& [family, sc] : a.per_family) row(family, sc, a.per_family_baseline.at(family));
  row("total", a.total, a.baseline);
  return s;
}

}  // namespace

std::vector<std::string> write_report(const ExperimentResults& r, const AffordanceDataset& ds,
                                      const ReportContext& ctx, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the report directory: " + ec.message());
  std::vector<std::string> written;
  const std::string preset = r.action_selection           ? r.action_selection->features
                             : ctx.model_features.empty() ? std::string("BALAN")
                                                          : ctx.model_features;

  std::vector<std::string> pictures;
  if (!ds.action_values.empty()) {
    affordance_vectors_png(r, ds, preset, (fs::path(dir) / "affordance_vectors.png").string());
    pictures.push_back("affordance_vectors.png");
  }
  if (ctx.model && ds.features.count(ctx.model_features)) {
    // Tool-pose SOM: one sample per tool-pose (its trials share the features).
    std::vector<TrialInfo> poses;
    std::vector<Eigen::Index> rows;
    std::set<std::string> seen;
    for (size_t i = 0; i < ds.size(); ++i) {
      if (seen.insert(tool_pose_key(ds.trials[i])).second) {
        poses.push_back(ds.trials[i]);
        rows.push_back(static_cast<Eigen::Index>(i));
      }
    }
    const Eigen::MatrixXd& f = ds.features.at(ctx.model_features);
    Eigen::MatrixXd pose_features(static_cast<Eigen::Index>(rows.size()), f.cols());
    for (size_t i = 0; i < rows.size(); ++i)
      pose_features.row(static_cast<Eigen::Index>(i)) = f.row(rows[i]);
    som_samples_png(ctx.model->tool_pose_som(), pose_features, poses,
                    "Tool-pose SOM (" + ctx.model_features + " OMS-EGI features)",
                    "each tool-pose on the best-matching unit of its feature vector",
                    (fs::path(dir) / "som_tool_pose.png").string());
    som_samples_png(ctx.model->affordance_som(), ds.effects, ds.trials,
                    "Affordance SOM (drag effect vectors)",
                    "each trial on the best-matching unit of its affordance vector",
                    (fs::path(dir) / "som_affordance.png").string());
    umatrix_png(ctx.model->tool_pose_som(),
                "tool-pose SOM (" + ctx.model_features + "; distances in feature units)",
                ctx.model->affordance_som(), "affordance SOM (distances in metres)",
                (fs::path(dir) / "umatrix.png").string());
    pictures.insert(pictures.end(), {"som_tool_pose.png", "som_affordance.png", "umatrix.png"});
  }

  std::string md = "# " + ctx.title + "\n\n";
  md += "Method " + std::string(method_name(r.method)) + ", seed " + std::to_string(r.seed) + ": " +
        std::to_string(r.trials) + " trials, " + std::to_string(r.tool_poses) + " tool-poses, " +
        std::to_string(r.tools) + " tools, " + std::to_string(r.actions) + " actions (" +
        ds.action + ").\n\n";
  for (const std::string& line : ctx.settings) md += "- " + line + "\n";
  if (!ctx.settings.empty()) md += "\n";
  // The thesis's figures stand beside ours for its final experiment (6.4: som-grnn, drag).
  const bool thesis = r.method == Method::kSomGrnn && ds.action == "drag";
  const char* baseline =
      r.method == Method::kSomGrnn
          ? "the same architecture with the pairing of tool-pose and affordance SOM coordinates "
            "shuffled before the GRNN is trained"
      : r.method == Method::kMultiModel
          ? "the same SOM and categories with the tool-poses' category indices shuffled before "
            "the GRNNs are trained"
          : "the same categories with the SVMs trained on shuffled category labels";
  md += std::string("## Prediction error") +
        (thesis ? " (layout of the thesis's Table 6.4.1)" : "") +
        "\n\nMAE: mean absolute error of the predicted effects over the test trials and actions "
        "(mean ± std over runs); MAE_BL: " +
        baseline +
        " (no learning); PI = (MAE_BL - MAE) / MAE_BL. RAND: k-fold over trials; 1OUT: every "
        "tool held out once (all its grasps)" +
        (r.splits.count("LOFO") ? std::string("; LOFO: every family held out once (all its "
                                              "tools; the thesis has no such split)")
                                : std::string()) +
        (r.splits.count("LOPO") ? std::string("; LOPO: every tool-pose held out once (all its "
                                              "trials; the thesis's leave-one-out of 6.2)")
                                : std::string()) +
        "." + (thesis ? " The thesis's figures are from its simulation." : "") + "\n\n";
  md += prediction_table(r, thesis) + "\n";
  if (r.action_selection) {
    const ActionSelectionResults& a = *r.action_selection;
    md += std::string("## Action selection") +
          (thesis ? " (layout of the thesis's Table 6.4.3)" : "") + "\n\n";
    md += "With the 1OUT models of " + a.features +
          ": for each tool-pose of the held-out tool, the "
          "action with the largest predicted effect, executed " +
          std::to_string(a.executions_per_pose) + " times (executor: " + a.executor +
          "). Success: the effect exceeds the median of all effects recorded for that tool-pose. "
          "S = successes / executions; G = (successes - failures) / executions; goal: the "
          "thesis's goal accuracy of 6.2, executions that moved the object more than 5 cm. S_BL, "
          "G_BL, goal_BL: the same with the shuffled-pairing models.\n\n";
    md += selection_table(a, thesis) + "\n";
  }
  if (thesis) md += against_thesis(r, ctx.setup);
  if (!pictures.empty()) {
    md += "## Pictures\n\n";
    for (const std::string& p : pictures) md += "![" + p + "](" + p + ")\n\n";
  }
  if (!r.timing_s.empty()) {
    md += "## Timing (wall seconds)\n\n| stage | s |\n|---|---:|\n";
    for (const auto& [stage, s] : r.timing_s) md += "| " + stage + " | " + num(s, 2) + " |\n";
    md += "\n";
  }
  const std::string path = (fs::path(dir) / "report.md").string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << md;
  if (!out) throw std::runtime_error(path + ": write failed");
  written.push_back("report.md");
  written.insert(written.end(), pictures.begin(), pictures.end());
  return written;
}

}  // namespace affordflow::learning

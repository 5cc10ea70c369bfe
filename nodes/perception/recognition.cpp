#include "perception/recognition.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include "affordflow/common/parallel.h"
#include "perception/cloud_filters.h"
#include "perception/cloud_ops.h"

namespace affordflow {

namespace {

constexpr double kRecognitionDegToRad = 0.017453292519943295;

// Descriptor layout (view_descriptor()).
constexpr int kHeightBins = 14;  // 3 cm each: 0..42 cm above the lowest point
constexpr int kRadiusBins = 7;   // 2 cm each: 0..14 cm from the handle axis
constexpr float kHeightCell = 0.03f, kRadiusCell = 0.02f;
constexpr int kProfileSlices = 15;  // 2 cm each over the lowest 30 cm
constexpr float kProfileSlice = 0.02f;
// Weights of the profile (per 5 cm of radius), of the extent (per 10 cm) and of the handle's
// half-width (per mm), chosen on views of a tuning seed (not the evaluation graph's).
constexpr float kProfileWeight = 0.7f / 0.05f;
constexpr float kExtentWeight = 0.3f / 0.10f;
// The handle's thickness: the median distance from the axis of the points more than 15 cm
// above the lowest point (the handle of every tool family) and within 2 cm of the axis.
constexpr float kHandleFrom = 0.15f, kHandleMaxR = 0.02f;
constexpr float kHandleWeight =
    0.4f / 0.001f;  // 1 mm of half-width: 0.4  // 1 mm of half-width: 0.4

uint64_t splitmix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

float distance2(const std::vector<float>& a, const std::vector<float>& b) {
  float d = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const float e = a[i] - b[i];
    d += e * e;
  }
  return d;
}

std::string recognition_fmt(double v, int decimals = 1) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

std::vector<float> view_descriptor(const PointCloud& view) {
  // Points that are not finite (a file's NaN holes) are left out.
  size_t n_finite = 0;
  float ymin = std::numeric_limits<float>::max(), ymax = std::numeric_limits<float>::lowest();
  for (const auto& p : view.points) {
    if (!p.allFinite()) continue;
    ++n_finite;
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
  }
  if (n_finite < 10) return {};
  std::vector<float> d(kHeightBins * kRadiusBins + kProfileSlices + 2, 0.f);
  std::vector<float> handle_r;
  float* hist = d.data();
  float* profile = d.data() + kHeightBins * kRadiusBins;
  for (const auto& p : view.points) {
    if (!p.allFinite()) continue;
    const float h = p.y() - ymin;
    const float r = std::hypot(p.x(), p.z());
    const int hb = std::min(kHeightBins - 1, static_cast<int>(h / kHeightCell));
    const int rb = std::min(kRadiusBins - 1, static_cast<int>(r / kRadiusCell));
    hist[hb * kRadiusBins + rb] += 1.f;
    if (h > kHandleFrom && r < kHandleMaxR) handle_r.push_back(r);
    if (h < kProfileSlices * kProfileSlice) {
      const int s = std::min(kProfileSlices - 1, static_cast<int>(h / kProfileSlice));
      profile[s] = std::max(profile[s], r);
    }
  }
  const float n = static_cast<float>(n_finite);
  for (int i = 0; i < kHeightBins * kRadiusBins; ++i) hist[i] = std::sqrt(hist[i] / n);
  for (int s = 0; s < kProfileSlices; ++s) profile[s] *= kProfileWeight;
  d[d.size() - 2] = (ymax - ymin) * kExtentWeight;
  if (!handle_r.empty()) {
    std::nth_element(handle_r.begin(), handle_r.begin() + handle_r.size() / 2, handle_r.end());
    d.back() = handle_r[handle_r.size() / 2] * kHandleWeight;
  }
  return d;
}

PointCloud synthetic_view(const PointCloud& canonical, double phi_deg, double delta_cm,
                          double elevation_deg, const RecognitionParams& params) {
  const Eigen::Matrix3f R = Eigen::AngleAxisf(static_cast<float>(-phi_deg * kRecognitionDegToRad),
                                              Eigen::Vector3f::UnitY())
                                .toRotationMatrix();
  const Eigen::Vector3f t(0, static_cast<float>(-delta_cm / 100.0), 0);
  const float el = static_cast<float>(elevation_deg * kRecognitionDegToRad);
  const float D = static_cast<float>(params.camera_distance_m);
  const Eigen::Vector3f C(0, D * std::sin(el), D * std::cos(el));
  const Eigen::Vector3f target(0, static_cast<float>(-params.camera_look_below_m), 0);
  const Eigen::Vector3f zc = (target - C).normalized();
  const Eigen::Vector3f xc = Eigen::Vector3f::UnitY().cross(zc).normalized();
  const Eigen::Vector3f yc = zc.cross(xc);
  // 4-pixel cells of a 525-pixel focal length: about the model's sample spacing at this range.
  const float cell = 4.f / 525.f;
  const bool normals = canonical.has_normals();
  struct Item {
    Eigen::Vector3f p;
    float depth;
    int64_t key;
  };
  std::vector<Item> items;
  items.reserve(canonical.size());
  std::unordered_map<int64_t, float> nearest;
  nearest.reserve(canonical.size());
  for (size_t i = 0; i < canonical.size(); ++i) {
    const Eigen::Vector3f p = R * canonical.points[i] + t;
    const Eigen::Vector3f ray = C - p;
    const float depth = -ray.dot(zc);
    if (depth <= 0.01f) continue;
    if (normals) {
      // Back faces and surfaces seen nearly edge-on (the camera's grazing limit) are not seen.
      const float c = (R * canonical.normals[i]).dot(ray) / ray.norm();
      if (c < 0.12f) continue;
    }
    const float u = -ray.dot(xc) / depth, v = -ray.dot(yc) / depth;
    const int64_t key = (static_cast<int64_t>(std::floor(u / cell)) + (1 << 20)) * (1 << 21) +
                        (static_cast<int64_t>(std::floor(v / cell)) + (1 << 20));
    items.push_back({p, depth, key});
    auto [it, inserted] = nearest.emplace(key, depth);
    if (!inserted) it->second = std::min(it->second, depth);
  }
  // Without normals both faces of a thin part survive the culling; a tight depth tolerance
  // keeps only the near one.
  const float tolerance = normals ? 0.01f : 0.004f;
  const ViewCloudParams& vp = params.pose.view;
  PointCloud out;
  out.frame = "hand";
  for (const Item& it : items) {
    if (it.depth > nearest[it.key] + tolerance) continue;
    const Eigen::Vector3f& p = it.p;
    if ((p.array() < vp.crop_min.array()).any() || (p.array() > vp.crop_max.array()).any())
      continue;
    if (vp.hand_radius_m > 0 && p.norm() < vp.hand_radius_m) continue;
    out.points.push_back(p);
  }
  return vp.voxel_m > 0 ? voxel_grid(out, vp.voxel_m) : out;
}

ToolRecognizer::~ToolRecognizer() = default;

ToolRecognizer::ToolRecognizer(std::vector<KnownTool> known, RecognitionParams params)
    : known_(std::move(known)), p_(std::move(params)) {
  build(nullptr);
}

ToolRecognizer::ToolRecognizer(std::vector<KnownTool> known,
                               const std::vector<std::vector<PointCloud>>& views,
                               RecognitionParams params)
    : known_(std::move(known)), p_(std::move(params)) {
  if (views.size() != known_.size())
    throw std::invalid_argument("training views for " + std::to_string(views.size()) +
                                " tools, but " + std::to_string(known_.size()) + " known tools");
  build(&views);
}

void ToolRecognizer::build(const std::vector<std::vector<PointCloud>>* views) {
  if (known_.empty()) throw std::invalid_argument("tool recognition needs at least one known tool");
  if (p_.training_views < 1) throw std::invalid_argument("training_views must be at least 1");
  if (p_.candidates < 1) throw std::invalid_argument("candidates must be at least 1");
  std::set<std::string> names;
  for (const KnownTool& k : known_) {
    if (k.name.empty()) throw std::invalid_argument("a known tool has no name");
    if (!names.insert(k.name).second)
      throw std::invalid_argument("known tool '" + k.name + "' is given twice");
  }
  estimators_.resize(known_.size());
  trees_.resize(known_.size());
  counts_.assign(known_.size(), views ? 0 : static_cast<size_t>(p_.training_views));
  if (views) {
    for (size_t i = 0; i < known_.size(); ++i) {
      if ((*views)[i].empty())
        throw std::invalid_argument("known tool '" + known_[i].name +
                                    "' has no usable training view");
      counts_[i] = (*views)[i].size();
    }
    for (size_t i = 0; i < known_.size(); ++i)
      for (const PointCloud& v : (*views)[i]) {
        train_.push_back(view_descriptor(v));
        train_tool_.push_back(i);
      }
  }
  const size_t per = views ? 0 : static_cast<size_t>(p_.training_views);
  train_.resize(train_.size() + known_.size() * per);
  train_tool_.resize(train_.size());
  std::vector<std::string> errors(known_.size());
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  parallel_for(known_.size(), threads, [&](size_t i) {
    try {
      estimators_[i] = std::make_unique<PoseEstimator>(known_[i].canonical, p_.pose);
      trees_[i] = std::make_unique<KdTree>(known_[i].canonical.points);
    } catch (const std::exception& e) {
      errors[i] = e.what();
      return;
    }
    std::mt19937_64 gen(splitmix(p_.seed ^ splitmix(i + 1)));
    std::uniform_real_distribution<double> phi(-180.0, 180.0);
    std::uniform_real_distribution<double> delta(p_.delta_min_cm, p_.delta_max_cm);
    std::uniform_real_distribution<double> elevation(p_.elevation_min_deg, p_.elevation_max_deg);
    for (size_t k = 0; k < per; ++k) {
      const double a = phi(gen), b = delta(gen), c = elevation(gen);
      train_[i * per + k] = view_descriptor(synthetic_view(known_[i].canonical, a, b, c, p_));
      train_tool_[i * per + k] = i;
    }
  });
  for (size_t i = 0; i < known_.size(); ++i)
    if (!errors[i].empty())
      throw std::invalid_argument("known tool '" + known_[i].name + "': " + errors[i]);
}

std::vector<float> ToolRecognizer::tool_distances(const std::vector<float>& d) const {
  std::vector<float> best(known_.size(), std::numeric_limits<float>::max());
  for (size_t j = 0; j < train_.size(); ++j) {
    if (train_[j].size() != d.size()) continue;  // a training view that saw nothing
    const size_t t = train_tool_[j];
    best[t] = std::min(best[t], distance2(train_[j], d));
  }
  return best;
}

Recognition ToolRecognizer::recognize_cloud(const PointCloud& input,
                                            const CameraView* frame) const {
  // A file's cloud may hold NaN holes; the alignment takes finite points only.
  PointCloud finite;
  const bool all_finite = std::all_of(input.points.begin(), input.points.end(),
                                      [](const Eigen::Vector3f& p) { return p.allFinite(); });
  if (!all_finite) {
    finite.frame = input.frame;
    for (const auto& p : input.points)
      if (p.allFinite()) finite.points.push_back(p);
  }
  const PointCloud& view = all_finite ? input : finite;
  const std::vector<float> d = view_descriptor(view);
  if (d.empty()) {
    Recognition out;
    out.error = "the view has " + std::to_string(view.size()) + " points: no tool to recognise";
    return out;
  }
  return recognize_ranked(view, frame, tool_distances(d));
}

Recognition ToolRecognizer::recognize_ranked(const PointCloud& view, const CameraView* frame,
                                             const std::vector<float>& best,
                                             const std::vector<float>* closest) const {
  Recognition out;
  std::vector<size_t> order(known_.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return best[a] != best[b] ? best[a] < best[b] : a < b; });
  const size_t listed = std::min<size_t>(order.size(), static_cast<size_t>(p_.candidates) + 2);
  for (size_t k = 0; k < listed; ++k) {
    RecognitionCandidate c;
    c.tool = order[k];
    c.distance = std::sqrt(static_cast<double>(best[order[k]]));
    out.candidates.push_back(c);
  }
  // Several views: unknown only when every view is unlike every known tool's views (one view
  // cut off at the image's border, or foreshortened, must not hide the others' match).
  const double nearest =
      closest ? std::sqrt(static_cast<double>(*std::min_element(closest->begin(), closest->end())))
              : out.candidates.front().distance;
  if (nearest > p_.max_descriptor_distance) {
    out.reason = std::string(closest ? "every view is" : "the view is") +
                 " unlike every known tool's views (descriptor distance " +
                 recognition_fmt(nearest, 2) + " > " +
                 recognition_fmt(p_.max_descriptor_distance, 2) + ")";
    return out;
  }
  const size_t verify = std::min<size_t>(listed, static_cast<size_t>(p_.candidates));
  const std::vector<Eigen::Vector3f> probe =
      subsample(voxel_grid(view, p_.pose.view_voxel_m).points, 600);
  std::vector<PoseEstimate> poses(verify);
  const RecognitionCandidate* winner = nullptr;
  for (size_t k = 0; k < verify; ++k) {
    RecognitionCandidate& c = out.candidates[k];
    poses[k] = estimators_[c.tool]->estimate_cloud(view, frame);
    if (!poses[k].ok && k == 0 && p_.retry_starts > 0)
      poses[k] = estimators_[c.tool]->estimate_cloud(view, frame, p_.retry_starts, p_.retry_refine);
    c.verified = true;
    c.fits = poses[k].ok;
    c.score = poses[k].score;
    c.why = poses[k].error;
    if (c.fits) {
      // The view in the model's frame (undoing the pose's scale too).
      const Eigen::Isometry3d inv = poses[k].P.inverse();
      const float s = static_cast<float>(1.0 / poses[k].scale);
      const float r2 = static_cast<float>(p_.explain_distance_m * p_.explain_distance_m);
      size_t near = 0;
      for (const auto& q : probe) {
        uint32_t idx;
        float d2;
        const Eigen::Vector3f m = (inv * q.cast<double>()).cast<float>() * s;
        if (trees_[c.tool]->nearest(m, idx, d2) && d2 <= r2) ++near;
      }
      c.explained = probe.empty() ? 0.0 : static_cast<double>(near) / probe.size();
      c.score += p_.explain_weight_m * (1.0 - c.explained);
      if (c.explained < p_.min_explained) {
        c.fits = false;
        c.why = "only " + recognition_fmt(100 * c.explained) + "% of the view lies within " +
                recognition_fmt(p_.explain_distance_m * 1000) + " mm of the model";
      }
    }
    if (c.fits) {
      winner = &c;
      break;
    }
  }
  if (!winner) {
    out.reason = "no known tool fits the view:";
    for (size_t k = 0; k < verify; ++k)
      if (out.candidates[k].verified)
        out.reason +=
            (k ? "; " : " ") + known_[out.candidates[k].tool].name + ": " + out.candidates[k].why;
    return out;
  }
  // The classifier's margin: the winner's distance against the nearest other tool's (0.5 = a
  // tie between two tools, towards 1 = no other tool comes close).
  const size_t w = static_cast<size_t>(winner - out.candidates.data());
  double other = std::numeric_limits<double>::max();
  for (size_t k = 0; k < out.candidates.size(); ++k)
    if (k != w && !(out.candidates[k].verified && !out.candidates[k].fits))
      other = std::min(other, out.candidates[k].distance);
  const double mine = winner->distance;
  const double confidence = other == std::numeric_limits<double>::max() ? 1.0
                            : mine + other > 0                          ? other / (mine + other)
                                                                        : 0.5;
  out.known = true;
  out.tool = winner->tool;
  out.name = known_[out.tool].name;
  out.family = known_[out.tool].family;
  out.confidence = confidence;
  out.pose = std::move(poses[w]);
  return out;
}

bool touches_lower_border(const Image& mask) {
  if (mask.height <= 0 || mask.width <= 0 || mask.format != PixelFormat::kGray8) return false;
  const uint8_t* row = mask.row<uint8_t>(mask.height - 1);
  for (int u = 0; u < mask.width; ++u)
    if (row[u]) return true;
  return false;
}

Recognition ToolRecognizer::recognize(const std::vector<const CameraView*>& views) const {
  std::string last = "no views";
  const size_t budget = std::min(views.size(), static_cast<size_t>(std::max(p_.pose.max_views, 1)));
  // Every usable view ranks the known tools (the mean of their squared descriptor distances: a
  // hook whose arm one view hides behind the handle looks like a stick only in that view); the
  // first view whose tool does not reach the image's lower border (its head may be cut off),
  // else the first usable one, verifies the ranking.
  std::vector<ViewCloud> clouds;
  std::vector<size_t> index;
  std::vector<float> sum(known_.size(), 0.f);
  std::vector<float> closest(known_.size(), std::numeric_limits<float>::max());
  size_t primary = budget;
  for (size_t i = 0; i < budget; ++i) {
    ViewCloud vc = view_to_cloud(*views[i], p_.pose.view);
    if (!vc.error.empty()) {
      last = vc.error;
      continue;
    }
    const std::vector<float> d = view_descriptor(vc.cloud);
    if (d.empty()) {
      last = "the view has " + std::to_string(vc.cloud.size()) + " points";
      continue;
    }
    const std::vector<float> best = tool_distances(d);
    for (size_t t = 0; t < sum.size(); ++t) {
      sum[t] += best[t];
      closest[t] = std::min(closest[t], best[t]);
    }
    if (primary == budget && !touches_lower_border(vc.segment.mask)) primary = clouds.size();
    clouds.push_back(std::move(vc));
    index.push_back(i);
  }
  Recognition r;
  if (clouds.empty()) {
    r.views_tried = static_cast<int>(budget);
    r.error = "no usable view of a tool in " + std::to_string(budget) + " view(s): " + last;
    return r;
  }
  if (primary == budget) primary = 0;
  for (float& s : sum) s /= static_cast<float>(clouds.size());
  r = recognize_ranked(clouds[primary].cloud, views[index[primary]], sum, &closest);
  r.views_tried = static_cast<int>(budget);
  r.views_used = static_cast<int>(clouds.size());
  r.cut_view = touches_lower_border(clouds[primary].segment.mask);
  return r;
}

}  // namespace affordflow

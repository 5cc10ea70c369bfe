#include "features/omsegi.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

namespace affordflow {
namespace {

struct Preset {
  const char* name;
  OmsEgiSpec spec;
};
constexpr Preset kPresets[] = {{"BALAN", {2, 2}}, {"OCCUP", {3, 1}}, {"EGI", {0, 6}}};

bool equal_ignoring_case(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::toupper(static_cast<unsigned char>(a[i])) !=
        std::toupper(static_cast<unsigned char>(b[i])))
      return false;
  }
  return true;
}

/// Kept voxels of levels 0..l-1 (level l's first voxel).
size_t voxel_offset(int level) {
  if (level <= 0) return 0;
  size_t offset = 1, per_level = 4;  // level 1 keeps 8 / 2 = 4 voxels
  for (int l = 1; l < level; ++l) {
    offset += per_level;
    per_level *= 8;
  }
  return offset;
}

size_t cube(int n) {
  return static_cast<size_t>(n) * n * n;
}

}  // namespace

std::string check_omsegi_spec(const OmsEgiSpec& spec) {
  if (spec.depth < 0 || spec.depth > kOmsEgiMaxDepth) {
    return "OMS-EGI depth must be in [0, " + std::to_string(kOmsEgiMaxDepth) + "], got " +
           std::to_string(spec.depth);
  }
  if (spec.bins < 1 || spec.bins > kOmsEgiMaxBins) {
    return "OMS-EGI bins must be in [1, " + std::to_string(kOmsEgiMaxBins) + "], got " +
           std::to_string(spec.bins);
  }
  const size_t length = omsegi_length(spec);
  if (length > kOmsEgiMaxLength) {
    return "OMS-EGI with depth " + std::to_string(spec.depth) + " and bins " +
           std::to_string(spec.bins) + " has " + std::to_string(length) +
           " values, more than the limit of " + std::to_string(kOmsEgiMaxLength);
  }
  return "";
}

bool omsegi_preset(std::string_view name, OmsEgiSpec* out) {
  for (const Preset& p : kPresets) {
    if (equal_ignoring_case(name, p.name)) {
      *out = p.spec;
      return true;
    }
  }
  return false;
}

bool omsegi_dataset_preset(std::string_view name, OmsEgiSpec* spec, OmsEgiVariant* variant) {
  constexpr std::string_view kCanon = "_CANON";
  *variant = OmsEgiVariant::kOriented;
  if (name.size() > kCanon.size() && name.substr(name.size() - kCanon.size()) == kCanon) {
    name.remove_suffix(kCanon.size());
    *variant = OmsEgiVariant::kCanonical;
  }
  return omsegi_preset(name, spec);
}

std::string omsegi_preset_name(const OmsEgiSpec& spec) {
  for (const Preset& p : kPresets) {
    if (p.spec.depth == spec.depth && p.spec.bins == spec.bins) return p.name;
  }
  return "";
}

size_t omsegi_length(const OmsEgiSpec& spec) {
  return voxel_offset(spec.depth + 1) * cube(spec.bins);
}

size_t omsegi_level_offset(const OmsEgiSpec& spec, int level) {
  return voxel_offset(level) * cube(spec.bins);
}

const char* omsegi_frame(OmsEgiVariant variant) {
  return variant == OmsEgiVariant::kCanonical ? "tool" : "hand";
}

std::string omsegi_descriptor(const OmsEgiSpec& spec, OmsEgiVariant variant) {
  // snprintf rather than string concatenation: GCC 12 warns falsely (-Wrestrict) on the latter.
  const std::string preset = omsegi_preset_name(spec);
  char buf[64];
  if (preset.empty()) {
    std::snprintf(buf, sizeof buf, "omsegi:D%dN%d", spec.depth, spec.bins);
  } else {
    std::snprintf(buf, sizeof buf, "omsegi:%s", preset.c_str());
  }
  std::string d(buf);
  if (variant == OmsEgiVariant::kCanonical) d.append(":canonical");
  return d;
}

std::vector<std::string> omsegi_value_names(const OmsEgiSpec& spec) {
  std::vector<std::string> names;
  names.reserve(omsegi_length(spec));
  const int n = spec.bins;
  char buf[96];
  for (int l = 0; l <= spec.depth; ++l) {
    const int s = 1 << l;
    const int half = l == 0 ? 1 : s / 2;
    const int sx = l == 0 ? 1 : s, sz = l == 0 ? 1 : s;
    for (int ix = 0; ix < sx; ++ix)
      for (int iy = 0; iy < half; ++iy)
        for (int iz = 0; iz < sz; ++iz)
          for (int bx = 0; bx < n; ++bx)
            for (int by = 0; by < n; ++by)
              for (int bz = 0; bz < n; ++bz) {
                std::snprintf(buf, sizeof buf, "l%d_x%d_y%d_z%d_b%d_%d_%d", l, ix, iy, iz, bx, by,
                              bz);
                names.emplace_back(buf);
              }
  }
  return names;
}

void omsegi_histograms(const std::vector<Eigen::Vector3f>& points,
                       const std::vector<Eigen::Vector3f>& normals, const OmsEgiSpec& spec,
                       std::vector<float>& out) {
  const int depth = spec.depth;
  const int bins = spec.bins;
  const size_t hist = cube(bins);
  const size_t voxels = voxel_offset(depth + 1);
  out.assign(voxels * hist, 0.0f);
  const size_t n = std::min(points.size(), normals.size());
  if (n == 0) return;

  Eigen::Vector3f lo = points[0], hi = points[0];
  for (size_t i = 0; i < n; ++i) {
    lo = lo.cwiseMin(points[i]);
    hi = hi.cwiseMax(points[i]);
  }
  double min[3], side[3];
  for (int a = 0; a < 3; ++a) {
    min[a] = lo[a];
    side[a] = static_cast<double>(hi[a]) - static_cast<double>(lo[a]);
  }
  const int finest = 1 << depth;
  const double bin_width = 2.0 / bins;

  std::vector<uint32_t> voxel_count(voxels, 0);
  std::vector<uint32_t> bin_count(voxels * hist, 0);
  size_t level_start[kOmsEgiMaxDepth + 2];
  for (int l = 0; l <= depth + 1; ++l) level_start[l] = voxel_offset(l);

  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = points[i];
    const Eigen::Vector3f& nv = normals[i];
    // floor() of a non-negative value is its truncation; the casts below are floor() on the
    // range they see (negative or NaN -> bin 0, exactly what the clamp would give), without
    // a libm call per component.
    int index[3];
    for (int a = 0; a < 3; ++a) {
      if (side[a] > 0.0) {
        const double t = (static_cast<double>(p[a]) - min[a]) / side[a] * finest;
        index[a] = !(t >= 0.0) ? 0 : (t >= finest ? finest - 1 : static_cast<int>(t));
      } else {
        index[a] = 0;
      }
    }
    int b[3];
    for (int a = 0; a < 3; ++a) {
      const double t = (static_cast<double>(nv[a]) + 1.0) / bin_width;
      b[a] = !(t >= 0.0) ? 0 : (t >= bins ? bins - 1 : static_cast<int>(t));
    }
    const size_t h = (static_cast<size_t>(b[0]) * bins + b[1]) * bins + b[2];
    // floor(t * 2^l) = floor(t * 2^D) >> (D - l) exactly, so one index serves every level.
    for (int l = 0; l <= depth; ++l) {
      const int shift = depth - l;
      const int ix = index[0] >> shift, iy = index[1] >> shift, iz = index[2] >> shift;
      size_t voxel = 0;
      if (l > 0) {
        const int half = 1 << (l - 1);
        if (iy >= half) break;  // outside the effector half here and at every finer level
        const int s = 1 << l;
        voxel = level_start[l] + (static_cast<size_t>(ix) * half + iy) * s + iz;
      }
      ++voxel_count[voxel];
      ++bin_count[voxel * hist + h];
    }
  }
  for (size_t v = 0; v < voxels; ++v) {
    if (voxel_count[v] == 0) continue;
    const double count = voxel_count[v];
    for (size_t j = v * hist; j < (v + 1) * hist; ++j) {
      if (bin_count[j] != 0) out[j] = static_cast<float>(bin_count[j] / count);
    }
  }
}

PreparedCloud prepare_cloud(const PointCloud& cloud, const std::string& required_frame,
                            const NormalOptions& normal_options) {
  PreparedCloud r;
  if (!required_frame.empty() && cloud.frame != required_frame) {
    r.error = "expected a cloud in frame '" + required_frame + "', got " +
              (cloud.frame.empty() ? std::string("a cloud without a frame")
                                   : "frame '" + cloud.frame + "'");
    return r;
  }
  if (cloud.empty()) {
    r.error = "cloud has no points";
    return r;
  }
  if (!cloud.normals.empty() && !cloud.has_normals()) {
    r.error = "cloud has " + std::to_string(cloud.normals.size()) + " normals for " +
              std::to_string(cloud.size()) + " points";
    return r;
  }
  const bool given = cloud.has_normals();
  r.points.reserve(cloud.size());
  if (given) r.normals.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite() || (given && !cloud.normals[i].allFinite())) {
      ++r.dropped_non_finite;
      continue;
    }
    r.points.push_back(p);
    if (given) r.normals.push_back(cloud.normals[i]);
  }
  if (r.points.empty()) {
    r.error = "all " + std::to_string(cloud.size()) + " points have non-finite coordinates" +
              (given ? " or normals" : "");
    r.dropped_non_finite = 0;
    return r;
  }
  if (!given) {
    r.normals_estimated = true;
    r.degenerate_normals = estimate_normals(r.points, normal_options, r.normals);
  }
  return r;
}

OmsEgiResult compute_omsegi(const PointCloud& cloud, const OmsEgiSpec& spec,
                            const std::string& required_frame, const NormalOptions& normals) {
  OmsEgiResult result;
  if (std::string e = check_omsegi_spec(spec); !e.empty()) {
    result.error = e;
    return result;
  }
  PreparedCloud prepared = prepare_cloud(cloud, required_frame, normals);
  if (!prepared.error.empty()) {
    result.error = prepared.error;
    return result;
  }
  omsegi_histograms(prepared.points, prepared.normals, spec, result.values);
  result.points = prepared.points.size();
  result.dropped_non_finite = prepared.dropped_non_finite;
  result.normals_estimated = prepared.normals_estimated;
  result.degenerate_normals = prepared.degenerate_normals;
  return result;
}

}  // namespace affordflow

// The feature nodes through the single-node harness: ports, params, errors, determinism.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "affordflow/engine/testing.h"
#include "affordflow/types/feature_vector.h"
#include "affordflow/types/image.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"
#include "feature_test_util.h"
#include "features/omsegi.h"

namespace affordflow {
namespace {

Packet cloud_packet(PointCloud c, int64_t ts = 0) {
  return make_packet(std::move(c), ts);
}

FeatureVector make_vector(std::vector<float> v) {
  FeatureVector f;
  f.descriptor = "test";
  f.values = std::move(v);
  return f;
}

TEST(FeatureNodes, OmsEgiEmitsTheNamedPresetVector) {
  NodeHarness h("omsegi");
  ASSERT_TRUE(h.open().ok());
  const PointCloud c = test::tool_surface(2000, 1);
  ASSERT_TRUE(h.fire({{"cloud", cloud_packet(c, 42)}}, 42).ok());
  ASSERT_EQ(h.outputs("features").size(), 1u);
  const FeatureVector& f = h.outputs("features")[0].get<FeatureVector>();
  EXPECT_EQ(f.descriptor, "omsegi:BALAN");
  EXPECT_EQ(f.values.size(), 296u);
  ASSERT_TRUE(f.names);
  EXPECT_EQ(f.names->size(), 296u);
  EXPECT_EQ(h.outputs("features")[0].timestamp_ns, 42);
  EXPECT_EQ(f.values, compute_omsegi(c, {2, 2}, "hand", NormalOptions{}).values);
  const Record& s = h.outputs("stats")[0].get<Record>();
  EXPECT_EQ(std::get<int64_t>(s.values[s.column_index("points")]), 2000);
  EXPECT_EQ(std::get<int64_t>(s.values[s.column_index("normals_estimated")]), 0);
}

TEST(FeatureNodes, OmsEgiParamsAndPresets) {
  NodeHarness occup("omsegi", {{"preset", std::string("OCCUP")}});
  ASSERT_TRUE(occup.fire({{"cloud", cloud_packet(test::random_cloud(200, 2))}}).ok());
  EXPECT_EQ(occup.outputs("features")[0].get<FeatureVector>().values.size(), 293u);
  NodeHarness custom(
      "omsegi", {{"preset", std::string("custom")}, {"depth", int64_t{1}}, {"bins", int64_t{3}}});
  ASSERT_TRUE(custom.fire({{"cloud", cloud_packet(test::random_cloud(200, 2))}}).ok());
  const FeatureVector& f = custom.outputs("features")[0].get<FeatureVector>();
  EXPECT_EQ(f.descriptor, "omsegi:D1N3");
  EXPECT_EQ(f.values.size(), 5u * 27u);
  EXPECT_THROW(NodeHarness("omsegi", {{"depth", int64_t{3}}}), std::invalid_argument);
  EXPECT_THROW(NodeHarness("omsegi", {{"preset", std::string("custom")}}), std::invalid_argument);
  EXPECT_THROW(
      NodeHarness("omsegi",
                  {{"preset", std::string("custom")}, {"depth", int64_t{7}}, {"bins", int64_t{8}}}),
      std::invalid_argument);
  EXPECT_THROW(NodeHarness("omsegi", {{"preset", std::string("FOO")}}), std::invalid_argument);
}

TEST(FeatureNodes, OmsEgiRejectsTheWrongFrameAndEmptyClouds) {
  NodeHarness h("omsegi");
  PointCloud c = test::random_cloud(50, 3);
  c.frame = "camera";
  Status s = h.fire({{"cloud", cloud_packet(c)}});
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "omsegi:BALAN: expected a cloud in frame 'hand', got frame 'camera'");
  PointCloud empty;
  empty.frame = "hand";
  s = h.fire({{"cloud", cloud_packet(empty)}});
  EXPECT_EQ(s.message(), "omsegi:BALAN: cloud has no points");
  EXPECT_TRUE(h.outputs("features").empty());

  NodeHarness canonical("omsegi_canonical");
  c.frame = "hand";
  EXPECT_FALSE(canonical.fire({{"cloud", cloud_packet(c)}}).ok());
  c.frame = "tool";
  ASSERT_TRUE(canonical.fire({{"cloud", cloud_packet(c)}}).ok());
  const FeatureVector& f = canonical.outputs("features")[0].get<FeatureVector>();
  EXPECT_EQ(f.descriptor, "omsegi:BALAN:canonical");
  EXPECT_EQ(f.values, compute_omsegi(c, {2, 2}, "tool", NormalOptions{}).values);
  // The declared input contracts let the loader reject mis-framed edges before a run.
  EXPECT_EQ(h.info().decl.inputs()[0].contract.frame, "hand");
  EXPECT_EQ(canonical.info().decl.inputs()[0].contract.frame, "tool");
}

TEST(FeatureNodes, AugmentIsDeterministicAndJittered) {
  PointCloud c = test::tool_surface(2000, 4);
  c.normals.clear();  // estimated once, rotated with the points
  auto run = [&](int64_t seed, int64_t ts) {
    NodeHarness h("omsegi_augment", {{"seed", seed}, {"include_original", true}});
    EXPECT_TRUE(h.fire({{"cloud", cloud_packet(c, ts)}}, ts).ok());
    std::vector<std::vector<float>> out;
    for (const Packet& p : h.outputs("features")) {
      EXPECT_EQ(p.timestamp_ns, ts);
      out.push_back(p.get<FeatureVector>().values);
    }
    return out;
  };
  const auto a = run(5, 100), b = run(5, 100), other_seed = run(6, 100), other_ts = run(5, 200);
  ASSERT_EQ(a.size(), 31u);  // the original + 30
  for (size_t i = 0; i < a.size(); ++i)
    EXPECT_EQ(std::memcmp(a[i].data(), b[i].data(), a[i].size() * sizeof(float)), 0);
  EXPECT_EQ(a[0], compute_omsegi(c, {2, 2}, "hand", NormalOptions{}).values);
  size_t changed = 0;
  for (size_t i = 1; i < a.size(); ++i) changed += a[i] != a[0];
  EXPECT_GT(changed, 20u);
  EXPECT_NE(a[1], other_seed[1]);
  EXPECT_NE(a[1], other_ts[1]);
  EXPECT_EQ(a[0], other_seed[0]);
}

TEST(FeatureNodes, EstimateNormalsPassesGivenNormalsAndEstimatesOtherwise) {
  NodeHarness h("estimate_normals");
  const Packet given = cloud_packet(test::tool_surface(1000, 5));
  ASSERT_TRUE(h.fire({{"in", given}}).ok());
  EXPECT_EQ(h.outputs("out")[0].data, given.data);  // the same cloud, not a copy

  PointCloud bare = test::tool_surface(1000, 5);
  bare.normals.clear();
  bare.points.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f);
  ASSERT_TRUE(h.fire({{"in", cloud_packet(bare)}}).ok());
  const PointCloud& out = h.outputs("out")[1].get<PointCloud>();
  EXPECT_EQ(out.size(), 1000u);
  EXPECT_TRUE(out.has_normals());
  const Record& s = h.outputs("stats")[1].get<Record>();
  EXPECT_EQ(std::get<int64_t>(s.values[s.column_index("dropped_non_finite")]), 1);
  EXPECT_EQ(h.info().decl.outputs()[0].contract.fields, std::vector<std::string>{"normals"});

  NodeHarness recompute("estimate_normals",
                        {{"recompute", true}, {"search", std::string("kdtree")}});
  ASSERT_TRUE(recompute.fire({{"in", given}}).ok());
  EXPECT_NE(recompute.outputs("out")[0].data, given.data);

  PointCloud all_nan;
  all_nan.points.assign(3, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  EXPECT_EQ(h.fire({{"in", cloud_packet(all_nan)}}).message(),
            "all 3 points have non-finite coordinates");
}

TEST(FeatureNodes, ScalerFitsOnTrainingOnly) {
  NodeHarness h("feature_scaler");
  std::vector<Packet> train, test;
  train.push_back(make_packet(make_vector({0, 10}), 1));
  train.push_back(make_packet(make_vector({2, 30}), 2));
  test.push_back(make_packet(make_vector({1000, 20}), 7));
  ASSERT_TRUE(h.fire_collected({{"train", train}, {"test", test}}).ok());
  ASSERT_EQ(h.outputs("train_scaled").size(), 2u);
  ASSERT_EQ(h.outputs("test_scaled").size(), 1u);
  EXPECT_EQ(h.outputs("train_scaled")[0].get<FeatureVector>().values, (std::vector<float>{-1, -1}));
  const Packet& t = h.outputs("test_scaled")[0];
  EXPECT_EQ(t.timestamp_ns, 7);
  EXPECT_EQ(t.get<FeatureVector>().values, (std::vector<float>{999, 0}));
  ASSERT_EQ(h.outputs("stats").size(), 2u);
  const Record& s = h.outputs("stats")[1].get<Record>();
  EXPECT_EQ(std::get<double>(s.values[1]), 20.0);
  EXPECT_EQ(std::get<double>(s.values[2]), 10.0);

  NodeHarness none("feature_scaler");
  EXPECT_EQ(none.fire_collected({{"train", {}}}).message(),
            "feature_scaler: no training vectors to fit the feature scaler on");
}

TEST(FeatureNodes, Shape2dWithAndWithoutAnchors) {
  Image m(200, 200, PixelFormat::kGray8);
  cv::Mat view(200, 200, CV_8UC1, m.data.data());
  cv::rectangle(view, cv::Point(40, 97), cv::Point(160, 103), cv::Scalar(255), cv::FILLED);
  NodeHarness plain("shape2d");
  ASSERT_TRUE(plain.fire({{"mask", make_packet(m, 0)}}).ok());
  const FeatureVector& f = plain.outputs("features")[0].get<FeatureVector>();
  EXPECT_EQ(f.descriptor, "shape2d");
  ASSERT_EQ(f.values.size(), 75u);
  EXPECT_FLOAT_EQ(f.values[26], 120.0f * 6.0f);  // area

  Record anchors;
  anchors.columns = std::make_shared<const std::vector<std::string>>(
      std::vector<std::string>{"tip_u", "tip_v", "hand_u", "hand_v"});
  anchors.values = {RecordValue(160.0), RecordValue(100.0), RecordValue(int64_t{40}),
                    RecordValue(100.0)};
  NodeHarness anchored("shape2d");
  ASSERT_TRUE(
      anchored.fire({{"mask", make_packet(m, 0)}, {"anchors", make_packet(anchors, 0)}}).ok());
  const FeatureVector& g = anchored.outputs("features")[0].get<FeatureVector>();
  EXPECT_NEAR(g.values[26], 90.0f * 6.0f, 1.0f);  // the bar upright, cropped to 0.75 d
  const Image& normalised = anchored.outputs("normalised")[0].get<Image>();
  EXPECT_GT(normalised.height, normalised.width / 2);

  anchors.columns = std::make_shared<const std::vector<std::string>>(
      std::vector<std::string>{"tip_u", "tip_v", "hand_u"});
  anchors.values.pop_back();
  EXPECT_EQ(
      anchored.fire({{"mask", make_packet(m, 1)}, {"anchors", make_packet(anchors, 1)}}).message(),
      "shape2d: anchors record has no column 'hand_v'");
  EXPECT_EQ(plain.fire({{"mask", make_packet(Image(10, 10, PixelFormat::kGray8), 1)}}).message(),
            "shape2d: mask has no foreground pixels (none >= 128)");
}

TEST(FeatureNodes, FeatureToRecordUsesTheNames) {
  NodeHarness h("feature_to_record");
  FeatureVector f = make_vector({0.1f, 2.0f});
  f.names = std::make_shared<const std::vector<std::string>>(std::vector<std::string>{"a", "b"});
  ASSERT_TRUE(h.fire({{"features", make_packet(f, 0)}}).ok());
  const Record& r = h.outputs("record")[0].get<Record>();
  EXPECT_EQ(*r.columns, (std::vector<std::string>{"descriptor", "a", "b"}));
  EXPECT_EQ(std::get<std::string>(r.values[0]), "test");
  EXPECT_EQ(std::get<double>(r.values[1]), 0.1);
  EXPECT_FALSE(h.fire({{"features", make_packet(make_vector({1.0f}), 1)}}).ok());
}

}  // namespace
}  // namespace affordflow

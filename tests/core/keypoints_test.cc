#include "core/keypoints.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"

namespace d3p {
namespace {

std::array<Keypoint2D, kNumKeypoints> RandomKeypoints(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1000), c(0.1, 1.0);
  std::array<Keypoint2D, kNumKeypoints> k;
  for (auto& kp : k) kp = {u(rng), u(rng), c(rng)};
  return k;
}

constexpr KeypointLayout kLayouts[] = {KeypointLayout::kCoco18, KeypointLayout::kBody25,
                                       KeypointLayout::kBody25B, KeypointLayout::kHalpe26,
                                       KeypointLayout::kCoco17};

bool HasOwnNeck(KeypointLayout l) {
  return l == KeypointLayout::kCoco18 || l == KeypointLayout::kBody25 ||
         l == KeypointLayout::kHalpe26;
}

TEST(Keypoints, EveryLayoutKeepsTheEighteenThroughAFileRoundTrip) {
  std::mt19937 rng(1);
  for (KeypointLayout layout : kLayouts) {
    SCOPED_TRACE(std::string(KeypointLayoutName(layout)));
    auto truth = RandomKeypoints(rng);
    if (!HasOwnNeck(layout))
      truth[1] = {(truth[2].x + truth[5].x) / 2, (truth[2].y + truth[5].y) / 2,
                  std::min(truth[2].confidence, truth[5].confidence)};
    OpenPoseFrame frame;
    frame.layout = layout;
    frame.people = {FromD3pKeypoints(truth, layout, 0),
                    FromD3pKeypoints(RandomKeypoints(rng), layout, 1)};
    const OpenPoseFrame back = ParseOpenPoseJson(SerializeOpenPoseJson(frame), "f.json", layout);
    ASSERT_EQ(back.people.size(), 2u);
    EXPECT_EQ(back.people[1].id, 1);
    const auto k = ToD3pKeypoints(back.people[0], layout);
    for (int i = 0; i < kNumKeypoints; ++i) {
      EXPECT_DOUBLE_EQ(k[i].x, truth[i].x) << KeypointNames()[i];
      EXPECT_DOUBLE_EQ(k[i].y, truth[i].y) << KeypointNames()[i];
      EXPECT_DOUBLE_EQ(k[i].confidence, truth[i].confidence) << KeypointNames()[i];
    }
  }
}

TEST(Keypoints, Body25MapsByName) {
  // BODY_25: 8 is MidHip, 9 RHip, 12 LHip, 15 REye, 18 LEar.
  PersonKeypoints p;
  for (int i = 0; i < 25; ++i) p.keypoints.push_back({static_cast<double>(i), 0, 1});
  const auto k = ToD3pKeypoints(p, KeypointLayout::kBody25);
  EXPECT_EQ(k[8].x, 9);    // right hip
  EXPECT_EQ(k[11].x, 12);  // left hip
  EXPECT_EQ(k[14].x, 15);  // right eye
  EXPECT_EQ(k[17].x, 18);  // left ear
  const auto written = FromD3pKeypoints(k, KeypointLayout::kBody25);
  EXPECT_DOUBLE_EQ(written.keypoints[8].x, (9 + 12) / 2.0);  // mid-hip from the hips
  EXPECT_EQ(written.keypoints[19].confidence, 0);            // toes unknown
}

TEST(Keypoints, Coco17OrderAndDerivedNeck) {
  // COCO-17: 0 nose, 1 left eye, 2 right eye, 5 left shoulder, 6 right shoulder, 16 right ankle.
  PersonKeypoints p;
  for (int i = 0; i < 17; ++i) p.keypoints.push_back({10.0 * i, 1.0, 1});
  p.keypoints[5].confidence = 0.5;
  const auto k = ToD3pKeypoints(p, KeypointLayout::kCoco17);
  EXPECT_EQ(k[15].x, 10);                  // left eye
  EXPECT_EQ(k[14].x, 20);                  // right eye
  EXPECT_EQ(k[2].x, 60);                   // right shoulder
  EXPECT_EQ(k[10].x, 160);                 // right ankle
  EXPECT_DOUBLE_EQ(k[1].x, 55);            // neck between the shoulders
  EXPECT_DOUBLE_EQ(k[1].confidence, 0.5);  // the weaker shoulder
  p.keypoints[6].confidence = 0;
  EXPECT_EQ(ToD3pKeypoints(p, KeypointLayout::kCoco17)[1].confidence, 0);  // unseen
}

TEST(Keypoints, HalpeUsesItsOwnNeck) {
  PersonKeypoints p;
  for (int i = 0; i < 26; ++i) p.keypoints.push_back({static_cast<double>(i), 0, 1});
  EXPECT_EQ(ToD3pKeypoints(p, KeypointLayout::kHalpe26)[1].x, 18);
}

TEST(Keypoints, LayoutIsTakenFromTheCount) {
  OpenPoseFrame frame;
  frame.layout = KeypointLayout::kHalpe26;
  frame.people = {FromD3pKeypoints({}, KeypointLayout::kHalpe26)};
  EXPECT_EQ(ParseOpenPoseJson(SerializeOpenPoseJson(frame), "f").layout, KeypointLayout::kHalpe26);
  EXPECT_EQ(ParseOpenPoseJson("{\"people\": []}", "f").people.size(), 0u);
}

TEST(Keypoints, CocoDatasetAndResultsFiles) {
  std::mt19937 rng(2);
  CocoImageKeypoints image;
  image.image_id = 42;
  image.file_name = "000042.jpg";
  image.width = 640;
  image.height = 480;
  auto truth = RandomKeypoints(rng);
  truth[3].confidence = 0;
  image.people = {FromD3pKeypoints(truth, KeypointLayout::kCoco17)};
  const auto back = ParseCocoKeypointsJson(SerializeCocoKeypointsJson({image}), "coco.json");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].file_name, "000042.jpg");
  EXPECT_EQ(back[0].width, 640);
  ASSERT_EQ(back[0].people.size(), 1u);
  const auto k = ToD3pKeypoints(back[0].people[0], KeypointLayout::kCoco17);
  EXPECT_DOUBLE_EQ(k[0].x, truth[0].x);
  EXPECT_EQ(k[3].confidence, 0);  // v = 0
  EXPECT_GT(k[4].confidence, 0);
  // A results list: visibility read with the detection's score.
  std::string results = "[{\"image_id\": 7, \"category_id\": 1, \"score\": 0.8, \"keypoints\": [";
  for (int i = 0; i < 17; ++i) results += std::string(i ? "," : "") + "1,2," + (i == 4 ? "0" : "1");
  results += "]}]";
  const auto r = ParseCocoKeypointsJson(results, "results.json");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].image_id, 7);
  EXPECT_DOUBLE_EQ(r[0].people[0].keypoints[0].confidence, 0.8);
  EXPECT_EQ(r[0].people[0].keypoints[4].confidence, 0);
}

TEST(Keypoints, ConversionChecksTheCount) {
  PersonKeypoints p;
  p.keypoints.resize(10);
  EXPECT_THROW(ToD3pKeypoints(p, KeypointLayout::kCoco18), Error);
}

}  // namespace
}  // namespace d3p

#include "body/bvh.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/error.h"
#include "tests/test_support.h"

namespace d3p {
namespace {
namespace fs = std::filesystem;

constexpr const char* kTwoJoints = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
1 2 3 0 0 0 0 0 0
0 0 0 90 0 0 0 0 90
)";

TEST(Bvh, ParsesHierarchyAndMotion) {
  const BvhMotion m = ParseBvh(kTwoJoints, "two.bvh");
  ASSERT_EQ(m.joints.size(), 3u);
  EXPECT_EQ(m.joints[1].name, "Spine");
  EXPECT_EQ(m.joints[1].parent, 0);
  EXPECT_TRUE(m.joints[2].end_site);
  EXPECT_EQ(m.joints[2].name, "Spine_end");
  EXPECT_EQ(m.num_channels, 9);
  EXPECT_EQ(m.joints[1].first_channel, 6);
  EXPECT_EQ(m.num_frames(), 2);
  EXPECT_DOUBLE_EQ(m.frame_time, 0.5);
  EXPECT_EQ(m.FindJoint("Spine"), 1);
  EXPECT_EQ(m.FindJoint("Head"), -1);
}

TEST(Bvh, ForwardKinematicsKnownAnswer) {
  const BvhMotion m = ParseBvh(kTwoJoints, "two.bvh");
  std::vector<Eigen::Isometry3d> world;
  m.ForwardKinematics(0, &world);
  EXPECT_LT((world[0].translation() - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_LT((world[2].translation() - Eigen::Vector3d(1, 17, 3)).norm(), 1e-12);
  // Frame 1: the root turns 90° about z, so the spine (0, 10, 0) points along −x;
  // the spine's own 90° about y does not move its end site on the y axis.
  m.ForwardKinematics(1, &world);
  EXPECT_LT((world[1].translation() - Eigen::Vector3d(-10, 0, 0)).norm(), 1e-12);
  EXPECT_LT((world[2].translation() - Eigen::Vector3d(-15, 0, 0)).norm(), 1e-12);
}

TEST(Bvh, RotationChannelsComposeInFileOrder) {
  // Zrotation then Xrotation (intrinsic): R = Rz(90) · Rx(90) maps y to z... check on the end site.
  const std::string text = R"(HIERARCHY
ROOT A
{
  OFFSET 0 0 0
  CHANNELS 3 Zrotation Xrotation Yrotation
  End Site
  {
    OFFSET 0 1 0
  }
}
MOTION
Frames: 1
Frame Time: 1
90 90 0
)";
  const BvhMotion m = ParseBvh(text, "a.bvh");
  std::vector<Eigen::Isometry3d> world;
  m.ForwardKinematics(0, &world);
  // Rx(90)·(0,1,0) = (0,0,1); Rz(90)·(0,0,1) = (0,0,1).
  EXPECT_LT((world[1].translation() - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);
}

TEST(Bvh, ReadsTheSharedCmuClipsWithRigidBones) {
  const auto data = test::DataDir();
  if (!data || !fs::exists(*data / "cmu_mocap/clips.csv"))
    GTEST_SKIP() << "shared CMU clips absent";
  std::ifstream csv(*data / "cmu_mocap/clips.csv");
  std::string line;
  std::getline(csv, line);  // header
  int checked = 0;
  while (std::getline(csv, line)) {
    // file, subject, trial, description, category, frames, frame_time, joints, root, bytes
    const std::string file = line.substr(0, line.find(','));
    // The description may hold commas; the five fields after it do not.
    std::vector<std::string> fields;
    std::stringstream split(line);
    for (std::string field; std::getline(split, field, ',');) fields.push_back(field);
    ASSERT_GE(fields.size(), 10u) << line;
    const std::vector<std::string> tail(fields.end() - 5, fields.end());
    if (!fs::exists(*data / "cmu_mocap" / file)) continue;
    const BvhMotion m = ReadBvh(*data / "cmu_mocap" / file);
    SCOPED_TRACE(file);
    EXPECT_EQ(m.num_frames(), std::stoi(tail[0]));
    EXPECT_NEAR(m.frame_time, std::stod(tail[1]), 1e-6);
    int named = 0;
    for (const BvhJoint& j : m.joints) named += !j.end_site;
    EXPECT_EQ(named, std::stoi(tail[2]));
    EXPECT_EQ(m.joints[m.FindJoint(tail[3])].name, tail[3]);
    // Rotations keep bones rigid: every joint stays at its offset's distance from its parent.
    std::vector<Eigen::Isometry3d> world;
    for (int f = 0; f < m.num_frames(); f += std::max(1, m.num_frames() / 7)) {
      m.ForwardKinematics(f, &world);
      for (size_t i = 1; i < m.joints.size(); ++i) {
        const BvhJoint& j = m.joints[i];
        if (!j.channels.empty() && j.channels.size() != 3) continue;  // translating joints
        const double length = (world[i].translation() - world[j.parent].translation()).norm();
        ASSERT_NEAR(length, j.offset.norm(), 1e-9 * std::max(1.0, j.offset.norm()))
            << j.name << " frame " << f;
      }
    }
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(Bvh, BadInputNamesLineAndValue) {
  const std::string good = kTwoJoints;
  struct Case {
    std::string text;
    std::string expected;
  };
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  const std::vector<Case> cases = {
      {good.substr(0, good.size() - 10), "unexpected end of file"},
      {replace("OFFSET 0 10 0", "OFFSET 0 ten 0"), "ten"},
      {replace("Zrotation Xrotation Yrotation\n", "Zrotation Xrotation Wrotation\n"), "Wrotation"},
      {replace("Frame Time: 0.5", "Frame Time: -1"), "Frame Time must lie in [0.0001, 10] seconds"},
      {replace("Frames: 2", "Frames: 3"), "unexpected end of file"},
      {replace("1 2 3", "1 nan 3"), "nan"},
      {good + "7\n", "more values"},
      {replace("CHANNELS 3", "CHANNELS 9"), "0 to 6 channels"},
      {replace("Frames: 2", "Frames: 3976854140916829752"),
       "frame count out of range"},  // found by fuzz.bvh
      {"", "unexpected end of file"},
  };
  for (const Case& c : cases) {
    try {
      ParseBvh(c.text, "clip.bvh");
      ADD_FAILURE() << "accepted: " << c.expected;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("clip.bvh"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("line"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace d3p

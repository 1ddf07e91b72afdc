// The asynchronous writer against writing in line: the same files, every set
// written, errors surface to the caller, and the buffers come back for reuse.

#include "iuv_render/label_writer.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "core/file_io.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

// A small hand-made label set: a random mask with depth on it.
std::unique_ptr<LabelSet> RandomSet(unsigned seed) {
  auto set = std::make_unique<LabelSet>();
  std::mt19937 rng(seed);
  set->images.mask.create(24, 32, CV_8U);
  for (int i = 0; i < 24 * 32; ++i) set->images.mask.data[i] = rng() % 2 ? 255 : 0;
  set->images.mask.convertTo(set->images.depth, CV_32F, 1.0 / 255.0 * 2.5);
  for (int k = 0; k < kNumKeypoints; ++k) {
    set->keypoints.pixel[k] = Eigen::Vector2d(rng() % 32, rng() % 24);
    set->keypoints.depth_m[k] = 2.5;
    set->keypoints.in_image[k] = set->keypoints.visible[k] = true;
    set->keypoints_world[k] = Eigen::Vector3d(0.1 * k, 0, 1);
  }
  return set;
}

LabelWriteJob Job(const std::filesystem::path& dir, int frame) {
  LabelWriteJob job;
  job.dir = dir;
  job.stem = job.frame = std::to_string(frame);
  job.camera.name = "cam";
  job.camera.width = 32;
  job.camera.height = 24;
  job.options.kinds = kLabelMask | kLabelDepth;
  return job;
}

TEST(AsyncLabelWriter, WritesWhatInLineWritingWrites) {
  test::ScratchDir dir;
  {
    AsyncLabelWriter inline_writer(0);
    for (int f = 0; f < 6; ++f) inline_writer.Write(RandomSet(f), Job(dir / "inline", f));
    inline_writer.Finish();
  }
  AsyncLabelWriter writer(3, 2);
  EXPECT_EQ(writer.threads(), 3);
  for (int f = 0; f < 6; ++f) {
    std::unique_ptr<LabelSet> set = writer.FreeSet();
    *set = std::move(*RandomSet(f));
    writer.Write(std::move(set), Job(dir / "async", f));
  }
  writer.Finish();
  for (int f = 0; f < 6; ++f) {
    for (const char* suffix : {"_mask.png", "_depth.npy", "_labels.json"}) {
      const std::string name = std::to_string(f) + suffix;
      ASSERT_TRUE(std::filesystem::exists(dir / "async" / name)) << name;
      EXPECT_EQ(ReadTextFile(dir / "async" / name), ReadTextFile(dir / "inline" / name)) << name;
    }
  }
  // Written sets come back to be filled again.
  EXPECT_NE(writer.FreeSet()->images.mask.data, nullptr);
}

TEST(AsyncLabelWriter, AFailedWriteReachesTheCaller) {
  test::ScratchDir dir;
  WriteFileAtomic(dir / "blocker", "a file where a folder should be\n");
  AsyncLabelWriter writer(2);
  writer.Write(RandomSet(1), Job(dir / "ok", 1));
  writer.Write(RandomSet(2), Job(dir / "blocker" / "sub", 2));
  try {
    writer.Finish();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("blocker"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "ok" / "1_labels.json"));
  EXPECT_THROW(writer.Write(RandomSet(3), Job(dir / "ok", 3)), Error);
}

}  // namespace
}  // namespace d3p

// Resume, verified completion, the folder lock and kill -9 against d3p render
// (docs/resume.md): every rerun must leave what a clean run leaves.

#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <thread>

#include "core/file_io.h"
#include "tests/test_support.h"

namespace d3p {
namespace {
namespace fs = std::filesystem;
using test::Contains;
using test::RunD3p;

// Every file under `root` (relative path -> bytes), the lock file aside.
std::map<std::string, std::string> FolderContents(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file() || e.path().filename() == ".d3p-lock") continue;
    files[fs::relative(e.path(), root).string()] = ReadTextFile(e.path());
  }
  return files;
}

// Names of the files that differ between two folders (missing on either side included).
std::vector<std::string> Differences(const std::map<std::string, std::string>& a,
                                     const std::map<std::string, std::string>& b) {
  std::vector<std::string> names;
  for (const auto& [name, bytes] : a) {
    const auto it = b.find(name);
    if (it == b.end() || it->second != bytes) names.push_back(name);
  }
  for (const auto& [name, bytes] : b) {
    if (!a.count(name)) names.push_back(name + " (extra)");
  }
  return names;
}

class Resume : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto data = test::DataDir();
    if (!data || !fs::exists(*data / "cmu_mocap/cmu_mb_skeleton/02_01.bvh")) {
      GTEST_SKIP() << "shared CMU clips absent";
    }
    cameras_ = (fs::path(D3P_SOURCE_DIR) / "data/demo/studio_cameras.json").string();
    const auto poses =
        RunD3p("body retarget '" + (*data / "cmu_mocap/cmu_mb_skeleton/02_01.bvh").string() +
                   "' --step 20 --max-frames 6 -o poses.jsonl -q",
               dir_.path());
    ASSERT_EQ(poses.exit_code, 0) << poses.output;
  }
  std::string Render(const std::string& out, const std::string& more) const {
    return "render --cameras '" + cameras_ + "' --poses poses.jsonl --out " + out + " " + more;
  }

  test::ScratchDir dir_;
  std::string cameras_;
};

TEST_F(Resume, OtherSizeLabelsOrPosesRedoWhatTheyChangeAndTheConfigFollows) {
  ASSERT_EQ(RunD3p(Render("o", "--size 64x48 --labels mask -q"), dir_.path()).exit_code, 0);
  const auto bigger = RunD3p(Render("o", "--size 128x96 --labels mask,depth"), dir_.path());
  ASSERT_EQ(bigger.exit_code, 0) << bigger.output;
  EXPECT_TRUE(Contains(bigger.output, "rendered 24 label sets")) << bigger.output;
  EXPECT_TRUE(Contains(bigger.output, "options.size: \"64x48\" -> \"128x96\"")) << bigger.output;
  EXPECT_TRUE(Contains(bigger.output, "24 made again: made with other options or inputs"));
  for (const char* cam : {"cam0", "cam1", "cam2", "cam3"}) {
    const cv::Mat mask =
        cv::imread((dir_ / "o" / cam / "000001_mask.png").string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(mask.size(), cv::Size(128, 96)) << cam;
    EXPECT_TRUE(fs::exists(dir_ / "o" / cam / "000101_depth.npy")) << cam;
  }
  const auto config = nlohmann::json::parse(ReadTextFile(dir_ / "o" / "d3p-config.json"));
  EXPECT_EQ(config["size"], "128x96");
  EXPECT_EQ(config["labels"], "mask,depth");
  EXPECT_EQ(config["d3p_state"], "complete");

  const auto same = RunD3p(Render("o", "--size 128x96 --labels mask,depth"), dir_.path());
  EXPECT_TRUE(Contains(same.output, "rendered 0 label sets")) << same.output;
  EXPECT_TRUE(Contains(same.output, "24 already complete")) << same.output;
  // The same options written otherwise, or ones that change no byte of these kinds, keep them.
  const auto spelled =
      RunD3p(Render("o",
                    "--size 128x96 --labels depth,mask --sigma 5 --seed 7 --iuv-order "
                    "detectron --oversample 2 --light-jitter 0.0 --writers 0"),
             dir_.path());
  EXPECT_TRUE(Contains(spelled.output, "rendered 0 label sets")) << spelled.output;

  // One pose changed, its frame id kept: that frame's four sets only.
  std::string poses = ReadTextFile(dir_ / "poses.jsonl");
  const size_t second_line = poses.find('\n') + 1;
  const size_t number = poses.find("[", second_line) + 1;
  poses.insert(number, "0.25, ");
  poses.erase(poses.find(',', number + 6),
              poses.find(',', poses.find(',', number + 6) + 1) - poses.find(',', number + 6));
  WriteFileAtomic(dir_ / "poses.jsonl", poses);
  const auto moved = RunD3p(Render("o", "--size 128x96 --labels mask,depth"), dir_.path());
  ASSERT_EQ(moved.exit_code, 0) << moved.output;
  EXPECT_TRUE(Contains(moved.output, "rendered 4 label sets")) << moved.output;
  EXPECT_TRUE(Contains(moved.output, "4 made again: its own inputs changed")) << moved.output;

  // Dropping a kind removes its files: the folder holds what the config says.
  ASSERT_EQ(RunD3p(Render("o", "--size 128x96 --labels mask -q"), dir_.path()).exit_code, 0);
  int depth_files = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "o"))
    depth_files += e.path().string().ends_with("_depth.npy");
  EXPECT_EQ(depth_files, 0);
}

TEST_F(Resume, MissingOrCutFilesAreMadeAgainToTheSameBytes) {
  const std::string options = "--size 96x72 --labels mask,rgb,depth -q";
  ASSERT_EQ(RunD3p(Render("o", options), dir_.path()).exit_code, 0);
  const auto reference = FolderContents(dir_ / "o");
  fs::remove(dir_ / "o/cam1/000021_rgb.png");
  fs::resize_file(dir_ / "o/cam2/000041_mask.png", 100);
  fs::resize_file(dir_ / "o/cam3/000061_labels.json", 50);
  // Same size, one byte changed: only the checksum sees it.
  std::string depth = ReadTextFile(dir_ / "o/cam0/000081_depth.npy");
  depth[depth.size() / 2] ^= 1;
  WriteFileAtomic(dir_ / "o/cam0/000081_depth.npy", depth);
  const auto again = RunD3p(Render("o", options), dir_.path());
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_TRUE(Contains(again.output, "rendered 4 label sets")) << again.output;
  EXPECT_TRUE(Contains(again.output, "1 made again: a file is missing")) << again.output;
  EXPECT_TRUE(Contains(again.output, "3 made again: a file is damaged")) << again.output;
  const std::vector<std::string> different = Differences(reference, FolderContents(dir_ / "o"));
  EXPECT_TRUE(different.empty()) << different.size() << " files differ, first " << different[0];
  // --verify sizes trusts a file of the right size.
  WriteFileAtomic(dir_ / "o/cam0/000081_depth.npy", depth);
  const auto sizes =
      RunD3p(Render("o", "--size 96x72 --labels mask,rgb,depth --verify sizes"), dir_.path());
  EXPECT_TRUE(Contains(sizes.output, "rendered 0 label sets")) << sizes.output;
}

TEST_F(Resume, ASecondRunIntoTheSameFolderIsRefusedAndTheFirstStaysWhole) {
  test::BackgroundD3p first(Render("o", "--size 512x384 --labels all --writers 1 -q"), dir_.path());
  // Wait until the first run holds the folder.
  const fs::path lock = dir_ / "o" / ".d3p-lock";
  for (int i = 0; i < 600; ++i) {
    if (fs::exists(lock) && Contains(ReadTextFile(lock), "pid " + std::to_string(first.pid())))
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto second = RunD3p(Render("o", "--size 256x192 --labels mask"), dir_.path());
  EXPECT_EQ(second.exit_code, 1) << second.output;
  EXPECT_TRUE(Contains(second.output, "another run is writing into this folder")) << second.output;
  EXPECT_TRUE(Contains(second.output, "pid " + std::to_string(first.pid()))) << second.output;
  EXPECT_TRUE(Contains(second.output, "d3p render")) << second.output;
  ASSERT_EQ(first.Wait(), 0);
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "o")) {
    if (!e.path().string().ends_with("_labels.json")) continue;
    const auto record = nlohmann::json::parse(ReadTextFile(e.path()));
    EXPECT_EQ(record["image_size"], nlohmann::json({512, 384})) << e.path();
    const std::string mask =
        e.path().string().substr(0, e.path().string().size() - 11) + "mask.png";
    EXPECT_EQ(cv::imread(mask, cv::IMREAD_UNCHANGED).size(), cv::Size(512, 384)) << mask;
  }
}

TEST_F(Resume, RunsKilledAtRandomPointsResumeToTheBytesOfACleanRun) {
  const std::string options = "--size 160x120 --labels all --writers 2 -q";
  fs::create_directories(dir_ / "reference");
  fs::copy_file(dir_ / "poses.jsonl", dir_ / "reference" / "poses.jsonl");
  ASSERT_EQ(RunD3p(Render("o", options), dir_ / "reference").exit_code, 0);
  const auto reference = FolderContents(dir_ / "reference" / "o");
  // How long a clean run takes now: the shorter of two (the first may have met a busy machine).
  double clean_s = 1e9;
  for (int i = 0; i < 2; ++i) {
    const auto start = std::chrono::steady_clock::now();
    ASSERT_EQ(RunD3p(Render("timing" + std::to_string(i), options), dir_ / "reference").exit_code,
              0);
    clean_s = std::min(
        clean_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  ASSERT_GT(reference.size(), 24u * 10);

  constexpr unsigned kSeed = 2112;
  std::mt19937 rng(kSeed);
  // First kills are drawn up to 90% of a clean run (a first run that ends before its moment, the
  // machine being faster now, narrows that window); second kills, into a resumed run with less
  // to do, within half of it.
  double window_s = 0.9 * clean_s;
  int killed = 0, attempts = 0;
  for (int iteration = 0; iteration < 20; ++iteration) {
    SCOPED_TRACE("seed " + std::to_string(kSeed) + ", iteration " + std::to_string(iteration));
    const fs::path work = dir_ / ("run" + std::to_string(iteration));
    fs::create_directories(work);
    fs::copy_file(dir_ / "poses.jsonl", work / "poses.jsonl");
    // One or two runs killed at random moments, then one left to finish.
    const int kills = 1 + iteration % 2;
    for (int k = 0; k < kills; ++k, ++attempts) {
      const double moment_s =
          std::uniform_real_distribution<double>(0.0, k == 0 ? window_s : 0.5 * window_s)(rng);
      test::BackgroundD3p run(Render("o", options), work);
      const auto start = std::chrono::steady_clock::now();
      bool ended = false;
      for (double elapsed = 0; elapsed < moment_s && !ended;
           elapsed =
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()) {
        ended = run.Ended();
        if (ended && k == 0) window_s = std::max(0.05, 0.8 * elapsed);
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      if (ended) continue;
      run.Kill(SIGKILL);
      killed += run.Wait() == 128 + SIGKILL;
    }
    const auto finish = RunD3p(Render("o", options), work);
    ASSERT_EQ(finish.exit_code, 0) << finish.output;
    const auto contents = FolderContents(work / "o");
    const std::vector<std::string> different = Differences(reference, contents);
    EXPECT_TRUE(different.empty())
        << different.size() << " files differ, first " << different[0] << "; " << finish.output;
    if (!different.empty()) break;
    fs::remove_all(work);
  }
  RecordProperty("kills_inside_a_run", std::to_string(killed) + " of " + std::to_string(attempts));
  // Most of the 30 kills must land inside a run, or the loop proves little.
  EXPECT_GE(killed, 20) << "of " << attempts << " kills, " << killed
                        << " landed inside a run (clean run " << clean_s << " s)";
}

}  // namespace
}  // namespace d3p

#include "core/npy.h"

#include <gtest/gtest.h>

#include <cstring>

#include "core/error.h"
#include "core/file_io.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

TEST(Npy, HeaderFollowsTheFormatAndDataRoundTrips) {
  cv::Mat a(3, 5, CV_32FC(7));
  cv::randu(a, -1, 1);
  const std::string bytes = NpyBytes(a);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  EXPECT_NE(bytes.find("'descr': '<f4', 'fortran_order': False, 'shape': (3, 5, 7), }"),
            std::string::npos);
  EXPECT_EQ((bytes.size() - 3 * 5 * 7 * 4) % 64, 0u);  // header padded to 64 bytes
  const cv::Mat back = ParseNpy(bytes, "a.npy");
  ASSERT_EQ(back.type(), a.type());
  EXPECT_EQ(cv::norm(back.reshape(1), a.reshape(1), cv::NORM_INF), 0.0);
  cv::Mat h;
  a.convertTo(h, CV_16F);
  EXPECT_NE(NpyBytes(h).find("'<f2'"), std::string::npos);
  const cv::Mat ints = (cv::Mat_<int>(2, 2) << 1, -2, 3, 4);
  EXPECT_NE(NpyBytes(ints).find("'<i4', 'fortran_order': False, 'shape': (2, 2)"),
            std::string::npos);
  EXPECT_THROW(ParseNpy(bytes.substr(0, bytes.size() - 3), "cut.npy"), Error);
}

TEST(Npy, RowByRowWritingGivesTheSameFile) {
  // 1.4 MB: more than one write chunk.
  cv::Mat a(300, 300, CV_32FC(4));
  cv::randu(a, -1, 1);
  test::ScratchDir dir;
  WriteNpyByRows(dir / "rows.npy", CV_32F, a.rows, a.cols, 4,
                 [&](int y, void* row) { std::memcpy(row, a.ptr(y), a.cols * a.elemSize()); });
  EXPECT_EQ(ReadTextFile(dir / "rows.npy"), NpyBytes(a));
  // A failing row leaves the old file and no temporary behind.
  EXPECT_THROW(WriteNpyByRows(dir / "rows.npy", CV_32F, a.rows, a.cols, 4,
                              [&](int y, void*) {
                                if (y == 200) throw Error("row 200");
                              }),
               Error);
  EXPECT_EQ(ReadTextFile(dir / "rows.npy"), NpyBytes(a));
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);
}

TEST(Npy, NumpyReadsWhatWeWrite) {
  if (!test::HaveProgram("/usr/bin/python3") ||
      test::RunShell("/usr/bin/python3 -c 'import numpy'").exit_code != 0) {
    GTEST_SKIP() << "/usr/bin/python3 with numpy absent";
  }
  test::ScratchDir dir;
  cv::Mat a(4, 6, CV_32FC3);
  for (int i = 0; i < 4 * 6 * 3; ++i) reinterpret_cast<float*>(a.data)[i] = 0.5f * i;
  WriteNpy(dir / "a.npy", a);
  const auto r = test::RunShell("/usr/bin/python3 -c \"import numpy as np; a = np.load('" +
                                (dir / "a.npy").string() +
                                "'); print(a.shape, a.dtype, a[1, 2, 1], a.sum())\"");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // a[1, 2, 1] is element (1·6 + 2)·3 + 1 = 25 → 12.5; the sum is 0.5 · Σ 0..71 = 1278.
  EXPECT_NE(r.output.find("(4, 6, 3) float32 12.5 1278.0"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace d3p

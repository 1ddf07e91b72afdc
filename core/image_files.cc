#include "core/image_files.h"

#include <opencv2/imgcodecs.hpp>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"

namespace d3p {

FileDigest WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png)) throw Error(path.string() + ": PNG encoding failed");
  return WriteFileAtomic(path,
                         std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace d3p

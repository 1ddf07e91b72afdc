#include "core/npy.h"

#include <algorithm>
#include <cstring>
#include <regex>

#include "core/error.h"
#include "core/file_io.h"

namespace d3p {
namespace {

const char* Descr(int depth) {
  switch (depth) {
    case CV_8U:
      return "|u1";
    case CV_32S:
      return "<i4";
    case CV_16F:
      return "<f2";
    case CV_32F:
      return "<f4";
    case CV_64F:
      return "<f8";
    default:
      return nullptr;
  }
}

// Magic, version, header length and header of a C-order array.
std::string NpyHeader(int depth, int rows, int cols, int channels) {
  const char* descr = Descr(depth);
  if (!descr) throw Error("npy: unsupported matrix depth " + std::to_string(depth));
  std::string shape = "(" + std::to_string(rows) + ", " + std::to_string(cols) +
                      (channels > 1 ? ", " + std::to_string(channels) : "") + ")";
  std::string header =
      "{'descr': '" + std::string(descr) + "', 'fortran_order': False, 'shape': " + shape + ", }";
  // Magic (6) + version (2) + length (2) + header + '\n', padded to 64 bytes.
  while ((10 + header.size() + 1) % 64 != 0) header.push_back(' ');
  header.push_back('\n');
  std::string out("\x93NUMPY\x01\x00", 8);
  const std::uint16_t length = static_cast<std::uint16_t>(header.size());
  out.append(reinterpret_cast<const char*>(&length), 2);
  out += header;
  return out;
}

}  // namespace

std::string NpyBytes(const cv::Mat& array) {
  const cv::Mat a = array.isContinuous() ? array : array.clone();
  std::string out = NpyHeader(a.depth(), a.rows, a.cols, a.channels());
  out.append(reinterpret_cast<const char*>(a.data), a.total() * a.elemSize());
  return out;
}

FileDigest WriteNpy(const std::filesystem::path& path, const cv::Mat& array) {
  return WriteFileAtomic(path, NpyBytes(array));
}

FileDigest WriteNpyByRows(const std::filesystem::path& path, int depth, int rows, int cols,
                          int channels, const std::function<void(int y, void* row)>& fill_row) {
  AtomicFileWriter writer(path);
  writer.Write(NpyHeader(depth, rows, cols, channels));
  const size_t row_bytes = static_cast<size_t>(cols) * channels * CV_ELEM_SIZE1(depth);
  // A few rows per write call keep the system calls few and the buffer small.
  const int rows_per_write =
      std::max<int>(1, static_cast<int>((1u << 20) / std::max<size_t>(row_bytes, 1)));
  std::string buffer;
  for (int y0 = 0; y0 < rows; y0 += rows_per_write) {
    const int n = std::min(rows_per_write, rows - y0);
    buffer.assign(row_bytes * n, '\0');
    for (int i = 0; i < n; ++i) fill_row(y0 + i, buffer.data() + row_bytes * i);
    writer.Write(buffer);
  }
  return writer.Commit();
}

cv::Mat ParseNpy(std::string_view bytes, std::string_view source) {
  if (bytes.size() < 10 || bytes.substr(0, 6) != "\x93NUMPY")
    ThrowInputError(source, "magic", "not a .npy file");
  std::uint16_t length;
  std::memcpy(&length, bytes.data() + 8, 2);
  if (10u + length > bytes.size()) ThrowInputError(source, "header", "truncated");
  const std::string header(bytes.substr(10, length));
  std::smatch m;
  if (!std::regex_search(header, m,
                         std::regex("'descr': '([<|>][a-z][0-9])'.*'shape': \\(([0-9, ]*)\\)"))) {
    ThrowInputError(source, "header", "unrecognised", header);
  }
  const std::string descr = m[1];
  int depth = -1;
  for (int d : {CV_8U, CV_32S, CV_16F, CV_32F, CV_64F}) {
    if (descr == Descr(d)) depth = d;
  }
  if (depth < 0) ThrowInputError(source, "descr", "unsupported dtype", descr);
  std::vector<int> dims;
  const std::string shape = m[2];
  const std::regex number("[0-9]+");
  for (std::sregex_iterator it(shape.begin(), shape.end(), number), end; it != end; ++it)
    dims.push_back(std::stoi(it->str()));
  if (dims.size() < 2 || dims.size() > 3)
    ThrowInputError(source, "shape", "expected 2 or 3 dimensions", shape);
  const int channels = dims.size() == 3 ? dims[2] : 1;
  cv::Mat out(dims[0], dims[1], CV_MAKETYPE(depth, channels));
  const size_t n = out.total() * out.elemSize();
  if (bytes.size() != 10u + length + n)
    ThrowInputError(source, "data", "size does not match the shape");
  std::memcpy(out.data, bytes.data() + 10 + length, n);
  return out;
}

}  // namespace d3p

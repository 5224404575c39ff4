// Writers (OBJ, binary PLY, .seg), the .seg reader and the atomic file write.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "icutter/io.h"
#include "icutter/status.h"

namespace icutter {
namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// Writers refuse meshes that would make a file nobody can read back.
void check_writable_mesh(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (!V.row(i).allFinite())
      throw Error(Status::NonFiniteVertex, "vertex " + std::to_string(i) + " has a non-finite coordinate");
  for (Eigen::Index t = 0; t < F.rows(); ++t)
    for (int k = 0; k < 3; ++k)
      if (F(t, k) < 0 || F(t, k) >= V.rows())
        throw Error(Status::IndexOutOfRange, "triangle " + std::to_string(t) + " refers to vertex " +
                                                 std::to_string(F(t, k)) + " but the mesh has " +
                                                 std::to_string(V.rows()) + " vertices");
}

void append_double(std::string& out, double value) {
  // Shortest text that reads back to the same double (full precision, like %.17g but shorter).
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

void append_int(std::string& out, long long value) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

template <typename T>
void append_little_endian(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
  out.append(bytes, sizeof(T));
}

std::string read_whole_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(Status::FileNotFound, "cannot open " + path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(Status::FileNotFound, "cannot open " + path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

void write_file_atomic(const std::string& path, const std::string& contents) {
  namespace fs = std::filesystem;
  static thread_local std::mt19937_64 random(std::random_device{}());
  const fs::path target(path);
  if (target.filename().empty()) throw Error(Status::IoError, "cannot write " + path + ": not a file name");
  // A hidden name beside the target with a random part, created exclusively and never
  // through a symlink: another name is tried when one exists (appended piece by piece: GCC
  // 12 gives a false -Wrestrict on the chained operator+).
  const int flags = O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC;
  fs::path temp;
  int fd = -1;
  for (int attempt = 0; attempt < 16 && fd < 0; ++attempt) {
    std::string name = ".";
    name += target.filename().string();
    name += ".tmp.";
    name += std::to_string(::getpid());
    name += '.';
    name += std::to_string(random());
    temp = target.parent_path() / name;
    fd = ::open(temp.c_str(), flags, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  auto fail = [&](const char* what, int error) {
    std::remove(temp.c_str());
    throw Error(Status::IoError, "cannot write " + path + ": " + what + " (" + std::strerror(error) + ")");
  };
  if (fd < 0) throw Error(Status::IoError, "cannot write " + path + ": " + std::strerror(errno));
  std::FILE* file = ::fdopen(fd, "wb");
  if (!file) {
    const int error = errno;
    ::close(fd);
    fail("cannot open the temporary file", error);
  }
  const bool written = std::fwrite(contents.data(), 1, contents.size(), file) == contents.size();
  int error = errno;
  const bool flushed = written && std::fflush(file) == 0 && ::fsync(::fileno(file)) == 0;
  if (written && !flushed) error = errno;
  if (std::fclose(file) != 0 && written && flushed) fail("close failed", errno);
  if (!written) fail("write failed", error);
  if (!flushed) fail("flush failed", error);
  if (std::rename(temp.c_str(), target.c_str()) != 0) fail("rename failed", errno);
}

namespace {

std::string obj_bytes(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  check_writable_mesh(V, F);
  std::string out;
  out.reserve(static_cast<std::size_t>(V.rows()) * 64 + static_cast<std::size_t>(F.rows()) * 24 + 64);
  out += "# written by icutter\n";
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    out += "v ";
    append_double(out, V(i, 0));
    out += ' ';
    append_double(out, V(i, 1));
    out += ' ';
    append_double(out, V(i, 2));
    out += '\n';
  }
  for (Eigen::Index t = 0; t < F.rows(); ++t) {
    out += "f ";
    append_int(out, F(t, 0) + 1LL);
    out += ' ';
    append_int(out, F(t, 1) + 1LL);
    out += ' ';
    append_int(out, F(t, 2) + 1LL);
    out += '\n';
  }
  return out;
}

std::string ply_bytes(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  check_writable_mesh(V, F);
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment written by icutter\nelement vertex " +
                    std::to_string(V.rows()) +
                    "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
                    std::to_string(F.rows()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + static_cast<std::size_t>(V.rows()) * 24 + static_cast<std::size_t>(F.rows()) * 13);
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) append_little_endian<double>(out, V(i, k));
  for (Eigen::Index t = 0; t < F.rows(); ++t) {
    out += static_cast<char>(3);
    for (int k = 0; k < 3; ++k) append_little_endian<std::int32_t>(out, F(t, k));
  }
  return out;
}

}  // namespace

std::string mesh_file_bytes(const std::string& format, const RowMatrixX3d& V, const RowMatrixX3i& F) {
  std::string f = format;
  if (!f.empty() && f.front() == '.') f.erase(f.begin());
  for (char& c : f) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (f == "obj") return obj_bytes(V, F);
  if (f == "ply") return ply_bytes(V, F);
  throw Error(Status::UnsupportedFormat,
              "cannot write '" + (f.empty() ? std::string("no extension") : "." + f) + "' meshes: use .obj or .ply");
}

void write_obj(const std::string& path, const RowMatrixX3d& V, const RowMatrixX3i& F) {
  write_file_atomic(path, obj_bytes(V, F));
}

void write_ply(const std::string& path, const RowMatrixX3d& V, const RowMatrixX3i& F) {
  write_file_atomic(path, ply_bytes(V, F));
}

void write_mesh(const std::string& path, const RowMatrixX3d& V, const RowMatrixX3i& F) {
  const std::string bytes = mesh_file_bytes(lower_extension(path), V, F);
  write_file_atomic(path, bytes);
}

std::string seg_file_bytes(const std::vector<int>& labels) {
  std::string out;
  out.reserve(labels.size() * 4);
  for (int label : labels) {
    append_int(out, label);
    out += '\n';
  }
  return out;
}

void write_seg(const std::string& path, const std::vector<int>& labels) {
  write_file_atomic(path, seg_file_bytes(labels));
}

std::vector<int> read_seg(const std::string& path) {
  const std::string text = read_whole_file(path);
  std::vector<int> labels;
  std::size_t line_number = 0;
  for (std::size_t begin = 0; begin < text.size();) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    ++line_number;
    std::size_t a = begin, b = end;
    while (a < b && std::isspace(static_cast<unsigned char>(text[a]))) ++a;
    while (b > a && std::isspace(static_cast<unsigned char>(text[b - 1]))) --b;
    begin = end + 1;
    if (a == b) continue;  // blank lines (a trailing one, say) carry no label
    int value = 0;
    const char* first = text.data() + a;
    if (*first == '+') ++first;
    const auto result = std::from_chars(first, text.data() + b, value);
    if (result.ec != std::errc() || result.ptr != text.data() + b) {
      std::string shown = text.substr(a, std::min<std::size_t>(b - a, 40));
      for (char& c : shown)
        if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
      throw Error(Status::ParseError,
                  "line " + std::to_string(line_number) + " of the seg file is not an integer label: '" + shown + "'");
    }
    labels.push_back(value);
  }
  return labels;
}

}  // namespace icutter

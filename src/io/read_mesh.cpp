// load_mesh: file checks, a validating pre-pass per format, CGAL's polygon-soup readers
// (cgal_soup.cpp), and the common post-processing in mesh_from_polygons.
//
// CGAL 5.5's readers are used for the actual parsing, but they trust their input in ways
// that crash or silently give wrong meshes, so every format gets a pre-pass here first.
// Quirks found (each has a test in tests/io_test.cpp):
//  OBJ  - "f 1/2/3 ..." is handled by reading the leading integer and then skipping to
//         the next ' ' (iss.ignore(256, ' ')): corners separated by tabs are lost
//         ("f 1\t2\t3" gives a one-corner face).
//       - negative (relative) indices are resolved against the vertices read so far
//         (correct), but one reaching before the first vertex becomes a huge size_t, and
//         the final range check is off by one (index == #vertices passes) and compares
//         relative indices with the final vertex count.
//       - index 0 (invalid in OBJ) is taken as relative: it silently means the next vertex.
//       - any keyword outside its list ("l" polylines, for one) fails the whole file.
//       - "nan"/"inf" and overflowing coordinates fail the read (istream), so they would
//         be a ParseError rather than NonFiniteVertex.
//       We therefore rewrite OBJ into a plain "v x y z" / "f i j k" text with absolute
//       1-based indices, validating as we go, and let CGAL read that.
//  OFF  - the header counts are trusted: points/polygons are resize()d to them up front
//         (a header claiming 2e9 vertices allocates ~48 GB; in binary OFF a negative
//         count wraps around to a huge size_t). A face's corner count is trusted too
//         ("300000000 0 1 2" resizes one polygon to 3e8 indices: 2.3 GB), a negative one
//         throws std::length_error.
//       - with C/N/ST headers, colours, normals and texture coordinates are read from the
//         entries of the line without bounds checks (a colour index > 148 reads past a
//         static colour map; short lines read past the vector).
//       - binary OFF ignores the per-face colour count that the format requires, so every
//         face after the first is garbage (no error reported).
//       We therefore validate the header against the file size and the limits, then
//       rewrite the file (ASCII or binary) as a plain "OFF" text with 3 coordinates a
//       vertex line and "n i1 .. in" a face line, and let CGAL read that.
//  PLY  - vertex coordinates stored as an integer type crash (null dereference behind a
//         CGAL_assertion that NDEBUG removes), in every vertex element, for CGAL reads
//         every element named vertex or face; a property type it does not know (int64)
//         is skipped in the header, so binary data is misaligned without an error.
//       - list lengths are trusted (resize per face), like OFF.
//       - faces are read only from int/uint lists named vertex_indices or vertex_index;
//         other elements (triangle strips) are ignored without a word.
//       We check the header and walk the data (list lengths, truncation, ASCII
//       coordinates) before CGAL reads the original bytes; triangle strips we decode.
//  STL  - CGAL merges exactly equal points while reading (std::map<Point, int>), so the
//         file's own vertices (three per facet) are gone; a NaN breaks that map's
//         ordering (undefined behaviour). A binary file whose 80-byte header starts with
//         "solid" is first parsed as ASCII. The triangle count in a binary header is
//         trusted: extra triangles are dropped silently.
//       We detect binary by its exact size, check the count against the size (bytes past
//         the declared triangles are ignored, as CGAL does), check the floats, hide a
//         leading "solid" from CGAL, and rebuild the per-corner soup (vertex 3t + k is
//         corner k of triangle t) so that welding is ours to do (or not).
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "cgal_soup.h"
#include "icutter/io.h"
#include "icutter/status.h"

namespace icutter {
namespace {

using io_detail::Soup;
using io_detail::SoupFormat;

// ---------------------------------------------------------------------------------------
// Text helpers

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}
bool is_space(char c) {
  return is_blank(c) || c == '\n';
}

// Splits on blanks (not newlines: callers hand in one line).
void split(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    const std::size_t begin = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    if (i > begin) tokens.push_back(line.substr(begin, i - begin));
  }
}

// A token as it can appear in a message: short, printable.
std::string shown(std::string_view token) {
  std::string s(token.substr(0, 32));
  for (char& c : s)
    if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
  return "'" + s + (token.size() > 32 ? "...'" : "'");
}

// A whole token as a double, the way strtod reads it ("nan", "inf" and overflow give a
// non-finite value, which callers report). False when the token is not a number.
bool parse_double(std::string_view token, double& value) {
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (first != last && *first == '+') ++first;
  if (first == last) return false;
  const auto result = std::from_chars(first, last, value);
  if (result.ptr != last) return false;
  if (result.ec == std::errc::result_out_of_range) {  // overflow (inf) or underflow (tiny)
    const std::string copy(token);
    value = std::strtod(copy.c_str(), nullptr);
    return true;
  }
  return result.ec == std::errc();
}

bool parse_int(std::string_view token, long long& value) {
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (first != last && *first == '+') ++first;
  if (first == last) return false;
  const auto result = std::from_chars(first, last, value);
  return result.ec == std::errc() && result.ptr == last;
}

void append_number(std::string& out, long long value) {
  char buffer[24];
  out.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, value).ptr);
}

void append_number(std::string& out, double value) {
  char buffer[32];
  out.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, value).ptr);
}

std::string count(long long n, const char* what) {
  return std::to_string(n) + " " + what;
}

// Lines of a text, '\r' kept (split() treats it as a blank), 1-based numbers.
class LineReader {
 public:
  explicit LineReader(std::string_view text, std::size_t offset = 0) : text_(text), pos_(offset) {}
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    line = text_.substr(pos_, end - pos_);
    pos_ = std::min(end + 1, text_.size());  // a last line without '\n' ends at the end
    ++number_;
    return true;
  }
  std::size_t number() const { return number_; }
  std::size_t position() const { return pos_; }

 private:
  std::string_view text_;
  std::size_t pos_;
  std::size_t number_ = 0;
};

void check_limit(long long n, std::int64_t limit, const char* what) {
  if (n > limit)
    throw Error(Status::TooLarge,
                "the file has more than " + std::to_string(limit) + " " + what + " (LoadOptions::max_" + what + ")");
}

// ---------------------------------------------------------------------------------------
// OBJ: validate and rewrite as "v x y z" and "f i j k ..." lines with absolute indices.

std::string normalize_obj(std::string_view text, const LoadOptions& options) {
  std::string out;
  out.reserve(text.size());
  long long nv = 0, nf = 0;
  struct ForwardReference {
    long long face;
    std::size_t line;
    long long index;  // 1-based
  };
  std::vector<ForwardReference> forward;  // indices past the vertices read so far
  std::vector<std::string_view> tokens;
  std::string joined;  // a line continued with a trailing backslash
  LineReader lines(text);
  std::string_view line;
  while (lines.next(line)) {
    const std::size_t line_number = lines.number();
    while (!line.empty() && is_blank(line.back())) line.remove_suffix(1);
    if (!line.empty() && line.back() == '\\') {
      joined.assign(line.substr(0, line.size() - 1));
      std::string_view more;
      while (lines.next(more)) {
        while (!more.empty() && is_blank(more.back())) more.remove_suffix(1);
        const bool continues = !more.empty() && more.back() == '\\';
        joined += ' ';
        joined.append(more.substr(0, more.size() - (continues ? 1 : 0)));
        if (!continues) break;
      }
      line = joined;
    }
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    split(line, tokens);
    if (tokens.empty()) continue;
    const std::string where = " (line " + std::to_string(line_number) + ")";
    if (tokens[0] == "v") {
      if (tokens.size() < 4)
        throw Error(Status::ParseError, "vertex " + std::to_string(nv) + where + " has fewer than 3 coordinates");
      out += 'v';
      for (int k = 1; k <= 3; ++k) {
        double value;
        if (!parse_double(tokens[k], value))
          throw Error(Status::ParseError,
                      "vertex " + std::to_string(nv) + where + " has an unreadable coordinate " + shown(tokens[k]));
        if (!std::isfinite(value))
          throw Error(Status::NonFiniteVertex,
                      "vertex " + std::to_string(nv) + where + " has a non-finite coordinate " + shown(tokens[k]));
        out += ' ';
        append_number(out, value);
      }
      out += '\n';
      check_limit(++nv, options.max_vertices, "vertices");
    } else if (tokens[0] == "f") {
      out += 'f';
      for (std::size_t k = 1; k < tokens.size(); ++k) {
        // "i", "i/t", "i//n", "i/t/n": only the vertex index matters.
        const std::string_view corner = tokens[k].substr(0, tokens[k].find('/'));
        long long index;
        if (!parse_int(corner, index))
          throw Error(Status::ParseError,
                      "face " + std::to_string(nf) + where + " has an unreadable corner " + shown(tokens[k]));
        if (index == 0)
          throw Error(Status::ParseError,
                      "face " + std::to_string(nf) + where + " uses vertex index 0 (obj indices start at 1)");
        if (index < 0) {
          if (-index > nv)
            throw Error(Status::IndexOutOfRange, "face " + std::to_string(nf) + where + " uses relative index " +
                                                     std::to_string(index) + " but only " + count(nv, "vertices") +
                                                     " precede it");
          index = nv + index + 1;
        } else if (index > nv) {
          forward.push_back({nf, line_number, index});
        }
        out += ' ';
        append_number(out, index);
      }
      out += '\n';
      check_limit(++nf, options.max_faces, "faces");
    }
    // Everything else (vt, vn, vp, l, p, g, o, s, usemtl, mtllib, ...) carries no geometry
    // we keep; CGAL would reject some of it ("l"), so it is left out.
  }
  if (nv == 0) throw Error(Status::EmptyMesh, "the obj file has no vertices");
  if (nf == 0) throw Error(Status::EmptyMesh, "the obj file has no faces");
  for (const ForwardReference& r : forward)
    if (r.index > nv)
      throw Error(Status::IndexOutOfRange, "face " + std::to_string(r.face) + " (line " + std::to_string(r.line) +
                                               ") refers to vertex " + std::to_string(r.index - 1) +
                                               " but the file has " + count(nv, "vertices"));
  return out;
}

// ---------------------------------------------------------------------------------------
// OFF: validate and rewrite as a plain ASCII "OFF".

struct OffHeader {
  bool binary = false, colors = false, normals = false, textures = false, homogeneous = false;
  long long nv = 0, nf = 0;
  std::size_t data = 0;  // offset of the first vertex
};

class OffReader {
 public:
  OffReader(std::string_view text, const LoadOptions& options) : text_(text), options_(options) {}

  std::string normalize() {
    read_header();
    std::string out = "OFF\n";
    append_number(out, header_.nv);
    out += ' ';
    append_number(out, header_.nf);
    out += " 0\n";
    out.reserve(text_.size() - header_.data + out.size());
    if (header_.binary)
      read_binary_body(out);
    else
      read_ascii_body(out);
    return out;
  }

 private:
  [[noreturn]] void truncated(const std::string& what) const {
    throw Error(Status::ParseError, "the off file ends " + what + " (truncated?)");
  }

  // Skips blanks, newlines and '#' comment lines, as CGAL's skip_comment_OFF does.
  void skip_space_and_comments() {
    while (pos_ < text_.size()) {
      if (is_space(text_[pos_])) {
        if (text_[pos_] == '\n') ++line_;
        ++pos_;
      } else if (text_[pos_] == '#') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else {
        break;
      }
    }
  }

  // The rest of the current line, without its '#' comment; moves to the next line.
  std::string_view rest_of_line() {
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    std::string_view line = text_.substr(pos_, end - pos_);
    pos_ = std::min(end + 1, text_.size());
    ++line_;
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    return line;
  }

  // " (truncated?)" when the line just read was the file's last one.
  std::string at_end() const { return pos_ >= text_.size() ? " (truncated?)" : ""; }

  // The next line holding data (blank and comment lines skipped), split into tokens.
  bool next_data_line() {
    skip_space_and_comments();
    if (pos_ >= text_.size()) return false;
    current_line_ = line_ + 1;
    split(rest_of_line(), tokens_);
    return true;
  }

  void read_header() {
    skip_space_and_comments();
    std::size_t end = pos_;
    while (end < text_.size() && std::isalnum(static_cast<unsigned char>(text_[end]))) ++end;
    std::string_view keyword = text_.substr(pos_, end - pos_);
    const std::string shown_keyword = shown(keyword.empty() ? text_.substr(pos_, 8) : keyword);
    pos_ = end;
    auto consume = [&keyword](std::string_view prefix) {
      if (keyword.substr(0, prefix.size()) != prefix) return false;
      keyword.remove_prefix(prefix.size());
      return true;
    };
    header_.textures = consume("ST");
    header_.colors = consume("C");
    header_.normals = consume("N");
    header_.homogeneous = consume("4");
    const bool dimensional = consume("n");
    if (keyword == "SKEL")
      throw Error(Status::ParseError, "the file is a skel file (points and polylines), not a mesh with faces");
    if (keyword != "OFF")
      throw Error(Status::ParseError, "the file does not start with an off header (found " + shown_keyword + ")");

    std::string_view tail = rest_of_line();  // after the keyword: "BINARY", the counts, or nothing
    std::vector<std::string_view> tail_tokens;
    split(tail, tail_tokens);
    if (!tail_tokens.empty() && tail_tokens[0] == "BINARY") {
      header_.binary = true;
      const int words = dimensional ? 4 : 3;
      if (text_.size() - pos_ < 4u * words) truncated("inside its header");
      if (dimensional && read_be<std::int32_t>(pos_) != 3)
        throw Error(Status::ParseError, "only 3-dimensional off files are supported");
      if (dimensional) pos_ += 4;
      header_.nv = read_be<std::int32_t>(pos_);
      header_.nf = read_be<std::int32_t>(pos_ + 4);
      pos_ += 12;
    } else {
      std::vector<std::string_view> counts = tail_tokens;
      if (counts.empty()) {
        if (!next_data_line()) truncated("after its header keyword");
        counts = tokens_;
      }
      std::size_t first = 0;
      if (dimensional) {
        long long dimension;
        if (counts.empty() || !parse_int(counts[0], dimension) || dimension != 3)
          throw Error(Status::ParseError, "only 3-dimensional off files are supported");
        first = 1;
        if (counts.size() == 1) {
          if (!next_data_line()) truncated("after its header keyword");
          counts = tokens_, first = 0;
        }
      }
      if (counts.size() < first + 2 || !parse_int(counts[first], header_.nv) ||
          !parse_int(counts[first + 1], header_.nf))
        throw Error(Status::ParseError, "the off header has no readable vertex and face counts");
    }
    if (header_.nv < 0 || header_.nf < 0)
      throw Error(Status::ParseError, "the off header declares a negative count (" + count(header_.nv, "vertices") +
                                          ", " + count(header_.nf, "faces") + ")");
    check_limit(header_.nv, options_.max_vertices, "vertices");
    check_limit(header_.nf, options_.max_faces, "faces");
    if (header_.nv == 0) throw Error(Status::EmptyMesh, "the off file has no vertices");
    if (header_.nf == 0) throw Error(Status::EmptyMesh, "the off file has no faces");
    // CGAL allocates the declared counts before reading: refuse counts the file cannot hold
    // (at least "0 0 0\n" a vertex and "0\n" a face in ASCII, 12 and 8 bytes in binary).
    const long double need =
        header_.binary ? 12.0L * header_.nv + 8.0L * header_.nf : 6.0L * header_.nv + 2.0L * header_.nf;
    const std::size_t have = text_.size() - pos_;
    if (need > static_cast<long double>(have))
      throw Error(Status::ParseError, "the off header declares " + count(header_.nv, "vertices") + " and " +
                                          count(header_.nf, "faces") + " but only " + count(have, "bytes") +
                                          " follow (truncated?)");
    header_.data = pos_;
  }

  void read_ascii_body(std::string& out) {
    const std::size_t coordinates = header_.homogeneous ? 4 : 3;
    for (long long i = 0; i < header_.nv; ++i) {
      if (!next_data_line()) truncated("after " + count(i, "of") + " " + count(header_.nv, "vertices"));
      const std::string where = "vertex " + std::to_string(i) + " (line " + std::to_string(current_line_) + ")";
      if (tokens_.size() < coordinates)
        throw Error(Status::ParseError,
                    where + " has fewer than " + std::to_string(coordinates) + " coordinates" + at_end());
      double xyzw[4] = {0, 0, 0, 1};
      for (std::size_t k = 0; k < coordinates; ++k) {
        if (!parse_double(tokens_[k], xyzw[k]))
          throw Error(Status::ParseError, where + " has an unreadable coordinate " + shown(tokens_[k]));
        if (!std::isfinite(xyzw[k]))
          throw Error(Status::NonFiniteVertex, where + " has a non-finite coordinate " + shown(tokens_[k]));
      }
      append_vertex(out, i, xyzw);
    }
    for (long long f = 0; f < header_.nf; ++f) {
      if (!next_data_line()) truncated("after " + count(f, "of") + " " + count(header_.nf, "faces"));
      const std::string where = "face " + std::to_string(f) + " (line " + std::to_string(current_line_) + ")";
      long long corners;
      if (!parse_int(tokens_[0], corners) || corners < 0)
        throw Error(Status::ParseError, where + " has an unreadable corner count " + shown(tokens_[0]));
      if (corners > static_cast<long long>(tokens_.size()) - 1)
        throw Error(Status::ParseError, where + " declares " + std::to_string(corners) + " corners but lists " +
                                            std::to_string(tokens_.size() - 1) + " numbers" + at_end());
      append_number(out, corners);
      for (long long k = 1; k <= corners; ++k) {
        long long index;
        if (!parse_int(tokens_[k], index))
          throw Error(Status::ParseError, where + " has an unreadable vertex index " + shown(tokens_[k]));
        append_face_index(out, f, index);
      }
      out += '\n';  // face colours (the numbers after the indices) are left out
    }
  }

  void read_binary_body(std::string& out) {
    // Geomview's binary OFF: big-endian float32 vertices (x y z [w], then normal, colour
    // (4 floats) and texture coordinates when the header says so); faces as int32 n,
    // n int32 indices, int32 colour count k (0..4) and k float32.
    const std::size_t h = header_.homogeneous ? 1 : 0;
    const std::size_t floats =
        3 + h + (header_.normals ? 3 + h : 0) + (header_.colors ? 4 : 0) + (header_.textures ? 2 + h : 0);
    for (long long i = 0; i < header_.nv; ++i) {
      if (text_.size() - pos_ < 4 * floats) truncated("after " + count(i, "of") + " " + count(header_.nv, "vertices"));
      double xyzw[4] = {0, 0, 0, 1};
      for (std::size_t k = 0; k < 3 + h; ++k) xyzw[k] = read_be<float>(pos_ + 4 * k);
      for (std::size_t k = 0; k < 3 + h; ++k)
        if (!std::isfinite(xyzw[k]))
          throw Error(Status::NonFiniteVertex, "vertex " + std::to_string(i) + " has a non-finite coordinate");
      pos_ += 4 * floats;
      append_vertex(out, i, xyzw);
    }
    for (long long f = 0; f < header_.nf; ++f) {
      const std::string where = "face " + std::to_string(f);
      if (text_.size() - pos_ < 4) truncated("after " + count(f, "of") + " " + count(header_.nf, "faces"));
      const long long corners = read_be<std::int32_t>(pos_);
      pos_ += 4;
      if (corners < 0 || static_cast<std::size_t>(corners) > (text_.size() - pos_) / 4)
        throw Error(Status::ParseError, where + " declares " + std::to_string(corners) +
                                            " corners, more than the rest of the file holds (truncated?)");
      append_number(out, corners);
      for (long long k = 0; k < corners; ++k, pos_ += 4) append_face_index(out, f, read_be<std::int32_t>(pos_));
      out += '\n';
      if (text_.size() - pos_ < 4) truncated("inside " + where);
      const long long colors = read_be<std::int32_t>(pos_);
      pos_ += 4;
      if (colors < 0 || colors > 4)
        throw Error(Status::ParseError, where + " has a colour count of " + std::to_string(colors) + " (0 to 4)");
      if (text_.size() - pos_ < 4 * static_cast<std::size_t>(colors)) truncated("inside " + where);
      pos_ += 4 * colors;
    }
  }

  void append_vertex(std::string& out, long long i, const double xyzw[4]) {
    for (int k = 0; k < 3; ++k) {
      const double value = xyzw[k] / xyzw[3];
      if (!std::isfinite(value))
        throw Error(Status::NonFiniteVertex,
                    "vertex " + std::to_string(i) +
                        " has a non-finite coordinate (homogeneous w = " + std::to_string(xyzw[3]) + ")");
      if (k) out += ' ';
      append_number(out, value);
    }
    out += '\n';
  }

  void append_face_index(std::string& out, long long f, long long index) {
    if (index < 0 || index >= header_.nv)
      throw Error(Status::IndexOutOfRange, "face " + std::to_string(f) + " refers to vertex " + std::to_string(index) +
                                               " but the file has " + count(header_.nv, "vertices"));
    out += ' ';
    append_number(out, index);
  }

  template <typename T>
  T read_be(std::size_t at) const {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, text_.data() + at, sizeof(T));
    std::reverse(bytes, bytes + sizeof(T));  // the data is big-endian; the hosts we build on are little-endian
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    return value;
  }

  std::string_view text_;
  const LoadOptions& options_;
  OffHeader header_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;  // newlines passed
  std::size_t current_line_ = 0;
  std::vector<std::string_view> tokens_;
};

// ---------------------------------------------------------------------------------------
// PLY: check the header and walk the data before CGAL reads it.

enum class PlyType { Int8, Uint8, Int16, Uint16, Int32, Uint32, Float32, Float64, Unknown };

PlyType ply_type(std::string_view name) {
  if (name == "char" || name == "int8") return PlyType::Int8;
  if (name == "uchar" || name == "uint8") return PlyType::Uint8;
  if (name == "short" || name == "int16") return PlyType::Int16;
  if (name == "ushort" || name == "uint16") return PlyType::Uint16;
  if (name == "int" || name == "int32") return PlyType::Int32;
  if (name == "uint" || name == "uint32") return PlyType::Uint32;
  if (name == "float" || name == "float32") return PlyType::Float32;
  if (name == "double" || name == "float64") return PlyType::Float64;
  return PlyType::Unknown;
}

std::size_t ply_size(PlyType type) {
  switch (type) {
    case PlyType::Int8:
    case PlyType::Uint8:
      return 1;
    case PlyType::Int16:
    case PlyType::Uint16:
      return 2;
    case PlyType::Int32:
    case PlyType::Uint32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
    case PlyType::Unknown:
      break;
  }
  return 0;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Unknown;        // the value type (of the items, for a list)
  PlyType count_type = PlyType::Unknown;  // lists only
  bool list = false;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
  const PlyProperty* find(std::string_view name) const {
    for (const PlyProperty& p : properties)
      if (p.name == name) return &p;
    return nullptr;
  }
};

class PlyReader {
 public:
  PlyReader(std::string_view data, const LoadOptions& options) : data_(data), options_(options) {}

  // Checks the file; returns triangles decoded from a "tristrips" element when the file has
  // no face element (CGAL ignores strips), else nothing.
  std::vector<std::vector<std::size_t>> check() {
    read_header();
    walk();
    return std::move(strip_triangles_);
  }
  long long vertex_count() const { return vertex_ ? vertex_->count : 0; }
  long long face_count() const { return face_ ? face_->count : 0; }

 private:
  enum class Format { Ascii, LittleEndian, BigEndian };

  void read_header() {
    LineReader lines(data_);
    std::string_view line;
    std::vector<std::string_view> tokens;
    if (!lines.next(line) || (split(line, tokens), tokens.empty() || tokens[0] != "ply"))
      throw Error(Status::ParseError, "the file does not start with 'ply'");
    bool ended = false;
    while (!ended && lines.next(line)) {
      split(line, tokens);
      const std::string where = " (header line " + std::to_string(lines.number()) + ")";
      if (tokens.empty() || tokens[0] == "comment" || tokens[0] == "obj_info") continue;
      if (tokens[0] == "format") {
        if (tokens.size() < 2) throw Error(Status::ParseError, "the ply format line names no format" + where);
        // CGAL keeps the first format line and this walk would check the data by the last:
        // the two would disagree about the data (and CGAL take a list length from text).
        if (has_format_) throw Error(Status::ParseError, "a second ply format line" + where);
        if (tokens[1] == "ascii")
          format_ = Format::Ascii;
        else if (tokens[1] == "binary_little_endian")
          format_ = Format::LittleEndian;
        else if (tokens[1] == "binary_big_endian")
          format_ = Format::BigEndian;
        else
          throw Error(Status::ParseError, "unknown ply format " + shown(tokens[1]) + where);
        has_format_ = true;
      } else if (tokens[0] == "element") {
        PlyElement element;
        if (tokens.size() < 3 || !parse_int(tokens[2], element.count) || element.count < 0)
          throw Error(Status::ParseError, "a ply element line without a readable count" + where);
        element.name = tokens[1];
        elements_.push_back(std::move(element));
      } else if (tokens[0] == "property") {
        if (elements_.empty()) throw Error(Status::ParseError, "a ply property before any element" + where);
        PlyProperty property;
        if (tokens.size() >= 5 && tokens[1] == "list") {
          property.list = true;
          property.count_type = ply_type(tokens[2]);
          property.type = ply_type(tokens[3]);
          property.name = tokens[4];
          if (property.count_type == PlyType::Unknown || property.count_type == PlyType::Float32 ||
              property.count_type == PlyType::Float64)
            throw Error(Status::ParseError, "ply list " + shown(property.name) + " has an unusable length type " +
                                                shown(tokens[2]) + where);
        } else if (tokens.size() >= 3 && tokens[1] != "list") {
          property.type = ply_type(tokens[1]);
          property.name = tokens[2];
        } else {
          throw Error(Status::ParseError, "a malformed ply property line" + where);
        }
        if (property.type == PlyType::Unknown)
          throw Error(Status::ParseError, "ply property " + shown(property.name) + " has an unknown type " +
                                              shown(tokens[property.list ? 3 : 1]) + where);
        elements_.back().properties.push_back(std::move(property));
      } else if (tokens[0] == "end_header") {
        ended = true;
      }
      // Other keywords are ignored, as CGAL does.
    }
    if (!has_format_) throw Error(Status::ParseError, "the ply header has no format line");
    if (!ended) throw Error(Status::ParseError, "the ply header has no end_header line (truncated?)");
    data_start_ = lines.position();

    // The elements CGAL reads: "vertex"/"vertices" and "face"/"faces". It reads every element
    // of those names, so a second one would escape the checks below (an int x in a second
    // vertex element is CGAL's null dereference): refused.
    for (const PlyElement& e : elements_) {
      if (e.count > 0 && e.properties.empty())
        throw Error(Status::ParseError, "ply element " + shown(e.name) + " has items but no properties");
      const PlyElement** kind = e.name == "vertex" || e.name == "vertices" ? &vertex_
                                : e.name == "face" || e.name == "faces"    ? &face_
                                : e.name == "tristrips"                    ? &strips_
                                                                           : nullptr;
      if (!kind) continue;
      if (*kind) throw Error(Status::ParseError, "a second ply " + shown(e.name) + " element");
      *kind = &e;
    }
    if (!vertex_ || vertex_->count == 0) throw Error(Status::EmptyMesh, "the ply file has no vertices");
    check_limit(vertex_->count, options_.max_vertices, "vertices");
    for (const char* axis : {"x", "y", "z"}) {
      const PlyProperty* p = vertex_->find(axis);
      if (!p) throw Error(Status::ParseError, std::string("the ply vertices have no '") + axis + "' property");
      if (p->list || (p->type != PlyType::Float32 && p->type != PlyType::Float64))
        throw Error(Status::ParseError, std::string("the ply vertex property '") + axis +
                                            "' is not float or double (cgal reads no other coordinate type)");
    }
    const PlyElement* polygons = face_ ? face_ : strips_;
    if (!polygons || polygons->count == 0) throw Error(Status::EmptyMesh, "the ply file has no faces");
    if (face_) check_limit(face_->count, options_.max_faces, "faces");
    index_list_ = polygons->find("vertex_indices");
    if (!index_list_ || !index_list_->list) index_list_ = polygons->find("vertex_index");
    if (!index_list_ || !index_list_->list ||
        (index_list_->type != PlyType::Int32 && index_list_->type != PlyType::Uint32))
      throw Error(
          Status::ParseError,
          "the ply " + polygons->name + " have no int or uint list 'vertex_indices' (cgal reads no other index type)");
  }

  [[noreturn]] void truncated(const PlyElement& e, long long item) const {
    throw Error(Status::ParseError, "the ply file ends inside element " + shown(e.name) + " (item " +
                                        std::to_string(item) + " of " + std::to_string(e.count) + "; truncated?)");
  }

  // Reads one binary number as a double (lengths, indices).
  double binary_value(PlyType type, std::size_t at) const {
    unsigned char bytes[8];
    const std::size_t size = ply_size(type);
    std::memcpy(bytes, data_.data() + at, size);
    if (format_ == Format::BigEndian) std::reverse(bytes, bytes + size);
    switch (type) {
      case PlyType::Int8:
        return static_cast<std::int8_t>(bytes[0]);
      case PlyType::Uint8:
        return bytes[0];
      case PlyType::Int16:
        return load<std::int16_t>(bytes);
      case PlyType::Uint16:
        return load<std::uint16_t>(bytes);
      case PlyType::Int32:
        return load<std::int32_t>(bytes);
      case PlyType::Uint32:
        return load<std::uint32_t>(bytes);
      case PlyType::Float32:
        return load<float>(bytes);
      case PlyType::Float64:
        return load<double>(bytes);
      case PlyType::Unknown:
        break;
    }
    return 0;
  }
  template <typename T>
  static T load(const unsigned char* bytes) {
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    return value;
  }

  bool next_token(std::string_view& token) {
    while (pos_ < data_.size() && is_space(data_[pos_])) ++pos_;
    if (pos_ >= data_.size()) return false;
    const std::size_t begin = pos_;
    while (pos_ < data_.size() && !is_space(data_[pos_])) ++pos_;
    token = data_.substr(begin, pos_ - begin);
    return true;
  }

  void walk() {
    pos_ = data_start_;
    std::vector<long long> strip;
    for (const PlyElement& e : elements_) {
      const bool is_vertex = &e == vertex_;
      const bool is_strips = &e == strips_ && !face_;
      bool fixed = format_ != Format::Ascii;
      std::size_t item_size = 0;
      for (const PlyProperty& p : e.properties) {
        fixed = fixed && !p.list;
        item_size += ply_size(p.type);
      }
      if (fixed) {  // a binary element without lists: skip it whole
        if (static_cast<long double>(item_size) * e.count > static_cast<long double>(data_.size() - pos_))
          truncated(e, static_cast<long long>((data_.size() - pos_) / item_size));
        pos_ += item_size * static_cast<std::size_t>(e.count);
        continue;
      }
      for (long long item = 0; item < e.count; ++item) {
        for (const PlyProperty& p : e.properties) {
          const bool indices = is_strips && &p == index_list_;
          if (format_ == Format::Ascii)
            walk_ascii_property(e, item, p, is_vertex, indices ? &strip : nullptr);
          else
            walk_binary_property(e, item, p, indices ? &strip : nullptr);
        }
        if (is_strips) decode_strip(strip);
      }
    }
  }

  void walk_binary_property(const PlyElement& e, long long item, const PlyProperty& p, std::vector<long long>* out) {
    if (!p.list) {
      if (data_.size() - pos_ < ply_size(p.type)) truncated(e, item);
      pos_ += ply_size(p.type);
      return;
    }
    const std::size_t count_size = ply_size(p.count_type), size = ply_size(p.type);
    if (data_.size() - pos_ < count_size) truncated(e, item);
    const double length = binary_value(p.count_type, pos_);
    pos_ += count_size;
    if (length < 0)
      throw Error(Status::ParseError,
                  "a negative list length in ply element " + shown(e.name) + " (item " + std::to_string(item) + ")");
    if (length * size > static_cast<double>(data_.size() - pos_)) truncated(e, item);
    const std::size_t n = static_cast<std::size_t>(length);
    if (out) {
      out->clear();
      for (std::size_t k = 0; k < n; ++k) out->push_back(static_cast<long long>(binary_value(p.type, pos_ + k * size)));
    }
    pos_ += n * size;
  }

  void walk_ascii_property(const PlyElement& e, long long item, const PlyProperty& p, bool is_vertex,
                           std::vector<long long>* out) {
    std::string_view token;
    if (!next_token(token)) truncated(e, item);
    if (!p.list) {
      if (is_vertex && (p.name == "x" || p.name == "y" || p.name == "z")) {
        double value;
        if (!parse_double(token, value))
          throw Error(Status::ParseError,
                      "vertex " + std::to_string(item) + " has an unreadable coordinate " + shown(token));
        if (!std::isfinite(value))
          throw Error(Status::NonFiniteVertex,
                      "vertex " + std::to_string(item) + " has a non-finite coordinate " + shown(token));
      }
      return;
    }
    long long length;
    if (!parse_int(token, length) || length < 0)
      throw Error(Status::ParseError, "an unreadable list length " + shown(token) + " in ply element " + shown(e.name) +
                                          " (item " + std::to_string(item) + ")");
    if (static_cast<std::size_t>(length) > (data_.size() - pos_) / 2) truncated(e, item);
    if (out) out->clear();
    for (long long k = 0; k < length; ++k) {
      if (!next_token(token)) truncated(e, item);
      long long value = 0;
      if (out) {
        if (!parse_int(token, value))
          throw Error(Status::ParseError, "an unreadable index " + shown(token) + " in the ply triangle strips");
        out->push_back(value);
      }
    }
  }

  // One strip of vertex indices, -1 restarting it; every other triangle flips to keep the
  // winding. Triangles with a repeated corner only join strips: they are no faces.
  void decode_strip(const std::vector<long long>& strip) {
    std::size_t begin = 0;
    while (begin < strip.size()) {
      std::size_t end = begin;
      while (end < strip.size() && strip[end] >= 0) ++end;
      for (std::size_t i = begin; i + 2 < end; ++i) {
        std::size_t a = strip[i], b = strip[i + 1], c = strip[i + 2];
        if ((i - begin) % 2) std::swap(a, b);
        if (a == b || b == c || a == c) continue;
        strip_triangles_.push_back({a, b, c});
        check_limit(static_cast<long long>(strip_triangles_.size()), options_.max_faces, "faces");
      }
      begin = end + 1;
    }
  }

  std::string_view data_;
  const LoadOptions& options_;
  Format format_ = Format::Ascii;
  bool has_format_ = false;
  std::vector<PlyElement> elements_;
  const PlyElement *vertex_ = nullptr, *face_ = nullptr, *strips_ = nullptr;
  const PlyProperty* index_list_ = nullptr;
  std::size_t data_start_ = 0, pos_ = 0;
  std::vector<std::vector<std::size_t>> strip_triangles_;
};

// ---------------------------------------------------------------------------------------
// STL

bool stl_starts_with_solid(std::string_view data, std::size_t* at = nullptr) {
  std::size_t i = 0;
  while (i < data.size() && is_space(data[i])) ++i;
  if (at) *at = i;
  return data.substr(i, 5) == "solid" && (i + 5 == data.size() || is_space(data[i + 5]));
}

// Checks an ASCII STL file token by token (CGAL, when its ASCII parse fails, retries the
// text as binary, and a text shorter than a binary header then "succeeds" with what it had
// read). Returns the number of facets.
long long check_ascii_stl(std::string_view data) {
  std::size_t pos = 0;
  auto next = [&](std::string_view& token) {
    while (pos < data.size() && is_space(data[pos])) ++pos;
    if (pos >= data.size()) return false;
    const std::size_t begin = pos;
    while (pos < data.size() && !is_space(data[pos])) ++pos;
    token = data.substr(begin, pos - begin);
    return true;
  };
  long long facets = 0;
  int corners = 0;
  bool in_facet = false, ended = false;
  std::string_view token;
  while (next(token)) {
    if (token == "facet") {
      in_facet = true;
      corners = 0;
    } else if (token == "vertex") {
      for (int k = 0; k < 3; ++k) {
        double value;
        if (!next(token))
          throw Error(Status::ParseError,
                      "the ascii stl file ends inside facet " + std::to_string(facets) + " (truncated?)");
        if (!parse_double(token, value))
          throw Error(Status::ParseError,
                      "facet " + std::to_string(facets) + " has an unreadable vertex coordinate " + shown(token));
        if (!std::isfinite(value))
          throw Error(Status::NonFiniteVertex, "vertex " + std::to_string(3 * facets + corners) + " (facet " +
                                                   std::to_string(facets) + ") has a non-finite coordinate " +
                                                   shown(token));
      }
      ++corners;
    } else if (token == "endfacet") {
      if (!in_facet) throw Error(Status::ParseError, "an 'endfacet' without a 'facet' in the ascii stl file");
      if (corners != 3)
        throw Error(Status::ParseError, "facet " + std::to_string(facets) + " has " + std::to_string(corners) +
                                            " vertices (stl facets are triangles)");
      in_facet = false;
      ++facets;
    } else if (token == "endsolid") {
      ended = true;
    }
  }
  if (in_facet)
    throw Error(Status::ParseError, "the ascii stl file ends inside facet " + std::to_string(facets) + " (truncated?)");
  if (!ended) throw Error(Status::ParseError, "the ascii stl file has no 'endsolid' (truncated?)");
  return facets;
}

Soup read_stl(std::string_view data, const LoadOptions& options) {
  const std::size_t size = data.size();
  std::size_t solid_at = 0;
  const bool solid = stl_starts_with_solid(data, &solid_at);
  bool binary = false;
  std::uint32_t triangles = 0;
  if (size >= 84) {
    std::memcpy(&triangles, data.data() + 80, 4);  // little-endian, like the hosts we build on
    const std::uint64_t expected = 84 + 50ull * triangles;
    binary = size == expected || !solid;
    if (binary && size < expected)
      throw Error(Status::ParseError, "the binary stl header declares " + std::to_string(triangles) + " triangles (" +
                                          std::to_string(expected) + " bytes) but the file has " +
                                          std::to_string(size) + " bytes (truncated?)");
  } else if (!solid) {
    if (std::all_of(data.begin(), data.end(), is_space)) throw Error(Status::EmptyMesh, "the stl file is empty");
    throw Error(Status::ParseError, "the stl file is neither ascii (no 'solid') nor binary (" + std::to_string(size) +
                                        " bytes, less than a binary header)");
  }
  long long facets = triangles;
  if (!binary) facets = check_ascii_stl(data);
  if (facets == 0) throw Error(Status::EmptyMesh, "the stl file has no triangles");
  check_limit(facets, options.max_faces, "faces");
  if (binary) {
    for (std::uint32_t t = 0; t < triangles; ++t)
      for (int k = 0; k < 9; ++k) {
        float value;
        std::memcpy(&value, data.data() + 84 + 50ull * t + 12 + 4 * k, 4);
        if (!std::isfinite(value))
          throw Error(Status::NonFiniteVertex, "vertex " + std::to_string(3ull * t + k / 3) + " (triangle " +
                                                   std::to_string(t) + ") has a non-finite coordinate");
      }
  }
  // CGAL takes a file that starts with "solid" for ASCII first: a binary one that does is
  // copied with the word hidden (the 80-byte header carries no data).
  std::string hidden;
  if (binary && solid && solid_at < 80) {
    hidden.assign(data);
    hidden[solid_at] = 'S';
    data = hidden;
  }
  Soup soup;
  std::string error;
  if (!io_detail::cgal_read_soup(SoupFormat::Stl, data.data(), data.size(), soup, error))
    throw Error(Status::ParseError, "cannot read the stl file: " + error);
  if (static_cast<long long>(soup.polygons.size()) != facets)
    throw Error(Status::ParseError, "cannot read the stl file: cgal read " + count(soup.polygons.size(), "facets") +
                                        " where the file has " + count(facets, "facets"));
  // CGAL merged equal points; give every corner its own input vertex again (3 t + k).
  Soup corners;
  corners.points.reserve(3 * soup.polygons.size());
  corners.polygons.resize(soup.polygons.size());
  for (std::size_t t = 0; t < soup.polygons.size(); ++t) {
    if (soup.polygons[t].size() != 3)
      throw Error(Status::ParseError, "stl facet " + std::to_string(t) + " is not a triangle");
    for (int k = 0; k < 3; ++k) {
      const std::size_t index = soup.polygons[t][k];
      if (index >= soup.points.size())
        throw Error(Status::ParseError, "cannot read the stl file: cgal returned a bad vertex index");
      corners.polygons[t].push_back(corners.points.size());
      corners.points.push_back(soup.points[index]);
    }
  }
  return corners;
}

// ---------------------------------------------------------------------------------------

enum class Format { Obj, Off, Ply, Stl };

Format format_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".obj") return Format::Obj;
  if (ext == ".off") return Format::Off;
  if (ext == ".ply") return Format::Ply;
  if (ext == ".stl") return Format::Stl;
  throw Error(Status::UnsupportedFormat, "unsupported mesh format '" +
                                             (ext.empty() ? std::string("no extension") : ext) +
                                             "' (read: .obj .off .ply .stl): " + path);
}

std::string read_file(const std::string& path, const LoadOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw Error(Status::FileNotFound, "no such file: " + path);
  if (fs::is_directory(status)) throw Error(Status::FileNotFound, "a directory, not a mesh file: " + path);
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw Error(Status::FileNotFound, "cannot read " + path + ": " + ec.message());
  if (size > options.max_file_bytes)
    throw Error(Status::TooLarge, "the file is " + std::to_string(size) + " bytes (" + std::to_string(size >> 20) +
                                      " MiB), more than the limit of " + std::to_string(options.max_file_bytes >> 20) +
                                      " MiB (LoadOptions::max_file_bytes, icutter cut --max-file-mb): " + path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(Status::FileNotFound, "cannot open " + path);
  std::string data(static_cast<std::size_t>(size), '\0');
  in.read(data.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size) throw Error(Status::FileNotFound, "cannot read " + path);
  return data;
}

Soup parse_with_cgal(SoupFormat format, std::string_view text, const char* name) {
  Soup soup;
  std::string error;
  if (!io_detail::cgal_read_soup(format, text.data(), text.size(), soup, error))
    throw Error(Status::ParseError, std::string("cannot read the ") + name + " file: " + error);
  return soup;
}

// A triangle soup: no vertex is shared by two faces.
bool is_soup(const Soup& soup) {
  std::vector<int> last_face(soup.points.size(), -1);
  for (std::size_t f = 0; f < soup.polygons.size(); ++f)
    for (std::size_t index : soup.polygons[f]) {
      if (index >= last_face.size()) continue;  // reported by mesh_from_polygons
      if (last_face[index] >= 0 && last_face[index] != static_cast<int>(f)) return false;
      last_face[index] = static_cast<int>(f);
    }
  return true;
}

// The polygon soup of a file's bytes, checked as load_mesh says.
Soup read_soup(std::string_view data, Format format, const LoadOptions& options) {
  if (data.empty()) throw Error(Status::EmptyMesh, "the file is empty");
  Soup soup;
  switch (format) {
    case Format::Obj:
      soup = parse_with_cgal(SoupFormat::Obj, normalize_obj(data, options), "obj");
      break;
    case Format::Off:
      soup = parse_with_cgal(SoupFormat::Off, OffReader(data, options).normalize(), "off");
      break;
    case Format::Ply: {
      PlyReader checker(data, options);
      std::vector<std::vector<std::size_t>> strips = checker.check();
      soup = parse_with_cgal(SoupFormat::Ply, data, "ply");
      if (static_cast<long long>(soup.points.size()) != checker.vertex_count() ||
          static_cast<long long>(soup.polygons.size()) != checker.face_count())
        throw Error(Status::ParseError, "cannot read the ply file: cgal read " + count(soup.points.size(), "vertices") +
                                            " and " + count(soup.polygons.size(), "faces") + " where the header has " +
                                            count(checker.vertex_count(), "vertices") + " and " +
                                            count(checker.face_count(), "faces"));
      if (soup.polygons.empty()) soup.polygons = std::move(strips);
      break;
    }
    case Format::Stl:
      soup = read_stl(data, options);
      break;
  }
  if (soup.points.empty()) throw Error(Status::EmptyMesh, "the file has no vertices");
  if (soup.polygons.empty()) throw Error(Status::EmptyMesh, "the file has no faces");
  check_limit(static_cast<long long>(soup.points.size()), options.max_vertices, "vertices");
  check_limit(static_cast<long long>(soup.polygons.size()), options.max_faces, "faces");
  return soup;
}

Mesh soup_mesh(const Soup& soup, Format format, const LoadOptions& options, LoadReport* report) {
  bool weld = options.weld == WeldMode::On;
  if (options.weld == WeldMode::Auto) weld = format == Format::Stl || is_soup(soup);
  return mesh_from_polygons(soup.points, soup.polygons, weld, report);
}

}  // namespace

Mesh load_mesh(const std::string& path, const LoadOptions& options, LoadReport* report) {
  const Format format = format_of(path);
  Soup soup;
  {
    const std::string data = read_file(path, options);  // freed before the mesh is built
    soup = read_soup(data, format, options);
  }
  return soup_mesh(soup, format, options, report);
}

Mesh load_mesh_from_memory(std::string_view data, const std::string& name, const LoadOptions& options,
                           LoadReport* report) {
  const Format format = format_of(name);
  if (data.size() > options.max_file_bytes)
    throw Error(Status::TooLarge, "the data is " + std::to_string(data.size()) + " bytes, more than the limit of " +
                                      std::to_string(options.max_file_bytes >> 20) + " MiB: " + name);
  return soup_mesh(read_soup(data, format, options), format, options, report);
}

}  // namespace icutter

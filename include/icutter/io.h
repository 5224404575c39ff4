// Reading and writing meshes and labels.
//   read: OBJ, OFF (and COFF/NOFF), PLY (ASCII and binary), STL (ASCII and binary)
//   write: OBJ, PLY (binary little-endian), .seg (one label per input face and line)
// Reading keeps the input face order (.seg files depend on it), triangulates polygons
// with a map back to the input face, drops unreferenced vertices and, when asked or
// when the input is a triangle soup, welds exactly coincident vertices.
#pragma once

#include "icutter/mesh.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace icutter {

enum class WeldMode {
  Auto,  // weld exactly coincident vertices when the file is a triangle soup (STL, or no
         // vertex shared by two faces)
  On,
  Off,
};

struct LoadOptions {
  WeldMode weld = WeldMode::Auto;
  std::uint64_t max_file_bytes = 2ull << 30;  // refuse larger files (Status::TooLarge)
  std::int64_t max_vertices = 50'000'000;
  std::int64_t max_faces = 100'000'000;
};

struct LoadReport {
  int input_vertices = 0;
  int input_faces = 0;
  int polygons_triangulated = 0;  // input faces with more than 3 corners
  int degenerate_faces_dropped = 0;  // faces with repeated vertices or fewer than 3 corners
  int unreferenced_vertices = 0;
  int welded_vertices = 0;
};

// Throws Error with FileNotFound, UnsupportedFormat, ParseError, EmptyMesh,
// NonFiniteVertex, IndexOutOfRange or TooLarge.
Mesh load_mesh(const std::string& path, const LoadOptions& options = {}, LoadReport* report = nullptr);

// Builds a Mesh from a polygon soup already in memory (what load_mesh does after parsing).
// points: #P by 3; polygons: lists of point indices in input order.
Mesh mesh_from_polygons(const std::vector<std::array<double, 3>>& points,
                        const std::vector<std::vector<std::size_t>>& polygons, bool weld,
                        LoadReport* report = nullptr);

// Writers. Throw Error(IoError) when the file cannot be written. The write is atomic:
// the data goes to a temporary file in the same folder that is renamed over `path`.
void write_obj(const std::string& path, const RowMatrixX3d& V, const RowMatrixX3i& F);
void write_ply(const std::string& path, const RowMatrixX3d& V, const RowMatrixX3i& F);
// Picks the writer by extension (.obj or .ply); UnsupportedFormat otherwise.
void write_mesh(const std::string& path, const RowMatrixX3d& V, const RowMatrixX3i& F);
void write_seg(const std::string& path, const std::vector<int>& labels);
// Reads a .seg file (one integer a line). Throws ParseError on a non-integer line.
std::vector<int> read_seg(const std::string& path);

// Writes `contents` to `path` atomically (temporary file + rename).
void write_file_atomic(const std::string& path, const std::string& contents);

}  // namespace icutter

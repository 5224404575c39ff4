// Reading and writing meshes and labels.
//   read: OBJ, OFF (and COFF/NOFF/STOFF/4OFF, ASCII and binary), PLY (ASCII and binary,
//         little and big endian), STL (ASCII and binary); the format is chosen by the
//         file extension, in any letter case
//   write: OBJ, PLY (binary little-endian), .seg (one label per input face and line)
// Reading keeps the input face order (.seg files depend on it), triangulates polygons
// with a map back to the input face, drops unreferenced vertices and, when asked or
// when the input is a triangle soup, welds exactly coincident vertices.
//
// What is read of each format:
//   OBJ  "v x y z" (extra numbers, such as colours, ignored) and "f" lines, with corners
//        written "i", "i/t", "i//n" or "i/t/n", negative indices relative to the vertices
//        read so far, '\' line continuation and '#' comments; every other statement (vt,
//        vn, l, g, usemtl, ...) is ignored.
//   OFF  the first 3 coordinates of each vertex (divided by w for 4OFF), each face's
//        corner list; colours, normals and texture coordinates are skipped.
//   PLY  the x, y, z (float or double) of element "vertex", the int or uint list
//        "vertex_indices" (or "vertex_index") of element "face", or, when there is no
//        face element, the triangles of a "tristrips" element (-1 restarts a strip).
//   STL  three vertices a facet; vertex 3 t + k of the file is corner k of facet t.
// Parsing is done by CGAL's polygon-soup readers after a validating pass of our own
// (src/io/read_mesh.cpp lists the CGAL quirks this works around).
//
// Errors: every function throws icutter::Error. Messages are one line starting in lower
// case; vertices and faces are numbered from 0 in file order (as in Mesh::input_vertex and
// Mesh::input_face), text formats add the line, e.g.
// "face 12 refers to vertex 900 but the file has 800 vertices".
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "icutter/mesh.h"

namespace icutter {

enum class WeldMode {
  Auto,  // weld exactly coincident vertices when the file is a triangle soup (STL, or no
         // vertex shared by two faces)
  On,
  Off,  // STL too: every facet keeps its own three vertices
};

struct LoadOptions {
  WeldMode weld = WeldMode::Auto;
  // Refuse larger files (Status::TooLarge) before reading them. 256 MiB holds a 2M-vertex
  // OBJ or a 5M-triangle binary STL, already several GB once precomputed.
  std::uint64_t max_file_bytes = 256ull << 20;
  std::int64_t max_vertices = 50'000'000;  // in the file (headers are checked before reading)
  std::int64_t max_faces = 100'000'000;    // in the file, before triangulation
};

// Counts of one load. input_vertices = V rows + unreferenced_vertices + welded_vertices.
struct LoadReport {
  int input_vertices = 0;            // vertices in the file (STL: 3 a facet)
  int input_faces = 0;               // faces in the file (= Mesh::input_face_count)
  int polygons_triangulated = 0;     // input faces with more than 3 corners, split into triangles
  int degenerate_faces_dropped = 0;  // faces with fewer than 3 distinct corners (= dropped_faces)
  int unreferenced_vertices = 0;     // input vertices no triangle uses (including those of
                                     // dropped faces only)
  int welded_vertices = 0;           // input vertices merged into an earlier one at the same place
};

// Reads a mesh file. Checks, in order: the extension (UnsupportedFormat), the file
// (FileNotFound, naming the path; TooLarge over options.max_file_bytes), the format's
// header and structure (ParseError for malformed or truncated files, TooLarge over
// max_vertices / max_faces), then the data (NonFiniteVertex for a NaN or infinite
// coordinate, IndexOutOfRange for a face corner that names no vertex, EmptyMesh when
// there is no vertex, no face or no usable triangle).
Mesh load_mesh(const std::string& path, const LoadOptions& options = {}, LoadReport* report = nullptr);
// The same from a file's bytes already in memory; `name` gives the format by its extension
// (and names the data in messages). Nothing is written to disk.
Mesh load_mesh_from_memory(std::string_view data, const std::string& name, const LoadOptions& options = {},
                           LoadReport* report = nullptr);

// Builds a Mesh from a polygon soup already in memory (what load_mesh does after parsing).
// points: #P by 3; polygons: lists of point indices in input order.
//  - Throws EmptyMesh (no point, no polygon, or no usable triangle), NonFiniteVertex (any
//    point), IndexOutOfRange (an index >= #P), TooLarge (more than an int can index).
//  - weld: points that some polygon uses and that have exactly the same coordinates
//    (0.0 == -0.0) become the one with the lowest index.
//  - Each polygon loses consecutive repeated corners (after welding); one with fewer than
//    3 distinct corners is dropped and listed in Mesh::dropped_faces. Polygons with more
//    corners are ear-clipped in the plane of their Newell normal (a convex polygon gives
//    the fan from its first corner; one with no ear left, self-intersecting or without a
//    plane, gives a fan of what remains). Triangles keep the polygon's winding and order.
//  - Mesh::V keeps the points some triangle uses, in input order (Mesh::input_vertex).
Mesh mesh_from_polygons(const std::vector<std::array<double, 3>>& points,
                        const std::vector<std::vector<std::size_t>>& polygons, bool weld, LoadReport* report = nullptr);

// The number of vertices (#V by 3) that lie exactly where a lower-numbered one does: seams a
// file left unwelded (0.0 == -0.0). O(V log V).
int coincident_vertex_count(const RowMatrixX3d& V);

// Writers. Throw Error(IoError) naming the path when the file cannot be written,
// NonFiniteVertex / IndexOutOfRange for a mesh that could not be read back. The write is
// atomic: the data goes to a temporary file in the same folder that is renamed over `path`.
// OBJ coordinates are written with the shortest text that reads back to the same double;
// PLY stores doubles, so both round-trip exactly through load_mesh.
void write_obj(const std::string& path, const RowMatrixX3d& V, const RowMatrixX3i& F);
void write_ply(const std::string& path, const RowMatrixX3d& V, const RowMatrixX3i& F);
// Picks the writer by extension (.obj or .ply, any case); UnsupportedFormat otherwise.
void write_mesh(const std::string& path, const RowMatrixX3d& V, const RowMatrixX3i& F);
void write_seg(const std::string& path, const std::vector<int>& labels);
// The bytes those writers write: `format` "obj" or "ply" (a leading '.' and any case are
// fine; UnsupportedFormat otherwise), and a .seg file's text.
std::string mesh_file_bytes(const std::string& format, const RowMatrixX3d& V, const RowMatrixX3i& F);
std::string seg_file_bytes(const std::vector<int>& labels);
// Reads a .seg file (one integer a line; blank lines are skipped). Throws FileNotFound,
// or ParseError naming the first line that is not an int.
std::vector<int> read_seg(const std::string& path);

// Writes `contents` to `path` atomically (temporary file + rename).
void write_file_atomic(const std::string& path, const std::string& contents);

}  // namespace icutter

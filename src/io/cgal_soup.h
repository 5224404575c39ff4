// Private to src/io: the only door to CGAL's polygon-soup readers (cgal_soup.cpp is the one
// translation unit that includes CGAL, which compiles slowly).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace icutter::io_detail {

enum class SoupFormat { Obj, Off, Ply, Stl };

struct Soup {
  std::vector<std::array<double, 3>> points;
  std::vector<std::vector<std::size_t>> polygons;  // point indices, in file order
};

// Parses `size` bytes at `data` (a whole file, or the normalized text that read_mesh.cpp
// builds for CGAL) with CGAL::IO::read_OBJ / read_OFF / read_PLY / read_STL. Returns false
// when CGAL reports a failure or throws; `error` then says what happened. Does not validate
// the result (indices, finiteness): the caller does.
bool cgal_read_soup(SoupFormat format, const char* data, std::size_t size, Soup& soup, std::string& error);

}  // namespace icutter::io_detail

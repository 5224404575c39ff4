// The CGAL polygon-soup readers, isolated in one translation unit.
//
// CGAL 5.5's readers need a CGAL point type: with std::array<double, 3> as the point
// type read_OBJ (no operator>>), read_OFF and read_PLY (Kernel_traits gives a dummy
// kernel) do not compile, so we read Simple_cartesian<double>::Point_3 and convert.
// The istream overloads of read_OFF and read_PLY default to verbose = true (they print
// to std::cerr); we always pass verbose(false).
#include "cgal_soup.h"

#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Simple_cartesian.h>

#include <exception>
#include <istream>
#include <streambuf>

namespace icutter::io_detail {
namespace {

using Point = CGAL::Simple_cartesian<double>::Point_3;

// A read-only stream over memory that supports seeking (the STL reader rewinds).
class MemoryBuffer : public std::streambuf {
 public:
  MemoryBuffer(const char* data, std::size_t size) {
    char* begin = const_cast<char*>(data);  // never written through: this is an input buffer
    setg(begin, begin, begin + size);
  }

 protected:
  pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override {
    if (!(which & std::ios_base::in)) return pos_type(off_type(-1));
    off_type base = dir == std::ios_base::beg ? 0 : dir == std::ios_base::cur ? gptr() - eback() : egptr() - eback();
    const off_type target = base + off;
    if (target < 0 || target > egptr() - eback()) return pos_type(off_type(-1));
    setg(eback(), eback() + target, egptr());
    return pos_type(target);
  }
  pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
    return seekoff(off_type(pos), std::ios_base::beg, which);
  }
};

}  // namespace

bool cgal_read_soup(SoupFormat format, const char* data, std::size_t size, Soup& soup, std::string& error) {
  MemoryBuffer buffer(data, size);
  std::istream in(&buffer);
  std::vector<Point> points;
  soup.polygons.clear();
  bool ok = false;
  try {
    const auto np = CGAL::parameters::verbose(false);
    switch (format) {
      case SoupFormat::Obj:
        CGAL::IO::set_mode(in, CGAL::IO::ASCII);
        ok = CGAL::IO::read_OBJ(in, points, soup.polygons, np);
        break;
      case SoupFormat::Off:
        CGAL::IO::set_mode(in, CGAL::IO::ASCII);
        ok = CGAL::IO::read_OFF(in, points, soup.polygons, np);
        break;
      case SoupFormat::Ply:
        CGAL::IO::set_mode(in, CGAL::IO::BINARY);
        ok = CGAL::IO::read_PLY(in, points, soup.polygons, np);
        break;
      case SoupFormat::Stl:
        CGAL::IO::set_mode(in, CGAL::IO::BINARY);
        ok = CGAL::IO::read_STL(in, points, soup.polygons, np);
        break;
    }
    if (!ok) error = "the cgal reader rejected the file";
  } catch (const std::exception& e) {  // std::length_error, std::bad_alloc, CGAL::Failure_exception
    ok = false;
    error = std::string("the cgal reader failed: ") + e.what();
    for (char& c : error)
      if (c == '\n' || c == '\r') c = ' ';
  }
  soup.points.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) soup.points[i] = {points[i].x(), points[i].y(), points[i].z()};
  return ok;
}

}  // namespace icutter::io_detail

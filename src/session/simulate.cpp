#include "icutter/simulate.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "icutter/isoline.h"

namespace icutter {

std::vector<GroundTruthPart> ground_truth_parts(const Mesh& mesh, const MeshGeometry& geometry,
                                                const std::vector<int>& triangle_labels, double min_area_fraction,
                                                double max_area_fraction, const std::vector<char>* within,
                                                int max_loops) {
  std::vector<GroundTruthPart> parts;
  const int nf = mesh.face_count();
  if (static_cast<int>(triangle_labels.size()) != nf) return parts;
  const int label_count = nf ? *std::max_element(triangle_labels.begin(), triangle_labels.end()) + 1 : 0;
  double total_area = 0;
  for (int t = 0; t < nf; ++t)
    if (!within || (*within)[t]) total_area += geometry.face_area[t];
  std::vector<int> in_part, outside;
  for (int label = 0; label < label_count; ++label) {
    std::vector<char> mask(nf, 0);
    double area = 0;
    int faces = 0;
    for (int t = 0; t < nf; ++t)
      if (triangle_labels[t] == label && (!within || (*within)[t])) mask[t] = 1, area += geometry.face_area[t], ++faces;
    const double fraction = total_area > 0 ? area / total_area : 0;
    if (faces == 0 || fraction < min_area_fraction || fraction > max_area_fraction) continue;
    auto loops = part_boundary_loops(mesh, geometry.topology, mask, within);
    if (loops.empty() || static_cast<int>(loops.size()) > max_loops) continue;
    // Every edge between the part and the rest must be on those loops (no open chains left out).
    part_edge_face_counts(mesh, geometry.topology, mask, within, in_part, outside);
    std::size_t boundary_edges = 0, loop_edges = 0;
    for (std::size_t e = 0; e < in_part.size(); ++e) boundary_edges += in_part[e] > 0 && outside[e] > 0;
    for (const auto& loop : loops) loop_edges += loop.size();
    if (boundary_edges != loop_edges) continue;
    std::stable_sort(loops.begin(), loops.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
    parts.push_back(GroundTruthPart{label, faces, fraction, std::move(loops)});
  }
  return parts;
}

Stroke roughen_stroke(Stroke s, const StrokeSimulation& options) {
  if (options.end_change != 0 && s.size() >= 3) {
    const std::size_t cut = static_cast<std::size_t>(std::abs(options.end_change) * s.size());
    if (options.end_change < 0 && 2 * cut + 3 < s.size()) {
      s = Stroke(s.begin() + cut, s.end() - cut);
    } else if (options.end_change > 0) {
      const Eigen::Vector2d d0 = (s[0] - s[2]).normalized(), d1 = (s.back() - s[s.size() - 3]).normalized();
      const double step = (s[1] - s[0]).norm() + 1;
      for (std::size_t k = 0; k < cut; ++k)
        s.insert(s.begin(), s.front() + step * d0), s.push_back(s.back() + step * d1);
    }
  }
  if ((options.offset_px != 0 || options.wobble_px != 0) && s.size() >= 2) {
    std::mt19937 rng(options.seed);
    std::uniform_real_distribution<double> phase(0, 2 * M_PI);
    const double p = phase(rng);
    Stroke rough = s;
    for (std::size_t k = 0; k < s.size(); ++k) {
      const Eigen::Vector2d t = (s[std::min(k + 1, s.size() - 1)] - s[k > 0 ? k - 1 : 0]).normalized();
      const Eigen::Vector2d normal(-t.y(), t.x());
      const double a = double(k) / std::max<std::size_t>(1, s.size() - 1);
      rough[k] = s[k] + (options.offset_px + options.wobble_px * std::sin(2 * M_PI * 1.5 * a + p)) * normal;
    }
    s = rough;
  }
  return s;
}

namespace {

// Longest cyclic run of true values; returns (start, length).
std::pair<int, int> longest_run(const std::vector<char>& visible) {
  const int n = static_cast<int>(visible.size());
  int best_start = 0, best_length = 0;
  if (std::all_of(visible.begin(), visible.end(), [](char v) { return v; })) return {0, n};
  for (int start = 0; start < n; ++start) {
    if (!visible[start] || visible[(start + n - 1) % n]) continue;
    int length = 0;
    while (length < n && visible[(start + length) % n]) ++length;
    if (length > best_length) best_start = start, best_length = length;
  }
  return {best_start, best_length};
}

// Which loop points the camera sees (in the image, and the first hit of the ray to the point
// itself within `tolerance` of it), and the pixels of their smoothed points.
std::vector<char> seen_points(const Camera& camera, const RayCaster& raycaster,
                              const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& smooth,
                              double tolerance, const StrokeSimulation& options, std::vector<Eigen::Vector2d>* pixels) {
  const int n = static_cast<int>(points.size());
  std::vector<char> visible(n, 0);
  if (pixels) pixels->assign(n, Eigen::Vector2d::Zero());
  for (int k = 0; k < n; ++k) {
    // The hand draws the smoothed point; the boundary point itself is what must be seen
    // (the ray through the smoothed one grazes the surface near a silhouette).
    auto px = camera.project(smooth[k]), at = camera.project(points[k]);
    if (!px || px->x() < 0 || px->y() < 0 || px->x() > options.width || px->y() > options.height || !at) continue;
    if (pixels) (*pixels)[k] = *px;
    auto hit = raycaster.first_hit(camera.ray(at->x(), at->y()));
    visible[k] = hit && (hit->point - points[k]).norm() < tolerance;
  }
  return visible;
}

// The longest arc of the loop (its points, and the same smoothed as a hand draws) that the
// camera sees, in pixels, and how many loop points it holds; nullopt when it has fewer than
// 4 points or 30 px. `seen_before` (optional): the points a first view showed, which count
// as not visible.
std::optional<std::pair<Stroke, int>> visible_arc(const Camera& camera, const RayCaster& raycaster,
                                                  const std::vector<Eigen::Vector3d>& points,
                                                  const std::vector<Eigen::Vector3d>& smooth, double tolerance,
                                                  const StrokeSimulation& options,
                                                  const std::vector<char>* seen_before) {
  const int n = static_cast<int>(points.size());
  std::vector<Eigen::Vector2d> pixels;
  std::vector<char> visible = seen_points(camera, raycaster, points, smooth, tolerance, options, &pixels);
  if (seen_before)
    for (int k = 0; k < n; ++k) visible[k] = visible[k] && !(*seen_before)[k];
  const auto [start, length] = longest_run(visible);
  if (length < 4) return std::nullopt;
  Stroke stroke;
  for (int k = 0; k < length; ++k) stroke.push_back(pixels[(start + k) % n]);
  double pixel_length = 0;
  for (std::size_t k = 1; k < stroke.size(); ++k) pixel_length += (stroke[k] - stroke[k - 1]).norm();
  if (pixel_length < 30) return std::nullopt;
  return std::make_pair(std::move(stroke), length);
}

}  // namespace

std::optional<SimulatedStrokes> simulate_strokes(const Mesh& mesh, const RayCaster& raycaster,
                                                 const std::vector<std::vector<int>>& loops,
                                                 const StrokeSimulation& options) {
  if (loops.empty()) return std::nullopt;
  for (const auto& loop : loops)
    if (loop.size() < 3) return std::nullopt;
  // The loops' points, and each loop's points smoothed as a hand draws: a moving average
  // over the loop's zig-zag of mesh edges.
  std::vector<std::vector<Eigen::Vector3d>> points(loops.size()), smooth(loops.size());
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  int total = 0;
  for (std::size_t l = 0; l < loops.size(); ++l) {
    const int n = static_cast<int>(loops[l].size());
    points[l].resize(n);
    for (int k = 0; k < n; ++k) centre += points[l][k] = mesh.V.row(loops[l][k]).transpose();
    total += n;
    smooth[l].resize(n);
    const int half = std::min(3, (n - 1) / 2);
    for (int k = 0; k < n; ++k) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int d = -half; d <= half; ++d) sum += points[l][((k + d) % n + n) % n];
      smooth[l][k] = sum / (2 * half + 1);
    }
  }
  centre /= total;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double radius = 0;
  for (const auto& loop : points)
    for (const auto& p : loop)
      cov += (p - centre) * (p - centre).transpose(), radius = std::max(radius, (p - centre).norm());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d axis = eig.eigenvectors().col(0);  // the loops' best-fit plane normal
  const Eigen::Vector3d u = eig.eigenvectors().col(2), v = eig.eigenvectors().col(1);
  // The loops' own edge length, not the mesh's mean: on a mesh whose triangles differ in
  // size (a fine ankle on a coarse body, a bearing's cap ringed by long slivers) the mean
  // would keep the camera far from a small loop and let the tolerance below span a thin
  // limb, so that the hidden half of its loop passed for visible and the stroke ran round
  // both sides of it.
  double loop_edge = 0;
  for (const auto& loop : points)
    for (std::size_t k = 0; k < loop.size(); ++k) loop_edge += (loop[(k + 1) % loop.size()] - loop[k]).norm();
  loop_edge /= total;
  const double tolerance = 2.5 * loop_edge;

  std::vector<std::vector<char>> seen_first(loops.size());  // by options.turn_from
  if (options.turn_from)
    for (std::size_t l = 0; l < loops.size(); ++l)
      seen_first[l] = seen_points(*options.turn_from, raycaster, points[l], smooth[l], tolerance, options, nullptr);
  std::optional<SimulatedStrokes> best;
  int best_visible = 0;
  // From the side first (near the loops' plane, as a person looks at a neck); only when no
  // side view shows every loop, from steeper above and below.
  const std::vector<std::vector<int>> elevation_rounds =
      options.steep_views ? std::vector<std::vector<int>>{{0, 25, -25}, {50, -50, 75, -75}}
                          : std::vector<std::vector<int>>{{0, 25, -25}};
  for (std::size_t round = 0; round < elevation_rounds.size() && !best; ++round)
    for (double fill : {options.fill, options.fill / 2}) {
      // Close enough that the loops fill the view, but not so close that their edges grow
      // past max_edge_px: the sampling window (25 to 50 px) must span several edges.
      const double tan_half = std::tan(options.fov_y_deg * M_PI / 360.0);
      const double distance =
          std::max(radius / tan_half / fill, loop_edge * options.height / (2 * tan_half * options.max_edge_px));
      for (int elevation : elevation_rounds[round]) {
        for (int step = 0; step < 12; ++step) {
          const double angle = step * M_PI / 6;
          const double el = elevation * M_PI / 180;
          const Eigen::Vector3d dir =
              (std::cos(el) * (std::cos(angle) * u + std::sin(angle) * v) + std::sin(el) * axis).normalized();
          const Eigen::Vector3d eye = centre + distance * dir;
          // A camera inside the mesh sees the back of a face first: no view.
          if (auto hit = raycaster.first_hit({eye, -dir})) {
            const Eigen::Vector3d a = mesh.V.row(mesh.F(hit->face, 0)), b = mesh.V.row(mesh.F(hit->face, 1)),
                                  c = mesh.V.row(mesh.F(hit->face, 2));
            if ((b - a).cross(c - a).dot(-dir) > 0) continue;
          }
          Camera camera = Camera::look_at(options.width, options.height, eye, centre, axis, options.fov_y_deg);
          // Every loop needs a visible arc; the view showing the most loop points wins.
          SimulatedStrokes view{camera, {}, 1};
          int visible_points = 0;
          for (std::size_t l = 0; l < loops.size(); ++l) {
            auto arc = visible_arc(camera, raycaster, points[l], smooth[l], tolerance, options,
                                   options.turn_from ? &seen_first[l] : nullptr);
            if (!arc) break;
            view.strokes.push_back(std::move(arc->first));
            view.visible_fraction = std::min(view.visible_fraction, double(arc->second) / points[l].size());
            visible_points += arc->second;
          }
          if (view.strokes.size() != loops.size() || visible_points <= best_visible) continue;
          best_visible = visible_points;
          best = std::move(view);
        }
      }
      if (best) break;
    }
  if (!best) return best;
  for (std::size_t l = 0; l < best->strokes.size(); ++l) {
    StrokeSimulation rough = options;
    rough.seed = options.seed + static_cast<unsigned>(l);  // each stroke its own wobble
    best->strokes[l] = roughen_stroke(std::move(best->strokes[l]), rough);
  }
  return best;
}

std::optional<SimulatedStroke> simulate_stroke(const Mesh& mesh, const RayCaster& raycaster,
                                               const std::vector<int>& loop, const StrokeSimulation& options) {
  auto views = simulate_strokes(mesh, raycaster, {loop}, options);
  if (!views) return std::nullopt;
  return SimulatedStroke{views->camera, std::move(views->strokes[0]), views->visible_fraction};
}

}  // namespace icutter

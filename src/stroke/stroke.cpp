#include "icutter/stroke.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <unordered_set>

#include "icutter/status.h"

namespace icutter {

namespace {

bool usable_pixel(const Eigen::Vector2d& p) {
  return p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxStrokePixel;
}

}  // namespace

std::vector<Eigen::Vector2d> resample_polyline(const Stroke& stroke, double spacing) {
  std::vector<Eigen::Vector2d> points;
  for (const Eigen::Vector2d& p : stroke)
    if (usable_pixel(p) && (points.empty() || p != points.back())) points.push_back(p);
  if (points.size() <= 1 || !(spacing > 0)) return points;
  std::vector<Eigen::Vector2d> samples{points.front()};
  double carried = 0;  // arc length since the last sample
  for (std::size_t k = 1; k < points.size(); ++k) {
    const Eigen::Vector2d a = points[k - 1], b = points[k];
    const double length = (b - a).norm();
    double at = spacing - carried;  // distance along this segment of the next sample
    while (at <= length) {
      samples.push_back(a + (b - a) * (at / length));
      at += spacing;
    }
    carried = length - (at - spacing);
  }
  return samples;
}

namespace {

struct Projection {
  int vertex = -1;
  int face = -1;
};

Projection project(const SamplingContext& context, const Eigen::Vector2d& pixel) {
  if (!pixel.allFinite()) return {};
  auto hit = context.raycaster->first_hit(context.camera->ray(pixel.x(), pixel.y()));
  if (!hit) return {};
  return {hit->nearest_vertex, hit->face};
}

}  // namespace

int across_outline(const Mesh& mesh, const EdgeTopology& topology, int face, const Eigen::Vector3d& centre,
                   int present) {
  const int nf = mesh.face_count();
  if (face < 0 || face >= nf || present < 0 || present >= mesh.vertex_count() || topology.face_edges.rows() != nf ||
      !centre.allFinite())
    return -1;
  const Eigen::Vector3d from = mesh.V.row(present).transpose();
  const double radius = (centre - from).norm();
  if (!(radius > 0) || !std::isfinite(radius)) return -1;
  const auto within = [&](int v) { return (mesh.V.row(v).transpose() - centre).norm() <= radius; };
  constexpr std::size_t kMaxFaces = 4096;
  std::vector<std::pair<int, int>> queue{{face, 0}};  // (face, rings from `face`)
  std::unordered_set<int> reached{face};
  int best = -1;
  double best_distance = radius;  // farther from `present` than the stroke point is
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const auto [f, ring] = queue[q];
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      if (v == present || (ring > 1 && !within(v))) continue;  // rings 0, 1: faces larger than the radius
      const double d = (mesh.V.row(v).transpose() - from).norm();
      if (d > best_distance) best = v, best_distance = d;
    }
    for (int k = 0; k < 3; ++k) {
      const int e = topology.face_edges(f, k);
      if (ring > 0 && !within(topology.edges(e, 0)) && !within(topology.edges(e, 1))) continue;
      for (int j = topology.edge_face_start[e]; j < topology.edge_face_start[e + 1]; ++j)
        if (reached.size() < kMaxFaces && reached.insert(topology.edge_faces[j]).second)
          queue.emplace_back(topology.edge_faces[j], ring + 1);
    }
  }
  return best;
}

std::vector<StrokeSample> sample_strokes(const std::vector<Stroke>& strokes, const SamplingContext& context,
                                         const SamplingOptions& options) {
  std::vector<StrokeSample> samples;
  const int m = options.m;
  // Strokes longer than max_samples * d_st in all are sampled more sparsely (bounded work).
  if (strokes.size() > static_cast<std::size_t>(std::max(1, options.max_samples)))
    throw Error(Status::TooLarge, std::to_string(strokes.size()) + " strokes in one cut; at most " +
                                      std::to_string(options.max_samples) + " (SamplingOptions::max_samples)");
  std::vector<std::vector<Eigen::Vector2d>> cleaned(strokes.size());
  double length = 0;
  for (std::size_t s = 0; s < strokes.size(); ++s) {
    cleaned[s] = resample_polyline(strokes[s], 0);
    for (std::size_t k = 1; k < cleaned[s].size(); ++k) length += (cleaned[s][k] - cleaned[s][k - 1]).norm();
  }
  const int budget = std::max(1, options.max_samples - static_cast<int>(strokes.size()));
  const double spacing = std::max(options.d_st, length / budget);
  if (context.stroke_cameras && !context.stroke_cameras->empty() && context.stroke_cameras->size() != strokes.size())
    throw Error(Status::InvalidCutFile, std::to_string(context.stroke_cameras->size()) + " stroke cameras for " +
                                            std::to_string(strokes.size()) + " strokes");
  for (int s = 0; s < static_cast<int>(strokes.size()); ++s) {
    SamplingContext in_view = context;  // the view stroke s was drawn in
    if (context.stroke_cameras && !context.stroke_cameras->empty()) in_view.camera = &(*context.stroke_cameras)[s];
    const std::vector<Eigen::Vector2d> points = resample_polyline(cleaned[s], spacing);
    const int n = static_cast<int>(points.size());
    const std::size_t first = samples.size();
    // retreat > 0: a pair point whose ray misses moves toward the stroke point (SamplingOptions).
    const auto sample_stroke = [&](int retreat) {
      Eigen::Vector2d previous_normal = Eigen::Vector2d::Zero();
      for (int i = 0; i < n; ++i) {
        StrokeSample sample;
        sample.stroke = s;
        sample.pixel = points[i];
        if (n < 2) {
          sample.dropped_because = "the stroke is a single point: it has no direction";
          samples.push_back(sample);
          continue;
        }
        // N_i: the tangent (central differences) turned by 90 degrees.
        const Eigen::Vector2d tangent = (points[std::min(i + 1, n - 1)] - points[std::max(i - 1, 0)]).normalized();
        sample.normal = Eigen::Vector2d(-tangent.y(), tangent.x());
        // Where the stroke turns back on itself (a scribble back and forth), the tangent
        // flips: keep the foreground on the same side instead of swapping it at each turn.
        if (sample.normal.dot(previous_normal) < 0) sample.normal = -sample.normal;
        if (sample.normal.allFinite() && sample.normal.squaredNorm() > 0.5) previous_normal = sample.normal;
        const Projection centre = project(in_view, sample.pixel);
        sample.vertex = centre.vertex;
        sample.face = centre.face;
        const bool concave = centre.vertex >= 0 && (*context.concave)[centre.vertex];
        sample.d_nr = concave ? options.d_nr_concave : options.d_nr_convex;
        // Feature point: the window sample of least negative kmin; ties go to the smallest |j|.
        int k = 0;
        if (options.feature_rule != FeaturePointRule::None) {
          double best = 0;
          for (int step = 0; step <= 2 * m; ++step) {
            const int j = (step % 2 == 1) ? -(step + 1) / 2 : step / 2;  // 0, -1, 1, -2, 2, ...
            const Projection p = j == 0 ? centre : project(in_view, sample.pixel + j * sample.d_nr * sample.normal);
            if (p.vertex < 0) continue;
            const double kmin = (*context.kmin)[p.vertex];
            if (kmin < best) best = kmin, k = j;
          }
        }
        sample.k = k;
        const int placed_k = options.feature_rule == FeaturePointRule::WeightOnly ? 0 : k;
        const Eigen::Vector2d feature = sample.pixel + placed_k * sample.d_nr * sample.normal;
        const double d_fb = (m + std::abs(placed_k)) * sample.d_nr;
        sample.foreground_pixel = feature + d_fb * sample.normal;
        sample.background_pixel = feature - d_fb * sample.normal;
        Projection f = project(in_view, sample.foreground_pixel);
        Projection b = project(in_view, sample.background_pixel);
        if (centre.vertex >= 0)
          for (int step = retreat; step >= 1 && (f.vertex < 0 || b.vertex < 0); --step) {
            const double d = d_fb * step / (retreat + 1);
            if (f.vertex < 0) f = project(in_view, sample.foreground_pixel = feature + d * sample.normal);
            if (b.vertex < 0) b = project(in_view, sample.background_pixel = feature - d * sample.normal);
          }
        sample.pair = {f.vertex, b.vertex, 1.0 / (std::abs(k) * sample.d_nr + 0.1)};
        if (f.vertex < 0)
          sample.dropped_because = "the foreground point misses the mesh";
        else if (b.vertex < 0)
          sample.dropped_because = "the background point misses the mesh";
        else if (f.vertex == b.vertex)
          sample.dropped_because = "the foreground and background points project to the same vertex";
        else if ((*context.component_of_vertex)[f.vertex] != (*context.component_of_vertex)[b.vertex])
          sample.dropped_because = "the foreground and background points lie on different components";
        else
          sample.used = true;
        samples.push_back(sample);
      }
    };
    sample_stroke(0);
    const auto used = [](const StrokeSample& x) { return x.used; };
    if (options.retreat_steps > 0 && std::none_of(samples.begin() + first, samples.end(), used)) {
      samples.resize(first);
      sample_stroke(options.retreat_steps);
    }
    if (options.across_outline && context.mesh && context.topology &&
        std::none_of(samples.begin() + first, samples.end(), used))
      for (auto it = samples.begin() + first; it != samples.end(); ++it) {
        StrokeSample& sample = *it;
        const bool f_missing = sample.pair.foreground < 0, b_missing = sample.pair.background < 0;
        if (sample.vertex < 0 || sample.face < 0 || f_missing == b_missing) continue;
        const std::optional<Hit> hit =
            context.raycaster->first_hit(in_view.camera->ray(sample.pixel.x(), sample.pixel.y()));
        if (!hit) continue;
        const int present = f_missing ? sample.pair.background : sample.pair.foreground;
        const int across = across_outline(*context.mesh, *context.topology, hit->face, hit->point, present);
        if (across < 0 || (*context.component_of_vertex)[across] != (*context.component_of_vertex)[present]) continue;
        (f_missing ? sample.pair.foreground : sample.pair.background) = across;
        sample.used = true;
        sample.dropped_because.clear();
      }
  }
  return samples;
}

std::vector<VertexPair> used_pairs(const std::vector<StrokeSample>& samples) {
  std::vector<VertexPair> pairs;
  for (const StrokeSample& s : samples)
    if (s.used) pairs.push_back(s.pair);
  return pairs;
}

// Far from the reference stroke its field is nearly flat, and the pairs of a stroke along
// another boundary loop (a handle's other end) lean either way by their placement: a
// stroke is turned only when most of it (by mu) clearly leans the other way. Measured on
// the full segmentations' strokes along several loops, which are drawn alike: turning on
// the sign of the sum turned some of them (PSB 302: 7 and 8 of 14 pairs against).
constexpr double kTurnShare = 0.75;

std::vector<int> orient_strokes_alike(std::vector<StrokeSample>& samples, const HarmonicSolver& solver) {
  int reference = -1;
  bool others = false;
  for (const StrokeSample& s : samples) {
    if (!s.used) continue;
    if (reference < 0) reference = s.stroke;
    others = others || s.stroke != reference;
  }
  if (!others) return {};
  std::vector<VertexPair> reference_pairs;
  for (const StrokeSample& s : samples)
    if (s.used && s.stroke == reference) reference_pairs.push_back(s.pair);
  std::vector<int> asked;  // the other strokes' pair vertices: the field is needed there only
  for (const StrokeSample& s : samples)
    if (s.used && s.stroke != reference) asked.push_back(s.pair.foreground), asked.push_back(s.pair.background);
  const std::vector<double> values = solver.averaged_field_at(reference_pairs, asked);
  // stroke -> (the mu of its used pairs whose T_f is lower than their T_b, the mu of all)
  std::map<int, std::pair<double, double>> against;
  std::size_t at = 0;
  for (const StrokeSample& s : samples)
    if (s.used && s.stroke != reference) {
      auto& [lower, all] = against[s.stroke];
      lower += values[at] < values[at + 1] ? s.pair.mu : 0.0;
      all += s.pair.mu;
      at += 2;
    }
  std::vector<int> turned;
  for (const auto& [stroke, weights] : against)
    if (weights.first >= kTurnShare * weights.second) turned.push_back(stroke);
  for (StrokeSample& s : samples)
    if (std::binary_search(turned.begin(), turned.end(), s.stroke)) {
      s.normal = -s.normal;
      std::swap(s.foreground_pixel, s.background_pixel);
      std::swap(s.pair.foreground, s.pair.background);
    }
  return turned;
}

void restrict_pairs(std::vector<StrokeSample>& samples, const std::vector<char>& vertex_allowed,
                    const std::string& reason) {
  for (StrokeSample& s : samples)
    if (s.used && (!vertex_allowed[s.pair.foreground] || !vertex_allowed[s.pair.background])) {
      s.used = false;
      s.dropped_because = reason;
    }
}

std::vector<std::vector<Eigen::Vector3d>> stroke_surface_lines(const Mesh& mesh,
                                                               const std::vector<StrokeSample>& samples,
                                                               double max_gap) {
  std::vector<std::vector<Eigen::Vector3d>> lines;
  std::vector<Eigen::Vector3d> line;
  int line_stroke = -1;
  auto end_line = [&] {
    if (!line.empty()) lines.push_back(std::move(line));
    line.clear();
  };
  for (const StrokeSample& s : samples) {
    if (s.vertex < 0 || s.vertex >= mesh.vertex_count()) {
      end_line();
      continue;
    }
    const Eigen::Vector3d p = mesh.V.row(s.vertex).transpose();
    if (!line.empty() && (s.stroke != line_stroke || !((p - line.back()).norm() <= max_gap))) end_line();
    line.push_back(p);
    line_stroke = s.stroke;
  }
  end_line();
  return lines;
}

}  // namespace icutter

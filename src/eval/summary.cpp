// Aggregates of an evaluation: per method, per category, over stroke variants (eval.h).
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <tuple>

#include "eval_internal.h"
#include "icutter/eval.h"
#include "icutter/psb.h"

namespace icutter {

std::string detail::fixed(double x, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << x;
  return s.str();
}

namespace {

using detail::fixed;

double median(std::vector<double> x) {
  if (x.empty()) return 0;
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n % 2 ? x[n / 2] : (x[n / 2 - 1] + x[n / 2]) / 2;
}

// The mean of the finite values; 0 when there is none.
double finite_mean(const std::vector<double>& x) {
  double sum = 0;
  int n = 0;
  for (double v : x)
    if (std::isfinite(v)) sum += v, ++n;
  return n ? sum / n : 0;
}

}  // namespace

std::vector<MethodSummary> summarize(const EvalResults& results) {
  std::vector<MethodSummary> out;
  for (std::size_t m = 0; m < results.methods.size(); ++m) {
    MethodSummary s;
    s.method = results.methods[m];
    std::vector<double> ious, rand_errors, cds;
    std::map<std::string, std::pair<int, int>> per_category;
    std::map<std::tuple<int, int, int>, std::vector<double>> by_part;  // (model, human, label) -> IoU per variant
    for (const StrokeCase& c : results.cases) {
      const MethodOutcome& o = c.outcomes[m];
      const bool ok = o.error.empty() && o.iou >= 0.9;
      ++s.cases;
      s.successes += ok;
      s.errors += !o.error.empty();
      ious.push_back(o.iou);
      rand_errors.push_back(o.rand_error);
      cds.push_back(o.cut_discrepancy);
      per_category[c.category].first += ok;
      per_category[c.category].second += 1;
      by_part[{c.model, c.human, c.label}].push_back(o.iou);
      if (!ok && o.best_isoline > 0) (o.best_iou >= 0.9 ? s.choice_failures : s.field_failures) += 1;
      s.hidden_failures += !ok && o.seen_iou >= 0.9;
      s.other_human_failures += !ok && o.other_human_iou >= 0.9;
      s.naive_cuts += o.error.empty() && o.naive_field;
      s.naive_successes += ok && o.naive_field;
      if (o.iou_two_strokes >= 0) {
        s.successes_two_strokes = std::max(s.successes_two_strokes, 0) + (o.iou_two_strokes >= 0.9);
        s.without_second_view += !ok && !c.second_view;
      }
    }
    s.success = s.cases ? double(s.successes) / s.cases : 0;
    s.median_iou = median(ious);
    s.mean_rand_error = finite_mean(rand_errors);
    s.mean_cut_discrepancy = finite_mean(cds);
    double category_sum = 0;
    for (const std::string& name : psb_categories())
      if (per_category.count(name)) {
        s.per_category.emplace_back(name, per_category[name]);
        category_sum += double(per_category[name].first) / per_category[name].second;
      }
    s.balanced = s.per_category.empty() ? 0 : category_sum / s.per_category.size();
    double range = 0;
    int consistent = 0;
    for (const auto& [key, v] : by_part) {
      const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
      range += *hi - *lo;
      consistent += (*lo >= 0.9) == (*hi >= 0.9);
    }
    s.parts = static_cast<int>(by_part.size());
    s.mean_iou_range = s.parts ? range / s.parts : 0;
    s.parts_consistent = s.parts ? double(consistent) / s.parts : 0;
    out.push_back(std::move(s));
  }
  return out;
}

FullSummary summarize_full(const EvalResults& results, const std::string& category) {
  FullSummary f;
  std::vector<double> ri, cd, hd, gce, lce, all, plan, tiny, loops, view, unbounded;
  for (const FullSegmentation& s : results.full) {
    if (!category.empty() && s.category != category) continue;
    ++f.segmentations;
    f.planned += s.planned;
    f.made += s.made;
    f.segments += s.segments;
    ri.push_back(s.scores.rand_index_error);
    cd.push_back(s.scores.cut_discrepancy);
    hd.push_back(s.scores.hamming.distance);
    gce.push_back(s.scores.consistency.global);
    lce.push_back(s.scores.consistency.local);
    all.push_back(s.rand_error_all_humans);
    plan.push_back(s.plan_rand_error);
    tiny.push_back(s.left_tiny);
    loops.push_back(s.left_several_loops);
    view.push_back(s.left_without_view);
    unbounded.push_back(s.left_unbounded);
  }
  f.rand_error = finite_mean(ri);
  f.cut_discrepancy = finite_mean(cd);
  f.hamming = finite_mean(hd);
  f.gce = finite_mean(gce);
  f.lce = finite_mean(lce);
  f.rand_error_all_humans = finite_mean(all);
  f.plan_rand_error = finite_mean(plan);
  f.left_tiny = finite_mean(tiny);
  f.left_several_loops = finite_mean(loops);
  f.left_without_view = finite_mean(view);
  f.left_unbounded = finite_mean(unbounded);
  std::vector<double> humans;
  for (const ModelInfo& m : results.models)
    if (m.humans > 1 && (category.empty() || m.category == category)) humans.push_back(m.human_rand_error);
  f.human_rand_error = finite_mean(humans);
  return f;
}

std::string summary_markdown(const EvalResults& results) {
  const std::vector<MethodSummary> methods = summarize(results);
  std::ostringstream out;
  out << "| method | success (IoU >= 0.9) | category-balanced | median IoU | mean 1-RI | mean CD | errors | IoU range "
         "over variants | parts all-or-none |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const MethodSummary& s : methods)
    out << "| " << s.method << " | " << fixed(100 * s.success, 1) << "% (" << s.successes << "/" << s.cases << ") | "
        << fixed(100 * s.balanced, 1) << "% | "
        << fixed(s.median_iou, 5) << " | " << fixed(s.mean_rand_error, 4) << " | " << fixed(s.mean_cut_discrepancy, 3)
        << " | " << s.errors << " | " << fixed(s.mean_iou_range, 3) << " | " << fixed(100 * s.parts_consistent, 1)
        << "% of " << s.parts << " |\n";
  for (const MethodSummary& s : methods) {
    if (s.successes_two_strokes < 0) continue;
    out << "\nWith a second stroke after a failure (" << s.method
        << ", the model turned to the part of the boundary the first view hid, both strokes in one cut): "
        << fixed(100.0 * s.successes_two_strokes / std::max(1, s.cases), 1) << "% (" << s.successes_two_strokes << "/"
        << s.cases << ") reach IoU 0.9 within two strokes; " << s.without_second_view
        << " failures had no other view of the boundary.\n";
  }
  for (const MethodSummary& s : methods)
    if (s.naive_cuts > 0 && s.naive_cuts < s.cases - s.errors)  // both fields made cuts
      out << "\n"
          << s.method << ": the naive field's candidates scored higher and made " << s.naive_cuts << " of the "
          << s.cases - s.errors << " cuts (" << fixed(100.0 * s.naive_successes / s.naive_cuts, 1)
          << "% of them succeed; the averaged field's "
          << fixed(100.0 * (s.successes - s.naive_successes) / std::max(1, s.cases - s.errors - s.naive_cuts), 1)
          << "%).\n";
  // The people's own agreement, part by part: the segments followed that another person made too.
  std::map<std::tuple<int, int, int>, double> truth_other;  // (model, human, label) -> its IoU
  for (const StrokeCase& c : results.cases)
    if (c.truth_other_iou >= 0) truth_other[{c.model, c.human, c.label}] = c.truth_other_iou;
  int made_by_another = 0;
  for (const auto& [part, value] : truth_other) made_by_another += value >= 0.9;
  for (const MethodSummary& s : methods)
    if (s.choice_failures + s.field_failures > 0)
      out << "\nFailures of " << s.method << " diagnosed (every candidate isoline tried): " << s.choice_failures
          << " where a candidate reaches IoU 0.9 but another was chosen, " << s.field_failures << " where none does, "
          << s.errors << " without a cut. The best candidate reaches IoU 0.9 on "
          << fixed(100.0 * (s.successes + s.choice_failures) / std::max(1, s.cases), 1)
          << "% of the strokes: no choice among these isolines can do better. " << s.hidden_failures
          << " of the failures are right (IoU >= 0.9) on the triangles the user sees: there the cut goes wrong "
             "on the side no stroke covers. "
          << s.other_human_failures
          << " of the failures are a segment another person made (IoU >= 0.9 with a segment of one of the model's "
             "other human segmentations)."
          << (truth_other.empty() ? ""
                                  : " Between the people themselves: of the " + std::to_string(truth_other.size()) +
                                        " parts followed, " + std::to_string(made_by_another) + " (" +
                                        fixed(100.0 * made_by_another / truth_other.size(), 1) +
                                        "%) are a segment another person made too (the same test).")
          << "\n";
  if (!methods.empty()) {
    out << "\nSuccess per category:\n\n| category |";
    for (const MethodSummary& s : methods) out << " " << s.method << " |";
    out << "\n|---|";
    for (std::size_t m = 0; m < methods.size(); ++m) out << "---|";
    out << "\n";
    for (std::size_t c = 0; c < methods[0].per_category.size(); ++c) {
      out << "| " << methods[0].per_category[c].first << " |";
      for (const MethodSummary& s : methods) {
        const auto [ok, n] = s.per_category[c].second;
        out << " " << fixed(100.0 * ok / std::max(1, n), 0) << "% (" << ok << "/" << n << ") |";
      }
      out << "\n";
    }
  }
  if (!results.full.empty()) {
    const FullSummary f = summarize_full(results);
    out << "\nFull segmentation (" << results.methods[0]
        << ", one cut per segment, a stroke along each of its boundary loops, " << f.segmentations
        << " human segmentations, " << f.made << " of " << f.planned << " planned cuts made):\n\n"
        << "| | 1-RI | CD | Hamming | GCE | LCE |\n|---|---|---|---|---|---|\n"
        << "| rebuilt vs the segmentation it follows | " << fixed(f.rand_error, 4) << " | "
        << fixed(f.cut_discrepancy, 3) << " | " << fixed(f.hamming, 4) << " | " << fixed(f.gce, 4) << " | "
        << fixed(f.lce, 4) << " |\n"
        << "| rebuilt vs every human of the model | " << fixed(f.rand_error_all_humans, 4) << " | | | | |\n"
        << "| human vs human (mean over the models) | " << fixed(f.human_rand_error, 4) << " | | | | |\n"
        << "| the plan's floor: every planned cut exact, the rest one region | " << fixed(f.plan_rand_error, 4)
        << " | | | | |\n";
    // Per category: where the rebuilt segmentations fall short of people, and why.
    out << "\nPer category (means over the segmentations; uncut: the area left uncut besides the largest "
           "segment, because it is tiny, has too many boundary loops or open chains, has no view of every loop, "
           "or has no boundary at all):\n\n"
           "| category | segmentations | segments | cuts planned | 1-RI rebuilt | plan's floor | human vs human | "
           "uncut: tiny | uncut: loops | uncut: no view | uncut: no boundary |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const std::string& name : psb_categories()) {
      const FullSummary c = summarize_full(results, name);
      if (c.segmentations == 0) continue;
      const double n = c.segmentations;
      out << "| " << name << " | " << c.segmentations << " | " << fixed(c.segments / n, 1) << " | "
          << fixed(c.planned / n, 1) << " | " << fixed(c.rand_error, 4) << " | " << fixed(c.plan_rand_error, 4) << " | "
          << fixed(c.human_rand_error, 4) << " | " << fixed(100 * c.left_tiny, 1) << "% | "
          << fixed(100 * c.left_several_loops, 1) << "% | " << fixed(100 * c.left_without_view, 1) << "% | "
          << fixed(100 * c.left_unbounded, 1) << "% |\n";
    }
  }
  return out.str();
}

std::string summary_line(const EvalResults& results) {
  const std::vector<MethodSummary> methods = summarize(results);
  const MethodSummary s = methods.empty() ? MethodSummary{} : methods[0];
  return "psb: success=" + fixed(s.success, 3) + " medianIoU=" + fixed(s.median_iou, 3) +
         " RIerr=" + fixed(s.mean_rand_error, 4) + " cases=" + std::to_string(s.cases) +
         " failures=" + std::to_string(s.cases - s.successes) + " balanced=" + fixed(s.balanced, 3);
}

}  // namespace icutter

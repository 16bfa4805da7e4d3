#include "libs/trajectory_eval/association.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"

namespace signmap::trajectory_eval {
namespace {

// evo's matching_time_indices: for each stamp of `a`, the first index of the
// minimum |b + offset_b - a| (numpy argmin), kept when within max_diff.
std::vector<std::pair<size_t, size_t>> NearestMatches(const std::vector<double>& a,
                                                      const std::vector<double>& b, double offset_b,
                                                      double max_diff) {
  std::vector<double> shifted(b);
  for (double& t : shifted) t += offset_b;
  const bool sorted = std::is_sorted(shifted.begin(), shifted.end());
  std::vector<std::pair<size_t, size_t>> out;
  for (size_t i = 0; i < a.size(); ++i) {
    size_t best = 0;
    double best_diff = std::abs(shifted[0] - a[i]);
    if (sorted) {
      // |s - t| falls then rises along sorted s, so the minimum is at the
      // last stamp below t or the first at/above it; on equal stamps argmin
      // takes the first of the run.
      const size_t k = std::lower_bound(shifted.begin(), shifted.end(), a[i]) - shifted.begin();
      best = k < shifted.size() ? k : k - 1;
      best_diff = std::abs(shifted[best] - a[i]);
      if (k > 0) {
        size_t below =
            std::lower_bound(shifted.begin(), shifted.end(), shifted[k - 1]) - shifted.begin();
        const double d = std::abs(shifted[below] - a[i]);
        if (d <= best_diff) {
          best = below;
          best_diff = d;
        }
      }
    } else {
      // Unsorted stamps (accepted by evo): the literal O(N·M) scan.
      for (size_t j = 1; j < shifted.size(); ++j) {
        const double d = std::abs(shifted[j] - a[i]);
        if (d < best_diff) {
          best_diff = d;
          best = j;
        }
      }
    }
    if (best_diff <= max_diff) out.emplace_back(i, best);
  }
  return out;
}

std::vector<IndexPair> EvoNearest(const Trajectory& ref, const Trajectory& est,
                                  const AssociationOptions& options) {
  std::vector<IndexPair> pairs;
  // evo: the second trajectory (estimate) is "longer" only when strictly longer.
  if (est.size() > ref.size()) {
    for (const auto& [i, j] :
         NearestMatches(ref.stamps_s, est.stamps_s, options.offset_s, options.max_diff_s)) {
      pairs.push_back({i, j});
    }
  } else {
    for (const auto& [i, j] :
         NearestMatches(est.stamps_s, ref.stamps_s, -options.offset_s, options.max_diff_s)) {
      pairs.push_back({j, i});
    }
  }
  return pairs;
}

std::vector<IndexPair> OneToOne(const Trajectory& ref, const Trajectory& est,
                                const AssociationOptions& options) {
  // Candidate search on a sorted copy of the estimate's stamps.
  std::vector<size_t> order(est.size());
  for (size_t j = 0; j < order.size(); ++j) order[j] = j;
  std::vector<double> shifted(est.stamps_s);
  for (double& t : shifted) t += options.offset_s;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t x, size_t y) { return shifted[x] < shifted[y]; });
  std::vector<double> sorted(order.size());
  for (size_t k = 0; k < order.size(); ++k) sorted[k] = shifted[order[k]];

  std::vector<std::tuple<double, size_t, size_t>> candidates;  // |Δt|, ref, est
  for (size_t i = 0; i < ref.size(); ++i) {
    const double t = ref.stamps_s[i];
    auto k =
        std::lower_bound(sorted.begin(), sorted.end(), t - options.max_diff_s) - sorted.begin();
    for (; k < static_cast<ptrdiff_t>(sorted.size()) && sorted[k] <= t + options.max_diff_s; ++k) {
      const double d = std::abs(t - sorted[k]);
      if (d < options.max_diff_s) candidates.emplace_back(d, i, order[k]);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> ref_used(ref.size(), false), est_used(est.size(), false);
  std::vector<IndexPair> pairs;
  for (const auto& [d, i, j] : candidates) {
    if (ref_used[i] || est_used[j]) continue;
    ref_used[i] = est_used[j] = true;
    pairs.push_back({i, j});
  }
  std::sort(pairs.begin(), pairs.end(), [&](const IndexPair& x, const IndexPair& y) {
    return std::make_pair(ref.stamps_s[x.ref], x.ref) < std::make_pair(ref.stamps_s[y.ref], y.ref);
  });
  return pairs;
}

}  // namespace

absl::Status AssociationOptions::Validate() const {
  if (!std::isfinite(max_diff_s) || max_diff_s < 0) {
    return absl::InvalidArgumentError(absl::StrCat("max_diff_s must be >= 0, got ", max_diff_s));
  }
  if (!std::isfinite(offset_s)) return absl::InvalidArgumentError("offset_s is not finite");
  return absl::OkStatus();
}

absl::StatusOr<std::vector<IndexPair>> MatchStamps(const Trajectory& ref, const Trajectory& est,
                                                   const AssociationOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  RETURN_IF_ERROR(ref.Validate());
  RETURN_IF_ERROR(est.Validate());
  if (!ref.has_stamps() || !est.has_stamps()) {
    return absl::InvalidArgumentError("time association needs stamps on both trajectories");
  }
  if (ref.empty() || est.empty()) return std::vector<IndexPair>{};
  return options.method == AssociationMethod::kEvoNearest ? EvoNearest(ref, est, options)
                                                          : OneToOne(ref, est, options);
}

absl::StatusOr<AssociatedTrajectories> Associate(const Trajectory& ref, const Trajectory& est,
                                                 const AssociationOptions& options) {
  RETURN_IF_ERROR(ref.Validate());
  RETURN_IF_ERROR(est.Validate());
  AssociatedTrajectories out;
  if (ref.has_stamps() && est.has_stamps()) {
    ASSIGN_OR_RETURN(out.pairs, MatchStamps(ref, est, options));
    if (out.pairs.empty()) {
      return absl::FailedPreconditionError(
          absl::StrCat("found no matching timestamps between reference (", ref.size(),
                       " poses) and estimate (", est.size(), " poses) with max. time diff ",
                       options.max_diff_s, " s and time offset ", options.offset_s, " s"));
    }
  } else {
    if (ref.size() != est.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat("trajectories without stamps are paired by index and need the same "
                       "number of poses: reference ",
                       ref.size(), ", estimate ", est.size()));
    }
    if (ref.empty()) return absl::InvalidArgumentError("empty trajectories");
    for (size_t i = 0; i < ref.size(); ++i) out.pairs.push_back({i, i});
  }
  std::vector<size_t> ref_ids, est_ids;
  for (const IndexPair& p : out.pairs) {
    ref_ids.push_back(p.ref);
    est_ids.push_back(p.est);
  }
  out.ref = ref.Subset(ref_ids);
  out.est = est.Subset(est_ids);
  return out;
}

}  // namespace signmap::trajectory_eval

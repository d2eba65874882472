// TuneViewMapping: the discrete mapping's k and the shrinkage, chosen by leaving one group of
// training poses out at a time.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "posecast/viewpoint/view_model.h"

namespace posecast {
namespace {

// a failed view (NaN) scores as a 1 m error: choosing it is as bad as it gets
double Scored(float e) { return std::isnan(e) ? 1.0 : e; }

}  // namespace

StatusOr<MappingValidation> TuneViewMapping(ViewModel* model, const std::vector<int>& group) {
  const int n = model->rows();
  const int c = model->grid.size();
  if (static_cast<int>(group.size()) != n)
    return InvalidArgumentError("mapping validation: one group per training pose");
  std::vector<int> groups = group;
  std::sort(groups.begin(), groups.end());
  groups.erase(std::unique(groups.begin(), groups.end()), groups.end());
  if (groups.size() < 2)
    return InvalidArgumentError(
        "mapping validation needs training poses of two sequences at "
        "least (one is left out at a time)");
  const Eigen::MatrixXf& e = model->errors;
  MappingValidation v;
  // front, best fixed, oracle
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(c);
  for (int i = 0; i < n; ++i) {
    double lo = std::numeric_limits<double>::infinity();
    for (int j = 0; j < c; ++j) {
      mean[j] += Scored(e(i, j)) / n;
      lo = std::min(lo, Scored(e(i, j)));
    }
    v.front_m += Scored(e(i, 0)) / n;
    v.oracle_m += lo / n;
  }
  v.best_fixed_m = mean.minCoeff();
  // pairwise descriptor distances, once
  Eigen::MatrixXd d2(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      d2(i, j) = (model->descriptors.row(i) - model->descriptors.row(j)).squaredNorm();
  const int ks[] = {1, 3, 5, 10, 20, 40};
  const double shrinks[] = {0, 0.25, 0.5, 0.75, 1};
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> order(n);
  for (int k : ks) {
    // per pose: the mean row of its k nearest poses of other groups, and the others' mean row
    std::vector<Eigen::VectorXd> near(n), rest(n);
    for (int i = 0; i < n; ++i) {
      order.resize(n);
      std::iota(order.begin(), order.end(), 0);
      order.erase(
          std::remove_if(order.begin(), order.end(), [&](int j) { return group[j] == group[i]; }),
          order.end());
      const int kk = std::min<int>(k, static_cast<int>(order.size()));
      std::partial_sort(order.begin(), order.begin() + kk, order.end(), [&](int a, int b) {
        return d2(i, a) < d2(i, b) || (d2(i, a) == d2(i, b) && a < b);
      });
      // NaN-ignoring means, as the mappings' rows at run time (ViewModel::DiscreteErrors)
      auto mean_of = [&](const int* rows, int count) {
        Eigen::VectorXd m(c);
        for (int j = 0; j < c; ++j) {
          double sum = 0;
          int used = 0;
          for (int t = 0; t < count; ++t)
            if (!std::isnan(e(rows[t], j))) {
              sum += e(rows[t], j);
              ++used;
            }
          m[j] = used ? sum / used : std::numeric_limits<double>::quiet_NaN();
        }
        return m;
      };
      near[i] = mean_of(order.data(), kk);
      rest[i] = mean_of(order.data(), static_cast<int>(order.size()));
    }
    for (double s : shrinks) {
      double total = 0;
      for (int i = 0; i < n; ++i) {
        // the blend as Shrink does it (a NaN side takes the other), its least non-NaN entry
        int pick = 0;
        double lo = std::numeric_limits<double>::infinity();
        for (int j = 0; j < c; ++j) {
          const double a = near[i][j], r = rest[i][j];
          const double v = s <= 0 ? a : std::isnan(a) ? r : std::isnan(r) ? a : (1 - s) * a + s * r;
          if (v < lo) {
            lo = v;
            pick = j;
          }
        }
        total += Scored(e(i, pick));
      }
      total /= n;
      // ties keep the earlier, simpler choice (smaller k, less shrinkage)
      if (total < best - 1e-12) {
        best = total;
        v.k = k;
        v.shrinkage = s;
      }
    }
  }
  v.mapping_m = best;
  model->mapping.discrete_k = v.k;
  model->mapping.continuous_k = std::max(v.k, 3);
  model->mapping.shrinkage = v.shrinkage;
  return v;
}

}  // namespace posecast

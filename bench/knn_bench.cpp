// k-NN query time as the training database grows: the batched exact search (NearestNeighbours,
// one matrix product per block of queries) on 1 and 2 threads against the per-pair brute-force
// loop (NearestNeighboursBruteForce), measured in the same run on the same random features.
//
//   posecast_bench_knn [max_n] [dimension] [queries] [repeats]
//
// Defaults: N = 1k, 4k, 16k, 64k; D = 4179; 32 queries (the brute force runs 4 of them);
// 3 repeats. Prints median milliseconds per query, the speed-ups, whether the batched results
// equal the brute force's, and the log-log slope of time against N. No pass/fail.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "posecast/core/parallel.h"
#include "posecast/core/rng.h"
#include "posecast/estimators/knn.h"

#include "bench_json.h"

namespace {

using Clock = std::chrono::steady_clock;
using posecast::FeatureMatrix;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void Fill(FeatureMatrix* m, uint64_t seed) {
  // uniform [0, 1) per bin: the scale of normalised histogram features
  posecast::ParallelFor(m->rows(), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      posecast::Rng rng = posecast::Rng::Stream(seed, i);
      for (Eigen::Index d = 0; d < m->cols(); ++d) (*m)(i, d) = static_cast<float>(rng.Uniform());
    }
  });
}

// least-squares slope of log(t) against log(n)
double Slope(const std::vector<double>& n, const std::vector<double>& t) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double k = static_cast<double>(n.size());
  for (size_t i = 0; i < n.size(); ++i) {
    const double x = std::log(n[i]), y = std::log(t[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

}  // namespace

int main(int argc, char** argv) {
  const int max_n = argc > 1 ? std::atoi(argv[1]) : 65536;
  const int dim = argc > 2 ? std::atoi(argv[2]) : 4179;
  const int queries = argc > 3 ? std::max(1, std::atoi(argv[3])) : 32;
  const int repeats = argc > 4 ? std::max(1, std::atoi(argv[4])) : 3;
  const int brute_queries = std::min(queries, 4);
  const int k = 3;  // the dissertation's Table 2.2
  FeatureMatrix q(queries, dim);
  Fill(&q, 2);
  std::printf("k-NN query time, D = %d, k = %d, %d queries batched, %d brute-force, median of %d\n",
              dim, k, queries, brute_queries, repeats);
  std::printf("%8s %12s %12s %12s %10s %10s %6s\n", "N", "brute ms/q", "1 thr ms/q", "2 thr ms/q",
              "1thr/brute", "2thr/1thr", "exact");
  std::vector<double> ns, t1s, t2s, tbs;
  bool all_exact = true;
  for (int n = 1024; n <= max_n; n *= 4) {
    FeatureMatrix db(n, dim);
    Fill(&db, 1);
    const Eigen::VectorXf norms = db.rowwise().squaredNorm();
    std::vector<double> brute, one, two;
    bool exact = true;
    for (int r = 0; r < repeats; ++r) {
      auto t0 = Clock::now();
      auto ref = posecast::NearestNeighboursBruteForce(db, q.topRows(brute_queries), k);
      auto t1 = Clock::now();
      brute.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count() / brute_queries);
      for (int threads : {1, 2}) {
        posecast::KnnSearchOptions o;
        o.threads = threads;
        t0 = Clock::now();
        auto got = posecast::NearestNeighbours(db, q, k, o, &norms);
        t1 = Clock::now();
        (threads == 1 ? one : two)
            .push_back(std::chrono::duration<double, std::milli>(t1 - t0).count() / queries);
        for (int i = 0; i < brute_queries; ++i)
          for (int j = 0; j < k; ++j)
            exact = exact && got[i][j].index == ref[i][j].index &&
                    got[i][j].distance_sq == ref[i][j].distance_sq;
      }
    }
    const double tb = Median(brute), t1 = Median(one), t2 = Median(two);
    std::printf("%8d %12.3f %12.3f %12.3f %10.1fx %10.2fx %6s\n", n, tb, t1, t2, tb / t1, t1 / t2,
                exact ? "yes" : "NO");
    ns.push_back(n), tbs.push_back(tb), t1s.push_back(t1), t2s.push_back(t2);
    all_exact = all_exact && exact;
  }
  if (ns.size() >= 2) {
    std::printf(
        "log-log slope of time per query against N: brute %.2f, batched 1 thread %.2f, "
        "2 threads %.2f (1.00 = linear)\n",
        Slope(ns, tbs), Slope(ns, t1s), Slope(ns, t2s));
  }
  std::vector<double> speedup;
  for (size_t i = 0; i < ns.size(); ++i) speedup.push_back(tbs[i] / t1s[i]);
  posecast::bench::JsonLine("knn")
      .Add("dim", dim)
      .Add("k", k)
      .Add("n", ns)
      .Add("brute_ms_per_query", tbs)
      .Add("batched_1thr_ms_per_query", t1s)
      .Add("batched_2thr_ms_per_query", t2s)
      .Add("brute_over_batched_1thr", speedup)
      .Add("slope_batched_1thr", ns.size() >= 2 ? Slope(ns, t1s) : NAN)
      .Add("exact", all_exact)
      .Print();
  return 0;
}

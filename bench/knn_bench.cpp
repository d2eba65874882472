// k-NN query time against the training database size, one query at a time on one thread: the
// exact search of knn.h (the reference), the per-pair brute force, faiss's flat scan, and each
// approximate index of knn_index.h over a PCA projection, with recall@3 against the exact
// neighbours and the log-log slope of time against N. All measured in the same run.
//
//   posecast_bench_knn [sizes] [queries] [pca] [hnsw_max]
//
// Defaults: sizes 10000,50000,200000 (add 500000 by argument: 11 minutes on this shared
// machine, 8.4 GB store); 32 queries (the exact search and faiss's flat scan
// time 8 of them, the brute force 2); pca 256; HNSW built only up to hnsw_max = 200000 rows (its
// one-thread build is the slowest step: minutes at 500k on this machine). Indexes: HNSW m = 16,
// ef_construction = 40, ef_search = 64; IVF and IVF-PQ nlist = sqrt(N), nprobe = 16; HNSW, IVF and
// IVF-PQ re-score 4 k candidates exactly (refine = 4); flat and fp16 over the PCA show what the PCA
// alone loses. D = 4179 (VISH).
//
// Data: 96 prototype VISH vectors extracted (the real extractor) from analytic depth frames of
// a stick figure with random arm, leg and camera placement (posecast::testing); each database
// row and each query mixes two or three prototypes with random weights and a +-25 % random
// gain per bin, so rows are non-negative histograms with the prototypes' structure and zeros.
//
// Memory: one N_max x 4179 float32 store (8.4 GB at 500k) held by faiss's flat index and read
// in place by the exact searches (prefixes of it are the smaller databases), the N_max x pca
// projection (0.5 GB), and one approximate index at a time. The peak (VmHWM) is printed.
#include <faiss/IndexFlat.h>
#include <faiss/utils/distances.h>
#include <omp.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "posecast/core/parallel.h"
#include "posecast/core/rng.h"
#include "posecast/estimators/feature.h"
#include "posecast/estimators/knn.h"
#include "posecast/estimators/knn_index.h"
#include "posecast/testing/synthetic_depth.h"

#include "bench_json.h"

namespace {

using Clock = std::chrono::steady_clock;
using posecast::FeatureMatrix;
using posecast::Rng;
namespace testing = posecast::testing;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// least-squares slope of log(t) against log(n) over the measured (finite) points
double Slope(const std::vector<double>& n, const std::vector<double>& t) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0, k = 0;
  for (size_t i = 0; i < n.size(); ++i) {
    if (!std::isfinite(t[i])) continue;
    k += 1;
    const double x = std::log(n[i]), y = std::log(t[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

double PeakRssGb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) / (1024.0 * 1024.0);
  return NAN;
}

// VISH of stick figures with random limbs, seen from random cameras
FeatureMatrix Prototypes(int count, uint64_t seed) {
  auto extractor = posecast::MakeFeatureExtractor("VISH:region=-1.5,-1,0.01,1.5,1.2,2.5");
  if (!extractor.ok()) std::abort();
  FeatureMatrix out(count, (*extractor)->dimension());
  posecast::ParallelFor(count, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      Rng rng = Rng::Stream(seed, i);
      testing::SyntheticScene s = testing::StickFigure(testing::StickPose::kArmsDown);
      auto u = [&](double lo, double hi) { return rng.Uniform(lo, hi); };
      // capsules 4 and 5 are the arms, 2 and 3 the legs: move their free ends
      s.capsules[4].b = Eigen::Vector3d(u(0.2, 0.9), u(-0.6, 0.3), u(0.8, 2.0));
      s.capsules[5].b = Eigen::Vector3d(u(-0.9, -0.2), u(-0.6, 0.3), u(0.8, 2.0));
      s.capsules[2].b = Eigen::Vector3d(u(0.05, 0.45), u(-0.4, 0.2), u(0.05, 0.4));
      s.capsules[3].b = Eigen::Vector3d(u(-0.45, -0.05), u(-0.4, 0.2), u(0.05, 0.4));
      const double yaw = u(-0.6, 0.6), dist = u(2.2, 3.2);
      const Eigen::Vector3d eye(dist * std::sin(yaw), -dist * std::cos(yaw), u(0.8, 1.4));
      const posecast::DepthImage in =
          testing::RenderSynthetic(s, testing::Sr4000Camera(eye, {0, 0, 1.0}), 0.004, i);
      auto f = (*extractor)->Extract(in);
      if (!f.ok()) std::abort();
      out.row(i) = f->transpose();
    }
  });
  return out;
}

// row i of the synthetic set `stream`: 2-3 prototypes mixed, a random gain per bin
void MixedRow(const FeatureMatrix& proto, uint64_t stream, size_t i, float* row) {
  Rng rng = Rng::Stream(stream, i);
  const int parts = 2 + static_cast<int>(rng.UniformInt(2));
  const Eigen::Index d = proto.cols();
  Eigen::Map<Eigen::RowVectorXf> r(row, d);
  r.setZero();
  double total = 0;
  std::vector<double> w(parts);
  for (double& x : w) total += (x = 0.2 + rng.Uniform());
  for (int p = 0; p < parts; ++p)
    r += static_cast<float>(w[p] / total) * proto.row(rng.UniformInt(proto.rows()));
  uint64_t state = rng.NextU64() | 1;  // a cheap per-bin generator (xorshift)
  for (Eigen::Index j = 0; j < d; ++j) {
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    r[j] *= 0.75f + 0.5f * static_cast<float>(state >> 40) / static_cast<float>(1 << 24);
  }
}

std::vector<int> ParseSizes(const std::string& text) {
  std::vector<int> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ','))
    if (std::atoi(item.c_str()) > 0) out.push_back(std::atoi(item.c_str()));
  std::sort(out.begin(), out.end());
  return out;
}

struct Method {
  std::string name;
  std::vector<double> ms, recall, ratio;
  double memory_gb_max = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const std::vector<int> sizes = ParseSizes(argc > 1 ? argv[1] : "10000,50000,200000");
  const int queries = argc > 2 ? std::max(2, std::atoi(argv[2])) : 32;
  const int pca_dim = argc > 3 ? std::max(1, std::atoi(argv[3])) : 256;
  const int hnsw_max = argc > 4 ? std::atoi(argv[4]) : 200000;
  if (sizes.empty()) return std::fprintf(stderr, "no sizes\n"), 2;
  const int k = 3, exact_queries = std::min(queries, 8), brute_queries = 2;
  const size_t n_max = static_cast<size_t>(sizes.back());
  const auto t_start = Clock::now();

  const FeatureMatrix proto = Prototypes(96, 7);
  const int d = static_cast<int>(proto.cols());
  std::printf(
      "k-NN, one query at a time on one thread, D = %d, k = %d, %d queries (exact %d, "
      "brute %d), PCA to %d for the indexes; %d prototype VISH vectors (%.1f s)\n",
      d, k, queries, exact_queries, brute_queries, pca_dim, static_cast<int>(proto.rows()),
      Ms(t_start, Clock::now()) / 1000);
  // the store: generated in chunks straight into faiss's flat index, read in place
  faiss::IndexFlatL2 store(d);
  // reserved: growing the vector by doubling would hold the old and the new copy at once
  store.codes.reserve(n_max * d * sizeof(float));
  {
    const size_t chunk = 16384;
    FeatureMatrix block(chunk, d);
    for (size_t b = 0; b < n_max; b += chunk) {
      const size_t len = std::min(chunk, n_max - b);
      posecast::ParallelFor(len, [&](size_t s, size_t e) {
        for (size_t i = s; i < e; ++i) MixedRow(proto, 1, b + i, block.row(i).data());
      });
      store.add(static_cast<faiss::Index::idx_t>(len), block.data());
    }
  }
  const Eigen::Map<const FeatureMatrix> all(store.get_xb(), static_cast<Eigen::Index>(n_max), d);
  FeatureMatrix q(queries, d);
  for (int i = 0; i < queries; ++i) MixedRow(proto, 2, i, q.row(i).data());
  const double zero_share =
      static_cast<double>((all.topRows(std::min<size_t>(n_max, 1000)).array() == 0).count()) /
      (std::min<size_t>(n_max, 1000) * d);
  // PCA from the first 20k rows, the projection in parallel chunks
  const auto t_pca = Clock::now();
  auto pca = posecast::LearnPca(all.topRows(std::min<size_t>(n_max, 20000)), pca_dim, 2016, 8000);
  if (!pca.ok()) return std::fprintf(stderr, "%s\n", pca.status().message().c_str()), 1;
  FeatureMatrix projected(static_cast<Eigen::Index>(n_max), pca_dim);
  // blocks of 4096 rows inside each thread's range: Project copies its input once, centred
  posecast::ParallelFor(n_max, [&](size_t s, size_t e) {
    for (size_t b = s; b < e; b += 4096) {
      const size_t len = std::min<size_t>(4096, e - b);
      projected.middleRows(b, len) = pca->Project(all.middleRows(b, len));
    }
  });
  std::printf("store %.2f GB generated (%.1f%% zero bins), PCA learnt and applied in %.1f s\n",
              n_max * d * 4.0 / 1e9, 100 * zero_share, Ms(t_pca, Clock::now()) / 1000);

  const std::vector<std::string> index_specs = {
      "index=flat", "index=fp16", "index=hnsw;m=16;ef_construction=40;ef_search=64;refine=4",
      "index=ivf;nprobe=16;refine=4", "index=ivfpq;nprobe=16;refine=4"};
  std::vector<Method> methods = {
      {"exact", {}, {}, {}}, {"brute", {}, {}, {}}, {"faiss-flat", {}, {}, {}}};
  for (const std::string& s : index_specs)
    methods.push_back(
        {posecast::KnnIndexSpec::Parse(s)->Label() + "+pca" + std::to_string(pca_dim), {}, {}, {}});
  omp_set_num_threads(1);
  posecast::KnnSearchOptions one;
  one.threads = 1;
  std::printf("%-22s %8s %10s %9s %8s %9s %8s\n", "method", "N", "ms/query", "vs exact", "recall@3",
              "build s", "index GB");
  std::vector<double> ns;
  for (int n : sizes) {
    ns.push_back(n);
    const auto db = all.topRows(n);
    const Eigen::VectorXf norms = db.rowwise().squaredNorm();
    std::vector<std::vector<posecast::Neighbour>> exact(queries);
    std::vector<double> times;
    for (int i = 0; i < queries; ++i) {
      const auto t0 = Clock::now();
      exact[i] = posecast::NearestNeighbours(db, q.middleRows(i, 1), k, one, &norms)[0];
      if (i < exact_queries) times.push_back(Ms(t0, Clock::now()));
    }
    const double t_exact = Median(times);
    auto report = [&](Method& m, double ms, double recall, double build_s, double gb) {
      m.ms.push_back(ms), m.recall.push_back(recall), m.ratio.push_back(ms / t_exact);
      m.memory_gb_max = std::max(m.memory_gb_max, gb);
      std::printf("%-22s %8d %10.3f %8.3fx %8.3f %9.1f %8.3f\n", m.name.c_str(), n, ms,
                  ms / t_exact, recall, build_s, gb);
    };
    auto recall_of = [&](const std::vector<std::vector<int>>& got) {
      int found = 0;
      for (int i = 0; i < queries; ++i)
        for (const posecast::Neighbour& e : exact[i])
          found += std::count(got[i].begin(), got[i].end(), e.index) > 0;
      return found / static_cast<double>(queries * k);
    };
    report(methods[0], t_exact, 1.0, 0, n * d * 4.0 / 1e9);
    times.clear();
    int brute_found = 0;
    for (int i = 0; i < brute_queries; ++i) {
      const auto t0 = Clock::now();
      auto b = posecast::NearestNeighboursBruteForce(db, q.middleRows(i, 1), k)[0];
      times.push_back(Ms(t0, Clock::now()));
      for (int j = 0; j < k; ++j) brute_found += b[j].index == exact[i][j].index;
    }
    report(methods[1], Median(times), brute_found / double(brute_queries * k), 0,
           n * d * 4.0 / 1e9);
    // faiss's flat search of a prefix of the store (what IndexFlatL2::search runs)
    times.clear();
    std::vector<std::vector<int>> got(queries, std::vector<int>(k));
    for (int i = 0; i < exact_queries; ++i) {
      std::vector<float> dist(k);
      std::vector<faiss::Index::idx_t> lab(k);
      faiss::float_maxheap_array_t res = {1, static_cast<size_t>(k), lab.data(), dist.data()};
      const auto t0 = Clock::now();
      faiss::knn_L2sqr(q.row(i).data(), store.get_xb(), d, 1, n, &res);
      times.push_back(Ms(t0, Clock::now()));
      for (int j = 0; j < k; ++j) got[i][j] = static_cast<int>(lab[j]);
    }
    {
      int found = 0;
      for (int i = 0; i < exact_queries; ++i)
        for (int j = 0; j < k; ++j) found += got[i][j] == exact[i][j].index;
      report(methods[2], Median(times), found / double(exact_queries * k), 0, n * d * 4.0 / 1e9);
    }
    for (size_t s = 0; s < index_specs.size(); ++s) {
      if (index_specs[s].rfind("index=hnsw", 0) == 0 && n > hnsw_max) {
        Method& m = methods[3 + s];
        m.ms.push_back(NAN), m.recall.push_back(NAN), m.ratio.push_back(NAN);
        std::printf("%-22s %8d    (not built: N > hnsw_max = %d)\n", m.name.c_str(), n, hnsw_max);
        continue;
      }
      const auto tb = Clock::now();
      auto index = posecast::KnnIndex::Build(projected.topRows(n),
                                             *posecast::KnnIndexSpec::Parse(index_specs[s]));
      if (!index.ok()) return std::fprintf(stderr, "%s\n", index.status().message().c_str()), 1;
      const double build_s = Ms(tb, Clock::now()) / 1000;
      const int count = k * (*index)->spec().refine;
      times.clear();
      for (int i = 0; i < queries; ++i) {
        const auto t0 = Clock::now();
        const auto z = pca->Project(q.middleRows(i, 1));
        const auto cand = (*index)->Search(z, count, 1);
        const auto best = posecast::RescoreCandidates(db, q.middleRows(i, 1), cand, k)[0];
        times.push_back(Ms(t0, Clock::now()));
        for (int j = 0; j < k; ++j)
          got[i][j] = j < static_cast<int>(best.size()) ? best[j].index : -1;
      }
      report(methods[3 + s], Median(times), recall_of(got), build_s,
             ((*index)->memory_bytes() + pca->basis.size() * 4.0) / 1e9);
    }
  }
  std::printf("log-log slope of time per query against N (1.00 = linear):");
  for (const Method& m : methods) std::printf(" %s %.2f", m.name.c_str(), Slope(ns, m.ms));
  const double peak = PeakRssGb();
  std::printf("\npeak resident memory %.2f GB; total %.0f s\n", peak,
              Ms(t_start, Clock::now()) / 1000);
  posecast::bench::JsonLine json("knn");
  json.Add("dim", d).Add("k", k).Add("queries", queries).Add("pca", pca_dim).Add("n", ns);
  for (const Method& m : methods) {
    std::string key = m.name;
    for (char& c : key)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    json.Add(key + "_ms", m.ms).Add(key + "_recall3", m.recall).Add(key + "_over_exact", m.ratio);
    json.Add(key + "_slope", ns.size() >= 2 ? Slope(ns, m.ms) : NAN);
  }
  json.Add("peak_rss_gb", peak).Print();
  return 0;
}

// Search indexes for k-NN over large training sets (faiss, privately): an exact flat scan, a
// float16 store, HNSW graphs, inverted files (IVF) and IVF with product quantisation, each
// optionally over a PCA projection of the features. The exact search of knn.h stays the
// default and the reference; an index trades recall for query time (bench/knn_bench.cpp).
//
// Building is deterministic: PCA and IVF/PQ training draw from the spec's seed, and the build
// runs on one thread (faiss inserts HNSW points in parallel otherwise, which changes the graph),
// so the same features and spec give the same index and the same neighbours.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "posecast/core/status.h"
#include "posecast/estimators/pose.h"

namespace posecast {

enum class KnnIndexKind {
  kExact,  ///< knn.h's exact search, no index (the default and reference)
  kFlat,   ///< faiss IndexFlatL2: exhaustive float32 scan
  kFp16,   ///< faiss IndexScalarQuantizer (fp16): exhaustive scan of a float16 store
  kHnsw,   ///< faiss IndexHNSWFlat: hierarchical navigable small-world graph
  kIvf,    ///< faiss IndexIVFFlat: k-means inverted file, `nprobe` lists scanned
  kIvfPq,  ///< faiss IndexIVFPQ: inverted file of product-quantised residuals
};

/// An index choice as written in a model spec after "knn:", e.g. "index=hnsw;m=32;ef_search=64"
/// or "index=ivf;nlist=256;nprobe=16;pca=256". Zero means "the default for the data" where noted.
struct KnnIndexSpec {
  KnnIndexKind kind = KnnIndexKind::kExact;
  int pca = 0;               ///< project to this many principal components first; 0 = none
  int hnsw_m = 32;           ///< HNSW: links per node
  int ef_construction = 80;  ///< HNSW: candidate list while inserting
  int ef_search = 64;        ///< HNSW: candidate list while searching (>= k is enforced)
  int nlist = 0;             ///< IVF: lists; 0 = min(sqrt(N), N / 39), at least 1
  int nprobe = 16;           ///< IVF: lists scanned per query (capped at nlist)
  int pq_m = 0;              ///< IVF-PQ: sub-quantisers (must divide the dimension); 0 = d/8
  int refine = 1;            ///< re-score refine * k candidates exactly, keep the best k
  uint64_t seed = 2016;      ///< PCA and k-means training

  /// Parses "key=value;..." (keys: index, pca, m, ef_construction, ef_search, nlist, nprobe,
  /// pq_m, refine, seed); index in exact, flat, fp16, hnsw, ivf, ivfpq. The message names the
  /// key and what was expected. "" is the exact default.
  static StatusOr<KnnIndexSpec> Parse(const std::string& text);
  /// The canonical text: "" for the default exact search, else every key that applies to the
  /// kind, e.g. "index=hnsw;m=32;ef_construction=80;ef_search=64;refine=1;pca=0".
  std::string ToString() const;
  /// A short name for tables: "exact", "hnsw", "ivf+pca256", ...
  std::string Label() const;
  bool exact() const { return kind == KnnIndexKind::kExact; }
};

/// A built index over the rows of a feature matrix. Immutable once built; Search may be called
/// from several threads.
class KnnIndex {
 public:
  ~KnnIndex();
  KnnIndex(const KnnIndex&) = delete;
  KnnIndex& operator=(const KnnIndex&) = delete;

  /// Builds `spec`'s index over `features` (N x D, finite). Fails when the spec does not fit the
  /// data (pca > D or > N, pq_m not dividing the dimension, nlist > N, the exact kind).
  static StatusOr<std::unique_ptr<KnnIndex>> Build(const Eigen::Ref<const FeatureMatrix>& features,
                                                   const KnnIndexSpec& spec);

  /// For every row of `queries` (M x D), up to `count` candidate row indices, nearest first by
  /// the index's own (approximate) distance; -1 where the index found fewer. `threads` caps
  /// faiss's OpenMP threads for this call (0 = DefaultThreadCount()).
  std::vector<std::vector<int>> Search(const Eigen::Ref<const FeatureMatrix>& queries, int count,
                                       int threads = 0) const;

  const KnnIndexSpec& spec() const { return spec_; }
  int dimension() const { return dimension_; }  ///< D of the input features
  size_t size() const { return size_; }
  /// Bytes the index holds (codes, graph, lists, PCA matrix), for the benchmark's memory column.
  size_t memory_bytes() const;

 private:
  struct Impl;
  KnnIndex();
  KnnIndexSpec spec_;
  int dimension_ = 0;
  size_t size_ = 0;
  std::unique_ptr<Impl> impl_;
};

/// A principal-component projection learned from a sample of rows: z = P (x - mean), P having
/// `components` orthonormal rows (the leading right singular vectors of the centred sample).
/// Computed by randomised subspace iteration (seeded, deterministic), not a full eigensolver.
struct PcaProjection {
  Eigen::RowVectorXf mean;  ///< 1 x D
  FeatureMatrix basis;      ///< components x D, orthonormal rows
  /// Projects rows (M x D) to M x components.
  FeatureMatrix Project(const Eigen::Ref<const FeatureMatrix>& rows) const;
};

/// Learns a PCA of `components` dimensions from at most `max_sample` evenly spaced rows of
/// `features` (N x D). Fails unless 1 <= components <= min(N, D).
StatusOr<PcaProjection> LearnPca(const Eigen::Ref<const FeatureMatrix>& features, int components,
                                 uint64_t seed, int max_sample = 20000);

}  // namespace posecast

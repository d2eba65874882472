// KnnIndex over faiss. faiss types stay in this file; faiss exceptions become Status here.
#include "posecast/estimators/knn_index.h"

#include "omp_threads.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include <faiss/IndexFlat.h>
#include <faiss/IndexHNSW.h>
#include <faiss/IndexIVFFlat.h>
#include <faiss/IndexIVFPQ.h>
#include <faiss/IndexScalarQuantizer.h>
#include <faiss/impl/FaissException.h>
#include <faiss/impl/io.h>
#include <faiss/index_io.h>

#include "posecast/core/parallel.h"
#include "posecast/core/rng.h"

namespace posecast {
namespace {

// sets OpenMP's thread count for the calling thread's parallel regions, restored on exit

// counts the bytes faiss would write, without keeping them
struct CountingWriter : faiss::IOWriter {
  size_t bytes = 0;
  size_t operator()(const void*, size_t size, size_t nitems) override {
    bytes += size * nitems;
    return nitems;
  }
};

int DefaultNlist(size_t n) {
  const double by_sqrt = std::sqrt(static_cast<double>(n));
  return std::max(1, static_cast<int>(std::min(by_sqrt, static_cast<double>(n) / 39.0)));
}

// the largest divisor of d that is at most d / 8 (at least 1)
int DefaultPqM(int d) {
  for (int m = std::max(1, d / 8); m > 1; --m)
    if (d % m == 0) return m;
  return 1;
}

// Lloyd's k-means for IVF's coarse centroids with Eigen products (faiss's own k-means runs on
// the system BLAS, which on Debian is the slow reference one): at most 32 rows per list, evenly
// spaced, seeded initial centres, 10 iterations; ties go to the lower centre, so it is
// deterministic
FeatureMatrix CoarseCentroids(const float* x, size_t n, int d, int nlist, uint64_t seed) {
  using Map = Eigen::Map<const FeatureMatrix>;
  const size_t s = std::min(n, static_cast<size_t>(nlist) * 32);
  FeatureMatrix sample(static_cast<Eigen::Index>(s), d);
  for (size_t i = 0; i < s; ++i) sample.row(i) = Map(x + (i * n / s) * d, 1, d);
  // initial centres: a seeded shuffle's first nlist rows
  std::vector<size_t> order(s);
  for (size_t i = 0; i < s; ++i) order[i] = i;
  Rng rng(seed);
  for (size_t i = s - 1; i > 0; --i) std::swap(order[i], order[rng.UniformInt(i + 1)]);
  FeatureMatrix c(nlist, d);
  for (int j = 0; j < nlist; ++j) c.row(j) = sample.row(order[j]);
  std::vector<int> assign(s);
  for (int it = 0; it < 10; ++it) {
    const Eigen::VectorXf cn = c.rowwise().squaredNorm();
    ParallelFor(
        s,
        [&](size_t begin, size_t end) {
          const Eigen::Index len = static_cast<Eigen::Index>(end - begin);
          FeatureMatrix dist = -2.0f * (sample.middleRows(begin, len) * c.transpose());
          dist.rowwise() += cn.transpose();
          for (Eigen::Index r = 0; r < len; ++r) {
            Eigen::Index best = 0;
            dist.row(r).minCoeff(&best);
            assign[begin + r] = static_cast<int>(best);
          }
        },
        0, 4096);
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(nlist, d);
    std::vector<int> count(nlist, 0);
    for (size_t i = 0; i < s; ++i) {
      sum.row(assign[i]) += sample.row(i).cast<double>();
      ++count[assign[i]];
    }
    // an empty list keeps its centre
    for (int j = 0; j < nlist; ++j)
      if (count[j] > 0) c.row(j) = (sum.row(j) / count[j]).cast<float>();
  }
  return c;
}

}  // namespace

struct KnnIndex::Impl {
  std::optional<PcaProjection> pca;
  std::unique_ptr<faiss::Index> quantizer;  // IVF's coarse quantizer, owned here
  std::unique_ptr<faiss::Index> index;
};

KnnIndex::KnnIndex() : impl_(std::make_unique<Impl>()) {}
KnnIndex::~KnnIndex() = default;

StatusOr<std::unique_ptr<KnnIndex>> KnnIndex::Build(const Eigen::Ref<const FeatureMatrix>& features,
                                                    const KnnIndexSpec& spec_in) {
  KnnIndexSpec spec = spec_in;
  const size_t n = static_cast<size_t>(features.rows());
  if (spec.exact()) return InvalidArgumentError("k-NN index: the exact search builds no index");
  if (n == 0 || features.cols() == 0)
    return InvalidArgumentError("k-NN index: no training features");
  std::unique_ptr<KnnIndex> out(new KnnIndex());
  out->dimension_ = static_cast<int>(features.cols());
  out->size_ = n;
  Impl& im = *out->impl_;
  FeatureMatrix projected;
  const float* x = nullptr;
  if (spec.pca > 0) {
    POSECAST_ASSIGN_OR_RETURN(PcaProjection p, LearnPca(features, spec.pca, spec.seed));
    projected = p.Project(features);
    im.pca = std::move(p);
    x = projected.data();
  } else if (features.outerStride() == features.cols()) {
    x = features.data();
  } else {
    projected = features;
    x = projected.data();
  }
  const int d = spec.pca > 0 ? spec.pca : out->dimension_;
  if (spec.kind == KnnIndexKind::kIvf || spec.kind == KnnIndexKind::kIvfPq) {
    if (spec.nlist == 0) spec.nlist = DefaultNlist(n);
    if (static_cast<size_t>(spec.nlist) > n)
      return InvalidArgumentError("k-NN index: 'nlist' " + std::to_string(spec.nlist) +
                                  " exceeds the " + std::to_string(n) + " training rows");
  }
  if (spec.kind == KnnIndexKind::kIvfPq) {
    if (spec.pq_m == 0) spec.pq_m = DefaultPqM(d);
    if (d % spec.pq_m != 0)
      return InvalidArgumentError("k-NN index: 'pq_m' " + std::to_string(spec.pq_m) +
                                  " must divide the searched dimension " + std::to_string(d));
    if (n < 256)
      return InvalidArgumentError(
          "k-NN index: ivfpq needs at least 256 training rows (8-bit "
          "codebooks), got " +
          std::to_string(n));
  }
  try {
    // one thread: faiss inserts HNSW points in parallel otherwise, which changes the graph
    OmpThreads one(1);
    switch (spec.kind) {
      case KnnIndexKind::kFlat: im.index = std::make_unique<faiss::IndexFlatL2>(d); break;
      case KnnIndexKind::kFp16:
        im.index = std::make_unique<faiss::IndexScalarQuantizer>(d, faiss::ScalarQuantizer::QT_fp16,
                                                                 faiss::METRIC_L2);
        break;
      case KnnIndexKind::kHnsw: {
        auto h = std::make_unique<faiss::IndexHNSWFlat>(d, spec.hnsw_m);
        h->hnsw.efConstruction = spec.ef_construction;
        h->hnsw.efSearch = spec.ef_search;
        im.index = std::move(h);
        break;
      }
      case KnnIndexKind::kIvf:
      case KnnIndexKind::kIvfPq: {
        im.quantizer = std::make_unique<faiss::IndexFlatL2>(d);
        faiss::IndexIVF* ivf = nullptr;
        if (spec.kind == KnnIndexKind::kIvf) {
          ivf = new faiss::IndexIVFFlat(im.quantizer.get(), d, spec.nlist);
        } else {
          auto* pq = new faiss::IndexIVFPQ(im.quantizer.get(), d, spec.nlist, spec.pq_m, 8);
          pq->pq.cp.seed = static_cast<int>(spec.seed & 0x7fffffff);
          // codebooks from at most 64 rows per code in 10 iterations keep training short;
          // small sets train fine (and without faiss's warning on stderr)
          pq->pq.cp.max_points_per_centroid = 64;
          pq->pq.cp.min_points_per_centroid = 1;
          pq->pq.cp.niter = 10;
          ivf = pq;
        }
        im.index.reset(ivf);
        const FeatureMatrix centres = CoarseCentroids(x, n, d, spec.nlist, spec.seed);
        im.quantizer->add(spec.nlist, centres.data());  // IVF training then skips k-means
        ivf->nprobe = static_cast<size_t>(std::min(spec.nprobe, spec.nlist));
        break;
      }
      case KnnIndexKind::kExact: break;
    }
    if (!im.index->is_trained) im.index->train(static_cast<faiss::Index::idx_t>(n), x);
    im.index->add(static_cast<faiss::Index::idx_t>(n), x);
  } catch (const faiss::FaissException& e) {
    return InternalError("k-NN index (" + spec.ToString() + "): faiss: " + e.what());
  }
  out->spec_ = spec;
  return out;
}

std::vector<std::vector<int>> KnnIndex::Search(const Eigen::Ref<const FeatureMatrix>& queries,
                                               int count, int threads) const {
  POSECAST_CHECK(count > 0);
  POSECAST_CHECK(queries.cols() == dimension_);
  const Eigen::Index m = queries.rows();
  std::vector<std::vector<int>> out(m);
  if (m == 0) return out;
  FeatureMatrix q = impl_->pca ? impl_->pca->Project(queries) : FeatureMatrix(queries);
  std::vector<float> dist(static_cast<size_t>(m) * count);
  std::vector<faiss::Index::idx_t> labels(static_cast<size_t>(m) * count);
  faiss::SearchParametersHNSW hnsw;
  faiss::SearchParametersIVF ivf;
  const faiss::SearchParameters* params = nullptr;
  if (spec_.kind == KnnIndexKind::kHnsw) {
    hnsw.efSearch = std::max(spec_.ef_search, count);
    params = &hnsw;
  } else if (spec_.kind == KnnIndexKind::kIvf || spec_.kind == KnnIndexKind::kIvfPq) {
    ivf.nprobe = static_cast<size_t>(std::min(spec_.nprobe, spec_.nlist));
    params = &ivf;
  }
  {
    OmpThreads t(threads > 0 ? threads : DefaultThreadCount());
    impl_->index->search(m, q.data(), count, dist.data(), labels.data(), params);
  }
  for (Eigen::Index r = 0; r < m; ++r) {
    out[r].resize(count);
    for (int j = 0; j < count; ++j)
      out[r][j] = static_cast<int>(labels[static_cast<size_t>(r) * count + j]);
  }
  return out;
}

size_t KnnIndex::memory_bytes() const {
  CountingWriter w;
  faiss::write_index(impl_->index.get(), &w);
  size_t bytes = w.bytes;
  if (impl_->pca) bytes += sizeof(float) * (impl_->pca->basis.size() + impl_->pca->mean.size());
  return bytes;
}

}  // namespace posecast

// KnnIndexSpec's text form, and the PCA projection the indexes may search in.
#include <cctype>
#include <cstdlib>
#include <limits>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "posecast/core/rng.h"
#include "posecast/estimators/knn_index.h"

namespace posecast {
namespace {

struct KindName {
  KnnIndexKind kind;
  const char* name;
};
constexpr KindName kKinds[] = {{KnnIndexKind::kExact, "exact"}, {KnnIndexKind::kFlat, "flat"},
                               {KnnIndexKind::kFp16, "fp16"},   {KnnIndexKind::kHnsw, "hnsw"},
                               {KnnIndexKind::kIvf, "ivf"},     {KnnIndexKind::kIvfPq, "ivfpq"}};

const char* KindText(KnnIndexKind k) {
  for (const KindName& e : kKinds)
    if (e.kind == k) return e.name;
  return "?";
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// a whole decimal integer in [lo, hi]
bool ParseInt(const std::string& v, long long lo, long long hi, long long* out) {
  if (v.empty() || v.size() > 19) return false;
  for (char c : v)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  *out = std::strtoll(v.c_str(), nullptr, 10);
  return *out >= lo && *out <= hi;
}

}  // namespace

StatusOr<KnnIndexSpec> KnnIndexSpec::Parse(const std::string& text) {
  KnnIndexSpec s;
  bool have_index = false;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(';', start);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(start, end - start);
    start = end + 1;
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos)
      return InvalidArgumentError("k-NN index '" + item + "': expected key=value");
    const std::string key = Lower(item.substr(0, eq)), value = item.substr(eq + 1);
    auto bad = [&](const std::string& expected) {
      return InvalidArgumentError("k-NN index key '" + key + "': '" + value + "' must be " +
                                  expected);
    };
    long long n = 0;
    if (key == "index") {
      bool found = false;
      for (const KindName& e : kKinds)
        if (Lower(value) == e.name) s.kind = e.kind, found = true;
      if (!found) return bad("one of exact, flat, fp16, hnsw, ivf, ivfpq");
      have_index = true;
    } else if (key == "pca") {
      if (!ParseInt(value, 0, 1 << 20, &n)) return bad("a whole number >= 0 (0 = no PCA)");
      s.pca = static_cast<int>(n);
    } else if (key == "m") {
      if (!ParseInt(value, 2, 512, &n)) return bad("a whole number in [2, 512]");
      s.hnsw_m = static_cast<int>(n);
    } else if (key == "ef_construction" || key == "ef_search") {
      if (!ParseInt(value, 1, 1 << 16, &n)) return bad("a whole number in [1, 65536]");
      (key == "ef_search" ? s.ef_search : s.ef_construction) = static_cast<int>(n);
    } else if (key == "nlist") {
      if (!ParseInt(value, 0, 1 << 24, &n)) return bad("a whole number >= 0 (0 = from N)");
      s.nlist = static_cast<int>(n);
    } else if (key == "nprobe") {
      if (!ParseInt(value, 1, 1 << 24, &n)) return bad("a whole number >= 1");
      s.nprobe = static_cast<int>(n);
    } else if (key == "pq_m") {
      if (!ParseInt(value, 0, 1 << 16, &n)) return bad("a whole number >= 0 (0 = d / 8)");
      s.pq_m = static_cast<int>(n);
    } else if (key == "refine") {
      if (!ParseInt(value, 1, 1000, &n)) return bad("a whole number in [1, 1000]");
      s.refine = static_cast<int>(n);
    } else if (key == "seed") {
      if (!ParseInt(value, 0, std::numeric_limits<long long>::max(), &n))
        return bad("a whole number >= 0");
      s.seed = static_cast<uint64_t>(n);
    } else {
      return InvalidArgumentError("k-NN index: unknown key '" + key +
                                  "' (keys: index, pca, m, ef_construction, ef_search, nlist, "
                                  "nprobe, pq_m, refine, seed)");
    }
  }
  if (!have_index && !text.empty())
    return InvalidArgumentError("k-NN index '" + text +
                                "': needs index=exact|flat|fp16|hnsw|ivf|ivfpq");
  if (s.kind == KnnIndexKind::kExact && (s.pca != 0 || s.refine != 1))
    return InvalidArgumentError("k-NN index '" + text +
                                "': pca and refine need an index other than exact");
  return s;
}

std::string KnnIndexSpec::ToString() const {
  if (kind == KnnIndexKind::kExact) return "";
  std::string t = std::string("index=") + KindText(kind);
  auto add = [&](const char* key, long long v) {
    t += ";" + std::string(key) + "=" + std::to_string(v);
  };
  if (kind == KnnIndexKind::kHnsw) {
    add("m", hnsw_m);
    add("ef_construction", ef_construction);
    add("ef_search", ef_search);
  }
  if (kind == KnnIndexKind::kIvf || kind == KnnIndexKind::kIvfPq) {
    add("nlist", nlist);
    add("nprobe", nprobe);
  }
  if (kind == KnnIndexKind::kIvfPq) add("pq_m", pq_m);
  add("pca", pca);
  add("refine", refine);
  if (pca > 0 || kind == KnnIndexKind::kIvf || kind == KnnIndexKind::kIvfPq)
    t += ";seed=" + std::to_string(seed);
  return t;
}

std::string KnnIndexSpec::Label() const {
  std::string l = KindText(kind);
  if (pca > 0) l += "+pca" + std::to_string(pca);
  if (refine > 1) l += "+r" + std::to_string(refine);
  return l;
}

FeatureMatrix PcaProjection::Project(const Eigen::Ref<const FeatureMatrix>& rows) const {
  FeatureMatrix centred = rows.rowwise() - mean;
  return centred * basis.transpose();
}

StatusOr<PcaProjection> LearnPca(const Eigen::Ref<const FeatureMatrix>& features, int components,
                                 uint64_t seed, int max_sample) {
  const Eigen::Index n = features.rows(), d = features.cols();
  if (components < 1 || components > std::min(n, d))
    return InvalidArgumentError("k-NN index: 'pca' must be in [1, min(N, D)] = [1, " +
                                std::to_string(std::min(n, d)) + "], got " +
                                std::to_string(components));
  // an evenly spaced sample of the rows, centred
  const Eigen::Index s = std::min<Eigen::Index>(n, std::max(max_sample, components));
  FeatureMatrix x(s, d);
  for (Eigen::Index i = 0; i < s; ++i) x.row(i) = features.row(i * n / s);
  PcaProjection p;
  p.mean = (x.cast<double>().colwise().sum() / static_cast<double>(s)).cast<float>();
  x.rowwise() -= p.mean;
  // randomised subspace iteration (Halko et al.): a Gaussian sketch, two power iterations
  const Eigen::Index l = std::min<Eigen::Index>(components + 16, std::min(s, d));
  Rng rng(seed);
  Eigen::MatrixXf omega(d, l);
  for (Eigen::Index j = 0; j < l; ++j)
    for (Eigen::Index i = 0; i < d; ++i) omega(i, j) = static_cast<float>(rng.Normal());
  auto orth = [](const Eigen::MatrixXf& a) {
    Eigen::HouseholderQR<Eigen::MatrixXf> qr(a);
    return Eigen::MatrixXf(qr.householderQ() * Eigen::MatrixXf::Identity(a.rows(), a.cols()));
  };
  Eigen::MatrixXf q = orth(x * omega);
  for (int it = 0; it < 2; ++it) {
    const Eigen::MatrixXf z = orth(x.transpose() * q);
    q = orth(x * z);
  }
  // B = Q^T X (l x D); its right singular vectors from the eigenvectors of B B^T
  const Eigen::MatrixXf b = q.transpose() * x;
  const Eigen::MatrixXd bbt = (b * b.transpose()).cast<double>();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(bbt);
  p.basis.setZero(components, d);
  const double top = std::max(eig.eigenvalues()(l - 1), 0.0);
  for (int c = 0; c < components; ++c) {
    const Eigen::Index j = l - 1 - c;  // eigenvalues ascend
    const double lambda = eig.eigenvalues()(j);
    if (lambda <= 1e-12 * top || lambda <= 0) continue;  // rank-deficient sample: a zero row
    const Eigen::VectorXf u = (eig.eigenvectors().col(j) / std::sqrt(lambda)).cast<float>();
    p.basis.row(c) = u.transpose() * b;
  }
  return p;
}

}  // namespace posecast

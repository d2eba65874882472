#include "posecast/estimators/nn_amm.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "omp_threads.h"
#include "posecast/core/parallel.h"
#include "posecast/estimators/bayes_to_nn.h"
#include "posecast/estimators/key_pose_clusters.h"
#include "posecast/estimators/knn_index.h"  // LearnPca

namespace posecast {
namespace {

constexpr float kMinScale = 1e-6f;

Eigen::VectorXd Flat(const Pose15& p) {
  Eigen::VectorXd v(3 * kJointCount);
  for (int j = 0; j < kJointCount; ++j) v.segment<3>(3 * j) = p[j];
  return v;
}

Pose15 Unflat(const float* v) {
  Pose15 p;
  for (int j = 0; j < kJointCount; ++j)
    p[j] = Eigen::Vector3d(v[3 * j], v[3 * j + 1], v[3 * j + 2]);
  return p;
}

// the Bayesian network of Sec. 4.3: p(a | x) and p(y | a, x); NND-AMM adds J, the joints as a
// function of the key-pose layer, and Y' becomes hidden
BayesNet AmmNetwork(NnAmmKind kind, int d, int actions, int key_poses) {
  // no factor is "complex": no hidden layers beyond the variables' (Sec. 4.3.2)
  auto factor = [](std::vector<int> variables) {
    BnFactor f;
    f.variables = std::move(variables);
    return f;
  };
  BayesNet bn;
  bn.variables.push_back({"X", BnRole::kObserved, false, d});
  bn.variables.push_back({"A", BnRole::kHidden, true, actions});
  if (kind == NnAmmKind::kNnAmm) {
    bn.variables.push_back({"Y", BnRole::kTarget, true, key_poses});
    bn.edges = {{0, 1}, {0, 2}, {1, 2}};
    bn.factors = {factor({0, 1}), factor({0, 1, 2})};
  } else {
    bn.variables.push_back({"Y", BnRole::kHidden, true, key_poses});
    bn.variables.push_back({"J", BnRole::kTarget, false, 3 * kJointCount});
    bn.edges = {{0, 1}, {0, 2}, {1, 2}, {2, 3}};
    bn.factors = {factor({0, 1}), factor({0, 1, 2}), factor({2, 3})};
  }
  return bn;
}

StatusOr<std::vector<std::string>> ActionNames(const TrainingSet& a, const TrainingSet& b,
                                               const TrainingSet& c) {
  std::vector<std::string> names;
  for (const TrainingSet* s : {&a, &b, &c}) {
    if (s->meta.size() != s->size())
      return InvalidArgumentError("NN-AMM: every training frame needs its metadata (actions)");
    for (const FrameMetadata& m : s->meta) names.push_back(m.action);
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

Eigen::VectorXi ActionClasses(const TrainingSet& s, const std::vector<std::string>& names) {
  Eigen::VectorXi out(static_cast<Eigen::Index>(s.size()));
  for (size_t i = 0; i < s.size(); ++i)
    out[static_cast<Eigen::Index>(i)] = static_cast<int>(
        std::lower_bound(names.begin(), names.end(), s.meta[i].action) - names.begin());
  return out;
}

// per row of `s`, the key pose nearest to its true pose (sum of squared joint distances)
Eigen::VectorXi NearestKeyPoses(const TrainingSet& s, const Eigen::MatrixXd& keys, int threads) {
  Eigen::VectorXi out(static_cast<Eigen::Index>(s.size()));
  const Eigen::VectorXd norms = keys.rowwise().squaredNorm();
  ParallelFor(
      s.size(),
      [&](size_t r0, size_t r1) {
        for (size_t r = r0; r < r1; ++r) {
          const Eigen::VectorXd p = Flat(s.poses[r]);
          Eigen::Index best = 0;
          (norms - 2.0 * keys * p).minCoeff(&best);
          out[static_cast<Eigen::Index>(r)] = static_cast<int>(best);
        }
      },
      threads, 64);
  return out;
}

FeatureMatrix JointRows(const TrainingSet& s) {
  FeatureMatrix out(static_cast<Eigen::Index>(s.size()), 3 * kJointCount);
  for (size_t i = 0; i < s.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = Flat(s.poses[i]).cast<float>().transpose();
  return out;
}

int EdgeIndex(const NnGraph& g, int from, int to) {
  for (size_t e = 0; e < g.edges.size(); ++e)
    if (g.edges[e].from == from && g.edges[e].to == to) return static_cast<int>(e);
  return -1;
}

}  // namespace

const char* NnAmmKindName(NnAmmKind kind) {
  return kind == NnAmmKind::kNnAmm ? "nn-amm" : "nnd-amm";
}

StatusOr<FeatureMatrix> NnAmmModel::InputLayer(
    const Eigen::Ref<const FeatureMatrix>& features) const {
  if (features.cols() != mean_.size())
    return InvalidArgumentError("NN-AMM: features of " + std::to_string(features.cols()) +
                                " values, the model expects " + std::to_string(mean_.size()));
  FeatureMatrix centred = features.rowwise() - mean_;
  FeatureMatrix projected =
      basis_.rows() > 0 ? FeatureMatrix(centred * basis_.transpose()) : std::move(centred);
  return FeatureMatrix(projected.array().rowwise() / scale_.array());
}

StatusOr<NnAmmModel> NnAmmModel::Train(const TrainingSet& poses, const TrainingSet& train,
                                       const TrainingSet& validation, const NnAmmOptions& o,
                                       NnAmmReport* report) {
  const auto start = std::chrono::steady_clock::now();
  // the products below on this thread: their bits must not depend on OpenMP's thread count
  const OmpThreads one(1);
  if (poses.size() == 0 || train.size() == 0)
    return InvalidArgumentError("NN-AMM: needs key poses and training frames");
  const Eigen::Index d = poses.features.cols();
  if (train.features.cols() != d || (validation.size() > 0 && validation.features.cols() != d))
    return InvalidArgumentError(
        "NN-AMM: the key poses, training and validation frames have "
        "features of different lengths");
  if (o.input_components < 0)
    return InvalidArgumentError("NN-AMM: 'input_components' must be >= 0");
  if (!(o.threshold >= 0) || !(o.joint_sigma_m > 0) || !(o.action_weight >= 0))
    return InvalidArgumentError(
        "NN-AMM: the threshold must be >= 0, the joint sigma > 0 and the action weight >= 0");
  NnAmmModel m;
  m.kind_ = o.kind;
  m.threshold_ = o.kind == NnAmmKind::kNndAmm ? o.threshold : 0;
  POSECAST_ASSIGN_OR_RETURN(m.actions_, ActionNames(poses, train, validation));

  // the input layer, learned from the key poses' and training frames' features
  FeatureMatrix all(static_cast<Eigen::Index>(poses.size() + train.size()), d);
  all << poses.features, train.features;
  if (!all.allFinite()) return InvalidArgumentError("NN-AMM: a training feature is not finite");
  m.mean_ = (all.cast<double>().colwise().sum() / static_cast<double>(all.rows())).cast<float>();
  if (o.input_components > 0) {
    const int k =
        static_cast<int>(std::min<Eigen::Index>(o.input_components, std::min(all.rows(), d)));
    POSECAST_ASSIGN_OR_RETURN(PcaProjection pca, LearnPca(all, k, o.seed));
    m.mean_ = pca.mean;
    m.basis_ = pca.basis;
  }
  {
    FeatureMatrix centred = all.rowwise() - m.mean_;
    const FeatureMatrix projected =
        m.basis_.rows() > 0 ? FeatureMatrix(centred * m.basis_.transpose()) : centred;
    m.scale_ = (projected.cast<double>().colwise().squaredNorm() /
                static_cast<double>(std::max<Eigen::Index>(1, projected.rows())))
                   .cwiseSqrt()
                   .cast<float>()
                   .cwiseMax(kMinScale);
  }

  // the key-pose layer: every key pose (NN-AMM) or the clusters' prototypes (NND-AMM)
  Eigen::MatrixXd keys(static_cast<Eigen::Index>(poses.size()), 3 * kJointCount);
  for (size_t i = 0; i < poses.size(); ++i)
    keys.row(static_cast<Eigen::Index>(i)) = Flat(poses.poses[i]).transpose();
  Eigen::MatrixXd layer = keys;
  if (o.kind == NnAmmKind::kNndAmm) {
    POSECAST_ASSIGN_OR_RETURN(const Linkage linkage, SingleLinkage(keys, o.threads));
    const std::vector<double> coefficients = InconsistencyCoefficients(linkage);
    POSECAST_ASSIGN_OR_RETURN(const std::vector<std::vector<int>> clusters,
                              SelectClusters(linkage, coefficients, o.threshold));
    POSECAST_ASSIGN_OR_RETURN(layer, ClusterPrototypes(keys, clusters));
  }
  for (Eigen::Index i = 0; i < layer.rows(); ++i) {
    Pose15 p;
    for (int j = 0; j < kJointCount; ++j) p[j] = layer.row(i).segment<3>(3 * j).transpose();
    m.key_poses_.push_back(p);
  }

  // structure identification (Algorithm 1), then the parts (Algorithm 2)
  const int k_in = static_cast<int>(m.scale_.size());
  POSECAST_ASSIGN_OR_RETURN(
      NnGraph graph, IdentifyStructure(AmmNetwork(o.kind, k_in, static_cast<int>(m.actions_.size()),
                                                  static_cast<int>(layer.rows()))));
  m.x_ = graph.Find("X");
  m.a_ = graph.Find("A");
  m.y_ = graph.Find("Y");
  m.j_ = graph.Find("J");
  POSECAST_ASSIGN_OR_RETURN(m.net_, NeuralNet::Create(graph, o.seed));
  std::vector<bool> desired(graph.groups.size(), false);
  desired[static_cast<size_t>(m.x_)] = desired[static_cast<size_t>(m.a_)] = true;
  if (o.kind == NnAmmKind::kNnAmm)
    desired[static_cast<size_t>(m.y_)] = true;
  else
    desired[static_cast<size_t>(m.j_)] = true;
  if (o.kind == NnAmmKind::kNndAmm) {
    // the joints are the prototypes' combination: Y' -> J holds them, fixed, and J has no bias
    const int e = EdgeIndex(graph, m.y_, m.j_);
    if (e < 0) return InternalError("NND-AMM: the structure has no edge Y' -> J");
    m.net_.weights(e) = layer.cast<float>();
    m.net_.set_edge_frozen(e, true);
    m.net_.bias(m.j_).setZero();
    m.net_.set_bias_frozen(m.j_, true);
  }
  POSECAST_ASSIGN_OR_RETURN(const std::vector<NnPart> parts, PartSequence(graph, desired));
  // an edge a later part adds starts at zero: that part starts from the function the previous
  // part learned (Algorithm 2's "initial values of synaptic weights in Part_{i-1}")
  for (size_t e = 0; e < graph.edges.size(); ++e)
    if (!parts.empty() &&
        !std::binary_search(parts[0].edges.begin(), parts[0].edges.end(), static_cast<int>(e)) &&
        !m.net_.edge_frozen(static_cast<int>(e)))
      m.net_.weights(static_cast<int>(e)).setZero();

  // the data: the key poses' own frames and the training frames; validation for early stopping
  auto data_of = [&](const std::vector<const TrainingSet*>& sets) -> StatusOr<NnBatchData> {
    TrainingSet joined;
    for (const TrainingSet* s : sets) {
      const Eigen::Index at = joined.features.rows();
      joined.features.conservativeResize(at + s->features.rows(), d);
      joined.features.bottomRows(s->features.rows()) = s->features;
      joined.poses.insert(joined.poses.end(), s->poses.begin(), s->poses.end());
      joined.meta.insert(joined.meta.end(), s->meta.begin(), s->meta.end());
    }
    NnBatchData b;
    b.input_groups = {m.x_};
    POSECAST_ASSIGN_OR_RETURN(FeatureMatrix in, m.InputLayer(joined.features));
    b.inputs.push_back(std::move(in));
    NnTarget a;
    a.group = m.a_;
    a.classes = ActionClasses(joined, m.actions_);
    a.weight = o.action_weight;
    b.targets.push_back(std::move(a));
    NnTarget y;
    if (o.kind == NnAmmKind::kNnAmm) {
      y.group = m.y_;
      y.classes = NearestKeyPoses(joined, keys, o.threads);
    } else {
      y.group = m.j_;
      y.values = JointRows(joined);
      // the mean over the 45 coordinates, in units of joint_sigma_m: beside A's cross-entropy
      y.weight = 1.0 / (3.0 * kJointCount * o.joint_sigma_m * o.joint_sigma_m);
    }
    b.targets.push_back(std::move(y));
    return b;
  };
  POSECAST_ASSIGN_OR_RETURN(const NnBatchData train_data, data_of({&poses, &train}));
  std::optional<NnBatchData> val_data;
  if (validation.size() > 0) {
    POSECAST_ASSIGN_OR_RETURN(NnBatchData v, data_of({&validation}));
    val_data = std::move(v);
  }
  NnTrainOptions to = o.train;
  to.threads = o.threads;
  NnAmmReport rep;
  rep.key_poses = static_cast<int>(poses.size());
  rep.prototypes = static_cast<int>(layer.rows());
  for (size_t p = 0; p < parts.size(); ++p) {
    to.seed = o.seed + 7919 * (p + 1);
    NnTrainReport tr;
    POSECAST_RETURN_IF_ERROR(
        m.net_.Train(train_data, val_data ? &*val_data : nullptr, to, parts[p].edges, &tr));
    rep.parts.push_back(std::move(tr));
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report) *report = std::move(rep);
  return m;
}

StatusOr<std::vector<Pose15>> NnAmmModel::Estimate(const Eigen::Ref<const FeatureMatrix>& q,
                                                   int threads, Eigen::MatrixXd* votes) const {
  if (x_ < 0) return InvalidArgumentError("NN-AMM: the model is not trained");
  const OmpThreads one(1);  // as in Train: the same bits for any OpenMP thread count
  NnBatchData b;
  b.input_groups = {x_};
  POSECAST_ASSIGN_OR_RETURN(FeatureMatrix in, InputLayer(q));
  b.inputs.push_back(std::move(in));
  POSECAST_ASSIGN_OR_RETURN(const std::vector<FeatureMatrix> out, net_.Forward(b, {}, threads));
  std::vector<Pose15> poses(static_cast<size_t>(q.rows()));
  for (Eigen::Index r = 0; r < q.rows(); ++r) {
    if (kind_ == NnAmmKind::kNnAmm) {
      Eigen::Index best = 0;
      out[static_cast<size_t>(y_)].row(r).maxCoeff(&best);
      poses[static_cast<size_t>(r)] = key_poses_[static_cast<size_t>(best)];
    } else {
      const Eigen::RowVectorXf j = out[static_cast<size_t>(j_)].row(r);
      poses[static_cast<size_t>(r)] = Unflat(j.data());
    }
  }
  if (votes) *votes = out[static_cast<size_t>(a_)].cast<double>();
  return poses;
}

void NnAmmModel::Put(ByteWriter& w) const {
  w.U8(static_cast<uint8_t>(kind_));
  w.U32(static_cast<uint32_t>(actions_.size()));
  for (const std::string& a : actions_) w.Str(a);
  w.F64(threshold_);
  for (const Pose15& p : key_poses_)
    for (const Eigen::Vector3d& j : p)
      for (int k = 0; k < 3; ++k) w.F64(j[k]);
  w.U32(static_cast<uint32_t>(basis_.rows()));
  w.F32Array(mean_.data(), static_cast<size_t>(mean_.size()));
  w.F32Array(basis_.data(), static_cast<size_t>(basis_.size()));
  w.U32(static_cast<uint32_t>(scale_.size()));
  w.F32Array(scale_.data(), static_cast<size_t>(scale_.size()));
  net_.Put(w);
}

StatusOr<NnAmmModel> NnAmmModel::Get(ByteReader& r, uint64_t key_poses, uint64_t dimension,
                                     const std::string& name) {
  auto bad = [&](const std::string& what) { return InvalidArgumentError(name + ": " + what); };
  NnAmmModel m;
  const uint64_t kind = r.U8("the NN-AMM kind");
  const uint64_t actions = r.U32("the action count");
  if (!r.ok()) return InvalidArgumentError(r.error());
  if (kind != 1 && kind != 2) return bad("NN-AMM kind " + std::to_string(kind) + " (1 or 2)");
  if (actions == 0 || actions > 100000) return bad(std::to_string(actions) + " actions");
  m.kind_ = static_cast<NnAmmKind>(kind);
  for (uint64_t a = 0; a < actions; ++a) m.actions_.push_back(r.Str("an action name"));
  m.threshold_ = r.F64("the threshold");
  if (!r.Need(key_poses * 45 * 8, "the key poses")) return InvalidArgumentError(r.error());
  m.key_poses_.resize(key_poses);
  for (Pose15& p : m.key_poses_)
    for (Eigen::Vector3d& j : p)
      for (int k = 0; k < 3; ++k) j[k] = r.F64("the key poses");
  const uint64_t k = r.U32("the input component count");
  if (!r.ok()) return InvalidArgumentError(r.error());
  if (k > dimension)
    return bad(std::to_string(k) + " input components for a feature of " +
               std::to_string(dimension));
  if (!r.Need((dimension + k * dimension) * 4, "the input layer"))
    return InvalidArgumentError(r.error());
  m.mean_.resize(static_cast<Eigen::Index>(dimension));
  r.F32Array(m.mean_.data(), dimension, "the input mean");
  m.basis_.resize(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(dimension));
  r.F32Array(m.basis_.data(), k * dimension, "the input basis");
  const uint64_t s = r.U32("the input scale count");
  if (!r.ok()) return InvalidArgumentError(r.error());
  if (s != (k > 0 ? k : dimension))
    return bad(std::to_string(s) + " input scales, expected " +
               std::to_string(k > 0 ? k : dimension));
  if (!r.Need(s * 4, "the input scales")) return InvalidArgumentError(r.error());
  m.scale_.resize(static_cast<Eigen::Index>(s));
  r.F32Array(m.scale_.data(), s, "the input scales");
  if (!m.mean_.allFinite() || !m.basis_.allFinite() || !(m.scale_.array() > 0).all() ||
      !m.scale_.allFinite())
    return bad("the input layer has a value that is not finite (or a scale <= 0)");
  POSECAST_ASSIGN_OR_RETURN(m.net_, NeuralNet::Get(r, name));
  const NnGraph& g = m.net_.graph();
  m.x_ = g.Find("X");
  m.a_ = g.Find("A");
  m.y_ = g.Find("Y");
  m.j_ = g.Find("J");
  const bool nnd = m.kind_ == NnAmmKind::kNndAmm;
  if (m.x_ < 0 || m.a_ < 0 || m.y_ < 0 || (nnd && m.j_ < 0))
    return bad("the network lacks a group X, A, Y" + std::string(nnd ? " or J" : ""));
  const auto size = [&](int group) { return static_cast<uint64_t>(g.groups[group].size); };
  if (size(m.x_) != s || size(m.a_) != actions || size(m.y_) != key_poses ||
      (nnd && size(m.j_) != 3 * kJointCount) ||
      g.groups[static_cast<size_t>(m.x_)].role != NnRole::kInput)
    return bad("the network's groups do not match the model (inputs " + std::to_string(size(m.x_)) +
               " of " + std::to_string(s) + ", actions " + std::to_string(size(m.a_)) + " of " +
               std::to_string(actions) + ", key poses " + std::to_string(size(m.y_)) + " of " +
               std::to_string(key_poses) + ")");
  for (size_t i = 0; i < g.groups.size(); ++i)
    if (g.groups[i].role == NnRole::kInput && static_cast<int>(i) != m.x_)
      return bad("the network has an input group besides X");
  // exactly the structure Train builds (Fig. 4.9 / 4.11), so that every output is computed
  const NnActivation softmax = NnActivation::kSoftmax;
  if (g.groups[static_cast<size_t>(m.a_)].activation != softmax ||
      g.groups[static_cast<size_t>(m.y_)].activation != softmax ||
      (nnd && g.groups[static_cast<size_t>(m.j_)].activation != NnActivation::kLinear))
    return bad("the network's A and Y must be softmax groups" +
               std::string(nnd ? " and J linear" : ""));
  std::vector<std::pair<int, int>> want = {{m.x_, m.a_}, {m.x_, m.y_}, {m.a_, m.y_}};
  if (nnd) want.push_back({m.y_, m.j_});
  std::vector<std::pair<int, int>> have;
  for (const NnEdge& e : g.edges) have.push_back({e.from, e.to});
  std::sort(want.begin(), want.end());
  std::sort(have.begin(), have.end());
  if (have != want)
    return bad("the network's edges are not X -> A, X -> Y, A -> Y" +
               std::string(nnd ? ", Y -> J" : "") + " (" + std::to_string(have.size()) + " edges)");
  for (const Pose15& p : m.key_poses_)
    for (const Eigen::Vector3d& j : p)
      if (!j.allFinite()) return bad("a key pose is not finite");
  if (!std::isfinite(m.threshold_) || m.threshold_ < 0)
    return bad("the threshold is not a finite number >= 0");
  return m;
}

}  // namespace posecast

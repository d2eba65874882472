#include "posecast/estimators/neural_net.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "omp_threads.h"
#include "posecast/core/parallel.h"
#include "posecast/core/rng.h"

namespace posecast {
namespace {

// a batch's rows are split into this many chunks, whatever the thread count, and their
// gradients summed in chunk order: the bytes do not depend on the threads
constexpr size_t kChunks = 4;

using RowMat = FeatureMatrix;

struct Grads {
  std::vector<Eigen::MatrixXf> w;
  std::vector<Eigen::VectorXf> b;
};

void ZeroLike(const std::vector<Eigen::MatrixXf>& w, const std::vector<Eigen::VectorXf>& b,
              Grads* g) {
  g->w.resize(w.size());
  g->b.resize(b.size());
  for (size_t e = 0; e < w.size(); ++e) g->w[e].setZero(w[e].rows(), w[e].cols());
  for (size_t i = 0; i < b.size(); ++i) g->b[i].setZero(b[i].size());
}

void Activate(NnActivation act, RowMat* z) {
  switch (act) {
    case NnActivation::kLinear: break;
    case NnActivation::kSoftmax:
      for (Eigen::Index r = 0; r < z->rows(); ++r) {
        auto row = z->row(r);
        const float m = row.maxCoeff();
        row = (row.array() - m).exp();
        row /= row.sum();
      }
      break;
    case NnActivation::kTanh: *z = z->array().tanh(); break;
    case NnActivation::kRelu: *z = z->array().max(0.0f); break;
    case NnActivation::kSigmoid: *z = (1.0f + (-z->array()).exp()).inverse(); break;
  }
}

}  // namespace

StatusOr<size_t> NnBatchData::Rows() const {
  if (inputs.size() != input_groups.size() || inputs.empty())
    return InvalidArgumentError("neural network: one input matrix per input group expected");
  const size_t n = static_cast<size_t>(inputs[0].rows());
  for (const FeatureMatrix& m : inputs)
    if (static_cast<size_t>(m.rows()) != n)
      return InvalidArgumentError("neural network: the input matrices have different row counts");
  for (const NnTarget& t : targets) {
    const size_t rows =
        static_cast<size_t>(t.classes.size() > 0 ? t.classes.size() : t.values.rows());
    if (rows != n)
      return InvalidArgumentError("neural network: a target has " + std::to_string(rows) +
                                  " rows, the inputs " + std::to_string(n));
  }
  return n;
}

StatusOr<NeuralNet> NeuralNet::Create(NnGraph graph, uint64_t seed) {
  POSECAST_RETURN_IF_ERROR(graph.Validate());
  NeuralNet net;
  POSECAST_ASSIGN_OR_RETURN(net.order_, graph.TopologicalOrder());
  Rng rng = Rng::Stream(seed, 0x4E4E);
  for (const NnEdge& e : graph.edges) {
    const int fan_in = graph.groups[static_cast<size_t>(e.from)].size;
    const int fan_out = graph.groups[static_cast<size_t>(e.to)].size;
    const double limit = std::sqrt(6.0 / (fan_in + fan_out));
    Eigen::MatrixXf w(fan_in, fan_out);
    for (Eigen::Index c = 0; c < w.cols(); ++c)
      for (Eigen::Index r = 0; r < w.rows(); ++r)
        w(r, c) = static_cast<float>(rng.Uniform(-limit, limit));
    net.weights_.push_back(std::move(w));
  }
  for (const NnGroup& g : graph.groups)
    net.biases_.push_back(g.role == NnRole::kInput ? Eigen::VectorXf()
                                                   : Eigen::VectorXf::Zero(g.size));
  net.edge_frozen_.assign(graph.edges.size(), false);
  net.bias_frozen_.assign(graph.groups.size(), false);
  net.graph_ = std::move(graph);
  return net;
}

size_t NeuralNet::parameter_count() const {
  size_t n = 0;
  for (const Eigen::MatrixXf& w : weights_) n += static_cast<size_t>(w.size());
  for (const Eigen::VectorXf& b : biases_) n += static_cast<size_t>(b.size());
  return n;
}

std::vector<float> NeuralNet::Parameters() const {
  std::vector<float> out;
  out.reserve(parameter_count());
  for (const Eigen::MatrixXf& w : weights_) out.insert(out.end(), w.data(), w.data() + w.size());
  for (const Eigen::VectorXf& b : biases_) out.insert(out.end(), b.data(), b.data() + b.size());
  return out;
}

Status NeuralNet::SetParameters(const std::vector<float>& values) {
  if (values.size() != parameter_count())
    return InvalidArgumentError("neural network: " + std::to_string(values.size()) +
                                " parameters given, the network has " +
                                std::to_string(parameter_count()));
  size_t at = 0;
  for (Eigen::MatrixXf& w : weights_) {
    std::copy(values.begin() + static_cast<long>(at),
              values.begin() + static_cast<long>(at + w.size()), w.data());
    at += static_cast<size_t>(w.size());
  }
  for (Eigen::VectorXf& b : biases_) {
    std::copy(values.begin() + static_cast<long>(at),
              values.begin() + static_cast<long>(at + b.size()), b.data());
    at += static_cast<size_t>(b.size());
  }
  return Status::Ok();
}

namespace {

// The work of one chunk of rows: forward, the loss summed over its rows and, with `grads`, the
// gradient of that sum. `active` marks the edges in use, `reached` the groups they reach.
class NetPass {
 public:
  NetPass(const NnGraph& graph, const std::vector<int>& order,
          const std::vector<Eigen::MatrixXf>& weights, const std::vector<Eigen::VectorXf>& biases,
          const std::vector<bool>& active, const std::vector<bool>& reached)
      : graph_(graph), order_(order), w_(weights), b_(biases), active_(active), reached_(reached) {}

  Status Run(const NnBatchData& data, Eigen::Index r0, Eigen::Index rows, std::vector<RowMat>* acts,
             double* loss, Grads* grads, const std::vector<bool>* edge_frozen) const {
    const size_t groups = graph_.groups.size();
    acts->assign(groups, RowMat());
    for (size_t i = 0; i < data.input_groups.size(); ++i) {
      const int g = data.input_groups[i];
      (*acts)[static_cast<size_t>(g)] = data.inputs[i].middleRows(r0, rows);
    }
    for (int g : order_) {
      const NnGroup& group = graph_.groups[static_cast<size_t>(g)];
      if (group.role == NnRole::kInput || !reached_[static_cast<size_t>(g)]) continue;
      RowMat z = b_[static_cast<size_t>(g)].transpose().replicate(rows, 1);
      for (size_t e = 0; e < graph_.edges.size(); ++e) {
        if (!active_[e] || graph_.edges[e].to != g) continue;
        const RowMat& a = (*acts)[static_cast<size_t>(graph_.edges[e].from)];
        if (a.rows() != rows)
          return InvalidArgumentError(
              "neural network: group '" +
              graph_.groups[static_cast<size_t>(graph_.edges[e].from)].name +
              "' has no values (an input without data?)");
        z.noalias() += a * w_[e];
      }
      Activate(group.activation, &z);
      (*acts)[static_cast<size_t>(g)] = std::move(z);
    }
    if (!loss) return Status::Ok();
    // losses and their gradients with respect to each target group's activation / logits
    std::vector<RowMat> d_act(groups), d_logit_direct(groups);
    double sum = 0;
    for (const NnTarget& t : data.targets) {
      const size_t g = static_cast<size_t>(t.group);
      if (!reached_[g]) continue;
      const RowMat& a = (*acts)[g];
      const NnGroup& group = graph_.groups[g];
      const float w = static_cast<float>(t.weight);
      if (group.activation == NnActivation::kSoftmax) {
        RowMat target;
        if (t.classes.size() > 0) {
          target.setZero(rows, group.size);
          for (Eigen::Index r = 0; r < rows; ++r) target(r, t.classes[r0 + r]) = 1.0f;
        } else {
          target = t.values.middleRows(r0, rows);
        }
        sum -= t.weight * (target.array() * (a.array().max(1e-30f)).log()).cast<double>().sum();
        if (grads) {
          RowMat d = w * (a - target);
          if (d_logit_direct[g].size() == 0)
            d_logit_direct[g] = std::move(d);
          else
            d_logit_direct[g] += d;
        }
      } else {
        const RowMat diff = a - t.values.middleRows(r0, rows);
        sum += 0.5 * t.weight * diff.cast<double>().squaredNorm();
        if (grads) {
          if (d_act[g].size() == 0)
            d_act[g] = w * diff;
          else
            d_act[g] += w * diff;
        }
      }
    }
    *loss = sum;
    if (!grads) return Status::Ok();
    for (auto it = order_.rbegin(); it != order_.rend(); ++it) {
      const size_t g = static_cast<size_t>(*it);
      const NnGroup& group = graph_.groups[g];
      if (group.role == NnRole::kInput || !reached_[g]) continue;
      const RowMat& a = (*acts)[g];
      RowMat dz;
      const bool has_up = d_act[g].size() > 0;
      switch (group.activation) {
        case NnActivation::kLinear:
          if (has_up) dz = d_act[g];
          break;
        case NnActivation::kSoftmax:
          if (has_up) {
            const Eigen::VectorXf dot = (d_act[g].array() * a.array()).rowwise().sum();
            dz = a.array() * (d_act[g].colwise() - dot).array();
          }
          break;
        case NnActivation::kTanh:
          if (has_up) dz = d_act[g].array() * (1.0f - a.array().square());
          break;
        case NnActivation::kRelu:
          if (has_up) dz = d_act[g].array() * (a.array() > 0.0f).cast<float>();
          break;
        case NnActivation::kSigmoid:
          if (has_up) dz = d_act[g].array() * a.array() * (1.0f - a.array());
          break;
      }
      if (d_logit_direct[g].size() > 0) {
        if (dz.size() == 0)
          dz = d_logit_direct[g];
        else
          dz += d_logit_direct[g];
      }
      if (dz.size() == 0) continue;  // nothing downstream of this group has a target
      grads->b[g] += dz.colwise().sum().transpose();
      for (size_t e = 0; e < graph_.edges.size(); ++e) {
        if (!active_[e] || static_cast<size_t>(graph_.edges[e].to) != g) continue;
        const size_t from = static_cast<size_t>(graph_.edges[e].from);
        if (!(edge_frozen && (*edge_frozen)[e]))
          grads->w[e].noalias() += (*acts)[from].transpose() * dz;
        if (graph_.groups[from].role == NnRole::kInput) continue;
        if (d_act[from].size() == 0) d_act[from].setZero(rows, graph_.groups[from].size);
        d_act[from].noalias() += dz * w_[e].transpose();
      }
    }
    return Status::Ok();
  }

 private:
  const NnGraph& graph_;
  const std::vector<int>& order_;
  const std::vector<Eigen::MatrixXf>& w_;
  const std::vector<Eigen::VectorXf>& b_;
  const std::vector<bool>& active_;
  const std::vector<bool>& reached_;
};

// the edges in use and the groups they reach (inputs always)
Status Reach(const NnGraph& graph, const std::vector<int>& order, const std::vector<int>& edges,
             std::vector<bool>* active, std::vector<bool>* reached) {
  active->assign(graph.edges.size(), edges.empty());
  for (int e : edges) {
    if (e < 0 || static_cast<size_t>(e) >= graph.edges.size())
      return InvalidArgumentError("neural network: edge " + std::to_string(e) + " of " +
                                  std::to_string(graph.edges.size()));
    (*active)[static_cast<size_t>(e)] = true;
  }
  reached->assign(graph.groups.size(), false);
  for (int g : order) {
    if (graph.groups[static_cast<size_t>(g)].role == NnRole::kInput) {
      (*reached)[static_cast<size_t>(g)] = true;
      continue;
    }
    for (size_t e = 0; e < graph.edges.size(); ++e)
      if ((*active)[e] && graph.edges[e].to == g &&
          (*reached)[static_cast<size_t>(graph.edges[e].from)])
        (*reached)[static_cast<size_t>(g)] = true;
  }
  return Status::Ok();
}

Status CheckData(const NnGraph& graph, const NnBatchData& data) {
  POSECAST_ASSIGN_OR_RETURN(const size_t rows, data.Rows());
  (void)rows;
  for (size_t i = 0; i < data.input_groups.size(); ++i) {
    const int g = data.input_groups[i];
    if (g < 0 || static_cast<size_t>(g) >= graph.groups.size() ||
        graph.groups[static_cast<size_t>(g)].role != NnRole::kInput)
      return InvalidArgumentError("neural network: input " + std::to_string(i) +
                                  " names no input group");
    if (data.inputs[i].cols() != graph.groups[static_cast<size_t>(g)].size)
      return InvalidArgumentError("neural network: input group '" +
                                  graph.groups[static_cast<size_t>(g)].name + "' has " +
                                  std::to_string(graph.groups[static_cast<size_t>(g)].size) +
                                  " neurons, the data " + std::to_string(data.inputs[i].cols()));
    if (!data.inputs[i].allFinite())
      return InvalidArgumentError("neural network: input group '" +
                                  graph.groups[static_cast<size_t>(g)].name +
                                  "' has a value that is not finite");
  }
  for (const NnTarget& t : data.targets) {
    if (t.group < 0 || static_cast<size_t>(t.group) >= graph.groups.size() ||
        graph.groups[static_cast<size_t>(t.group)].role == NnRole::kInput)
      return InvalidArgumentError("neural network: a target names no hidden or output group");
    const NnGroup& g = graph.groups[static_cast<size_t>(t.group)];
    if (t.classes.size() > 0) {
      if (g.activation != NnActivation::kSoftmax)
        return InvalidArgumentError("neural network: class targets need a softmax group, '" +
                                    g.name + "' is " + NnActivationName(g.activation));
      if (t.classes.minCoeff() < 0 || t.classes.maxCoeff() >= g.size)
        return InvalidArgumentError("neural network: a class of group '" + g.name +
                                    "' is outside [0, " + std::to_string(g.size) + ")");
    } else if (t.values.cols() != g.size || !t.values.allFinite()) {
      return InvalidArgumentError("neural network: the targets of group '" + g.name + "' need " +
                                  std::to_string(g.size) + " finite values per row");
    } else if (g.activation == NnActivation::kSoftmax) {
      for (Eigen::Index r = 0; r < t.values.rows(); ++r)
        if (t.values.row(r).minCoeff() < 0 || std::abs(t.values.row(r).sum() - 1.0f) > 1e-4f)
          return InvalidArgumentError("neural network: row " + std::to_string(r) +
                                      " of the targets of softmax group '" + g.name +
                                      "' is not a distribution (values >= 0 summing to 1)");
    }
    if (!(t.weight >= 0) || !std::isfinite(t.weight))
      return InvalidArgumentError("neural network: the loss weight of group '" + g.name +
                                  "' must be a finite number >= 0");
  }
  return Status::Ok();
}

}  // namespace

StatusOr<std::vector<FeatureMatrix>> NeuralNet::Forward(const NnBatchData& data,
                                                        const std::vector<int>& edges,
                                                        int threads) const {
  NnBatchData inputs_only;
  inputs_only.input_groups = data.input_groups;
  inputs_only.inputs = data.inputs;
  POSECAST_RETURN_IF_ERROR(CheckData(graph_, inputs_only));
  std::vector<bool> active, reached;
  POSECAST_RETURN_IF_ERROR(Reach(graph_, order_, edges, &active, &reached));
  const size_t rows = static_cast<size_t>(data.inputs[0].rows());
  NetPass pass(graph_, order_, weights_, biases_, active, reached);
  std::vector<FeatureMatrix> out(graph_.groups.size());
  for (size_t g = 0; g < out.size(); ++g)
    if (reached[g]) out[g].resize(static_cast<Eigen::Index>(rows), graph_.groups[g].size);
  std::vector<Status> status(rows == 0 ? 0 : (rows + 63) / 64);
  ParallelFor(
      status.size(),
      [&](size_t c0, size_t c1) {
        const OmpThreads one(1);  // this loop is the parallelism
        for (size_t c = c0; c < c1; ++c) {
          const Eigen::Index r0 = static_cast<Eigen::Index>(c * 64);
          const Eigen::Index n = std::min<Eigen::Index>(64, static_cast<Eigen::Index>(rows) - r0);
          std::vector<RowMat> acts;
          status[c] = pass.Run(inputs_only, r0, n, &acts, nullptr, nullptr, nullptr);
          if (!status[c].ok()) continue;
          for (size_t g = 0; g < out.size(); ++g)
            if (reached[g]) out[g].middleRows(r0, n) = acts[g];
        }
      },
      threads, 1);
  for (const Status& s : status) POSECAST_RETURN_IF_ERROR(s);
  return out;
}

namespace {

// loss (mean over rows) and gradient over rows [r0, r0 + n) in kChunks fixed chunks
Status ChunkedLoss(const NetPass& pass, const NnBatchData& data, Eigen::Index r0, Eigen::Index n,
                   const std::vector<Eigen::MatrixXf>& w, const std::vector<Eigen::VectorXf>& b,
                   const std::vector<bool>* edge_frozen, int threads, double* loss, Grads* grads) {
  const size_t chunks =
      std::min<size_t>(kChunks, static_cast<size_t>(std::max<Eigen::Index>(n, 1)));
  std::vector<double> losses(chunks, 0);
  std::vector<Grads> parts(grads ? chunks : 0);
  std::vector<Status> status(chunks);
  ParallelFor(
      chunks,
      [&](size_t c0, size_t c1) {
        const OmpThreads one(1);  // this loop is the parallelism
        for (size_t c = c0; c < c1; ++c) {
          const Eigen::Index begin =
              r0 + n * static_cast<Eigen::Index>(c) / static_cast<Eigen::Index>(chunks);
          const Eigen::Index end =
              r0 + n * static_cast<Eigen::Index>(c + 1) / static_cast<Eigen::Index>(chunks);
          if (grads) ZeroLike(w, b, &parts[c]);
          std::vector<RowMat> acts;
          status[c] = pass.Run(data, begin, end - begin, &acts, &losses[c],
                               grads ? &parts[c] : nullptr, edge_frozen);
        }
      },
      threads, 1);
  for (const Status& s : status) POSECAST_RETURN_IF_ERROR(s);
  double sum = 0;
  for (double l : losses) sum += l;
  *loss = sum / static_cast<double>(std::max<Eigen::Index>(n, 1));
  if (grads) {
    *grads = std::move(parts[0]);
    for (size_t c = 1; c < chunks; ++c) {
      for (size_t e = 0; e < grads->w.size(); ++e) grads->w[e] += parts[c].w[e];
      for (size_t g = 0; g < grads->b.size(); ++g) grads->b[g] += parts[c].b[g];
    }
    const float inv = 1.0f / static_cast<float>(std::max<Eigen::Index>(n, 1));
    for (Eigen::MatrixXf& m : grads->w) m *= inv;
    for (Eigen::VectorXf& v : grads->b) v *= inv;
  }
  return Status::Ok();
}

}  // namespace

StatusOr<double> NeuralNet::Loss(const NnBatchData& data, const std::vector<int>& edges,
                                 std::vector<float>* gradient, int threads) const {
  POSECAST_RETURN_IF_ERROR(CheckData(graph_, data));
  std::vector<bool> active, reached;
  POSECAST_RETURN_IF_ERROR(Reach(graph_, order_, edges, &active, &reached));
  NetPass pass(graph_, order_, weights_, biases_, active, reached);
  double loss = 0;
  Grads g;
  POSECAST_RETURN_IF_ERROR(ChunkedLoss(pass, data, 0, data.inputs[0].rows(), weights_, biases_,
                                       nullptr, threads, &loss, gradient ? &g : nullptr));
  if (gradient) {
    gradient->clear();
    for (const Eigen::MatrixXf& m : g.w)
      gradient->insert(gradient->end(), m.data(), m.data() + m.size());
    for (const Eigen::VectorXf& v : g.b)
      gradient->insert(gradient->end(), v.data(), v.data() + v.size());
  }
  return loss;
}

namespace {

NnBatchData SelectBatch(const NnBatchData& data, const std::vector<size_t>& rows) {
  NnBatchData out;
  out.input_groups = data.input_groups;
  for (const FeatureMatrix& m : data.inputs) {
    FeatureMatrix s(static_cast<Eigen::Index>(rows.size()), m.cols());
    for (size_t i = 0; i < rows.size(); ++i) s.row(static_cast<Eigen::Index>(i)) = m.row(rows[i]);
    out.inputs.push_back(std::move(s));
  }
  for (const NnTarget& t : data.targets) {
    NnTarget s;
    s.group = t.group;
    s.weight = t.weight;
    if (t.classes.size() > 0) {
      s.classes.resize(static_cast<Eigen::Index>(rows.size()));
      for (size_t i = 0; i < rows.size(); ++i)
        s.classes[static_cast<Eigen::Index>(i)] = t.classes[rows[i]];
    } else {
      s.values.resize(static_cast<Eigen::Index>(rows.size()), t.values.cols());
      for (size_t i = 0; i < rows.size(); ++i)
        s.values.row(static_cast<Eigen::Index>(i)) = t.values.row(rows[i]);
    }
    out.targets.push_back(std::move(s));
  }
  return out;
}

}  // namespace

Status NeuralNet::Train(const NnBatchData& train, const NnBatchData* validation,
                        const NnTrainOptions& o, const std::vector<int>& edges,
                        NnTrainReport* report) {
  if (o.epochs < 1 || o.batch < 1 || !(o.learning_rate > 0) || !(o.beta1 >= 0 && o.beta1 < 1) ||
      !(o.beta2 >= 0 && o.beta2 < 1) || !(o.epsilon > 0) || !(o.weight_decay >= 0) ||
      o.patience < 0)
    return InvalidArgumentError(
        "neural network: training needs epochs >= 1, batch >= 1, a learning rate > 0, betas in "
        "[0, 1), epsilon > 0, weight decay >= 0 and patience >= 0");
  POSECAST_RETURN_IF_ERROR(CheckData(graph_, train));
  if (validation) POSECAST_RETURN_IF_ERROR(CheckData(graph_, *validation));
  const size_t n = static_cast<size_t>(train.inputs[0].rows());
  if (n == 0) return InvalidArgumentError("neural network: no training rows");
  std::vector<bool> active, reached;
  POSECAST_RETURN_IF_ERROR(Reach(graph_, order_, edges, &active, &reached));
  NnTrainReport local;
  NnTrainReport& rep = report ? *report : local;
  rep = NnTrainReport();
  Grads m, v, g;
  ZeroLike(weights_, biases_, &m);
  ZeroLike(weights_, biases_, &v);
  std::vector<Eigen::MatrixXf> best_w = weights_;
  std::vector<Eigen::VectorXf> best_b = biases_;
  // the weights the part starts from are a candidate too (the previous part's result)
  double best = std::numeric_limits<double>::infinity();
  if (validation) {
    POSECAST_ASSIGN_OR_RETURN(best, Loss(*validation, edges, nullptr, o.threads));
    if (!std::isfinite(best)) best = std::numeric_limits<double>::infinity();
  }
  int since_best = 0;
  long step = 0;
  Rng rng = Rng::Stream(o.seed, 0x4E54);
  std::vector<size_t> perm(n);
  std::iota(perm.begin(), perm.end(), size_t{0});
  const float lr = static_cast<float>(o.learning_rate), b1 = static_cast<float>(o.beta1),
              b2 = static_cast<float>(o.beta2), eps = static_cast<float>(o.epsilon),
              wd = static_cast<float>(o.weight_decay);
  for (int epoch = 0; epoch < o.epochs; ++epoch) {
    for (size_t i = n; i > 1; --i) std::swap(perm[i - 1], perm[rng.UniformInt(i)]);
    double epoch_loss = 0;
    size_t batches = 0;
    for (size_t at = 0; at < n; at += static_cast<size_t>(o.batch)) {
      const std::vector<size_t> rows(perm.begin() + static_cast<long>(at),
                                     perm.begin() + static_cast<long>(std::min(n, at + o.batch)));
      const NnBatchData batch = SelectBatch(train, rows);
      NetPass pass(graph_, order_, weights_, biases_, active, reached);
      double loss = 0;
      POSECAST_RETURN_IF_ERROR(ChunkedLoss(pass, batch, 0, static_cast<Eigen::Index>(rows.size()),
                                           weights_, biases_, &edge_frozen_, o.threads, &loss, &g));
      epoch_loss += loss;
      ++batches;
      ++step;
      const float c1 = 1.0f - std::pow(b1, static_cast<float>(step));
      const float c2 = 1.0f - std::pow(b2, static_cast<float>(step));
      auto adam = [&](auto& param, auto& grad, auto& mm, auto& vv) {
        mm = b1 * mm + (1.0f - b1) * grad;
        vv = b2 * vv + (1.0f - b2) * grad.cwiseProduct(grad);
        param.array() -= lr * (mm.array() / c1) / ((vv.array() / c2).sqrt() + eps);
      };
      for (size_t e = 0; e < weights_.size(); ++e) {
        if (!active[e] || edge_frozen_[e]) continue;
        if (wd > 0) g.w[e] += wd * weights_[e];
        adam(weights_[e], g.w[e], m.w[e], v.w[e]);
      }
      for (size_t k = 0; k < biases_.size(); ++k) {
        if (!reached[k] || bias_frozen_[k] || biases_[k].size() == 0) continue;
        adam(biases_[k], g.b[k], m.b[k], v.b[k]);
      }
    }
    rep.train_loss.push_back(epoch_loss / static_cast<double>(std::max<size_t>(batches, 1)));
    if (!validation) {
      rep.best_epoch = epoch;
      continue;
    }
    POSECAST_ASSIGN_OR_RETURN(const double val, Loss(*validation, edges, nullptr, o.threads));
    rep.validation_loss.push_back(val);
    if (val < best) {
      best = val;
      best_w = weights_;
      best_b = biases_;
      rep.best_epoch = epoch;
      since_best = 0;
    } else if (o.patience > 0 && ++since_best >= o.patience) {
      break;
    }
  }
  if (validation && o.patience > 0 && !std::isfinite(best))
    return InvalidArgumentError("neural network: no validation loss is finite");
  if (validation && o.patience == 0) rep.best_epoch = static_cast<int>(rep.train_loss.size()) - 1;
  if (validation && o.patience > 0) {
    weights_ = std::move(best_w);
    biases_ = std::move(best_b);
  }
  for (const double l : rep.train_loss)
    if (!std::isfinite(l))
      return InvalidArgumentError(
          "neural network: the training loss is not finite (learning rate too large?)");
  return Status::Ok();
}

}  // namespace posecast

#include "amm_file.h"

#include <cmath>

namespace posecast {
namespace {

void PutMatrix(ByteWriter& w, const Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols) {
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) w.F64(i < m.rows() && j < m.cols() ? m(i, j) : 0.0);
}

Eigen::MatrixXd GetMatrix(ByteReader& r, Eigen::Index rows, Eigen::Index cols, const char* what) {
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) m(i, j) = r.F64(what);
  return m;
}

}  // namespace

void PutAmm(ByteWriter& w, const ActionMixtureModel& amm, const KinematicModel* kinematic) {
  const int n = static_cast<int>(amm.actions().size());
  w.U32(static_cast<uint32_t>(n));
  for (const std::string& a : amm.actions()) w.Str(a);
  const AmmOptions& o = amm.options();
  w.F64(o.z);
  w.F64(o.u_f);
  w.F64(o.u_a);
  w.U32(static_cast<uint32_t>(o.top_actions));
  const AmmDatabase& db = amm.database();
  w.F32Array(db.features.data(), static_cast<size_t>(db.features.size()));
  for (const Pose15& p : db.poses)
    for (const Eigen::Vector3d& j : p)
      for (int k = 0; k < 3; ++k) w.F64(j[k]);
  for (int a : db.actions) w.U32(static_cast<uint32_t>(a));
  PutMatrix(w, amm.chain().q, n, n);
  const BaggedTrees& bag = amm.classifier();
  w.U32(static_cast<uint32_t>(bag.trees.size()));
  for (const CartTree& t : bag.trees) {
    w.U32(static_cast<uint32_t>(t.nodes.size()));
    for (const CartTree::Node& node : t.nodes) {
      w.I32(node.dim);
      w.F32(node.threshold);
      w.I32(node.left);
      w.I32(node.right);
      w.U32(static_cast<uint32_t>(node.label));
      w.F64(node.weight);
      w.F64(node.errors);
      w.U8(node.pruned ? 1 : 0);
    }
  }
  w.U8(kinematic ? 1 : 0);
  if (!kinematic) return;
  w.U32(static_cast<uint32_t>(kinematic->options().non_evidential.size()));
  for (BodyPart p : kinematic->options().non_evidential) w.U8(static_cast<uint8_t>(p));
  for (const GaussianTree::Node& node : kinematic->tree().nodes()) {
    w.I32(node.parent);
    PutMatrix(w, node.a, 4, 4);
    PutMatrix(w, node.b, 4, 1);
    PutMatrix(w, node.covariance, 4, 4);
  }
}

StatusOr<ParsedAmm> GetAmm(ByteReader& r, uint64_t m, uint64_t d, const std::string& name) {
  auto bad = [&](const std::string& what) { return InvalidArgumentError(name + ": " + what); };
  auto read_error = [&]() { return InvalidArgumentError(r.error()); };
  const uint64_t n = r.U32("the action count");
  if (!r.ok()) return read_error();
  if (n == 0 || n > 4096) return bad("action count " + std::to_string(n) + " is out of range");
  std::vector<std::string> actions;
  for (uint64_t a = 0; a < n && r.ok(); ++a) actions.push_back(r.Str("an action name"));
  AmmOptions o;
  o.z = r.F64("the AMM options");
  o.u_f = r.F64("the AMM options");
  o.u_a = r.F64("the AMM options");
  o.top_actions = static_cast<int>(r.U32("the AMM options"));
  if (!r.ok()) return read_error();
  if (!r.Need(m * d * 4 + m * (45 * 8 + 4) + n * n * 8, "the AMM database")) return read_error();
  AmmDatabase db;
  db.features.resize(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(d));
  r.F32Array(db.features.data(), m * d, "the AMM key-pose features");
  db.poses.resize(m);
  for (Pose15& p : db.poses)
    for (Eigen::Vector3d& j : p)
      for (int k = 0; k < 3; ++k) j[k] = r.F64("the AMM key poses");
  for (uint64_t k = 0; k < m; ++k)
    db.actions.push_back(static_cast<int>(r.U32("key-pose actions")));
  const Eigen::MatrixXd q = GetMatrix(r, n, n, "the action chain");
  if (!r.ok()) return read_error();
  if (!q.allFinite()) return bad("the action chain's generator is not finite");
  BaggedTrees bag;
  bag.classes = static_cast<int>(n);
  const uint64_t trees = r.U32("the tree count");
  if (!r.ok()) return read_error();
  if (trees == 0 || trees > 100000)
    return bad("tree count " + std::to_string(trees) + " is out of range");
  for (uint64_t t = 0; t < trees; ++t) {
    const uint64_t nodes = r.U32("a tree's node count");
    if (!r.ok()) return read_error();
    constexpr uint64_t kNodeBytes = 4 + 4 + 4 + 4 + 4 + 8 + 8 + 1;
    if (nodes == 0) return bad("tree " + std::to_string(t) + " has no nodes");
    if (!r.Need(nodes * kNodeBytes, "a tree's nodes")) return read_error();
    CartTree tree;
    tree.classes = static_cast<int>(n);
    tree.nodes.resize(nodes);
    for (uint64_t k = 0; k < nodes; ++k) {
      CartTree::Node& node = tree.nodes[k];
      node.dim = r.I32("a tree node");
      node.threshold = r.F32("a tree node");
      node.left = r.I32("a tree node");
      node.right = r.I32("a tree node");
      const uint64_t label = r.U32("a tree node");
      node.weight = r.F64("a tree node");
      node.errors = r.F64("a tree node");
      node.pruned = r.U8("a tree node") != 0;
      const std::string where = "tree " + std::to_string(t) + " node " + std::to_string(k);
      if (label >= n) return bad(where + ": label " + std::to_string(label) + " out of range");
      node.label = static_cast<int>(label);
      if (node.dim >= 0) {
        // children come after their parent: prediction always ends
        if (static_cast<uint64_t>(node.dim) >= d || node.left <= static_cast<int>(k) ||
            node.right <= static_cast<int>(k) || static_cast<uint64_t>(node.left) >= nodes ||
            static_cast<uint64_t>(node.right) >= nodes || !std::isfinite(node.threshold))
          return bad(where + ": its split refers outside the tree or the feature");
      } else if (node.dim != -1) {
        return bad(where + ": dimension " + std::to_string(node.dim) + " is not valid");
      }
    }
    bag.trees.push_back(std::move(tree));
  }
  ParsedAmm out;
  const uint64_t has_kinematic = r.U8("the kinematic flag");
  if (!r.ok()) return read_error();
  if (has_kinematic > 1) return bad("the kinematic flag must be 0 or 1");
  if (has_kinematic) {
    KinematicOptions ko;
    ko.non_evidential.clear();
    const uint64_t count = r.U32("the non-evidential parts");
    if (!r.ok() || count > 14) return bad("non-evidential part count out of range");
    for (uint64_t k = 0; k < count; ++k) {
      const uint64_t p = r.U8("a non-evidential part");
      if (p == 0 || p >= kBodyPartCount)
        return bad("body part " + std::to_string(p) + " is not valid");
      ko.non_evidential.push_back(static_cast<BodyPart>(p));
    }
    std::vector<GaussianTree::Node> nodes(14);
    for (GaussianTree::Node& node : nodes) {
      node.parent = r.I32("a kinematic factor");
      node.a = GetMatrix(r, 4, 4, "a kinematic factor");
      node.b = GetMatrix(r, 4, 1, "a kinematic factor");
      node.covariance = GetMatrix(r, 4, 4, "a kinematic factor");
      if (node.parent < 0) node.a.resize(0, 0);
    }
    if (!r.ok()) return read_error();
    auto tree = GaussianTree::FromNodes(std::move(nodes));
    if (!tree.ok()) return bad(tree.status().message());
    auto km = KinematicModel::FromTree(std::move(tree).value(), ko);
    if (!km.ok()) return bad(km.status().message());
    out.kinematic = std::make_shared<KinematicModel>(std::move(km).value());
  }
  auto amm = ActionMixtureModel::FromParts(std::move(actions), std::move(db), std::move(bag),
                                           ActionChain::FromGenerator(q), o);
  if (!amm.ok()) return bad(amm.status().message());
  out.amm = std::make_shared<ActionMixtureModel>(std::move(amm).value());
  return out;
}

}  // namespace posecast

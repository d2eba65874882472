#include "posecast/viewpoint/view_model.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include "posecast/core/atomic_file.h"
#include "posecast/core/byte_io.h"
#include "posecast/core/file_read.h"
#include "posecast/core/hash.h"

namespace posecast {
namespace {

constexpr char kMagic[12] = "POSECASTVPM";  // 11 characters and the terminating zero
constexpr uint32_t kVersion = 1;
constexpr size_t kHeaderBytes = sizeof kMagic + 4 + 8 + 4;
constexpr int kDescriptorSize = 3 * kJointCount;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// the periodic Catmull-Rom interpolation of one (distance, height) ring at fractional index t;
// NaN neighbours fall back to linear, NaN ends to the other end
double Ring(const Eigen::VectorXd& row, int base, int n, double t) {
  const int i = static_cast<int>(std::floor(t));
  const double u = t - i;
  auto at = [&](int k) { return row[base + ((k % n) + n) % n]; };
  const double p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
  if (u < 1e-12) return p1;
  if (std::isnan(p1) || std::isnan(p2)) return std::isnan(p1) ? p2 : p1;  // NaN if neither
  if (n < 3 || std::isnan(p0) || std::isnan(p3)) return p1 + u * (p2 - p1);
  return 0.5 * (2 * p1 + (p2 - p0) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u * u +
                (3 * p1 - p0 - 3 * p2 + p3) * u * u * u);
}

// the bracketing index and weight of value v in a strictly increasing list (clamped)
void Bracket(const std::vector<double>& v, double x, int* i, double* w) {
  const int n = static_cast<int>(v.size());
  if (n == 1 || x <= v.front()) {
    *i = 0;
    *w = 0;
    return;
  }
  if (x >= v.back()) {
    *i = n - 2;
    *w = 1;
    return;
  }
  int j = 0;
  while (j + 2 < n && x > v[j + 1]) ++j;
  *i = j;
  *w = (x - v[j]) / (v[j + 1] - v[j]);
}

// the NaN-ignoring weighted mean of rows `idx` with weights `w`
Eigen::VectorXd WeightedRow(const Eigen::MatrixXf& errors, const std::vector<int>& idx,
                            const std::vector<double>& w) {
  Eigen::VectorXd out(errors.cols());
  for (Eigen::Index c = 0; c < errors.cols(); ++c) {
    double s = 0, ws = 0;
    for (size_t k = 0; k < idx.size(); ++k) {
      const double e = errors(idx[k], c);
      if (std::isnan(e)) continue;
      s += w[k] * e;
      ws += w[k];
    }
    out[c] = ws > 0 ? s / ws : kNaN;
  }
  return out;
}

}  // namespace

Status ViewModel::Validate() const {
  auto bad = [](const std::string& m) { return InvalidArgumentError("viewpoint model: " + m); };
  POSECAST_RETURN_IF_ERROR(grid.Validate());
  if (mapping.discrete_k < 1 || mapping.continuous_k < 1)
    return bad("the mappings' neighbour counts must be >= 1");
  if (!(mapping.azimuth_step_deg >= 0.01 && mapping.azimuth_step_deg <= 90) ||
      mapping.distance_steps < 1 || mapping.distance_steps > 1000)
    return bad(
        "the continuous sampling must have an azimuth step in [0.01, 90] degrees and 1 .. "
        "1000 distance steps");
  const double samples = (360.0 / mapping.azimuth_step_deg) *
                         (mapping.distance_steps * (grid.distances_m.size() - 1.0) + 1) *
                         static_cast<double>(grid.heights_m.size());
  if (samples > 2e6)
    return bad("the continuous sampling would evaluate " + std::to_string(samples) +
               " viewpoints per choice (at most 2e6): a coarser azimuth step or fewer distance "
               "steps");
  if (!(mapping.shrinkage >= 0 && mapping.shrinkage <= 1))
    return bad("the mappings' shrinkage must be in [0, 1]");
  if (!(horizon_s > 0 && horizon_s <= 60)) return bad("the horizon must be in (0, 60] s");
  if (descriptors.rows() < 1) return bad("no training pose");
  if (descriptors.cols() != kDescriptorSize || successors.cols() != kDescriptorSize ||
      successors.rows() != descriptors.rows())
    return bad("descriptors and successors must be rows x 45");
  if (errors.rows() != descriptors.rows() || errors.cols() != grid.size())
    return bad("the error table is " + std::to_string(errors.rows()) + " x " +
               std::to_string(errors.cols()) + ", expected " + std::to_string(rows()) + " x " +
               std::to_string(grid.size()) + " (poses x candidates)");
  if (static_cast<int>(action.size()) != rows()) return bad("one action per training pose");
  for (int a : action)
    if (a < 0 || a >= static_cast<int>(actions.size())) return bad("action index out of range");
  if (!anchor_offset.allFinite() || anchor_offset.norm() > 2)
    return bad("the anchor offset must be finite and under 2 m");
  if (!descriptors.allFinite() || !successors.allFinite())
    return bad("descriptors and successors must be finite");
  for (Eigen::Index i = 0; i < errors.size(); ++i)
    if (std::isinf(errors.data()[i]) || errors.data()[i] < 0)
      return bad("errors must be non-negative (NaN = the estimator failed)");
  if (pose_model_bytes.empty()) return bad("no pose model");
  return Status::Ok();
}

StatusOr<PoseModel> ViewModel::LoadPoseModel() const {
  return ParseModel(pose_model_bytes, "viewpoint model's pose model");
}

std::vector<int> ViewModel::Nearest(const Eigen::VectorXd& descriptor, int k) const {
  const int n = rows();
  k = std::max(1, std::min(k, n));
  std::vector<double> d(n);
  for (int i = 0; i < n; ++i) d[i] = (descriptors.row(i).transpose() - descriptor).squaredNorm();
  std::vector<int> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  std::partial_sort(idx.begin(), idx.begin() + k, idx.end(),
                    [&](int a, int b) { return d[a] < d[b] || (d[a] == d[b] && a < b); });
  idx.resize(k);
  return idx;
}

namespace {

// (1 - s) row + s mean, NaN in one taking the other
Eigen::VectorXd Shrink(const Eigen::VectorXd& row, const Eigen::MatrixXf& errors, double s) {
  if (s <= 0) return row;
  Eigen::VectorXd out = row;
  for (Eigen::Index c = 0; c < row.size(); ++c) {
    double sum = 0;
    int n = 0;
    for (Eigen::Index i = 0; i < errors.rows(); ++i)
      if (!std::isnan(errors(i, c))) {
        sum += errors(i, c);
        ++n;
      }
    const double mean = n ? sum / n : kNaN;
    if (std::isnan(row[c]))
      out[c] = mean;
    else if (!std::isnan(mean))
      out[c] = (1 - s) * row[c] + s * mean;
  }
  return out;
}

}  // namespace

Eigen::VectorXd ViewModel::DiscreteErrors(const Eigen::VectorXd& descriptor) const {
  const std::vector<int> idx = Nearest(descriptor, mapping.discrete_k);
  return Shrink(WeightedRow(errors, idx, std::vector<double>(idx.size(), 1.0)), errors,
                mapping.shrinkage);
}

Eigen::VectorXd ViewModel::ContinuousErrors(const Eigen::VectorXd& descriptor) const {
  const std::vector<int> idx = Nearest(descriptor, mapping.continuous_k);
  std::vector<double> d2(idx.size());
  for (size_t k = 0; k < idx.size(); ++k)
    d2[k] = (descriptors.row(idx[k]).transpose() - descriptor).squaredNorm();
  // the bandwidth is the median neighbour's distance: the weights fall smoothly with the pose
  std::vector<double> sorted = d2;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double h2 = std::max(sorted[sorted.size() / 2], 1e-8);
  std::vector<double> w(idx.size());
  for (size_t k = 0; k < idx.size(); ++k) w[k] = std::exp(-0.5 * d2[k] / h2);
  return Shrink(WeightedRow(errors, idx, w), errors, mapping.shrinkage);
}

Pose15 ViewModel::PredictByMatching(const Pose15& joints) const {
  const PersonFrame now = PersonFrameOf(joints);
  const std::vector<int> idx = Nearest(PoseDescriptor(joints, now), 3);
  Eigen::VectorXd s = Eigen::VectorXd::Zero(kDescriptorSize);
  for (int i : idx) s += successors.row(i).transpose();
  s /= static_cast<double>(idx.size());
  Pose15 out;
  for (int j = 0; j < kJointCount; ++j) out[j] = now.ToWorld(s.segment<3>(3 * j));
  return out;
}

double InterpolateError(const ViewpointGrid& grid, const Eigen::VectorXd& row, const Viewpoint& v) {
  double t = WrapDegrees(v.azimuth_deg) / grid.azimuth_step_deg();
  if (t < 0) t += grid.azimuths;
  int di = 0, hi = 0;
  double dw = 0, hw = 0;
  Bracket(grid.distances_m, v.distance_m, &di, &dw);
  Bracket(grid.heights_m, v.height_m, &hi, &hw);
  const int nd = static_cast<int>(grid.distances_m.size());
  const int nh = static_cast<int>(grid.heights_m.size());
  double s = 0, ws = 0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      const double w = (a ? dw : 1 - dw) * (b ? hw : 1 - hw);
      const int d = std::min(di + a, nd - 1), h = std::min(hi + b, nh - 1);
      if (w <= 0) continue;
      const double e = Ring(row, grid.index(0, d, h), grid.azimuths, t);
      if (std::isnan(e)) continue;
      s += w * e;
      ws += w;
    }
  return ws > 0 ? s / ws : kNaN;
}

int BestCandidate(const ViewpointGrid& grid, const Eigen::VectorXd& row,
                  const ViewpointFilter& allowed, const ViewpointPenalty& penalty) {
  int best = -1;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int i = 0; i < grid.size(); ++i) {
    if (std::isnan(row[i]) || !(row[i] < best_cost)) continue;
    const Viewpoint v = grid.candidate(i);
    const double cost = row[i] + (penalty ? penalty(v) : 0.0);
    if (!(cost < best_cost)) continue;
    if (allowed && !allowed(v)) continue;
    best = i;
    best_cost = cost;
  }
  return best;
}

bool BestContinuous(const ViewpointGrid& grid, const ViewMappingOptions& mapping,
                    const Eigen::VectorXd& row, const ViewpointFilter& allowed, Viewpoint* out,
                    const ViewpointPenalty& penalty) {
  const int na = std::max(1, static_cast<int>(std::lround(360.0 / mapping.azimuth_step_deg)));
  const std::vector<double>& ds = grid.distances_m;
  std::vector<double> dist;
  for (size_t i = 0; i + 1 < ds.size(); ++i)
    for (int k = 0; k < mapping.distance_steps; ++k)
      dist.push_back(ds[i] + (ds[i + 1] - ds[i]) * k / mapping.distance_steps);
  dist.push_back(ds.back());
  double best = std::numeric_limits<double>::infinity();
  bool found = false;
  for (double h : grid.heights_m)
    for (double d : dist)
      for (int a = 0; a < na; ++a) {
        const Viewpoint v{WrapDegrees(a * 360.0 / na), d, h};
        double e = InterpolateError(grid, row, v);
        if (!(e < best)) continue;
        if (penalty) e += penalty(v);
        if (!(e < best)) continue;
        if (allowed && !allowed(v)) continue;
        best = e;
        *out = v;
        found = true;
      }
  return found;
}

StatusOr<std::string> SerializeViewModel(const ViewModel& m) {
  POSECAST_RETURN_IF_ERROR(m.Validate());
  ByteWriter p;
  p.U32(static_cast<uint32_t>(m.grid.azimuths));
  p.U32(static_cast<uint32_t>(m.grid.distances_m.size()));
  for (double d : m.grid.distances_m) p.F64(d);
  p.U32(static_cast<uint32_t>(m.grid.heights_m.size()));
  for (double h : m.grid.heights_m) p.F64(h);
  p.U32(static_cast<uint32_t>(m.mapping.discrete_k));
  p.U32(static_cast<uint32_t>(m.mapping.continuous_k));
  p.F64(m.mapping.azimuth_step_deg);
  p.U32(static_cast<uint32_t>(m.mapping.distance_steps));
  p.F64(m.mapping.shrinkage);
  p.F64(m.horizon_s);
  p.Str(m.estimator);
  for (int k = 0; k < 3; ++k) p.F64(m.anchor_offset[k]);
  p.U64(m.pose_model_bytes.size());
  p.Raw(m.pose_model_bytes);
  p.U32(static_cast<uint32_t>(m.actions.size()));
  for (const std::string& a : m.actions) p.Str(a);
  p.U64(static_cast<uint64_t>(m.rows()));
  for (int i = 0; i < m.rows(); ++i) {
    for (int c = 0; c < kDescriptorSize; ++c) p.F64(m.descriptors(i, c));
    for (int c = 0; c < kDescriptorSize; ++c) p.F64(m.successors(i, c));
    for (Eigen::Index c = 0; c < m.errors.cols(); ++c) p.F32(m.errors(i, c));
    p.U32(static_cast<uint32_t>(m.action[i]));
  }
  ByteWriter out;
  out.Raw(std::string_view(kMagic, sizeof kMagic));
  out.U32(kVersion);
  out.U64(p.bytes().size());
  out.U32(Crc32(p.bytes().data(), p.bytes().size()));
  out.Raw(p.bytes());
  return out.bytes();
}

StatusOr<ViewModel> ParseViewModel(const std::string& bytes, const std::string& name) {
  auto bad = [&](const std::string& what) { return InvalidArgumentError(name + ": " + what); };
  if (bytes.size() < kHeaderBytes)
    return bad("truncated: " + std::to_string(bytes.size()) + " bytes, a viewpoint model starts " +
               "with a " + std::to_string(kHeaderBytes) + "-byte header");
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    return bad(
        "not a posecast viewpoint model (bad magic; expected \"POSECASTVPM\"; a pose "
        "model is read with --model)");
  ByteReader h(bytes, sizeof kMagic, name);
  const uint32_t version = h.U32("the header");
  const uint64_t payload = h.U64("the header");
  const uint32_t crc = h.U32("the header");
  if (version == 0 || version > kVersion)
    return UnsupportedError(name + ": viewpoint model version " + std::to_string(version) +
                            " (this build reads version 1)");
  if (bytes.size() - kHeaderBytes != payload)
    return bad("the header announces " + std::to_string(payload) + " payload bytes, the file " +
               "holds " + std::to_string(bytes.size() - kHeaderBytes));
  if (Crc32(bytes.data() + kHeaderBytes, payload) != crc)
    return bad("checksum mismatch: the file is corrupt");
  ByteReader r(bytes, kHeaderBytes, name);
  ViewModel m;
  auto count = [&](uint64_t n, uint64_t cap, const char* what) -> Status {
    if (!r.error().empty()) return InvalidArgumentError(r.error());
    if (n > cap) return bad(std::string(what) + " count " + std::to_string(n) + " is out of range");
    return Status::Ok();
  };
  m.grid.azimuths = static_cast<int>(r.U32("the azimuth count"));
  const uint32_t nd = r.U32("the distance count");
  POSECAST_RETURN_IF_ERROR(count(nd, 10000, "distance"));
  m.grid.distances_m.resize(nd);
  for (double& d : m.grid.distances_m) d = r.F64("a distance");
  const uint32_t nh = r.U32("the height count");
  POSECAST_RETURN_IF_ERROR(count(nh, 10000, "height"));
  m.grid.heights_m.resize(nh);
  for (double& x : m.grid.heights_m) x = r.F64("a height");
  m.mapping.discrete_k = static_cast<int>(r.U32("the discrete k") & 0x7fffffff);
  m.mapping.continuous_k = static_cast<int>(r.U32("the continuous k") & 0x7fffffff);
  m.mapping.azimuth_step_deg = r.F64("the azimuth step");
  m.mapping.distance_steps = static_cast<int>(r.U32("the distance steps") & 0x7fffffff);
  m.mapping.shrinkage = r.F64("the shrinkage");
  m.horizon_s = r.F64("the horizon");
  m.estimator = r.Str("the estimator name");
  for (int k = 0; k < 3; ++k) m.anchor_offset[k] = r.F64("the anchor offset");
  const uint64_t model_size = r.U64("the pose model size");
  POSECAST_RETURN_IF_ERROR(count(model_size, bytes.size(), "pose model byte"));
  m.pose_model_bytes = r.Raw(model_size, "the pose model");
  const uint32_t na = r.U32("the action count");
  POSECAST_RETURN_IF_ERROR(count(na, 100000, "action"));
  for (uint32_t a = 0; a < na; ++a) m.actions.push_back(r.Str("an action"));
  POSECAST_RETURN_IF_ERROR(m.grid.Validate().WithContext(name));
  const uint64_t rows = r.U64("the row count");
  const uint64_t row_bytes = 2 * 8 * kDescriptorSize + 4 * static_cast<uint64_t>(m.grid.size()) + 4;
  POSECAST_RETURN_IF_ERROR(count(rows, bytes.size() / row_bytes, "row"));
  const int n = static_cast<int>(rows);
  m.descriptors.resize(n, kDescriptorSize);
  m.successors.resize(n, kDescriptorSize);
  m.errors.resize(n, m.grid.size());
  m.action.resize(n);
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < kDescriptorSize; ++c) m.descriptors(i, c) = r.F64("a descriptor");
    for (int c = 0; c < kDescriptorSize; ++c) m.successors(i, c) = r.F64("a successor");
    for (int c = 0; c < m.grid.size(); ++c) m.errors(i, c) = r.F32("an error");
    m.action[i] = static_cast<int>(r.U32("an action index") & 0x7fffffff);
  }
  if (!r.error().empty()) return InvalidArgumentError(r.error());
  if (r.remaining() != 0) return bad(std::to_string(r.remaining()) + " unexpected trailing bytes");
  POSECAST_RETURN_IF_ERROR(m.Validate().WithContext(name));
  return m;
}

Status SaveViewModel(const std::string& path, const ViewModel& model) {
  POSECAST_ASSIGN_OR_RETURN(std::string bytes, SerializeViewModel(model));
  return AtomicFile::WriteAll(path, bytes);
}

StatusOr<ViewModel> LoadViewModel(const std::string& path) {
  // it embeds a pose model, so it may be as large as one
  POSECAST_ASSIGN_OR_RETURN(const std::string bytes,
                            ReadInputFile(path, kMaxModelFileBytes, "viewpoint model"));
  return ParseViewModel(bytes, path);
}

}  // namespace posecast

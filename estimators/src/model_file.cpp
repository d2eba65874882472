#include "posecast/estimators/model_file.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "amm_file.h"
#include "posecast/core/atomic_file.h"
#include "posecast/core/byte_io.h"
#include "posecast/core/file_read.h"
#include "posecast/core/hash.h"
#include "posecast/core/parallel.h"

namespace posecast {
namespace {

void PutPoses(ByteWriter& w, const std::vector<Pose15>& poses) {
  for (const Pose15& p : poses)
    for (const Eigen::Vector3d& j : p)
      for (int k = 0; k < 3; ++k) w.F64(j[k]);
}

std::vector<Pose15> GetPoses(ByteReader& r, uint64_t n, const char* what) {
  std::vector<Pose15> out;
  if (!r.Need(n * 45 * 8, what)) return out;
  out.resize(n);
  for (Pose15& p : out)
    for (Eigen::Vector3d& j : p)
      for (int k = 0; k < 3; ++k) j[k] = r.F64(what);
  return out;
}

// version 4's column scales: D finite factors
Status ReadScales(ByteReader& r, uint64_t version, uint64_t dim, const std::string& name,
                  PoseModel* m) {
  if (version < 4) return Status::Ok();
  const uint64_t s = r.U32("the column scale count");
  if (!r.error().empty()) return InvalidArgumentError(r.error());
  if (version >= 5 && s == 0) return Status::Ok();  // version 5 writes 0 for none
  if (s != dim)
    return InvalidArgumentError(name + ": " + std::to_string(s) +
                                " column scales for a feature of " + std::to_string(dim) +
                                " values");
  if (!r.Need(s * 4, "the column scales")) return InvalidArgumentError(r.error());
  m->column_scales.resize(static_cast<Eigen::Index>(s));
  r.F32Array(m->column_scales.data(), s, "the column scales");
  for (Eigen::Index i = 0; i < m->column_scales.size(); ++i)
    if (!std::isfinite(m->column_scales[i]) || m->column_scales[i] < 0)
      return InvalidArgumentError(name + ": column scale " + std::to_string(i) +
                                  " is not a finite factor >= 0");
  return Status::Ok();
}

// PoseModel::Estimate on features already scaled
StatusOr<std::vector<Pose15>> EstimateRows(const PoseModel& model,
                                           const Eigen::Ref<const FeatureMatrix>& queries,
                                           int threads, Eigen::MatrixXd* votes) {
  if (model.kind == ModelKind::kKnn) {
    KnnSearchOptions o;
    o.threads = threads;
    return model.knn.Estimate(queries, o);
  }
  if (model.kind == ModelKind::kSvm) return model.svm.Estimate(queries, threads);
  if (model.kind == ModelKind::kNeural) {
    if (!model.nn) return InvalidArgumentError("the NN-AMM model is not trained");
    return model.nn->Estimate(queries, threads, votes);
  }
  if (!model.amm) return InvalidArgumentError("the AMM model is not trained");
  std::vector<Pose15> out(static_cast<size_t>(queries.rows()));
  if (votes) votes->setZero(queries.rows(), static_cast<Eigen::Index>(model.amm->actions().size()));
  std::vector<Status> status(out.size());
  ParallelFor(
      out.size(),
      [&](size_t q0, size_t q1) {
        for (size_t q = q0; q < q1; ++q) {
          StatusOr<AmmEstimate> e = model.amm->Estimate(queries.row(q).transpose());
          if (!e.ok()) {
            status[q] = e.status();
            continue;
          }
          out[q] = model.kinematic ? model.kinematic->Refine(e->pose) : e->pose;
          if (votes) votes->row(static_cast<Eigen::Index>(q)) = e->action_votes.transpose();
        }
      },
      threads, 1);
  for (const Status& s : status) POSECAST_RETURN_IF_ERROR(s);
  return out;
}

}  // namespace

StatusOr<std::vector<Pose15>> PoseModel::Estimate(const Eigen::Ref<const FeatureMatrix>& queries,
                                                  int threads) const {
  return Estimate(queries, threads, nullptr);
}

std::vector<std::string> PoseModel::actions() const {
  if (kind == ModelKind::kAmm && amm) return amm->actions();
  if (kind == ModelKind::kNeural && nn) return nn->actions();
  return {};
}

StatusOr<std::vector<Pose15>> PoseModel::Estimate(const Eigen::Ref<const FeatureMatrix>& queries,
                                                  int threads, Eigen::MatrixXd* votes) const {
  if (votes) votes->resize(0, 0);
  if (column_scales.size() == 0) return EstimateRows(*this, queries, threads, votes);
  if (queries.cols() != column_scales.size())
    return InvalidArgumentError("queries of " + std::to_string(queries.cols()) +
                                " values, the model's scales cover " +
                                std::to_string(column_scales.size()));
  const FeatureMatrix scaled = queries * column_scales.asDiagonal();
  return EstimateRows(*this, scaled, threads, votes);
}

StatusOr<std::string> SerializeModel(const PoseModel& model) {
  ByteWriter p;
  p.Str(model.feature_name);
  p.Str(model.feature_params);
  p.U8(static_cast<uint8_t>(model.kind));
  if (model.kind == ModelKind::kKnn) {
    if (model.knn.k() == 0)
      return InvalidArgumentError("model file: the k-NN model is not trained");
    const FeatureMatrix& f = model.knn.features();
    p.U32(static_cast<uint32_t>(model.knn.k()));
    p.U32(static_cast<uint32_t>(f.cols()));
    p.U32(kJointCount);
    p.U64(f.rows());
    p.F32Array(f.data(), static_cast<size_t>(f.size()));  // row-major: row by row
    PutPoses(p, model.knn.poses());
    // version 2 adds the index; an exact model keeps version 1's bytes; version 4 always
    // names it ("" = exact)
    if (model.column_scales.size() > 0)
      p.Str(model.knn.index_spec().exact() ? std::string() : model.knn.index_spec().ToString());
    else if (!model.knn.index_spec().exact())
      p.Str(model.knn.index_spec().ToString());
  } else if (model.kind == ModelKind::kSvm) {
    if (model.svm.dimension() == 0)
      return InvalidArgumentError("model file: the SVM model is not trained");
    p.U32(0);
    p.U32(static_cast<uint32_t>(model.svm.dimension()));
    p.U32(kJointCount);
    p.U64(model.svm.prototypes().size());
    PutPoses(p, model.svm.prototypes());
    for (Eigen::Index d = 0; d < model.svm.offset().size(); ++d) p.F64(model.svm.offset()[d]);
    for (Eigen::Index d = 0; d < model.svm.scale().size(); ++d) p.F64(model.svm.scale()[d]);
    p.U64(model.svm.libsvm_model_text().size());
    p.Raw(model.svm.libsvm_model_text());
  } else if (model.kind == ModelKind::kAmm) {
    if (!model.amm) return InvalidArgumentError("model file: the AMM model is not trained");
    const FeatureMatrix& f = model.amm->database().features;
    p.U32(0);
    p.U32(static_cast<uint32_t>(f.cols()));
    p.U32(kJointCount);
    p.U64(f.rows());
    PutAmm(p, *model.amm, model.kinematic.get());
  } else if (model.kind == ModelKind::kNeural) {
    if (!model.nn) return InvalidArgumentError("model file: the NN-AMM model is not trained");
    p.U32(0);
    p.U32(static_cast<uint32_t>(model.nn->dimension()));
    p.U32(kJointCount);
    p.U64(model.nn->key_poses().size());
    model.nn->Put(p);
  } else {
    return InvalidArgumentError("model file: unknown model kind");
  }
  const bool scaled = model.column_scales.size() > 0;
  if (!scaled && model.kind == ModelKind::kNeural) p.U32(0);  // version 5: no column scales
  if (scaled) {
    if (model.column_scales.size() != model.dimension())
      return InvalidArgumentError("model file: " + std::to_string(model.column_scales.size()) +
                                  " column scales for a feature of " +
                                  std::to_string(model.dimension()));
    for (Eigen::Index i = 0; i < model.column_scales.size(); ++i)
      if (!std::isfinite(model.column_scales[i]) || model.column_scales[i] < 0)
        return InvalidArgumentError("model file: column scale " + std::to_string(i) +
                                    " is not a finite factor >= 0");
    p.U32(static_cast<uint32_t>(model.column_scales.size()));
    p.F32Array(model.column_scales.data(), static_cast<size_t>(model.column_scales.size()));
  }
  const std::string& payload = p.bytes();
  ByteWriter h;
  for (char c : kModelFileMagic) h.U8(static_cast<uint8_t>(c));
  const bool indexed = model.kind == ModelKind::kKnn && !model.knn.index_spec().exact();
  const bool neural = model.kind == ModelKind::kNeural;
  h.U32(neural ? 5 : scaled ? 4 : model.kind == ModelKind::kAmm ? 3 : indexed ? 2 : 1);
  h.U64(payload.size());
  h.U32(Crc32(payload.data(), payload.size()));
  h.U32(0);
  return h.bytes() + payload;
}

StatusOr<PoseModel> ParseModel(const std::string& bytes, const std::string& name) {
  auto bad = [&](const std::string& what) { return InvalidArgumentError(name + ": " + what); };
  if (bytes.size() < kModelFileHeaderBytes) {
    return bad("truncated: " + std::to_string(bytes.size()) + " bytes, a posecast model file " +
               "starts with a " + std::to_string(kModelFileHeaderBytes) + "-byte header");
  }
  if (std::memcmp(bytes.data(), kModelFileMagic, sizeof kModelFileMagic) != 0)
    return bad("not a posecast model file (bad magic; expected \"POSECASTMDL\")");
  ByteReader h(bytes, sizeof kModelFileMagic, name);
  const uint64_t version = h.U32("the header");
  const uint64_t payload_size = h.U64("the header");
  const uint32_t crc = h.U32("the header");
  const uint64_t reserved = h.U32("the header");
  if (version > kModelFileVersion) {
    return UnsupportedError(name + ": format version " + std::to_string(version) +
                            " is newer than this build reads (up to " +
                            std::to_string(kModelFileVersion) + "); update posecast");
  }
  if (version == 0) return bad("format version 0 is not a valid version");
  if (reserved != 0)
    return bad("header's reserved field is " + std::to_string(reserved) + ", expected 0");
  const uint64_t actual = bytes.size() - kModelFileHeaderBytes;
  if (actual < payload_size) {
    return bad("truncated: the header announces " + std::to_string(payload_size) +
               " payload bytes, the file holds " + std::to_string(actual));
  }
  if (actual > payload_size) {
    return bad(std::to_string(actual - payload_size) + " unexpected bytes after the " +
               std::to_string(payload_size) + "-byte payload");
  }
  const uint32_t computed = Crc32(bytes.data() + kModelFileHeaderBytes, payload_size);
  if (computed != crc) {
    char msg[128];
    std::snprintf(msg, sizeof msg,
                  "checksum mismatch (stored CRC-32 %08x, payload gives %08x): "
                  "the file is corrupt",
                  crc, computed);
    return bad(msg);
  }

  ByteReader r(bytes, kModelFileHeaderBytes, name);
  PoseModel m;
  m.feature_name = r.Raw(r.U32("the feature name length"), "the feature name");
  m.feature_params = r.Raw(r.U32("the feature parameter length"), "the feature parameters");
  const uint64_t kind = r.U8("the model kind");
  const uint64_t k = r.U32("k");
  const uint64_t dim = r.U32("the feature dimension");
  const uint64_t joints = r.U32("the joint count");
  const uint64_t n = r.U64("the row count");
  if (!r.error().empty()) return InvalidArgumentError(r.error());
  if (n == 0 || n > bytes.size()) return bad("row count " + std::to_string(n) + " is out of range");
  if (joints != kJointCount)
    return bad("poses have " + std::to_string(joints) + " joints, expected 15");
  if (dim == 0 || dim > (1u << 24))
    return bad("feature dimension " + std::to_string(dim) + " is out of range");
  if (kind == static_cast<uint64_t>(ModelKind::kKnn)) {
    m.kind = ModelKind::kKnn;
    if (!r.Need(n * dim * 4, "the k-NN features")) return InvalidArgumentError(r.error());
    FeatureMatrix f(n, dim);
    r.F32Array(f.data(), static_cast<uint64_t>(f.size()), "the k-NN features");
    std::vector<Pose15> poses = GetPoses(r, n, "the k-NN poses");
    KnnIndexSpec index;
    if (version >= 2) {
      const std::string text = r.Raw(r.U32("the k-NN index length"), "the k-NN index");
      if (!r.error().empty()) return InvalidArgumentError(r.error());
      if (version < 4 || !text.empty()) {
        StatusOr<KnnIndexSpec> parsed = KnnIndexSpec::Parse(text);
        if (!parsed.ok()) return bad("the k-NN index: " + parsed.status().message());
        if (parsed->exact())
          return bad("a k-NN model's stored index spec must name an index (\"\" = exact)");
        index = *parsed;
      }
    }
    POSECAST_RETURN_IF_ERROR(ReadScales(r, version, dim, name, &m));
    if (!r.error().empty()) return InvalidArgumentError(r.error());
    if (!r.at_end()) return bad("unexpected bytes after the k-NN model");
    // the index is rebuilt from the features (deterministic, one thread), not stored
    auto knn = KnnPoseEstimator::Train(f, poses, static_cast<int>(k), index);
    if (!knn.ok()) return bad(knn.status().message());
    m.knn = std::move(knn).value();
  } else if (kind == static_cast<uint64_t>(ModelKind::kSvm)) {
    m.kind = ModelKind::kSvm;
    std::vector<Pose15> prototypes = GetPoses(r, n, "the SVM prototypes");
    if (!r.Need(dim * 16, "the feature scaling")) return InvalidArgumentError(r.error());
    Eigen::VectorXd offset(dim), scale(dim);
    for (uint64_t d = 0; d < dim; ++d) offset[d] = r.F64("the feature scaling");
    for (uint64_t d = 0; d < dim; ++d) scale[d] = r.F64("the feature scaling");
    const std::string text = r.Raw(r.U64("the libsvm model length"), "the libsvm model");
    POSECAST_RETURN_IF_ERROR(ReadScales(r, version, dim, name, &m));
    if (!r.error().empty()) return InvalidArgumentError(r.error());
    if (!r.at_end()) return bad("unexpected bytes after the libsvm model");
    auto svm = SvmPoseEstimator::FromParts(std::move(prototypes), offset, scale, text);
    if (!svm.ok()) return bad(svm.status().message());
    m.svm = std::move(svm).value();
  } else if (kind == static_cast<uint64_t>(ModelKind::kAmm)) {
    if (version < 3)
      return bad("an AMM model needs format version 3, the file says " + std::to_string(version));
    m.kind = ModelKind::kAmm;
    StatusOr<ParsedAmm> parsed = GetAmm(r, n, dim, name);
    if (!parsed.ok()) return parsed.status();
    POSECAST_RETURN_IF_ERROR(ReadScales(r, version, dim, name, &m));
    if (!r.error().empty()) return InvalidArgumentError(r.error());
    if (!r.at_end()) return bad("unexpected bytes after the AMM model");
    m.amm = std::move(parsed->amm);
    m.kinematic = std::move(parsed->kinematic);
  } else if (kind == static_cast<uint64_t>(ModelKind::kNeural)) {
    if (version < 5)
      return bad("an NN-AMM model needs format version 5, the file says " +
                 std::to_string(version));
    m.kind = ModelKind::kNeural;
    StatusOr<NnAmmModel> parsed = NnAmmModel::Get(r, n, dim, name);
    if (!parsed.ok()) return parsed.status();
    POSECAST_RETURN_IF_ERROR(ReadScales(r, version, dim, name, &m));
    if (!r.error().empty()) return InvalidArgumentError(r.error());
    if (!r.at_end()) return bad("unexpected bytes after the NN-AMM model");
    m.nn = std::make_shared<NnAmmModel>(std::move(parsed).value());
  } else {
    return bad("unknown model kind " + std::to_string(kind) +
               " (1 = k-NN, 2 = SVM, 3 = AMM, 4 = NN-AMM)");
  }
  return m;
}

Status SaveModel(const std::string& path, const PoseModel& model) {
  POSECAST_ASSIGN_OR_RETURN(std::string bytes, SerializeModel(model));
  return AtomicFile::WriteAll(path, bytes);
}

StatusOr<PoseModel> LoadModel(const std::string& path) {
  POSECAST_ASSIGN_OR_RETURN(const std::string bytes,
                            ReadInputFile(path, kMaxModelFileBytes, "model"));
  return ParseModel(bytes, path);
}

}  // namespace posecast

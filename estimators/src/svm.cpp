#include "posecast/estimators/svm.h"

#include <libsvm/svm.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "libsvm_header.h"
#include "libsvm_text.h"
#include "posecast/core/parallel.h"

namespace posecast {
namespace {

void Quiet(const char*) {}

struct ModelDeleter {
  void operator()(svm_model* m) const {
    if (m) svm_free_and_destroy_model(&m);
  }
};
using ModelPtr = std::unique_ptr<svm_model, ModelDeleter>;

// libsvm reads and writes models by file name only: go through a private temporary file
class TempFile {
 public:
  TempFile() {
    std::string pattern = (std::filesystem::temp_directory_path() / "posecast-svm-XXXXXX").string();
    std::vector<char> buf(pattern.begin(), pattern.end());
    buf.push_back('\0');
    const int fd = mkstemp(buf.data());
    if (fd >= 0) {
      close(fd);
      path_ = buf.data();
    }
  }
  ~TempFile() {
    if (!path_.empty()) std::remove(path_.c_str());
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

StatusOr<std::string> SaveToText(const svm_model* model) {
  TempFile tmp;
  if (tmp.path().empty()) return IoError("SVM: cannot create a temporary file for libsvm");
  if (svm_save_model(tmp.path().c_str(), model) != 0)
    return IoError("SVM: libsvm could not write its model to " + tmp.path());
  std::ifstream in(tmp.path(), std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

StatusOr<ModelPtr> LoadFromText(const std::string& text) {
  // libsvm would print its complaints about the header on stderr: posecast says them instead
  POSECAST_RETURN_IF_ERROR(CheckLibsvmHeader(text));
  TempFile tmp;
  if (tmp.path().empty()) return IoError("SVM: cannot create a temporary file for libsvm");
  {
    std::ofstream out(tmp.path(), std::ios::binary);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!out) return IoError("SVM: cannot write " + tmp.path());
  }
  svm_set_print_string_function(&Quiet);
  ModelPtr model(svm_load_model(tmp.path().c_str()));
  if (!model) return InvalidArgumentError("SVM: libsvm could not parse the stored model text");
  return model;
}

// scaled, sparse libsvm nodes of one feature row (zeros are left out, -1 ends the list)
void ToNodes(const float* x, const Eigen::VectorXd& offset, const Eigen::VectorXd& scale,
             std::vector<svm_node>* nodes) {
  nodes->clear();
  for (Eigen::Index d = 0; d < offset.size(); ++d) {
    const double v = (static_cast<double>(x[d]) - offset[d]) * scale[d];
    if (v != 0) nodes->push_back({static_cast<int>(d + 1), v});
  }
  nodes->push_back({-1, 0});
}

}  // namespace

struct SvmPoseEstimator::Impl {
  std::vector<Pose15> prototypes;
  Eigen::VectorXd offset, scale;
  std::string text;
  ModelPtr model;
};

int DefaultPrototypeCount(size_t training_frames) {
  const size_t k = std::max<size_t>(2, training_frames / 4);
  return static_cast<int>(std::min<size_t>(kDissertationPrototypeCount, k));
}

SvmPoseEstimator::SvmPoseEstimator() : impl_(std::make_unique<Impl>()) {}
SvmPoseEstimator::~SvmPoseEstimator() = default;
SvmPoseEstimator::SvmPoseEstimator(SvmPoseEstimator&&) noexcept = default;
SvmPoseEstimator& SvmPoseEstimator::operator=(SvmPoseEstimator&&) noexcept = default;

StatusOr<SvmPoseEstimator> SvmPoseEstimator::Train(const FeatureMatrix& features,
                                                   const std::vector<Pose15>& poses,
                                                   const SvmOptions& options) {
  const size_t n = poses.size();
  if (n < 2)
    return InvalidArgumentError("SVM training: need at least 2 frames, got " + std::to_string(n));
  if (static_cast<size_t>(features.rows()) != n) {
    return InvalidArgumentError("SVM training: " + std::to_string(features.rows()) +
                                " feature rows but " + std::to_string(n) + " poses");
  }
  if (features.cols() == 0) return InvalidArgumentError("SVM training: features have no columns");
  if (!features.allFinite())
    return InvalidArgumentError("SVM training: a feature value is not finite");
  const int k = options.prototypes > 0 ? options.prototypes : DefaultPrototypeCount(n);
  if (static_cast<size_t>(k) > n) {
    return InvalidArgumentError("SVM training: 'prototypes' must be at most the " +
                                std::to_string(n) + " training frames, got " + std::to_string(k));
  }

  // prototypes: k-means over the flattened poses
  PointMatrix flat(n, 3 * kJointCount);
  for (size_t i = 0; i < n; ++i) flat.row(i) = FlattenPose(poses[i]).transpose();
  POSECAST_ASSIGN_OR_RETURN(KMeansResult clusters, KMeans(flat, k, options.kmeans));

  SvmPoseEstimator e;
  Impl& m = *e.impl_;
  for (int c = 0; c < k; ++c)
    m.prototypes.push_back(UnflattenPose(clusters.centres.row(c).transpose()));
  const Eigen::Index dim = features.cols();
  m.offset.resize(dim);
  m.scale.resize(dim);
  for (Eigen::Index d = 0; d < dim; ++d) {
    const double lo = features.col(d).minCoeff(), hi = features.col(d).maxCoeff();
    m.offset[d] = lo;
    m.scale[d] = hi > lo ? 1.0 / (hi - lo) : 0.0;
  }

  // the problem's nodes must outlive the trained model, which points into them
  std::vector<std::vector<svm_node>> rows(n);
  std::vector<svm_node*> x(n);
  std::vector<double> y(n);
  for (size_t i = 0; i < n; ++i) {
    ToNodes(features.row(i).data(), m.offset, m.scale, &rows[i]);
    x[i] = rows[i].data();
    y[i] = clusters.assignment[i];
  }
  svm_problem problem{static_cast<int>(n), y.data(), x.data()};
  svm_parameter param{};
  param.svm_type = C_SVC;
  param.kernel_type = RBF;
  param.gamma = options.gamma > 0 ? options.gamma : 1.0 / static_cast<double>(dim);
  param.C = options.c;
  param.eps = options.tolerance;
  param.cache_size = options.cache_mb;
  param.shrinking = 1;
  param.probability = 0;
  if (const char* err = svm_check_parameter(&problem, &param))
    return InvalidArgumentError(std::string("SVM training: libsvm rejects the options: ") + err);
  svm_set_print_string_function(&Quiet);
  ModelPtr trained(svm_train(&problem, &param));
  if (!trained) return InternalError("SVM training: libsvm returned no model");
  // keep the model in its saved form, so a loaded model file predicts exactly like this one
  POSECAST_ASSIGN_OR_RETURN(m.text, SaveToText(trained.get()));
  trained.reset();
  POSECAST_ASSIGN_OR_RETURN(m.model, LoadFromText(m.text));
  return e;
}

StatusOr<SvmPoseEstimator> SvmPoseEstimator::FromParts(std::vector<Pose15> prototypes,
                                                       Eigen::VectorXd offset,
                                                       Eigen::VectorXd scale,
                                                       const std::string& libsvm_model_text) {
  if (prototypes.empty()) return InvalidArgumentError("SVM model: no prototypes");
  if (offset.size() == 0 || offset.size() != scale.size())
    return InvalidArgumentError("SVM model: feature scaling has mismatched sizes");
  if (offset.size() > (1 << 24))
    return InvalidArgumentError("SVM model: " + std::to_string(offset.size()) +
                                " feature values, at most 16777216 are supported");
  // the header as libsvm reads it, then every count against the support vectors
  POSECAST_RETURN_IF_ERROR(CheckLibsvmHeader(libsvm_model_text));
  POSECAST_RETURN_IF_ERROR(
      CheckLibsvmModelText(libsvm_model_text, static_cast<int>(offset.size()), prototypes.size()));
  SvmPoseEstimator e;
  Impl& m = *e.impl_;
  POSECAST_ASSIGN_OR_RETURN(m.model, LoadFromText(libsvm_model_text));
  if (svm_get_svm_type(m.model.get()) != C_SVC)
    return InvalidArgumentError("SVM model: the libsvm model is not a C-SVC");
  std::vector<int> labels(svm_get_nr_class(m.model.get()));
  svm_get_labels(m.model.get(), labels.data());
  for (int label : labels)
    if (label < 0 || static_cast<size_t>(label) >= prototypes.size())
      return InvalidArgumentError("SVM model: class label " + std::to_string(label) +
                                  " has no prototype (" + std::to_string(prototypes.size()) +
                                  " stored)");
  m.prototypes = std::move(prototypes);
  m.offset = std::move(offset);
  m.scale = std::move(scale);
  m.text = libsvm_model_text;
  return e;
}

StatusOr<std::vector<int>> SvmPoseEstimator::Classify(
    const Eigen::Ref<const FeatureMatrix>& queries, int threads) const {
  if (!impl_->model) return InvalidArgumentError("SVM estimate: the model is not trained");
  if (queries.cols() != dimension()) {
    return InvalidArgumentError("SVM estimate: query features have " +
                                std::to_string(queries.cols()) + " values, the model expects " +
                                std::to_string(dimension()));
  }
  if (!queries.allFinite())
    return InvalidArgumentError("SVM estimate: a query value is not finite");
  std::vector<int> out(queries.rows());
  ParallelFor(
      out.size(),
      [&](size_t begin, size_t end) {
        std::vector<svm_node> nodes;
        for (size_t i = begin; i < end; ++i) {
          ToNodes(queries.row(i).data(), impl_->offset, impl_->scale, &nodes);
          out[i] = static_cast<int>(svm_predict(impl_->model.get(), nodes.data()));
        }
      },
      threads, 4);
  return out;
}

StatusOr<std::vector<Pose15>> SvmPoseEstimator::Estimate(
    const Eigen::Ref<const FeatureMatrix>& queries, int threads) const {
  POSECAST_ASSIGN_OR_RETURN(std::vector<int> labels, Classify(queries, threads));
  std::vector<Pose15> out;
  out.reserve(labels.size());
  for (int l : labels) out.push_back(impl_->prototypes[l]);
  return out;
}

int SvmPoseEstimator::dimension() const { return static_cast<int>(impl_->offset.size()); }
const std::vector<Pose15>& SvmPoseEstimator::prototypes() const { return impl_->prototypes; }
const Eigen::VectorXd& SvmPoseEstimator::offset() const { return impl_->offset; }
const Eigen::VectorXd& SvmPoseEstimator::scale() const { return impl_->scale; }
const std::string& SvmPoseEstimator::libsvm_model_text() const { return impl_->text; }

}  // namespace posecast

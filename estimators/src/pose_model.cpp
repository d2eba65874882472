#include "posecast/estimators/pose_model.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "posecast/estimators/feature_blocks.h"

namespace posecast {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// the AMM's three databases drawn at random from the training set (Sec. 3.4) with `seed`, for
// the AMM and its networks alike; `who` and `third` name the model and the second share's use
// in the messages
StatusOr<AmmDatabases> DrawModelDatabases(const TrainingSet& set, const ModelSpec& spec,
                                          const std::string& who, const std::string& third,
                                          uint64_t seed) {
  if (set.meta.size() != set.size())
    return InvalidArgumentError("an " + who +
                                " needs the training frames' action labels (metadata)");
  const double fp = spec.pose_fraction, fr = spec.refinement_fraction;
  if (!(fp > 0) || !(fr >= 0) || !(fp + fr < 1))
    return InvalidArgumentError(who + ": the pose and " + third +
                                " fractions must be > 0, >= 0 and sum to less than 1");
  std::vector<int> rows(set.size());
  for (size_t i = 0; i < rows.size(); ++i) rows[i] = static_cast<int>(i);
  const size_t n = rows.size();
  return DrawAmmDatabases(set, std::move(rows), static_cast<size_t>(std::llround(fp * n)),
                          static_cast<size_t>(std::llround(fr * n)), seed);
}

Status TrainAmm(const TrainingSet& set, const ModelSpec& spec, PoseModel* model) {
  POSECAST_ASSIGN_OR_RETURN(const AmmDatabases db,
                            DrawModelDatabases(set, spec, "AMM", "refinement", spec.amm.seed));
  POSECAST_ASSIGN_OR_RETURN(ActionMixtureModel amm,
                            ActionMixtureModel::Train(db.poses, db.actions, spec.amm));
  model->amm = std::make_shared<ActionMixtureModel>(std::move(amm));
  if (spec.kinematic) {
    POSECAST_ASSIGN_OR_RETURN(KinematicModel km, KinematicModel::Fit(db.refinement.poses));
    model->kinematic = std::make_shared<KinematicModel>(std::move(km));
  }
  return Status::Ok();
}

// NN-AMM / NND-AMM on the AMM's databases: key poses, validation (the refinement share), training
Status TrainNeural(const TrainingSet& set, const ModelSpec& spec, PoseModel* model) {
  POSECAST_ASSIGN_OR_RETURN(const AmmDatabases db,
                            DrawModelDatabases(set, spec, "NN-AMM", "validation", spec.nn.seed));
  POSECAST_ASSIGN_OR_RETURN(NnAmmModel nn,
                            NnAmmModel::Train(db.poses, db.actions, db.refinement, spec.nn));
  model->nn = std::make_shared<NnAmmModel>(std::move(nn));
  return Status::Ok();
}

}  // namespace

const char* ModelSpec::model_name() const {
  switch (kind) {
    case ModelKind::kKnn: return "knn";
    case ModelKind::kSvm: return "svm";
    case ModelKind::kAmm: return kinematic ? "amm+kinematic" : "amm";
    case ModelKind::kNeural: return NnAmmKindName(nn.kind);
  }
  return "?";
}

StatusOr<ModelSpec> ModelSpec::Parse(const std::string& text, int k) {
  // "FEATURE:knn:INDEX": a last part with '=' after a "knn" part is k-NN's index
  size_t colon = text.rfind(':');
  size_t model_end = text.size();
  std::string index_text;
  if (colon != std::string::npos && colon > 0 && text.find('=', colon) != std::string::npos) {
    const size_t before = text.rfind(':', colon - 1);
    if (before != std::string::npos &&
        Lower(text.substr(before + 1, colon - before - 1)) == "knn") {
      index_text = text.substr(colon + 1);
      model_end = colon;
      colon = before;
    }
  }
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    return InvalidArgumentError(
        "--model '" + text +
        "': expected FEATURE:MODEL, e.g. VISH:knn (FEATURE in VISH, VFH, "
        "AGEX; MODEL in knn, svm, amm, amm+kinematic, nn-amm, nnd-amm; knn optionally :INDEX, "
        "e.g. "
        "VISH:knn:index=hnsw)");
  ModelSpec spec;
  const std::string model = Lower(text.substr(colon + 1, model_end - colon - 1));
  if (model == "knn") {
    spec.kind = ModelKind::kKnn;
  } else if (model == "svm") {
    spec.kind = ModelKind::kSvm;
  } else if (model == "amm" || model == "amm+kinematic") {
    spec.kind = ModelKind::kAmm;
    spec.kinematic = model == "amm+kinematic";
  } else if (model == "nn-amm" || model == "nnd-amm") {
    spec.kind = ModelKind::kNeural;
    spec.nn.kind = model == "nn-amm" ? NnAmmKind::kNnAmm : NnAmmKind::kNndAmm;
  } else {
    return InvalidArgumentError("--model '" + text + "': model '" +
                                text.substr(colon + 1, model_end - colon - 1) +
                                "' must be knn, svm, amm, amm+kinematic, nn-amm or nnd-amm");
  }
  if (!index_text.empty()) {
    StatusOr<KnnIndexSpec> index = KnnIndexSpec::Parse(index_text);
    if (!index.ok()) return index.status().WithContext("--model '" + text + "'");
    spec.knn_index = std::move(index).value();
  }
  StatusOr<FeatureSpec> feature = FeatureSpec::Parse(text.substr(0, colon));
  if (!feature.ok()) return feature.status().WithContext("--model '" + text + "'");
  // the parameters are checked by making the extractor once
  StatusOr<std::unique_ptr<FeatureExtractor>> extractor = MakeFeatureExtractor(*feature);
  if (!extractor.ok()) return extractor.status().WithContext("--model '" + text + "'");
  if (k < 1) return InvalidArgumentError("--k must be >= 1, got " + std::to_string(k));
  spec.feature = std::move(feature).value();
  spec.k = k;
  return spec;
}

StatusOr<PoseModel> TrainPoseModel(const TrainingSet& set, const ModelSpec& spec,
                                   const FeatureSpec& feature, const SvmOptions& svm) {
  PoseModel model;
  // model files name the feature in lower case ("vish"), its parameters apart
  model.feature_name = feature.name();
  for (char& c : model.feature_name)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  // the canonical spec, every key explicit, so that a later change of a default cannot change
  // what the file means
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<FeatureExtractor> extractor,
                            MakeFeatureExtractor(feature));
  model.feature_params = extractor->feature_spec().params;
  model.kind = spec.kind;
  TrainingSet scaled_set;
  if (feature.kind == FeatureKind::kVish && spec.kind != ModelKind::kSvm && spec.vish_alpha > 0) {
    POSECAST_ASSIGN_OR_RETURN(
        model.column_scales, VishColumnScales(set.features, model.feature_params, spec.vish_alpha));
    scaled_set = ScaleColumns(set, model.column_scales);
  }
  const TrainingSet& train = model.column_scales.size() > 0 ? scaled_set : set;
  if (spec.kind == ModelKind::kKnn) {
    POSECAST_ASSIGN_OR_RETURN(
        model.knn, KnnPoseEstimator::Train(train.features, train.poses, spec.k, spec.knn_index));
  } else if (spec.kind == ModelKind::kSvm) {
    POSECAST_ASSIGN_OR_RETURN(model.svm, SvmPoseEstimator::Train(train.features, train.poses, svm));
  } else if (spec.kind == ModelKind::kNeural) {
    POSECAST_RETURN_IF_ERROR(TrainNeural(train, spec, &model));
  } else {
    POSECAST_RETURN_IF_ERROR(TrainAmm(train, spec, &model));
  }
  return model;
}

StatusOr<Eigen::VectorXf> VishColumnScales(const Eigen::Ref<const FeatureMatrix>& features,
                                           const std::string& params, double alpha, uint64_t seed) {
  if (!(alpha > 0) || !std::isfinite(alpha))
    return InvalidArgumentError("weighted VISH: alpha must be a positive number");
  // the canonical parameter string writes shape_w=N (feature.cpp); "" = the default 8
  int shape_w = 8;
  for (size_t at = params.find("shape_w="); at != std::string::npos;
       at = params.find("shape_w=", at + 1)) {
    if (at != 0 && params[at - 1] != ';') continue;
    char* end = nullptr;
    const long w = std::strtol(params.c_str() + at + 8, &end, 10);
    if (end == params.c_str() + at + 8 || (*end != '\0' && *end != ';') || w < 0 || w > 1000)
      return InvalidArgumentError("weighted VISH: 'shape_w' in '" + params +
                                  "' is not an integer in [0, 1000]");
    shape_w = static_cast<int>(w);
  }
  POSECAST_ASSIGN_OR_RETURN(std::vector<FeatureBlock> blocks,
                            VishBlocks(static_cast<int>(features.cols()), shape_w));
  POSECAST_ASSIGN_OR_RETURN(Eigen::VectorXd mean_sq,
                            MeanPairDistancesSq(features, blocks, 20000, seed));
  return BlockColumnScales(blocks, EqualisingScales(mean_sq, blocks, {alpha, 1.0}),
                           static_cast<int>(features.cols()));
}

StatusOr<FeatureSpec> ModelFeatureSpec(const PoseModel& model) {
  POSECAST_ASSIGN_OR_RETURN(FeatureSpec spec,
                            FeatureSpec::FromName(model.feature_name, model.feature_params));
  // a file written before the organised-image default left the k-d tree path's keys out
  spec.params = LegacyFeatureParams(spec.kind, spec.params);
  return spec;
}

StatusOr<std::unique_ptr<FeatureExtractor>> ModelFeatureExtractor(const PoseModel& model) {
  POSECAST_ASSIGN_OR_RETURN(FeatureSpec spec, ModelFeatureSpec(model));
  return MakeFeatureExtractor(spec);
}

StatusOr<Eigen::VectorXf> ExtractForEstimate(const PoseModel& model,
                                             const FeatureExtractor& extractor,
                                             const DepthImage& input) {
  CloudSummary kept;
  kept.points = -1;  // set once the frame is pre-processed
  StatusOr<Eigen::VectorXf> feature = extractor.Extract(input, &kept);
  // an empty, one-pixel or noise frame has no pose to estimate (whether or not its feature
  // could be computed)
  if (kept.points >= 0) POSECAST_RETURN_IF_ERROR(CheckPersonCloud(kept));
  POSECAST_RETURN_IF_ERROR(feature.status());
  if (feature->size() != model.dimension())
    return InvalidArgumentError("feature of " + std::to_string(feature->size()) +
                                " values, the model expects " + std::to_string(model.dimension()));
  return feature;
}

StatusOr<Pose15> EstimateWorldPose(const PoseModel& model, const FeatureExtractor& extractor,
                                   const DepthImage& input, Eigen::VectorXd* action_votes) {
  POSECAST_ASSIGN_OR_RETURN(Eigen::VectorXf f, ExtractForEstimate(model, extractor, input));
  FeatureMatrix q = f.transpose();
  Eigen::MatrixXd votes;
  POSECAST_ASSIGN_OR_RETURN(std::vector<Pose15> est, model.Estimate(q, 1, &votes));
  if (action_votes) {
    if (votes.rows() == 1)
      *action_votes = votes.row(0).transpose();
    else
      action_votes->resize(0);
  }
  Pose15 world;
  for (int j = 0; j < kJointCount; ++j) world[j] = input.camera.pose.CameraToWorld(est[0][j]);
  return world;
}

}  // namespace posecast

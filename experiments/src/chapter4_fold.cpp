// One fold of the chapter-4 experiment: the three models on one variant of VISH.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "chapter4_parts.h"
#include "posecast/core/rng.h"
#include "posecast/estimators/amm.h"
#include "posecast/estimators/feature_blocks.h"
#include "posecast/estimators/feature_reconstruction.h"
#include "posecast/estimators/key_pose_clusters.h"
#include "posecast/estimators/nn_amm.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/experiments/protocol_runner.h"

namespace posecast {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// mean over rows of |a - b|^2 / |b|^2
double RelativeError(const FeatureMatrix& a, const FeatureMatrix& b) {
  double sum = 0;
  for (Eigen::Index r = 0; r < a.rows(); ++r)
    sum += (a.row(r) - b.row(r)).cast<double>().squaredNorm() /
           std::max(1e-30, b.row(r).cast<double>().squaredNorm());
  return a.rows() > 0 ? sum / static_cast<double>(a.rows()) : 0;
}

std::vector<int> Joined(std::vector<int> a, const std::vector<int>& b) {
  a.insert(a.end(), b.begin(), b.end());
  std::sort(a.begin(), a.end());
  return a;
}

}  // namespace

std::vector<double> Chapter4Thresholds() {
  std::vector<double> t;
  for (int i = 0; i <= 11; ++i) t.push_back(i / 10.0);
  return t;
}

Status RunChapter4Fold(const Chapter4Fold& fold, const ExperimentOptions& o,
                       const Chapter4Setup& setup, Chapter4Scores* out) {
  const DataSplit& split = fold.split;
  const size_t n = split.train.size();
  POSECAST_ASSIGN_OR_RETURN(const AmmDatabaseRows rows,
                            DrawAmmDatabaseRows(split.train, n * 2 / 9, n * 3 / 9, fold.seed));
  // the reconstructed variant: W fitted on the key-pose and training frames' pairs, its
  // regulariser chosen on the validation frames, then applied to every frame
  TrainingSet reconstructed;
  const TrainingSet* base = fold.features;
  if (fold.clean) {
    const std::vector<int> fit = Joined(rows.poses, rows.actions);
    const TrainingSet& occ = *fold.features;
    POSECAST_ASSIGN_OR_RETURN(
        const LinearReconstruction rec,
        LinearReconstruction::Fit(SelectRows(occ, fit).features,
                                  SelectRows(*fold.clean, fit).features,
                                  SelectRows(occ, rows.refinement).features,
                                  SelectRows(*fold.clean, rows.refinement).features,
                                  {1e-4, 1e-3, 1e-2, 1e-1, 1, 10, 100}, o.threads));
    reconstructed = occ;
    POSECAST_ASSIGN_OR_RETURN(reconstructed.features, rec.Reconstruct(occ.features));
    out->lambdas.push_back(rec.lambda());
    const FeatureMatrix truth = SelectRows(*fold.clean, split.test).features;
    out->reconstruction_error +=
        RelativeError(SelectRows(reconstructed, split.test).features, truth);
    out->occluded_error += RelativeError(SelectRows(occ, split.test).features, truth);
    ++out->reconstruction_folds;
    base = &reconstructed;
  }
  // the weighted VISH, scales from this fold's training frames of the variant
  TrainingSet weighted;
  if (o.vish_alpha > 0) {
    POSECAST_ASSIGN_OR_RETURN(
        const Eigen::VectorXf scales,
        VishColumnScales(SelectRows(*base, split.train).features, "", o.vish_alpha));
    weighted = ScaleColumns(*base, scales);
    base = &weighted;
  }
  const TrainingSet poses = SelectRows(*base, rows.poses),
                    validation = SelectRows(*base, rows.refinement),
                    actions = SelectRows(*base, rows.actions), test = SelectRows(*base, split.test);

  // AMM (chapter 3's options)
  AmmOptions ao;
  ao.seed = fold.seed;
  ao.bagging.seed = fold.seed;
  ao.bagging.cart.features_per_split = o.amm_features_per_split;
  ao.z = o.amm_z;
  ao.threads = o.threads;
  Clock::time_point t0 = Clock::now();
  POSECAST_ASSIGN_OR_RETURN(const ActionMixtureModel amm,
                            ActionMixtureModel::Train(poses, actions, ao));
  out->train_seconds[0] += Seconds(t0);
  std::vector<Pose15> amm_est(test.size());
  for (size_t q = 0; q < test.size(); ++q) {
    POSECAST_ASSIGN_OR_RETURN(
        const AmmEstimate e,
        amm.Estimate(test.features.row(static_cast<Eigen::Index>(q)).transpose()));
    amm_est[q] = e.pose;
  }
  // the networks
  auto train_nn = [&](NnAmmKind kind, double threshold) -> StatusOr<NnAmmModel> {
    NnAmmOptions no;
    no.kind = kind;
    no.threshold = threshold;
    no.input_components = o.nn_components;
    no.seed = fold.seed;
    no.threads = o.threads;
    return NnAmmModel::Train(poses, actions, validation, no);
  };
  t0 = Clock::now();
  POSECAST_ASSIGN_OR_RETURN(const NnAmmModel nn, train_nn(NnAmmKind::kNnAmm, 0));
  out->train_seconds[1] += Seconds(t0);
  t0 = Clock::now();
  POSECAST_ASSIGN_OR_RETURN(const NnAmmModel nnd,
                            train_nn(NnAmmKind::kNndAmm, o.chapter4_threshold));
  out->train_seconds[2] += Seconds(t0);
  for (int m = 0; m < 3; ++m) ++out->trained[m];
  if (o.log) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "  fold: %zu key poses, %zu prototypes; trained in %.1f / %.1f / %.1f s so far",
                  poses.size(), nnd.key_poses().size(), out->train_seconds[0],
                  out->train_seconds[1], out->train_seconds[2]);
    o.log(line);
  }
  POSECAST_ASSIGN_OR_RETURN(const std::vector<Pose15> nn_est,
                            nn.Estimate(test.features, o.threads));
  POSECAST_ASSIGN_OR_RETURN(const std::vector<Pose15> nnd_est,
                            nnd.Estimate(test.features, o.threads));
  const std::vector<Pose15>* est[3] = {&amm_est, &nn_est, &nnd_est};
  for (int m = 0; m < 3; ++m) {
    std::vector<ScoredFrame> s = ScoredRows(test, *est[m]);
    out->models[m].insert(out->models[m].end(), s.begin(), s.end());
  }
  out->key_poses.push_back(static_cast<int>(poses.size()));
  out->prototypes.push_back(static_cast<int>(nnd.key_poses().size()));

  // inference per frame, one thread, one frame per call: what a host sees
  if (fold.time) {
    const Eigen::Index frames = std::min<Eigen::Index>(200, test.features.rows());
    for (int m = 0; m < 3; ++m) {
      t0 = Clock::now();
      for (Eigen::Index q = 0; q < frames; ++q) {
        if (m == 0) {
          POSECAST_RETURN_IF_ERROR(amm.Estimate(test.features.row(q).transpose()).status());
        } else {
          const NnAmmModel& model = m == 1 ? nn : nnd;
          POSECAST_RETURN_IF_ERROR(model.Estimate(test.features.middleRows(q, 1), 1).status());
        }
      }
      out->infer_ms[m] =
          1000.0 * Seconds(t0) / static_cast<double>(std::max<Eigen::Index>(1, frames));
    }
  }
  // NND-AMM against the threshold (Fig. 4.20, 4.22, 4.23)
  if (fold.sweep) {
    out->sweep.resize(setup.thresholds.size());
    out->sweep_prototypes.resize(setup.thresholds.size());
    // thresholds that select the same clusters train the same model (same seed): train it once
    Eigen::MatrixXd keys(static_cast<Eigen::Index>(poses.size()), 3 * kJointCount);
    for (size_t k = 0; k < poses.size(); ++k)
      for (int j = 0; j < kJointCount; ++j)
        keys.row(static_cast<Eigen::Index>(k)).segment<3>(3 * j) = poses.poses[k][j].transpose();
    POSECAST_ASSIGN_OR_RETURN(const Linkage linkage, SingleLinkage(keys, o.threads));
    const std::vector<double> coefficients = InconsistencyCoefficients(linkage);
    POSECAST_ASSIGN_OR_RETURN(const std::vector<std::vector<int>> main_clusters,
                              SelectClusters(linkage, coefficients, o.chapter4_threshold));
    std::vector<std::pair<std::vector<std::vector<int>>, std::vector<Pose15>>> trained = {
        {main_clusters, nnd_est}};
    for (size_t i = 0; i < setup.thresholds.size(); ++i) {
      const double t = setup.thresholds[i];
      POSECAST_ASSIGN_OR_RETURN(const std::vector<std::vector<int>> clusters,
                                SelectClusters(linkage, coefficients, t));
      std::vector<Pose15> e;
      const int h = static_cast<int>(clusters.size());
      auto same = std::find_if(trained.begin(), trained.end(),
                               [&](const auto& c) { return c.first == clusters; });
      if (same != trained.end()) {
        e = same->second;
      } else {
        POSECAST_ASSIGN_OR_RETURN(const NnAmmModel swept, train_nn(NnAmmKind::kNndAmm, t));
        POSECAST_ASSIGN_OR_RETURN(e, swept.Estimate(test.features, o.threads));
        trained.push_back({clusters, e});
      }
      std::vector<ScoredFrame> s = ScoredRows(test, e);
      out->sweep[i].insert(out->sweep[i].end(), s.begin(), s.end());
      out->sweep_prototypes[i].push_back(h);
    }
  }
  return Status::Ok();
}

void AppendChapter4(const Chapter4Scores& from, Chapter4Scores* to) {
  for (int m = 0; m < 3; ++m) {
    to->models[m].insert(to->models[m].end(), from.models[m].begin(), from.models[m].end());
    to->train_seconds[m] += from.train_seconds[m];
    to->trained[m] += from.trained[m];
    if (from.infer_ms[m] > 0) to->infer_ms[m] = from.infer_ms[m];
  }
  if (to->sweep.size() < from.sweep.size()) {
    to->sweep.resize(from.sweep.size());
    to->sweep_prototypes.resize(from.sweep.size());
  }
  for (size_t i = 0; i < from.sweep.size(); ++i) {
    to->sweep[i].insert(to->sweep[i].end(), from.sweep[i].begin(), from.sweep[i].end());
    to->sweep_prototypes[i].insert(to->sweep_prototypes[i].end(), from.sweep_prototypes[i].begin(),
                                   from.sweep_prototypes[i].end());
  }
  to->key_poses.insert(to->key_poses.end(), from.key_poses.begin(), from.key_poses.end());
  to->prototypes.insert(to->prototypes.end(), from.prototypes.begin(), from.prototypes.end());
  to->lambdas.insert(to->lambdas.end(), from.lambdas.begin(), from.lambdas.end());
  to->reconstruction_error += from.reconstruction_error;
  to->occluded_error += from.occluded_error;
  to->reconstruction_folds += from.reconstruction_folds;
}

Status AddChapter4Rows(const Chapter4Scores& s, const std::string& variant, ProtocolResult* p) {
  for (int m = 0; m < 3; ++m) {
    ExperimentRow row;
    row.feature = "VISH";
    row.model = kChapter4Models[m];
    row.variant = variant;
    POSECAST_ASSIGN_OR_RETURN(row.report, EvaluatePoses(s.models[m]));
    p->rows.push_back(std::move(row));
  }
  return Status::Ok();
}

Scenario Chapter4RealOcclusionScenario(const Scenario& base, double fraction) {
  Scenario scenario = base;
  ScenarioRandomOccluders random;
  random.count = 2;
  random.target_fraction = fraction;
  random.seed_offset = 0xC4;
  scenario.random_occluders = random;
  // the cache key names the scenario text: this one is the text plus its occluders
  scenario.text_hash += "+chapter4-random-occluders-" + std::to_string(fraction);
  return scenario;
}

StatusOr<TrainingSet> ExtractWithRealOccluders(Simulation& simulation, const ExperimentOptions& o,
                                               double fraction, const TrainingSet& clean,
                                               ExperimentResult* result) {
  if (!(fraction > 0 && fraction < 1))
    return InvalidArgumentError("chapter4: a real occlusion fraction must be in (0, 1), got " +
                                std::to_string(fraction));
  const Scenario scenario = Chapter4RealOcclusionScenario(simulation.scenario(), fraction);
  SimulationOptions so;
  so.seed = simulation.seed();
  so.threads = o.threads;
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<Simulation> occluded, Simulation::Create(scenario, so));
  ExtractionReport report;
  POSECAST_ASSIGN_OR_RETURN(
      std::vector<TrainingSet> sets,
      ExtractScenarioFeatures(*occluded, {FeatureSpec{FeatureKind::kVish, ""}}, o.Extraction(),
                              &report));
  result->extraction.notes.insert(result->extraction.notes.end(), report.notes.begin(),
                                  report.notes.end());
  TrainingSet& real = sets[0];
  if (real.size() != clean.size())
    return InternalError("chapter4: the occluded frames (" + std::to_string(real.size()) +
                         ") are not the clean ones (" + std::to_string(clean.size()) + ")");
  for (size_t r = 0; r < real.size(); ++r)
    if (real.meta[r].sequence != clean.meta[r].sequence ||
        real.meta[r].frame != clean.meta[r].frame)
      return InternalError("chapter4: occluded row " + std::to_string(r) + " is " +
                           real.meta[r].sequence + " frame " + std::to_string(real.meta[r].frame) +
                           ", the clean row " + clean.meta[r].sequence + " frame " +
                           std::to_string(clean.meta[r].frame));
  // the same frames, the same ground truth and labels: only the features differ
  real.meta = clean.meta;
  real.poses = clean.poses;
  return std::move(real);
}

}  // namespace posecast

// The chapter-3 experiment of the dissertation (Sec. 3.4, Table 3.2) on posecast's synthetic
// frames: VISH nearest neighbour, VISH + AMM and the full system (AMM + kinematic model) on the
// same databases.
//
// Protocols:
//  - dissertation-trial-T (T = 1 .. options.trials) and dissertation-overall: the frames split at
//    random, 5-fold cross-validation per trial with the trial's own seed. Within each fold's
//    training frames the human-pose, refinement and action databases are drawn 20 : 30 : 40 (the
//    dissertation's proportions; its 10 % test share becomes the fold's 20 %, since a 5-fold CV
//    tests a fifth). Nearest neighbour searches the human-pose database, the AMM's key poses.
//  - held-out-clips and cross-body (chapter 2's splits), which the dissertation never ran: the
//    three databases are drawn the same way from their training frames.
// Each protocol has three rows: model "knn" (k = 1), "amm", "amm+kinematic". The feature is the
// weighted VISH (options.vish_alpha, scales from each split's training frames; feature label
// "VISH") unless vish_alpha is 0, the dissertation's plain concatenation.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include "posecast/core/atomic_file.h"
#include "posecast/core/rng.h"
#include "posecast/estimators/amm.h"
#include "posecast/estimators/kinematic.h"
#include "posecast/estimators/knn.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/experiments/experiment.h"
#include "posecast/experiments/protocol_runner.h"
#include "posecast/experiments/results.h"

namespace posecast {
namespace {

// the scored frames of the three models for one split
struct SplitScores {
  std::vector<ScoredFrame> nn, amm, full;
};

Status RunSplit(const TrainingSet& plain, const DataSplit& split, uint64_t seed,
                const ExperimentOptions& o, SplitScores* out) {
  // the weighted VISH: block scales from this split's training frames only
  TrainingSet weighted;
  if (o.vish_alpha > 0) {
    POSECAST_ASSIGN_OR_RETURN(
        const Eigen::VectorXf scales,
        VishColumnScales(SelectRows(plain, split.train).features, "", o.vish_alpha));
    weighted = plain;
    weighted.features = plain.features * scales.asDiagonal();
  }
  const TrainingSet& set = o.vish_alpha > 0 ? weighted : plain;
  // the training frames drawn 2 : 3 : 4 into the three databases
  const size_t n = split.train.size();
  StatusOr<AmmDatabases> drawn = DrawAmmDatabases(set, split.train, n * 2 / 9, n * 3 / 9, seed);
  if (!drawn.ok()) return drawn.status().WithContext("chapter3");
  const TrainingSet &poses = drawn->poses, &refinement = drawn->refinement,
                    &actions = drawn->actions;
  AmmOptions ao;
  ao.seed = seed;
  ao.bagging.seed = seed;
  ao.threads = o.threads;
  POSECAST_ASSIGN_OR_RETURN(ActionMixtureModel amm, ActionMixtureModel::Train(poses, actions, ao));
  POSECAST_ASSIGN_OR_RETURN(KinematicModel km, KinematicModel::Fit(refinement.poses));
  POSECAST_ASSIGN_OR_RETURN(KnnPoseEstimator nn,
                            KnnPoseEstimator::Train(poses.features, poses.poses, 1));
  const TrainingSet test = SelectRows(set, split.test);
  KnnSearchOptions ko;
  ko.threads = o.threads;
  POSECAST_ASSIGN_OR_RETURN(std::vector<Pose15> nn_est, nn.Estimate(test.features, ko));
  for (size_t q = 0; q < test.size(); ++q) {
    POSECAST_ASSIGN_OR_RETURN(
        AmmEstimate e, amm.Estimate(test.features.row(static_cast<Eigen::Index>(q)).transpose()));
    ScoredFrame f;
    f.sequence = test.meta[q].sequence;
    f.frame = test.meta[q].frame;
    f.truth = test.poses[q];
    f.estimate = nn_est[q];
    out->nn.push_back(f);
    f.estimate = e.pose;
    out->amm.push_back(f);
    f.estimate = km.Refine(e.pose);
    out->full.push_back(f);
  }
  return Status::Ok();
}

Status AddRows(const SplitScores& s, ProtocolResult* p) {
  const std::pair<const char*, const std::vector<ScoredFrame>*> models[] = {
      {"knn", &s.nn}, {"amm", &s.amm}, {"amm+kinematic", &s.full}};
  for (const auto& [model, frames] : models) {
    ExperimentRow row;
    row.feature = "VISH";
    row.model = model;
    row.k = std::string(model) == "knn" ? 1 : 0;
    POSECAST_ASSIGN_OR_RETURN(row.report, EvaluatePoses(*frames));
    p->rows.push_back(std::move(row));
  }
  return Status::Ok();
}

void Append(const SplitScores& from, SplitScores* to) {
  to->nn.insert(to->nn.end(), from.nn.begin(), from.nn.end());
  to->amm.insert(to->amm.end(), from.amm.begin(), from.amm.end());
  to->full.insert(to->full.end(), from.full.begin(), from.full.end());
}

}  // namespace

std::string FormatChapter3Table(const ExperimentResult& result) {
  std::string out =
      "Table 3.2 (zeta_1 in metres, std in brackets): VISH nearest neighbour, VISH + AMM, the "
      "full system (AMM + kinematic model)\n";
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-24s %18s %18s %18s %9s %9s\n", "protocol", "VISH NN",
                "VISH+AMM", "full system", "AMM", "full");
  out += buf;
  for (const ProtocolResult& p : result.protocols) {
    const ExperimentRow* r[3] = {FindRow(p, "VISH", "knn", 1), FindRow(p, "VISH", "amm", 0),
                                 FindRow(p, "VISH", "amm+kinematic", 0)};
    if (!r[0] || !r[1] || !r[2]) continue;
    auto cell = [](const ExperimentRow* row) {
      char c[64];
      std::snprintf(c, sizeof c, "%.4f (%.4f)", row->report.overall.zeta1_m,
                    row->report.overall.zeta1_std_m);
      return std::string(c);
    };
    const double z0 = r[0]->report.overall.zeta1_m;
    std::snprintf(buf, sizeof buf, "%-24s %18s %18s %18s %+8.1f%% %+8.1f%%\n", p.name.c_str(),
                  cell(r[0]).c_str(), cell(r[1]).c_str(), cell(r[2]).c_str(),
                  100 * (r[1]->report.overall.zeta1_m / z0 - 1),
                  100 * (r[2]->report.overall.zeta1_m / z0 - 1));
    out += buf;
  }
  out +=
      "(the last two columns: change of zeta_1 against VISH NN; the dissertation's Table 3.2 "
      "overall: 0.0291 / 0.0268 / 0.0246 m, -7.9 % and -15.5 %)\n";
  return out;
}

StatusOr<ExperimentResult> RunChapter3(Simulation& simulation, const ExperimentOptions& o) {
  namespace fs = std::filesystem;
  POSECAST_RETURN_IF_ERROR(PrepareExperiment(o));
  if (o.trials < 1) return InvalidArgumentError("chapter3: 'trials' must be at least 1");
  auto log = [&](const std::string& s) {
    if (o.log) o.log(s);
  };
  ExperimentResult result;
  const ExtractionOptions eo = o.Extraction();
  const FeatureSpec vish{FeatureKind::kVish, ""};
  POSECAST_ASSIGN_OR_RETURN(std::vector<TrainingSet> sets,
                            ExtractScenarioFeatures(simulation, {vish}, eo, &result.extraction));
  const TrainingSet& set = sets[0];
  result.frames = static_cast<int>(set.size());
  if (set.size() < 20)
    return InvalidArgumentError("chapter3: only " + std::to_string(set.size()) +
                                " frames selected; need at least 20");

  // the dissertation's protocol: trials of 5-fold CV over random frames
  SplitScores overall;
  for (int t = 0; t < o.trials; ++t) {
    const uint64_t seed = Rng::Stream(o.split_seed, 0xC3, static_cast<uint64_t>(t)).NextU64();
    POSECAST_ASSIGN_OR_RETURN(std::vector<DataSplit> folds,
                              CrossValidationFolds(set.size(), 5, seed));
    Protocol p{"dissertation-trial-" + std::to_string(t + 1),
               "the dissertation's: random frames, 5-fold CV, trial seed " + std::to_string(seed),
               folds};
    ProtocolResult pr = StartProtocolResult(p);
    SplitScores trial;
    for (size_t f = 0; f < folds.size(); ++f) {
      SplitScores s;
      POSECAST_RETURN_IF_ERROR(RunSplit(set, folds[f], seed + f, o, &s));
      Append(s, &trial);
    }
    POSECAST_RETURN_IF_ERROR(AddRows(trial, &pr));
    Append(trial, &overall);
    log(pr.name + ": VISH NN " + std::to_string(pr.rows[0].report.overall.zeta1_m) + " m, AMM " +
        std::to_string(pr.rows[1].report.overall.zeta1_m) + " m, full " +
        std::to_string(pr.rows[2].report.overall.zeta1_m) + " m");
    result.protocols.push_back(std::move(pr));
  }
  ProtocolResult all;
  all.name = "dissertation-overall";
  all.description = "every trial's test frames together";
  all.test_frames = static_cast<int>(overall.nn.size());
  POSECAST_RETURN_IF_ERROR(AddRows(overall, &all));
  result.protocols.push_back(std::move(all));

  // the stricter protocols the dissertation never ran
  std::vector<std::string> notes;
  ExperimentOptions strict = o;
  strict.cross_validation = false;
  POSECAST_ASSIGN_OR_RETURN(std::vector<Protocol> protocols,
                            StandardProtocols(set, simulation.scenario(), strict, &notes));
  for (const std::string& n : notes) log(n);
  for (const Protocol& p : protocols) {
    if (p.name != "held-out-clips" && p.name != "cross-body") continue;
    ProtocolResult pr = StartProtocolResult(p);
    SplitScores s;
    for (size_t f = 0; f < p.splits.size(); ++f)
      POSECAST_RETURN_IF_ERROR(RunSplit(set, p.splits[f], o.split_seed + f, o, &s));
    POSECAST_RETURN_IF_ERROR(AddRows(s, &pr));
    result.protocols.push_back(std::move(pr));
  }
  result.text = FormatChapter3Table(result);
  result.text +=
      o.vish_alpha > 0
          ? "(VISH: the weighted variant, VFH : shape = " + std::to_string(o.vish_alpha) +
                " : 1, scales from each split's training frames)\n"
          : std::string("(VISH: the dissertation's plain concatenation)\n");
  const std::string json_path = (fs::path(o.out_dir) / "results.json").string();
  POSECAST_RETURN_IF_ERROR(AtomicFile::WriteAll(json_path, ExperimentJson(result, o)));
  result.files.insert(result.files.begin(), json_path);
  return result;
}

}  // namespace posecast

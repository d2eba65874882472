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
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numeric>

#include "plot_png.h"
#include "posecast/core/atomic_file.h"
#include "posecast/core/rng.h"
#include "posecast/estimators/amm.h"
#include "posecast/estimators/feature_blocks.h"
#include "posecast/estimators/kinematic.h"
#include "posecast/estimators/knn.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/experiments/experiment.h"
#include "posecast/experiments/protocol_runner.h"
#include "posecast/experiments/results.h"
#include "posecast/renderer/png_io.h"

namespace posecast {
namespace {

// the scored frames of the three models for one split, and what the figures need
struct SplitScores {
  std::vector<ScoredFrame> nn, amm, full;
  // Fig. 3.11: per N_a of `sweep`, the AMM's and the full system's frames
  std::vector<std::vector<ScoredFrame>> sweep_amm, sweep_full;
  // the classifier's most voted action against the truth, over `actions` (all of the set's)
  std::vector<std::vector<long>> confusion;
  long nn_action_right = 0;  // the nearest key pose's action is the truth
  long near_duplicates = 0;  // the nearest key pose is a neighbouring frame of the same sequence
};

// what every split shares
struct SplitSetup {
  std::vector<std::string> actions;  // sorted, every action of the set
  std::vector<int> sweep;            // N_a values; empty = no sweep
  int near_frames = 2;               // |frame difference| of a near duplicate
};

int IndexOf(const std::vector<std::string>& names, const std::string& name) {
  return static_cast<int>(std::lower_bound(names.begin(), names.end(), name) - names.begin());
}

Status RunSplit(const TrainingSet& plain, const DataSplit& split, uint64_t seed,
                const ExperimentOptions& o, const SplitSetup& setup, SplitScores* out) {
  // the weighted VISH: block scales from this split's training frames only
  TrainingSet weighted;
  if (o.vish_alpha > 0) {
    POSECAST_ASSIGN_OR_RETURN(
        const Eigen::VectorXf scales,
        VishColumnScales(SelectRows(plain, split.train).features, "", o.vish_alpha));
    weighted = ScaleColumns(plain, scales);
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
  ao.bagging.cart.features_per_split = o.amm_features_per_split;
  ao.z = o.amm_z;
  ao.threads = o.threads;
  POSECAST_ASSIGN_OR_RETURN(ActionMixtureModel amm, ActionMixtureModel::Train(poses, actions, ao));
  POSECAST_ASSIGN_OR_RETURN(KinematicModel km, KinematicModel::Fit(refinement.poses));
  POSECAST_ASSIGN_OR_RETURN(KnnPoseEstimator nn,
                            KnnPoseEstimator::Train(poses.features, poses.poses, 1));
  const TrainingSet test = SelectRows(set, split.test);
  KnnSearchOptions ko;
  ko.threads = o.threads;
  POSECAST_ASSIGN_OR_RETURN(std::vector<Pose15> nn_est, nn.Estimate(test.features, ko));
  POSECAST_ASSIGN_OR_RETURN(const auto neighbours, nn.Neighbours(test.features, ko));
  const size_t a = setup.actions.size();
  if (out->confusion.empty()) out->confusion.assign(a, std::vector<long>(a, 0));
  out->sweep_amm.resize(setup.sweep.size());
  out->sweep_full.resize(setup.sweep.size());
  for (size_t q = 0; q < test.size(); ++q) {
    const Eigen::VectorXf x = test.features.row(static_cast<Eigen::Index>(q)).transpose();
    // the model's own N_a first, then the sweep's, from one set of distances and votes
    std::vector<int> tops = {ao.top_actions};
    tops.insert(tops.end(), setup.sweep.begin(), setup.sweep.end());
    POSECAST_ASSIGN_OR_RETURN(std::vector<AmmEstimate> estimates, amm.Estimate(x, tops));
    const AmmEstimate& e = estimates[0];
    // the classifier and the nearest key pose as action classifiers
    Eigen::Index voted = 0;
    e.action_votes.maxCoeff(&voted);
    const int truth = IndexOf(setup.actions, test.meta[q].action);
    const int given = IndexOf(setup.actions, amm.actions()[static_cast<size_t>(voted)]);
    if (truth < static_cast<int>(a) && given < static_cast<int>(a)) ++out->confusion[truth][given];
    const FrameMetadata& key = poses.meta[static_cast<size_t>(neighbours[q][0].index)];
    out->nn_action_right += key.action == test.meta[q].action;
    out->near_duplicates += key.sequence == test.meta[q].sequence &&
                            std::abs(key.frame - test.meta[q].frame) <= setup.near_frames;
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
    for (size_t i = 0; i < setup.sweep.size(); ++i) {
      f.estimate = estimates[i + 1].pose;
      out->sweep_amm[i].push_back(f);
      f.estimate = km.Refine(estimates[i + 1].pose);
      out->sweep_full[i].push_back(f);
    }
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
  to->sweep_amm.resize(from.sweep_amm.size());
  to->sweep_full.resize(from.sweep_full.size());
  for (size_t i = 0; i < from.sweep_amm.size(); ++i) {
    to->sweep_amm[i].insert(to->sweep_amm[i].end(), from.sweep_amm[i].begin(),
                            from.sweep_amm[i].end());
    to->sweep_full[i].insert(to->sweep_full[i].end(), from.sweep_full[i].begin(),
                             from.sweep_full[i].end());
  }
  if (to->confusion.empty())
    to->confusion = from.confusion;
  else
    for (size_t r = 0; r < from.confusion.size(); ++r)
      for (size_t c = 0; c < from.confusion[r].size(); ++c)
        to->confusion[r][c] += from.confusion[r][c];
  to->nn_action_right += from.nn_action_right;
  to->near_duplicates += from.near_duplicates;
}

// the classifier's accuracy, the nearest key pose's, and the near duplicates, as one line
std::string ActionLine(const std::string& protocol, const SplitScores& s) {
  long right = 0, total = 0;
  for (size_t r = 0; r < s.confusion.size(); ++r)
    for (size_t c = 0; c < s.confusion[r].size(); ++c) {
      total += s.confusion[r][c];
      if (r == c) right += s.confusion[r][c];
    }
  const double n = static_cast<double>(std::max<size_t>(1, s.nn.size()));
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "%-24s classifier right %5.1f %%, nearest key pose's action right %5.1f %%, "
                "nearest key pose a neighbouring frame of the same sequence %5.1f %%\n",
                protocol.c_str(), 100.0 * right / std::max(1L, total),
                100.0 * s.nn_action_right / n, 100.0 * s.near_duplicates / n);
  return buf;
}

// Fig. 3.11 (zeta_1 and std of the AMM and the full system against N_a) and the confusion
// matrix, as PNGs in the out folder; the sweep's numbers as text
Status WriteChapter3Figures(const SplitScores& s, const SplitSetup& setup,
                            const ExperimentOptions& o, ExperimentResult* result) {
  namespace fs = std::filesystem;
  if (!setup.sweep.empty()) {
    std::vector<double> x;
    plot::Series amm{"VISH+AMM", {}, plot::SeriesColour(0)},
        amm_std{"VISH+AMM STD", {}, plot::SeriesColour(3)},
        full{"FULL SYSTEM", {}, plot::SeriesColour(1)},
        full_std{"FULL SYSTEM STD", {}, plot::SeriesColour(2)};
    result->text +=
        "Fig. 3.11 (dissertation-overall): N_a, VISH+AMM zeta_1 (std), full system zeta_1 (std)\n";
    // nearest neighbour does not depend on N_a: a flat reference line
    POSECAST_ASSIGN_OR_RETURN(PoseErrorReport rn, EvaluatePoses(s.nn));
    plot::Series nn{"VISH NN", {}, plot::SeriesColour(4)};
    for (size_t i = 0; i < setup.sweep.size(); ++i) {
      POSECAST_ASSIGN_OR_RETURN(PoseErrorReport ra, EvaluatePoses(s.sweep_amm[i]));
      POSECAST_ASSIGN_OR_RETURN(PoseErrorReport rf, EvaluatePoses(s.sweep_full[i]));
      x.push_back(setup.sweep[i]);
      amm.y.push_back(ra.overall.zeta1_m);
      amm_std.y.push_back(ra.overall.zeta1_std_m);
      full.y.push_back(rf.overall.zeta1_m);
      full_std.y.push_back(rf.overall.zeta1_std_m);
      nn.y.push_back(rn.overall.zeta1_m);
      char buf[160];
      std::snprintf(buf, sizeof buf, "  %3d  %.4f (%.4f)  %.4f (%.4f)\n", setup.sweep[i],
                    ra.overall.zeta1_m, ra.overall.zeta1_std_m, rf.overall.zeta1_m,
                    rf.overall.zeta1_std_m);
      result->text += buf;
    }
    if (x.size() >= 2) {  // a line needs two points
      POSECAST_ASSIGN_OR_RETURN(
          RgbImage im, plot::LineChart("FIG. 3.11: ERROR AGAINST THE NUMBER OF ACTIONS N_A", "N_A",
                                       "OVERALL ERROR AND STD (M)", x,
                                       {amm, amm_std, full, full_std, nn}, true));
      const std::string path = (fs::path(o.out_dir) / "fig3_11_actions_sweep.png").string();
      POSECAST_RETURN_IF_ERROR(WritePngRgb8(path, im));
      result->files.push_back(path);
    }
  }
  std::vector<std::string> upper;
  for (std::string n : setup.actions) {
    for (char& c : n) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    upper.push_back(n);
  }
  POSECAST_ASSIGN_OR_RETURN(
      RgbImage im, plot::ConfusionChart("ACTION CLASSIFIER (BAGGED CART), DISSERTATION PROTOCOL",
                                        upper, s.confusion));
  const std::string path = (fs::path(o.out_dir) / "fig3_confusion.png").string();
  POSECAST_RETURN_IF_ERROR(WritePngRgb8(path, im));
  result->files.push_back(path);
  return Status::Ok();
}

// N_a values for Fig. 3.11: 1 .. 6 and then every other count up to all N
std::vector<int> SweepOf(int n) {
  std::vector<int> v;
  for (int k = 1; k <= n; ++k)
    if (k <= 6 || k % 2 == 0 || k == n) v.push_back(k);
  return v;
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
  // Table 3.3: the published peers on the Stanford ToF dataset beside this run's full system
  const ProtocolResult* overall = nullptr;
  for (const ProtocolResult& p : result.protocols)
    if (p.name == "dissertation-overall") overall = &p;
  const ExperimentRow* full = overall ? FindRow(*overall, "VISH", "amm+kinematic", 0) : nullptr;
  out +=
      "Table 3.3 (overall error and std, m): published on the Stanford ToF Motion Capture "
      "dataset, and posecast's synthetic frames (not the same data: not comparable row to row)\n"
      "  HC and EP method [70]                    0.1      n/a\n"
      "  data-driven hybrid method [49]           0.0618   0.0424\n"
      "  exemplar method [50]                     0.038    n/a\n"
      "  dissertation's full system               0.0246   0.0294\n";
  if (full) {
    std::snprintf(buf, sizeof buf, "  posecast full system (this run)          %.4f   %.4f\n",
                  full->report.overall.zeta1_m, full->report.overall.zeta1_std_m);
    out += buf;
  }
  return out;
}

StatusOr<std::vector<ExtractionJob>> PlanChapter3(const Simulation&, const ExperimentOptions&) {
  return std::vector<ExtractionJob>{{"VISH", std::nullopt, {FeatureSpec{FeatureKind::kVish, ""}}}};
}

StatusOr<ExperimentResult> RunChapter3(Simulation& simulation, const ExperimentOptions& o) {
  namespace fs = std::filesystem;
  POSECAST_RETURN_IF_ERROR(PrepareExperiment(o));
  if (o.trials < 1) return InvalidArgumentError("chapter3: 'trials' must be at least 1");
  if (o.chapter3_actions != "label" && o.chapter3_actions != "clip")
    return InvalidArgumentError("chapter3: 'actions' must be label or clip, got '" +
                                o.chapter3_actions + "'");
  auto log = [&](const std::string& s) {
    if (o.log) o.log(s);
  };
  ExperimentResult result;
  const ExtractionOptions eo = o.Extraction();
  const FeatureSpec vish{FeatureKind::kVish, ""};
  POSECAST_ASSIGN_OR_RETURN(std::vector<TrainingSet> sets,
                            ExtractScenarioFeatures(simulation, {vish}, eo, &result.extraction));
  TrainingSet& set = sets[0];
  result.frames = static_cast<int>(set.size());
  if (set.size() < 20)
    return InvalidArgumentError("chapter3: only " + std::to_string(set.size()) +
                                " frames selected; need at least 20");
  // the dissertation's 28 actions were its 28 sequences: --actions clip makes every clip one
  if (o.chapter3_actions == "clip")
    for (FrameMetadata& m : set.meta) m.action = m.clip;
  SplitSetup setup;
  for (const FrameMetadata& m : set.meta) setup.actions.push_back(m.action);
  std::sort(setup.actions.begin(), setup.actions.end());
  setup.actions.erase(std::unique(setup.actions.begin(), setup.actions.end()), setup.actions.end());
  setup.near_frames = 2 * std::max(1, o.selection.every);
  const SplitSetup no_sweep{setup.actions, {}, setup.near_frames};
  setup.sweep = SweepOf(static_cast<int>(setup.actions.size()));

  // the dissertation's protocol: trials of 5-fold CV over random frames
  SplitScores overall;
  std::string actions_text;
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
      POSECAST_RETURN_IF_ERROR(RunSplit(set, folds[f], seed + f, o, setup, &s));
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
  actions_text += ActionLine("dissertation-overall", overall);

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
      POSECAST_RETURN_IF_ERROR(RunSplit(set, p.splits[f], o.split_seed + f, o, no_sweep, &s));
    POSECAST_RETURN_IF_ERROR(AddRows(s, &pr));
    actions_text += ActionLine(p.name, s);
    result.protocols.push_back(std::move(pr));
  }
  result.text = FormatChapter3Table(result);
  result.text +=
      o.vish_alpha > 0
          ? "(VISH: the weighted variant, VFH : shape = " + std::to_string(o.vish_alpha) +
                " : 1, scales from each split's training frames)\n"
          : std::string("(VISH: the dissertation's plain concatenation)\n");
  result.text += "Actions (" + std::to_string(setup.actions.size()) + ", from " +
                 (o.chapter3_actions == "clip" ? "the clips" : "the clips' labels") +
                 ") as the test frames see them:\n" + actions_text;
  POSECAST_RETURN_IF_ERROR(WriteChapter3Figures(overall, setup, o, &result));
  const std::string json_path = (fs::path(o.out_dir) / "results.json").string();
  POSECAST_RETURN_IF_ERROR(AtomicFile::WriteAll(json_path, ExperimentJson(result, o)));
  result.files.insert(result.files.begin(), json_path);
  return result;
}

}  // namespace posecast

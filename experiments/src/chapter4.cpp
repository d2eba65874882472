// The chapter-4 experiment of the dissertation (Sec. 4.5) on posecast's synthetic frames: AMM,
// NN-AMM and NND-AMM on the same databases, on non-occluded, occluded and reconstructed VISH.
//
// Protocols (as chapter 3's, chapter3.cpp):
//  - dissertation-trial-T and dissertation-overall: options.trials trials of 5-fold CV over
//    random frames; in each fold's training frames the human-pose database (key poses), the
//    validation frames and the training frames are drawn 20 : 30 : 40 (the dissertation's). The
//    AMM uses the first and the last (its action database); the networks train on the key poses'
//    and the training frames and stop early on the validation frames.
//  - held-out-clips: the same three models, whole clips held out.
// Rows: model "amm", "nn-amm", "nnd-amm", variant "non-occluded" (Table 4.2). Table 4.4 adds
// "occluded" and "reconstructed" rows on trial 1's folds (protocol "occlusion-cuboid": one leaf
// cuboid of the hierarchy emptied per frame, Sec. 4.4.1; reconstruction by the ridge map of
// Eq. (4.3)-(4.4) learned on each fold's training frames, its regulariser chosen on the fold's
// validation frames) and, when real occluders are asked for, on the same frames rendered with
// the scenario's random box occluders (protocol "occlusion-real-F", F the target fraction).
// Figures: Fig. 4.19 (zeta_2 of the three models), 4.20 (key poses against the threshold),
// 4.22 (NND-AMM's error against the threshold, AMM as reference), 4.23 (zeta_2 per threshold)
// and 4.24 (zeta_2 per variant).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "chapter4_parts.h"
#include "posecast/core/atomic_file.h"
#include "posecast/core/rng.h"
#include "posecast/experiments/experiment.h"
#include "posecast/experiments/protocol_runner.h"
#include "posecast/experiments/results.h"

namespace posecast {

namespace {

// the plain VISH and one occluded VISH per leaf cuboid (Sec. 4.4.1)
std::vector<FeatureSpec> Chapter4Features() {
  std::vector<FeatureSpec> specs = {{FeatureKind::kVish, ""}};
  for (int leaf = 0; leaf < kChapter4Leaves; ++leaf)
    specs.push_back({FeatureKind::kVish, "occlude_leaf=" + std::to_string(leaf)});
  return specs;
}

}  // namespace

StatusOr<std::vector<ExtractionJob>> PlanChapter4(const Simulation& simulation,
                                                  const ExperimentOptions& o) {
  std::vector<ExtractionJob> jobs = {
      {"VISH and its occluded-leaf variants", std::nullopt, Chapter4Features()}};
  for (double fraction : o.chapter4_real_fractions) {
    if (!(fraction > 0 && fraction < 1))
      return InvalidArgumentError(
          "chapter4: every real occlusion fraction must be in (0, 1), got " +
          std::to_string(fraction));
    jobs.push_back({"VISH with random box occluders at " + std::to_string(fraction),
                    Chapter4RealOcclusionScenario(simulation.scenario(), fraction),
                    {FeatureSpec{FeatureKind::kVish, ""}}});
  }
  return jobs;
}

StatusOr<ExperimentResult> RunChapter4(Simulation& simulation, const ExperimentOptions& o) {
  namespace fs = std::filesystem;
  POSECAST_RETURN_IF_ERROR(PrepareExperiment(o));
  if (o.trials < 1) return InvalidArgumentError("chapter4: 'trials' must be at least 1");
  if (o.chapter3_actions != "label" && o.chapter3_actions != "clip")
    return InvalidArgumentError("chapter4: 'actions' must be label or clip, got '" +
                                o.chapter3_actions + "'");
  for (double f : o.chapter4_real_fractions)
    if (!(f > 0 && f < 1))
      return InvalidArgumentError(
          "chapter4: every real occlusion fraction must be in (0, 1), got " + std::to_string(f));
  auto log = [&](const std::string& s) {
    if (o.log) o.log(s);
  };
  ExperimentResult result;
  // the plain VISH and one occluded VISH per leaf cuboid (Sec. 4.4.1), extracted once, cached
  const std::vector<FeatureSpec> specs = Chapter4Features();
  POSECAST_ASSIGN_OR_RETURN(
      std::vector<TrainingSet> sets,
      ExtractScenarioFeatures(simulation, specs, o.Extraction(), &result.extraction));
  TrainingSet& clean = sets[0];
  result.frames = static_cast<int>(clean.size());
  if (clean.size() < 40)
    return InvalidArgumentError("chapter4: only " + std::to_string(clean.size()) +
                                " frames selected; need at least 40");
  if (o.chapter3_actions == "clip")
    for (TrainingSet& s : sets)
      for (FrameMetadata& m : s.meta) m.action = m.clip;
  // per frame one leaf at random (probability 1 / N_c), from the split seed
  TrainingSet occluded = clean;
  for (size_t r = 0; r < clean.size(); ++r) {
    const size_t leaf = Rng::Stream(o.split_seed, 0x0CC1, r).UniformInt(kChapter4Leaves);
    occluded.features.row(static_cast<Eigen::Index>(r)) =
        sets[1 + leaf].features.row(static_cast<Eigen::Index>(r));
  }
  Chapter4Setup setup;
  setup.thresholds = Chapter4Thresholds();
  setup.threshold = o.chapter4_threshold;

  // Table 4.2: trials of 5-fold CV, the three models on the non-occluded VISH
  Chapter4Scores overall, trial1;
  for (int t = 0; t < o.trials; ++t) {
    const uint64_t seed = Rng::Stream(o.split_seed, 0xC4, static_cast<uint64_t>(t)).NextU64();
    POSECAST_ASSIGN_OR_RETURN(std::vector<DataSplit> folds,
                              CrossValidationFolds(clean.size(), 5, seed));
    Protocol p{"dissertation-trial-" + std::to_string(t + 1),
               "the dissertation's: random frames, 5-fold CV, trial seed " + std::to_string(seed),
               folds};
    ProtocolResult pr = StartProtocolResult(p);
    Chapter4Scores trial;
    for (size_t f = 0; f < folds.size(); ++f) {
      Chapter4Fold fold{&clean,          nullptr, folds[f], seed + f, t == 0 && o.chapter4_sweep,
                        t == 0 && f == 0};
      POSECAST_RETURN_IF_ERROR(RunChapter4Fold(fold, o, setup, &trial));
    }
    POSECAST_RETURN_IF_ERROR(AddChapter4Rows(trial, "non-occluded", &pr));
    log(pr.name + ": AMM " + std::to_string(pr.rows[0].report.overall.zeta1_m) + " m, NN-AMM " +
        std::to_string(pr.rows[1].report.overall.zeta1_m) + " m, NND-AMM " +
        std::to_string(pr.rows[2].report.overall.zeta1_m) + " m");
    if (t == 0) trial1 = trial;
    AppendChapter4(trial, &overall);
    result.protocols.push_back(std::move(pr));
  }
  ProtocolResult all;
  all.name = "dissertation-overall";
  all.description = "every trial's test frames together";
  all.test_frames = static_cast<int>(overall.models[0].size());
  POSECAST_RETURN_IF_ERROR(AddChapter4Rows(overall, "non-occluded", &all));
  result.protocols.push_back(std::move(all));

  // held-out clips, which the dissertation never ran
  {
    std::vector<std::string> notes;
    ExperimentOptions strict = o;
    strict.cross_validation = false;
    POSECAST_ASSIGN_OR_RETURN(std::vector<Protocol> protocols,
                              StandardProtocols(clean, simulation.scenario(), strict, &notes));
    for (const std::string& n : notes) log(n);
    for (const Protocol& p : protocols) {
      if (p.name != "held-out-clips") continue;
      ProtocolResult pr = StartProtocolResult(p);
      Chapter4Scores s;
      for (size_t f = 0; f < p.splits.size(); ++f) {
        Chapter4Fold fold{&clean, nullptr, p.splits[f], o.split_seed + f, false, false};
        POSECAST_RETURN_IF_ERROR(RunChapter4Fold(fold, o, setup, &s));
      }
      POSECAST_RETURN_IF_ERROR(AddChapter4Rows(s, "non-occluded", &pr));
      result.protocols.push_back(std::move(pr));
    }
  }

  // Table 4.4 on trial 1's folds: non-occluded (from above), occluded, reconstructed
  const uint64_t seed1 = Rng::Stream(o.split_seed, 0xC4, 0).NextU64();
  POSECAST_ASSIGN_OR_RETURN(std::vector<DataSplit> folds1,
                            CrossValidationFolds(clean.size(), 5, seed1));
  std::vector<Chapter4Variant> variants;
  auto run_variants = [&](const std::string& name, const std::string& description,
                          const TrainingSet& occ) -> Status {
    ProtocolResult pr = StartProtocolResult({name, description, folds1});
    POSECAST_RETURN_IF_ERROR(AddChapter4Rows(trial1, "non-occluded", &pr));
    Chapter4Scores occ_scores, rec_scores;
    Chapter4Variant v;
    v.protocol = name;
    for (size_t f = 0; f < folds1.size(); ++f) {
      Chapter4Fold fold{&occ, nullptr, folds1[f], seed1 + f, false, false};
      POSECAST_RETURN_IF_ERROR(RunChapter4Fold(fold, o, setup, &occ_scores));
      Chapter4Fold rec{&occ, &clean, folds1[f], seed1 + f, false, false};
      POSECAST_RETURN_IF_ERROR(RunChapter4Fold(rec, o, setup, &rec_scores));
    }
    POSECAST_RETURN_IF_ERROR(AddChapter4Rows(occ_scores, "occluded", &pr));
    POSECAST_RETURN_IF_ERROR(AddChapter4Rows(rec_scores, "reconstructed", &pr));
    v.lambdas = rec_scores.lambdas;
    v.reconstruction_error = rec_scores.reconstruction_error;
    v.occluded_error = rec_scores.occluded_error;
    v.scores[0] = trial1;
    v.scores[1] = std::move(occ_scores);
    v.scores[2] = std::move(rec_scores);
    variants.push_back(std::move(v));
    log(name + ": done");
    result.protocols.push_back(std::move(pr));
    return Status::Ok();
  };
  POSECAST_RETURN_IF_ERROR(run_variants(
      "occlusion-cuboid",
      "trial 1's folds; one leaf cuboid emptied per frame (Sec. 4.4.1), models trained and "
      "tested on the variant",
      occluded));
  for (double fraction : o.chapter4_real_fractions) {
    POSECAST_ASSIGN_OR_RETURN(TrainingSet real,
                              ExtractWithRealOccluders(simulation, o, fraction, clean, &result));
    char name[64];
    std::snprintf(name, sizeof name, "occlusion-real-%.2f", fraction);
    POSECAST_RETURN_IF_ERROR(run_variants(
        name,
        "trial 1's folds; the same frames rendered with the scenario's random box occluders "
        "(target fraction " +
            std::to_string(fraction) + ")",
        real));
  }

  result.text = FormatChapter4Tables(result, overall, setup, variants);
  POSECAST_RETURN_IF_ERROR(WriteChapter4Figures(overall, trial1, setup, variants, o, &result));
  const std::string json_path = (fs::path(o.out_dir) / "results.json").string();
  POSECAST_RETURN_IF_ERROR(AtomicFile::WriteAll(json_path, ExperimentJson(result, o)));
  result.files.insert(result.files.begin(), json_path);
  return result;
}

}  // namespace posecast

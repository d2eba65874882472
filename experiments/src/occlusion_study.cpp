// The occlusion robustness study (issue 13): how much training on occluded frames helps an
// estimator on occluded test frames, and what it costs on clean ones.
//
// The scenario's clips are split by held-out clips (protocols.h, options.split_seed, planned
// from the sequences' frame lists): whole clips test, another clip of each tested action trains.
// Every set below renders either the training or the test clips of the scenario without its
// own occluders (static, random and its occlusion block), so a set's sequences, and with them
// their noise streams, are those of the clean set of the same clips: two sets of the same
// frames differ only by the occluders placed.
// Training sets, one row per training frame in the same order:
//  - clean: the training clips without occluders;
//  - occluded: the same frames with controlled occlusion (scenarios/occlusion.h), the target
//    drawn per frame uniformly in [0, the largest test level], by the scenario's occluder
//    kinds, tolerance and distances when it has an occlusion block (else box, cylinder, wall,
//    furniture);
//  - mix: the even training rows from clean, the odd ones from occluded.
// Test sets, the test clips' frames in the clean order: one per options.occlusion_levels (the
// target fixed; level 0 is the clean test clips) and one per options.occlusion_parts (the
// occluders aimed at that part group, target options.occlusion_part_level). Each set is a
// Scenario copy with its own text_hash suffix, so its features are cached apart.
// Models: options.occlusion_models on every feature (TrainPoseModel, as `posecast train`), each
// trained once per training set and tested on every test set; with a VISH feature the
// clean-trained models also see the test features reconstructed by the ridge map of Eq.
// (4.3)-(4.4), fitted on the occluded and clean training pairs (row "clean+reconstructed").
// Protocols: "level-F" and "part-NAME-F", each with its OcclusionTestSet; rows carry the
// training set as `variant` and the hidden and visible joints' errors.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "occlusion_parts.h"
#include "posecast/core/atomic_file.h"
#include "posecast/estimators/feature_reconstruction.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/estimators/protocols.h"
#include "posecast/experiments/experiment.h"
#include "posecast/experiments/protocol_runner.h"
#include "posecast/experiments/results.h"
#include "posecast/scenarios/occlusion.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

std::string Fraction(double f) { return OcclusionFractionText(f); }

// a test set: its protocol name, what it aimed at, and its rows per feature in the clean
// test order
struct TestSet {
  std::string name;
  OcclusionTestSet info;
  std::vector<TrainingSet> sets;
};

Status CheckOptions(const ExperimentOptions& o) {
  if (o.occlusion_levels.empty())
    return InvalidArgumentError("occlusion: 'occlusion_levels' is empty; give at least one level");
  for (size_t i = 0; i < o.occlusion_levels.size(); ++i) {
    const double f = o.occlusion_levels[i];
    if (!(f >= 0 && f <= kMaxOcclusionTarget))
      return InvalidArgumentError("occlusion: every occlusion level must be in [0, " +
                                  Fraction(kMaxOcclusionTarget) + "], got " + std::to_string(f));
    for (size_t j = 0; j < i; ++j)
      if (Fraction(o.occlusion_levels[j]) == Fraction(f))
        return InvalidArgumentError("occlusion: the occlusion level " + Fraction(f) +
                                    " is given twice");
  }
  if (!o.occlusion_parts.empty() &&
      !(o.occlusion_part_level > 0 && o.occlusion_part_level <= kMaxOcclusionTarget))
    return InvalidArgumentError("occlusion: 'occlusion_part_level' must be in (0, " +
                                Fraction(kMaxOcclusionTarget) + "], got " +
                                std::to_string(o.occlusion_part_level));
  for (const std::string& p : o.occlusion_parts) {
    StatusOr<std::vector<uint8_t>> parts = ExpandOcclusionParts({p});
    if (!parts.ok()) return parts.status().WithContext("occlusion: 'occlusion_parts'");
  }
  if (o.occlusion_models.empty())
    return InvalidArgumentError("occlusion: 'occlusion_models' is empty");
  std::set<std::string> seen;
  for (const std::string& m : o.occlusion_models) {
    if (m != "knn" && m != "svm" && m != "amm" && m != "nn-amm" && m != "nnd-amm")
      return InvalidArgumentError("occlusion: model '" + m +
                                  "' is not one of knn, svm, amm, nn-amm, nnd-amm");
    if (!seen.insert(m).second)
      return InvalidArgumentError("occlusion: model '" + m + "' is given twice");
  }
  return Status::Ok();
}

// `variant`'s rows in the order of `reference`'s (sequence, frame) pairs
StatusOr<TrainingSet> Aligned(const TrainingSet& variant, const TrainingSet& reference,
                              const std::string& name) {
  std::map<std::pair<std::string, int>, int> at;
  for (size_t r = 0; r < variant.size(); ++r)
    at[{variant.meta[r].sequence, variant.meta[r].frame}] = static_cast<int>(r);
  std::vector<int> rows;
  for (const FrameMetadata& m : reference.meta) {
    auto it = at.find({m.sequence, m.frame});
    if (it == at.end())
      return InternalError("occlusion: " + name + " has no frame " + std::to_string(m.frame) +
                           " of sequence '" + m.sequence + "'");
    rows.push_back(it->second);
  }
  return SelectRows(variant, rows);
}

// the clips of `base` named in `clips`, with `occlusion` (none: clean), rendered and extracted
// (cached under the scenario's text hash plus the variant's description)
StatusOr<std::vector<TrainingSet>> ExtractVariant(const Scenario& base, uint64_t seed,
                                                  const std::set<std::string>& clips,
                                                  const std::optional<ScenarioOcclusion>& occlusion,
                                                  const std::string& name,
                                                  const ExperimentOptions& o,
                                                  ExperimentResult* result) {
  const Clock::time_point t0 = Clock::now();
  const Scenario s = StudyVariantScenario(base, clips, occlusion);
  SimulationOptions so;
  so.seed = seed;
  so.threads = o.threads;
  StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(s, so);
  if (!sim.ok()) return sim.status().WithContext("occlusion: " + name);
  ExtractionReport report;
  StatusOr<std::vector<TrainingSet>> sets =
      ExtractScenarioFeatures(**sim, o.features, o.Extraction(), &report);
  if (!sets.ok()) return sets.status().WithContext("occlusion: " + name);
  result->extraction.notes.insert(result->extraction.notes.end(), report.notes.begin(),
                                  report.notes.end());
  if (result->extraction.cache_files.empty()) {
    result->extraction.from_cache = report.from_cache;
    result->extraction.cache_files = report.cache_files;
  }
  result->extraction.frames += report.frames;
  result->extraction.frames_rendered += report.frames_rendered;
  for (const std::string& n : report.notes)
    if (o.log) o.log(n);
  if (o.log)
    o.log(name + ": " + std::to_string(report.frames) + " frames, " +
          std::to_string(report.frames_rendered) + " rendered, in " + std::to_string(Seconds(t0)) +
          " s");
  return sets;
}

OcclusionTestSet Measure(const TrainingSet& set, double target, const std::string& parts,
                         double tolerance) {
  OcclusionTestSet t;
  t.target = target;
  t.parts = parts;
  t.tolerance = tolerance;
  t.measured_min = 1;
  double sum = 0;
  for (const FrameMetadata& m : set.meta) {
    const double f = std::isfinite(m.occluded_fraction) ? m.occluded_fraction : 0;
    sum += f;
    t.measured_min = std::min(t.measured_min, f);
    t.measured_max = std::max(t.measured_max, f);
    t.within_tolerance += std::abs(f - target) <= tolerance + 1e-9;
  }
  t.measured_mean = set.size() > 0 ? sum / static_cast<double>(set.size()) : 0;
  if (set.size() == 0) t.measured_min = 0;
  return t;
}

StatusOr<ModelSpec> StudySpec(const FeatureSpec& feature, const std::string& model,
                              const ExperimentOptions& o) {
  ModelSpec spec;
  spec.feature = feature;
  spec.k = o.k;
  spec.vish_alpha = o.vish_alpha;
  if (model == "knn") {
    spec.kind = ModelKind::kKnn;
  } else if (model == "svm") {
    spec.kind = ModelKind::kSvm;
  } else if (model == "amm") {
    spec.kind = ModelKind::kAmm;
    spec.amm.seed = o.split_seed;
    spec.amm.bagging.seed = o.split_seed;
    spec.amm.bagging.cart.features_per_split = o.amm_features_per_split;
    spec.amm.z = o.amm_z;
    spec.amm.threads = o.threads;
  } else if (model == "nn-amm" || model == "nnd-amm") {
    spec.kind = ModelKind::kNeural;
    spec.amm.seed = o.split_seed;
    spec.nn.kind = model == "nn-amm" ? NnAmmKind::kNnAmm : NnAmmKind::kNndAmm;
    spec.nn.threshold = o.chapter4_threshold;
    spec.nn.input_components = o.nn_components;
    spec.nn.seed = o.split_seed;
    spec.nn.threads = o.threads;
  } else {
    return InvalidArgumentError("occlusion: unknown model '" + model + "'");
  }
  return spec;
}

HiddenVisibleErrors Visibility(const TrainingSet& test, const std::vector<Pose15>& estimates) {
  HiddenVisibleErrors v;
  std::array<double, kJointCount> hidden{}, visible{};
  double hidden_sum = 0, visible_sum = 0;
  for (size_t q = 0; q < test.size(); ++q)
    for (int j = 0; j < kJointCount; ++j) {
      const double e = (test.poses[q][j] - estimates[q][j]).norm();
      const uint8_t how = test.meta[q].joint_occlusion[j];
      if (how == static_cast<uint8_t>(1)) {
        hidden[j] += e;
        ++v.hidden_frames[j];
        hidden_sum += e;
        ++v.hidden_joints;
      } else if (how == static_cast<uint8_t>(0)) {
        visible[j] += e;
        ++v.visible_frames[j];
        visible_sum += e;
        ++v.visible_joints;
      }
    }
  for (int j = 0; j < kJointCount; ++j) {
    v.hidden_m[j] = v.hidden_frames[j] > 0 ? hidden[j] / v.hidden_frames[j] : std::nan("");
    v.visible_m[j] = v.visible_frames[j] > 0 ? visible[j] / v.visible_frames[j] : std::nan("");
  }
  if (v.hidden_joints > 0) v.hidden_mean_m = hidden_sum / static_cast<double>(v.hidden_joints);
  if (v.visible_joints > 0) v.visible_mean_m = visible_sum / static_cast<double>(v.visible_joints);
  return v;
}

StatusOr<ExperimentRow> EvaluatedRow(const std::string& feature, const std::string& model, int k,
                                     const std::string& training, const TrainingSet& test,
                                     const std::vector<Pose15>& estimates) {
  const std::vector<ScoredFrame> frames = ScoredRows(test, estimates);
  ExperimentRow row;
  row.feature = feature;
  row.model = model;
  row.k = model == "knn" ? k : 0;
  row.variant = training;
  POSECAST_ASSIGN_OR_RETURN(row.report, EvaluatePoses(frames));
  row.visibility = Visibility(test, estimates);
  return row;
}

// mean over rows of |a - b|^2 / |b|^2
double RelativeError(const FeatureMatrix& a, const FeatureMatrix& b) {
  double sum = 0;
  for (Eigen::Index r = 0; r < a.rows(); ++r)
    sum += (a.row(r) - b.row(r)).cast<double>().squaredNorm() /
           std::max(1e-30, b.row(r).cast<double>().squaredNorm());
  return a.rows() > 0 ? sum / static_cast<double>(a.rows()) : 0;
}

std::string ClipList(const std::set<std::string>& clips) {
  std::string s;
  for (const std::string& c : clips) s += (s.empty() ? "" : ", ") + c;
  return s;
}

}  // namespace

StatusOr<std::vector<ExtractionJob>> PlanOcclusionStudy(const Simulation& simulation,
                                                        const ExperimentOptions& o) {
  POSECAST_RETURN_IF_ERROR(CheckOptions(o));
  const Scenario base = StudyBaseScenario(simulation.scenario());
  const ScenarioOcclusion occlusion = StudyOcclusionTemplate(simulation.scenario());
  POSECAST_ASSIGN_OR_RETURN(const StudyClips clips, PlanStudyClips(simulation, o));
  // the sets RunOcclusionStudy extracts, in its order
  std::vector<ExtractionJob> jobs;
  auto add = [&](const std::string& name, const std::set<std::string>& c,
                 const std::optional<ScenarioOcclusion>& occ) {
    jobs.push_back({name, StudyVariantScenario(base, c, occ), o.features});
  };
  add("clean training set", clips.train, std::nullopt);
  add("clean test set", clips.test, std::nullopt);
  add("occluded training set", clips.train, StudyTrainingOcclusion(occlusion, o));
  for (double level : o.occlusion_levels) {
    if (level == 0) continue;  // the clean test set
    POSECAST_ASSIGN_OR_RETURN(const ScenarioOcclusion occ,
                              StudyTestOcclusion(occlusion, level, ""));
    add("test set level-" + Fraction(level), clips.test, occ);
  }
  for (const std::string& p : o.occlusion_parts) {
    POSECAST_ASSIGN_OR_RETURN(const ScenarioOcclusion occ,
                              StudyTestOcclusion(occlusion, o.occlusion_part_level, p));
    add("test set part-" + p + "-" + Fraction(o.occlusion_part_level), clips.test, occ);
  }
  return jobs;
}

StatusOr<ExperimentResult> RunOcclusionStudy(Simulation& simulation, const ExperimentOptions& o) {
  POSECAST_RETURN_IF_ERROR(PrepareExperiment(o));
  POSECAST_RETURN_IF_ERROR(CheckOptions(o));
  auto log = [&](const std::string& s) {
    if (o.log) o.log(s);
  };
  std::vector<std::string> notes;
  auto note = [&](const std::string& s) {
    notes.push_back(s);
    log(s);
  };
  ExperimentResult result;
  const Scenario base = StudyBaseScenario(simulation.scenario());
  const bool had_occluders = base.text_hash != simulation.scenario().text_hash;
  const ScenarioOcclusion occlusion = StudyOcclusionTemplate(simulation.scenario());
  Clock::time_point t0 = Clock::now();

  // the split, planned from the sequences' frame lists without rendering
  if (had_occluders) note("the scenario's occluders and occlusion block are left out of every set");
  POSECAST_ASSIGN_OR_RETURN(const StudyClips clips, PlanStudyClips(simulation, o));
  result.frames = clips.frames;
  const std::set<std::string>& train_clips = clips.train;
  const std::set<std::string>& test_clips = clips.test;
  note("held-out clips: train " + ClipList(train_clips) + " (" +
       std::to_string(clips.train_frames) + " frames), test " + ClipList(test_clips) + " (" +
       std::to_string(clips.test_frames) + " frames)");
  // the clean sets: the training and the test clips without occluders; every other set renders
  // the same clips, so its sequences and their noise streams are the clean set's
  const size_t nf = o.features.size();
  POSECAST_ASSIGN_OR_RETURN(std::vector<TrainingSet> clean_train,
                            ExtractVariant(base, simulation.seed(), train_clips, std::nullopt,
                                           "clean training set", o, &result));
  POSECAST_ASSIGN_OR_RETURN(std::vector<TrainingSet> clean_test,
                            ExtractVariant(base, simulation.seed(), test_clips, std::nullopt,
                                           "test set level-0.00 (clean)", o, &result));

  {
    // the reference a model has to beat: the training frames' mean pose for every test frame
    std::vector<int> all(clean_train[0].size());
    for (size_t r = 0; r < all.size(); ++r) all[r] = static_cast<int>(r);
    const Pose15 mean = MeanPose(clean_train[0].poses, all);
    POSECAST_ASSIGN_OR_RETURN(const ExperimentRow ref,
                              EvaluatedRow("", "mean-pose", 0, "clean", clean_test[0],
                                           std::vector<Pose15>(clean_test[0].size(), mean)));
    char line[160];
    std::snprintf(line, sizeof line,
                  "reference: the training frames' mean pose given for every test frame has "
                  "zeta_1 %.4f m (std %.4f), at every level",
                  ref.report.overall.zeta1_m, ref.report.overall.zeta1_std_m);
    note(line);
  }

  // the occluded and the mixed training sets
  const ScenarioOcclusion train_occ = StudyTrainingOcclusion(occlusion, o);
  std::string kinds;
  for (OccluderKind k : train_occ.kinds)
    kinds += (kinds.empty() ? "" : ", ") + std::string(OccluderKindName(k));
  POSECAST_ASSIGN_OR_RETURN(std::vector<TrainingSet> occ_raw,
                            ExtractVariant(base, simulation.seed(), train_clips, train_occ,
                                           "occluded training set", o, &result));
  std::vector<TrainingSet> occluded(nf), mix(nf);
  for (size_t s = 0; s < nf; ++s) {
    POSECAST_ASSIGN_OR_RETURN(occluded[s],
                              Aligned(occ_raw[s], clean_train[s], "the occluded training set"));
    mix[s] = clean_train[s];
    for (size_t r = 1; r < mix[s].size(); r += 2) {
      mix[s].features.row(static_cast<Eigen::Index>(r)) =
          occluded[s].features.row(static_cast<Eigen::Index>(r));
      mix[s].meta[r] = occluded[s].meta[r];
    }
  }
  occ_raw.clear();
  {
    const OcclusionTestSet m = Measure(occluded[0], 0, "", 1);
    note("occluded training set: target uniform in [0, " + Fraction(train_occ.target.high) +
         "] per frame, occluders " + kinds + "; measured occluded fraction mean " +
         Fraction(m.measured_mean) + ", range " + Fraction(m.measured_min) + " - " +
         Fraction(m.measured_max) + "; mix: even training rows clean, odd ones occluded");
  }

  // the test sets, in the clean test order
  std::vector<TestSet> tests;
  auto add_test = [&](double target, const std::string& parts) -> Status {
    TestSet t;
    t.name = parts.empty() ? "level-" + Fraction(target) : "part-" + parts + "-" + Fraction(target);
    if (target == 0 && parts.empty()) {
      t.sets = clean_test;  // the clean frames of the test clips
    } else {
      POSECAST_ASSIGN_OR_RETURN(const ScenarioOcclusion occ,
                                StudyTestOcclusion(occlusion, target, parts));
      POSECAST_ASSIGN_OR_RETURN(std::vector<TrainingSet> raw,
                                ExtractVariant(base, simulation.seed(), test_clips, occ,
                                               "test set " + t.name, o, &result));
      t.sets.resize(nf);
      for (size_t s = 0; s < nf; ++s) {
        POSECAST_ASSIGN_OR_RETURN(t.sets[s], Aligned(raw[s], clean_test[s], "test set " + t.name));
      }
    }
    t.info = Measure(t.sets[0], target, parts, occlusion.tolerance);
    tests.push_back(std::move(t));
    return Status::Ok();
  };
  std::vector<double> levels = o.occlusion_levels;
  std::sort(levels.begin(), levels.end());
  for (double l : levels) POSECAST_RETURN_IF_ERROR(add_test(l, ""));
  for (const std::string& p : o.occlusion_parts)
    POSECAST_RETURN_IF_ERROR(add_test(o.occlusion_part_level, p));
  for (const TestSet& t : tests) {
    ProtocolResult pr;
    pr.name = t.name;
    pr.description = "held-out clips (" + ClipList(test_clips) + ") at target occluded fraction " +
                     Fraction(t.info.target) +
                     (t.info.parts.empty() ? "" : ", occluders aimed at " + t.info.parts) +
                     "; models trained on the other clips, clean, occluded or mixed";
    pr.train_frames = static_cast<int>(clean_train[0].size());
    pr.test_frames = static_cast<int>(t.sets[0].size());
    pr.occlusion = t.info;
    result.protocols.push_back(std::move(pr));
  }

  // every feature x training set x model, each model trained once and tested on every test set
  std::vector<std::string> models;
  for (const std::string& m : o.occlusion_models)
    if (m != "svm" || o.svm) models.push_back(m);
  SvmOptions svm;
  svm.kmeans.threads = o.threads;
  for (size_t s = 0; s < nf; ++s) {
    const std::string label = o.FeatureLabel(s);
    // Eq. (4.3)-(4.4): W fitted on three quarters of the training pairs, its regulariser chosen
    // on the other quarter, then applied to every test set's features
    std::vector<TrainingSet> reconstructed;
    if (o.occlusion_reconstruction && o.features[s].kind == FeatureKind::kVish) {
      t0 = Clock::now();
      std::vector<int> fit, val;
      for (size_t r = 0; r < clean_train[s].size(); ++r)
        (r % 4 == 3 ? val : fit).push_back(static_cast<int>(r));
      POSECAST_ASSIGN_OR_RETURN(
          const LinearReconstruction rec,
          LinearReconstruction::Fit(
              SelectRows(occluded[s], fit).features, SelectRows(clean_train[s], fit).features,
              SelectRows(occluded[s], val).features, SelectRows(clean_train[s], val).features,
              LinearReconstruction::DefaultLambdas(), o.threads));
      std::string errors;
      for (const TestSet& t : tests) {
        TrainingSet r = t.sets[s];
        POSECAST_ASSIGN_OR_RETURN(r.features, rec.Reconstruct(t.sets[s].features));
        if (t.info.parts.empty() && t.info.target > 0) {
          char e[96];
          std::snprintf(e, sizeof e, "%s%.2f: %.3f -> %.3f", errors.empty() ? "" : ", ",
                        t.info.target, RelativeError(t.sets[s].features, clean_test[s].features),
                        RelativeError(r.features, clean_test[s].features));
          errors += e;
        }
        reconstructed.push_back(std::move(r));
      }
      char line[160];
      std::snprintf(line, sizeof line,
                    "%s reconstruction (Eq. 4.3-4.4): relative lambda %g; test feature error "
                    "|x - x_n|^2 / |x_n|^2, occluded -> reconstructed, at ",
                    label.c_str(), rec.lambda());
      note(line + errors);
      log(label + " reconstruction fitted and applied in " + std::to_string(Seconds(t0)) + " s");
    }
    const std::vector<TrainingSet>* trainings[3] = {&clean_train, &occluded, &mix};
    for (int t = 0; t < 3; ++t)
      for (const std::string& m : models) {
        POSECAST_ASSIGN_OR_RETURN(const ModelSpec spec, StudySpec(o.features[s], m, o));
        t0 = Clock::now();
        StatusOr<PoseModel> model = TrainPoseModel((*trainings[t])[s], spec, o.features[s], svm);
        if (!model.ok())
          return model.status().WithContext("occlusion: " + label + " " + m + " on the " +
                                            kOcclusionTrainings[t] + " training set");
        const double train_s = Seconds(t0);
        t0 = Clock::now();
        for (size_t k = 0; k < tests.size(); ++k) {
          const TrainingSet& test = tests[k].sets[s];
          POSECAST_ASSIGN_OR_RETURN(std::vector<Pose15> est,
                                    model->Estimate(test.features, o.threads));
          POSECAST_ASSIGN_OR_RETURN(ExperimentRow row,
                                    EvaluatedRow(label, m, o.k, kOcclusionTrainings[t], test, est));
          result.protocols[k].rows.push_back(std::move(row));
          if (t == 0 && !reconstructed.empty()) {
            POSECAST_ASSIGN_OR_RETURN(est, model->Estimate(reconstructed[k].features, o.threads));
            POSECAST_ASSIGN_OR_RETURN(
                ExperimentRow rec, EvaluatedRow(label, m, o.k, kOcclusionReconstructed, test, est));
            result.protocols[k].rows.push_back(std::move(rec));
          }
        }
        char line[200];
        std::snprintf(line, sizeof line,
                      "%s %s on the %s training set: trained in %.1f s, %zu test sets in %.1f s",
                      label.c_str(), m.c_str(), kOcclusionTrainings[t], train_s, tests.size(),
                      Seconds(t0));
        log(line);
      }
  }

  result.text = FormatOcclusionTables(result, notes);
  POSECAST_RETURN_IF_ERROR(WriteOcclusionFigures(o, &result));
  const std::string json_path = (fs::path(o.out_dir) / "results.json").string();
  POSECAST_RETURN_IF_ERROR(AtomicFile::WriteAll(json_path, ExperimentJson(result, o)));
  result.files.insert(result.files.begin(), json_path);
  return result;
}

}  // namespace posecast

// The VISH investigation (`posecast evaluate --experiment vish`): why VISH k-NN has a heavy
// tail on posecast's frames, measured, and the weighted variant beside the plain concatenation.
//
// On one random 80/20 frame split (options.split_seed) with k-NN at options.k:
//  1. the tail: frames whose error is above the 90th percentile, by action and by sequence;
//  2. what the nearest neighbour's distance is made of: the share of each block (per node, VFH
//     and shape) for every test frame and for the tail, and the share that comes from shape
//     pixels occupied in one frame and empty in the other (the silhouette);
//  3. how stable the hierarchy's cuboids are as the body moves: between consecutive frames of
//     a sequence, each node's feature change per metre of joint motion (median, and the share
//     of "jumps" above 5x the node's median). A node whose cuboid is re-cut by a moving arm
//     jumps where the root, which holds every point, does not;
//  4. the variants: plain and relative shape windows (VishParams::shape_relative), each as
//     concatenated and with the blocks scaled (feature_blocks.h) for VFH : shape group weights
//     alpha : 1, alpha chosen on a validation fifth of the training frames. The variant with
//     the best validation error is named; the test errors of all are reported.
// Rows in results.json: protocol "random-80-20", feature = the variant's label, model "knn".
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "posecast/core/atomic_file.h"
#include "posecast/estimators/feature_blocks.h"
#include "posecast/estimators/knn.h"
#include "posecast/estimators/pose_model.h"
#include "posecast/estimators/protocols.h"
#include "posecast/experiments/experiment.h"
#include "posecast/experiments/protocol_runner.h"
#include "posecast/experiments/results.h"

namespace posecast {
namespace {

// `text` padded with spaces to `width` characters
std::string Pad(const std::string& text, size_t width) {
  return text.size() >= width ? text + " " : text + std::string(width - text.size(), ' ');
}

std::string Format(const char* fmt, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

// k-NN of the `test` rows against the `train` rows of `set`: per test frame its scored frame
// and its neighbours (nearest first) as indices into `train`
struct KnnRun {
  std::vector<ScoredFrame> scored;
  std::vector<std::vector<Neighbour>> neighbours;
  PoseErrorReport report;
};

StatusOr<KnnRun> RunKnn(const TrainingSet& set, const std::vector<int>& train,
                        const std::vector<int>& test, int k, int threads) {
  const TrainingSet tr = SelectRows(set, train), te = SelectRows(set, test);
  POSECAST_ASSIGN_OR_RETURN(KnnPoseEstimator knn,
                            KnnPoseEstimator::Train(tr.features, tr.poses, k));
  KnnSearchOptions ko;
  ko.threads = threads;
  KnnRun run;
  // one search: the estimate is its neighbours' mean pose, as KnnPoseEstimator::Estimate's
  POSECAST_ASSIGN_OR_RETURN(run.neighbours, knn.Neighbours(te.features, ko));
  run.scored.resize(test.size());
  std::vector<int> idx;
  for (size_t i = 0; i < test.size(); ++i) {
    idx.clear();
    for (const Neighbour& nb : run.neighbours[i]) idx.push_back(nb.index);
    run.scored[i].sequence = te.meta[i].sequence;
    run.scored[i].frame = te.meta[i].frame;
    run.scored[i].truth = te.poses[i];
    run.scored[i].estimate = MeanPose(tr.poses, idx);
  }
  POSECAST_ASSIGN_OR_RETURN(run.report, EvaluatePoses(run.scored));
  return run;
}

// the set with its blocks scaled from the `fit` rows' pair distances, VFH : shape = alpha : 1
StatusOr<TrainingSet> Scaled(const TrainingSet& set, const std::vector<int>& fit, double alpha,
                             uint64_t seed) {
  POSECAST_ASSIGN_OR_RETURN(Eigen::VectorXf columns,
                            VishColumnScales(SelectRows(set, fit).features, "", alpha, seed));
  return ScaleColumns(set, columns);
}

struct Variant {
  std::string label;
  double alpha = 0;  // 0 = concatenated as extracted
  double validation = 0, test = 0;
};

// the tail, block shares and split stability of the plain features, as text
StatusOr<std::string> Investigate(const TrainingSet& set, const DataSplit& split, const KnnRun& run,
                                  const std::vector<FeatureBlock>& blocks,
                                  const ExperimentOptions& o) {
  std::string out;
  const std::vector<ScoredFrame>& scored = run.scored;
  std::vector<double> err(scored.size());
  for (size_t i = 0; i < scored.size(); ++i)
    err[i] = MeanJointDistance(scored[i].truth, scored[i].estimate);
  std::vector<double> sorted = err;
  std::sort(sorted.begin(), sorted.end());
  const double p90 = sorted[sorted.size() * 9 / 10], median = sorted[sorted.size() / 2];
  double mean = 0, tail_sum = 0;
  int tail = 0;
  for (double e : err) {
    mean += e;
    if (e > p90) tail_sum += e, ++tail;
  }
  out += "1. The tail: " + std::to_string(scored.size()) +
         " test frames, k = " + std::to_string(o.k) +
         Format(
             ": mean %.4f m, median %.4f m, 90th percentile %.4f m; the tail (above it) holds "
             "%.1f %% of the summed error\n",
             mean / err.size(), median, p90, 100 * tail_sum / mean);
  struct Group {
    int frames = 0, tail = 0;
    double sum = 0;
  };
  std::map<std::string, Group> by_action, by_sequence;
  for (size_t i = 0; i < scored.size(); ++i) {
    const FrameMetadata& m = set.meta[split.test[i]];
    for (Group* g : {&by_action[m.action], &by_sequence[m.sequence]}) {
      ++g->frames;
      g->sum += err[i];
      g->tail += err[i] > p90;
    }
  }
  out += "   by action: frames, mean error, share of the tail frames\n";
  for (const auto& [name, g] : by_action)
    out += "     " + Pad(name, 14) +
           Format("%6.0f  %.4f m  %5.1f %%\n", g.frames, g.sum / g.frames,
                  100.0 * g.tail / std::max(1, tail));
  std::vector<std::pair<double, std::string>> worst;
  for (const auto& [name, g] : by_sequence) worst.push_back({g.sum / g.frames, name});
  std::sort(worst.rbegin(), worst.rend());
  out += "   the five worst sequences: mean error, share of the tail frames\n";
  for (size_t i = 0; i < std::min<size_t>(5, worst.size()); ++i) {
    const Group& g = by_sequence[worst[i].second];
    out += "     " + worst[i].second +
           Format("  %.4f m  %5.1f %%\n", worst[i].first, 100.0 * g.tail / std::max(1, tail));
  }

  // 2. the nearest neighbour's distance by block
  const FeatureMatrix train = SelectRows(set, split.train).features;
  const FeatureMatrix test = SelectRows(set, split.test).features;
  const auto& nn = run.neighbours;  // nearest first
  const Eigen::Index nb = static_cast<Eigen::Index>(blocks.size());
  Eigen::VectorXd share_all = Eigen::VectorXd::Zero(nb), share_tail = Eigen::VectorXd::Zero(nb);
  double silhouette_all = 0, silhouette_tail = 0;
  for (size_t q = 0; q < split.test.size(); ++q) {
    const Eigen::Index r = nn[q][0].index;
    const Eigen::VectorXd d =
        BlockDistancesSq(test, static_cast<Eigen::Index>(q), train, r, blocks);
    const double total = std::max(1e-30, d.sum());
    double sil = 0;
    for (const FeatureBlock& b : blocks) {
      if (b.group != 1) continue;
      for (int c = b.offset; c < b.offset + b.length; ++c) {
        const float x = test(static_cast<Eigen::Index>(q), c), y = train(r, c);
        if ((x == 0.f) != (y == 0.f)) sil += double(x - y) * (x - y);
      }
    }
    share_all += d / total;
    silhouette_all += sil / total;
    if (err[q] > p90) share_tail += d / total, silhouette_tail += sil / total;
  }
  share_all /= static_cast<double>(split.test.size());
  share_tail /= std::max(1, tail);
  out +=
      "2. The nearest neighbour's squared distance by block (mean share over the test frames; "
      "in brackets over the tail)\n";
  double vfh_all = 0, vfh_tail = 0;
  for (Eigen::Index b = 0; b < nb; ++b) {
    out += "     " + Pad(blocks[b].name, 14) +
           Format("%5.1f %% (%5.1f %%)\n", 100 * share_all(b), 100 * share_tail(b));
    if (blocks[b].group == 0) vfh_all += share_all(b), vfh_tail += share_tail(b);
  }
  out +=
      Format(
          "   VFH blocks together %.1f %% (%.1f %%), shape blocks %.1f %% (%.1f %%); of it, "
          "shape pixels empty in one frame only:",
          100 * vfh_all, 100 * vfh_tail, 100 * (1 - vfh_all), 100 * (1 - vfh_tail)) +
      Format(" %.1f %% (%.1f %%) of the whole distance\n", 100 * silhouette_all / split.test.size(),
             100 * silhouette_tail / std::max(1, tail));

  // 3. split stability between consecutive frames of a sequence
  std::vector<int> order(set.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (set.meta[a].sequence != set.meta[b].sequence)
      return set.meta[a].sequence < set.meta[b].sequence;
    return set.meta[a].frame < set.meta[b].frame;
  });
  const int nodes = static_cast<int>(blocks.size() / 2);
  std::vector<std::vector<double>> ratio(nodes);
  for (size_t i = 1; i < order.size(); ++i) {
    const int a = order[i - 1], b = order[i];
    if (set.meta[a].sequence != set.meta[b].sequence) continue;
    const double motion = MeanJointDistance(set.poses[a], set.poses[b]);
    if (motion < 1e-4) continue;
    const Eigen::VectorXd d = BlockDistancesSq(set.features, a, set.features, b, blocks);
    for (int n = 0; n < nodes; ++n) {
      // the node's whole block (VFH and shape as extracted, as the distance sees them)
      ratio[n].push_back(std::sqrt(d(2 * n) + d(2 * n + 1)) / motion);
    }
  }
  out +=
      "3. Feature change per metre of mean joint motion between consecutive frames, per node: "
      "median, and the share of jumps (> 5x the node's median)\n";
  for (int n = 0; n < nodes && !ratio[n].empty(); ++n) {
    std::vector<double> r = ratio[n];
    std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
    const double med = r[r.size() / 2];
    const long jumps =
        std::count_if(ratio[n].begin(), ratio[n].end(), [&](double x) { return x > 5 * med; });
    out += Format("     node %.0f  %10.1f  %5.2f %% of %.0f pairs\n", n, med,
                  100.0 * jumps / ratio[n].size(), static_cast<double>(ratio[n].size()));
  }
  return out;
}

// the plain VISH and its relative-shape variant
std::vector<FeatureSpec> VishAnalysisFeatures() {
  return {{FeatureKind::kVish, ""}, {FeatureKind::kVish, "shape_relative=1"}};
}

}  // namespace

StatusOr<std::vector<ExtractionJob>> PlanVishAnalysis(const Simulation&, const ExperimentOptions&) {
  return std::vector<ExtractionJob>{{"VISH variants", std::nullopt, VishAnalysisFeatures()}};
}

StatusOr<ExperimentResult> RunVishAnalysis(Simulation& simulation, const ExperimentOptions& o) {
  namespace fs = std::filesystem;
  POSECAST_RETURN_IF_ERROR(PrepareExperiment(o));
  ExperimentResult result;
  const std::vector<FeatureSpec> specs = VishAnalysisFeatures();
  POSECAST_ASSIGN_OR_RETURN(
      std::vector<TrainingSet> sets,
      ExtractScenarioFeatures(simulation, specs, o.Extraction(), &result.extraction));
  const TrainingSet& plain = sets[0];
  result.frames = static_cast<int>(plain.size());
  if (plain.size() < 50)
    return InvalidArgumentError("vish: only " + std::to_string(plain.size()) +
                                " frames selected; need at least 50");
  POSECAST_ASSIGN_OR_RETURN(DataSplit split, RandomFrameSplit(plain.size(), 0.8, o.split_seed));
  // the validation fifth of the training frames, for alpha and the variant
  POSECAST_ASSIGN_OR_RETURN(DataSplit inner,
                            RandomFrameSplit(split.train.size(), 0.8, o.split_seed + 1));
  DataSplit validation;
  for (int i : inner.train) validation.train.push_back(split.train[i]);
  for (int i : inner.test) validation.test.push_back(split.train[i]);
  POSECAST_ASSIGN_OR_RETURN(std::vector<FeatureBlock> blocks, VishBlocks(plain.dimension()));

  std::string text = "VISH investigation on " + std::to_string(plain.size()) +
                     " frames, one random 80/20 split (seed " + std::to_string(o.split_seed) +
                     "), k-NN k = " + std::to_string(o.k) + "\n";
  // the plain VISH's test run serves the investigation and its own row
  POSECAST_ASSIGN_OR_RETURN(KnnRun plain_test,
                            RunKnn(plain, split.train, split.test, o.k, o.threads));
  POSECAST_ASSIGN_OR_RETURN(std::string investigation,
                            Investigate(plain, split, plain_test, blocks, o));
  text += investigation;

  // 4. the variants
  std::vector<Variant> variants;
  const double alphas[] = {0.25, 0.5, 1, 2, 4};
  Protocol protocol{"random-80-20", "random 80/20 frame split", {split}};
  ProtocolResult pr = StartProtocolResult(protocol);
  const auto add_row = [&](const Variant& v, PoseErrorReport report) {
    ExperimentRow row;
    row.feature = v.label;
    row.model = "knn";
    row.k = o.k;
    row.report = std::move(report);
    pr.rows.push_back(std::move(row));
  };
  for (size_t s = 0; s < sets.size(); ++s) {
    const TrainingSet& set = sets[s];
    const std::string name = s == 0 ? "VISH" : "VISH-relative";
    Variant v{name, 0};
    POSECAST_ASSIGN_OR_RETURN(KnnRun val,
                              RunKnn(set, validation.train, validation.test, o.k, o.threads));
    v.validation = val.report.overall.zeta1_m;
    KnnRun test_run;
    if (s == 0) {
      test_run = std::move(plain_test);
    } else {
      POSECAST_ASSIGN_OR_RETURN(test_run, RunKnn(set, split.train, split.test, o.k, o.threads));
    }
    v.test = test_run.report.overall.zeta1_m;
    variants.push_back(v);
    add_row(v, std::move(test_run.report));
    // alpha on validation: scales from the validation's training rows only
    Variant best{name + "-blocks", 0, 1e30, 0};
    for (double a : alphas) {
      POSECAST_ASSIGN_OR_RETURN(TrainingSet f, Scaled(set, validation.train, a, o.split_seed));
      POSECAST_ASSIGN_OR_RETURN(KnnRun r,
                                RunKnn(f, validation.train, validation.test, o.k, o.threads));
      const double z = r.report.overall.zeta1_m;
      text += "   " + name + Format(" blocks, alpha %.2f: validation zeta_1 %.4f m\n", a, z);
      if (z < best.validation) best.validation = z, best.alpha = a;
    }
    POSECAST_ASSIGN_OR_RETURN(TrainingSet f, Scaled(set, split.train, best.alpha, o.split_seed));
    POSECAST_ASSIGN_OR_RETURN(KnnRun r, RunKnn(f, split.train, split.test, o.k, o.threads));
    best.test = r.report.overall.zeta1_m;
    best.label += Format("-a%g", best.alpha);
    variants.push_back(best);
    add_row(best, std::move(r.report));
  }
  result.protocols.push_back(std::move(pr));
  size_t chosen = 0;
  for (size_t i = 1; i < variants.size(); ++i)
    if (variants[i].validation < variants[chosen].validation) chosen = i;
  text +=
      "4. The variants (k-NN zeta_1; alpha = the VFH : shape group weight, chosen on "
      "validation)\n";
  for (const Variant& v : variants)
    text += "     " + Pad(v.label, 24) +
            Format("validation %.4f m  test %.4f m (%+.1f %% against VISH)\n", v.validation, v.test,
                   100 * (v.test / variants[0].test - 1));
  text += "   best on validation: " + variants[chosen].label + "\n";
  result.text = text;
  const std::string json_path = (fs::path(o.out_dir) / "results.json").string();
  POSECAST_RETURN_IF_ERROR(AtomicFile::WriteAll(json_path, ExperimentJson(result, o)));
  result.files.insert(result.files.begin(), json_path);
  return result;
}

}  // namespace posecast

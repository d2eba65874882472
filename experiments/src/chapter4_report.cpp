// The chapter-4 experiment's tables (Table 4.2, 4.3, 4.4 and the threshold sweep as text) and
// figures (Fig. 4.19, 4.20, 4.22, 4.23, 4.24).
#include <cstdio>
#include <filesystem>
#include <numeric>

#include "chapter4_parts.h"
#include "plot_png.h"
#include "posecast/experiments/protocol_runner.h"
#include "posecast/renderer/png_io.h"

namespace posecast {
namespace {

double Mean(const std::vector<int>& v) {
  return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

std::string Cell(const ExperimentRow* row) {
  if (!row) return "-";
  char c[64];
  std::snprintf(c, sizeof c, "%.4f (%.4f)", row->report.overall.zeta1_m,
                row->report.overall.zeta1_std_m);
  return c;
}

const ExperimentRow* Find(const ProtocolResult& p, const char* model, const char* variant) {
  for (const ExperimentRow& r : p.rows)
    if (r.model == model && r.variant == variant) return &r;
  return nullptr;
}

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::string FormatChapter4Tables(const ExperimentResult& result, const Chapter4Scores& overall,
                                 const Chapter4Setup& setup,
                                 const std::vector<Chapter4Variant>& variants) {
  char buf[320];
  std::string out =
      "Table 4.2 (zeta_1 in metres, std in brackets): AMM, NN-AMM, NND-AMM on the non-occluded "
      "VISH\n";
  std::snprintf(buf, sizeof buf, "%-24s %18s %18s %18s %9s %9s\n", "protocol", "AMM", "NN-AMM",
                "NND-AMM", "NN-AMM", "NND-AMM");
  out += buf;
  for (const ProtocolResult& p : result.protocols) {
    const ExperimentRow* r[3] = {Find(p, "amm", "non-occluded"), Find(p, "nn-amm", "non-occluded"),
                                 Find(p, "nnd-amm", "non-occluded")};
    if (!r[0] || !r[1] || !r[2] || p.name.rfind("occlusion", 0) == 0) continue;
    const double z0 = r[0]->report.overall.zeta1_m;
    std::snprintf(buf, sizeof buf, "%-24s %18s %18s %18s %+8.1f%% %+8.1f%%\n", p.name.c_str(),
                  Cell(r[0]).c_str(), Cell(r[1]).c_str(), Cell(r[2]).c_str(),
                  100 * (r[1]->report.overall.zeta1_m / z0 - 1),
                  100 * (r[2]->report.overall.zeta1_m / z0 - 1));
    out += buf;
  }
  out +=
      "(the last two columns: change of zeta_1 against AMM; the dissertation's Table 4.2 overall: "
      "0.0269 / 0.0261 / 0.0235 m, -3.0 % and -12.6 %)\n";
  std::snprintf(buf, sizeof buf,
                "Key poses: %.0f in the human-pose database, %.0f NND-AMM prototypes at threshold "
                "%.2f (mean over folds; the dissertation's 1,214 -> 836 at 0.6)\n",
                Mean(overall.key_poses), Mean(overall.prototypes), setup.threshold);
  out += buf;
  const double folds = std::max(1, overall.trained[0]);
  std::snprintf(buf, sizeof buf,
                "Cost per fold: training AMM %.2f s, NN-AMM %.2f s, NND-AMM %.2f s; inference per "
                "frame (one thread, after extraction) AMM %.3f ms, NN-AMM %.3f ms, NND-AMM %.3f ms "
                "(NND-AMM / NN-AMM %.2f)\n",
                overall.train_seconds[0] / folds, overall.train_seconds[1] / folds,
                overall.train_seconds[2] / folds, overall.infer_ms[0], overall.infer_ms[1],
                overall.infer_ms[2],
                overall.infer_ms[1] > 0 ? overall.infer_ms[2] / overall.infer_ms[1] : 0.0);
  out += buf;
  // Table 4.3: the published peers beside this run (not the same data)
  const ProtocolResult* all = nullptr;
  for (const ProtocolResult& p : result.protocols)
    if (p.name == "dissertation-overall") all = &p;
  out +=
      "Table 4.3 (error and std, m): published on the Stanford ToF Motion Capture dataset, and "
      "posecast's synthetic frames (not the same data: not comparable row to row)\n"
      "  HC and EP method [70]                    0.1      n/a\n"
      "  data-driven hybrid method [49]           0.0618   0.0424\n"
      "  exemplar method [50]                     0.038    n/a\n"
      "  dissertation AMM / NN-AMM / NND-AMM      0.0269 (0.0328) / 0.0261 (0.0307) / 0.0235 "
      "(0.0255)\n";
  if (all) {
    out += "  posecast AMM / NN-AMM / NND-AMM (this run) " +
           Cell(Find(*all, "amm", "non-occluded")) + " / " +
           Cell(Find(*all, "nn-amm", "non-occluded")) + " / " +
           Cell(Find(*all, "nnd-amm", "non-occluded")) + "\n";
  }
  // the threshold sweep (Fig. 4.20, 4.22)
  if (!overall.sweep.empty()) {
    const ProtocolResult* first = nullptr;
    for (const ProtocolResult& p : result.protocols)
      if (p.name == "dissertation-trial-1") first = &p;
    const ExperimentRow* amm = first ? Find(*first, "amm", "non-occluded") : nullptr;
    out +=
        "Fig. 4.20 / 4.22 (trial 1): threshold, NND-AMM prototypes (mean over folds), zeta_1 "
        "(std), zeta_2 at 0.2 m";
    if (amm) {
      std::snprintf(buf, sizeof buf, "; AMM on the same folds %.4f (%.4f)",
                    amm->report.overall.zeta1_m, amm->report.overall.zeta1_std_m);
      out += buf;
    }
    out += "\n";
    for (size_t i = 0; i < overall.sweep.size() && i < setup.thresholds.size(); ++i) {
      StatusOr<PoseErrorReport> r = EvaluatePoses(overall.sweep[i]);
      if (!r.ok()) continue;
      std::snprintf(buf, sizeof buf, "  %.1f  %7.1f  %.4f (%.4f)  %.3f\n", setup.thresholds[i],
                    Mean(overall.sweep_prototypes[i]), r->overall.zeta1_m, r->overall.zeta1_std_m,
                    r->overall.zeta2_at_20cm());
      out += buf;
    }
  }
  // Table 4.4
  out +=
      "Table 4.4 (zeta_1 in metres, std in brackets; trial 1's folds): non-occluded, occluded "
      "and reconstructed VISH\n";
  for (const Chapter4Variant& v : variants) {
    const ProtocolResult* p = nullptr;
    for (const ProtocolResult& q : result.protocols)
      if (q.name == v.protocol) p = &q;
    if (!p) continue;
    std::snprintf(buf, sizeof buf, "%s\n  %-8s %18s %18s %18s\n", v.protocol.c_str(), "model",
                  "non-occluded", "occluded", "reconstructed");
    out += buf;
    for (const char* m : kChapter4Models) {
      std::snprintf(
          buf, sizeof buf, "  %-8s %18s %18s %18s\n", m, Cell(Find(*p, m, "non-occluded")).c_str(),
          Cell(Find(*p, m, "occluded")).c_str(), Cell(Find(*p, m, "reconstructed")).c_str());
      out += buf;
    }
    const double folds_r = std::max(1, v.scores[2].reconstruction_folds);
    std::string lambdas;
    for (double l : v.lambdas) {
      std::snprintf(buf, sizeof buf, "%s%g", lambdas.empty() ? "" : ", ", l);
      lambdas += buf;
    }
    std::snprintf(buf, sizeof buf,
                  "  feature error |x - x_n|^2 / |x_n|^2 on test frames: occluded %.3f, "
                  "reconstructed %.3f; regulariser per fold (relative to the Gram trace / N): %s\n",
                  v.scores[2].occluded_error / folds_r, v.scores[2].reconstruction_error / folds_r,
                  lambdas.c_str());
    out += buf;
  }
  out +=
      "(the dissertation's Table 4.4: AMM 0.0269 / 0.0526 / 0.0371, NN-AMM 0.0261 / 0.0390 / "
      "0.0366, NND-AMM 0.0235 / 0.0346 / 0.0336 m)\n";
  return out;
}

Status WriteChapter4Figures(const Chapter4Scores& overall, const Chapter4Scores& trial1,
                            const Chapter4Setup& setup,
                            const std::vector<Chapter4Variant>& variants,
                            const ExperimentOptions& o, ExperimentResult* result) {
  namespace fs = std::filesystem;
  auto write = [&](const std::string& name, const RgbImage& im) -> Status {
    const std::string path = (fs::path(o.out_dir) / name).string();
    POSECAST_RETURN_IF_ERROR(WritePngRgb8(path, im));
    result->files.push_back(path);
    return Status::Ok();
  };
  std::vector<double> d;
  for (int i = 0; i < kZeta2Steps; ++i) d.push_back(Zeta2Threshold(i));
  auto zeta2 = [&](const std::vector<ScoredFrame>& frames, const std::string& name,
                   int colour) -> StatusOr<plot::Series> {
    POSECAST_ASSIGN_OR_RETURN(PoseErrorReport r, EvaluatePoses(frames));
    char label[96];
    std::snprintf(label, sizeof label, "%s %.1f%%", name.c_str(), 100 * r.overall.zeta2_at_20cm());
    plot::Series s{label, {}, plot::SeriesColour(colour)};
    s.y.assign(r.overall.zeta2.begin(), r.overall.zeta2.end());
    return s;
  };
  {
    std::vector<plot::Series> series;
    for (int m = 0; m < 3; ++m) {
      POSECAST_ASSIGN_OR_RETURN(plot::Series s,
                                zeta2(overall.models[m], Upper(kChapter4Models[m]), m));
      series.push_back(std::move(s));
    }
    POSECAST_ASSIGN_OR_RETURN(RgbImage im, plot::LineChart("FIG. 4.19: ZETA_2, NON-OCCLUDED VISH",
                                                           "D (M)", "ZETA_2", d, series, false));
    POSECAST_RETURN_IF_ERROR(write("fig4_19_zeta2.png", im));
  }
  if (overall.sweep.size() >= 2) {
    std::vector<double> t(setup.thresholds.begin(),
                          setup.thresholds.begin() + static_cast<long>(overall.sweep.size()));
    plot::Series protos{"NND-AMM PROTOTYPES", {}, plot::SeriesColour(0)};
    plot::Series err{"NND-AMM", {}, plot::SeriesColour(0)},
        err_std{"NND-AMM STD", {}, plot::SeriesColour(3)}, amm{"AMM", {}, plot::SeriesColour(1)},
        amm_std{"AMM STD", {}, plot::SeriesColour(2)};
    // the sweep ran on trial 1's folds: so does its AMM reference
    POSECAST_ASSIGN_OR_RETURN(PoseErrorReport ra, EvaluatePoses(trial1.models[0]));
    std::vector<plot::Series> curves;
    for (size_t i = 0; i < overall.sweep.size(); ++i) {
      protos.y.push_back(Mean(overall.sweep_prototypes[i]));
      POSECAST_ASSIGN_OR_RETURN(PoseErrorReport r, EvaluatePoses(overall.sweep[i]));
      err.y.push_back(r.overall.zeta1_m);
      err_std.y.push_back(r.overall.zeta1_std_m);
      amm.y.push_back(ra.overall.zeta1_m);
      amm_std.y.push_back(ra.overall.zeta1_std_m);
      if (i % 2 == 0 || i + 1 == overall.sweep.size()) {  // every other threshold: legible
        char name[32];
        std::snprintf(name, sizeof name, "T=%.1f", t[i]);
        POSECAST_ASSIGN_OR_RETURN(plot::Series s,
                                  zeta2(overall.sweep[i], name, static_cast<int>(curves.size())));
        curves.push_back(std::move(s));
      }
    }
    POSECAST_ASSIGN_OR_RETURN(
        RgbImage im20,
        plot::LineChart("FIG. 4.20: NND-AMM KEY POSES AGAINST THE THRESHOLD",
                        "CLUSTERING-INCONSISTENCY THRESHOLD", "KEY POSES", t, {protos}, true));
    POSECAST_RETURN_IF_ERROR(write("fig4_20_key_poses.png", im20));
    POSECAST_ASSIGN_OR_RETURN(
        RgbImage im22, plot::LineChart("FIG. 4.22: ERROR AGAINST THE THRESHOLD (TRIAL 1)",
                                       "CLUSTERING-INCONSISTENCY THRESHOLD", "ERROR AND STD (M)", t,
                                       {err, err_std, amm, amm_std}, true));
    POSECAST_RETURN_IF_ERROR(write("fig4_22_threshold_error.png", im22));
    POSECAST_ASSIGN_OR_RETURN(
        RgbImage im23, plot::LineChart("FIG. 4.23: NND-AMM ZETA_2 PER THRESHOLD (TRIAL 1)", "D (M)",
                                       "ZETA_2", d, curves, false));
    POSECAST_RETURN_IF_ERROR(write("fig4_23_zeta2_thresholds.png", im23));
  }
  for (size_t v = 0; v < variants.size(); ++v) {
    std::vector<plot::Series> series;
    const char* names[3] = {"NON-OCCL", "OCCL", "RECONS"};
    for (int k = 0; k < 3; ++k)
      for (int m = 0; m < 3; ++m) {
        if (m == 1) continue;  // AMM and NND-AMM, as legible as the dissertation's figure
        POSECAST_ASSIGN_OR_RETURN(
            plot::Series s, zeta2(variants[v].scores[k].models[m],
                                  Upper(kChapter4Models[m]) + " " + names[k], 2 * k + (m > 0)));
        series.push_back(std::move(s));
      }
    POSECAST_ASSIGN_OR_RETURN(RgbImage im, plot::LineChart("FIG. 4.24: ZETA_2 PER FEATURE, " +
                                                               Upper(variants[v].protocol),
                                                           "D (M)", "ZETA_2", d, series, false));
    POSECAST_RETURN_IF_ERROR(write("fig4_24_" + variants[v].protocol + ".png", im));
  }
  return Status::Ok();
}

}  // namespace posecast

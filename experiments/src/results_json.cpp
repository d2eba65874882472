#include <cmath>

#include <nlohmann/json.hpp>

#include "posecast/experiments/results.h"

namespace posecast {

using json = nlohmann::json;

namespace {

// NaN (no joint of the kind) is written as null
json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json Visibility(const HiddenVisibleErrors& v) {
  json hidden = json::array(), visible = json::array();
  for (int j = 0; j < kJointCount; ++j) {
    hidden.push_back(Number(v.hidden_m[j]));
    visible.push_back(Number(v.visible_m[j]));
  }
  return {{"hidden_m", Number(v.hidden_mean_m)},
          {"visible_m", Number(v.visible_mean_m)},
          {"hidden_joints", v.hidden_joints},
          {"visible_joints", v.visible_joints},
          {"joint_hidden_m", hidden},
          {"joint_visible_m", visible},
          {"joint_hidden_frames", v.hidden_frames},
          {"joint_visible_frames", v.visible_frames}};
}

}  // namespace

std::string ExperimentJson(const ExperimentResult& result, const ExperimentOptions& options) {
  json protocols = json::array();
  for (const ProtocolResult& p : result.protocols) {
    json rows = json::array();
    for (const ExperimentRow& r : p.rows) {
      json seqs = json::array();
      for (const ErrorSummary& s : r.report.sequences)
        seqs.push_back({{"sequence", s.sequence},
                        {"frames", s.frames},
                        {"zeta1_m", s.zeta1_m},
                        {"std_m", s.zeta1_std_m}});
      rows.push_back({{"feature", r.feature},
                      {"model", r.model},
                      {"k", r.k},
                      {"zeta1_m", r.report.overall.zeta1_m},
                      {"std_m", r.report.overall.zeta1_std_m},
                      {"frame_error_std_m", r.report.overall.frame_error_std_m},
                      {"zeta2_at_0_2", r.report.overall.zeta2_at_20cm()},
                      {"zeta2_curve", r.report.overall.zeta2},
                      {"test_frames", r.report.overall.frames},
                      {"sequences", seqs}});
      if (!r.variant.empty()) rows.back()["variant"] = r.variant;
      if (r.visibility) rows.back()["visibility"] = Visibility(*r.visibility);
      if (!r.search.empty()) {
        rows.back()["search"] = r.search;
        rows.back()["recall_at_k"] = r.recall;
      }
    }
    protocols.push_back({{"name", p.name},
                         {"description", p.description},
                         {"train_frames", p.train_frames},
                         {"test_frames", p.test_frames},
                         {"rows", rows}});
    if (p.occlusion) {
      const OcclusionTestSet& t = *p.occlusion;
      protocols.back()["occlusion"] = {{"target", t.target},
                                       {"parts", t.parts},
                                       {"tolerance", t.tolerance},
                                       {"measured_mean", t.measured_mean},
                                       {"measured_min", t.measured_min},
                                       {"measured_max", t.measured_max},
                                       {"within_tolerance", t.within_tolerance}};
    }
  }
  json j = {{"format", "posecast-experiment"},
            {"version", 1},
            {"frames", result.frames},
            {"frame_selection", options.selection.ToString()},
            {"poses", "camera frame of each frame's sensor, metres"},
            {"std", "population std of the pooled joint errors (metrics.h)"},
            {"k", options.k},
            {"protocols", protocols}};
  // k-NN search indexes (evaluate --knn-index) by the label their rows carry
  if (!options.knn_indexes.empty()) {
    json indexes = json::array();
    for (const KnnIndexSpec& s : options.knn_indexes)
      indexes.push_back({{"label", s.Label()}, {"spec", s.ToString()}});
    j["knn_indexes"] = indexes;
  }
  // labelled features (evaluate --features LABEL=SPEC) say which spec each label stands for
  if (!options.feature_labels.empty()) {
    json features = json::array();
    for (size_t i = 0; i < options.features.size(); ++i)
      features.push_back(
          {{"label", options.FeatureLabel(i)}, {"spec", options.features[i].ToString()}});
    j["features"] = features;
  }
  return j.dump(2) + "\n";
}

}  // namespace posecast

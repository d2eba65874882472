#include <nlohmann/json.hpp>

#include "posecast/experiments/results.h"

namespace posecast {

using json = nlohmann::json;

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

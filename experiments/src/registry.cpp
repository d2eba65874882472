// The experiments `posecast evaluate --experiment NAME` knows: adding one is a new file in
// experiments/src/ and one line here.
#include <cctype>
#include <filesystem>
#include <memory>

#include "posecast/experiments/experiment.h"

namespace posecast {

const std::vector<ExperimentInfo>& Experiments() {
  static const std::vector<ExperimentInfo> experiments = {
      {"chapter2",
       "VISH, VFH, AGEX x k-NN and SVM under four protocols (Sec. 2.3, Tables 2.2 / 2.3)",
       &RunChapter2, &PlanChapter2},
      {"chapter3",
       "VISH nearest neighbour, VISH + AMM and AMM + kinematic model (Sec. 3.4, Table 3.2)",
       &RunChapter3, &PlanChapter3},
      {"chapter4",
       "AMM, NN-AMM and NND-AMM; occluded and reconstructed VISH (Sec. 4.5, Tables 4.2 / 4.4)",
       &RunChapter4, &PlanChapter4},
      {"occlusion",
       "robustness to occlusion: k-NN, SVM, AMM, NN-AMM, NND-AMM trained on clean, occluded and "
       "mixed frames, tested at occluded fractions 0 .. 0.6 and per hidden part group",
       &RunOcclusionStudy, &PlanOcclusionStudy},
      {"vish",
       "why VISH k-NN has a heavy tail (by action, block, node) and the weighted VISH variants",
       &RunVishAnalysis, &PlanVishAnalysis},
  };
  return experiments;
}

StatusOr<const ExperimentInfo*> FindExperiment(const std::string& name) {
  std::string names;
  for (const ExperimentInfo& e : Experiments()) {
    if (name == e.name) return &e;
    names += (names.empty() ? "" : ", ") + std::string(e.name);
  }
  return InvalidArgumentError("unknown experiment '" + name + "' (expected one of: " + names + ")");
}

ExtractionOptions ExperimentOptions::Extraction() const {
  ExtractionOptions eo;
  eo.selection = selection;
  eo.threads = threads;
  eo.cache_dir = (std::filesystem::path(out_dir) / "cache").string();
  eo.progress = progress;
  return eo;
}

std::string ExperimentOptions::FeatureLabel(size_t i) const {
  if (i < feature_labels.size() && !feature_labels[i].empty()) return feature_labels[i];
  return features[i].name();
}

namespace {

// a comma starts a new item unless a number follows it: the one comma-separated value of a
// spec is a region's six numbers (region=-1,-1,0,1,1,2); items start with a name or a label
bool StartsItem(const std::string& rest) {
  return !rest.empty() && (std::isalpha(static_cast<unsigned char>(rest[0])) || rest[0] == '_');
}

}  // namespace

Status ParseKnnIndexList(const std::string& text, ExperimentOptions* options) {
  std::vector<KnnIndexSpec> specs;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(start, end - start);
    start = end + 1;
    if (item.empty()) return InvalidArgumentError("--knn-index '" + text + "': an empty item");
    StatusOr<KnnIndexSpec> spec = KnnIndexSpec::Parse(item);
    if (!spec.ok()) return spec.status().WithContext("--knn-index '" + item + "'");
    if (spec->exact())
      return InvalidArgumentError("--knn-index '" + item +
                                  "': the exact search is always run; name an index");
    for (const KnnIndexSpec& s : specs)
      if (s.Label() == spec->Label())
        return InvalidArgumentError("--knn-index: two items are labelled '" + s.Label() +
                                    "' in the tables; vary the index, pca or refine");
    specs.push_back(*spec);
  }
  options->knn_indexes = std::move(specs);
  return Status::Ok();
}

Status ParseFeatureList(const std::string& text, ExperimentOptions* options) {
  std::vector<FeatureSpec> features;
  std::vector<std::string> labels;
  std::vector<std::string> items(1);
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == ',' &&
        (i + 1 == text.size() || text[i + 1] == ',' || StartsItem(text.substr(i + 1)))) {
      items.emplace_back();
    } else {
      items.back() += text[i];
    }
  }
  for (const std::string& item : items) {
    if (item.empty()) return InvalidArgumentError("--features '" + text + "': an empty item");
    const size_t eq = item.find('=');
    const size_t colon = item.find(':');
    // "LABEL=SPEC" when the '=' comes before any ':' (spec parameters hold '=' too)
    const bool labelled = eq != std::string::npos && (colon == std::string::npos || eq < colon);
    const std::string spec_text = labelled ? item.substr(eq + 1) : item;
    StatusOr<FeatureSpec> spec = FeatureSpec::Parse(spec_text);
    if (!spec.ok()) return spec.status().WithContext("--features '" + item + "'");
    StatusOr<std::unique_ptr<FeatureExtractor>> extractor = MakeFeatureExtractor(*spec);
    if (!extractor.ok()) return extractor.status().WithContext("--features '" + item + "'");
    const std::string label = labelled ? item.substr(0, eq) : std::string(spec->name());
    if (label.empty()) return InvalidArgumentError("--features '" + item + "': an empty label");
    for (const std::string& l : labels)
      if (l == label)
        return InvalidArgumentError("--features: the label '" + label +
                                    "' names two features; give one LABEL=SPEC");
    features.push_back(std::move(spec).value());
    labels.push_back(label);
  }
  options->features = std::move(features);
  options->feature_labels = std::move(labels);
  return Status::Ok();
}

Status PrepareExperiment(const ExperimentOptions& o) {
  if (o.out_dir.empty()) return InvalidArgumentError("experiment: 'out' folder is empty");
  if (o.k < 1) return InvalidArgumentError("experiment: 'k' must be >= 1");
  for (int k : o.k_sweep)
    if (k < 1) return InvalidArgumentError("experiment: every k of the sweep must be >= 1");
  if (o.features.empty()) return InvalidArgumentError("experiment: no feature to evaluate");
  if (!o.feature_labels.empty() && o.feature_labels.size() != o.features.size())
    return InvalidArgumentError("experiment: " + std::to_string(o.feature_labels.size()) +
                                " feature labels for " + std::to_string(o.features.size()) +
                                " features");
  for (size_t i = 0; i < o.features.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (o.FeatureLabel(i) == o.FeatureLabel(j))
        return InvalidArgumentError("experiment: features " + std::to_string(j) + " and " +
                                    std::to_string(i) + " are both labelled '" + o.FeatureLabel(i) +
                                    "'; give them labels of their own");
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) return InvalidArgumentError(o.out_dir + ": cannot create (" + ec.message() + ")");
  return Status::Ok();
}

StatusOr<ExperimentResult> RunExperiment(Simulation& simulation, const ExperimentOptions& options) {
  POSECAST_ASSIGN_OR_RETURN(const ExperimentInfo* e, FindExperiment(options.experiment));
  POSECAST_ASSIGN_OR_RETURN(ExperimentResult result, e->run(simulation, options));
  result.experiment = e->name;
  return result;
}

}  // namespace posecast

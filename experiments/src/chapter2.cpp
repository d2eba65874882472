// The chapter-2 experiment of the dissertation (Sec. 2.3, Tables 2.2 / 2.3, Figs. 2.11-2.13)
// on posecast's synthetic frames: every feature of options.features with k-NN (the tables' k
// and the Fig. 2.12 sweep) and SVM, under the standard protocols.
#include <chrono>
#include <filesystem>

#include "posecast/core/atomic_file.h"
#include "posecast/experiments/experiment.h"
#include "posecast/experiments/protocol_runner.h"
#include "posecast/experiments/results.h"

namespace posecast {

StatusOr<std::vector<ExtractionJob>> PlanChapter2(const Simulation&, const ExperimentOptions& o) {
  return std::vector<ExtractionJob>{{"the features", std::nullopt, o.features}};
}

StatusOr<ExperimentResult> RunChapter2(Simulation& simulation, const ExperimentOptions& o) {
  namespace fs = std::filesystem;
  POSECAST_RETURN_IF_ERROR(PrepareExperiment(o));
  auto log = [&](const std::string& s) {
    if (o.log) o.log(s);
  };
  auto now = [] { return std::chrono::steady_clock::now(); };
  auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };

  ExperimentResult result;
  const ExtractionOptions eo = o.Extraction();
  auto t0 = now();
  POSECAST_ASSIGN_OR_RETURN(
      std::vector<TrainingSet> sets,
      ExtractScenarioFeatures(simulation, o.features, eo, &result.extraction));
  for (size_t s = 0; s < o.features.size(); ++s)
    log("feature " + o.features[s].ToString() + ": " + std::to_string(sets[s].size()) +
        " frames x " + std::to_string(sets[s].dimension()) + " values, " +
        (result.extraction.from_cache[s] ? "from cache " : "extracted, cached in ") +
        result.extraction.cache_files[s]);
  for (const std::string& n : result.extraction.notes) log(n);
  log("features ready in " + std::to_string(secs(t0, now())) + " s (" +
      std::to_string(result.extraction.frames_rendered) + " frames rendered)");
  result.frames = static_cast<int>(sets[0].size());
  if (sets[0].size() < 10)
    return InvalidArgumentError("experiment: only " + std::to_string(sets[0].size()) +
                                " frames selected; need at least 10");

  std::vector<std::string> notes;
  POSECAST_ASSIGN_OR_RETURN(std::vector<Protocol> protocols,
                            StandardProtocols(sets[0], simulation.scenario(), o, &notes));
  for (const std::string& n : notes) log(n);
  for (const Protocol& p : protocols) {
    ProtocolResult pr = StartProtocolResult(p);
    for (size_t s = 0; s < o.features.size(); ++s) {
      auto t1 = now();
      POSECAST_RETURN_IF_ERROR(RunKnnAndSvm(sets[s], o.FeatureLabel(s), p, o, &pr.rows));
      log(p.name + ": " + o.features[s].ToString() + " trained and tested in " +
          std::to_string(secs(t1, now())) + " s");
    }
    POSECAST_RETURN_IF_ERROR(WriteProtocolFigures(pr, o, &result.files));
    result.protocols.push_back(std::move(pr));
  }
  const std::string json_path = (fs::path(o.out_dir) / "results.json").string();
  POSECAST_RETURN_IF_ERROR(AtomicFile::WriteAll(json_path, ExperimentJson(result, o)));
  result.files.insert(result.files.begin(), json_path);
  return result;
}

}  // namespace posecast

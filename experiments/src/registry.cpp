// The experiments `posecast evaluate --experiment NAME` knows: adding one is a new file in
// experiments/src/ and one line here.
#include <filesystem>

#include "posecast/experiments/experiment.h"

namespace posecast {

const std::vector<ExperimentInfo>& Experiments() {
  static const std::vector<ExperimentInfo> experiments = {
      {"chapter2",
       "VISH, VFH, AGEX x k-NN and SVM under four protocols (Sec. 2.3, Tables 2.2 / 2.3)",
       &RunChapter2},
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

Status PrepareExperiment(const ExperimentOptions& o) {
  if (o.out_dir.empty()) return InvalidArgumentError("experiment: 'out' folder is empty");
  if (o.k < 1) return InvalidArgumentError("experiment: 'k' must be >= 1");
  for (int k : o.k_sweep)
    if (k < 1) return InvalidArgumentError("experiment: every k of the sweep must be >= 1");
  if (o.features.empty()) return InvalidArgumentError("experiment: no feature to evaluate");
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

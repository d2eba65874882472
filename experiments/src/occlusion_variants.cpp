// The occlusion study's sets as scenarios (occlusion_parts.h): the study runs them, and its
// extraction plan lists them for a sharded extraction.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "occlusion_parts.h"
#include "posecast/estimators/protocols.h"

namespace posecast {
namespace {

std::string Stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

// what a variant's block changes against the scenario text, for its cache key
std::string Describe(const ScenarioOcclusion& o) {
  std::string d = "target=";
  const OcclusionTarget& t = o.target;
  if (t.kind == OcclusionTarget::Kind::kFixed) d += OcclusionFractionText(t.value);
  if (t.kind == OcclusionTarget::Kind::kUniform)
    d += "uniform:" + OcclusionFractionText(t.low) + "," + OcclusionFractionText(t.high);
  d += "|parts=";
  for (const std::string& p : o.part_names) d += p + ",";
  d += "|kinds=";
  for (OccluderKind k : o.kinds) d += std::string(OccluderKindName(k)) + ",";
  return d;
}

// the frames ExtractScenarioFeatures would give, with their meta but without rendering
std::vector<FrameMetadata> PlannedFrames(const Simulation& simulation, const FrameSelection& sel) {
  std::vector<FrameMetadata> out;
  const Scenario& s = simulation.scenario();
  for (const SequenceSpec& q : simulation.sequences())
    for (int f : SelectedFrames(q.frame_count, sel)) {
      FrameMetadata m;
      m.sequence = q.name;
      m.frame = f;
      m.action = q.action;
      m.body = s.bodies[q.body].name;
      m.clip = Stem(s.clips[q.clip].file);
      out.push_back(std::move(m));
    }
  return out;
}

}  // namespace

std::string OcclusionFractionText(double f) {
  char s[32];
  std::snprintf(s, sizeof s, "%.2f", f);
  return s;
}

Scenario StudyBaseScenario(const Scenario& s) {
  Scenario out = s;
  if (s.occluders.empty() && !s.random_occluders && !s.occlusion) return out;
  out.occluders.clear();
  out.random_occluders.reset();
  out.occlusion.reset();
  out.text_hash += "+occlusion-study-no-occluders";
  return out;
}

ScenarioOcclusion StudyOcclusionTemplate(const Scenario& s) {
  ScenarioOcclusion o;
  if (s.occlusion) {
    o = *s.occlusion;
  } else {
    o.kinds = {OccluderKind::kBox, OccluderKind::kCylinder, OccluderKind::kWall,
               OccluderKind::kFurniture};
  }
  o.per_frame = true;
  o.parts.clear();
  o.part_names.clear();
  return o;
}

ScenarioOcclusion StudyTrainingOcclusion(const ScenarioOcclusion& base,
                                         const ExperimentOptions& o) {
  const double top = *std::max_element(o.occlusion_levels.begin(), o.occlusion_levels.end());
  ScenarioOcclusion occ = base;
  occ.target.kind = OcclusionTarget::Kind::kUniform;
  occ.target.low = 0;
  occ.target.high = std::max(top, 0.05);
  return occ;
}

StatusOr<ScenarioOcclusion> StudyTestOcclusion(const ScenarioOcclusion& base, double target,
                                               const std::string& parts) {
  ScenarioOcclusion occ = base;
  occ.target = OcclusionTarget{};
  occ.target.value = target;
  if (!parts.empty()) {
    POSECAST_ASSIGN_OR_RETURN(occ.parts, ExpandOcclusionParts({parts}));
    occ.part_names = {parts};
  }
  return occ;
}

Scenario StudyVariantScenario(const Scenario& base, const std::set<std::string>& clips,
                              const std::optional<ScenarioOcclusion>& occlusion) {
  Scenario s = base;
  s.clips.clear();
  for (const ScenarioClip& c : base.clips)
    if (clips.count(Stem(c.file))) s.clips.push_back(c);
  s.occlusion = occlusion;
  std::string list;
  for (const std::string& c : clips) list += c + ",";
  s.text_hash +=
      "+occlusion-study|clips=" + list + "|" + (occlusion ? Describe(*occlusion) : "clean");
  return s;
}

StatusOr<StudyClips> PlanStudyClips(const Simulation& simulation, const ExperimentOptions& o) {
  const std::vector<FrameMetadata> planned = PlannedFrames(simulation, o.selection);
  StudyClips clips;
  clips.frames = static_cast<int>(planned.size());
  if (planned.size() < 10)
    return InvalidArgumentError("occlusion: only " + std::to_string(planned.size()) +
                                " frames selected; need at least 10");
  StatusOr<DataSplit> split = HeldOutClipSplit(planned, 0.2, o.split_seed);
  if (!split.ok())
    return split.status().WithContext(
        "occlusion: the held-out-clips split (the scenario needs two clips of a tested action)");
  for (int r : split->train) clips.train.insert(planned[r].clip);
  for (int r : split->test) clips.test.insert(planned[r].clip);
  clips.train_frames = split->train.size();
  clips.test_frames = split->test.size();
  return clips;
}

}  // namespace posecast

// The scenario's `occlusion` block (scenario.h's schema) and the part groups and target draws of
// occlusion.h.
#include <algorithm>
#include <set>

#include "posecast/scenarios/occlusion.h"
#include "scenario_parser.h"

namespace posecast {

const std::vector<std::pair<std::string, std::vector<BodyPart>>>& OcclusionPartGroups() {
  using B = BodyPart;
  static const std::vector<std::pair<std::string, std::vector<BodyPart>>> groups = {
      {"legs",
       {B::kLeftHip, B::kLeftUpperLeg, B::kLeftLowerLeg, B::kRightHip, B::kRightUpperLeg,
        B::kRightLowerLeg}},
      {"lower_body",
       {B::kLeftHip, B::kLeftUpperLeg, B::kLeftLowerLeg, B::kRightHip, B::kRightUpperLeg,
        B::kRightLowerLeg}},
      {"left_leg", {B::kLeftHip, B::kLeftUpperLeg, B::kLeftLowerLeg}},
      {"right_leg", {B::kRightHip, B::kRightUpperLeg, B::kRightLowerLeg}},
      {"arms",
       {B::kLeftShoulder, B::kLeftUpperArm, B::kLeftLowerArm, B::kRightShoulder, B::kRightUpperArm,
        B::kRightLowerArm}},
      {"left_arm", {B::kLeftShoulder, B::kLeftUpperArm, B::kLeftLowerArm}},
      {"right_arm", {B::kRightShoulder, B::kRightUpperArm, B::kRightLowerArm}},
      {"upper_body",
       {B::kTorso, B::kHead, B::kLeftShoulder, B::kLeftUpperArm, B::kLeftLowerArm,
        B::kRightShoulder, B::kRightUpperArm, B::kRightLowerArm}},
  };
  return groups;
}

StatusOr<std::vector<uint8_t>> ExpandOcclusionParts(const std::vector<std::string>& names) {
  std::set<uint8_t> parts;
  for (const std::string& name : names) {
    bool found = false;
    for (const auto& [group, members] : OcclusionPartGroups())
      if (group == name) {
        for (BodyPart p : members) parts.insert(static_cast<uint8_t>(p));
        found = true;
      }
    if (!found) {
      const auto part = BodyPartFromName(name);
      if (part && *part != BodyPart::kNone) {
        parts.insert(static_cast<uint8_t>(*part));
        found = true;
      }
    }
    if (!found) {
      std::string known;
      for (const auto& g : OcclusionPartGroups()) known += g.first + ", ";
      for (int i = 1; i < kBodyPartCount; ++i) {
        known += std::string(kBodyPartNames[i]);
        if (i + 1 < kBodyPartCount) known += ", ";
      }
      return InvalidArgumentError("'" + name +
                                  "' is not a body part or part group; expected one of " + known);
    }
  }
  return std::vector<uint8_t>(parts.begin(), parts.end());
}

double DrawOcclusionTarget(const OcclusionTarget& target, Rng& rng) {
  switch (target.kind) {
    case OcclusionTarget::Kind::kFixed: return target.value;
    case OcclusionTarget::Kind::kUniform: return rng.Uniform(target.low, target.high);
    case OcclusionTarget::Kind::kNormal: {
      double x = target.mean;
      for (int i = 0; i < 64; ++i) {
        x = rng.Normal(target.mean, target.stddev);
        if (x >= target.low && x <= target.high) return x;
      }
      return std::clamp(x, target.low, target.high);
    }
  }
  return target.value;
}

namespace scenario_parsing {

namespace {

StatusOr<OccluderKind> KindFromName(const std::string& name) {
  for (OccluderKind k : {OccluderKind::kBox, OccluderKind::kCylinder, OccluderKind::kWall,
                         OccluderKind::kDoorframe, OccluderKind::kFurniture, OccluderKind::kPerson})
    if (name == OccluderKindName(k)) return k;
  return InvalidArgumentError("");
}

}  // namespace

Status Parser::ParseOcclusion(const YAML::Node& n, Scenario* s) const {
  const std::string path = "occlusion";
  POSECAST_RETURN_IF_ERROR(RequireMap(n, path));
  POSECAST_RETURN_IF_ERROR(CheckKeys(n, path,
                                     {"target", "per", "parts", "kinds", "tolerance",
                                      "distance_range", "furniture", "person", "seed_offset"}));
  ScenarioOcclusion o;
  o.line = n.Mark().line + 1;
  const double hi = kMaxOcclusionTarget;
  const std::string range_text = "in [0, " + std::to_string(hi).substr(0, 4) + "]";
  POSECAST_ASSIGN_OR_RETURN(YAML::Node target, Required(n, path, "target"));
  const std::string tkey = path + ".target";
  if (target.IsScalar()) {
    POSECAST_ASSIGN_OR_RETURN(o.target.value, NumberIn(target, tkey, 0, hi, false, false, ""));
  } else if (target.IsSequence()) {
    if (target.size() != 2)
      return Error(target, tkey,
                   "must be a number or a [low, high] range, got a list of " +
                       std::to_string(target.size()));
    POSECAST_ASSIGN_OR_RETURN(Eigen::Vector3d v, Vector(target, tkey, 2));
    if (!(v[0] >= 0 && v[1] <= hi && v[0] <= v[1]))
      return Error(target, tkey, "must be [low, high] with 0 <= low <= high <= 0.95");
    o.target.kind = OcclusionTarget::Kind::kUniform;
    o.target.low = v[0];
    o.target.high = v[1];
  } else if (target.IsMap()) {
    POSECAST_RETURN_IF_ERROR(
        CheckKeys(target, tkey, {"distribution", "low", "high", "mean", "std"}));
    POSECAST_ASSIGN_OR_RETURN(YAML::Node dist, Required(target, tkey, "distribution"));
    POSECAST_ASSIGN_OR_RETURN(std::string d, String(dist, tkey + ".distribution"));
    o.target.low = 0;
    o.target.high = hi;
    if (target["low"]) {
      POSECAST_ASSIGN_OR_RETURN(o.target.low,
                                NumberIn(target["low"], tkey + ".low", 0, hi, false, false, ""));
    }
    if (target["high"]) {
      POSECAST_ASSIGN_OR_RETURN(o.target.high,
                                NumberIn(target["high"], tkey + ".high", 0, hi, false, false, ""));
    }
    if (o.target.low > o.target.high) return Error(target, tkey, "must have low <= high");
    if (d == "uniform") {
      o.target.kind = OcclusionTarget::Kind::kUniform;
      if (target["mean"] || target["std"])
        return Error(target, tkey, "a uniform distribution takes low and high, not mean or std");
    } else if (d == "normal") {
      o.target.kind = OcclusionTarget::Kind::kNormal;
      POSECAST_ASSIGN_OR_RETURN(YAML::Node mean, Required(target, tkey, "mean"));
      POSECAST_ASSIGN_OR_RETURN(o.target.mean,
                                NumberIn(mean, tkey + ".mean", 0, hi, false, false, ""));
      POSECAST_ASSIGN_OR_RETURN(YAML::Node sd, Required(target, tkey, "std"));
      POSECAST_ASSIGN_OR_RETURN(o.target.stddev,
                                NumberIn(sd, tkey + ".std", 0, 1, true, false, ""));
    } else {
      return Error(dist, tkey + ".distribution", "must be uniform or normal, got '" + d + "'");
    }
  } else {
    return Error(target, tkey,
                 std::string("must be a number, a [low, high] range or a "
                             "distribution map, got ") +
                     TypeName(target));
  }
  if (n["per"]) {
    POSECAST_ASSIGN_OR_RETURN(std::string per, String(n["per"], path + ".per"));
    if (per != "frame" && per != "sequence")
      return Error(n["per"], path + ".per", "must be frame or sequence, got '" + per + "'");
    o.per_frame = per == "frame";
  }
  if (n["parts"]) {
    const YAML::Node parts = n["parts"];
    POSECAST_RETURN_IF_ERROR(RequireList(parts, path + ".parts"));
    for (size_t i = 0; i < parts.size(); ++i) {
      const std::string key = path + ".parts[" + std::to_string(i) + "]";
      POSECAST_ASSIGN_OR_RETURN(std::string name, String(parts[i], key));
      auto expanded = ExpandOcclusionParts({name});
      if (!expanded.ok()) return Error(parts[i], key, expanded.status().message());
      o.part_names.push_back(name);
    }
    POSECAST_ASSIGN_OR_RETURN(o.parts, ExpandOcclusionParts(o.part_names));
  }
  if (n["kinds"]) {
    const YAML::Node kinds = n["kinds"];
    POSECAST_RETURN_IF_ERROR(RequireList(kinds, path + ".kinds"));
    o.kinds.clear();
    for (size_t i = 0; i < kinds.size(); ++i) {
      const std::string key = path + ".kinds[" + std::to_string(i) + "]";
      POSECAST_ASSIGN_OR_RETURN(std::string name, String(kinds[i], key));
      auto kind = KindFromName(name);
      if (!kind.ok())
        return Error(
            kinds[i], key,
            "must be box, cylinder, wall, doorframe, furniture or person, got '" + name + "'");
      if (std::find(o.kinds.begin(), o.kinds.end(), *kind) != o.kinds.end())
        return Error(kinds[i], key, "names '" + name + "' twice");
      o.kinds.push_back(*kind);
    }
  }
  if (n["tolerance"]) {
    POSECAST_ASSIGN_OR_RETURN(
        o.tolerance, NumberIn(n["tolerance"], path + ".tolerance", 0, 0.5, true, false, ""));
  }
  if (n["distance_range"]) {
    const YAML::Node r = n["distance_range"];
    POSECAST_ASSIGN_OR_RETURN(Eigen::Vector3d v, Vector(r, path + ".distance_range", 2));
    if (!(v[0] >= 0.05 && v[1] <= 0.9 && v[0] <= v[1]))
      return Error(
          r, path + ".distance_range",
          "must be [low, high] shares of the line of sight with 0.05 <= low <= high <= 0.9");
    o.distance_min = v[0];
    o.distance_max = v[1];
  }
  if (n["furniture"]) {
    const YAML::Node f = n["furniture"];
    POSECAST_RETURN_IF_ERROR(RequireList(f, path + ".furniture"));
    for (size_t i = 0; i < f.size(); ++i) {
      POSECAST_ASSIGN_OR_RETURN(std::string file,
                                Path(f[i], path + ".furniture[" + std::to_string(i) + "]"));
      o.furniture.push_back(file);
    }
  }
  if (n["person"]) {
    const YAML::Node p = n["person"];
    POSECAST_RETURN_IF_ERROR(RequireMap(p, path + ".person"));
    POSECAST_RETURN_IF_ERROR(CheckKeys(p, path + ".person", {"body", "clip"}));
    if (p["body"]) {
      POSECAST_ASSIGN_OR_RETURN(o.person_body, String(p["body"], path + ".person.body"));
      bool known = false;
      for (const ScenarioBody& b : s->bodies) known = known || b.name == o.person_body;
      if (!known)
        return Error(p["body"], path + ".person.body",
                     "names no body of the scenario: '" + o.person_body + "'");
    }
    if (p["clip"]) {
      POSECAST_ASSIGN_OR_RETURN(o.person_clip, Path(p["clip"], path + ".person.clip"));
    }
  }
  if (n["seed_offset"]) {
    POSECAST_ASSIGN_OR_RETURN(o.seed_offset, Unsigned(n["seed_offset"], path + ".seed_offset"));
  }
  if (s->random_occluders)
    return Error(n, path,
                 "and random_occluders cannot both be given: the occlusion block places "
                 "the occluders itself");
  s->occlusion = o;
  return Status::Ok();
}

}  // namespace scenario_parsing
}  // namespace posecast

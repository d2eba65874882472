#include "frame_journal.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "posecast/scenarios/simulation.h"

namespace posecast {
namespace {

using nlohmann::json;

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

json NumberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// a share for meta.json: six decimals read better than a float's seventeen digits
json Share(float v) { return std::round(static_cast<double>(v) * 1e6) / 1e6; }

// a fraction in [0, 1] from a record, or a clear exception naming the key
double Fraction(const json& v, const char* key) {
  const double x = v.get<double>();
  if (!(x >= 0 && x <= 1))
    throw std::invalid_argument(std::string("'") + key + "' must be in [0, 1], got " +
                                std::to_string(x));
  return x;
}

json PartShares(const FrameOcclusion& o) {
  json parts = json::object();
  for (int p = 1; p < kBodyPartCount; ++p)
    if (std::isfinite(o.part_occluded[p]))
      parts[std::string(kBodyPartNames[p])] = Share(o.part_occluded[p]);
  return parts;
}

}  // namespace

json RowMajor(const Eigen::Matrix3d& r) {
  return json::array({json::array({r(0, 0), r(0, 1), r(0, 2)}),
                      json::array({r(1, 0), r(1, 1), r(1, 2)}),
                      json::array({r(2, 0), r(2, 1), r(2, 2)})});
}

json Vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json MetaToJson(const FrameMeta& m) {
  json joints = json::array(), visible = json::array();
  for (int j = 0; j < kJointCount; ++j) {
    joints.push_back(Vec3(m.joints_world[j]));
    visible.push_back(m.visible[j]);
  }
  const FrameOcclusion& o = m.occlusion;
  json out = {{"frame", m.frame},
              {"time_s", m.time_s},
              {"R", RowMajor(m.pose.R)},
              {"centre", Vec3(m.pose.centre)},
              {"joints_world", joints},
              {"visible", visible},
              {"occluded_fraction", o.occluded_fraction},
              {"occlusion_target", NumberOrNull(o.occlusion_target)},
              {"occluder_kind", o.occluder_kind}};
  if (o.has_ground_truth) {
    json states = json::array(), shares = json::array(), parts = json::object();
    for (int j = 0; j < kJointCount; ++j) {
      states.push_back(o.joint_occlusion[j]);
      shares.push_back(o.joint_part_occluded[j]);
    }
    // the exact floats: a resumed run's files are those of an uninterrupted one
    for (int p = 1; p < kBodyPartCount; ++p)
      if (std::isfinite(o.part_occluded[p]))
        parts[std::string(kBodyPartNames[p])] = o.part_occluded[p];
    out["joint_occlusion"] = states;
    out["joint_part_occluded"] = shares;
    out["part_occluded"] = parts;
  }
  return out;
}

FrameMeta MetaFromJson(const json& j) {
  FrameMeta m;
  m.frame = JsonInteger<int>(j.at("frame"), "frame");
  m.time_s = j.at("time_s").get<double>();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.pose.R(r, c) = j.at("R").at(r).at(c).get<double>();
  }
  for (int k = 0; k < 3; ++k) m.pose.centre[k] = j.at("centre").at(k).get<double>();
  for (int i = 0; i < kJointCount; ++i) {
    for (int k = 0; k < 3; ++k)
      m.joints_world[i][k] = j.at("joints_world").at(i).at(k).get<double>();
    m.visible[i] = j.at("visible").at(i).get<bool>();
  }
  FrameOcclusion& o = m.occlusion;
  o.occluded_fraction = j.at("occluded_fraction").get<double>();
  // the keys below came with the occlusion ground truth: a record without them is older
  if (j.contains("occlusion_target") && !j.at("occlusion_target").is_null())
    o.occlusion_target = Fraction(j.at("occlusion_target"), "occlusion_target");
  if (j.contains("occluder_kind")) o.occluder_kind = j.at("occluder_kind").get<std::string>();
  if (!j.contains("joint_occlusion")) return m;
  o.has_ground_truth = true;
  for (int i = 0; i < kJointCount; ++i) {
    const int state = JsonInteger<int>(j.at("joint_occlusion").at(i), "joint_occlusion");
    if (state < 0 || state > 3)
      throw std::invalid_argument("'joint_occlusion' values must be 0..3, got " +
                                  std::to_string(state));
    o.joint_occlusion[i] = static_cast<uint8_t>(state);
    o.joint_part_occluded[i] = j.at("joint_part_occluded").at(i).get<float>();
  }
  for (const auto& [name, share] : j.at("part_occluded").items()) {
    const std::optional<BodyPart> part = BodyPartFromName(name);
    if (!part || *part == BodyPart::kNone)
      throw std::invalid_argument("'part_occluded' names no body part: '" + name + "'");
    o.part_occluded[static_cast<int>(*part)] = share.get<float>();
  }
  return m;
}

std::string JointsCsvText(const CameraIntrinsics& intrinsics,
                          const std::vector<FrameMeta>& frames) {
  std::string out =
      "frame,time_s,joint,world_x,world_y,world_z,camera_x,camera_y,camera_z,u,v,visible,"
      "occlusion,part_occluded\n";
  Camera camera;
  camera.intrinsics = intrinsics;
  for (const FrameMeta& m : frames) {
    camera.pose = m.pose;
    const FrameOcclusion& o = m.occlusion;
    for (int j = 0; j < kJointCount; ++j) {
      const Eigen::Vector3d& w = m.joints_world[j];
      const Eigen::Vector3d c = m.pose.WorldToCamera(w);
      Eigen::Vector2d uv;
      const bool in_front = camera.ProjectWorld(w, &uv, nullptr);
      out += std::to_string(m.frame) + "," + Fixed(m.time_s, 6) + "," + std::string(kJointNames[j]);
      for (int k = 0; k < 3; ++k) out += "," + Fixed(w[k], 6);
      for (int k = 0; k < 3; ++k) out += "," + Fixed(c[k], 6);
      // a joint behind the camera has no pixel
      out += in_front ? "," + Fixed(uv.x(), 3) + "," + Fixed(uv.y(), 3) : std::string(",,");
      out += m.visible[j] ? ",1" : ",0";
      // a record without occlusion ground truth leaves both cells empty
      if (o.has_ground_truth) {
        out += ",";
        out += JointOcclusionName(static_cast<JointOcclusion>(o.joint_occlusion[j]));
        out += "," + Fixed(o.joint_part_occluded[j], 4) + "\n";
      } else {
        out += ",,\n";
      }
    }
  }
  return out;
}

void AddFrameLists(const std::vector<FrameMeta>& frames, json* meta) {
  json times = json::array(), occluded = json::array(), targets = json::array(),
       kinds = json::array(), parts = json::array();
  for (const FrameMeta& m : frames) {
    times.push_back(m.time_s);
    occluded.push_back(m.occlusion.occluded_fraction);
    targets.push_back(NumberOrNull(m.occlusion.occlusion_target));
    kinds.push_back(m.occlusion.occluder_kind);
    parts.push_back(PartShares(m.occlusion));
  }
  (*meta)["time_s"] = times;
  (*meta)["occluded_fraction"] = occluded;
  (*meta)["occlusion_target"] = targets;
  (*meta)["occluder_kind"] = kinds;
  (*meta)["part_occluded"] = parts;
}

json OcclusionBlockJson(const std::optional<ScenarioOcclusion>& occlusion) {
  if (!occlusion) return nullptr;
  const ScenarioOcclusion& o = *occlusion;
  const OcclusionTarget& t = o.target;
  json target;
  switch (t.kind) {
    case OcclusionTarget::Kind::kFixed:
      target = {{"distribution", "fixed"}, {"value", t.value}};
      break;
    case OcclusionTarget::Kind::kUniform:
      target = {{"distribution", "uniform"}, {"low", t.low}, {"high", t.high}};
      break;
    case OcclusionTarget::Kind::kNormal:
      target = {{"distribution", "normal"},
                {"mean", t.mean},
                {"std", t.stddev},
                {"low", t.low},
                {"high", t.high}};
      break;
  }
  json kinds = json::array();
  for (OccluderKind k : o.kinds) kinds.push_back(OccluderKindName(k));
  json parts = json::array();
  for (uint8_t p : o.parts) parts.push_back(std::string(kBodyPartNames[p]));
  return {{"target", target},
          {"per", o.per_frame ? "frame" : "sequence"},
          {"parts_as_written", o.part_names},
          {"parts", parts},
          {"kinds", kinds},
          {"tolerance", o.tolerance},
          {"distance_range", {o.distance_min, o.distance_max}},
          {"seed_offset", o.seed_offset}};
}

}  // namespace posecast

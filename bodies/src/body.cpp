#include "posecast/bodies/body.h"

#include <algorithm>
#include <cmath>

namespace posecast {

JointPositions15 Body::GroundTruth(const SkeletonPose& pose) const {
  const std::vector<Eigen::Vector3d> p = mesh.skeleton.JointPositions(pose);
  JointPositions15 out;
  for (int j = 0; j < kJointCount; ++j) {
    const int index = JointIndexFor(static_cast<Joint>(j));
    out[j] = index >= 0 ? p[index] : Eigen::Vector3d::Constant(std::nan(""));
  }
  return out;
}

std::vector<uint8_t> BodyPartsForMesh(const SkinnedMesh& mesh,
                                      const std::array<int, kCanonicalJointCount>& canonical) {
  const Skeleton& sk = mesh.skeleton;
  // part per skeleton joint: the part of the nearest mapped canonical ancestor-or-self
  std::vector<int> canonical_of(sk.joint_count(), -1);
  for (int c = 0; c < kCanonicalJointCount; ++c)
    if (canonical[c] >= 0) canonical_of[canonical[c]] = c;
  std::vector<int> owner(sk.joint_count(), -1);
  for (int j = 0; j < sk.joint_count(); ++j)
    owner[j] =
        canonical_of[j] >= 0 ? canonical_of[j] : (sk.parents[j] >= 0 ? owner[sk.parents[j]] : -1);

  const std::vector<Eigen::Affine3d> rest = sk.GlobalTransforms(sk.RestPose());
  const int hips = canonical[static_cast<int>(CanonicalJoint::kHips)];
  const int lthigh = canonical[static_cast<int>(CanonicalJoint::kLeftThigh)];
  const int rthigh = canonical[static_cast<int>(CanonicalJoint::kRightThigh)];
  const Eigen::Vector3d hip_centre =
      hips >= 0 ? Eigen::Vector3d(rest[hips].translation()) : Eigen::Vector3d::Zero();
  Eigen::Vector3d lateral = Eigen::Vector3d::UnitX();
  double hip_z = hip_centre.z();
  if (lthigh >= 0 && rthigh >= 0) {
    lateral = rest[lthigh].translation() - rest[rthigh].translation();
    hip_z = 0.5 * (rest[lthigh].translation().z() + rest[rthigh].translation().z());
  }

  const std::vector<int> dominant = mesh.DominantJoint();
  std::vector<uint8_t> parts(mesh.vertex_count(), static_cast<uint8_t>(BodyPart::kTorso));
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const int c = owner[dominant[v]];
    if (c < 0) continue;  // above the hips (armature root): torso
    BodyPart part = BodyPartForCanonical(static_cast<CanonicalJoint>(c));
    if (c == static_cast<int>(CanonicalJoint::kHips)) {
      // the bind vertex in world: every joint's G(rest) * inverse_bind is the same normalisation
      const Eigen::Vector3d x = rest[dominant[v]] * (mesh.inverse_bind[dominant[v]] *
                                                     mesh.bind_vertices.col(v).cast<double>());
      if (x.z() < hip_z)
        part = (x - hip_centre).dot(lateral) >= 0 ? BodyPart::kLeftHip : BodyPart::kRightHip;
    }
    parts[v] = static_cast<uint8_t>(part);
  }
  return parts;
}

double RestHeight(const SkinnedMesh& mesh) {
  const std::vector<Eigen::Affine3d> rest =
      mesh.skeleton.GlobalTransforms(mesh.skeleton.RestPose());
  const std::vector<int> dominant = mesh.DominantJoint();
  double lo = INFINITY, hi = -INFINITY;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const int j = dominant[v];
    const double z =
        (rest[j] * (mesh.inverse_bind[j] * mesh.bind_vertices.col(v).cast<double>())).z();
    lo = std::min(lo, z);
    hi = std::max(hi, z);
  }
  return mesh.vertex_count() ? hi - lo : 0.0;
}

RestPoseKind ClassifyRestPose(const Body& body) {
  const Skeleton& sk = body.mesh.skeleton;
  const std::vector<Eigen::Vector3d> p = sk.JointPositions(sk.RestPose());
  double sum = 0;
  int n = 0;
  for (auto [upper, fore] :
       {std::pair{CanonicalJoint::kLeftUpperArm, CanonicalJoint::kLeftForearm},
        std::pair{CanonicalJoint::kRightUpperArm, CanonicalJoint::kRightForearm}}) {
    const int a = body.canonical[static_cast<int>(upper)];
    const int b = body.canonical[static_cast<int>(fore)];
    if (a < 0 || b < 0) continue;
    const Eigen::Vector3d d = (p[b] - p[a]).normalized();
    sum += std::asin(std::clamp(-d.z(), -1.0, 1.0)) * 180.0 / M_PI;
    ++n;
  }
  RestPoseKind kind;
  kind.arm_angle_deg = n ? sum / n : 0;
  kind.name = kind.arm_angle_deg < 20 ? "T-pose" : kind.arm_angle_deg < 65 ? "A-pose" : "arms-down";
  return kind;
}

StatusOr<Body> LoadBody(const std::string& mesh_path, const std::string& map_path,
                        const std::string& maps_folder) {
  Body body;
  POSECAST_ASSIGN_OR_RETURN(body.mesh, LoadSkinnedMesh(mesh_path));
  if (!map_path.empty()) {
    POSECAST_ASSIGN_OR_RETURN(body.map, LoadJointMap(map_path));
  } else {
    POSECAST_ASSIGN_OR_RETURN(std::vector<JointMap> maps, LoadJointMaps(maps_folder));
    auto detected = DetectJointMap(body.mesh.skeleton.joint_names, maps, maps_folder);
    if (!detected.ok()) return detected.status().WithContext(mesh_path);
    body.map = std::move(detected).value();
  }
  auto resolved = ResolveJointMap(body.map, body.mesh.skeleton.joint_names);
  if (!resolved.ok()) return resolved.status().WithContext(mesh_path);
  body.canonical = *resolved;
  body.vertex_part = BodyPartsForMesh(body.mesh, body.canonical);
  return body;
}

}  // namespace posecast

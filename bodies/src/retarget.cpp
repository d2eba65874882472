#include "posecast/bodies/retarget.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "posecast/core/math.h"

namespace posecast {
namespace {

using CJ = CanonicalJoint;
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr int C(CJ j) { return static_cast<int>(j); }

// How step 2 of retarget.h aligns one canonical joint.
struct JointRule {
  int primary = -1;                 // canonical child the bone aims at, -1 for a leaf
  int lateral_left = -1, lateral_right = -1;  // two-vector joints: left minus right
};

JointRule RuleFor(CJ j) {
  JointRule r;
  switch (j) {
    case CJ::kHips: r = {C(CJ::kSpine), C(CJ::kLeftThigh), C(CJ::kRightThigh)}; break;
    case CJ::kSpine: r.primary = C(CJ::kChest); break;
    case CJ::kChest: r = {C(CJ::kNeck), C(CJ::kLeftUpperArm), C(CJ::kRightUpperArm)}; break;
    case CJ::kNeck: r.primary = C(CJ::kHead); break;
    case CJ::kLeftClavicle: r.primary = C(CJ::kLeftUpperArm); break;
    case CJ::kLeftUpperArm: r.primary = C(CJ::kLeftForearm); break;
    case CJ::kLeftForearm: r.primary = C(CJ::kLeftHand); break;
    case CJ::kRightClavicle: r.primary = C(CJ::kRightUpperArm); break;
    case CJ::kRightUpperArm: r.primary = C(CJ::kRightForearm); break;
    case CJ::kRightForearm: r.primary = C(CJ::kRightHand); break;
    case CJ::kLeftThigh: r.primary = C(CJ::kLeftShin); break;
    case CJ::kLeftShin: r.primary = C(CJ::kLeftFoot); break;
    case CJ::kLeftFoot: r.primary = C(CJ::kLeftToe); break;
    case CJ::kRightThigh: r.primary = C(CJ::kRightShin); break;
    case CJ::kRightShin: r.primary = C(CJ::kRightFoot); break;
    case CJ::kRightFoot: r.primary = C(CJ::kRightToe); break;
    default: break;
  }
  return r;
}

// The rotation taking frame (a0, b0) onto frame (a1, b1): a exactly, b as closely as possible.
Quaterniond AlignTwoVectors(const Vector3d& a0, const Vector3d& b0, const Vector3d& a1,
                            const Vector3d& b1) {
  auto frame = [](const Vector3d& a, const Vector3d& b) {
    Matrix3d f;
    f.col(0) = a.normalized();
    f.col(1) = (b - b.dot(f.col(0)) * f.col(0)).normalized();
    f.col(2) = f.col(0).cross(f.col(1));
    return f;
  };
  return Quaterniond(Matrix3d(frame(a1, b1) * frame(a0, b0).transpose())).normalized();
}

Quaterniond Swing(const Vector3d& from, const Vector3d& to) {
  return Quaterniond::FromTwoVectors(from, to);
}

Quaterniond RotationOf(const Eigen::Affine3d& t) { return Quaterniond(t.rotation()).normalized(); }

// The source skeleton evaluated in the posecast world frame.
struct SourceFrame {
  std::vector<Vector3d> position;     // per BVH joint, file units
  std::vector<Quaterniond> rotation;  // per BVH joint, world orientation
};

SourceFrame EvaluateSource(const BvhClip& clip, const BvhPose& pose, const Quaterniond& to_world) {
  const std::vector<Eigen::Isometry3d> g = clip.GlobalTransforms(pose);
  SourceFrame f;
  f.position.reserve(g.size());
  f.rotation.reserve(g.size());
  for (const Eigen::Isometry3d& t : g) {
    f.position.push_back(to_world * t.translation());
    f.rotation.push_back((to_world * Quaterniond(t.rotation())).normalized());
  }
  return f;
}

double LegLength(const std::vector<Vector3d>& p, const std::array<int, kCanonicalJointCount>& idx) {
  double sum = 0;
  int n = 0;
  for (auto [thigh, shin, foot] : {std::array{CJ::kLeftThigh, CJ::kLeftShin, CJ::kLeftFoot},
                                   std::array{CJ::kRightThigh, CJ::kRightShin, CJ::kRightFoot}}) {
    sum += (p[idx[C(shin)]] - p[idx[C(thigh)]]).norm() + (p[idx[C(foot)]] - p[idx[C(shin)]]).norm();
    ++n;
  }
  return sum / n;
}

}  // namespace

StatusOr<RetargetedClip> Retarget(const Body& body, const BvhClip& clip, const JointMap& source_map,
                                  const RetargetOptions& options) {
  if (options.fps < 0 || !std::isfinite(options.fps))
    return InvalidArgumentError("'fps' must be positive (or 0 for the clip's rate), got " +
                                std::to_string(options.fps));
  std::vector<std::string> source_names;
  for (const BvhJoint& j : clip.joints) source_names.push_back(j.name);
  auto src_resolved = ResolveJointMap(source_map, source_names);
  if (!src_resolved.ok()) return src_resolved.status().WithContext(clip.source);
  const std::array<int, kCanonicalJointCount>& src = *src_resolved;
  const std::array<int, kCanonicalJointCount>& dst = body.canonical;

  const Skeleton& sk = body.mesh.skeleton;
  const Quaterniond to_world =
      source_map.up_axis == 'z' ? Quaterniond::Identity() : YUpToZUp();

  // canonical joints driven on both sides
  std::array<bool, kCanonicalJointCount> driven{};
  for (int c = 0; c < kCanonicalJointCount; ++c) driven[c] = src[c] >= 0 && dst[c] >= 0;
  for (int c = 0; c < kCanonicalJointCount; ++c)
    if (CanonicalRequired(static_cast<CJ>(c)) && !driven[c])
      return InvalidArgumentError(clip.source + ": canonical joint '" +
                                  std::string(kCanonicalJointNames[c]) + "' is not mapped");
  std::array<JointRule, kCanonicalJointCount> rules;
  for (int c = 0; c < kCanonicalJointCount; ++c) {
    rules[c] = RuleFor(static_cast<CJ>(c));
    if (rules[c].primary >= 0 && !driven[rules[c].primary]) rules[c].primary = -1;  // e.g. no toe
  }

  // references: the source's added T-pose (cgspeed frame 0) when it has one, else its zero
  // pose; the target's rest pose
  const SourceFrame zero = EvaluateSource(
      clip, clip.has_reference_frame ? clip.FramePose(0) : clip.ZeroPose(), to_world);
  const SkeletonPose rest_pose = sk.RestPose();
  const std::vector<Eigen::Affine3d> rest = sk.GlobalTransforms(rest_pose);
  std::vector<Vector3d> rest_p(sk.joint_count());
  std::vector<Quaterniond> rest_q(sk.joint_count());
  for (int j = 0; j < sk.joint_count(); ++j) {
    rest_p[j] = rest[j].translation();
    rest_q[j] = RotationOf(rest[j]);
  }
  auto target_vec = [&](int from, int to) { return rest_p[dst[to]] - rest_p[dst[from]]; };
  auto source_vec = [&](const SourceFrame& f, int from, int to) {
    return f.position[src[to]] - f.position[src[from]];
  };

  // C_j: the rotation taking the target's rest bone onto the source's reference bone
  std::array<Quaterniond, kCanonicalJointCount> align;
  if (clip.has_reference_frame) {
    // an added T-pose: align onto the ideal T-pose in the source's body frame, so that every
    // naming of a capture gives the same alignment whatever its own bone directions
    auto body_frame = [&](const Vector3d& left_minus_right) {
      Vector3d left = left_minus_right;
      left.z() = 0;
      left.normalize();
      Matrix3d f;
      f.col(0) = left.cross(Vector3d::UnitZ());  // forward
      f.col(1) = left;
      f.col(2) = Vector3d::UnitZ();
      return f;
    };
    const Matrix3d source_frame =
        body_frame(source_vec(zero, C(CJ::kRightThigh), C(CJ::kLeftThigh)));
    const Matrix3d target_frame =
        body_frame(target_vec(C(CJ::kRightThigh), C(CJ::kLeftThigh)));
    const Quaterniond heading(Matrix3d(source_frame * target_frame.transpose()));
    const Vector3d left = source_frame.col(1), up = Vector3d::UnitZ();
    for (int c = 0; c < kCanonicalJointCount; ++c) {
      align[c] = heading;
      Vector3d ideal = Vector3d::Zero();
      switch (static_cast<CJ>(c)) {
        case CJ::kLeftUpperArm: case CJ::kLeftForearm: ideal = left; break;
        case CJ::kRightUpperArm: case CJ::kRightForearm: ideal = -left; break;
        case CJ::kLeftThigh: case CJ::kLeftShin: case CJ::kRightThigh: case CJ::kRightShin:
          ideal = -up;
          break;
        default: break;
      }
      if (driven[c] && ideal.squaredNorm() > 0 && rules[c].primary >= 0)
        align[c] = Swing(target_vec(c, rules[c].primary), ideal);
    }
    // hands hang on from their forearms
    align[C(CJ::kLeftHand)] = align[C(CJ::kLeftForearm)];
    align[C(CJ::kRightHand)] = align[C(CJ::kRightForearm)];
  } else {
    // no declared reference: align onto the zero pose's own bones
    for (int c = 0; c < kCanonicalJointCount; ++c) {
      align[c] = Quaterniond::Identity();
      if (!driven[c]) continue;
      const JointRule& r = rules[c];
      if (r.lateral_left >= 0) {
        align[c] = AlignTwoVectors(target_vec(c, r.primary),
                                   target_vec(r.lateral_right, r.lateral_left),
                                   source_vec(zero, c, r.primary),
                                   source_vec(zero, r.lateral_right, r.lateral_left));
      } else if (r.primary >= 0) {
        align[c] = Swing(target_vec(c, r.primary), source_vec(zero, c, r.primary));
      } else {
        // a leaf inherits the alignment of its nearest driven ancestor
        std::optional<CJ> p = CanonicalParent(static_cast<CJ>(c));
        while (p && !driven[C(*p)]) p = CanonicalParent(*p);
        if (p) align[c] = align[C(*p)];
      }
    }
  }

  // skeleton joint -> driven canonical joint
  std::vector<int> canonical_of(sk.joint_count(), -1);
  for (int c = 0; c < kCanonicalJointCount; ++c)
    if (driven[c]) canonical_of[dst[c]] = c;
  const int hips = dst[C(CJ::kHips)];

  const double scale =
      LegLength(rest_p, dst) / LegLength(EvaluateSource(clip, clip.ZeroPose(), to_world).position, src);
  if (!(scale > 0) || !std::isfinite(scale))
    return InvalidArgumentError(clip.source + ": degenerate leg length in the zero pose");

  // output times
  RetargetedClip out;
  out.source = clip.source;
  out.naming = source_map.name;
  out.fps = options.fps > 0 ? options.fps : clip.rate_hz();
  out.metres_per_source_unit = scale;
  const double end = options.end_s >= 0 ? std::min(options.end_s, clip.duration_s()) : clip.duration_s();
  if (options.start_s < 0 || options.start_s > end)
    return InvalidArgumentError(clip.source + ": 'start_s' must lie in [0, " + std::to_string(end) +
                                "], got " + std::to_string(options.start_s));
  const int frames = static_cast<int>(std::floor((end - options.start_s) * out.fps + 1e-9)) + 1;

  std::vector<Vector3d> hips_world(frames);
  Vector3d first_mid = Vector3d::Zero();
  out.poses.resize(frames);
  out.times_s.resize(frames);
  std::vector<Quaterniond> world_q(sk.joint_count());
  const Quaterniond root_parent_q = RotationOf(sk.root_parent);
  for (int f = 0; f < frames; ++f) {
    const double t = options.start_s + f / out.fps;
    out.times_s[f] = f / out.fps;
    const SourceFrame s = EvaluateSource(clip, clip.SamplePose(t), to_world);
    SkeletonPose& pose = out.poses[f];
    pose = rest_pose;
    for (int j = 0; j < sk.joint_count(); ++j) {
      const int parent = sk.parents[j];
      const Quaterniond parent_q = parent >= 0 ? world_q[parent] : root_parent_q;
      const int c = canonical_of[j];
      if (c < 0) {
        world_q[j] = (parent_q * rest_pose.rotation[j]).normalized();
        continue;
      }
      const Quaterniond delta = s.rotation[src[c]] * zero.rotation[src[c]].conjugate();
      Quaterniond rot;
      world_q[j] = (delta * align[c] * rest_q[j]).normalized();
      pose.rotation[j] = (parent_q.conjugate() * world_q[j]).normalized();
    }
    // the hips go where they put the midpoint of the hip joints on the source's, a point every
    // naming places alike (root joints sit at different heights in different namings)
    const Vector3d source_mid =
        0.5 * (s.position[src[C(CJ::kLeftThigh)]] + s.position[src[C(CJ::kRightThigh)]]);
    const std::vector<Vector3d> p = sk.JointPositions(pose);
    const Vector3d hips_to_mid =
        0.5 * (p[dst[C(CJ::kLeftThigh)]] + p[dst[C(CJ::kRightThigh)]]) - p[hips];
    hips_world[f] = scale * source_mid - hips_to_mid;
    if (f == 0) first_mid = scale * source_mid;
  }

  // step 3: offsets in the world, then the hips' local translation that realises them
  Vector3d offset = Vector3d::Zero();
  if (options.centre_start) offset.head<2>() = -first_mid.head<2>();
  auto place_hips = [&](SkeletonPose& pose, const Vector3d& world) {
    const int parent = sk.parents[hips];
    const Eigen::Affine3d parent_g = parent >= 0 ? sk.GlobalTransforms(pose)[parent] : sk.root_parent;
    pose.translation[hips] = parent_g.inverse() * world;
  };
  for (int f = 0; f < frames; ++f) place_hips(out.poses[f], hips_world[f] + offset);
  if (options.place_on_floor) {
    std::vector<double> contact(frames, INFINITY);
    for (int f = 0; f < frames; ++f) {
      const std::vector<Vector3d> p = sk.JointPositions(out.poses[f]);
      for (CJ foot : {CJ::kLeftFoot, CJ::kRightFoot, CJ::kLeftToe, CJ::kRightToe}) {
        const int j = dst[C(foot)];
        if (j >= 0) contact[f] = std::min(contact[f], p[j].z() - rest_p[j].z());
      }
    }
    std::vector<double> sorted = contact;
    const size_t k = static_cast<size_t>(0.05 * (frames - 1));
    std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
    offset.z() -= sorted[k];
    for (int f = 0; f < frames; ++f) place_hips(out.poses[f], hips_world[f] + offset);
  }
  out.joints.reserve(frames);
  for (int f = 0; f < frames; ++f) out.joints.push_back(body.GroundTruth(out.poses[f]));
  return out;
}

StatusOr<RetargetedClip> RetargetFile(const Body& body, const std::string& bvh_path,
                                      const RetargetOptions& options, const std::string& maps_folder) {
  POSECAST_ASSIGN_OR_RETURN(BvhClip clip, LoadBvh(bvh_path));
  POSECAST_ASSIGN_OR_RETURN(std::vector<JointMap> maps, LoadJointMaps(maps_folder));
  std::vector<std::string> names;
  for (const BvhJoint& j : clip.joints) names.push_back(j.name);
  auto map = DetectJointMap(names, maps);
  if (!map.ok()) return map.status().WithContext(bvh_path);
  return Retarget(body, clip, *map, options);
}

}  // namespace posecast

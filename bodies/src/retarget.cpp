#include "posecast/bodies/retarget.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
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
  int primary = -1;                           // canonical child the bone aims at, -1 for a leaf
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

// Which joint plays each canonical joint on either side, and how step 2 aligns it.
struct Correspondence {
  std::array<int, kCanonicalJointCount> src;  // canonical joint -> BVH joint, -1 when unmapped
  std::array<int, kCanonicalJointCount> dst;  // canonical joint -> skeleton joint, likewise
  std::array<bool, kCanonicalJointCount> driven{};  // mapped on both sides
  std::array<JointRule, kCanonicalJointCount> rules;
};

StatusOr<Correspondence> Correspond(const Body& body, const BvhClip& clip,
                                    const JointMap& source_map) {
  std::vector<std::string> source_names;
  for (const BvhJoint& j : clip.joints) source_names.push_back(j.name);
  auto src_resolved = ResolveJointMap(source_map, source_names);
  if (!src_resolved.ok()) return src_resolved.status().WithContext(clip.source);
  Correspondence k;
  k.src = *src_resolved;
  k.dst = body.canonical;
  for (int c = 0; c < kCanonicalJointCount; ++c) k.driven[c] = k.src[c] >= 0 && k.dst[c] >= 0;
  for (int c = 0; c < kCanonicalJointCount; ++c)
    if (CanonicalRequired(static_cast<CJ>(c)) && !k.driven[c])
      return InvalidArgumentError(clip.source + ": canonical joint '" +
                                  std::string(kCanonicalJointNames[c]) + "' is not mapped");
  for (int c = 0; c < kCanonicalJointCount; ++c) {
    k.rules[c] = RuleFor(static_cast<CJ>(c));
    if (k.rules[c].primary >= 0 && !k.driven[k.rules[c].primary])
      k.rules[c].primary = -1;  // e.g. no toe
  }
  return k;
}

// Step 1's references: the source's added T-pose (cgspeed frame 0) when it has one, else its
// zero pose; the target's rest pose.
struct References {
  SourceFrame zero;                 // the source's reference pose
  SkeletonPose rest_pose;           // the target's
  std::vector<Vector3d> rest_p;     // per skeleton joint, world position in the rest pose
  std::vector<Quaterniond> rest_q;  // per skeleton joint, world orientation in the rest pose
};

References EvaluateReferences(const BvhClip& clip, const Skeleton& sk,
                              const Quaterniond& to_world) {
  References r;
  r.zero = EvaluateSource(clip, clip.has_reference_frame ? clip.FramePose(0) : clip.ZeroPose(),
                          to_world);
  r.rest_pose = sk.RestPose();
  const std::vector<Eigen::Affine3d> rest = sk.GlobalTransforms(r.rest_pose);
  r.rest_p.resize(sk.joint_count());
  r.rest_q.resize(sk.joint_count());
  for (int j = 0; j < sk.joint_count(); ++j) {
    r.rest_p[j] = rest[j].translation();
    r.rest_q[j] = RotationOf(rest[j]);
  }
  return r;
}

// bones between two canonical joints: the target's in its rest pose, the source's in a frame
Vector3d TargetBone(const Correspondence& k, const References& r, int from, int to) {
  return r.rest_p[k.dst[to]] - r.rest_p[k.dst[from]];
}
Vector3d SourceBone(const Correspondence& k, const SourceFrame& f, int from, int to) {
  return f.position[k.src[to]] - f.position[k.src[from]];
}

// C_j of step 2 per canonical joint: the rotation taking the target's rest bone onto the
// source's reference bone
using Alignment = std::array<Quaterniond, kCanonicalJointCount>;

// An added T-pose: align onto the ideal T-pose in the source's body frame, so that every
// naming of a capture gives the same alignment whatever its own bone directions.
Alignment AlignOntoIdealTPose(const Correspondence& k, const References& r) {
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
      body_frame(SourceBone(k, r.zero, C(CJ::kRightThigh), C(CJ::kLeftThigh)));
  const Matrix3d target_frame = body_frame(TargetBone(k, r, C(CJ::kRightThigh), C(CJ::kLeftThigh)));
  const Quaterniond heading(Matrix3d(source_frame * target_frame.transpose()));
  const Vector3d left = source_frame.col(1), up = Vector3d::UnitZ();
  Alignment align;
  for (int c = 0; c < kCanonicalJointCount; ++c) {
    align[c] = heading;
    Vector3d ideal = Vector3d::Zero();
    switch (static_cast<CJ>(c)) {
      case CJ::kLeftUpperArm:
      case CJ::kLeftForearm: ideal = left; break;
      case CJ::kRightUpperArm:
      case CJ::kRightForearm: ideal = -left; break;
      case CJ::kLeftThigh:
      case CJ::kLeftShin:
      case CJ::kRightThigh:
      case CJ::kRightShin: ideal = -up; break;
      default: break;
    }
    if (k.driven[c] && ideal.squaredNorm() > 0 && k.rules[c].primary >= 0)
      align[c] = Swing(TargetBone(k, r, c, k.rules[c].primary), ideal);
  }
  // hands hang on from their forearms
  align[C(CJ::kLeftHand)] = align[C(CJ::kLeftForearm)];
  align[C(CJ::kRightHand)] = align[C(CJ::kRightForearm)];
  return align;
}

// No declared reference: align onto the zero pose's own bones.
Alignment AlignOntoZeroPose(const Correspondence& k, const References& r) {
  Alignment align;
  for (int c = 0; c < kCanonicalJointCount; ++c) {
    align[c] = Quaterniond::Identity();
    if (!k.driven[c]) continue;
    const JointRule& rule = k.rules[c];
    if (rule.lateral_left >= 0) {
      align[c] = AlignTwoVectors(TargetBone(k, r, c, rule.primary),
                                 TargetBone(k, r, rule.lateral_right, rule.lateral_left),
                                 SourceBone(k, r.zero, c, rule.primary),
                                 SourceBone(k, r.zero, rule.lateral_right, rule.lateral_left));
    } else if (rule.primary >= 0) {
      align[c] = Swing(TargetBone(k, r, c, rule.primary), SourceBone(k, r.zero, c, rule.primary));
    } else {
      // a leaf inherits the alignment of its nearest driven ancestor
      std::optional<CJ> p = CanonicalParent(static_cast<CJ>(c));
      while (p && !k.driven[C(*p)]) p = CanonicalParent(*p);
      if (p) align[c] = align[C(*p)];
    }
  }
  return align;
}

// Steps 1 to 4 for one clip and body once their joints are matched: the references, the
// alignments and the scale are fixed; then any source frame gives a pose of the target.
class Retargeter {
 public:
  Retargeter(const Skeleton& sk, const BvhClip& clip, const Correspondence& k,
             const Quaterniond& to_world)
      : sk_(sk),
        clip_(clip),
        k_(k),
        to_world_(to_world),
        ref_(EvaluateReferences(clip, sk, to_world)),
        align_(clip.has_reference_frame ? AlignOntoIdealTPose(k, ref_)
                                        : AlignOntoZeroPose(k, ref_)),
        canonical_of_(sk.joint_count(), -1),
        world_q_(sk.joint_count()) {
    // skeleton joint -> driven canonical joint
    for (int c = 0; c < kCanonicalJointCount; ++c)
      if (k_.driven[c]) canonical_of_[k_.dst[c]] = c;
  }

  // step 4's metres per source unit: the ratio of leg lengths, target rest vs source zero pose
  double LegScale() const {
    return LegLength(ref_.rest_p, k_.dst) /
           LegLength(EvaluateSource(clip_, clip_.ZeroPose(), to_world_).position, k_.src);
  }

  // the source at time t seconds of the clip, in the world frame
  SourceFrame SourceAt(double t) const {
    return EvaluateSource(clip_, clip_.SamplePose(t), to_world_);
  }

  // step 3: the target's pose for a source frame, its translations the rest pose's
  SkeletonPose Rotations(const SourceFrame& s) {
    const Quaterniond root_parent_q = RotationOf(sk_.root_parent);
    SkeletonPose pose = ref_.rest_pose;
    for (int j = 0; j < sk_.joint_count(); ++j) {
      const int parent = sk_.parents[j];
      const Quaterniond parent_q = parent >= 0 ? world_q_[parent] : root_parent_q;
      const int c = canonical_of_[j];
      if (c < 0) {
        world_q_[j] = (parent_q * ref_.rest_pose.rotation[j]).normalized();
        continue;
      }
      const Quaterniond delta = s.rotation[k_.src[c]] * ref_.zero.rotation[k_.src[c]].conjugate();
      world_q_[j] = (delta * align_[c] * ref_.rest_q[j]).normalized();
      pose.rotation[j] = (parent_q.conjugate() * world_q_[j]).normalized();
    }
    return pose;
  }

  // Step 4: the hips go where they put the midpoint of the hip joints on the source's, a point
  // every naming places alike (root joints sit at different heights in different namings).
  // The source's midpoint, in source units:
  Vector3d SourceHipMidpoint(const SourceFrame& s) const {
    return 0.5 * (s.position[k_.src[C(CJ::kLeftThigh)]] + s.position[k_.src[C(CJ::kRightThigh)]]);
  }
  // and the target's, from its hips:
  Vector3d HipsToMidpoint(const SkeletonPose& pose) const {
    const std::vector<Vector3d> p = sk_.JointPositions(pose);
    return 0.5 * (p[k_.dst[C(CJ::kLeftThigh)]] + p[k_.dst[C(CJ::kRightThigh)]]) - p[hips()];
  }

  // the hips' local translation that puts them at `world`
  void PlaceHips(const Vector3d& world, SkeletonPose* pose) const {
    const int parent = sk_.parents[hips()];
    const Eigen::Affine3d parent_g =
        parent >= 0 ? sk_.GlobalTransforms(*pose)[parent] : sk_.root_parent;
    pose->translation[hips()] = parent_g.inverse() * world;
  }

  // the 5th percentile over poses of the lowest foot's height above its rest height
  double FootContactHeight(const std::vector<SkeletonPose>& poses) const {
    const int frames = static_cast<int>(poses.size());
    std::vector<double> contact(frames, INFINITY);
    for (int f = 0; f < frames; ++f) {
      const std::vector<Vector3d> p = sk_.JointPositions(poses[f]);
      for (CJ foot : {CJ::kLeftFoot, CJ::kRightFoot, CJ::kLeftToe, CJ::kRightToe}) {
        const int j = k_.dst[C(foot)];
        if (j >= 0) contact[f] = std::min(contact[f], p[j].z() - ref_.rest_p[j].z());
      }
    }
    const size_t k = static_cast<size_t>(0.05 * (frames - 1));
    std::nth_element(contact.begin(), contact.begin() + k, contact.end());
    return contact[k];
  }

 private:
  int hips() const { return k_.dst[C(CJ::kHips)]; }

  const Skeleton& sk_;
  const BvhClip& clip_;
  const Correspondence k_;
  const Quaterniond to_world_;
  const References ref_;
  const Alignment align_;
  std::vector<int> canonical_of_;     // skeleton joint -> driven canonical joint, else -1
  std::vector<Quaterniond> world_q_;  // per skeleton joint, scratch of Rotations()
};

// The clip's first captured frame must stand in the world: with a wrong up_axis in the joint
// map the body would lie on the floor for the whole clip. The head must be above the feet,
// within 60 degrees of the vertical. (The zero pose is no guide: some namings' zero pose is
// upside down, their root rotation righting it in every frame.)
Status CheckUpright(const BvhClip& clip, const Correspondence& k, const JointMap& map,
                    const Quaterniond& to_world) {
  const int head = k.src[C(CJ::kHead)], left = k.src[C(CJ::kLeftFoot)],
            right = k.src[C(CJ::kRightFoot)];
  if (head < 0 || left < 0 || right < 0) return Status::Ok();
  const std::vector<Vector3d> p =
      EvaluateSource(clip, clip.FramePose(clip.first_frame()), to_world).position;
  const Vector3d up = p[head] - 0.5 * (p[left] + p[right]);
  if (up.z() > 0.5 * up.norm()) return Status::Ok();
  const char other = map.up_axis == 'z' ? 'y' : 'z';
  char angle[64];
  std::snprintf(angle, sizeof angle, "%.0f",
                std::acos(std::clamp(up.z() / std::max(up.norm(), 1e-12), -1.0, 1.0)) * 180 / M_PI);
  return InvalidArgumentError(clip.source + ": with joint map '" + map.name + "' (up_axis " +
                              map.up_axis +
                              ") the clip's first frame does not stand: its "
                              "head is " +
                              angle +
                              " degrees from straight above its feet; the "
                              "map's up_axis is probably wrong (try up_axis: " +
                              other + ")");
}

// the output frames from start_s to end_s (or the clip's end) at fps
StatusOr<int> OutputFrameCount(const BvhClip& clip, const RetargetOptions& options, double fps) {
  const double end =
      options.end_s >= 0 ? std::min(options.end_s, clip.duration_s()) : clip.duration_s();
  if (options.start_s < 0 || options.start_s > end)
    return InvalidArgumentError(clip.source + ": 'start_s' must lie in [0, " + std::to_string(end) +
                                "], got " + std::to_string(options.start_s));
  return static_cast<int>(std::floor((end - options.start_s) * fps + 1e-9)) + 1;
}

}  // namespace

StatusOr<RetargetedClip> Retarget(const Body& body, const BvhClip& clip, const JointMap& source_map,
                                  const RetargetOptions& options) {
  if (options.fps < 0 || !std::isfinite(options.fps))
    return InvalidArgumentError("'fps' must be positive (or 0 for the clip's rate), got " +
                                std::to_string(options.fps));
  POSECAST_ASSIGN_OR_RETURN(const Correspondence k, Correspond(body, clip, source_map));
  const Quaterniond to_world = source_map.up_axis == 'z' ? Quaterniond::Identity() : YUpToZUp();
  Retargeter retargeter(body.mesh.skeleton, clip, k, to_world);
  const double scale = retargeter.LegScale();
  if (!(scale > 0) || !std::isfinite(scale))
    return InvalidArgumentError(clip.source + ": degenerate leg length in the zero pose");
  POSECAST_RETURN_IF_ERROR(CheckUpright(clip, k, source_map, to_world));

  RetargetedClip out;
  out.source = clip.source;
  out.naming = source_map.name;
  out.fps = options.fps > 0 ? options.fps : clip.rate_hz();
  out.metres_per_source_unit = scale;
  POSECAST_ASSIGN_OR_RETURN(const int frames, OutputFrameCount(clip, options, out.fps));
  std::vector<Vector3d> hips_world(frames);
  Vector3d first_mid = Vector3d::Zero();
  out.poses.resize(frames);
  out.times_s.resize(frames);
  for (int f = 0; f < frames; ++f) {
    const double t = options.start_s + f / out.fps;
    out.times_s[f] = f / out.fps;
    const SourceFrame s = retargeter.SourceAt(t);
    out.poses[f] = retargeter.Rotations(s);
    const Vector3d source_mid = retargeter.SourceHipMidpoint(s);
    hips_world[f] = scale * source_mid - retargeter.HipsToMidpoint(out.poses[f]);
    if (f == 0) first_mid = scale * source_mid;
  }

  // step 4's offsets in the world, then the hips' local translation that realises them
  Vector3d offset = Vector3d::Zero();
  if (options.centre_start) offset.head<2>() = -first_mid.head<2>();
  for (int f = 0; f < frames; ++f) retargeter.PlaceHips(hips_world[f] + offset, &out.poses[f]);
  if (options.place_on_floor) {
    offset.z() -= retargeter.FootContactHeight(out.poses);
    for (int f = 0; f < frames; ++f) retargeter.PlaceHips(hips_world[f] + offset, &out.poses[f]);
  }
  out.joints.reserve(frames);
  for (int f = 0; f < frames; ++f) out.joints.push_back(body.GroundTruth(out.poses[f]));
  return out;
}

StatusOr<RetargetedClip> RetargetFile(const Body& body, const std::string& bvh_path,
                                      const RetargetOptions& options,
                                      const std::string& maps_folder) {
  POSECAST_ASSIGN_OR_RETURN(BvhClip clip, LoadBvh(bvh_path));
  POSECAST_ASSIGN_OR_RETURN(std::vector<JointMap> maps, LoadJointMaps(maps_folder));
  std::vector<std::string> names;
  for (const BvhJoint& j : clip.joints) names.push_back(j.name);
  auto map = DetectJointMap(names, maps, maps_folder);
  if (!map.ok()) return map.status().WithContext(bvh_path);
  return Retarget(body, clip, *map, options);
}

}  // namespace posecast

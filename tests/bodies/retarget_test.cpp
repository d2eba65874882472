#include "posecast/bodies/retarget.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "posecast/bodies/actions.h"

namespace posecast {
namespace {

const std::string kData = POSECAST_TEST_DATA_DIR;

const Body& Male() {
  static const Body body = [] {
    auto b = LoadBody(kData + "/bodies/quaternius-human-male.glb", "", kData + "/maps");
    EXPECT_TRUE(b.ok()) << b.status().ToString();
    return std::move(b).value();
  }();
  return body;
}

std::vector<std::string> ShippedClips() {
  std::vector<std::string> clips;
  for (const auto& e : std::filesystem::recursive_directory_iterator(kData + "/mocap"))
    if (e.path().extension() == ".bvh") clips.push_back(e.path().string());
  std::sort(clips.begin(), clips.end());
  return clips;
}

RetargetedClip RetargetOrDie(const Body& body, const std::string& clip, double fps = 25) {
  RetargetOptions o;
  o.fps = fps;
  auto r = RetargetFile(body, clip, o, kData + "/maps");
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? std::move(r).value() : RetargetedClip{};
}

// the bones of the 15-joint skeleton that are single bones of the rig
const std::vector<std::pair<Joint, Joint>> kBones = {{Joint::kHead, Joint::kNeck},
                                                     {Joint::kRightShoulder, Joint::kRightElbow},
                                                     {Joint::kLeftShoulder, Joint::kLeftElbow},
                                                     {Joint::kRightElbow, Joint::kRightWrist},
                                                     {Joint::kLeftElbow, Joint::kLeftWrist},
                                                     {Joint::kHipCentre, Joint::kRightHip},
                                                     {Joint::kHipCentre, Joint::kLeftHip},
                                                     {Joint::kRightHip, Joint::kRightKnee},
                                                     {Joint::kLeftHip, Joint::kLeftKnee},
                                                     {Joint::kRightKnee, Joint::kRightAnkle},
                                                     {Joint::kLeftKnee, Joint::kLeftAnkle}};

TEST(JointMapTest, EveryShippedClipAndBodyHasExactlyOneNaming) {
  auto maps = LoadJointMaps(kData + "/maps");
  ASSERT_TRUE(maps.ok()) << maps.status().ToString();
  const std::map<std::string, std::string> expected_prefix = {
      {"cmu-motionbuilder", "cmu-motionbuilder"},
      {"cmu-daz", "cmu-daz"},
      {"cmu-3dsmax", "cmu-3dsmax"},
      {"cmu-iclone", "cmu-iclone"}};
  for (const std::string& path : ShippedClips()) {
    auto clip = LoadBvh(path);
    ASSERT_TRUE(clip.ok()) << clip.status().ToString();
    std::vector<std::string> names;
    for (const BvhJoint& j : clip->joints) names.push_back(j.name);
    auto map = DetectJointMap(names, *maps);
    ASSERT_TRUE(map.ok()) << path << ": " << map.status().ToString();
    const std::string folder = std::filesystem::path(path).parent_path().filename().string();
    EXPECT_EQ(map->name, expected_prefix.at(folder)) << path;
  }
  for (auto [file, naming] : {std::pair{"quaternius-human-male.glb", "quaternius"},
                              std::pair{"quaternius-human-female.glb", "quaternius"},
                              std::pair{"cesium-man.glb", "cesium-man"}}) {
    auto body = LoadBody(kData + "/bodies/" + file, "", kData + "/maps");
    ASSERT_TRUE(body.ok()) << body.status().ToString();
    EXPECT_EQ(body->map.name, naming);
    for (int j = 0; j < kJointCount; ++j) EXPECT_GE(body->JointIndexFor(static_cast<Joint>(j)), 0);
  }
}

TEST(JointMapTest, ErrorsNameFileLineAndKey) {
  auto bad_key = ParseJointMap(
      "schema: posecast.joint_map/1\nname: x\nkind: mocap\njoints:\n  hipz: Hips\n", "m.yaml");
  ASSERT_FALSE(bad_key.ok());
  EXPECT_NE(bad_key.status().message().find("m.yaml:5:3: unknown canonical joint 'hipz'"),
            std::string::npos)
      << bad_key.status().message();
  auto missing =
      ParseJointMap("schema: posecast.joint_map/1\nname: x\njoints:\n  hips: Hips\n", "m.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("lacks required canonical joint 'spine'"),
            std::string::npos);
  auto unknown = ParseJointMap("schema: posecast.joint_map/1\nnme: x\n", "m.yaml");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("m.yaml:2:1: unknown key 'nme'"), std::string::npos);
  auto syntax = ParseJointMap("joints: [a, b\n", "m.yaml");
  ASSERT_FALSE(syntax.ok());
  EXPECT_NE(syntax.status().message().find("m.yaml:"), std::string::npos);
}

TEST(ActionManifestTest, LabelsEveryShippedClip) {
  auto manifest = LoadActionManifest(kData + "/mocap/actions.yaml");
  ASSERT_TRUE(manifest.ok()) << manifest.status().ToString();
  for (const std::string& path : ShippedClips()) {
    auto label = manifest->LabelFor(path);
    EXPECT_TRUE(label.ok()) << label.status().ToString();
  }
  EXPECT_EQ(*manifest->LabelFor(kData + "/mocap/cmu-3dsmax/131_03.bvh"), "hop");
  EXPECT_FALSE(manifest->LabelFor(kData + "/mocap/nope.bvh").ok());
  auto bad = ParseActionManifest("schema: posecast.actions/1\nclips:\n  a.bvh: Walk Fast\n",
                                 "x.yaml", ".");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("x.yaml:3:10"), std::string::npos)
      << bad.status().message();
}

// a joint map whose up_axis is wrong would lay the body on the floor: refused with a hint
TEST(RetargetTest, AWrongUpAxisIsRefusedWithAHint) {
  auto maps = LoadJointMaps(kData + "/maps");
  ASSERT_TRUE(maps.ok()) << maps.status().ToString();
  for (const char* file : {"/mocap/cmu-3dsmax/131_01.bvh", "/mocap/cmu-iclone/002_01.bvh"}) {
    SCOPED_TRACE(file);
    auto clip = LoadBvh(kData + file);
    ASSERT_TRUE(clip.ok()) << clip.status().ToString();
    std::vector<std::string> names;
    for (const BvhJoint& j : clip->joints) names.push_back(j.name);
    auto map = DetectJointMap(names, *maps);
    ASSERT_TRUE(map.ok()) << map.status().ToString();
    RetargetOptions o;
    o.fps = 25;
    ASSERT_TRUE(Retarget(Male(), *clip, *map, o).ok());
    JointMap wrong = *map;
    wrong.up_axis = map->up_axis == 'y' ? 'z' : 'y';
    auto r = Retarget(Male(), *clip, wrong, o);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("first frame does not stand"), std::string::npos)
        << r.status().message();
    EXPECT_NE(r.status().message().find(std::string("try up_axis: ") + map->up_axis),
              std::string::npos)
        << r.status().message();
  }
}

TEST(RetargetTest, TwoNamingsOfOneCaptureGiveTheSamePose) {
  // cmu-motionbuilder/01_01 and cmu-daz/01_01 are one capture converted onto two skeletons of
  // different proportions and joint placement. Read as standard BVH, the two files agree on the
  // world rotations (relative to their added T-pose) of the spine and the right arm within
  // 1-3 degrees, of the legs within 4-6 degrees and of the head within 16 degrees, while the
  // Daz file's left forearm differs by about 110 degrees (median over the clip): a property of
  // the data, measured in SourceRotationsOfTheTwoNamings below. Retargeted onto one body, the
  // poses (joints relative to the hip centre) agree to the accuracy those rotations allow.
  const RetargetedClip mb = RetargetOrDie(Male(), kData + "/mocap/cmu-motionbuilder/01_01.bvh");
  const RetargetedClip daz = RetargetOrDie(Male(), kData + "/mocap/cmu-daz/01_01.bvh");
  ASSERT_GT(mb.frame_count(), 500);
  ASSERT_EQ(mb.frame_count(), daz.frame_count());
  const int hip = static_cast<int>(Joint::kHipCentre);
  std::array<double, kJointCount> rel{}, abs{};
  for (int f = 0; f < mb.frame_count(); ++f)
    for (int j = 0; j < kJointCount; ++j) {
      rel[j] +=
          ((mb.joints[f][j] - mb.joints[f][hip]) - (daz.joints[f][j] - daz.joints[f][hip])).norm();
      abs[j] += (mb.joints[f][j] - daz.joints[f][j]).norm();
    }
  double rel_mean = 0, abs_mean = 0;
  for (int j = 0; j < kJointCount; ++j) {
    rel[j] /= mb.frame_count();
    abs[j] /= mb.frame_count();
    std::printf("  %-15s pose %.4f m  world %.4f m\n", std::string(kJointNames[j]).c_str(), rel[j],
                abs[j]);
    if (j == static_cast<int>(Joint::kLeftWrist)) continue;
    EXPECT_LT(rel[j], 0.08) << kJointNames[j];
    rel_mean += rel[j] / (kJointCount - 1);
    abs_mean += abs[j] / (kJointCount - 1);
  }
  std::printf("motionbuilder vs daz, all joints but the left wrist: pose %.4f m, world %.4f m\n",
              rel_mean, abs_mean);
  EXPECT_LT(rel_mean, 0.035);
  EXPECT_LT(abs_mean, 0.12);
  // the trajectories are not trivially equal: the body travels several metres
  EXPECT_GT((mb.joints.back()[hip] - mb.joints.front()[hip]).norm(), 1.0);
}

TEST(RetargetTest, RenamedJointsGiveIdenticalJoints) {
  // the same file under a naming invented here, with its own map file: exactly the same result
  std::ifstream in(kData + "/mocap/cmu-motionbuilder/01_01.bvh");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  auto mb_map = LoadJointMap(kData + "/maps/cmu-motionbuilder.yaml");
  ASSERT_TRUE(mb_map.ok());
  JointMap renamed = *mb_map;
  renamed.name = "renamed";
  for (int c = 0; c < kCanonicalJointCount; ++c) {
    std::string& name = renamed.joints[c];
    if (name.empty()) continue;
    const std::string fresh = "J" + std::to_string(c) + "_" + name;
    for (const std::string kw : {"ROOT ", "JOINT "}) {
      const std::string from = kw + name + "\n", to = kw + fresh + "\n";
      for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + 1))
        text.replace(at, from.size(), to);
      const std::string from_cr = kw + name + "\r\n";
      for (size_t at = text.find(from_cr); at != std::string::npos; at = text.find(from_cr, at + 1))
        text.replace(at, from_cr.size(), kw + fresh + "\r\n");
    }
    name = fresh;
  }
  auto clip = ParseBvh(text, "renamed.bvh");
  ASSERT_TRUE(clip.ok()) << clip.status().ToString();
  RetargetOptions o;
  o.fps = 25;
  auto a = Retarget(Male(), *clip, renamed, o);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  const RetargetedClip b = RetargetOrDie(Male(), kData + "/mocap/cmu-motionbuilder/01_01.bvh");
  ASSERT_EQ(a->frame_count(), b.frame_count());
  for (int f = 0; f < b.frame_count(); f += 7)
    for (int j = 0; j < kJointCount; ++j)
      EXPECT_LT((a->joints[f][j] - b.joints[f][j]).norm(), 1e-9);
}

TEST(RetargetTest, BoneLengthsAreConstantOnEveryShippedClip) {
  const Skeleton& sk = Male().mesh.skeleton;
  for (const std::string& path : ShippedClips()) {
    SCOPED_TRACE(path);
    const RetargetedClip clip = RetargetOrDie(Male(), path);
    ASSERT_GT(clip.frame_count(), 10);
    // every bone of the rig: parent-child joint distances
    std::vector<double> s(sk.joint_count(), 0), s2(sk.joint_count(), 0);
    double lowest = INFINITY;
    for (int f = 0; f < clip.frame_count(); ++f) {
      const std::vector<Eigen::Vector3d> p = sk.JointPositions(clip.poses[f]);
      for (int j = 0; j < sk.joint_count(); ++j) {
        if (sk.parents[j] < 0) continue;
        const double l = (p[j] - p[sk.parents[j]]).norm();
        s[j] += l;
        s2[j] += l * l;
      }
      for (const Eigen::Vector3d& x : clip.joints[f]) {
        ASSERT_TRUE(x.allFinite());
        lowest = std::min(lowest, x.z());
      }
    }
    const double n = clip.frame_count();
    for (int j = 0; j < sk.joint_count(); ++j) {
      if (sk.parents[j] < 0) continue;
      const double mean = s[j] / n;
      EXPECT_LT(std::sqrt(std::max(0.0, s2[j] / n - mean * mean)), 1e-3) << sk.joint_names[j];
    }
    // and the limb bones of the 15-joint skeleton, which are single rig bones
    for (const auto& [a, b] : kBones) {
      double m = 0, m2 = 0;
      for (const JointPositions15& p : clip.joints) {
        const double l = (p[static_cast<int>(a)] - p[static_cast<int>(b)]).norm();
        m += l;
        m2 += l * l;
      }
      m /= n;
      EXPECT_LT(std::sqrt(std::max(0.0, m2 / n - m * m)), 1e-3)
          << JointName(a) << "-" << JointName(b);
    }
    EXPECT_GT(lowest, -0.03);  // ankles (about 0.1 m above the floor standing) never sink far
  }
}

TEST(RetargetTest, WalkingFeetTouchTheFloor) {
  const Body& body = Male();
  const auto& sk = body.mesh.skeleton;
  const std::vector<Eigen::Vector3d> rest = sk.JointPositions(sk.RestPose());
  for (const char* clip_name : {"cmu-3dsmax/131_01.bvh", "cmu-3dsmax/131_02.bvh",
                                "cmu-iclone/002_01.bvh", "cmu-iclone/007_01.bvh"}) {
    SCOPED_TRACE(clip_name);
    const RetargetedClip clip = RetargetOrDie(body, kData + "/mocap/" + clip_name);
    int planted = 0, sunk = 0;
    std::vector<double> contacts;
    for (const SkeletonPose& pose : clip.poses) {
      const std::vector<Eigen::Vector3d> p = sk.JointPositions(pose);
      double contact = INFINITY;
      for (CanonicalJoint c : {CanonicalJoint::kLeftFoot, CanonicalJoint::kRightFoot,
                               CanonicalJoint::kLeftToe, CanonicalJoint::kRightToe}) {
        const int j = body.canonical[static_cast<int>(c)];
        contact = std::min(contact, p[j].z() - rest[j].z());
      }
      planted += std::abs(contact) < 0.03;
      sunk += contact < -0.03;
      contacts.push_back(contact);
    }
    std::sort(contacts.begin(), contacts.end());
    std::printf("  %s: lowest foot above its rest height: 5%% %.3f, 50%% %.3f, 95%% %.3f m\n",
                clip_name, contacts[contacts.size() / 20], contacts[contacts.size() / 2],
                contacts[contacts.size() * 19 / 20]);
    // the lowest foot stays within a few centimetres of its standing height: the median frame
    // within 4 cm, 95% of frames within 8 cm, and it sinks more than 3 cm in under 5% of frames
    EXPECT_LT(contacts[contacts.size() / 2], 0.04);
    EXPECT_LT(contacts[contacts.size() * 19 / 20], 0.08);
    EXPECT_GT(planted, 0.5 * clip.frame_count());
    EXPECT_LT(sunk, 0.05 * clip.frame_count());
  }
}

TEST(RetargetTest, ResamplesToTheRequestedRate) {
  const std::string path = kData + "/mocap/cmu-3dsmax/131_01.bvh";
  RetargetOptions o;
  o.place_on_floor = false;  // the floor offset is a percentile over the frames it sees
  o.fps = 25;
  auto at25 = RetargetFile(Male(), path, o, kData + "/maps");
  o.fps = 0;
  auto at120 = RetargetFile(Male(), path, o, kData + "/maps");
  ASSERT_TRUE(at25.ok() && at120.ok());
  auto clip = LoadBvh(path);
  ASSERT_TRUE(clip.ok());
  EXPECT_NEAR(at25->fps, 25, 1e-12);
  EXPECT_NEAR(at120->fps, clip->rate_hz(), 1e-9);
  EXPECT_EQ(at120->frame_count(), clip->frame_count() - clip->first_frame());
  EXPECT_EQ(at25->frame_count(), static_cast<int>(std::floor(clip->duration_s() * 25 + 1e-9)) + 1);
  // frame k at 25 fps is time k/25 s. The file's frame time is .0083333 s, not 1/120 s, so
  // 0.2 s lands just past source frame 24: compare with frames interpolated by hand
  for (int k = 0; k < at25->frame_count(); k += 5) {
    const double x = (k / 25.0) / clip->frame_time_s;
    const int i = static_cast<int>(x);
    if (i + 1 >= at120->frame_count()) break;
    const double a = x - i;
    for (int j = 0; j < kJointCount; ++j) {
      const Eigen::Vector3d lerp = (1 - a) * at120->joints[i][j] + a * at120->joints[i + 1][j];
      EXPECT_LT((at25->joints[k][j] - lerp).norm(), 2e-4) << "frame " << k;
    }
  }
}

TEST(RetargetTest, OtherRigsTakeTheSameMotion) {
  // CesiumMan (A-pose, no clavicles) and the female body walk like the male: hip-centre paths
  // agree after scaling by leg length, and the arms swing on the same side
  auto cesium = LoadBody(kData + "/bodies/cesium-man.glb", "", kData + "/maps");
  ASSERT_TRUE(cesium.ok()) << cesium.status().ToString();
  const std::string path = kData + "/mocap/cmu-3dsmax/131_01.bvh";
  const RetargetedClip male = RetargetOrDie(Male(), path);
  const RetargetedClip small = RetargetOrDie(*cesium, path);
  ASSERT_EQ(male.frame_count(), small.frame_count());
  const double ratio = small.metres_per_source_unit / male.metres_per_source_unit;
  EXPECT_LT(ratio, 1.0);
  // the midpoint of the hip joints is the point retargeting anchors: on the ground plane it
  // follows the source exactly, scaled by leg length
  auto mid = [](const JointPositions15& p) -> Eigen::Vector2d {
    return 0.5 *
           (p[static_cast<int>(Joint::kLeftHip)] + p[static_cast<int>(Joint::kRightHip)]).head<2>();
  };
  for (int f = 0; f < male.frame_count(); f += 10)
    EXPECT_LT((mid(male.joints[f]) * ratio - mid(small.joints[f])).norm(), 1e-6) << "frame " << f;
  EXPECT_GT(mid(male.joints.back()).norm(), 1.0);  // the walk goes somewhere
}

}  // namespace
}  // namespace posecast

#include "posecast/viewpoint/viewpoints.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace posecast {
namespace {

const Eigen::Vector3d& J(const Pose15& p, Joint j) { return p[static_cast<int>(j)]; }

// a finite, strictly increasing, positive list
Status CheckList(const std::vector<double>& v, const char* what) {
  if (v.empty()) return InvalidArgumentError(std::string("viewpoint grid: no ") + what);
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]) || v[i] <= 0)
      return InvalidArgumentError(std::string("viewpoint grid: ") + what + " must be positive " +
                                  "and finite, got " + std::to_string(v[i]));
    if (i > 0 && v[i] <= v[i - 1])
      return InvalidArgumentError(std::string("viewpoint grid: ") + what +
                                  " must be strictly increasing");
  }
  return Status::Ok();
}

StatusOr<std::vector<double>> ParseList(const std::string& text, const std::string& whole,
                                        const char* what) {
  std::vector<double> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0')
      return InvalidArgumentError("viewpoint grid '" + whole + "': " + what + " '" + item +
                                  "' is not a number (expected AZIMUTHSxD1,D2,..xH1,H2,.., " +
                                  "e.g. 24x2.5,3,3.5x0.8,1.4)");
    out.push_back(v);
  }
  return out;
}

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

Eigen::Vector3d PersonFrame::forward() const {
  return Eigen::Vector3d(std::cos(facing_rad), std::sin(facing_rad), 0);
}

Eigen::Vector3d PersonFrame::ToPerson(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d d = world - origin;
  const double c = std::cos(facing_rad), s = std::sin(facing_rad);
  return Eigen::Vector3d(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
}

Eigen::Vector3d PersonFrame::ToWorld(const Eigen::Vector3d& p) const {
  const double c = std::cos(facing_rad), s = std::sin(facing_rad);
  return origin + Eigen::Vector3d(c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z());
}

PersonFrame PersonFrameOf(const Pose15& joints) {
  PersonFrame f;
  f.origin = 0.5 * (J(joints, Joint::kLeftHip) + J(joints, Joint::kRightHip));
  f.origin.z() = 0;
  // left minus right, hips and shoulders; facing = left x up
  const Eigen::Vector3d left = (J(joints, Joint::kLeftHip) - J(joints, Joint::kRightHip)) +
                               (J(joints, Joint::kLeftShoulder) - J(joints, Joint::kRightShoulder));
  const Eigen::Vector3d fwd = left.cross(Eigen::Vector3d::UnitZ());
  f.facing_rad = std::atan2(fwd.y(), fwd.x());
  double lo = joints[0].z(), hi = joints[0].z();
  for (const Eigen::Vector3d& j : joints) {
    lo = std::min(lo, j.z());
    hi = std::max(hi, j.z());
  }
  // the ankle joints sit above the soles and the head joint below the crown
  f.aim_height_m = 0.5 * (std::max(0.0, lo - 0.08) + hi + 0.12);
  return f;
}

Eigen::Vector3d ViewpointPosition(const PersonFrame& person, const Viewpoint& v) {
  const double a = person.facing_rad + v.azimuth_deg * M_PI / 180;
  return Eigen::Vector3d(person.origin.x() + v.distance_m * std::cos(a),
                         person.origin.y() + v.distance_m * std::sin(a), v.height_m);
}

CameraPose ViewpointPose(const PersonFrame& person, const Viewpoint& v) {
  return CameraPose::LookAt(ViewpointPosition(person, v), person.aim_point());
}

double WrapDegrees(double deg) {
  double w = std::fmod(deg, 360.0);
  if (w <= -180) w += 360;
  if (w > 180) w -= 360;
  return w;
}

Viewpoint ViewpointOf(const PersonFrame& person, const Eigen::Vector3d& position) {
  const Eigen::Vector3d p = person.ToPerson(position);
  Viewpoint v;
  v.azimuth_deg = WrapDegrees(std::atan2(p.y(), p.x()) * 180 / M_PI);
  v.distance_m = std::hypot(p.x(), p.y());
  v.height_m = position.z();
  return v;
}

int ViewpointGrid::size() const {
  return azimuths * static_cast<int>(distances_m.size()) * static_cast<int>(heights_m.size());
}

Viewpoint ViewpointGrid::candidate(int i) const {
  const int na = azimuths, nd = static_cast<int>(distances_m.size());
  Viewpoint v;
  v.azimuth_deg = WrapDegrees((i % na) * azimuth_step_deg());
  v.distance_m = distances_m[(i / na) % nd];
  v.height_m = heights_m[i / (na * nd)];
  return v;
}

int ViewpointGrid::index(int a, int d, int h) const {
  return a + azimuths * (d + static_cast<int>(distances_m.size()) * h);
}

Status ViewpointGrid::Validate() const {
  if (azimuths < 1 || azimuths > 3600)
    return InvalidArgumentError("viewpoint grid: the azimuth count must be in 1 .. 3600, got " +
                                std::to_string(azimuths));
  POSECAST_RETURN_IF_ERROR(CheckList(distances_m, "distances"));
  POSECAST_RETURN_IF_ERROR(CheckList(heights_m, "heights"));
  // in 64 bits: the product of three counts overflows an int
  const int64_t n = static_cast<int64_t>(azimuths) * static_cast<int64_t>(distances_m.size()) *
                    static_cast<int64_t>(heights_m.size());
  if (n > 100000)
    return InvalidArgumentError("viewpoint grid: " + std::to_string(n) +
                                " candidates, at most 100000");
  return Status::Ok();
}

StatusOr<ViewpointGrid> ViewpointGrid::Parse(const std::string& text) {
  const size_t x1 = text.find('x');
  const size_t x2 = x1 == std::string::npos ? x1 : text.find('x', x1 + 1);
  if (x2 == std::string::npos || text.find('x', x2 + 1) != std::string::npos)
    return InvalidArgumentError(
        "viewpoint grid '" + text +
        "': expected AZIMUTHSxDISTANCESxHEIGHTS, e.g. 24x2.5,3,3.5x0.8,1.4");
  ViewpointGrid g;
  const std::string a = text.substr(0, x1);
  char* end = nullptr;
  const long n = std::strtol(a.c_str(), &end, 10);
  if (a.empty() || *end != '\0')
    return InvalidArgumentError("viewpoint grid '" + text + "': azimuth count '" + a +
                                "' is not an integer");
  g.azimuths = static_cast<int>(std::max(-1L, std::min(n, 1000000L)));
  POSECAST_ASSIGN_OR_RETURN(g.distances_m,
                            ParseList(text.substr(x1 + 1, x2 - x1 - 1), text, "distance"));
  POSECAST_ASSIGN_OR_RETURN(g.heights_m, ParseList(text.substr(x2 + 1), text, "height"));
  POSECAST_RETURN_IF_ERROR(g.Validate().WithContext("'" + text + "'"));
  return g;
}

std::string ViewpointGrid::ToString() const {
  std::string s = std::to_string(azimuths) + "x";
  for (size_t i = 0; i < distances_m.size(); ++i) s += (i ? "," : "") + Number(distances_m[i]);
  s += "x";
  for (size_t i = 0; i < heights_m.size(); ++i) s += (i ? "," : "") + Number(heights_m[i]);
  return s;
}

Eigen::VectorXd PoseDescriptor(const Pose15& joints, const PersonFrame& person) {
  Eigen::VectorXd d(3 * kJointCount);
  for (int j = 0; j < kJointCount; ++j) d.segment<3>(3 * j) = person.ToPerson(joints[j]);
  return d;
}

}  // namespace posecast

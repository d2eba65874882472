// Private helpers shared by the Assimp loaders of bodies/: scene metadata and file axes.
#pragma once

#include <assimp/scene.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>

#include "posecast/core/math.h"

namespace posecast {
namespace assimp_frames {

inline bool MetadataNumber(const aiScene* scene, const char* key, double* value) {
  if (scene->mMetaData == nullptr) return false;
  for (unsigned i = 0; i < scene->mMetaData->mNumProperties; ++i) {
    if (std::string(scene->mMetaData->mKeys[i].C_Str()) != key) continue;
    const aiMetadataEntry& e = scene->mMetaData->mValues[i];
    switch (e.mType) {
      case AI_INT32: *value = *static_cast<const int32_t*>(e.mData); return true;
      case AI_UINT64:
        *value = static_cast<double>(*static_cast<const uint64_t*>(e.mData));
        return true;
      case AI_FLOAT: *value = *static_cast<const float*>(e.mData); return true;
      case AI_DOUBLE: *value = *static_cast<const double*>(e.mData); return true;
      default: return false;
    }
  }
  return false;
}

inline Eigen::Vector3d SignedAxis(double axis, double sign) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  v[std::clamp(static_cast<int>(axis), 0, 2)] = sign < 0 ? -1.0 : 1.0;
  return v;
}

// rotation from the file's axes to posecast's Z-up frame. Assimp hands glTF and COLLADA over
// Y up; FBX keeps the file's axes and records them as metadata.
inline Eigen::Matrix3d FileToZUp(const aiScene* scene) {
  double up = 1, up_sign = 1, coord = 0, coord_sign = 1;
  if (!MetadataNumber(scene, "UpAxis", &up)) return YUpToZUp().toRotationMatrix();
  MetadataNumber(scene, "UpAxisSign", &up_sign);
  MetadataNumber(scene, "CoordAxis", &coord);
  MetadataNumber(scene, "CoordAxisSign", &coord_sign);
  const Eigen::Vector3d u = SignedAxis(up, up_sign);
  Eigen::Vector3d x = SignedAxis(coord, coord_sign);
  if (std::abs(x.dot(u)) > 0.5) x = u.unitOrthogonal();
  // rows are the file axes that become world x, y, z
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = u.cross(x).transpose();
  r.row(2) = u.transpose();
  return r;
}

}  // namespace assimp_frames
}  // namespace posecast

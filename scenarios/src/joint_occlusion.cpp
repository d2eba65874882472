// The names of JointOcclusion (simulation.h), as joints.csv, meta.json and the occlusion summary
// write them.
#include "posecast/scenarios/simulation.h"

namespace posecast {

const char* JointOcclusionName(JointOcclusion o) {
  switch (o) {
    case JointOcclusion::kVisible: return "visible";
    case JointOcclusion::kOccluder: return "occluder";
    case JointOcclusion::kSelf: return "self";
    case JointOcclusion::kOutOfView: return "out_of_view";
  }
  return "unknown";
}

}  // namespace posecast

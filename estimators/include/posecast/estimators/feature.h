// One front door for the depth-frame features (VISH, the global VFH, AGEX): models, caches and
// the evaluate command treat them alike through FeatureExtractor.
//
// A feature is named by a spec string, "NAME" or "NAME:key=value;key=value;...", e.g.
// "VISH:splits=3x2;shape_w=8". Keys (defaults in brackets):
//   every feature (pre-processing, Sec. 2.2.1):
//     region        world box "xmin,ymin,zmin,xmax,ymax,zmax" in metres, or "none"   [none]
//     outlier_k     neighbours of Eq. (2.3)-(2.4); 0 = no outlier removal            [50]
//     outlier_sigma threshold in standard deviations                                  [1]
//     outlier_rule  "upper" (PCL's rule) or "two_sided" (see OutlierRule)             [upper]
//     outlier_search "kdtree" (PCL's k-d tree, exact) or "window" (the organised image's
//                   pixel windows, NeighbourSearch::kImageWindow)                     [window]
//     outlier_window half-width of the window in pixels                                [5]
//   VISH: splits (HierarchyParams, "3x2", "3x2/2x2", "6") [3x2]; normals ("k16", "r0.03")
//         [k16]; shape_w [8]; vfh_f4 (0/1, fill VFH's distance component) [1]; frame_normals
//         (0/1: normals once per frame from pixel windows instead of a k-d tree per node) [1];
//         normals_window (its half-width in pixels) [3]; shape_relative (0/1: shape windows
//         relative to each node centroid's range, ComputeShapeFeature's `relative`) [0];
//         occlude_leaf (the occluded VISH of Sec. 4.4.1: -1 = none, or the leaf k in
//         [0, leaves - 1], leaves = the nodes of the last level of splits, 6 for 3x2, counted
//         in node order; its points are removed after pre-processing, VishParams) [-1]
//   VFH:  normals [k16]; vfh_f4 [1]
//   AGEX: extrema [5]; edge_m [0.1]
// spec() gives every key in a fixed order with values that parse back to the same numbers, so
// it can go into a cache key or a model file and recreate the extractor; shape_relative and
// occlude_leaf are written only when not at their defaults, so the spec of every extractor
// without them is the same as before they existed.
//
// The organised-image path (outlier_search=window; for VISH frame_normals=1) is the default of a
// spec since spec() began to write outlier_search and frame_normals always; the k-d tree path
// of the dissertation's set-up is "outlier_search=kdtree;frame_normals=0". Specs written before
// omitted both keys when they were kdtree / 0, so a stored spec without them means the k-d tree
// path: ModelFeatureSpec (pose_model.h) reads model files that way (LegacyFeatureParams), and
// feature caches are keyed by the full spec, so an old cache entry is simply not found. The
// parameter structs (OutlierRemovalParams, VishParams) keep the k-d tree as their default:
// unlike a spec's extractor they also take clouds without pixel indices.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "posecast/core/camera.h"
#include "posecast/core/status.h"
#include "posecast/estimators/agex.h"
#include "posecast/estimators/point_cloud.h"
#include "posecast/estimators/preprocessing.h"
#include "posecast/estimators/vfh.h"
#include "posecast/estimators/vish.h"

namespace posecast {

/// The features MakeFeatureExtractor knows.
enum class FeatureKind { kVish, kVfh, kAgex };
/// "VISH", "VFH" or "AGEX".
const char* FeatureName(FeatureKind kind);

/// A feature named by its spec text, parsed once: the kind, and its "key=value;..." parameters
/// as given (checked when an extractor is made from it).
struct FeatureSpec {
  FeatureKind kind = FeatureKind::kVish;
  std::string params;  ///< "" = every key at its default

  /// Parses "NAME" or "NAME:key=value;..." (NAME case-insensitive: "VISH", "vfh").
  static StatusOr<FeatureSpec> Parse(const std::string& text);
  /// The same from the name and the parameters apart (a model file keeps them apart).
  static StatusOr<FeatureSpec> FromName(const std::string& name, std::string params = "");
  /// "VISH", "VFH" or "AGEX".
  const char* name() const { return FeatureName(kind); }
  /// "NAME" or "NAME:params"; Parse(ToString()) gives this spec back.
  std::string ToString() const;
};

/// A fixed-length feature of one depth frame.
class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;

  /// "VISH", "VFH" or "AGEX".
  virtual std::string name() const = 0;
  /// Length of every vector Extract returns.
  virtual int dimension() const = 0;
  /// The canonical spec (see the file comment); MakeFeatureExtractor(spec()) is equivalent.
  virtual std::string spec() const = 0;
  /// spec() parsed: the kind and every parameter, canonical.
  FeatureSpec feature_spec() const;

  /// The pre-processing this extractor applies before its feature.
  const PreprocessParams& preprocess() const { return preprocess_; }

  /// Depth frame -> world point cloud -> pre-processing (Sec. 2.2.1) -> feature.
  StatusOr<Eigen::VectorXf> Extract(const DepthImage& input) const;
  /// The same, with `kept` (when not null) describing the pre-processed cloud the feature was
  /// taken from.
  StatusOr<Eigen::VectorXf> Extract(const DepthImage& input, CloudSummary* kept) const;

  /// Threads one Extract / ExtractFromCloud call may use inside (0 = DefaultThreadCount(),
  /// default 1): VISH's organised-image pre-processing, frame normals and nodes. The vector
  /// is the same for any count. Not part of the spec.
  void set_threads(int threads) { threads_ = threads; }
  int threads() const { return threads_; }
  /// The feature of an already pre-processed world-frame cloud seen by `camera`.
  virtual StatusOr<Eigen::VectorXf> ExtractFromCloud(const PointCloud& cloud,
                                                     const Camera& camera) const = 0;

 protected:
  explicit FeatureExtractor(PreprocessParams preprocess) : preprocess_(std::move(preprocess)) {}
  /// The spec keys of the pre-processing, "region=...;outlier_k=...;...".
  std::string PreprocessSpec() const;

 private:
  PreprocessParams preprocess_;
  int threads_ = 1;
};

/// The parameters of a spec written before the organised-image path became the default, with
/// the keys it then left out made explicit: "outlier_search=kdtree" when no outlier_search is
/// given, and for VISH "frame_normals=0" when no frame_normals is given. Specs written since
/// name both, so this leaves them as they are.
std::string LegacyFeatureParams(FeatureKind kind, const std::string& params);

/// The names MakeFeatureExtractor knows: {"VISH", "VFH", "AGEX"}.
std::vector<std::string> FeatureExtractorNames();

/// An extractor from a spec; unknown keys and bad values are errors naming the key and what
/// was expected.
StatusOr<std::unique_ptr<FeatureExtractor>> MakeFeatureExtractor(const FeatureSpec& spec);
/// FeatureSpec::Parse ("NAME" or "NAME:key=value;...", names case-insensitive), then the above.
StatusOr<std::unique_ptr<FeatureExtractor>> MakeFeatureExtractor(const std::string& spec);

/// Typed constructors; fail on invalid parameters.
StatusOr<std::unique_ptr<FeatureExtractor>> MakeVishExtractor(const PreprocessParams& pre,
                                                              const VishParams& params);
StatusOr<std::unique_ptr<FeatureExtractor>> MakeVfhExtractor(const PreprocessParams& pre,
                                                             const VfhParams& params);
StatusOr<std::unique_ptr<FeatureExtractor>> MakeAgexExtractor(const PreprocessParams& pre,
                                                              const AgexParams& params);

}  // namespace posecast

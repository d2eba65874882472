#include "posecast/estimators/feature.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

namespace posecast {
namespace {

// shortest text that parses back to the same float
std::string FloatText(float x) {
  char buf[32];
  for (int precision = 6; precision <= 9; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, x);
    if (std::strtof(buf, nullptr) == x) break;
  }
  return buf;
}

std::string DoubleText(double x) {
  char buf[40];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

using KeyValues = std::map<std::string, std::string>;

StatusOr<KeyValues> SplitParams(const std::string& name, const std::string& params) {
  KeyValues kv;
  std::stringstream ss(params);
  std::string item;
  while (std::getline(ss, item, ';')) {
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      return InvalidArgumentError("feature '" + name + "': parameter '" + item +
                                  "' is not key=value");
    }
    const std::string key = item.substr(0, eq);
    if (kv.count(key)) {
      return InvalidArgumentError("feature '" + name + "': key '" + key + "' given twice");
    }
    kv[key] = item.substr(eq + 1);
  }
  return kv;
}

// Takes keys out of a KeyValues map, turning bad values into errors that name the key.
class Params {
 public:
  Params(std::string name, KeyValues kv) : name_(std::move(name)), kv_(std::move(kv)) {}

  Status Int(const std::string& key, int lo, int hi, int* out) {
    auto it = kv_.find(key);
    if (it == kv_.end()) return Status::Ok();
    char* end = nullptr;
    const long v = std::strtol(it->second.c_str(), &end, 10);
    if (it->second.empty() || *end != '\0' || v < lo || v > hi) {
      return Error(key, it->second,
                   "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    *out = static_cast<int>(v);
    kv_.erase(it);
    return Status::Ok();
  }
  Status Double(const std::string& key, double lo, double hi, double* out) {
    auto it = kv_.find(key);
    if (it == kv_.end()) return Status::Ok();
    char* end = nullptr;
    const double v = std::strtod(it->second.c_str(), &end);
    if (it->second.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
      return Error(key, it->second, "a number in [" + DoubleText(lo) + ", " + DoubleText(hi) + "]");
    }
    *out = v;
    kv_.erase(it);
    return Status::Ok();
  }
  // the raw text, or nullptr when absent
  const std::string* Text(const std::string& key) {
    auto it = kv_.find(key);
    if (it == kv_.end()) return nullptr;
    taken_.push_back(it->second);
    kv_.erase(it);
    return &taken_.back();
  }
  Status Error(const std::string& key, const std::string& value, const std::string& expected) {
    return InvalidArgumentError("feature '" + name_ + "': key '" + key + "' = '" + value +
                                "', expected " + expected);
  }
  Status Wrap(const std::string& key, const Status& s) {
    if (s.ok()) return s;
    return InvalidArgumentError("feature '" + name_ + "': key '" + key + "': " + s.message());
  }
  // any key left over is unknown
  Status Finish(const std::string& known) {
    if (kv_.empty()) return Status::Ok();
    return InvalidArgumentError("feature '" + name_ + "': unknown key '" + kv_.begin()->first +
                                "', expected one of " + known);
  }

 private:
  std::string name_;
  KeyValues kv_;
  std::vector<std::string> taken_;
};

Status ParsePreprocess(Params* p, PreprocessParams* pre) {
  if (const std::string* region = p->Text("region")) {
    if (*region == "none") {
      pre->region.reset();
    } else {
      float v[6];
      int n = 0;
      std::stringstream ss(*region);
      std::string item;
      bool ok = true;
      while (std::getline(ss, item, ',')) {
        char* end = nullptr;
        const float x = std::strtof(item.c_str(), &end);
        if (n >= 6 || item.empty() || *end != '\0' || !std::isfinite(x)) {
          ok = false;
          break;
        }
        v[n++] = x;
      }
      if (!ok || n != 6 || v[0] > v[3] || v[1] > v[4] || v[2] > v[5]) {
        return p->Error("region", *region,
                        "'none' or six numbers xmin,ymin,zmin,xmax,ymax,zmax (metres, world) "
                        "with min <= max");
      }
      pre->region = WorldBox{Eigen::Vector3f(v[0], v[1], v[2]), Eigen::Vector3f(v[3], v[4], v[5])};
    }
  }
  int k = pre->remove_outliers ? pre->outliers.mean_k : 0;
  POSECAST_RETURN_IF_ERROR(p->Int("outlier_k", 0, 10000, &k));
  pre->remove_outliers = k > 0;
  if (k > 0) pre->outliers.mean_k = k;
  POSECAST_RETURN_IF_ERROR(p->Double("outlier_sigma", 0.0, 1e6, &pre->outliers.stddev_mult));
  if (const std::string* rule = p->Text("outlier_rule")) {
    if (*rule == "upper") {
      pre->outliers.rule = OutlierRule::kUpperTail;
    } else if (*rule == "two_sided") {
      pre->outliers.rule = OutlierRule::kTwoSided;
    } else {
      return p->Error("outlier_rule", *rule, "'upper' or 'two_sided'");
    }
  }
  if (const std::string* search = p->Text("outlier_search")) {
    if (*search == "kdtree") {
      pre->outliers.search = NeighbourSearch::kKdTree;
    } else if (*search == "window") {
      pre->outliers.search = NeighbourSearch::kImageWindow;
    } else {
      return p->Error("outlier_search", *search, "'kdtree' or 'window'");
    }
  }
  POSECAST_RETURN_IF_ERROR(p->Int("outlier_window", 1, 50, &pre->outliers.window_px));
  return Status::Ok();
}

Status ParseVfh(Params* p, VfhParams* vfh) {
  if (const std::string* normals = p->Text("normals")) {
    auto parsed = NormalParams::Parse(*normals);
    if (!parsed.ok()) return p->Wrap("normals", parsed.status());
    vfh->normals = *parsed;
  }
  int f4 = vfh->fill_distance_component ? 1 : 0;
  POSECAST_RETURN_IF_ERROR(p->Int("vfh_f4", 0, 1, &f4));
  vfh->fill_distance_component = f4 == 1;
  return Status::Ok();
}

std::string VfhSpec(const VfhParams& vfh) {
  return "normals=" + vfh.normals.ToString() +
         ";vfh_f4=" + (vfh.fill_distance_component ? "1" : "0");
}

class VishExtractor final : public FeatureExtractor {
 public:
  VishExtractor(PreprocessParams pre, VishParams params)
      : FeatureExtractor(std::move(pre)), params_(std::move(params)) {}
  std::string name() const override { return "VISH"; }
  int dimension() const override { return params_.Dimension(); }
  std::string spec() const override {
    std::string s = "VISH:" + PreprocessSpec() + ";splits=" + params_.hierarchy.ToString() + ";" +
                    VfhSpec(params_.vfh) + ";shape_w=" + std::to_string(params_.shape_w);
    // always explicit: the default changed (see the file comment of feature.h)
    s += params_.frame_normals
             ? ";frame_normals=1;normals_window=" + std::to_string(params_.normals_window_px)
             : std::string(";frame_normals=0");
    if (params_.shape_relative) s += ";shape_relative=1";  // absent = the dissertation's
    // absent = not occluded, so the specs of every other extractor stay as they were
    if (params_.occlude_leaf >= 0) s += ";occlude_leaf=" + std::to_string(params_.occlude_leaf);
    return s;
  }
  StatusOr<Eigen::VectorXf> ExtractFromCloud(const PointCloud& cloud,
                                             const Camera& camera) const override {
    return ComputeVish(cloud, camera, params_, threads());
  }

 private:
  VishParams params_;
};

class VfhExtractor final : public FeatureExtractor {
 public:
  VfhExtractor(PreprocessParams pre, VfhParams params)
      : FeatureExtractor(std::move(pre)), params_(std::move(params)) {}
  std::string name() const override { return "VFH"; }
  int dimension() const override { return kVfhBins; }
  std::string spec() const override { return "VFH:" + PreprocessSpec() + ";" + VfhSpec(params_); }
  StatusOr<Eigen::VectorXf> ExtractFromCloud(const PointCloud& cloud,
                                             const Camera& camera) const override {
    return ComputeVfh(cloud.points, camera.pose.centre.cast<float>(), params_);
  }

 private:
  VfhParams params_;
};

class AgexExtractor final : public FeatureExtractor {
 public:
  AgexExtractor(PreprocessParams pre, AgexParams params)
      : FeatureExtractor(std::move(pre)), params_(params) {}
  std::string name() const override { return "AGEX"; }
  int dimension() const override { return params_.Dimension(); }
  std::string spec() const override {
    return "AGEX:" + PreprocessSpec() + ";extrema=" + std::to_string(params_.num_extrema) +
           ";edge_m=" + FloatText(params_.edge_max_m);
  }
  StatusOr<Eigen::VectorXf> ExtractFromCloud(const PointCloud& cloud,
                                             const Camera& camera) const override {
    return ComputeAgex(cloud, params_);
  }

 private:
  AgexParams params_;
};

}  // namespace

StatusOr<Eigen::VectorXf> FeatureExtractor::Extract(const DepthImage& input) const {
  return Extract(input, nullptr);
}

StatusOr<Eigen::VectorXf> FeatureExtractor::Extract(const DepthImage& input,
                                                    CloudSummary* kept) const {
  POSECAST_ASSIGN_OR_RETURN(PointCloud cloud, DepthToPointCloud(input));
  POSECAST_ASSIGN_OR_RETURN(PointCloud pre, Preprocess(cloud, preprocess_, threads_));
  if (kept) *kept = SummariseCloud(pre);
  POSECAST_ASSIGN_OR_RETURN(Eigen::VectorXf f, ExtractFromCloud(pre, input.camera));
  if (f.size() != dimension()) {
    return InternalError(name() + ": produced " + std::to_string(f.size()) + " values, expected " +
                         std::to_string(dimension()));
  }
  return f;
}

std::string FeatureExtractor::PreprocessSpec() const {
  std::string s = "region=";
  if (preprocess_.region) {
    const WorldBox& b = *preprocess_.region;
    s += FloatText(b.min.x()) + "," + FloatText(b.min.y()) + "," + FloatText(b.min.z()) + "," +
         FloatText(b.max.x()) + "," + FloatText(b.max.y()) + "," + FloatText(b.max.z());
  } else {
    s += "none";
  }
  s +=
      ";outlier_k=" + std::to_string(preprocess_.remove_outliers ? preprocess_.outliers.mean_k : 0);
  s += ";outlier_sigma=" + DoubleText(preprocess_.outliers.stddev_mult);
  s += ";outlier_rule=";
  s += preprocess_.outliers.rule == OutlierRule::kUpperTail ? "upper" : "two_sided";
  // always explicit: the default changed (see the file comment of feature.h)
  s += preprocess_.outliers.search == NeighbourSearch::kImageWindow
           ? ";outlier_search=window;outlier_window=" +
                 std::to_string(preprocess_.outliers.window_px)
           : std::string(";outlier_search=kdtree");
  return s;
}

std::string LegacyFeatureParams(FeatureKind kind, const std::string& params) {
  // a key counts when it starts an item: at the start or after ';'
  const auto has = [&](const std::string& key) {
    for (size_t at = params.find(key + "="); at != std::string::npos;
         at = params.find(key + "=", at + 1))
      if (at == 0 || params[at - 1] == ';') return true;
    return false;
  };
  std::string out = params;
  const auto add = [&](const std::string& item) { out += (out.empty() ? "" : ";") + item; };
  if (!has("outlier_search")) add("outlier_search=kdtree");
  if (kind == FeatureKind::kVish && !has("frame_normals")) add("frame_normals=0");
  return out;
}

std::vector<std::string> FeatureExtractorNames() { return {"VISH", "VFH", "AGEX"}; }

StatusOr<std::unique_ptr<FeatureExtractor>> MakeVishExtractor(const PreprocessParams& pre,
                                                              const VishParams& params) {
  POSECAST_RETURN_IF_ERROR(pre.Validate());
  POSECAST_RETURN_IF_ERROR(params.Validate());
  return std::unique_ptr<FeatureExtractor>(new VishExtractor(pre, params));
}

StatusOr<std::unique_ptr<FeatureExtractor>> MakeVfhExtractor(const PreprocessParams& pre,
                                                             const VfhParams& params) {
  POSECAST_RETURN_IF_ERROR(pre.Validate());
  POSECAST_RETURN_IF_ERROR(params.normals.Validate());
  return std::unique_ptr<FeatureExtractor>(new VfhExtractor(pre, params));
}

StatusOr<std::unique_ptr<FeatureExtractor>> MakeAgexExtractor(const PreprocessParams& pre,
                                                              const AgexParams& params) {
  POSECAST_RETURN_IF_ERROR(pre.Validate());
  POSECAST_RETURN_IF_ERROR(params.Validate());
  return std::unique_ptr<FeatureExtractor>(new AgexExtractor(pre, params));
}

const char* FeatureName(FeatureKind kind) {
  switch (kind) {
    case FeatureKind::kVish: return "VISH";
    case FeatureKind::kVfh: return "VFH";
    case FeatureKind::kAgex: return "AGEX";
  }
  return "?";
}

StatusOr<FeatureSpec> FeatureSpec::FromName(const std::string& name, std::string params) {
  std::string upper = name;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (FeatureKind kind : {FeatureKind::kVish, FeatureKind::kVfh, FeatureKind::kAgex}) {
    if (upper == FeatureName(kind)) return FeatureSpec{kind, std::move(params)};
  }
  return InvalidArgumentError("unknown feature '" + name + "', expected VISH, VFH or AGEX");
}

StatusOr<FeatureSpec> FeatureSpec::Parse(const std::string& text) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos) return FromName(text);
  return FromName(text.substr(0, colon), text.substr(colon + 1));
}

std::string FeatureSpec::ToString() const {
  return params.empty() ? std::string(name()) : std::string(name()) + ":" + params;
}

FeatureSpec FeatureExtractor::feature_spec() const {
  StatusOr<FeatureSpec> s = FeatureSpec::Parse(spec());
  return s.ok() ? *s : FeatureSpec{};
}

StatusOr<std::unique_ptr<FeatureExtractor>> MakeFeatureExtractor(const FeatureSpec& spec) {
  const std::string upper = spec.name();
  const std::string& params = spec.params;
  POSECAST_ASSIGN_OR_RETURN(KeyValues kv, SplitParams(upper, params));
  Params p(upper, std::move(kv));
  PreprocessParams pre;
  // a spec's default is the organised-image path (a spec always sees a depth frame's cloud)
  pre.outliers.search = NeighbourSearch::kImageWindow;
  POSECAST_RETURN_IF_ERROR(ParsePreprocess(&p, &pre));
  const std::string common =
      "region, outlier_k, outlier_sigma, outlier_rule, outlier_search, outlier_window, ";
  if (spec.kind == FeatureKind::kVish) {
    VishParams v;
    v.frame_normals = true;
    if (const std::string* splits = p.Text("splits")) {
      auto parsed = HierarchyParams::Parse(*splits);
      if (!parsed.ok()) return p.Wrap("splits", parsed.status());
      v.hierarchy = *parsed;
    }
    POSECAST_RETURN_IF_ERROR(ParseVfh(&p, &v.vfh));
    POSECAST_RETURN_IF_ERROR(p.Int("shape_w", 0, 1000, &v.shape_w));
    int frame_normals = v.frame_normals ? 1 : 0;
    POSECAST_RETURN_IF_ERROR(p.Int("frame_normals", 0, 1, &frame_normals));
    v.frame_normals = frame_normals == 1;
    POSECAST_RETURN_IF_ERROR(p.Int("normals_window", 1, 50, &v.normals_window_px));
    int shape_relative = 0;
    POSECAST_RETURN_IF_ERROR(p.Int("shape_relative", 0, 1, &shape_relative));
    v.shape_relative = shape_relative == 1;
    // the leaves of the splits given above
    POSECAST_RETURN_IF_ERROR(
        p.Int("occlude_leaf", -1, v.hierarchy.LeafCount() - 1, &v.occlude_leaf));
    POSECAST_RETURN_IF_ERROR(p.Finish(common + "splits, normals, vfh_f4, shape_w, shape_relative, "
                                               "frame_normals, normals_window, occlude_leaf"));
    return MakeVishExtractor(pre, v);
  }
  if (spec.kind == FeatureKind::kVfh) {
    VfhParams v;
    POSECAST_RETURN_IF_ERROR(ParseVfh(&p, &v));
    POSECAST_RETURN_IF_ERROR(p.Finish(common + "normals, vfh_f4"));
    return MakeVfhExtractor(pre, v);
  }
  if (spec.kind == FeatureKind::kAgex) {
    AgexParams a;
    POSECAST_RETURN_IF_ERROR(p.Int("extrema", 1, 1000, &a.num_extrema));
    double edge = a.edge_max_m;
    POSECAST_RETURN_IF_ERROR(p.Double("edge_m", 1e-6, 100.0, &edge));
    a.edge_max_m = static_cast<float>(edge);
    POSECAST_RETURN_IF_ERROR(p.Finish(common + "extrema, edge_m"));
    return MakeAgexExtractor(pre, a);
  }
  return InvalidArgumentError("feature '" + upper + "': unknown kind");
}

StatusOr<std::unique_ptr<FeatureExtractor>> MakeFeatureExtractor(const std::string& spec) {
  POSECAST_ASSIGN_OR_RETURN(FeatureSpec parsed, FeatureSpec::Parse(spec));
  return MakeFeatureExtractor(parsed);
}

}  // namespace posecast

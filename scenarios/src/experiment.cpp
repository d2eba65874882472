#include "posecast/scenarios/experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "plot_png.h"
#include "posecast/core/parallel.h"
#include "posecast/estimators/knn.h"
#include "posecast/estimators/protocols.h"
#include "posecast/estimators/score.h"
#include "posecast/renderer/png_io.h"
#include "posecast/scenarios/atomic_file.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr char kCacheMagic[12] = {'P', 'O', 'S', 'E', 'C', 'A', 'S', 'T', 'F', 'E', 'A', '\0'};
constexpr size_t kCacheHeaderBytes = 32;

std::string Fnv1aHex(const std::string& text) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}
std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// little-endian byte writer / bounds-checked reader for the cache payload
struct Writer {
  std::string out;
  template <typename T>
  void Put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    out.append(b, sizeof(T));
  }
  void Str(const std::string& s) {
    Put<uint32_t>(static_cast<uint32_t>(s.size()));
    out += s;
  }
};

struct Reader {
  const std::string& in;
  size_t pos;
  bool ok = true;
  template <typename T>
  T Get() {
    T v{};
    if (pos + sizeof(T) > in.size()) {
      ok = false;
      return v;
    }
    std::memcpy(&v, in.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  std::string Str() {
    const uint32_t n = Get<uint32_t>();
    if (!ok || pos + n > in.size()) {
      ok = false;
      return {};
    }
    std::string s = in.substr(pos, n);
    pos += n;
    return s;
  }
};

std::string ClipStem(const std::string& file) { return fs::path(file).stem().string(); }

// the canonical spec of a spec string (fails on a bad spec)
StatusOr<std::string> CanonicalSpec(const std::string& spec) {
  POSECAST_ASSIGN_OR_RETURN(std::unique_ptr<FeatureExtractor> e, MakeFeatureExtractor(spec));
  return e->spec();
}

// frames of one sequence the selection keeps
std::vector<int> SelectedFrames(int frame_count, const FrameSelection& s) {
  std::vector<int> out;
  for (int f = 0; f < frame_count; f += std::max(1, s.every)) {
    if (s.max_per_sequence > 0 && static_cast<int>(out.size()) >= s.max_per_sequence) break;
    out.push_back(f);
  }
  return out;
}

// extracts every frame of `inputs` with every spec; one extractor per worker and spec
Status ExtractBatch(const std::vector<DepthInput>& inputs, const std::vector<std::string>& specs,
                    const std::vector<int>& todo, int threads,
                    const std::vector<std::string>& names,
                    std::vector<std::vector<Eigen::VectorXf>>* out) {
  const int workers = std::max(1, std::min<int>(threads > 0 ? threads : DefaultThreadCount(),
                                                static_cast<int>(inputs.size())));
  std::vector<Status> status(workers, Status::Ok());
  out->assign(specs.size(), std::vector<Eigen::VectorXf>(inputs.size()));
  ParallelFor(
      workers,
      [&](size_t begin, size_t end) {
        for (size_t w = begin; w < end; ++w) {
          std::vector<std::unique_ptr<FeatureExtractor>> ex(specs.size());
          for (int s : todo) {
            auto e = MakeFeatureExtractor(specs[s]);
            if (!e.ok()) {
              status[w] = e.status();
              return;
            }
            ex[s] = std::move(e).value();
          }
          for (size_t i = w; i < inputs.size(); i += workers) {
            for (int s : todo) {
              StatusOr<Eigen::VectorXf> f = ex[s]->Extract(inputs[i]);
              if (!f.ok()) {
                status[w] = f.status().WithContext(names[i] + ": feature " + specs[s]);
                return;
              }
              (*out)[s][i] = std::move(f).value();
            }
          }
        }
      },
      workers, 1);
  for (const Status& s : status) POSECAST_RETURN_IF_ERROR(s);
  return Status::Ok();
}

Pose15 ToPose(const std::array<Eigen::Vector3d, kJointCount>& joints) {
  Pose15 p;
  for (int j = 0; j < kJointCount; ++j) p[j] = joints[j];
  return p;
}

}  // namespace

std::string FrameSelection::ToString() const {
  return "every=" + std::to_string(every) + ";max=" + std::to_string(max_per_sequence);
}

DepthInput ToDepthInput(const SimulatedFrame& frame) {
  DepthInput in;
  in.width = frame.depth.width;
  in.height = frame.depth.height;
  in.depth_m = frame.depth.depth_m;
  for (size_t i = 0; i < in.depth_m.size() && i < frame.depth.valid.size(); ++i)
    if (!frame.depth.valid[i]) in.depth_m[i] = 0.f;
  in.labels = frame.depth.body_part;
  in.camera = frame.camera;
  return in;
}

std::string FeatureCacheKey(const Scenario& scenario, uint64_t seed, const FrameSelection& selection,
                            const std::string& feature_spec) {
  return "scenario=" + scenario.text_hash + "|seed=" + std::to_string(seed) + "|frames=" +
         selection.ToString() + "|poses=camera|feature=" + feature_spec;
}

Status WriteFeatureCache(const std::string& path, const std::string& key, const TrainingSet& set) {
  if (static_cast<size_t>(set.features.rows()) != set.poses.size() ||
      set.meta.size() != set.poses.size())
    return InvalidArgumentError(path + ": features, poses and meta differ in count");
  Writer p;
  p.Str(key);
  p.Put<uint64_t>(set.poses.size());
  p.Put<uint32_t>(static_cast<uint32_t>(set.features.cols()));
  p.out.append(reinterpret_cast<const char*>(set.features.data()),
               sizeof(float) * set.features.size());
  for (const Pose15& pose : set.poses)
    for (const Eigen::Vector3d& j : pose)
      for (int c = 0; c < 3; ++c) p.Put<double>(j[c]);
  for (const FrameMetadata& m : set.meta) {
    p.Str(m.sequence);
    p.Put<int32_t>(m.frame);
    p.Str(m.action);
    p.Str(m.body);
    p.Str(m.clip);
  }
  Writer h;
  h.out.append(kCacheMagic, sizeof kCacheMagic);
  h.Put<uint32_t>(kFeatureCacheVersion);
  h.Put<uint64_t>(p.out.size());
  h.Put<uint32_t>(Crc32(p.out.data(), p.out.size()));
  h.Put<uint32_t>(0);
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  return AtomicFile::WriteAll(path, h.out + p.out);
}

StatusOr<TrainingSet> ReadFeatureCache(const std::string& path, const std::string& key) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return NotFoundError(path + ": no cache file");
  std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (bytes.size() < kCacheHeaderBytes)
    return InvalidArgumentError(path + ": " + std::to_string(bytes.size()) +
                                " bytes, shorter than the 32-byte header");
  if (std::memcmp(bytes.data(), kCacheMagic, sizeof kCacheMagic) != 0)
    return InvalidArgumentError(path + ": not a posecast feature cache (bad magic)");
  Reader h{bytes, 12};
  const uint32_t version = h.Get<uint32_t>();
  const uint64_t payload = h.Get<uint64_t>();
  const uint32_t crc = h.Get<uint32_t>();
  if (version != kFeatureCacheVersion)
    return InvalidArgumentError(path + ": cache version " + std::to_string(version) +
                                ", expected " + std::to_string(kFeatureCacheVersion));
  if (payload != bytes.size() - kCacheHeaderBytes)
    return InvalidArgumentError(path + ": payload size " + std::to_string(payload) +
                                " does not match the file (" +
                                std::to_string(bytes.size() - kCacheHeaderBytes) + " bytes)");
  if (Crc32(bytes.data() + kCacheHeaderBytes, payload) != crc)
    return InvalidArgumentError(path + ": checksum mismatch (the file is damaged)");
  Reader r{bytes, kCacheHeaderBytes};
  const std::string stored_key = r.Str();
  if (!r.ok) return InvalidArgumentError(path + ": truncated key");
  if (stored_key != key)
    return InvalidArgumentError(path + ": holds '" + stored_key + "', expected '" + key + "'");
  const uint64_t n = r.Get<uint64_t>();
  const uint32_t d = r.Get<uint32_t>();
  const size_t left = bytes.size() - r.pos;
  if (!r.ok || d == 0 || n > left / (sizeof(float) * d + 45 * sizeof(double)))
    return InvalidArgumentError(path + ": frame count or dimension does not fit the file");
  TrainingSet set;
  set.features.resize(static_cast<Eigen::Index>(n), d);
  std::memcpy(set.features.data(), bytes.data() + r.pos, sizeof(float) * n * d);
  r.pos += sizeof(float) * n * d;
  set.poses.resize(n);
  for (Pose15& pose : set.poses)
    for (Eigen::Vector3d& j : pose)
      for (int c = 0; c < 3; ++c) j[c] = r.Get<double>();
  set.meta.resize(n);
  for (FrameMetadata& m : set.meta) {
    m.sequence = r.Str();
    m.frame = r.Get<int32_t>();
    m.action = r.Str();
    m.body = r.Str();
    m.clip = r.Str();
  }
  if (!r.ok || r.pos != bytes.size())
    return InvalidArgumentError(path + ": frame records do not match the file's length");
  if (!set.features.allFinite()) return InvalidArgumentError(path + ": non-finite feature");
  return set;
}

StatusOr<std::vector<TrainingSet>> ExtractScenarioFeatures(
    Simulation& simulation, const std::vector<std::string>& feature_specs,
    const ExtractionOptions& options, ExtractionReport* report) {
  ExtractionReport local;
  ExtractionReport& rep = report ? *report : local;
  rep = ExtractionReport{};
  const size_t nf = feature_specs.size();
  if (nf == 0) return InvalidArgumentError("no feature to extract");
  if (options.selection.every < 1)
    return InvalidArgumentError("frame selection 'every' must be >= 1, got " +
                                std::to_string(options.selection.every));
  std::vector<std::string> specs(nf), keys(nf), paths(nf);
  for (size_t s = 0; s < nf; ++s) {
    POSECAST_ASSIGN_OR_RETURN(specs[s], CanonicalSpec(feature_specs[s]));
    keys[s] = FeatureCacheKey(simulation.scenario(), simulation.seed(), options.selection, specs[s]);
    if (!options.cache_dir.empty())
      paths[s] = (fs::path(options.cache_dir) /
                  (specs[s].substr(0, specs[s].find(':')) + "-" + Fnv1aHex(keys[s]) + ".feat"))
                     .string();
  }
  rep.cache_files = paths;
  rep.from_cache.assign(nf, false);

  // the frames, in sequence then frame order
  std::vector<std::pair<int, int>> frames;
  const std::vector<SequenceSpec>& seqs = simulation.sequences();
  for (size_t q = 0; q < seqs.size(); ++q)
    for (int f : SelectedFrames(seqs[q].frame_count, options.selection))
      frames.emplace_back(static_cast<int>(q), f);
  rep.frames = static_cast<int64_t>(frames.size());

  std::vector<TrainingSet> out(nf);
  std::vector<int> todo;
  for (size_t s = 0; s < nf; ++s) {
    if (!paths[s].empty() && fs::exists(paths[s])) {
      StatusOr<TrainingSet> cached = ReadFeatureCache(paths[s], keys[s]);
      if (cached.ok() && cached->size() == frames.size()) {
        out[s] = std::move(cached).value();
        rep.from_cache[s] = true;
        continue;
      }
      rep.notes.push_back("cache " + paths[s] + " not used (" +
                          (cached.ok() ? std::string("frame count differs")
                                       : cached.status().message()) +
                          "): recomputed");
    }
    todo.push_back(static_cast<int>(s));
  }
  if (todo.empty()) return out;

  std::vector<Pose15> poses;
  std::vector<FrameMetadata> meta;
  std::vector<std::vector<float>> rows_flat(nf);
  std::vector<int> dims(nf, 0);
  const size_t batch = 32;
  for (size_t b = 0; b < frames.size(); b += batch) {
    const size_t e = std::min(frames.size(), b + batch);
    std::vector<DepthInput> inputs;
    std::vector<std::string> names;
    for (size_t i = b; i < e; ++i) {
      const auto [q, f] = frames[i];
      POSECAST_ASSIGN_OR_RETURN(SimulatedFrame sf, simulation.RenderFrame(q, f));
      inputs.push_back(ToDepthInput(sf));
      names.push_back("sequence '" + seqs[q].name + "' frame " + std::to_string(f));
      poses.push_back(ToPose(sf.joints_camera));
      FrameMetadata m;
      m.sequence = seqs[q].name;
      m.frame = f;
      m.action = seqs[q].action;
      m.body = simulation.scenario().bodies[seqs[q].body].name;
      m.clip = ClipStem(simulation.scenario().clips[seqs[q].clip].file);
      meta.push_back(m);
      ++rep.frames_rendered;
    }
    std::vector<std::vector<Eigen::VectorXf>> feats;
    POSECAST_RETURN_IF_ERROR(ExtractBatch(inputs, specs, todo, options.threads, names, &feats));
    for (int s : todo)
      for (const Eigen::VectorXf& v : feats[s]) {
        dims[s] = static_cast<int>(v.size());
        rows_flat[s].insert(rows_flat[s].end(), v.data(), v.data() + v.size());
      }
    if (options.progress) options.progress(static_cast<int64_t>(e), rep.frames);
  }
  for (int s : todo) {
    TrainingSet& set = out[s];
    set.features = Eigen::Map<const FeatureMatrix>(rows_flat[s].data(),
                                                   static_cast<Eigen::Index>(frames.size()), dims[s]);
    set.poses = poses;
    set.meta = meta;
    if (!paths[s].empty()) POSECAST_RETURN_IF_ERROR(WriteFeatureCache(paths[s], keys[s], set));
  }
  return out;
}

StatusOr<Camera> LoadSequenceCamera(const std::string& camera_json, int frame) {
  std::ifstream f(camera_json);
  if (!f) return NotFoundError(camera_json + ": cannot open");
  const json j = json::parse(f, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return InvalidArgumentError(camera_json + ": not JSON");
  if (j.value("format", "") != "posecast-camera")
    return InvalidArgumentError(camera_json + ": 'format' must be \"posecast-camera\"");
  auto num = [&](const json& o, const char* k, double* v) -> Status {
    if (!o.contains(k) || !o.at(k).is_number())
      return InvalidArgumentError(camera_json + ": 'intrinsics." + k + "' must be a number");
    *v = o.at(k).get<double>();
    return Status::Ok();
  };
  if (!j.contains("intrinsics") || !j.at("intrinsics").is_object())
    return InvalidArgumentError(camera_json + ": 'intrinsics' missing");
  const json& k = j.at("intrinsics");
  Camera cam;
  double w = 0, h = 0;
  POSECAST_RETURN_IF_ERROR(num(k, "width", &w));
  POSECAST_RETURN_IF_ERROR(num(k, "height", &h));
  POSECAST_RETURN_IF_ERROR(num(k, "fx", &cam.intrinsics.fx));
  POSECAST_RETURN_IF_ERROR(num(k, "fy", &cam.intrinsics.fy));
  POSECAST_RETURN_IF_ERROR(num(k, "cx", &cam.intrinsics.cx));
  POSECAST_RETURN_IF_ERROR(num(k, "cy", &cam.intrinsics.cy));
  if (k.contains("skew")) POSECAST_RETURN_IF_ERROR(num(k, "skew", &cam.intrinsics.skew));
  cam.intrinsics.width = static_cast<int>(w);
  cam.intrinsics.height = static_cast<int>(h);
  Status v = cam.intrinsics.Validate();
  if (!v.ok()) return v.WithContext(camera_json + ": 'intrinsics'");
  if (!j.contains("frames") || !j.at("frames").is_array())
    return InvalidArgumentError(camera_json + ": 'frames' must be a list");
  for (const json& fr : j.at("frames")) {
    if (!fr.is_object() || !fr.contains("frame") || fr.at("frame") != frame) continue;
    const std::string where = camera_json + ": frame " + std::to_string(frame);
    if (!fr.contains("R") || !fr.at("R").is_array() || fr.at("R").size() != 3 ||
        !fr.contains("centre") || !fr.at("centre").is_array() || fr.at("centre").size() != 3)
      return InvalidArgumentError(where + ": 'R' must be 3 x 3 and 'centre' 3 numbers");
    for (int r = 0; r < 3; ++r) {
      const json& row = fr.at("R")[r];
      if (!row.is_array() || row.size() != 3)
        return InvalidArgumentError(where + ": 'R' row " + std::to_string(r) + " needs 3 numbers");
      for (int c = 0; c < 3; ++c) {
        if (!row[c].is_number()) return InvalidArgumentError(where + ": 'R' must hold numbers");
        cam.pose.R(r, c) = row[c].get<double>();
      }
      if (!fr.at("centre")[r].is_number())
        return InvalidArgumentError(where + ": 'centre' must hold numbers");
      cam.pose.centre[r] = fr.at("centre")[r].get<double>();
    }
    const double orth = (cam.pose.R * cam.pose.R.transpose() - Eigen::Matrix3d::Identity()).norm();
    if (!(orth < 1e-4)) return InvalidArgumentError(where + ": 'R' is not a rotation");
    return cam;
  }
  return NotFoundError(camera_json + ": no entry for frame " + std::to_string(frame) +
                       " in 'frames'");
}

StatusOr<DepthInput> LoadDepthInput(const std::string& depth_png, const Camera& camera) {
  POSECAST_ASSIGN_OR_RETURN(Gray16Image img, ReadPngGray16(depth_png));
  if (img.width != camera.intrinsics.width || img.height != camera.intrinsics.height)
    return InvalidArgumentError(depth_png + ": " + std::to_string(img.width) + " x " +
                                std::to_string(img.height) + " pixels, the camera has " +
                                std::to_string(camera.intrinsics.width) + " x " +
                                std::to_string(camera.intrinsics.height));
  DepthInput in;
  in.width = img.width;
  in.height = img.height;
  in.camera = camera;
  in.depth_m.resize(img.pixels.size());
  for (size_t i = 0; i < img.pixels.size(); ++i) in.depth_m[i] = img.pixels[i] * 0.001f;
  return in;
}

StatusOr<TrainingSet> ExtractDatasetFeatures(const std::string& dir, const std::string& feature_spec,
                                             const ExtractionOptions& options) {
  POSECAST_ASSIGN_OR_RETURN(std::vector<TruthSequence> truth, LoadTruth(dir));
  std::vector<DepthInput> inputs;
  std::vector<std::string> names;
  TrainingSet set;
  for (const TruthSequence& t : truth) {
    const fs::path folder = fs::path(t.path).parent_path();
    std::string action;
    {
      std::ifstream mf(folder / "meta.json");
      const json mj = json::parse(mf, nullptr, false);
      if (!mj.is_discarded() && mj.is_object()) action = mj.value("action", "");
    }
    const std::vector<int> keep = SelectedFrames(static_cast<int>(t.frames.size()), options.selection);
    for (int i : keep) {
      const int frame = t.frames[i];
      POSECAST_ASSIGN_OR_RETURN(Camera cam,
                                LoadSequenceCamera((folder / "camera.json").string(), frame));
      char name[32];
      std::snprintf(name, sizeof name, "%06d.png", frame);
      POSECAST_ASSIGN_OR_RETURN(DepthInput in,
                                LoadDepthInput((folder / "depth" / name).string(), cam));
      inputs.push_back(std::move(in));
      names.push_back(t.name + " frame " + std::to_string(frame));
      Pose15 p;
      for (int j = 0; j < kJointCount; ++j) {
        if (!t.camera_valid[i][j])
          return InvalidArgumentError(t.path + ": frame " + std::to_string(frame) + " joint '" +
                                      std::string(kJointNames[j]) + "' has no ground truth");
        p[j] = t.camera[i][j];
      }
      set.poses.push_back(p);
      FrameMetadata m;
      m.sequence = t.name;
      m.frame = frame;
      m.action = action;
      m.body = t.name.substr(0, t.name.find('_'));
      m.clip = t.name;
      set.meta.push_back(m);
    }
  }
  if (inputs.empty()) return InvalidArgumentError(dir + ": no frames selected");
  POSECAST_ASSIGN_OR_RETURN(std::string spec, CanonicalSpec(feature_spec));
  std::vector<std::vector<Eigen::VectorXf>> feats;
  POSECAST_RETURN_IF_ERROR(ExtractBatch(inputs, {spec}, {0}, options.threads, names, &feats));
  set.features.resize(static_cast<Eigen::Index>(inputs.size()), feats[0][0].size());
  for (size_t i = 0; i < inputs.size(); ++i) set.features.row(i) = feats[0][i].transpose();
  return set;
}

StatusOr<ModelSpec> ParseModelSpec(const std::string& text, int k) {
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    return InvalidArgumentError("--model '" + text +
                                "': expected FEATURE:MODEL, e.g. VISH:knn (FEATURE in VISH, VFH, "
                                "AGEX; MODEL in knn, svm)");
  ModelSpec spec;
  spec.feature_spec = text.substr(0, colon);
  const std::string model = Lower(text.substr(colon + 1));
  if (model == "knn") spec.kind = ModelKind::kKnn;
  else if (model == "svm") spec.kind = ModelKind::kSvm;
  else
    return InvalidArgumentError("--model '" + text + "': model '" + text.substr(colon + 1) +
                                "' must be knn or svm");
  StatusOr<std::string> canon = CanonicalSpec(spec.feature_spec);
  if (!canon.ok()) return canon.status().WithContext("--model '" + text + "'");
  if (k < 1) return InvalidArgumentError("--k must be >= 1, got " + std::to_string(k));
  spec.k = k;
  return spec;
}

StatusOr<PoseModel> TrainPoseModel(const TrainingSet& set, const ModelSpec& spec,
                                   const std::string& canonical_feature_spec,
                                   const SvmOptions& svm) {
  PoseModel model;
  const size_t colon = canonical_feature_spec.find(':');
  model.feature_name = Lower(canonical_feature_spec.substr(0, colon));
  model.feature_params = colon == std::string::npos ? "" : canonical_feature_spec.substr(colon + 1);
  model.kind = spec.kind;
  if (spec.kind == ModelKind::kKnn) {
    POSECAST_ASSIGN_OR_RETURN(model.knn, KnnPoseEstimator::Train(set.features, set.poses, spec.k));
  } else {
    POSECAST_ASSIGN_OR_RETURN(model.svm, SvmPoseEstimator::Train(set.features, set.poses, svm));
  }
  return model;
}

StatusOr<std::unique_ptr<FeatureExtractor>> ModelFeatureExtractor(const PoseModel& model) {
  return MakeFeatureExtractor(Upper(model.feature_name), model.feature_params);
}

StatusOr<Pose15> EstimateWorldPose(const PoseModel& model, const FeatureExtractor& extractor,
                                   const DepthInput& input) {
  POSECAST_ASSIGN_OR_RETURN(Eigen::VectorXf f, extractor.Extract(input));
  if (f.size() != model.dimension())
    return InvalidArgumentError("feature of " + std::to_string(f.size()) +
                                " values, the model expects " + std::to_string(model.dimension()));
  FeatureMatrix q = f.transpose();
  POSECAST_ASSIGN_OR_RETURN(std::vector<Pose15> est, model.Estimate(q, 1));
  Pose15 world;
  for (int j = 0; j < kJointCount; ++j) world[j] = input.camera.pose.CameraToWorld(est[0][j]);
  return world;
}

std::string PoseJson(const Pose15& world) {
  json joints = json::array();
  for (int j = 0; j < kJointCount; ++j)
    joints.push_back({{"name", std::string(kJointNames[j])},
                      {"world_m", {world[j].x(), world[j].y(), world[j].z()}}});
  return json{{"frame", "world, Z up, metres"}, {"joints", joints}}.dump(2);
}

// ---------------------------------------------------------------------------------------------
// the experiment

namespace {

struct Protocol {
  std::string name, description;
  std::vector<DataSplit> splits;  // test sets of several splits are scored together
};

StatusOr<std::vector<Protocol>> MakeProtocols(const TrainingSet& set, const Scenario& scenario,
                                              const ExperimentOptions& o,
                                              std::vector<std::string>* notes) {
  std::vector<Protocol> out;
  const size_t n = set.size();
  {
    POSECAST_ASSIGN_OR_RETURN(DataSplit s, RandomFrameSplit(n, 0.8, o.split_seed));
    out.push_back({"random-80-20", "the dissertation's: 80% of the frames at random train, 20% test",
                   {s}});
  }
  if (o.cross_validation) {
    POSECAST_ASSIGN_OR_RETURN(std::vector<DataSplit> folds, CrossValidationFolds(n, 5, o.split_seed));
    out.push_back({"cv5", "5-fold cross-validation over random frames; every frame tested once",
                   folds});
  }
  if (scenario.bodies.size() >= 2) {
    const std::string a = scenario.bodies[0].name, b = scenario.bodies[1].name;
    StatusOr<DataSplit> s = CrossBodySplit(set.meta, a, b);
    if (s.ok())
      out.push_back({"cross-body", "train on body '" + a + "', test on body '" + b + "'", {*s}});
    else
      notes->push_back("cross-body protocol skipped: " + s.status().message());
  }
  StatusOr<DataSplit> h = HeldOutClipSplit(set.meta, 0.2, o.split_seed);
  if (h.ok()) {
    std::set<std::string> clips;
    for (int i : h->test) clips.insert(set.meta[i].clip);
    std::string list;
    for (const std::string& c : clips) list += (list.empty() ? "" : ", ") + c;
    out.push_back({"held-out-clips", "whole clips held out for test (" + list +
                                         "), another clip of each tested action trains",
                   {*h}});
  } else {
    notes->push_back("held-out-clips protocol skipped: " + h.status().message());
  }
  return out;
}

FeatureMatrix Rows(const FeatureMatrix& f, const std::vector<int>& idx) {
  FeatureMatrix out(static_cast<Eigen::Index>(idx.size()), f.cols());
  for (size_t i = 0; i < idx.size(); ++i) out.row(i) = f.row(idx[i]);
  return out;
}

ScoredFrame Scored(const TrainingSet& set, int i, const Pose15& estimate) {
  ScoredFrame s;
  s.sequence = set.meta[i].sequence;
  s.frame = set.meta[i].frame;
  s.truth = set.poses[i];
  s.estimate = estimate;
  return s;
}

// k-NN rows (one per k of `ks`) and the SVM row of one feature under one protocol
Status RunFeature(const TrainingSet& set, const std::string& feature, const Protocol& p,
                  const ExperimentOptions& o, std::vector<ExperimentRow>* rows) {
  std::vector<int> ks = o.k_sweep;
  ks.insert(ks.begin(), o.k);
  const int kmax = *std::max_element(ks.begin(), ks.end());
  std::vector<std::vector<ScoredFrame>> knn(ks.size()), svm;
  if (o.svm) svm.resize(1);
  for (const DataSplit& split : p.splits) {
    std::vector<Pose15> train_poses;
    for (int i : split.train) train_poses.push_back(set.poses[i]);
    const FeatureMatrix train = Rows(set.features, split.train);
    const FeatureMatrix test = Rows(set.features, split.test);
    const int kk = std::min<int>(kmax, static_cast<int>(split.train.size()));
    POSECAST_ASSIGN_OR_RETURN(KnnPoseEstimator est, KnnPoseEstimator::Train(train, train_poses, kk));
    KnnSearchOptions so;
    so.threads = o.threads;
    POSECAST_ASSIGN_OR_RETURN(auto nbrs, est.Neighbours(test, so));
    for (size_t q = 0; q < split.test.size(); ++q) {
      for (size_t ki = 0; ki < ks.size(); ++ki) {
        std::vector<int> idx;
        for (int r = 0; r < std::min<int>(ks[ki], static_cast<int>(nbrs[q].size())); ++r)
          idx.push_back(nbrs[q][r].index);
        knn[ki].push_back(Scored(set, split.test[q], MeanPose(train_poses, idx)));
      }
    }
    if (o.svm) {
      SvmOptions sopt;
      sopt.kmeans.threads = o.threads;
      StatusOr<SvmPoseEstimator> s = SvmPoseEstimator::Train(train, train_poses, sopt);
      if (!s.ok()) return s.status().WithContext(p.name + ": SVM on " + feature);
      POSECAST_ASSIGN_OR_RETURN(std::vector<Pose15> e, s->Estimate(test, o.threads));
      for (size_t q = 0; q < split.test.size(); ++q)
        svm[0].push_back(Scored(set, split.test[q], e[q]));
    }
  }
  std::set<int> done;
  for (size_t ki = 0; ki < ks.size(); ++ki) {
    if (!done.insert(ks[ki]).second) continue;
    ExperimentRow row{feature, "knn", ks[ki], {}};
    POSECAST_ASSIGN_OR_RETURN(row.report, EvaluatePoses(knn[ki]));
    rows->push_back(std::move(row));
  }
  if (o.svm) {
    ExperimentRow row{feature, "svm", 0, {}};
    POSECAST_ASSIGN_OR_RETURN(row.report, EvaluatePoses(svm[0]));
    rows->push_back(std::move(row));
  }
  return Status::Ok();
}

const ExperimentRow* FindRow(const ProtocolResult& p, const std::string& feature,
                             const std::string& model, int k) {
  for (const ExperimentRow& r : p.rows)
    if (r.feature == feature && r.model == model && (model == "svm" || r.k == k)) return &r;
  return nullptr;
}

std::vector<std::string> FeaturesOf(const ProtocolResult& p) {
  std::vector<std::string> out;
  for (const ExperimentRow& r : p.rows)
    if (std::find(out.begin(), out.end(), r.feature) == out.end()) out.push_back(r.feature);
  return out;
}

Status WriteFigures(const ProtocolResult& p, const ExperimentOptions& o,
                    std::vector<std::string>* files) {
  const std::vector<std::string> features = FeaturesOf(p);
  // bar charts per test sequence, plus ALL
  for (const std::string model : {"knn", "svm"}) {
    if (model == std::string("svm") && !o.svm) continue;
    std::vector<plot::Series> series;
    std::vector<std::string> cats;
    for (size_t f = 0; f < features.size(); ++f) {
      const ExperimentRow* r = FindRow(p, features[f], model, o.k);
      if (!r) continue;
      plot::Series s{features[f], {}, plot::SeriesColour(static_cast<int>(f))};
      cats.clear();
      for (size_t q = 0; q < r->report.sequences.size(); ++q) {
        s.y.push_back(r->report.sequences[q].zeta1_m);
        cats.push_back(std::to_string(q));
      }
      s.y.push_back(r->report.overall.zeta1_m);
      cats.push_back("ALL");
      series.push_back(s);
    }
    if (series.empty()) continue;
    const std::string title =
        model == std::string("knn")
            ? "FIG. 2.11: K-NN (K=" + std::to_string(o.k) + "), " + p.name
            : "FIG. 2.13: SVM, " + p.name;
    POSECAST_ASSIGN_OR_RETURN(RgbImage im,
                              plot::BarChart(title, "ERROR (M) PER TEST SEQUENCE", cats, series));
    const std::string path = (fs::path(o.out_dir) / ((model == std::string("knn") ? "fig2_11_knn_"
                                                                                  : "fig2_13_svm_") +
                                                     p.name + ".png")).string();
    POSECAST_RETURN_IF_ERROR(WritePngRgb8(path, im));
    files->push_back(path);
  }
  // the k sweep
  {
    std::vector<double> x(o.k_sweep.begin(), o.k_sweep.end());
    std::vector<plot::Series> series;
    for (size_t f = 0; f < features.size(); ++f) {
      plot::Series s{features[f], {}, plot::SeriesColour(static_cast<int>(f))};
      for (int k : o.k_sweep) {
        const ExperimentRow* r = FindRow(p, features[f], "knn", k);
        s.y.push_back(r ? r->report.overall.zeta1_m : std::nan(""));
      }
      series.push_back(s);
    }
    if (x.size() >= 2) {
      POSECAST_ASSIGN_OR_RETURN(RgbImage im, plot::LineChart("FIG. 2.12: K SWEEP, " + p.name, "K",
                                                             "OVERALL ERROR (M)", x, series, true));
      const std::string path = (fs::path(o.out_dir) / ("fig2_12_k_sweep_" + p.name + ".png")).string();
      POSECAST_RETURN_IF_ERROR(WritePngRgb8(path, im));
      files->push_back(path);
    }
  }
  // zeta_2 curves of every feature x model
  {
    std::vector<double> x;
    for (int i = 0; i < kZeta2Steps; ++i) x.push_back(Zeta2Threshold(i));
    std::vector<plot::Series> series;
    int c = 0;
    for (const std::string model : {"knn", "svm"}) {
      for (size_t f = 0; f < features.size(); ++f, ++c) {
        const ExperimentRow* r = FindRow(p, features[f], model, o.k);
        if (!r) continue;
        plot::Series s{features[f] + " " + model, {}, plot::SeriesColour(static_cast<int>(f))};
        if (model == std::string("svm"))
          for (uint8_t& v : s.colour) v = static_cast<uint8_t>(v + (255 - v) / 2);
        s.y.assign(r->report.overall.zeta2.begin(), r->report.overall.zeta2.end());
        series.push_back(s);
      }
    }
    POSECAST_ASSIGN_OR_RETURN(RgbImage im,
                              plot::LineChart("ZETA_2 (POSE ACCURACY), " + p.name,
                                              "THRESHOLD D (M)", "FRACTION OF JOINTS < D", x,
                                              series, false));
    const std::string path = (fs::path(o.out_dir) / ("zeta2_" + p.name + ".png")).string();
    POSECAST_RETURN_IF_ERROR(WritePngRgb8(path, im));
    files->push_back(path);
  }
  return Status::Ok();
}

std::string Cell(const ErrorSummary& s) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3f (%.3f)", s.zeta1_m, s.zeta1_std_m);
  return buf;
}

}  // namespace

std::string FormatProtocolTables(const ProtocolResult& p, int k) {
  const std::vector<std::string> features = FeaturesOf(p);
  std::ostringstream out;
  for (const std::string model : {"knn", "svm"}) {
    std::vector<const ExperimentRow*> rows;
    for (const std::string& f : features) rows.push_back(FindRow(p, f, model, k));
    if (std::find(rows.begin(), rows.end(), nullptr) != rows.end() || rows.empty()) continue;
    out << (model == std::string("knn") ? "Table 2.2 (k-NN, k = " + std::to_string(k) + ")"
                                        : std::string("Table 2.3 (SVM)"))
        << ", protocol " << p.name << ": " << p.description << "; " << p.train_frames
        << " train / " << p.test_frames << " test frames; error (std) in metres\n";
    char buf[160];
    std::snprintf(buf, sizeof buf, "%-4s %-36s", "case", "test sequence");
    out << buf;
    for (const std::string& f : features) {
      std::snprintf(buf, sizeof buf, " %15s", f.c_str());
      out << buf;
    }
    out << "\n";
    for (size_t q = 0; q < rows[0]->report.sequences.size(); ++q) {
      std::snprintf(buf, sizeof buf, "%-4zu %-36s", q, rows[0]->report.sequences[q].sequence.c_str());
      out << buf;
      for (const ExperimentRow* r : rows) {
        std::snprintf(buf, sizeof buf, " %15s",
                      q < r->report.sequences.size() ? Cell(r->report.sequences[q]).c_str() : "-");
        out << buf;
      }
      out << "\n";
    }
    std::snprintf(buf, sizeof buf, "%-41s", "Overall");
    out << buf;
    for (const ExperimentRow* r : rows) {
      std::snprintf(buf, sizeof buf, " %15s", Cell(r->report.overall).c_str());
      out << buf;
    }
    out << "\n";
    std::snprintf(buf, sizeof buf, "%-41s", "zeta_2 at 0.2 m");
    out << buf;
    for (const ExperimentRow* r : rows) {
      std::snprintf(buf, sizeof buf, " %15.3f", r->report.overall.zeta2_at_20cm());
      out << buf;
    }
    out << "\n\n";
  }
  // the k sweep
  std::set<int> ks;
  for (const ExperimentRow& r : p.rows)
    if (r.model == "knn") ks.insert(r.k);
  if (ks.size() > 1) {
    out << "Fig. 2.12 (k-NN overall error in metres against k), protocol " << p.name << "\n";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%-6s", "k");
    out << buf;
    for (const std::string& f : features) {
      std::snprintf(buf, sizeof buf, " %8s", f.c_str());
      out << buf;
    }
    out << "\n";
    for (int k2 : ks) {
      std::snprintf(buf, sizeof buf, "%-6d", k2);
      out << buf;
      for (const std::string& f : features) {
        const ExperimentRow* r = FindRow(p, f, "knn", k2);
        std::snprintf(buf, sizeof buf, " %8.4f", r ? r->report.overall.zeta1_m : std::nan(""));
        out << buf;
      }
      out << "\n";
    }
    out << "\n";
  }
  return out.str();
}

std::string ExperimentJson(const ExperimentResult& result, const ExperimentOptions& options) {
  json protocols = json::array();
  for (const ProtocolResult& p : result.protocols) {
    json rows = json::array();
    for (const ExperimentRow& r : p.rows) {
      json seqs = json::array();
      for (const ErrorSummary& s : r.report.sequences)
        seqs.push_back({{"sequence", s.sequence},
                        {"frames", s.frames},
                        {"zeta1_m", s.zeta1_m},
                        {"std_m", s.zeta1_std_m}});
      rows.push_back({{"feature", r.feature},
                      {"model", r.model},
                      {"k", r.k},
                      {"zeta1_m", r.report.overall.zeta1_m},
                      {"std_m", r.report.overall.zeta1_std_m},
                      {"frame_error_std_m", r.report.overall.frame_error_std_m},
                      {"zeta2_at_0_2", r.report.overall.zeta2_at_20cm()},
                      {"zeta2_curve", r.report.overall.zeta2},
                      {"test_frames", r.report.overall.frames},
                      {"sequences", seqs}});
    }
    protocols.push_back({{"name", p.name},
                         {"description", p.description},
                         {"train_frames", p.train_frames},
                         {"test_frames", p.test_frames},
                         {"rows", rows}});
  }
  json j = {{"format", "posecast-experiment"},
            {"version", 1},
            {"frames", result.frames},
            {"frame_selection", options.selection.ToString()},
            {"poses", "camera frame of each frame's sensor, metres"},
            {"std", "population std of the pooled joint errors (metrics.h)"},
            {"k", options.k},
            {"protocols", protocols}};
  return j.dump(2) + "\n";
}

StatusOr<ExperimentResult> RunExperiment(Simulation& simulation, const ExperimentOptions& o) {
  if (o.out_dir.empty()) return InvalidArgumentError("experiment: 'out' folder is empty");
  if (o.k < 1) return InvalidArgumentError("experiment: 'k' must be >= 1");
  for (int k : o.k_sweep)
    if (k < 1) return InvalidArgumentError("experiment: every k of the sweep must be >= 1");
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) return InvalidArgumentError(o.out_dir + ": cannot create (" + ec.message() + ")");
  auto log = [&](const std::string& s) {
    if (o.log) o.log(s);
  };
  auto now = [] { return std::chrono::steady_clock::now(); };
  auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };

  ExperimentResult result;
  ExtractionOptions eo;
  eo.selection = o.selection;
  eo.threads = o.threads;
  eo.cache_dir = (fs::path(o.out_dir) / "cache").string();
  eo.progress = o.progress;
  auto t0 = now();
  POSECAST_ASSIGN_OR_RETURN(std::vector<TrainingSet> sets,
                            ExtractScenarioFeatures(simulation, o.features, eo, &result.extraction));
  for (size_t s = 0; s < o.features.size(); ++s)
    log("feature " + o.features[s] + ": " + std::to_string(sets[s].size()) + " frames x " +
        std::to_string(sets[s].dimension()) + " values, " +
        (result.extraction.from_cache[s] ? "from cache " : "extracted, cached in ") +
        result.extraction.cache_files[s]);
  for (const std::string& n : result.extraction.notes) log(n);
  log("features ready in " + std::to_string(secs(t0, now())) + " s (" +
      std::to_string(result.extraction.frames_rendered) + " frames rendered)");
  result.frames = static_cast<int>(sets[0].size());
  if (sets[0].size() < 10)
    return InvalidArgumentError("experiment: only " + std::to_string(sets[0].size()) +
                                " frames selected; need at least 10");

  std::vector<std::string> notes;
  POSECAST_ASSIGN_OR_RETURN(std::vector<Protocol> protocols,
                            MakeProtocols(sets[0], simulation.scenario(), o, &notes));
  for (const std::string& n : notes) log(n);
  for (const Protocol& p : protocols) {
    ProtocolResult pr;
    pr.name = p.name;
    pr.description = p.description;
    for (const DataSplit& s : p.splits) pr.test_frames += static_cast<int>(s.test.size());
    pr.train_frames = static_cast<int>(p.splits[0].train.size());
    for (size_t s = 0; s < o.features.size(); ++s) {
      auto t1 = now();
      POSECAST_RETURN_IF_ERROR(RunFeature(sets[s], Upper(o.features[s].substr(0, o.features[s].find(':'))),
                                          p, o, &pr.rows));
      log(p.name + ": " + o.features[s] + " trained and tested in " +
          std::to_string(secs(t1, now())) + " s");
    }
    POSECAST_RETURN_IF_ERROR(WriteFigures(pr, o, &result.files));
    result.protocols.push_back(std::move(pr));
  }
  const std::string json_path = (fs::path(o.out_dir) / "results.json").string();
  POSECAST_RETURN_IF_ERROR(AtomicFile::WriteAll(json_path, ExperimentJson(result, o)));
  result.files.insert(result.files.begin(), json_path);
  return result;
}

}  // namespace posecast

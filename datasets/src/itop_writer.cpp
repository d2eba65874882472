#include "posecast/datasets/itop_writer.h"

#include <hdf5.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <vector>

#include "durable.h"
#include "posecast/core/atomic_file.h"
#include "posecast/scenarios/simulation.h"
#include "quiet_hdf5.h"

namespace posecast {
namespace {

constexpr int kIdBytes = 8;  // "XX_YYYYY"
constexpr int kMaxFrames = 100000;

// When a write fails (a full disk), H5Fclose fails too and HDF5 keeps the half-closed file
// among its ids; the H5close it registers with atexit then closes it again and crashes
// (SIGSEGV in H5F__close_cb). posecast closes every file it opens itself, so the library's
// exit handler is turned off before HDF5 starts; a file whose close failed is left to the
// operating system, and its temporary is removed by AtomicFile.
const bool kNoHdf5AtExit = H5dont_atexit() >= 0;

// the operating system's reason for the HDF5 failure just reported (the sec2 driver's
// "error message = '...'", e.g. "No space left on device"); empty when HDF5 names none. Call
// it before any other HDF5 call, which clears the error stack.
std::string SystemCause() {
  std::string cause;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        auto* out = static_cast<std::string*>(data);
        const char* key = "error message = '";
        const char* m = e->desc != nullptr ? std::strstr(e->desc, key) : nullptr;
        if (m != nullptr && out->empty()) {
          m += std::strlen(key);
          const char* end = std::strchr(m, '\'');
          *out = end != nullptr ? std::string(m, end) : std::string(m);
        }
        return 0;
      },
      &cause);
  return cause;
}

// an HDF5 failure at `where`: an i/o error naming the system's cause when there is one
Status Hdf5Failure(const std::string& where, const std::string& what, const std::string& cause) {
  if (cause.empty()) return InternalError(where + ": HDF5 could not " + what);
  return IoError(where + ": HDF5 could not " + what + ": " + cause);
}

// one dataset growing along its first axis
struct Stream {
  hid_t dataset = -1;
  hid_t mem_type = -1;
  std::vector<hsize_t> inner;  // the dimensions after N
  hsize_t rows = 0;

  // closes the dataset (which writes its cached chunks); false, with *cause, when that failed
  bool Close(std::string* cause) {
    const bool ok = dataset < 0 || H5Dclose(dataset) >= 0;
    if (!ok && cause->empty()) *cause = SystemCause();
    dataset = -1;
    return ok;
  }
};

hid_t IdType() {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, kIdBytes);
  H5Tset_strpad(t, H5T_STR_NULLPAD);
  return t;
}

// a scalar attribute of the file's root group
bool WriteAttribute(hid_t file, const char* name, hid_t file_type, hid_t mem_type,
                    const void* value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(file, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT);
  const bool ok = attr >= 0 && H5Awrite(attr, mem_type, value) >= 0;
  if (attr >= 0) H5Aclose(attr);
  H5Sclose(space);
  return ok;
}

bool WriteStringAttribute(hid_t file, const char* name, const std::string& value) {
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, std::max<size_t>(1, value.size()));
  H5Tset_strpad(t, H5T_STR_NULLPAD);
  const std::string padded = value.empty() ? std::string(1, '\0') : value;
  const bool ok = WriteAttribute(file, name, t, t, padded.data());
  H5Tclose(t);
  return ok;
}

// the frames' camera on a file's root (ItopCamera)
bool WriteCamera(hid_t file, const ItopCamera& c) {
  const CameraIntrinsics& k = c.intrinsics;
  const int32_t w = k.width, h = k.height;
  bool ok = WriteAttribute(file, "width", H5T_STD_I32LE, H5T_NATIVE_INT32, &w) &&
            WriteAttribute(file, "height", H5T_STD_I32LE, H5T_NATIVE_INT32, &h);
  for (const auto& [name, v] :
       {std::pair<const char*, double>{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}})
    ok = ok && WriteAttribute(file, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v);
  ok = ok && WriteStringAttribute(file, "sensor", c.sensor);
  if (!c.resampled_from.empty())
    ok = ok && WriteStringAttribute(file, "resampled_from", c.resampled_from);
  return ok;
}

// the person number of an id "XX_YYYYY", or -1
int PersonOf(const std::string& id) {
  if (id.size() != kIdBytes || id[2] != '_' || !std::isdigit(static_cast<unsigned char>(id[0])) ||
      !std::isdigit(static_cast<unsigned char>(id[1])))
    return -1;
  return (id[0] - '0') * 10 + (id[1] - '0');
}

Status CreateStream(hid_t file, const char* name, hid_t file_type, hid_t mem_type,
                    std::vector<hsize_t> inner, int deflate, const std::string& where,
                    Stream* out) {
  std::vector<hsize_t> dims = {0}, max = {H5S_UNLIMITED}, chunk = {1};
  hsize_t per_row = 1;
  for (hsize_t d : inner) per_row *= d;
  const bool per_frame_image = per_row >= 1024;
  for (hsize_t d : inner) {
    dims.push_back(d);
    max.push_back(d);
    chunk.push_back(d);
  }
  // small per-frame rows share a chunk; images take one chunk each
  if (!per_frame_image) chunk[0] = 256;
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max.data());
  const hid_t props = H5Pcreate(H5P_DATASET_CREATE);
  // no creation or modification times in the object headers: the same frames give the same bytes
  H5Pset_obj_track_times(props, false);
  H5Pset_chunk(props, static_cast<int>(chunk.size()), chunk.data());
  if (deflate > 0 && per_frame_image) H5Pset_deflate(props, static_cast<unsigned>(deflate));
  out->dataset = H5Dcreate2(file, name, file_type, space, H5P_DEFAULT, props, H5P_DEFAULT);
  H5Pclose(props);
  H5Sclose(space);
  if (out->dataset < 0) return InternalError(where + ": HDF5 could not create '" + name + "'");
  out->mem_type = mem_type;
  out->inner = std::move(inner);
  return Status::Ok();
}

// writes one row (a frame's worth of values) at index rows
Status AppendRow(Stream* s, const void* values, const std::string& where) {
  std::vector<hsize_t> size = {s->rows + 1}, start = {s->rows}, count = {1};
  for (hsize_t d : s->inner) {
    size.push_back(d);
    start.push_back(0);
    count.push_back(d);
  }
  if (H5Dset_extent(s->dataset, size.data()) < 0)
    return Hdf5Failure(where, "extend a dataset", SystemCause());
  const hid_t file_space = H5Dget_space(s->dataset);
  H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  const hid_t mem_space = H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr);
  const herr_t rc = H5Dwrite(s->dataset, s->mem_type, mem_space, file_space, H5P_DEFAULT, values);
  const std::string cause = rc < 0 ? SystemCause() : std::string();
  H5Sclose(mem_space);
  H5Sclose(file_space);
  if (rc < 0) return Hdf5Failure(where, "write a frame", cause);
  ++s->rows;
  return Status::Ok();
}

}  // namespace

struct ItopWriter::Impl {
  std::string folder, depth_path, labels_path;
  AtomicFile depth_file{""}, labels_file{""};
  hid_t depth_h5 = -1, labels_h5 = -1, id_type = -1;
  Stream data, depth_id, labels_id, is_valid, visible, image_coords, world_coords, segmentation;
  int width = 0, height = 0;
  ItopWriterOptions options;
  int frames = 0;
  int subject = 0;
  std::map<int, int> person_frames;  // per person number, its frames in the file
  bool closed = false;
  // one frame's images in the file's types, reused from frame to frame
  std::vector<float> depth;
  std::vector<int8_t> seg;

  // closes every HDF5 handle; true when all closed cleanly, else *cause says why (or is empty)
  bool CloseHandles(std::string* cause) {
    bool ok = true;
    for (Stream* s : {&data, &depth_id, &labels_id, &is_valid, &visible, &image_coords,
                      &world_coords, &segmentation}) {
      ok = s->Close(cause) && ok;
    }
    if (id_type >= 0) H5Tclose(id_type);
    id_type = -1;
    for (hid_t* f : {&depth_h5, &labels_h5}) {
      if (*f < 0) continue;
      if (H5Fclose(*f) < 0) {
        ok = false;
        if (cause->empty()) *cause = SystemCause();
      }
      *f = -1;
    }
    return ok;
  }

  ~Impl() {
    QuietHdf5 quiet;
    std::string ignored;
    CloseHandles(&ignored);
    // the AtomicFile members remove the temporaries unless Close() committed them
  }
};

ItopWriter::ItopWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ItopWriter::~ItopWriter() = default;

StatusOr<std::unique_ptr<ItopWriter>> ItopWriter::Create(const std::string& folder,
                                                         const std::string& name, int width,
                                                         int height,
                                                         const ItopWriterOptions& options) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    return InvalidArgumentError("ITOP writer: frame size " + std::to_string(width) + " x " +
                                std::to_string(height) + " must be in [1, 16384] pixels");
  }
  if (options.resample && !options.camera)
    return InvalidArgumentError("ITOP writer: 'resample' needs the camera to resample into");
  if (options.camera) {
    const CameraIntrinsics& k = options.camera->intrinsics;
    POSECAST_RETURN_IF_ERROR(k.Validate().WithContext("ITOP writer camera"));
    if (k.width != width || k.height != height)
      return InvalidArgumentError("ITOP writer: the camera's " + std::to_string(k.width) + " x " +
                                  std::to_string(k.height) + " differs from the frame size " +
                                  std::to_string(width) + " x " + std::to_string(height));
  }
  if (options.subject_id < 0 || options.subject_id > 99) {
    return InvalidArgumentError("ITOP writer: 'subject_id' must be in [0, 99], got " +
                                std::to_string(options.subject_id));
  }
  if (options.deflate_level < 0 || options.deflate_level > 9) {
    return InvalidArgumentError("ITOP writer: 'deflate_level' must be in [0, 9], got " +
                                std::to_string(options.deflate_level));
  }
  if (name.empty() || name.find('/') != std::string::npos) {
    return InvalidArgumentError("ITOP writer: name '" + name + "' must be a non-empty file stem");
  }
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) {
    return NotFoundError("ITOP writer: folder " + folder + " does not exist");
  }
  // the pair's temporaries of an interrupted run (kept while their process runs)
  RemoveStaleTemporaries(folder);
  QuietHdf5 quiet;
  auto impl = std::make_unique<Impl>();
  impl->width = width;
  impl->height = height;
  impl->options = options;
  impl->subject = options.subject_id;
  impl->folder = folder;
  impl->depth_path = (std::filesystem::path(folder) / (name + "_depth_map.h5")).string();
  impl->labels_path = (std::filesystem::path(folder) / (name + "_labels.h5")).string();
  impl->depth_file = AtomicFile(impl->depth_path);
  impl->labels_file = AtomicFile(impl->labels_path);
  impl->depth_h5 =
      H5Fcreate(impl->depth_file.temp_path().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (impl->depth_h5 < 0) return IoError(impl->depth_file.temp_path() + ": HDF5 cannot create");
  impl->labels_h5 =
      H5Fcreate(impl->labels_file.temp_path().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (impl->labels_h5 < 0) return IoError(impl->labels_file.temp_path() + ": HDF5 cannot create");
  impl->id_type = IdType();
  if (!WriteStringAttribute(impl->labels_h5, "joint_8", kItopTorsoDefinition) ||
      (options.camera && (!WriteCamera(impl->depth_h5, *options.camera) ||
                          !WriteCamera(impl->labels_h5, *options.camera))))
    return InternalError(impl->depth_path + ": HDF5 could not write the camera attributes");

  const hsize_t h = height, w = width, j = kJointCount;
  const int z = options.deflate_level;
  const std::string& dp = impl->depth_path;
  const std::string& lp = impl->labels_path;
  Impl& m = *impl;
  POSECAST_RETURN_IF_ERROR(
      CreateStream(m.depth_h5, "data", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {h, w}, z, dp, &m.data));
  POSECAST_RETURN_IF_ERROR(
      CreateStream(m.depth_h5, "id", m.id_type, m.id_type, {}, 0, dp, &m.depth_id));
  POSECAST_RETURN_IF_ERROR(
      CreateStream(m.labels_h5, "id", m.id_type, m.id_type, {}, 0, lp, &m.labels_id));
  POSECAST_RETURN_IF_ERROR(CreateStream(m.labels_h5, "is_valid", H5T_STD_U8LE, H5T_NATIVE_UINT8, {},
                                        0, lp, &m.is_valid));
  POSECAST_RETURN_IF_ERROR(CreateStream(m.labels_h5, "visible_joints", H5T_STD_I32LE,
                                        H5T_NATIVE_INT32, {j}, 0, lp, &m.visible));
  POSECAST_RETURN_IF_ERROR(CreateStream(m.labels_h5, "image_coordinates", H5T_STD_I32LE,
                                        H5T_NATIVE_INT32, {j, 2}, 0, lp, &m.image_coords));
  POSECAST_RETURN_IF_ERROR(CreateStream(m.labels_h5, "real_world_coordinates", H5T_IEEE_F32LE,
                                        H5T_NATIVE_FLOAT, {j, 3}, 0, lp, &m.world_coords));
  POSECAST_RETURN_IF_ERROR(CreateStream(m.labels_h5, "segmentation", H5T_STD_I8LE, H5T_NATIVE_INT8,
                                        {h, w}, z, lp, &m.segmentation));
  return std::unique_ptr<ItopWriter>(new ItopWriter(std::move(impl)));
}

Status ItopWriter::SetSubjectId(int subject_id) {
  if (subject_id < 0 || subject_id > 99)
    return InvalidArgumentError(impl_->depth_path + ": ITOP person numbers are 00 to 99, got " +
                                std::to_string(subject_id));
  impl_->subject = subject_id;
  return Status::Ok();
}

namespace {

// ITOP's torso is visible when it projects onto a torso pixel of the frame whose reading lies
// at most kVisibleSurfaceDepthM in front of it: joints.csv's rule, on the written images
bool TorsoVisible(const FrameRecord& f, const Eigen::Vector3d& torso_camera) {
  if (!(torso_camera.z() > 0) || f.labels.empty()) return false;
  const Eigen::Vector2d p = f.camera.intrinsics.Project(torso_camera);
  const double col = std::floor(p.x() + 0.5), row = std::floor(p.y() + 0.5);
  if (!(col >= 0 && col < f.width && row >= 0 && row < f.height)) return false;
  const size_t i = static_cast<size_t>(row) * f.width + static_cast<size_t>(col);
  const float d = f.depth_m[i];
  return f.labels[i] == static_cast<uint8_t>(BodyPart::kTorso) && d > 0 && std::isfinite(d) &&
         d >= torso_camera.z() - kVisibleSurfaceDepthM;
}

}  // namespace

// the id of the next frame of person `person`, counting it; an error past 100000 frames
Status ItopWriter::NextId(int person, char* id) {
  Impl& m = *impl_;
  int& n = m.person_frames[person];
  if (n >= kMaxFrames)
    return InvalidArgumentError(m.depth_path + ": ITOP ids hold at most " +
                                std::to_string(kMaxFrames) + " frames per person and file");
  std::snprintf(id, 32, "%02d_%05d", person, n);
  return Status::Ok();
}

Status ItopWriter::Append(const FrameRecord& input, bool is_valid) {
  Impl& m = *impl_;
  if (m.closed) return InvalidArgumentError(m.depth_path + ": Append() after Close()");
  POSECAST_RETURN_IF_ERROR(input.Validate().WithContext(m.depth_path));
  std::optional<FrameRecord> resampled;
  if (m.options.resample) resampled = ResampleFrame(input, m.options.camera->intrinsics);
  const FrameRecord& frame = resampled ? *resampled : input;
  if (frame.width != m.width || frame.height != m.height) {
    return InvalidArgumentError(m.depth_path + ": frame is " + std::to_string(frame.width) + " x " +
                                std::to_string(frame.height) + ", the file holds " +
                                std::to_string(m.width) + " x " + std::to_string(m.height));
  }
  char id[32] = {0};  // the first kIdBytes are stored
  POSECAST_RETURN_IF_ERROR(NextId(m.subject, id));

  const size_t n = frame.depth_m.size();
  std::vector<float>& depth = m.depth;
  depth.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const float d = frame.depth_m[i];
    depth[i] = (d > 0 && std::isfinite(d)) ? d : 0.0f;
  }
  std::vector<int8_t>& seg = m.seg;
  seg.assign(n, -1);
  for (size_t i = 0; i < frame.labels.size(); ++i) {
    if (frame.labels[i] != 0) seg[i] = static_cast<int8_t>(frame.labels[i] - 1);
  }
  int32_t visible[kJointCount], uv[kJointCount][2];
  float xyz[kJointCount][3];
  const JointPositions15 world = ToItopJoints(frame.joints_world);
  for (int j = 0; j < kJointCount; ++j) {
    const Eigen::Vector3d c = frame.camera.pose.WorldToCamera(world[j]);
    // ITOP's torso is not a posecast joint: its visibility is read off the frame itself
    const bool seen = j == kItopTorsoIndex ? TorsoVisible(input, c) : frame.JointVisible(j);
    visible[j] = seen ? 1 : 0;
    xyz[j][0] = static_cast<float>(c.x());
    xyz[j][1] = static_cast<float>(-c.y());
    xyz[j][2] = static_cast<float>(c.z());
    if (c.z() > 0) {
      const Eigen::Vector2d p = frame.camera.intrinsics.Project(c);
      uv[j][0] = static_cast<int32_t>(std::lround(p.x()));
      uv[j][1] = static_cast<int32_t>(std::lround(p.y()));
    } else {
      uv[j][0] = uv[j][1] = -1;
    }
  }
  const uint8_t valid = is_valid ? 1 : 0;

  QuietHdf5 quiet;
  POSECAST_RETURN_IF_ERROR(AppendRow(&m.data, depth.data(), m.depth_path));
  POSECAST_RETURN_IF_ERROR(AppendRow(&m.depth_id, id, m.depth_path));
  POSECAST_RETURN_IF_ERROR(AppendRow(&m.labels_id, id, m.labels_path));
  POSECAST_RETURN_IF_ERROR(AppendRow(&m.is_valid, &valid, m.labels_path));
  POSECAST_RETURN_IF_ERROR(AppendRow(&m.visible, visible, m.labels_path));
  POSECAST_RETURN_IF_ERROR(AppendRow(&m.image_coords, uv, m.labels_path));
  POSECAST_RETURN_IF_ERROR(AppendRow(&m.world_coords, xyz, m.labels_path));
  POSECAST_RETURN_IF_ERROR(AppendRow(&m.segmentation, seg.data(), m.labels_path));
  ++m.person_frames[m.subject];
  ++m.frames;
  return Status::Ok();
}

Status ItopWriter::AppendFrom(const ItopPair& pair, int row) {
  Impl& m = *impl_;
  if (m.closed) return InvalidArgumentError(m.depth_path + ": AppendFrom() after Close()");
  if (pair.width != m.width || pair.height != m.height)
    return InvalidArgumentError(m.depth_path + ": frames are " + std::to_string(pair.width) +
                                " x " + std::to_string(pair.height) + ", the file holds " +
                                std::to_string(m.width) + " x " + std::to_string(m.height));
  const size_t n = static_cast<size_t>(m.width) * m.height, j = kJointCount;
  const size_t r = static_cast<size_t>(row);
  if (row < 0 || row >= pair.frames || pair.depth_m.size() < (r + 1) * n ||
      pair.segmentation.size() < (r + 1) * n || pair.is_valid.size() <= r ||
      pair.visible_joints.size() < (r + 1) * j || pair.image_coordinates.size() < (r + 1) * j * 2 ||
      pair.real_world_coordinates.size() < (r + 1) * j * 3)
    return InvalidArgumentError(m.depth_path + ": no row " + std::to_string(row) +
                                " in the pair to append");
  const int person = r < pair.ids.size() ? PersonOf(pair.ids[r]) : -1;
  if (person < 0)
    return InvalidArgumentError(m.depth_path + ": row " + std::to_string(row) +
                                " of the pair to append has no id \"XX_YYYYY\"");
  char id[32] = {0};
  POSECAST_RETURN_IF_ERROR(NextId(person, id));
  QuietHdf5 quiet;
  POSECAST_RETURN_IF_ERROR(AppendRow(&m.data, pair.depth_m.data() + r * n, m.depth_path));
  POSECAST_RETURN_IF_ERROR(AppendRow(&m.depth_id, id, m.depth_path));
  POSECAST_RETURN_IF_ERROR(AppendRow(&m.labels_id, id, m.labels_path));
  POSECAST_RETURN_IF_ERROR(AppendRow(&m.is_valid, pair.is_valid.data() + r, m.labels_path));
  POSECAST_RETURN_IF_ERROR(
      AppendRow(&m.visible, pair.visible_joints.data() + r * j, m.labels_path));
  POSECAST_RETURN_IF_ERROR(
      AppendRow(&m.image_coords, pair.image_coordinates.data() + r * j * 2, m.labels_path));
  POSECAST_RETURN_IF_ERROR(
      AppendRow(&m.world_coords, pair.real_world_coordinates.data() + r * j * 3, m.labels_path));
  POSECAST_RETURN_IF_ERROR(
      AppendRow(&m.segmentation, pair.segmentation.data() + r * n, m.labels_path));
  ++m.person_frames[person];
  ++m.frames;
  return Status::Ok();
}

Status ItopWriter::Close() {
  Impl& m = *impl_;
  if (m.closed) return Status::Ok();
  m.closed = true;
  bool ok;
  std::string cause;
  {
    QuietHdf5 quiet;
    ok = m.CloseHandles(&cause);
  }
  if (!ok) {
    m.depth_file.Discard();
    m.labels_file.Discard();
    return IoError(m.depth_path + ": HDF5 could not finish the files" +
                   (cause.empty() ? std::string() : ": " + cause));
  }
  if (m.options.fsync) {
    for (AtomicFile* f : {&m.depth_file, &m.labels_file}) {
      const Status synced = FsyncPath(f->temp_path());
      if (!synced.ok()) {
        m.depth_file.Discard();
        m.labels_file.Discard();
        return synced;
      }
    }
  }
  POSECAST_RETURN_IF_ERROR(m.depth_file.Commit());
  POSECAST_RETURN_IF_ERROR(m.labels_file.Commit());
  if (m.options.fsync) POSECAST_RETURN_IF_ERROR(FsyncPath(m.folder));
  return Status::Ok();
}

int ItopWriter::frame_count() const { return impl_->frames; }
const std::string& ItopWriter::depth_path() const { return impl_->depth_path; }
const std::string& ItopWriter::labels_path() const { return impl_->labels_path; }

}  // namespace posecast

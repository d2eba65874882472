#include "posecast/datasets/itop_reader.h"

#include <hdf5.h>

#include <algorithm>
#include <fstream>
#include <optional>
#include <utility>

#include "hdf5_chunks.h"
#include "posecast/core/file_read.h"
#include "quiet_hdf5.h"

namespace posecast {
namespace {

// the most values one dataset may hold: 2^31 (8 GiB of float32), far above any ITOP file
constexpr hsize_t kMaxElements = hsize_t{1} << 31;
// the largest HDF5 file opened, the most its values may inflate (see CheckStorage), and the
// bytes any dataset may hold without storing them
constexpr uint64_t kMaxHdf5FileBytes = uint64_t{1} << 40;
constexpr uint64_t kMaxInflation = 1100;
constexpr uint64_t kStorageSlackBytes = uint64_t{1} << 16;
// the largest element a dataset may have in the file: numbers, and ids of a few characters
constexpr size_t kMaxElementBytes = 256;

// one open HDF5 file, closed on scope exit
class H5File {
 public:
  explicit H5File(const std::string& path)
      : path_(path), id_(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT)) {}
  ~H5File() {
    if (id_ >= 0) H5Fclose(id_);
  }
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;
  Status Check() const {
    POSECAST_RETURN_IF_ERROR(CheckInputFile(path_, kMaxHdf5FileBytes, "HDF5").status());
    if (id_ < 0) return InvalidArgumentError(path_ + ": HDF5 cannot open the file");
    // the root group's index read whole before any lookup by name: HDF5 1.10 dereferences NULL
    // inside H5Dopen2 on some damaged symbol tables (found by the itop_hdf5 fuzzer) whose
    // B-tree this walk already finds damaged
    H5G_info_t info;
    if (H5Gget_info(id_, &info) < 0)
      return InvalidArgumentError(path_ +
                                  ": the file's root group is damaged (HDF5 cannot list it)");
    return Status::Ok();
  }

  // Only datasets whose values lie in this file are read: a virtual dataset (which may map
  // onto itself, and HDF5 then recurses until it crashes) or one in external raw files is
  // refused by name.
  Status CheckKind(hid_t ds, const char* name) const {
    const hid_t dcpl = H5Dget_create_plist(ds);
    if (dcpl < 0) return InvalidArgumentError(path_ + ": cannot read the layout of '" + name + "'");
    const H5D_layout_t layout = H5Pget_layout(dcpl);
    const int external = H5Pget_external_count(dcpl);
    // HDF5 allocates a whole chunk to read any part of it, and a chunk's shape may exceed the
    // dataset's: a 5 KB file with a 3.9 GB chunk (found by the itop_hdf5 fuzzer) must be refused
    // before the read, by the same inflation bound as the values (CheckStorage)
    uint64_t chunk_bytes = 0;
    if (layout == H5D_CHUNKED) {
      hsize_t dims[H5S_MAX_RANK];
      const int rank = H5Pget_chunk(dcpl, H5S_MAX_RANK, dims);
      const hid_t type = H5Dget_type(ds);
      chunk_bytes = type >= 0 ? H5Tget_size(type) : 0;
      if (type >= 0) H5Tclose(type);
      for (int d = 0; d < rank && chunk_bytes > 0; ++d)
        chunk_bytes = dims[d] > (uint64_t{1} << 62) / chunk_bytes ? (uint64_t{1} << 62)
                                                                  : chunk_bytes * dims[d];
      if (rank <= 0) chunk_bytes = uint64_t{1} << 62;
    }
    H5Pclose(dcpl);
    if (layout == H5D_VIRTUAL)
      return UnsupportedError(path_ + ": '" + name +
                              "' is a virtual dataset; expected its values stored in this file");
    if (external != 0)
      return UnsupportedError(path_ + ": '" + name +
                              "' is stored in external files; expected its values in this file");
    if (layout != H5D_CONTIGUOUS && layout != H5D_CHUNKED && layout != H5D_COMPACT)
      return InvalidArgumentError(path_ + ": '" + name + "' has an unknown storage layout");
    // HDF5 converts through a buffer of at least one file element: an integer type of 3.9 GB
    // (found by the itop_hdf5 fuzzer) would be allocated whole. ITOP's values are numbers and
    // short ids.
    const hid_t file_type = H5Dget_type(ds);
    const size_t element_bytes = file_type >= 0 ? H5Tget_size(file_type) : 0;
    if (file_type >= 0) H5Tclose(file_type);
    if (element_bytes == 0 || element_bytes > kMaxElementBytes)
      return InvalidArgumentError(path_ + ": '" + name + "' has elements of " +
                                  std::to_string(element_bytes) + " bytes; expected 1 to " +
                                  std::to_string(kMaxElementBytes));
    // a compact dataset's values live in its header; HDF5 1.10 copies the dataspace's size out
    // of it without comparing (a dataspace of 4 x 15 x 3 over 2 x 15 x 3 stored values is read
    // 360 bytes past them)
    if (layout == H5D_COMPACT) {
      const hid_t space = H5Dget_space(ds);
      const hssize_t points = space >= 0 ? H5Sget_simple_extent_npoints(space) : -1;
      if (space >= 0) H5Sclose(space);
      const uint64_t stored = H5Dget_storage_size(ds);
      if (points < 0 || stored != static_cast<uint64_t>(points) * element_bytes)
        return InvalidArgumentError(path_ + ": '" + name + "' is compact with " +
                                    std::to_string(stored) + " bytes stored for " +
                                    std::to_string(points) + " values of " +
                                    std::to_string(element_bytes) + " bytes");
    }
    if (layout == H5D_CHUNKED) {
      const uint64_t allowed = H5Dget_storage_size(ds) * kMaxInflation + kStorageSlackBytes;
      if (chunk_bytes > allowed)
        return InvalidArgumentError(
            path_ + ": '" + name + "' has chunks of " + std::to_string(chunk_bytes) +
            " bytes, more than the file can hold for it (at most " + std::to_string(allowed) + ")");
    }
    return Status::Ok();
  }

  // A dataset's shape may claim far more values than the file stores (unwritten values read as
  // the fill value): 2e7 rows in a 1.4 KB file would take gigabytes. What is read must be at
  // most kMaxInflation times the bytes the dataset takes in the file (deflate's best ratio is
  // about 1032:1, so a compressed ITOP dataset always passes), plus a little for tiny ones.
  Status CheckStorage(hid_t ds, const char* name, uint64_t bytes) const {
    const uint64_t stored = H5Dget_storage_size(ds);
    const uint64_t allowed = stored * kMaxInflation + kStorageSlackBytes;
    if (bytes <= allowed) return Status::Ok();
    return InvalidArgumentError(path_ + ": '" + name + "' claims " + std::to_string(bytes) +
                                " bytes of values but stores " + std::to_string(stored) +
                                " in the file; expected at most " + std::to_string(kMaxInflation) +
                                " times that");
  }

  // reads dataset `name`, whose shape must be (N, inner...), as `mem_type` into *out; *n = N.
  // With `rows`, only rows [rows->first, rows->first + rows->second) are read (they must be in
  // the file), and *out holds just them.
  template <typename T>
  Status Read(const char* name, hid_t mem_type, const std::vector<hsize_t>& inner, hsize_t* n,
              std::vector<T>* out,
              const std::optional<std::pair<hsize_t, hsize_t>>& rows = std::nullopt) const {
    const hid_t ds = H5Dopen2(id_, name, H5P_DEFAULT);
    if (ds < 0) return InvalidArgumentError(path_ + ": no dataset '" + name + "'");
    if (Status kind = CheckKind(ds, name); !kind.ok()) {
      H5Dclose(ds);
      return kind;
    }
    const hid_t space = H5Dget_space(ds);
    const int rank = H5Sget_simple_extent_ndims(space);
    std::vector<hsize_t> dims(rank > 0 ? rank : 0);
    Status status = Status::Ok();
    if (rank != static_cast<int>(inner.size()) + 1 ||
        H5Sget_simple_extent_dims(space, dims.data(), nullptr) != rank ||
        !std::equal(inner.begin(), inner.end(), dims.begin() + 1)) {
      std::string want = "N", got;
      for (hsize_t d : inner) want += " x " + std::to_string(d);
      for (size_t i = 0; i < dims.size(); ++i) got += (i ? " x " : "") + std::to_string(dims[i]);
      status = InvalidArgumentError(path_ + ": '" + name + "' must be " + want + ", got " +
                                    (got.empty() ? "a scalar" : got));
    } else {
      // the element count, refused before it can wrap or ask for more than an ITOP file holds
      hsize_t count = 1;
      bool fits = true;
      for (hsize_t d : dims) {
        if (d != 0 && count > kMaxElements / d) fits = false;
        count = fits ? count * d : 0;
      }
      if (!fits) {
        H5Sclose(space);
        H5Dclose(ds);
        return InvalidArgumentError(path_ + ": '" + name + "' holds more than " +
                                    std::to_string(kMaxElements) + " values");
      }
      *n = dims[0];
      hid_t mem_space = H5S_ALL, file_space = H5S_ALL;
      if (rows) {
        if (rows->first > dims[0] || rows->second > dims[0] - rows->first) {
          H5Sclose(space);
          H5Dclose(ds);
          return InvalidArgumentError(path_ + ": '" + name + "' has " + std::to_string(dims[0]) +
                                      " rows, not rows " + std::to_string(rows->first) + " to " +
                                      std::to_string(rows->first + rows->second));
        }
        std::vector<hsize_t> start(dims.size(), 0), shape = dims;
        start[0] = rows->first;
        shape[0] = rows->second;
        count = dims[0] ? count / dims[0] * rows->second : 0;
        file_space = space;
        H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, shape.data(),
                            nullptr);
        mem_space = H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr);
      }
      status = CheckStorage(ds, name, count * sizeof(T));
      if (status.ok())
        status = CheckStoredChunks(ds, path_ + ": '" + name + "'", dims, rows ? rows->first : 0,
                                   rows ? rows->second : *n);
      if (status.ok()) out->resize(count);
      if (status.ok() && count > 0 &&
          H5Dread(ds, mem_type, mem_space, file_space, H5P_DEFAULT, out->data()) < 0)
        status = InvalidArgumentError(path_ + ": cannot read '" + name + "' as its ITOP type");
      if (mem_space != H5S_ALL) H5Sclose(mem_space);
    }
    H5Sclose(space);
    H5Dclose(ds);
    return status;
  }

  // the shape of dataset `name`; false when it is missing
  bool Dims(const char* name, std::vector<hsize_t>* dims) const {
    const hid_t ds = H5Dopen2(id_, name, H5P_DEFAULT);
    if (ds < 0) return false;
    const hid_t space = H5Dget_space(ds);
    const int rank = H5Sget_simple_extent_ndims(space);
    dims->assign(rank > 0 ? rank : 0, 0);
    if (rank > 0) H5Sget_simple_extent_dims(space, dims->data(), nullptr);
    H5Sclose(space);
    H5Dclose(ds);
    return true;
  }

  // the N fixed-length 8-byte id strings of dataset `name`
  Status ReadIds(const char* name, hsize_t* n, std::vector<std::string>* ids) const {
    std::vector<hsize_t> dims;
    if (!Dims(name, &dims)) return InvalidArgumentError(path_ + ": no dataset '" + name + "'");
    if (dims.size() != 1)
      return InvalidArgumentError(path_ + ": '" + name + "' must be a list of N ids");
    *n = dims[0];
    if (*n > kMaxElements / 8)
      return InvalidArgumentError(path_ + ": '" + name + "' lists more than " +
                                  std::to_string(kMaxElements / 8) + " ids");
    const hid_t ds = H5Dopen2(id_, name, H5P_DEFAULT);
    Status checked = CheckKind(ds, name);
    if (checked.ok()) checked = CheckStorage(ds, name, *n * 8);
    if (checked.ok()) checked = CheckStoredChunks(ds, path_ + ": '" + name + "'", dims, 0, *n);
    if (!checked.ok()) {
      H5Dclose(ds);
      return checked;
    }
    std::vector<char> bytes(*n * 8);
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, 8);
    H5Tset_strpad(type, H5T_STR_NULLPAD);
    const herr_t rc = *n ? H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) : 0;
    H5Tclose(type);
    H5Dclose(ds);
    if (rc < 0) return InvalidArgumentError(path_ + ": cannot read '" + name + "' as strings");
    ids->clear();
    for (hsize_t i = 0; i < *n; ++i) {
      std::string id(bytes.data() + 8 * i, 8);
      const size_t nul = id.find('\0');
      if (nul != std::string::npos) id.resize(nul);
      ids->push_back(id);
    }
    return Status::Ok();
  }

  // the root group's attribute `name` as a double (any numeric type); nullopt when absent
  std::optional<double> NumberAttribute(const char* name) const {
    if (H5Aexists(id_, name) <= 0) return std::nullopt;
    const hid_t a = H5Aopen(id_, name, H5P_DEFAULT);
    if (a < 0) return std::nullopt;
    const hid_t space = H5Aget_space(a);
    const bool scalar = H5Sget_simple_extent_npoints(space) == 1;
    H5Sclose(space);
    double v = 0;
    const bool ok = scalar && H5Aread(a, H5T_NATIVE_DOUBLE, &v) >= 0;
    H5Aclose(a);
    return ok ? std::optional<double>(v) : std::nullopt;
  }

  // the root group's fixed-length string attribute `name` (at most 4 KiB); "" when absent
  std::string StringAttribute(const char* name) const {
    if (H5Aexists(id_, name) <= 0) return "";
    const hid_t a = H5Aopen(id_, name, H5P_DEFAULT);
    if (a < 0) return "";
    const hid_t type = H5Aget_type(a), space = H5Aget_space(a);
    std::string out;
    const size_t size = H5Tget_size(type);
    if (H5Tget_class(type) == H5T_STRING && !H5Tis_variable_str(type) && size <= 4096 &&
        H5Sget_simple_extent_npoints(space) == 1) {
      std::vector<char> bytes(size + 1, '\0');
      const hid_t mem = H5Tcopy(H5T_C_S1);
      H5Tset_size(mem, size);
      H5Tset_strpad(mem, H5T_STR_NULLPAD);
      if (H5Aread(a, mem, bytes.data()) >= 0) out = std::string(bytes.data());
      H5Tclose(mem);
    }
    H5Sclose(space);
    H5Tclose(type);
    H5Aclose(a);
    return out;
  }

  // the camera attributes (ItopCamera), when the file has them; an error names a bad one
  StatusOr<std::optional<ItopCamera>> Camera() const {
    const std::optional<double> w = NumberAttribute("width"), h = NumberAttribute("height"),
                                fx = NumberAttribute("fx"), fy = NumberAttribute("fy"),
                                cx = NumberAttribute("cx"), cy = NumberAttribute("cy");
    if (!w && !h && !fx && !fy && !cx && !cy) return std::optional<ItopCamera>();
    if (!w || !h || !fx || !fy || !cx || !cy)
      return InvalidArgumentError(path_ +
                                  ": camera attributes must be all of width, height, fx, fy, cx "
                                  "and cy, or none");
    ItopCamera c;
    if (!(*w >= 1 && *w <= 16384 && *h >= 1 && *h <= 16384))
      return InvalidArgumentError(path_ +
                                  ": attributes 'width' and 'height' must be in [1, 16384]");
    c.intrinsics.width = static_cast<int>(*w);
    c.intrinsics.height = static_cast<int>(*h);
    c.intrinsics.fx = *fx;
    c.intrinsics.fy = *fy;
    c.intrinsics.cx = *cx;
    c.intrinsics.cy = *cy;
    POSECAST_RETURN_IF_ERROR(c.intrinsics.Validate().WithContext(path_ + ": camera attributes"));
    c.sensor = StringAttribute("sensor");
    c.resampled_from = StringAttribute("resampled_from");
    return std::optional<ItopCamera>(c);
  }

 private:
  std::string path_;
  hid_t id_;
};

Status SameCount(const std::string& path, const char* name, hsize_t n, hsize_t frames) {
  if (n == frames) return Status::Ok();
  return InvalidArgumentError(path + ": '" + name + "' holds " + std::to_string(n) +
                              " frames, 'id' " + std::to_string(frames));
}

}  // namespace

bool IsHdf5File(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {0};
  in.read(sig, 8);
  return in.gcount() == 8 && std::string(sig, 8) == std::string("\x89HDF\r\n\x1a\n", 8);
}

StatusOr<ItopPair> ReadItopPair(const std::string& depth_map_h5, const std::string& labels_h5) {
  return ReadItopPairRows(depth_map_h5, labels_h5, 0, -1);
}

StatusOr<ItopPair> ReadItopPairRows(const std::string& depth_map_h5, const std::string& labels_h5,
                                    int64_t first, int64_t count) {
  QuietHdf5 quiet;
  const H5File depth(depth_map_h5), labels(labels_h5);
  POSECAST_RETURN_IF_ERROR(depth.Check());
  POSECAST_RETURN_IF_ERROR(labels.Check());
  ItopPair p;
  hsize_t n = 0, m = 0;
  POSECAST_RETURN_IF_ERROR(depth.ReadIds("id", &n, &p.ids));
  std::vector<std::string> label_ids;
  POSECAST_RETURN_IF_ERROR(labels.ReadIds("id", &m, &label_ids));
  if (label_ids != p.ids)
    return InvalidArgumentError(labels_h5 + ": its 'id' list differs from " + depth_map_h5 + "'s");
  if (first < 0 || static_cast<hsize_t>(first) > n ||
      (count >= 0 && static_cast<hsize_t>(count) > n - first))
    return InvalidArgumentError(depth_map_h5 + ": holds " + std::to_string(n) +
                                " frames, not frames " + std::to_string(first) + " to " +
                                std::to_string(first + count));
  const std::pair<hsize_t, hsize_t> rows(first, count < 0 ? n - first : count);
  p.ids.erase(p.ids.begin() + rows.first + rows.second, p.ids.end());
  p.ids.erase(p.ids.begin(), p.ids.begin() + rows.first);
  // the image size comes from the data's own shape
  std::vector<hsize_t> dims;
  if (!depth.Dims("data", &dims)) return InvalidArgumentError(depth_map_h5 + ": no dataset 'data'");
  if (dims.size() != 3) return InvalidArgumentError(depth_map_h5 + ": 'data' must be N x H x W");
  const hsize_t h = dims[1], w = dims[2], j = 15;
  POSECAST_RETURN_IF_ERROR(depth.Read("data", H5T_NATIVE_FLOAT, {h, w}, &m, &p.depth_m, rows));
  POSECAST_RETURN_IF_ERROR(SameCount(depth_map_h5, "data", m, n));
  POSECAST_RETURN_IF_ERROR(labels.Read("is_valid", H5T_NATIVE_UINT8, {}, &m, &p.is_valid, rows));
  POSECAST_RETURN_IF_ERROR(SameCount(labels_h5, "is_valid", m, n));
  POSECAST_RETURN_IF_ERROR(
      labels.Read("visible_joints", H5T_NATIVE_INT32, {j}, &m, &p.visible_joints, rows));
  POSECAST_RETURN_IF_ERROR(SameCount(labels_h5, "visible_joints", m, n));
  POSECAST_RETURN_IF_ERROR(
      labels.Read("image_coordinates", H5T_NATIVE_INT32, {j, 2}, &m, &p.image_coordinates, rows));
  POSECAST_RETURN_IF_ERROR(SameCount(labels_h5, "image_coordinates", m, n));
  POSECAST_RETURN_IF_ERROR(labels.Read("real_world_coordinates", H5T_NATIVE_FLOAT, {j, 3}, &m,
                                       &p.real_world_coordinates, rows));
  POSECAST_RETURN_IF_ERROR(SameCount(labels_h5, "real_world_coordinates", m, n));
  POSECAST_RETURN_IF_ERROR(
      labels.Read("segmentation", H5T_NATIVE_INT8, {h, w}, &m, &p.segmentation, rows));
  POSECAST_RETURN_IF_ERROR(SameCount(labels_h5, "segmentation", m, n));
  p.frames = static_cast<int>(rows.second);
  p.height = static_cast<int>(h);
  p.width = static_cast<int>(w);
  POSECAST_ASSIGN_OR_RETURN(p.camera, depth.Camera());
  if (p.camera &&
      (p.camera->intrinsics.width != p.width || p.camera->intrinsics.height != p.height))
    return InvalidArgumentError(depth_map_h5 + ": attributes 'width' and 'height' say " +
                                std::to_string(p.camera->intrinsics.width) + " x " +
                                std::to_string(p.camera->intrinsics.height) + ", 'data' holds " +
                                std::to_string(p.width) + " x " + std::to_string(p.height));
  p.joint_8 = labels.StringAttribute("joint_8");
  return p;
}

StatusOr<std::vector<JointPositions15>> ReadItopJointRows(const std::string& h5_path) {
  QuietHdf5 quiet;
  const H5File file(h5_path);
  POSECAST_RETURN_IF_ERROR(file.Check());
  std::vector<float> v;
  hsize_t n = 0;
  Status s = file.Read("real_world_coordinates", H5T_NATIVE_FLOAT, {15, 3}, &n, &v);
  if (!s.ok() && s.message().find("no dataset") != std::string::npos)
    return InvalidArgumentError(h5_path + ": no dataset 'real_world_coordinates' (ITOP labels)");
  POSECAST_RETURN_IF_ERROR(s);
  std::vector<JointPositions15> rows(n);
  for (size_t r = 0; r < rows.size(); ++r)
    for (int j = 0; j < 15; ++j)
      for (int k = 0; k < 3; ++k) rows[r][j][k] = v[r * 45 + j * 3 + k];
  return rows;
}

}  // namespace posecast

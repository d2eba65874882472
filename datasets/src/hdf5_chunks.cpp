#include "hdf5_chunks.h"

#include <zlib.h>

#include <algorithm>
#include <cstdint>

namespace posecast {
namespace {

struct Filter {
  H5Z_filter_t id;
  std::string name;
};

// the bytes `in` inflates to (zlib's format, as HDF5's deflate filter writes it), counted into a
// scratch buffer; -1 when the stream is damaged, `limit` + 1 as soon as it exceeds `limit`
int64_t InflatedBytes(const std::vector<unsigned char>& in, size_t size, uint64_t limit) {
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return -1;
  z.next_in = const_cast<unsigned char*>(in.data());
  z.avail_in = static_cast<uInt>(size);
  unsigned char scratch[1 << 15];
  uint64_t total = 0;
  int rc = Z_OK;
  while (rc == Z_OK && total <= limit) {
    z.next_out = scratch;
    z.avail_out = sizeof scratch;
    rc = inflate(&z, Z_NO_FLUSH);
    total += sizeof scratch - z.avail_out;
    if (rc == Z_BUF_ERROR && z.avail_in == 0) break;  // the stream ends early
  }
  inflateEnd(&z);
  if (total > limit) return static_cast<int64_t>(limit) + 1;
  return rc == Z_STREAM_END ? static_cast<int64_t>(total) : -1;
}

std::string Offset(const std::vector<hsize_t>& offset) {
  std::string s;
  for (size_t d = 0; d < offset.size(); ++d) s += (d ? ", " : "") + std::to_string(offset[d]);
  return "(" + s + ")";
}

}  // namespace

Status CheckStoredChunks(hid_t ds, const std::string& what, const std::vector<hsize_t>& dims,
                         hsize_t first, hsize_t rows) {
  const hid_t dcpl = H5Dget_create_plist(ds);
  if (dcpl < 0) return InvalidArgumentError(what + ": cannot read its layout");
  std::vector<hsize_t> chunk(H5S_MAX_RANK, 0);
  const bool chunked = H5Pget_layout(dcpl) == H5D_CHUNKED;
  const int rank = chunked ? H5Pget_chunk(dcpl, H5S_MAX_RANK, chunk.data()) : 0;
  std::vector<Filter> filters;
  for (int i = 0, n = chunked ? H5Pget_nfilters(dcpl) : 0; i < n; ++i) {
    unsigned flags = 0, config = 0;
    size_t values = 0;
    char name[64] = {};
    const H5Z_filter_t id = H5Pget_filter2(dcpl, static_cast<unsigned>(i), &flags, &values, nullptr,
                                           sizeof name, name, &config);
    filters.push_back({id, name});
  }
  H5Pclose(dcpl);
  if (!chunked || rows == 0) return Status::Ok();
  if (rank != static_cast<int>(dims.size()) ||
      std::any_of(chunk.begin(), chunk.begin() + rank, [](hsize_t c) { return c == 0; }))
    return InvalidArgumentError(what + " has chunks of rank " + std::to_string(rank) +
                                " for values of rank " + std::to_string(dims.size()));
  // shuffle* deflate? fletcher32?: a pipeline whose sizes this check can follow
  int stage = 0;
  for (const Filter& f : filters) {
    const int at = f.id == H5Z_FILTER_SHUFFLE      ? 0
                   : f.id == H5Z_FILTER_DEFLATE    ? 1
                   : f.id == H5Z_FILTER_FLETCHER32 ? 2
                                                   : -1;
    if (at < 0)
      return UnsupportedError(what + " is stored through the HDF5 filter " + std::to_string(f.id) +
                              " ('" + f.name +
                              "'); expected none, or shuffle, deflate and fletcher32");
    if (at < stage || (at == stage && at != 0))
      return UnsupportedError(what + " applies its filters in an order posecast does not read; " +
                              "expected shuffle, then deflate, then fletcher32");
    stage = at;
  }
  const hid_t type = H5Dget_type(ds);
  uint64_t chunk_bytes = type >= 0 ? H5Tget_size(type) : 0;
  if (type >= 0) H5Tclose(type);
  for (int d = 0; d < rank; ++d) chunk_bytes *= chunk[d];  // the caller bounds it
  // the chunk grid over the rows read: the first chunk and the count per dimension
  std::vector<hsize_t> lo(rank, 0), count(rank, 0);
  uint64_t chunks = 1;
  for (int d = 0; d < rank; ++d) {
    const hsize_t begin = d == 0 ? first : 0, end = d == 0 ? first + rows : dims[d];
    lo[d] = begin / chunk[d];
    count[d] = end == 0 ? 0 : (end - 1) / chunk[d] - lo[d] + 1;
    chunks = count[d] != 0 && chunks > kMaxChunksPerRead / count[d] ? kMaxChunksPerRead + 1
                                                                    : chunks * count[d];
  }
  if (chunks > kMaxChunksPerRead)
    return InvalidArgumentError(what + " is read from more than " +
                                std::to_string(kMaxChunksPerRead) + " chunks");
  // a chunk lies in the file, and deflate adds at most a few bytes per kilobyte to what it stores
  hsize_t file_bytes = 0;
  const hid_t file = H5Iget_file_id(ds);
  if (file >= 0) {
    if (H5Fget_filesize(file, &file_bytes) < 0) file_bytes = 0;
    H5Fclose(file);
  }
  const uint64_t most_stored = chunk_bytes + chunk_bytes / 100 + 4096;
  std::vector<hsize_t> at(rank, 0), offset(rank, 0);
  std::vector<unsigned char> raw;
  for (uint64_t c = 0; c < chunks; ++c) {
    for (int d = 0; d < rank; ++d) offset[d] = (lo[d] + at[d]) * chunk[d];
    for (int d = rank - 1; d >= 0 && ++at[d] == count[d]; --d) at[d] = 0;
    // the size the chunk index records (H5Dget_chunk_storage_size answers an unfiltered chunk's
    // size from the chunk shape, not from the index)
    unsigned mask = 0;
    haddr_t address = HADDR_UNDEF;
    hsize_t stored = 0;
    // a damaged index is refused here: HDF5's read of such a chunk went past its buffer (found
    // by the itop_hdf5 fuzzer)
    if (H5Dget_chunk_info_by_coord(ds, offset.data(), &mask, &address, &stored) < 0)
      return InvalidArgumentError(what + ": its chunk index cannot be read at " + Offset(offset) +
                                  " (the file is damaged)");
    if (address == HADDR_UNDEF || stored == 0) continue;  // never written: the fill value
    if (stored > most_stored || (file_bytes > 0 && stored > file_bytes))
      return InvalidArgumentError(what + " stores its chunk at " + Offset(offset) + " in " +
                                  std::to_string(stored) + " bytes, more than the file (" +
                                  std::to_string(file_bytes) + " bytes) or a chunk of " +
                                  std::to_string(chunk_bytes) + " bytes can take");
    // the filters undone, last first, following the size (a filter whose bit is set in the
    // chunk's mask was skipped when it was written)
    int64_t bytes = static_cast<int64_t>(stored);
    bool read = false;
    for (size_t i = filters.size(); i-- > 0;) {
      if (mask & (1u << i)) continue;
      if (filters[i].id == H5Z_FILTER_FLETCHER32) {
        bytes -= 4;
      } else if (filters[i].id == H5Z_FILTER_DEFLATE) {
        if (!read) {
          raw.resize(stored);
          unsigned raw_mask = 0;
          if (H5Dread_chunk(ds, H5P_DEFAULT, offset.data(), &raw_mask, raw.data()) < 0)
            return InvalidArgumentError(what + ": cannot read its chunk at " + Offset(offset));
          read = true;
        }
        bytes = bytes < 0 ? -1 : InflatedBytes(raw, static_cast<size_t>(bytes), chunk_bytes);
        if (bytes < 0)
          return InvalidArgumentError(what + ": its chunk at " + Offset(offset) +
                                      " is not a whole deflate stream");
      }
    }
    if (bytes != static_cast<int64_t>(chunk_bytes))
      return InvalidArgumentError(what + " stores its chunk at " + Offset(offset) + " as " +
                                  (bytes > static_cast<int64_t>(chunk_bytes)
                                       ? "more than " + std::to_string(chunk_bytes)
                                       : std::to_string(std::max<int64_t>(bytes, 0))) +
                                  " bytes" + (read ? " once inflated" : "") + "; a chunk takes " +
                                  std::to_string(chunk_bytes));
  }
  return Status::Ok();
}

}  // namespace posecast

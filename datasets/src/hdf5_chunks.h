// Private to datasets/: the chunks of an HDF5 dataset checked against its chunk shape before
// HDF5 1.10 reads them. HDF5 copies a whole chunk's bytes out of the buffer that holds the
// chunk as stored (unfiltered) or as its filters returned it (inflated), without comparing the
// two sizes: a file whose layout message claims a larger chunk than was written (found by the
// itop_hdf5 fuzzer: chunks of 256 x 15 values stored in 60 bytes) is read past that buffer.
#pragma once

#include <hdf5.h>

#include <string>
#include <vector>

#include "posecast/core/status.h"

namespace posecast {

/// The most chunks one read may look up: an ITOP file has one or a few per frame.
inline constexpr unsigned long long kMaxChunksPerRead = 1ull << 22;

/// Checks every stored chunk of rows [first, first + rows) of dataset `ds`, whose shape is
/// `dims`: unfiltered, it must take exactly the chunk's bytes; filtered, its filters undone must
/// give exactly them (each deflated chunk is inflated once here, into a scratch buffer). A chunk
/// never written reads as the fill value and passes. The filters read are shuffle, deflate and
/// fletcher32 (in the order h5py and h5repack write them: shuffle, then deflate, then
/// fletcher32); any other pipeline is refused by name. A dataset that is not chunked passes.
/// Errors start with `what` (e.g. "file.h5: 'data'").
Status CheckStoredChunks(hid_t ds, const std::string& what, const std::vector<hsize_t>& dims,
                         hsize_t first, hsize_t rows);

}  // namespace posecast

// ITOP HDF5 files (datasets/itop_reader.h): the bytes as a file, read as a joint-row file
// (ReadItopJointRows) and as both halves of a pair (ReadItopPair, and its first row alone).
#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_file.h"
#include "posecast/datasets/itop_reader.h"

// HDF5 1.10's H5Dopen2 leaks the object header it failed to load from a damaged file (allocated
// under H5O_protect, never freed), and posecast cannot free it. LeakSanitizer's fast unwinder
// stops at the first frame inside libhdf5 (built without frame pointers), so the suppression
// can only name the library: a handle posecast forgot to close would be exempted too (the
// reader's unit tests open and close every handle on their paths).
extern "C" const char* __lsan_default_suppressions() { return "leak:libhdf5\n"; }

// HDF5's metadata cache (H5C_protect) asks malloc for what a damaged header says, e.g. 5e18
// bytes; glibc then returns NULL and HDF5 fails the open with an error, which is what a user
// gets. ASan aborts on a request above its 1 TiB maximum instead, unless told to return NULL as
// glibc does. Requests from 2 GiB up to that maximum still fail the fuzzer (libFuzzer's
// -malloc_limit_mb), so posecast's own sizing stays checked.
extern "C" const char* __asan_default_options() { return "allocator_may_return_null=1"; }

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // no free lists: HDF5 then returns what it frees to malloc, so that libFuzzer's per-input
  // malloc/free balance (its cheap leak test) holds and it need not run LeakSanitizer each time
  H5set_free_list_limits(0, 0, 0, 0, 0, 0);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using posecast::fuzz::CheckErrorMessage;
  const std::string path = posecast::fuzz::WriteScratchFile("itop.h5", data, size);
  (void)posecast::IsHdf5File(path);
  CheckErrorMessage(posecast::ReadItopJointRows(path).status());
  CheckErrorMessage(posecast::ReadItopPair(path, path).status());
  CheckErrorMessage(posecast::ReadItopPairRows(path, path, 0, 1).status());
  return 0;
}

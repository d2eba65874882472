/* loader.h: finding, opening and checking the posecast plug-in from any C or C++ host.
 *
 * Search order of posecast_plugin_load():
 *   1. `path`, when not NULL: that file only (a failure is reported, nothing else is tried);
 *   2. each entry of $POSECAST_PLUGIN_PATH (colon-separated; an entry is a plug-in file, or a
 *      folder holding libposecast_plugin.so);
 *   3. each folder of `extra_dirs` (colon-separated, may be NULL), e.g. next to the host;
 *   4. the plug-in folder of the posecast package the host was built against: a host of
 *      find_package(posecast) gets POSECAST_PACKAGE_PLUGIN_DIR defined by the package (the
 *      folder where the found tree is now, so a relocated install works), and
 *      posecast_plugin_load() below passes it to posecast_plugin_load_from();
 *   5. the install directory compiled into the loader (POSECAST_PLUGIN_INSTALL_DIR,
 *      <prefix>/lib/posecast as configured).
 * The first candidate that exists is opened; its table is accepted when its major ABI version
 * equals the host's, its minor is not newer than the host's, and its struct_size covers every
 * field of its minor. A candidate that exists but fails these checks is an error (the search
 * does not silently skip to an older copy).
 */
#ifndef POSECAST_PLUGIN_LOADER_H_
#define POSECAST_PLUGIN_LOADER_H_

#include <stddef.h>

#include "posecast/plugin/posecast_plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The file name of the plug-in inside a folder. */
#define POSECAST_PLUGIN_FILE_NAME "libposecast_plugin.so"

/* A loaded plug-in. Plain data: the host owns it and passes it to posecast_plugin_unload(). */
typedef struct posecast_loaded_plugin {
  void* handle;               /* dlopen() handle */
  const posecast_plugin* api; /* the checked function table */
  char path[4096];            /* the file that was opened */
} posecast_loaded_plugin;

/* Finds, opens and checks the plug-in (see the search order above) for a host built against
 * ABI `host_abi_version` (normally POSECAST_PLUGIN_ABI_VERSION). On success fills *out and, when
 * `message` is not NULL, writes "loaded <path>: <name> <version>, ABI <major>.<minor>". On
 * failure *out is zeroed and `message` says what was tried and why each candidate failed. */
posecast_status posecast_plugin_load(const char* path, const char* extra_dirs,
                                     uint32_t host_abi_version, posecast_loaded_plugin* out,
                                     char* message, size_t message_size);

/* posecast_plugin_load() with the package's plug-in folder `package_dir` (step 4; NULL skips
 * it). */
posecast_status posecast_plugin_load_from(const char* path, const char* extra_dirs,
                                          const char* package_dir, uint32_t host_abi_version,
                                          posecast_loaded_plugin* out, char* message,
                                          size_t message_size);

#ifdef POSECAST_PACKAGE_PLUGIN_DIR
/* a host built against the CMake package searches the package's plug-in folder (step 4) */
#define posecast_plugin_load(path, extra_dirs, host_abi_version, out, message, message_size)       \
  posecast_plugin_load_from((path), (extra_dirs), POSECAST_PACKAGE_PLUGIN_DIR, (host_abi_version), \
                            (out), (message), (message_size))
#endif

/* Releases a plug-in loaded by posecast_plugin_load() (every instance must be destroyed first;
 * the library stays mapped, RTLD_NODELETE, because its worker threads may outlive the call)
 * and zeroes *plugin. NULL or a zeroed struct is a no-op. */
void posecast_plugin_unload(posecast_loaded_plugin* plugin);

/* The install directory compiled into the loader, e.g. "/usr/local/lib/posecast". */
const char* posecast_plugin_install_dir(void);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* POSECAST_PLUGIN_LOADER_H_ */

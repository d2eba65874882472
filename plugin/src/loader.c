/* The host-side loader of posecast/plugin/loader.h, in plain C99 so that any host can link it. */
#define _GNU_SOURCE /* RTLD_NODELETE */
#include "posecast/plugin/loader.h"

#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#ifndef POSECAST_PLUGIN_INSTALL_DIR
#define POSECAST_PLUGIN_INSTALL_DIR "/usr/local/lib/posecast"
#endif

/* the size of the table in ABI 1.0: a table shorter than this lacks entry points */
#define POSECAST_TABLE_SIZE_1_0 (offsetof(posecast_plugin, last_error) + sizeof(void*))
/* ABI 1.1 appended load_model and estimate (1.2 appended fields to posecast_instance_info only) */
#define POSECAST_TABLE_SIZE_1_1 (offsetof(posecast_plugin, estimate) + sizeof(void*))
/* ABI 1.3 appended model_action_count, model_action_name and last_action_votes */
#define POSECAST_TABLE_SIZE_1_3 (offsetof(posecast_plugin, last_action_votes) + sizeof(void*))
/* ABI 1.4 appended load_viewmodel and suggest_viewpoint (1.5 appended fields to posecast_frame
 * only) */
#define POSECAST_TABLE_SIZE_1_4 (offsetof(posecast_plugin, suggest_viewpoint) + sizeof(void*))

/* the table size a plug-in of `minor` must report (minors this loader knows) */
static size_t table_size_of_minor(unsigned minor) {
  if (minor >= 4) return POSECAST_TABLE_SIZE_1_4;
  if (minor >= 3) return POSECAST_TABLE_SIZE_1_3;
  return minor >= 1 ? POSECAST_TABLE_SIZE_1_1 : POSECAST_TABLE_SIZE_1_0;
}

/* a growing message in the caller's buffer; truncates silently */
typedef struct {
  char* text;
  size_t size;
} message_buffer;

static void append(message_buffer* m, const char* format, ...) {
  if (m->text == NULL || m->size == 0) return;
  size_t used = strlen(m->text);
  if (used + 1 >= m->size) return;
  va_list args;
  va_start(args, format);
  vsnprintf(m->text + used, m->size - used, format, args);
  va_end(args);
}

static int is_directory(const char* path) {
  struct stat s;
  return stat(path, &s) == 0 && S_ISDIR(s.st_mode);
}

static int is_file(const char* path) {
  struct stat s;
  return stat(path, &s) == 0 && !S_ISDIR(s.st_mode);
}

/* opens one file and checks its table; 1 = accepted, 0 = rejected (reason in m) */
static int try_open(const char* file, uint32_t host_abi, posecast_loaded_plugin* out,
                    message_buffer* m) {
  /* RTLD_NODELETE: worker threads of the plug-in (render thread pools) may outlive dlclose() */
  void* handle = dlopen(file, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (handle == NULL) {
    const char* why = dlerror();
    append(m, "%s: dlopen failed: %s", file, why ? why : "unknown error");
    return 0;
  }
  /* dlsym returns void*; converting through a union keeps ISO C quiet */
  union {
    void* object;
    posecast_plugin_query_fn function;
  } query;
  query.object = dlsym(handle, POSECAST_PLUGIN_QUERY_SYMBOL);
  if (query.object == NULL) {
    append(m, "%s: no symbol '%s': not a posecast plug-in", file, POSECAST_PLUGIN_QUERY_SYMBOL);
    dlclose(handle);
    return 0;
  }
  const posecast_plugin* api = query.function(host_abi);
  const unsigned host_major = POSECAST_ABI_MAJOR_OF(host_abi);
  const unsigned host_minor = POSECAST_ABI_MINOR_OF(host_abi);
  if (api == NULL) {
    append(m, "%s: the plug-in refused host ABI %u.%u (it serves another major version)", file,
           host_major, host_minor);
    dlclose(handle);
    return 0;
  }
  if (api->struct_size < offsetof(posecast_plugin, capabilities) + sizeof(uint64_t)) {
    append(m, "%s: plug-in table of %u bytes is too short to hold a version", file,
           (unsigned)api->struct_size);
    dlclose(handle);
    return 0;
  }
  const unsigned major = POSECAST_ABI_MAJOR_OF(api->abi_version);
  const unsigned minor = POSECAST_ABI_MINOR_OF(api->abi_version);
  if (major != host_major) {
    append(m, "%s: plug-in ABI %u.%u has another major version than the host's %u.%u", file, major,
           minor, host_major, host_minor);
    dlclose(handle);
    return 0;
  }
  if (minor > host_minor) {
    append(m, "%s: plug-in ABI %u.%u is newer than the host's %u.%u; rebuild the host", file, major,
           minor, host_major, host_minor);
    dlclose(handle);
    return 0;
  }
  if (api->struct_size < table_size_of_minor(minor)) {
    append(m, "%s: plug-in table of %u bytes is shorter than ABI %u.%u's %u bytes", file,
           (unsigned)api->struct_size, major, minor, (unsigned)table_size_of_minor(minor));
    dlclose(handle);
    return 0;
  }
  out->handle = handle;
  out->api = api;
  snprintf(out->path, sizeof(out->path), "%s", file);
  return 1;
}

/* a candidate from a list entry: the entry itself when a file, else <entry>/<file name>;
 * returns 0 when nothing exists there */
static int candidate(const char* entry, char* file, size_t size) {
  if (is_directory(entry)) {
    snprintf(file, size, "%s/%s", entry, POSECAST_PLUGIN_FILE_NAME);
    return is_file(file);
  }
  snprintf(file, size, "%s", entry);
  return is_file(file);
}

/* walks a colon-separated list; returns 1 loaded, 0 nothing there, -1 found but rejected */
static int search_list(const char* list, const char* what, uint32_t host_abi,
                       posecast_loaded_plugin* out, message_buffer* m) {
  if (list == NULL || *list == '\0') return 0;
  const char* p = list;
  while (1) {
    const char* end = strchr(p, ':');
    size_t n = end ? (size_t)(end - p) : strlen(p);
    if (n > 0 && n < 4096) {
      char entry[4096], file[4096 + 64];
      memcpy(entry, p, n);
      entry[n] = '\0';
      if (candidate(entry, file, sizeof(file))) {
        if (try_open(file, host_abi, out, m)) return 1;
        append(m, " (found through %s)", what);
        return -1;
      }
    }
    if (end == NULL) break;
    p = end + 1;
  }
  return 0;
}

posecast_status posecast_plugin_load_from(const char* path, const char* extra_dirs,
                                          const char* package_dir, uint32_t host_abi_version,
                                          posecast_loaded_plugin* out, char* message,
                                          size_t message_size) {
  message_buffer m = {message, message_size};
  if (message != NULL && message_size > 0) message[0] = '\0';
  if (out == NULL) {
    append(&m, "posecast_plugin_load: 'out' is NULL");
    return POSECAST_ERROR_INVALID_ARGUMENT;
  }
  memset(out, 0, sizeof(*out));
  if (message != NULL && message_size == 0) return POSECAST_ERROR_INVALID_ARGUMENT;

  if (path != NULL) {
    if (!is_file(path)) {
      append(&m, "%s: no such plug-in file", path);
      return POSECAST_ERROR_NOT_FOUND;
    }
    if (!try_open(path, host_abi_version, out, &m)) return POSECAST_ERROR_UNSUPPORTED;
  } else {
    int r = search_list(getenv("POSECAST_PLUGIN_PATH"), "POSECAST_PLUGIN_PATH", host_abi_version,
                        out, &m);
    if (r == 0) r = search_list(extra_dirs, "the host's folders", host_abi_version, out, &m);
    if (r == 0 && package_dir != NULL && *package_dir != '\0')
      r = search_list(package_dir, "the posecast package the host was built against",
                      host_abi_version, out, &m);
    if (r == 0)
      r = search_list(POSECAST_PLUGIN_INSTALL_DIR, "the install directory", host_abi_version, out,
                      &m);
    if (r < 0) return POSECAST_ERROR_UNSUPPORTED;
    if (r == 0) {
      const char* env = getenv("POSECAST_PLUGIN_PATH");
      append(&m, "no %s found in POSECAST_PLUGIN_PATH (%s), %s, %s%s or the install directory %s",
             POSECAST_PLUGIN_FILE_NAME, env && *env ? env : "unset",
             extra_dirs && *extra_dirs ? extra_dirs : "no host folders",
             package_dir && *package_dir ? package_dir : "no package folder",
             package_dir && *package_dir ? " (the package's)," : ",", POSECAST_PLUGIN_INSTALL_DIR);
      return POSECAST_ERROR_NOT_FOUND;
    }
  }
  const posecast_plugin* api = out->api;
  append(&m, "loaded %s: %s %s, ABI %u.%u", out->path, api->name ? api->name : "?",
         api->version ? api->version : "?", (unsigned)POSECAST_ABI_MAJOR_OF(api->abi_version),
         (unsigned)POSECAST_ABI_MINOR_OF(api->abi_version));
  return POSECAST_OK;
}

posecast_status posecast_plugin_load(const char* path, const char* extra_dirs,
                                     uint32_t host_abi_version, posecast_loaded_plugin* out,
                                     char* message, size_t message_size) {
  return posecast_plugin_load_from(path, extra_dirs, NULL, host_abi_version, out, message,
                                   message_size);
}

void posecast_plugin_unload(posecast_loaded_plugin* plugin) {
  if (plugin == NULL) return;
  if (plugin->handle != NULL) dlclose(plugin->handle);
  memset(plugin, 0, sizeof(*plugin));
}

const char* posecast_plugin_install_dir(void) { return POSECAST_PLUGIN_INSTALL_DIR; }

/* A fake plug-in for the loader's tests: exports posecast_plugin_query returning a table of
 * FAKE_ABI_VERSION and FAKE_TABLE_SIZE bytes (0 = the full table; FAKE_TABLE_1_0 = ABI 1.0's
 * table, FAKE_TABLE_1_3 = ABI 1.3's), or (FAKE_NO_SYMBOL) no query at all. With
 * FAKE_CAPABILITIES, the table claims those capability bits and no configuration keys, enough
 * for `posecast plugin info`. */
#include "posecast/plugin/posecast_plugin.h"

#ifdef FAKE_NO_SYMBOL
POSECAST_PLUGIN_EXPORT int posecast_fake_something(void) { return 1; }
#else
static posecast_plugin table;

#ifdef FAKE_CAPABILITIES
static uint32_t NoKeys(void) { return 0; }
#endif

const posecast_plugin* posecast_plugin_query(uint32_t host_abi_version) {
  (void)host_abi_version;
#ifdef FAKE_TABLE_1_0
  /* the table of ABI 1.0: up to and including last_error */
  table.struct_size = (uint32_t)(offsetof(posecast_plugin, last_error) + sizeof(void*));
#elif defined(FAKE_TABLE_1_3)
  /* the table of ABI 1.3: up to and including last_action_votes */
  table.struct_size = (uint32_t)(offsetof(posecast_plugin, last_action_votes) + sizeof(void*));
#else
  table.struct_size = FAKE_TABLE_SIZE == 0 ? (uint32_t)sizeof(posecast_plugin) : FAKE_TABLE_SIZE;
#endif
  table.abi_version = FAKE_ABI_VERSION;
  table.name = "fake";
  table.version = "0.0.0";
#ifdef FAKE_CAPABILITIES
  table.capabilities = FAKE_CAPABILITIES;
  table.config_key_count = NoKeys;
#endif
  return &table;
}
#endif

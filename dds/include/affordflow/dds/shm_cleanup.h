// Fast DDS's shared-memory files of processes that are gone.
//
// Fast DDS's shared-memory transport keeps, in /dev/shm, one segment per participant
// (`fastrtps_<16 characters>`, 8 MB here) and one port per receiving queue
// (`fastrtps_port<N>`, with its `sem.fastrtps_port<N>_mutex`), each beside a lock file (`_el`,
// `_sl`) that the owning process holds locked (flock) while it lives. A process that ends
// normally removes its files; one that is killed (SIGKILL, a crash) leaves them, and /dev/shm
// fills up run after run. A lock file nobody holds belongs to a dead owner: its files can go.
// This is the rule of Fast DDS's own `fastdds shm clean`. A port file without any lock file is
// left alone: a process that wrote to a port and was killed leaves it behind its listener, but
// nothing shows whether another still writes to it. Ports are named by number (domain and
// participant), so such files are reused rather than piling up as segments do.
#pragma once

#include <string>

namespace affordflow::dds {

struct ShmCleanup {
  int segments = 0;  ///< dead segments removed
  int ports = 0;     ///< dead ports removed
  int in_use = 0;    ///< lock files held by a living process (or too young to judge)
};

/// Removes the files of dead Fast DDS segments and ports in `dir`. A lock file younger than
/// `min_age_s` is left alone: its owner may be between creating and locking it.
ShmCleanup clean_dead_shm_files(const std::string& dir = "/dev/shm", double min_age_s = 2.0);

/// clean_dead_shm_files() of /dev/shm once per process (participants call it before they open
/// their own files); the first call's result, later calls return it again.
const ShmCleanup& clean_dead_shm_files_once();

}  // namespace affordflow::dds

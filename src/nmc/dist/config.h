// Where a process stands in a group of ranks (docs/distributed.md, "More
// machines"): torchrun's environment variables or the equivalent flags,
// checked against each other; the rank-derived random streams; shards.
#ifndef NMC_DIST_CONFIG_H_
#define NMC_DIST_CONFIG_H_

#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "nmc/core/settings.h"

namespace nmc::dist {

struct DistConfig {
  int world_size = 1;
  int rank = 0;
  int local_rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  std::string ifname;      // GLOO_SOCKET_IFNAME: the network interface; empty: the host's address
  double timeout_s = 300;  // a collective that waits longer fails, naming the ranks it waited for
  // A rank whose heartbeat (written every second) has not moved for this
  // long stopped answering (frozen, or its host is gone): the others exit,
  // naming it. A rank that dies is named at once (its connections close).
  double silent_s = 30;
  // What every rank must agree on before the first collective (the
  // command's arguments and settings, its inputs' checksums), by field:
  // Group's constructor compares the ranks' through the store and throws
  // InputError naming the first field and rank that differ (a rank with
  // other sizes would otherwise abort inside Gloo).
  std::map<std::string, std::string> agreement;
  bool grouped() const { return world_size > 1; }
};

// The fields of DistConfig (all but `agreement`) with their ranges:
// world size in [1, kMaxWorldSize], rank inside [0, world_size), port in
// [1, 65535], timeout in (0, 1e6], silence in [3, 1e6] seconds, a
// non-empty address.
const FieldTable<DistConfig>& DistConfigFields();

// WORLD_SIZE, RANK, LOCAL_RANK, MASTER_ADDR, MASTER_PORT,
// GLOO_SOCKET_IFNAME, NMC_DIST_TIMEOUT_S, NMC_DIST_SILENT_S; unset ones keep
// their defaults.
// A malformed value is an input error naming the variable.
DistConfig DistConfigFromEnv();

// The most ranks a group may have: launch's most ranks a host (1024) times
// its most hosts (4096).
inline constexpr int kMaxWorldSize = 1024 * 4096;

// `c` checked against DistConfigFields(); `source` names where the values
// came from in the error.
void CheckDistConfig(const DistConfig& c, const std::string& source);

// Rank r's seed: the run's seed on rank 0 (a one-rank group is the
// single-process run), a derived stream on the others.
uint64_t RankSeed(uint64_t seed, int rank);

// Items [begin, end) of n that rank `rank` of `world` takes: contiguous,
// sizes differing by at most one, in rank order.
std::pair<int64_t, int64_t> ShardRange(int64_t n, int rank, int world);

// A TCP port on 127.0.0.1 that was free a moment ago (for `nmc launch`).
int FreeLoopbackPort();

}  // namespace nmc::dist

#endif  // NMC_DIST_CONFIG_H_

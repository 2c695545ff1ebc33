#include "nmc/dist/config.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include "nmc/core/check.h"
#include "nmc/core/rng.h"

namespace nmc::dist {

namespace {

constexpr uint64_t kRankStream = 0xD157000000ull;

bool EnvInt(const char* name, int* out) {
  const char* v = std::getenv(name);
  if (!v || !*v) return false;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  if (*end != '\0' || x < -1000000 || x > 1000000)
    ThrowInputError(std::string("environment variable ") + name, name,
                    std::string("'") + v + "' is not an integer");
  *out = static_cast<int>(x);
  return true;
}

void EnvSeconds(const char* name, double* out) {
  const char* t = std::getenv(name);
  if (!t || !*t) return;
  char* end = nullptr;
  *out = std::strtod(t, &end);
  if (*end != '\0')
    ThrowInputError(std::string("environment variable ") + name, name,
                    std::string("'") + t + "' is not a number of seconds");
}

}  // namespace

DistConfig DistConfigFromEnv() {
  DistConfig c;
  EnvInt("WORLD_SIZE", &c.world_size);
  EnvInt("RANK", &c.rank);
  if (!EnvInt("LOCAL_RANK", &c.local_rank)) c.local_rank = c.rank;
  EnvInt("MASTER_PORT", &c.master_port);
  if (const char* a = std::getenv("MASTER_ADDR"); a && *a) c.master_addr = a;
  if (const char* i = std::getenv("GLOO_SOCKET_IFNAME"); i && *i) c.ifname = i;
  EnvSeconds("NMC_DIST_TIMEOUT_S", &c.timeout_s);
  EnvSeconds("NMC_DIST_SILENT_S", &c.silent_s);
  CheckDistConfig(c, "the environment (WORLD_SIZE, RANK, MASTER_PORT, NMC_DIST_TIMEOUT_S, NMC_DIST_SILENT_S)");
  return c;
}

const FieldTable<DistConfig>& DistConfigFields() {
  using C = DistConfig;
  static const FieldTable<C> t =
      FieldTable<C>("DistConfig", "group setting")
          .Int("world_size", &C::world_size, 1, kMaxWorldSize, "ranks in the group (WORLD_SIZE, --world-size)")
          .Int("rank", &C::rank, 0, kMaxWorldSize - 1, "this process's rank, below world_size (RANK, --rank)")
          .Int("local_rank", &C::local_rank, 0, 1023, "its rank on this host (LOCAL_RANK)")
          .String("master_addr", &C::master_addr, {}, "rank 0's address (MASTER_ADDR, --master-addr)")
          .Int("master_port", &C::master_port, 1, 65535, "rank 0's TCP port (MASTER_PORT, --master-port)")
          .String("ifname", &C::ifname, {}, "network interface (GLOO_SOCKET_IFNAME); empty: the host's address")
          .Real("timeout_s", &C::timeout_s, Range::OpenClosed(0, 1e6),
                "a collective that waits longer fails, naming the ranks it waited for (NMC_DIST_TIMEOUT_S)")
          .Real("silent_s", &C::silent_s, Range::Closed(3, 1e6),
                "a rank whose heartbeat is this old stopped answering (NMC_DIST_SILENT_S)")
          .Check([](const C& c, const auto& fail) {
            if (c.rank >= c.world_size)
              fail("rank", std::to_string(c.rank) + " is outside [0, " + std::to_string(c.world_size) + ")");
            if (c.master_addr.empty()) fail("master_addr", "is empty");
          });
  return t;
}

void CheckDistConfig(const DistConfig& c, const std::string& source) {
  DistConfigFields().Validate(c, source);
}

uint64_t RankSeed(uint64_t seed, int rank) {
  return rank == 0 ? seed : DeriveSeed(seed, kRankStream + static_cast<uint64_t>(rank));
}

std::pair<int64_t, int64_t> ShardRange(int64_t n, int rank, int world) {
  NMC_CHECK_MSG(world >= 1 && rank >= 0 && rank < world, "rank " << rank << " of " << world);
  const int64_t base = n / world, extra = n % world;
  const int64_t begin = rank * base + std::min<int64_t>(rank, extra);
  return {begin, begin + base + (rank < extra ? 1 : 0)};
}

int FreeLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("FreeLoopbackPort: socket() failed");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof(a);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    ::close(fd);
    throw std::runtime_error("FreeLoopbackPort: no free port on 127.0.0.1");
  }
  const int port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

}  // namespace nmc::dist

// Tests only: runs a body on `world` threads, each a rank of one group on
// loopback (LibTorch's c10d is happy with several ranks in one process).
#ifndef NMC_DIST_TEST_RANKS_H_
#define NMC_DIST_TEST_RANKS_H_

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "nmc/dist/config.h"
#include "nmc/dist/group.h"

namespace nmc::dist {

inline void OnRanks(int world, const std::function<void(Group&)>& body, double timeout_s = 30) {
  const int port = FreeLoopbackPort();
  std::vector<std::thread> ranks;
  std::vector<std::string> errors(world);
  for (int r = 0; r < world; ++r)
    ranks.emplace_back([&, r] {
      try {
        DistConfig c;
        c.world_size = world;
        c.rank = r;
        c.master_port = port;
        c.timeout_s = timeout_s;
        Group g(c);
        body(g);
      } catch (const std::exception& e) {
        errors[r] = e.what();
      }
    });
  for (std::thread& t : ranks) t.join();
  for (int r = 0; r < world; ++r) EXPECT_EQ(errors[r], "") << "rank " << r;
}

}  // namespace nmc::dist

#endif  // NMC_DIST_TEST_RANKS_H_

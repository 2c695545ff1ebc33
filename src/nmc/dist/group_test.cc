// The group layer on loopback, with threads as ranks (the process-level
// tests, nmc launch and killed ranks, are in scripts/dist_test.sh).
#include "nmc/dist/group.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <functional>
#include <map>
#include <vector>
#include <set>
#include <thread>

#include "nmc/core/check.h"
#include "nmc/dist/config.h"
#include "nmc/dist/test_ranks.h"

namespace nmc::dist {
namespace {

TEST(DistConfigTest, RankSeedsAreTheRunsSeedOnRankZeroAndDistinctElsewhere) {
  EXPECT_EQ(RankSeed(42, 0), 42u);
  std::set<uint64_t> seen;
  for (int r = 0; r < 64; ++r) seen.insert(RankSeed(42, r));
  EXPECT_EQ(seen.size(), 64u);
  EXPECT_EQ(RankSeed(42, 5), RankSeed(42, 5));
  EXPECT_NE(RankSeed(42, 5), RankSeed(43, 5));
}

TEST(DistConfigTest, ShardsCoverTheItemsInRankOrderAndBalance) {
  for (int64_t n : {0, 1, 7, 64, 1998})
    for (int w : {1, 2, 3, 8}) {
      int64_t at = 0;
      for (int r = 0; r < w; ++r) {
        const auto [b, e] = ShardRange(n, r, w);
        EXPECT_EQ(b, at);
        EXPECT_LE(e - b, n / w + 1);
        EXPECT_GE(e - b, n / w);
        at = e;
      }
      EXPECT_EQ(at, n);
    }
}

TEST(DistConfigTest, EnvironmentVariablesAreCheckedAndNamed) {
  setenv("WORLD_SIZE", "two", 1);
  try {
    DistConfigFromEnv();
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("WORLD_SIZE"), std::string::npos) << e.what();
  }
  setenv("WORLD_SIZE", "2", 1);
  setenv("RANK", "2", 1);
  EXPECT_THROW(DistConfigFromEnv(), InputError);
  setenv("RANK", "1", 1);
  setenv("MASTER_PORT", "1234", 1);
  const DistConfig c = DistConfigFromEnv();
  EXPECT_EQ(c.world_size, 2);
  EXPECT_EQ(c.rank, 1);
  EXPECT_EQ(c.local_rank, 1);
  EXPECT_EQ(c.master_port, 1234);
  for (const char* v : {"WORLD_SIZE", "RANK", "MASTER_PORT"}) unsetenv(v);
  EXPECT_FALSE(DistConfigFromEnv().grouped());
}

// The ranges are DistConfig's field table's, and an error names the field.
TEST(DistConfigTest, TheFieldTableChecksEveryRange) {
  const auto expect_field = [](DistConfig c, const std::string& field) {
    try {
      CheckDistConfig(c, "flags");
      ADD_FAILURE() << "no error for " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("flags"), std::string::npos) << e.what();
    }
  };
  CheckDistConfig(DistConfig(), "flags");
  DistConfig c;
  c.world_size = kMaxWorldSize + 1;
  expect_field(c, "world_size");
  c = DistConfig();
  c.world_size = 2;
  c.rank = 2;
  expect_field(c, "rank");
  c = DistConfig();
  c.master_port = 70000;
  expect_field(c, "master_port");
  c = DistConfig();
  c.silent_s = 1;
  expect_field(c, "silent_s");
  c = DistConfig();
  c.timeout_s = std::nan("");
  expect_field(c, "timeout_s");
  c = DistConfig();
  c.master_addr.clear();
  expect_field(c, "master_addr");
  EXPECT_EQ(DistConfigFields().Info().size(), 8u) << "every field but the agreement";
}

TEST(GroupTest, SumsGathersAndBroadcasts) {
  OnRanks(3, [](Group& g) {
    EXPECT_EQ(g.size(), 3);
    EXPECT_DOUBLE_EQ(g.Sum(g.rank() + 1.0), 6.0);
    // Lengths differ by rank; every rank sees all of them in rank order.
    std::vector<double> mine(static_cast<size_t>(g.rank()), 10.0 * g.rank());
    const auto all = g.AllGather(mine);
    ASSERT_EQ(all.size(), 3u);
    for (int r = 0; r < 3; ++r) EXPECT_EQ(all[r], std::vector<double>(r, 10.0 * r));
    torch::Tensor t = torch::full({2, 3}, static_cast<float>(g.rank()));
    g.Broadcast({t});
    EXPECT_TRUE(torch::equal(t, torch::zeros({2, 3})));
    // Rows: rank r contributes r + 1 rows of value r.
    const torch::Tensor rows = g.AllGatherRows(torch::full({g.rank() + 1, 2}, static_cast<float>(g.rank())));
    EXPECT_TRUE(torch::equal(rows, torch::tensor({0.f, 0.f, 1.f, 1.f, 1.f, 1.f, 2.f, 2.f, 2.f, 2.f, 2.f, 2.f})
                                       .view({6, 2})));
    const auto parts = g.GatherToMain("rank " + std::to_string(g.rank()));
    if (g.main())
      EXPECT_EQ(parts, (std::vector<std::string>{"rank 0", "rank 1", "rank 2"}));
    else
      EXPECT_TRUE(parts.empty());
  });
}

TEST(GroupTest, GradientsAreSummedAndOnesNoRankHasStayUndefined) {
  OnRanks(2, [](Group& g) {
    torch::Tensor a = torch::zeros({3}, torch::requires_grad());
    torch::Tensor b = torch::zeros({2, 2}, torch::requires_grad());
    torch::Tensor c = torch::zeros({4}, torch::requires_grad());
    // a: a gradient on both ranks; b: on rank 1 only; c: on none.
    a.mutable_grad() = torch::full({3}, 1.0f + g.rank());
    if (g.rank() == 1) b.mutable_grad() = torch::full({2, 2}, 5.0f);
    g.AllReduceGradients({a, b, c});
    EXPECT_TRUE(torch::equal(a.grad(), torch::full({3}, 3.0f)));
    ASSERT_TRUE(b.grad().defined());
    EXPECT_TRUE(torch::equal(b.grad(), torch::full({2, 2}, 5.0f)));
    EXPECT_FALSE(c.grad().defined());
  });
}

TEST(GroupTest, ARankThatLeavesIsNamedByTheOthers) {
  const int port = FreeLoopbackPort();
  std::string error;
  std::thread leaver([port] {
    DistConfig c;
    c.world_size = 2;
    c.rank = 1;
    c.master_port = port;
    c.timeout_s = 20;
    Group g(c);
    g.Barrier();  // then leaves without the next collective
  });
  {
    DistConfig c;
    c.world_size = 2;
    c.master_port = port;
    c.timeout_s = 20;
    Group g(c);
    g.Barrier();
    leaver.join();
    try {
      g.Sum(1.0);
    } catch (const DistError& e) {
      error = e.what();
    }
  }
  EXPECT_NE(error.find("stopped answering: rank 1"), std::string::npos) << error;
}

TEST(GroupTest, RanksThatDisagreeStopBeforeTheFirstCollectiveNamingTheFieldAndTheRank) {
  // The same field set, a value that differs (a learning rate would run
  // silently), and a field only one rank has (a checksum of an input).
  const std::map<std::string, std::string> mine = {{"command", "train bc"}, {"--set lr", "0.001"}};
  for (const auto& theirs : std::vector<std::map<std::string, std::string>>{
           {{"command", "train bc"}, {"--set lr", "0.003"}},
           {{"command", "train bc"}, {"--set lr", "0.001"}, {"checksum of --data d/dataset.json", "ab12"}}}) {
    const int port = FreeLoopbackPort();
    std::vector<std::string> errors(2);
    std::vector<std::thread> ranks;
    for (int r = 0; r < 2; ++r)
      ranks.emplace_back([&, r] {
        DistConfig c;
        c.world_size = 2;
        c.rank = r;
        c.master_port = port;
        c.timeout_s = 20;
        c.agreement = r == 0 ? mine : theirs;
        try {
          Group g(c);
          g.Sum(1.0);
        } catch (const InputError& e) {
          errors[r] = e.what();
        }
      });
    for (std::thread& t : ranks) t.join();
    const std::string field = theirs.size() == 2 ? "--set lr" : "checksum of --data d/dataset.json";
    for (int r = 0; r < 2; ++r) {
      EXPECT_NE(errors[r].find("rank " + std::to_string(1 - r) + " of 2"), std::string::npos) << errors[r];
      EXPECT_NE(errors[r].find("'" + field + "'"), std::string::npos) << errors[r];
    }
  }
}

}  // namespace
}  // namespace nmc::dist

// The resource soak on a small count: resident memory flat after warm-up,
// no descriptor or thread left behind (`nmc bench memory` runs the full
// counts: 10,000 resets, 1,000 house and 1,000 checkpoint loads).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>

#include "nmc/core/test_files.h"
#include "nmc/eval/soak.h"

namespace nmc::eval {
namespace {

// SoakConfig's field table: a count below 1 or a warm-up share of 1 is
// refused naming the field, before anything runs.
TEST(SoakTest, ConfigOutsideItsFieldTableIsRefused) {
  SoakConfig c;
  c.scratch_dir = testing::FreshDir("soak", "bad");
  c.house_loads = 0;
  EXPECT_THROW(RunSoak(c), InputError);
  try {
    c.house_loads = 1;
    c.warmup_share = 1;
    RunSoak(c);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("warmup_share"), std::string::npos) << e.what();
  }
}

TEST(SoakTest, ResidentMemoryStaysFlatAndNothingIsLeftOpen) {
  torch::set_num_threads(1);
  SoakConfig c;
  c.resets = 1500;
  c.houses = 4;
  c.house_loads = 300;
  c.checkpoint_loads = 60;
  c.warmup_share = 0.2;
  c.scratch_dir = testing::FreshDir("soak", "run");
  const Resources before = CurrentResources();
  const std::vector<SoakPhase> phases = RunSoak(c);
  const Resources after = CurrentResources();
  ASSERT_EQ(phases.size(), 3u);
  for (const SoakPhase& p : phases) {
#ifndef __SANITIZE_ADDRESS__
    // 5% of the resident size, or 4 MB for allocator slack in a small
    // process, whichever is larger. (Under AddressSanitizer freed memory
    // sits in its quarantine, so resident size grows without a leak; there
    // LeakSanitizer checks this test instead.)
    const int64_t allowed = std::max<int64_t>(p.after_warmup.resident_bytes / 20, 4 << 20);
    EXPECT_LE(p.at_end.resident_bytes - p.after_warmup.resident_bytes, allowed)
        << p.ToJson().dump();
#endif
    EXPECT_EQ(p.at_end.open_fds, p.after_warmup.open_fds) << p.name;
    EXPECT_EQ(p.at_end.threads, p.after_warmup.threads) << p.name;
  }
  EXPECT_EQ(after.open_fds, before.open_fds);
}

}  // namespace
}  // namespace nmc::eval

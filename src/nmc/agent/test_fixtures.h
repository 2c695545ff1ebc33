// Shared fixtures of the policy tests (agent, eval and train tests): a
// corridor dataset built in memory, a random CNN with calibrated BatchNorm
// statistics, and small policy sizes.
#ifndef NMC_AGENT_TEST_FIXTURES_H_
#define NMC_AGENT_TEST_FIXTURES_H_

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <string>
#include <vector>

#include "nmc/core/rng.h"
#include "nmc/core/thread_pool.h"
#include "nmc/eqa/build.h"
#include "nmc/eqa/dataset.h"
#include "nmc/env/worlds.h"
#include "nmc/nn/cnn.h"
#include "nmc/nn/policy.h"
#include "nmc/sim/test_houses.h"
#include "nmc/sim/types.h"
#include "nmc/agent/features.h"

namespace nmc::agent::testing {

using sim::testing::MakeObject;

// A random CNN with its BatchNorm statistics taken from frames of `d`'s expert
// paths: a random CNN with default statistics maps every frame to nearly
// the same feature (std over poses 1e-4 of the mean), which no policy can
// tell apart.
inline nn::MultitaskCnn CalibratedCnn(const eqa::Dataset& d) {
  nn::MultitaskCnn cnn{nn::CnnConfig()};  // EQA's channels: 512 features
  const env::Worlds worlds(d.houses, d.config.agent, cnn->config().image_size);
  std::vector<PoseQuery> all, q;
  for (const eqa::QuestionRecord& r : d.questions)
    for (const sim::Pose& p : r.path.poses) all.push_back({&worlds.Of(r.question.house), p});
  // BatchNorm statistics from at most 256 path poses spread over all of
  // them (a batch of every pose took most of the test's time).
  const size_t stride = (all.size() + 255) / 256;
  for (size_t i = 0; i < all.size(); i += stride) q.push_back(all[i]);
  ThreadPool pool(1);
  const torch::Tensor frames = RenderBatch(q, cnn->config().image_size, &pool).contiguous();
  torch::NoGradGuard no_grad;
  cnn->train();
  for (int i = 0; i < 20; ++i) cnn->Encode(frames);  // BatchNorm momentum 0.1
  cnn->eval();
  return cnn;
}

inline nn::PolicyConfig SmallPolicy(int64_t image_dim) {
  nn::PolicyConfig p;
  p.image_dim = image_dim;
  p.hidden = 64;
  p.controller_hidden = 32;
  return p;
}

// --- A corridor dataset built in memory ------------------------------------------

// A train-split dataset of house `h` with a red refrigerator (object 0)
// in room `room` at (x, z), and no questions yet.
inline eqa::Dataset FridgeDataset(sim::House h, int room, double x, double z) {
  eqa::Dataset d;
  d.config = eqa::PresetConfig("tiny");
  h.objects.push_back(
      MakeObject("refrigerator", room, x, z, 3, 0.7, 1.8, 0.7, sim::ParseColor("red")));
  d.houses.push_back(h);
  d.split_of[h.name] = eqa::Split::kTrain;
  d.vocab = eqa::Vocabulary::Build({"what color is the refrigerator?"});
  d.answers = eqa::AnswerSet::Build({"red"});
  return d;
}

// "what color is the refrigerator?" about FridgeDataset's fridge.
inline eqa::Question FridgeQuestion(const eqa::Dataset& d, int id) {
  eqa::Question q;
  q.id = id;
  q.house = d.houses[0].name;
  q.type = eqa::QuestionType::kColor;
  q.text = "what color is the refrigerator?";
  q.answer = "red";
  q.target_object = 0;
  q.target_room = d.houses[0].objects[0].room;
  return q;
}

// A hallway with a fridge at its east end and `n` questions about it, each
// with the expert's path from a different far spawn.
inline eqa::Dataset CorridorDataset(int n) {
  eqa::Dataset d = FridgeDataset(sim::testing::Corridor(), 0, 7.55, 0.6);
  const env::HouseWorld world(d.houses[0], d.config.agent);
  Rng rng(3);
  for (int i = 0; i < n; ++i) {
    eqa::QuestionRecord r;
    EXPECT_TRUE(eqa::ComputeExpert(world, FridgeQuestion(d, i), d.config, &rng, &r));
    d.questions.push_back(std::move(r));
  }
  return d;
}

}  // namespace nmc::agent::testing

#endif  // NMC_AGENT_TEST_FIXTURES_H_

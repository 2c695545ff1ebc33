// Tests of the policy models: output shapes, the paper preset's sizes, the
// config round trip, and that stepping one time step at a time with the
// carried hidden state equals one pass over the sequence (what the
// executors rely on).

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "nmc/nn/policy.h"
#include "nmc/nn/test_util.h"
#include "nmc/sim/agent.h"

namespace nmc::nn {
namespace {

using testing::ExpectInputError;
using testing::TorchThreads;

PolicyConfig Small() {
  PolicyConfig c;
  c.image_dim = 40;
  c.hidden = 24;
  c.controller_hidden = 16;
  c.master_question.vocab_size = 12;
  c.pacman_question.vocab_size = 12;
  return c;
}

torch::Tensor Tokens(int64_t b) { return torch::randint(1, 12, {b, 6}, torch::kLong); }

TEST(PolicyTest, OutputShapes) {
  torch::set_num_threads(TorchThreads());
  torch::manual_seed(1);
  const PolicyConfig c = Small();
  const int64_t b = 3, t = 5;
  const torch::Tensor image = torch::rand({b, t, c.image_dim});
  const torch::Tensor lengths = torch::tensor({6, 3, 1}, torch::kLong);

  MasterPolicy master(c);
  const torch::Tensor q = master->EncodeQuestion(Tokens(b), lengths);
  EXPECT_EQ(q.sizes(), (std::vector<int64_t>{b, c.master_question.hidden}));
  const RecurrentOutput m =
      master->Forward(q, image, torch::full({b, t}, kStartSubgoal, torch::kLong));
  EXPECT_EQ(m.logits.sizes(), (std::vector<int64_t>{b, t, kNumSubgoals}));
  EXPECT_EQ(m.value.sizes(), (std::vector<int64_t>{b, t}));
  EXPECT_EQ(m.hidden.sizes(), (std::vector<int64_t>{1, b, c.hidden}));

  SubPolicies sub(c);
  for (int task = 0; task < kNumSubTasks; ++task) {
    const RecurrentOutput s = sub->task(task)->Forward(
        image, torch::full({b, t}, kStartAction, torch::kLong),
        torch::full({b}, kTaskArguments[task] - 1, torch::kLong));
    EXPECT_EQ(s.logits.sizes(), (std::vector<int64_t>{b, t, kNumActions}));
    EXPECT_EQ(s.value.sizes(), (std::vector<int64_t>{b, t}));
    EXPECT_EQ(sub->task(task)->num_arguments(), kTaskArguments[task]);
  }

  Pacman pac(c);
  const torch::Tensor pq = pac->EncodeQuestion(Tokens(b), lengths);
  const RecurrentOutput p = pac->Plan(pq, image, torch::full({b, t}, kStartAction, torch::kLong));
  EXPECT_EQ(p.logits.sizes(), (std::vector<int64_t>{b, t, kNumActions}));
  EXPECT_EQ(p.states.sizes(), (std::vector<int64_t>{b, t, c.hidden}));
  const torch::Tensor ctrl = pac->Control(image, torch::zeros({b, t}, torch::kLong), p.states);
  EXPECT_EQ(ctrl.sizes(), (std::vector<int64_t>{b, t, 2}));
}

TEST(PolicyTest, StepByStepEqualsOnePass) {
  torch::set_num_threads(TorchThreads());
  torch::manual_seed(2);
  const PolicyConfig c = Small();
  MasterPolicy master(c);
  master->eval();
  torch::NoGradGuard no_grad;
  const int64_t b = 2, t = 4;
  const torch::Tensor image = torch::rand({b, t, c.image_dim});
  const torch::Tensor prev = torch::randint(0, kNumSubgoals + 1, {b, t}, torch::kLong);
  const torch::Tensor q = master->EncodeQuestion(Tokens(b), torch::tensor({6, 2}, torch::kLong));
  const RecurrentOutput whole = master->Forward(q, image, prev);
  torch::Tensor h;
  for (int64_t s = 0; s < t; ++s) {
    const RecurrentOutput step =
        master->Forward(q, image.slice(1, s, s + 1), prev.slice(1, s, s + 1), h);
    EXPECT_TRUE(torch::allclose(step.logits.squeeze(1), whole.logits.select(1, s), 1e-5, 1e-6))
        << "step " << s;
    h = step.hidden;
  }
  EXPECT_TRUE(torch::allclose(h, whole.hidden, 1e-5, 1e-6));
}

TEST(PolicyTest, PresetsAndConfigRoundTrip) {
  EXPECT_EQ(PolicyPreset("cpu").hidden, 256);
  const PolicyConfig paper = PolicyPreset("paper");
  EXPECT_EQ(paper.hidden, 1024);
  EXPECT_EQ(paper.image_embed, 128);
  EXPECT_EQ(paper.master_question.hidden, 128);
  EXPECT_EQ(paper.pacman_question.hidden, 64);
  ExpectInputError([] { PolicyPreset("huge"); }, {"huge"});
  PolicyConfig c = Small();
  c.pacman_max_repeats = 3;
  const Json j = PolicyConfigToJson(c);
  EXPECT_EQ(PolicyConfigToJson(PolicyConfigFromJson(JsonReader(j, "test"))), j);
  Json bad = j;
  bad["hiden"] = 5;
  ExpectInputError([&] { PolicyConfigFromJson(JsonReader(bad, "cfg.json")); }, {"cfg.json", "hiden"});
  bad = j;
  bad["hidden"] = 0;
  ExpectInputError([&] { PolicyConfigFromJson(JsonReader(bad, "cfg.json")); }, {"cfg.json", "hidden", "[1, 16384]"});
}

// EQA's dropout on the image layer and PACMAN's question transform: random
// in training mode only, off when a checkpoint's config lacks them.
TEST(PolicyTest, ImageDropoutAndPacmanQuestionTransform) {
  PolicyConfig c = Small();
  c.image_dropout = 0.5;
  c.pacman_question_transform = true;
  const Json j = PolicyConfigToJson(c);
  const PolicyConfig back = PolicyConfigFromJson(JsonReader(j, "test"));
  EXPECT_DOUBLE_EQ(back.image_dropout, 0.5);
  EXPECT_TRUE(back.pacman_question_transform);
  Json old = j;
  old.erase("image_dropout");
  old.erase("pacman_question_transform");
  const PolicyConfig off = PolicyConfigFromJson(JsonReader(old, "test"));
  EXPECT_DOUBLE_EQ(off.image_dropout, 0);
  EXPECT_FALSE(off.pacman_question_transform);
  Json bad = j;
  bad["image_dropout"] = 1.0;
  ExpectInputError([&] { PolicyConfigFromJson(JsonReader(bad, "cfg.json")); }, {"cfg.json", "image_dropout"});

  EXPECT_EQ(Pacman(c)->parameters().size(), Pacman(Small())->parameters().size() + 2);
  SubPolicies sub(c);
  Pacman pac(c);
  const torch::Tensor image = torch::rand({2, 3, 40});
  const torch::Tensor prev = torch::full({2, 3}, kStartAction, torch::kLong);
  const torch::Tensor arg = torch::zeros({2}, torch::kLong);
  const torch::Tensor lengths = torch::full({2}, 6, torch::kLong);
  const torch::Tensor tokens = Tokens(2);
  torch::NoGradGuard no_grad;
  for (const bool training : {false, true}) {
    sub->train(training);
    pac->train(training);
    const torch::Tensor s1 = sub->task(2)->Forward(image, prev, arg).logits;
    const torch::Tensor s2 = sub->task(2)->Forward(image, prev, arg).logits;
    const torch::Tensor q1 = pac->EncodeQuestion(tokens, lengths);
    const torch::Tensor q2 = pac->EncodeQuestion(tokens, lengths);
    EXPECT_EQ(torch::equal(s1, s2), !training);
    EXPECT_EQ(torch::equal(q1, q2), !training);
  }
}

// sense_blocked: one more previous-action token (kBlockedForward), off when
// a checkpoint's config lacks it.
TEST(PolicyTest, SenseBlockedAddsTheBlockedForwardToken) {
  PolicyConfig c = Small();
  c.sense_blocked = true;
  Json old = PolicyConfigToJson(c);
  EXPECT_TRUE(PolicyConfigFromJson(JsonReader(old, "test")).sense_blocked);
  old.erase("sense_blocked");
  EXPECT_FALSE(PolicyConfigFromJson(JsonReader(old, "test")).sense_blocked);
  EXPECT_EQ(PrevActionToken(c, sim::kForward, true), kBlockedForward);
  EXPECT_EQ(PrevActionToken(c, sim::kForward, false), sim::kForward);
  EXPECT_EQ(PrevActionToken(Small(), sim::kForward, true), sim::kForward);
  torch::NoGradGuard no_grad;
  const torch::Tensor image = torch::rand({1, 2, 40});
  const torch::Tensor blocked = torch::tensor({{int64_t{sim::kForward}, int64_t{kBlockedForward}}});
  const torch::Tensor moved = torch::tensor({{int64_t{sim::kForward}, int64_t{sim::kForward}}});
  const torch::Tensor arg = torch::zeros({1}, torch::kLong);
  SubPolicies sub(c);
  const torch::Tensor a = sub->task(0)->Forward(image, blocked, arg).logits;
  const torch::Tensor b = sub->task(0)->Forward(image, moved, arg).logits;
  EXPECT_TRUE(torch::equal(a[0][0], b[0][0]));
  EXPECT_FALSE(torch::equal(a[0][1], b[0][1])) << "the blocked token is an input of its own";
  Pacman pac(c);
  const torch::Tensor q = pac->EncodeQuestion(Tokens(1), torch::full({1}, 6, torch::kLong));
  EXPECT_EQ(pac->Plan(q, image, blocked).logits.size(1), 2);
  SubPolicies plain(Small());
  EXPECT_ANY_THROW(plain->task(0)->Forward(image, blocked, arg)) << "no such token without it";
}

}  // namespace
}  // namespace nmc::nn

// The RL trainer's spawns: training draws under the curriculum, validation pools.
#include "nmc/train/rl_trainer.h"

#include <algorithm>
#include <cmath>

#include "nmc/expert/lifting.h"
#include "nmc/expert/targets.h"

namespace nmc::train::rl_internal {

void Trainer::BuildPools() {
  for (const eqa::QuestionRecord& r : data_.questions) {
    if (data_.SplitOf(r.question) != eqa::Split::kTrain) continue;
    train_questions_.push_back(&r);
    for (size_t k = 0; k < r.plan.steps.size(); ++k) {
      const int sg = r.plan.steps[k].subgoal;
      if (sg != expert::kAnswerId && expert::SubgoalTask(sg) == cfg_.task)
        train_steps_.push_back({&r, static_cast<int>(k)});
    }
  }
  if (train_questions_.empty()) ThrowInputError("dataset", "train", "has no questions");
  if (model_ == RlModel::kSubPolicies) {
    if (train_steps_.empty())
      ThrowInputError("dataset", "plans", std::string("no train plan step of task ") +
                                              expert::TaskName(cfg_.task));
    auto first = [&](std::vector<agent::EpisodeSpec> v) {
      if (static_cast<int>(v.size()) > cfg_.eval_max_episodes) v.resize(cfg_.eval_max_episodes);
      return v;
    };
    val_suitable_ = first(agent::SubgoalEpisodes(data_, eqa::Split::kVal, worlds_, &targets_,
                                                 task::SpawnMode::kSuitableRoom, cfg_.task,
                                                 cfg_.seed));
    val_expert_ = first(agent::SubgoalEpisodes(data_, eqa::Split::kVal, worlds_, &targets_,
                                               task::SpawnMode::kExpert, cfg_.task));
  } else {
    val_eqa_ = agent::EqaEpisodes(data_, eqa::Split::kVal, worlds_);
    if (static_cast<int>(val_eqa_.size()) > cfg_.eval_max_episodes)
      val_eqa_.resize(cfg_.eval_max_episodes);
    // One connMap per question for every evaluation, rollout and score.
    for (agent::EpisodeSpec& s : val_eqa_) s.distance = DistanceOf(s.record);
  }
}

std::shared_ptr<const task::TargetDistance> Trainer::DistanceOf(const eqa::QuestionRecord* r) {
  auto& d = distances_[r];
  if (!d) d = std::make_shared<const task::TargetDistance>(worlds_.Of(r->question.house).nav(), *r);
  return d;
}

std::vector<agent::EpisodeSpec> Trainer::TrainSpecs(Rng* rng) {
  std::vector<agent::EpisodeSpec> specs(cfg_.episodes_per_update);
  for (agent::EpisodeSpec& s : specs) s = DrawSpec(rng);
  return specs;
}

agent::EpisodeSpec Trainer::DrawSpec(Rng* rng) {
  agent::EpisodeSpec s;
  if (model_ == RlModel::kSubPolicies) {
    const auto& [r, k] = train_steps_[rng->UniformInt(0, static_cast<int>(train_steps_.size()) - 1)];
    const int index = state_.curriculum.SampleIndex(r->plan.steps[k].start, r->plan.steps[k].end, rng);
    return SubgoalSpec(r, k, index);
  }
  const eqa::QuestionRecord* r =
      train_questions_[rng->UniformInt(0, static_cast<int>(train_questions_.size()) - 1)];
  const int last = r->path.size() - 1;
  if (model_ == RlModel::kMaster) return EqaSpec(r, state_.curriculum.SampleIndex(0, last, rng));
  // EQA's curriculum: max(3, floor(m L)) actions before the end.
  const int back = std::max(3, static_cast<int>(std::floor(state_.pacman_m * r->path.size())));
  return EqaSpec(r, expert::SpawnIndexBeforeEnd(r->path, back));
}

agent::EpisodeSpec Trainer::SubgoalSpec(const eqa::QuestionRecord* r, int k, int spawn_index) {
  const expert::PlanStep& st = r->plan.steps[k];
  const env::HouseWorld& w = worlds_.Of(r->question.house);
  agent::EpisodeSpec s;
  s.record = r;
  s.world = &w;
  s.subgoal = st.subgoal;
  s.plan_step = k;
  s.spawn_index = spawn_index;
  s.target = targets_.Get(w.nav(), task::GoalOfPlanStep(w.house(), *r, st));
  return s;
}

agent::EpisodeSpec Trainer::EqaSpec(const eqa::QuestionRecord* r, int spawn_index) {
  agent::EpisodeSpec s;
  s.record = r;
  s.world = &worlds_.Of(r->question.house);
  s.distance = DistanceOf(r);
  s.spawn_index = spawn_index;
  return s;
}

agent::EpisodeSpec Trainer::SpecFromJson(const Json& j) {
  const JsonReader r(j, "RL checkpoint's persistent rollout");
  const int q = r.IntIn("question", 0, static_cast<int>(data_.questions.size()) - 1);
  const eqa::QuestionRecord* rec = &data_.questions[q];
  const int spawn = r.IntIn("spawn_index", 0, rec->path.size() - 1);
  if (model_ != RlModel::kSubPolicies) return EqaSpec(rec, spawn);
  return SubgoalSpec(rec, r.IntIn("plan_step", 0, static_cast<int>(rec->plan.steps.size()) - 1), spawn);
}

}  // namespace nmc::train::rl_internal

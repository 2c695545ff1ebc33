#include "nmc/eval/evaluate.h"

#include <algorithm>
#include <cctype>
#include <cstdio>

#include "nmc/core/check.h"
#include "nmc/core/rng.h"
#include "nmc/expert/lifting.h"

namespace nmc::eval {

Worlds::Worlds(const eqa::Dataset& data, int image_size)
    : worlds_(train::MakeWorlds(data, image_size)), by_name_(train::WorldsByName(worlds_)) {}

const env::HouseWorld& Worlds::Of(const std::string& house) const {
  auto it = by_name_.find(house);
  NMC_CHECK_MSG(it != by_name_.end(), "no world for house " << house);
  return *it->second;
}

const char* SubgoalSpawnsName(SubgoalSpawns s) {
  return s == SubgoalSpawns::kExpertStep ? "expert-step" : "suitable-room";
}

std::vector<EpisodeSpec> SubgoalEpisodes(const eqa::Dataset& data, eqa::Split split,
                                         const Worlds& worlds, task::TargetCache* cache,
                                         SubgoalSpawns spawns, int only_task, uint64_t seed) {
  std::vector<EpisodeSpec> out;
  for (const eqa::QuestionRecord& r : data.questions) {
    if (data.SplitOf(r.question) != split) continue;
    const env::HouseWorld& world = worlds.Of(r.question.house);
    for (size_t k = 0; k < r.plan.steps.size(); ++k) {
      const expert::PlanStep& st = r.plan.steps[k];
      if (st.subgoal == expert::kAnswerId) continue;
      if (only_task >= 0 && static_cast<int>(expert::SubgoalTask(st.subgoal)) != only_task)
        continue;
      EpisodeSpec s;
      s.record = &r;
      s.world = &world;
      s.spawn_index = st.start;
      s.subgoal = st.subgoal;
      s.plan_step = static_cast<int>(k);
      const task::SubgoalGoal goal = task::GoalOfPlanStep(world.house(), r, st);
      s.target = cache->Get(world.nav(), goal);
      if (spawns == SubgoalSpawns::kSuitableRoom) {
        Rng rng(DeriveSeed(seed, static_cast<uint64_t>(r.question.id) * 64 + k));
        s.use_spawn_pose = true;
        s.spawn_pose = task::RandomPoseInRoom(world.nav(), goal.start_room, &rng);
      }
      out.push_back(s);
    }
  }
  return out;
}

std::vector<TaskSuccess> ScoreSubgoals(const eqa::Dataset& data,
                                       const std::vector<EpisodeSpec>& specs,
                                       const std::vector<Trace>& traces) {
  NMC_CHECK(specs.size() == traces.size());
  std::vector<TaskSuccess> out(nn::kNumSubTasks);
  for (size_t i = 0; i < specs.size(); ++i) {
    int task, arg;
    train::SubgoalTaskArgument(specs[i].subgoal, &task, &arg);
    ++out[task].episodes;
    out[task].stopped += traces[i].stopped;
    out[task].successes += traces[i].success;
  }
  return out;
}

MasterScores EvaluateMaster(const eqa::Dataset& data, eqa::Split split,
                            train::PolicyBundle policies,
                            train::FeatureExtractor* features, const Worlds& worlds) {
  NMC_CHECK(policies.master);
  torch::NoGradGuard no_grad;
  MasterScores m;
  int64_t decisions = 0, correct = 0;
  for (const eqa::QuestionRecord& r : data.questions) {
    if (data.SplitOf(r.question) != split) continue;
    const train::BcSequence seq = train::MasterSequence(r, 0);
    std::vector<train::PoseQuery> q;
    for (int p : seq.poses) q.push_back({&worlds.Of(r.question.house), r.path.poses[p]});
    torch::Tensor tok, len;
    train::EncodeQuestions(policies.vocab, {r.question.text}, &tok, &len);
    const std::vector<int64_t> prev(seq.prev.begin(), seq.prev.end());
    const torch::Tensor logits =
        policies.master
            ->Forward(policies.master->EncodeQuestion(tok, len), features->Features(q).unsqueeze(0),
                      torch::tensor(prev, torch::kLong).unsqueeze(0))
            .logits[0];
    const torch::Tensor best = logits.argmax(1);
    std::vector<int> predicted;
    for (int64_t t = 0; t < best.size(0); ++t) {
      predicted.push_back(static_cast<int>(best[t].item<int64_t>()));
      correct += predicted.back() == seq.targets[t];
      ++decisions;
    }
    m.iou += SequenceIou(predicted, seq.targets);
    ++m.questions;
  }
  if (m.questions) m.iou /= m.questions;
  if (decisions) m.accuracy = static_cast<double>(correct) / decisions;
  return m;
}

std::vector<EpisodeSpec> EqaEpisodes(const eqa::Dataset& data, eqa::Split split,
                                     const Worlds& worlds) {
  std::vector<EpisodeSpec> out;
  for (const eqa::QuestionRecord& r : data.questions) {
    if (data.SplitOf(r.question) != split) continue;
    for (const eqa::SpawnPoint& sp : r.spawns) {
      EpisodeSpec s;
      s.record = &r;
      s.world = &worlds.Of(r.question.house);
      s.spawn_index = sp.index;
      s.k = sp.k;
      out.push_back(s);
    }
  }
  return out;
}

FreeMasterScores EvaluateFreeMaster(const eqa::Dataset& data, eqa::Split split,
                                    train::PolicyBundle policies,
                                    train::FeatureExtractor* features, const Worlds& worlds) {
  std::vector<EpisodeSpec> specs;
  for (const eqa::QuestionRecord& r : data.questions) {
    if (data.SplitOf(r.question) != split) continue;
    EpisodeSpec s;
    s.record = &r;
    s.world = &worlds.Of(r.question.house);
    s.spawn_index = 0;
    specs.push_back(s);
  }
  ExecutorConfig ec;
  ec.ideal_subpolicies = true;
  ec.warm_start = WarmStart::kNone;
  // From the path's start the whole plan must fit: twice the longest path.
  for (const EpisodeSpec& s : specs)
    ec.max_actions = std::max<int>(ec.max_actions, 2 * static_cast<int>(s.record->path.actions.size()));
  const Agents agents{&policies, nullptr};
  const std::vector<Trace> traces = RunEpisodes(AgentKind::kNmc, specs, agents, features, ec);
  FreeMasterScores out;
  auto without_answer = [](std::vector<int> v) {
    v.erase(std::remove(v.begin(), v.end(), expert::kAnswerId), v.end());
    return v;
  };
  for (size_t i = 0; i < specs.size(); ++i) {
    std::vector<int> got;
    for (const SubgoalSpan& s : traces[i].subgoals) got.push_back(s.subgoal);
    got = without_answer(got);
    const std::vector<int> truth = without_answer(specs[i].record->plan.Subgoals());
    out.ordered_iou += OrderedSequenceIou(got, truth);
    out.multiset_iou += SequenceIou(got, truth);
  }
  out.questions = static_cast<int>(specs.size());
  if (out.questions) {
    out.ordered_iou /= out.questions;
    out.multiset_iou /= out.questions;
  }
  return out;
}

std::map<int, EpisodeColumn> ScoreEqaEpisodes(const eqa::Dataset& data,
                                              const std::vector<EpisodeSpec>& specs,
                                              const std::vector<Trace>& traces) {
  NMC_CHECK(specs.size() == traces.size());
  std::map<int, EpisodeColumn> by_k;
  // Per question id: the spec's own distance where it carries one.
  std::map<int, std::shared_ptr<const TargetDistance>> dist;
  for (size_t i = 0; i < specs.size(); ++i) {
    const eqa::QuestionRecord& r = *specs[i].record;
    auto& d = dist[r.question.id];
    if (!d) d = specs[i].distance ? specs[i].distance
                                  : std::make_shared<const TargetDistance>(specs[i].world->nav(), r);
    EpisodeColumn& c = by_k[specs[i].k];
    c.question.push_back(r.question.id);
    c.metrics.push_back(ScoreEpisode(data.HouseOf(r.question), r, *d, traces[i]));
  }
  return by_k;
}

std::map<int, MetricMeans> ScoreEqa(const eqa::Dataset& data,
                                    const std::vector<EpisodeSpec>& specs,
                                    const std::vector<Trace>& traces) {
  std::map<int, MetricMeans> out;
  for (const auto& [k, c] : ScoreEqaEpisodes(data, specs, traces)) out[k] = Average(c.metrics);
  return out;
}

std::string RowSlug(const std::string& label) {
  std::string slug;
  for (char ch : label)
    if (std::isalnum(static_cast<unsigned char>(ch))) slug += static_cast<char>(std::tolower(ch));
    else if (!slug.empty() && slug.back() != '_') slug += '_';
  while (!slug.empty() && slug.back() == '_') slug.pop_back();
  return slug;
}

std::string FormatTable(const std::map<std::string, std::map<int, MetricMeans>>& rows) {
  struct Col {
    const char* name;
    double MetricMeans::*field;
    const char* fmt;
  };
  const Col cols[] = {{"d0", &MetricMeans::d0, "%5.2f"},        {"dT", &MetricMeans::dT, "%5.2f"},
                      {"d_delta", &MetricMeans::d_delta, "%5.2f"}, {"d_min", &MetricMeans::d_min, "%5.2f"},
                      {"%r_T", &MetricMeans::r_T, "%5.1f"},    {"%r_e", &MetricMeans::r_e, "%5.1f"},
                      {"%stop", &MetricMeans::stop, "%5.1f"},  {"accuracy", &MetricMeans::accuracy, "%5.1f"},
                      {"MRR", &MetricMeans::mrr, "%5.3f"}};
  std::string out;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%-22s", "");
  out += buf;
  for (const Col& c : cols) {
    std::snprintf(buf, sizeof buf, " | %-17s", c.name);
    out += buf;
  }
  out += "\n";
  std::snprintf(buf, sizeof buf, "%-22s", "T-k");
  out += buf;
  for (size_t i = 0; i < std::size(cols); ++i) out += " |   10    30    50";
  out += "\n";
  for (const auto& [agent, by_k] : rows) {
    std::snprintf(buf, sizeof buf, "%-22s", agent.c_str());
    out += buf;
    for (const Col& c : cols) {
      out += " |";
      for (int k : eqa::kSpawnKs) {
        auto it = by_k.find(k);
        if (it == by_k.end()) {
          out += "     -";
          continue;
        }
        std::snprintf(buf, sizeof buf, " ");
        out += buf;
        std::snprintf(buf, sizeof buf, c.fmt, it->second.*c.field);
        out += buf;
      }
    }
    out += "\n";
  }
  return out;
}

}  // namespace nmc::eval

#include "nmc/eqa/build.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "nmc/core/check.h"
#include "nmc/core/progress.h"
#include "nmc/core/thread_pool.h"
#include "nmc/sim/generator.h"

namespace nmc::eqa {

bool ComputeExpert(const env::HouseWorld& world, const Question& q,
                   const DatasetConfig& cfg, Rng* rng, QuestionRecord* out) {
  const sim::NavMap& nav = world.nav();
  out->question = q;
  if (!expert::FindTargetPose(world, q.target_object, cfg.target, &out->target))
    return false;
  expert::Goal goal;
  goal.x = out->target.pose.x;
  goal.z = out->target.pose.z;
  goal.heading = out->target.pose.heading;
  goal.radius_m = cfg.target.goal_radius_m;
  const std::vector<int> goal_cells = expert::GoalCells(nav, goal);
  if (goal_cells.empty()) return false;
  const sim::DistanceField field = nav.DistanceTo(goal_cells);
  // The path may end anywhere within the goal radius, but only where the
  // object is still well in view.
  const double min_cov = std::max(0.05, 0.5 * out->target.coverage);
  auto in_view = [&](const sim::Pose& p) {
    return expert::ObjectCoverage(world, q.target_object, p, cfg.target.coverage_size) >= min_cov;
  };
  // d0 as EQA measures it: House3D's connMap to the object's region.
  const sim::DistanceField to_object = nav.ConnMapToObject(q.target_object);
  for (int attempt = 0; attempt < 4; ++attempt) {
    const sim::Pose spawn = expert::DrawSpawn(nav, field, cfg.target, rng);
    if (!nav.IsFree(spawn.x, spawn.z)) continue;
    if (!expert::PlanPath(nav, spawn, goal, cfg.planner, &out->path, &field, in_view)) continue;
    out->target.pose = out->path.poses.back();
    out->target.coverage = expert::ObjectCoverage(world, q.target_object, out->target.pose,
                                                  cfg.target.coverage_size);
    out->spawns.clear();
    for (int k : kSpawnKs) {
      const int idx = expert::SpawnIndexBeforeEnd(out->path, k);
      const sim::Pose& p = out->path.poses[idx];
      const float d0 = nav.Lookup(to_object, p.x, p.z);
      if (!std::isfinite(d0)) break;  // a pocket the grid does not join
      out->spawns.push_back({k, idx, p, d0});
    }
    if (out->spawns.size() != std::size(kSpawnKs)) continue;
    out->plan = expert::LiftPath(world.house(), out->path, q.target_object);
    return true;
  }
  return false;
}

std::vector<Question> SelectQuestions(std::vector<Question> candidates,
                                      int max_per_house, Rng* rng) {
  std::vector<std::vector<Question>> by_type(kNumQuestionTypes);
  for (Question& q : candidates) by_type[static_cast<int>(q.type)].push_back(std::move(q));
  for (auto& v : by_type) rng->Shuffle(&v);
  std::vector<Question> out;
  for (size_t round = 0; static_cast<int>(out.size()) < max_per_house; ++round) {
    bool any = false;
    for (auto& v : by_type)
      if (round < v.size() && static_cast<int>(out.size()) < max_per_house) {
        out.push_back(v[round]);
        any = true;
      }
    if (!any) break;
  }
  return out;
}

std::vector<QuestionRecord> BuildHouseQuestions(const env::HouseWorld& world,
                                                const DatasetConfig& cfg, int max_questions,
                                                uint64_t seed) {
  Rng rng(DeriveSeed(seed, 0xDE770));
  std::vector<QuestionRecord> out;
  for (const Question& q : SelectQuestions(CandidateQuestions(world.house()), max_questions, &rng)) {
    QuestionRecord r;
    if (!ComputeExpert(world, q, cfg, &rng, &r)) continue;
    r.question.id = static_cast<int>(out.size());
    out.push_back(std::move(r));
  }
  return out;
}

Dataset BuildDataset(const DatasetConfig& cfg, bool progress) {
  Dataset d;
  d.config = cfg;
  const int n = cfg.train_houses + cfg.val_houses + cfg.test_houses;
  d.houses.resize(n);
  ThreadPool pool(cfg.num_threads);
  {
    ProgressBar bar("houses", n, progress);
    pool.ParallelFor(n, [&](int i, int) {
      d.houses[i] = sim::GenerateHouse(cfg.first_seed + i, cfg.generator);
      bar.Add();
    });
  }
  // Splits: a seeded shuffle of the houses; no house is in two splits.
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  Rng split_rng(DeriveSeed(cfg.first_seed, 0x5B117));
  split_rng.Shuffle(&order);
  for (int k = 0; k < n; ++k) {
    const Split s = k < cfg.train_houses ? Split::kTrain
                    : k < cfg.train_houses + cfg.val_houses ? Split::kVal
                                                            : Split::kTest;
    d.split_of[d.houses[order[k]].name] = s;
  }
  // Candidate questions everywhere, then EQA's entropy filter across houses.
  std::vector<Question> candidates;
  for (const sim::House& h : d.houses) {
    std::vector<Question> c = CandidateQuestions(h);
    candidates.insert(candidates.end(), c.begin(), c.end());
  }
  const std::vector<Question> filtered =
      EntropyFilter(candidates, cfg.min_entropy, cfg.min_houses);
  std::map<std::string, std::vector<Question>> per_house;
  for (const Question& q : filtered) per_house[q.house].push_back(q);

  // Expert paths, house by house in parallel; each house has its own rng
  // stream so the result does not depend on the scheduling.
  std::vector<std::vector<QuestionRecord>> records(n);
  {
    ProgressBar bar("expert paths", n, progress);
    pool.ParallelFor(n, [&](int i, int) {
      const sim::House& h = d.houses[i];
      Rng rng(DeriveSeed(cfg.first_seed + i, 0xE4BE27));
      std::vector<Question> qs = SelectQuestions(per_house[h.name], cfg.max_questions_per_house, &rng);
      if (qs.empty()) {
        bar.Add();
        return;
      }
      env::HouseWorld world(h, cfg.agent);
      for (const Question& q : qs) {
        QuestionRecord r;
        if (ComputeExpert(world, q, cfg, &rng, &r)) records[i].push_back(std::move(r));
      }
      bar.Add();
    });
  }
  // Cap prepositions at a few percent as in EQA v1, dropping the surplus
  // deterministically (from the last houses first).
  int total = 0, prep = 0;
  for (const auto& v : records)
    for (const QuestionRecord& r : v) {
      ++total;
      prep += r.question.type == QuestionType::kPreposition;
    }
  // Dropping d prepositions leaves (prep - d) / (total - d) <= pct / 100
  // for d >= (100 prep - pct total) / (100 - pct).
  const int pct = cfg.max_preposition_share_pct;
  int excess = pct >= 100 ? 0
                          : static_cast<int>(std::ceil(std::max(0.0, 100.0 * prep - pct * total) /
                                                       (100.0 - pct)));
  for (int i = n - 1; i >= 0 && excess > 0; --i) {
    auto& v = records[i];
    for (size_t k = v.size(); k-- > 0 && excess > 0;)
      if (v[k].question.type == QuestionType::kPreposition) {
        v.erase(v.begin() + k);
        --excess;
      }
  }
  int next_id = 0;
  std::vector<std::string> texts, answers;
  for (auto& v : records)
    for (QuestionRecord& r : v) {
      r.question.id = next_id++;
      texts.push_back(r.question.text);
      answers.push_back(r.question.answer);
      d.questions.push_back(std::move(r));
    }
  // A split without questions is useless downstream (and 0 questions is
  // what a too-small planner budget gives): fail instead of writing it.
  int per_split[3] = {0, 0, 0};
  for (const QuestionRecord& r : d.questions) ++per_split[static_cast<int>(d.SplitOf(r.question))];
  for (int s = 0; s < 3; ++s)
    if (per_split[s] == 0)
      ThrowInputError("dataset config", SplitName(static_cast<Split>(s)),
                      "no question survived the build in this split (too few houses, or a "
                      "setting such as planner.max_expansions too small for the expert)");
  d.vocab = Vocabulary::Build(texts);
  d.answers = AnswerSet::Build(answers);
  return d;
}

}  // namespace nmc::eqa

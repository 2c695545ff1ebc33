#include "nmc/agent/decompose.h"

#include <algorithm>

#include "nmc/core/check.h"
#include "nmc/nn/policy.h"

namespace nmc::agent {

SubgoalRun SubPolicyOf(int subgoal) {
  SubgoalRun run;
  run.task = expert::SubgoalTask(subgoal);
  NMC_CHECK_MSG(run.task != expert::Task::kAnswer, "answer has no sub-policy");
  run.argument = std::max(0, expert::SubgoalArgument(subgoal));
  NMC_CHECK(run.argument < nn::kTaskArguments[static_cast<int>(run.task)]);
  return run;
}

PacmanDecisions SplitPacman(const std::vector<int>& actions, int max_repeats) {
  NMC_CHECK(max_repeats >= 1);
  NMC_CHECK_MSG(!actions.empty() && actions.back() == sim::kStop, "a path ends in stop");
  PacmanDecisions d;
  const int n = static_cast<int>(actions.size());
  int i = 0;
  while (i < n) {
    const int a = actions[i];
    const int parent = static_cast<int>(d.plan_pose.size());
    d.plan_pose.push_back(i);
    d.plan_action.push_back(a);
    if (a == sim::kStop) break;
    int r = 1;
    auto ctrl = [&](int pose, int target) {
      d.ctrl_pose.push_back(pose);
      d.ctrl_action.push_back(a);
      d.ctrl_parent.push_back(parent);
      d.ctrl_target.push_back(target);
    };
    while (r < max_repeats && i + r < n && actions[i + r] == a) {
      ctrl(i + r, nn::kControllerContinue);
      ++r;
    }
    if (r < max_repeats) ctrl(i + r, nn::kControllerStop);
    i += r;
  }
  return d;
}

DecisionSequence MasterSequence(const eqa::QuestionRecord& r, int record) {
  DecisionSequence s;
  s.record = record;
  int prev = nn::kStartSubgoal;
  for (const expert::PlanStep& st : r.plan.steps) {
    s.poses.push_back(st.start);
    s.prev.push_back(prev);
    s.targets.push_back(st.subgoal);
    prev = st.subgoal;
  }
  return s;
}

std::vector<DecisionSequence> MasterMidStepSequences(const eqa::QuestionRecord& r, int record,
                                                     int points, Rng* rng) {
  std::vector<DecisionSequence> out;
  const DecisionSequence boundaries = MasterSequence(r, record);
  const std::vector<expert::PlanStep>& steps = r.plan.steps;
  for (size_t j = 0; j < steps.size(); ++j) {
    const expert::PlanStep& st = steps[j];
    const int inside = st.end - st.start - 1;  // poses start+1 .. end-1
    if (st.subgoal == expert::kAnswerId || inside < 1 || points < 1) continue;
    std::vector<int> candidates;
    for (int p = st.start + 1; p < st.end; ++p) candidates.push_back(p);
    rng->Shuffle(&candidates);
    candidates.resize(std::min<size_t>(candidates.size(), points));
    std::sort(candidates.begin(), candidates.end());
    for (int p : candidates) {
      DecisionSequence s;
      s.record = record;
      s.poses.assign(boundaries.poses.begin(), boundaries.poses.begin() + j);
      s.prev.assign(boundaries.prev.begin(), boundaries.prev.begin() + j);
      s.targets.assign(boundaries.targets.begin(), boundaries.targets.begin() + j);
      s.poses.push_back(p);
      s.prev.push_back(j == 0 ? nn::kStartSubgoal : steps[j - 1].subgoal);
      s.targets.push_back(st.subgoal);
      s.first_trained = static_cast<int>(j);
      out.push_back(std::move(s));
    }
  }
  return out;
}

void AttachMidStepBranches(const std::vector<DecisionSequence>& mid, DecisionSequence* boundary) {
  for (const DecisionSequence& s : mid) {
    const size_t j = static_cast<size_t>(s.first_trained);
    NMC_CHECK(s.record == boundary->record && j + 1 == s.poses.size() &&
              j < boundary->poses.size() && s.prev[j] == boundary->prev[j]);
    boundary->branch_step.push_back(static_cast<int>(j));
    boundary->branch_pose.push_back(s.poses[j]);
    boundary->branch_target.push_back(s.targets[j]);
  }
}

std::vector<DecisionSequence> SubPolicySequences(const eqa::QuestionRecord& r, int record) {
  std::vector<DecisionSequence> out;
  for (const expert::PlanStep& st : r.plan.steps) {
    if (st.subgoal == expert::kAnswerId) continue;
    DecisionSequence s;
    s.record = record;
    const SubgoalRun run = SubPolicyOf(st.subgoal);
    s.task = run.task;
    s.argument = run.argument;
    int prev = nn::kStartAction;
    for (int i = st.start; i <= st.end; ++i) {
      const int a = i < st.end ? r.path.actions[i] : sim::kStop;
      s.poses.push_back(i);
      s.prev.push_back(prev);
      s.targets.push_back(a);
      prev = a;
    }
    out.push_back(std::move(s));
  }
  return out;
}

DecisionSequence PacmanSequence(const eqa::QuestionRecord& r, int record, int max_repeats) {
  DecisionSequence s;
  s.record = record;
  s.pacman = SplitPacman(r.path.actions, max_repeats);
  int prev = nn::kStartAction;
  for (size_t k = 0; k < s.pacman.plan_pose.size(); ++k) {
    s.poses.push_back(s.pacman.plan_pose[k]);
    s.prev.push_back(prev);
    s.targets.push_back(s.pacman.plan_action[k]);
    prev = s.pacman.plan_action[k];
  }
  return s;
}

}  // namespace nmc::agent

#include "nmc/eval/evaluate.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <set>

#include "nmc/core/check.h"
#include "nmc/core/rng.h"
#include "nmc/agent/calls.h"
#include "nmc/agent/decompose.h"
#include "nmc/agent/registry.h"
#include "nmc/expert/lifting.h"
#include "nmc/nn/checkpoint.h"

namespace nmc::eval {

using agent::EpisodeSpec;
using task::EpisodeColumn;
using task::MetricMeans;
using task::TargetDistance;
using task::Trace;

MasterScores EvaluateMaster(const eqa::Dataset& data, eqa::Split split,
                            agent::PolicyBundle policies,
                            agent::FeatureExtractor* features,
                                    const env::Worlds& worlds) {
  NMC_CHECK(policies.master);
  torch::NoGradGuard no_grad;
  MasterScores m;
  int64_t decisions = 0, correct = 0;
  for (const eqa::QuestionRecord& r : data.questions) {
    if (data.SplitOf(r.question) != split) continue;
    const agent::DecisionSequence seq = agent::MasterSequence(r, 0);
    std::vector<agent::PoseQuery> q;
    for (int p : seq.poses) q.push_back({&worlds.Of(r.question.house), r.path.poses[p]});
    torch::Tensor tok, len;
    agent::EncodeQuestions(policies.vocab, {r.question.text}, &tok, &len);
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
    m.iou += task::SequenceIou(predicted, seq.targets);
    ++m.questions;
  }
  if (m.questions) m.iou /= m.questions;
  if (decisions) m.accuracy = static_cast<double>(correct) / decisions;
  return m;
}

FreeMasterScores EvaluateFreeMaster(const eqa::Dataset& data, eqa::Split split,
                                    agent::PolicyBundle policies,
                                    agent::FeatureExtractor* features,
                                    const env::Worlds& worlds) {
  const std::vector<agent::EpisodeSpec> specs = agent::PathStartEpisodes(data, split, worlds);
  agent::ExecutorConfig ec;
  ec.ideal_subpolicies = true;
  ec.warm_start = agent::WarmStart::kNone;
  // From the path's start the whole plan must fit: twice the longest path.
  for (const agent::EpisodeSpec& s : specs)
    ec.max_actions = std::max<int>(ec.max_actions, 2 * static_cast<int>(s.record->path.actions.size()));
  const std::vector<task::Trace> traces =
      agent::RunEpisodes({"nmc", policies}, specs, nullptr, features, ec);
  FreeMasterScores out;
  auto without_answer = [](std::vector<int> v) {
    v.erase(std::remove(v.begin(), v.end(), expert::kAnswerId), v.end());
    return v;
  };
  for (size_t i = 0; i < specs.size(); ++i) {
    std::vector<int> got;
    for (const task::SubgoalSpan& s : traces[i].subgoals) got.push_back(s.subgoal);
    got = without_answer(got);
    const std::vector<int> truth = without_answer(specs[i].record->plan.Subgoals());
    out.ordered_iou += task::OrderedSequenceIou(got, truth);
    out.multiset_iou += task::SequenceIou(got, truth);
  }
  out.questions = static_cast<int>(specs.size());
  if (out.questions) {
    out.ordered_iou /= out.questions;
    out.multiset_iou /= out.questions;
  }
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

void CheckRowLabels(const Json& table, const std::vector<std::string>& labels,
                    const std::string& table_path, const std::string& flag) {
  std::map<std::string, std::string> owner;  // slug -> label
  if (table.contains("rows") && table["rows"].is_object())
    for (auto it = table["rows"].begin(); it != table["rows"].end(); ++it)
      owner.emplace(RowSlug(it.key()), it.key());
  std::set<std::string> seen;
  for (const std::string& label : labels) {
    const std::string slug = RowSlug(label);
    if (slug.empty())
      ThrowInputError(flag, label, "gives an empty file name: use letters or digits");
    if (slug.size() > kMaxRowSlug)
      ThrowInputError(flag, label.substr(0, 40) + "...",
                      "is too long for a file name (" + std::to_string(slug.size()) + " characters; at most " +
                          std::to_string(kMaxRowSlug) + ")");
    if (!seen.insert(slug).second)
      ThrowInputError(flag, label, "two rows of this run would write traces_" + slug + ".json");
    const auto it = owner.find(slug);
    if (it != owner.end() && it->second != label)
      ThrowInputError(flag, label,
                      "would write traces_" + slug + ".json, which row '" + it->second + "' of " +
                          table_path + " writes: choose a label that differs in letters or digits");
  }
}

Json MakeTable1Row(const eqa::Dataset& data, const std::vector<EpisodeSpec>& specs,
                   const std::vector<Trace>& traces, const std::string& agent,
                   const agent::ExecutorConfig& ec, const Table1RowSource& source,
                   std::map<int, task::MetricMeans>* means) {
  const auto columns = agent::ScoreEqaEpisodes(data, specs, traces);
  const auto calls = agent::EpisodeCallColumns(specs, traces, ec);  // same order
  Json row;
  for (const auto& [kk, c] : columns) {
    const task::MetricMeans m = task::Average(c.metrics);
    if (means) (*means)[kk] = m;
    Json col = m.ToJson();
    col["ci95"] = task::MetricIntervals(c);  // bootstrap over questions
    col["episodes"] = task::EpisodeColumnToJson(c);
    col["episodes"]["calls"] = calls.at(kk);  // subgoal calls, ends, answers
    row["T-" + std::to_string(kk)] = col;
  }
  row["agent"] = agent;
  row["episodes"] = specs.size();
  row["data"] = source.data;  // rows of other runs merged into a table keep theirs
  row["dataset"] = data.checksum;
  row["split"] = source.split;
  row["seconds"] = source.seconds;
  Json ckpts = {{"cnn", nn::CheckpointRecord(source.cnn)}};
  for (agent::PolicyKind k : agent::FindAgent(agent, "--model").needs) {
    const bool ideal = k == agent::PolicyKind::kSubPolicies && ec.ideal_subpolicies;
    ckpts[agent::PolicyKindName(k)] =
        ideal ? Json("ideal (task::IdealAction)") : nn::CheckpointRecord(source.policies.Of(k));
    if (k == agent::PolicyKind::kMaster && ec.expert_master && agent == "nmc")
      ckpts["master_choices"] = "expert (task::MasterExpertSubgoal): the master's choices replaced";
  }
  ckpts["vqa"] = nn::CheckpointRecord(source.vqa);
  row["checkpoints"] = ckpts;
  row["warm_start"] = agent::WarmStartName(ec.warm_start);
  row["executor"] = agent::ExecutorConfigToJson(ec);  // rows of one table may differ
  return row;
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

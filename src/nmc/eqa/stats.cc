#include "nmc/eqa/stats.h"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "nmc/core/file_io.h"
#include "nmc/core/plot.h"

namespace nmc::eqa {

namespace {

std::string MostFrequent(const std::map<std::string, int>& counts) {
  std::string best;
  int n = -1;
  for (const auto& [a, c] : counts)
    if (c > n) {
      n = c;
      best = a;
    }
  return best;
}

double Mean(const std::vector<double>& v) {
  return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

constexpr int kShareBin = 10;

}  // namespace

double QuestionOnlyAccuracy(const Dataset& d, Split split) {
  std::map<std::string, std::map<std::string, int>> by_text, by_type;
  for (const QuestionRecord& r : d.questions)
    if (d.SplitOf(r.question) == Split::kTrain) {
      ++by_text[r.question.text][r.question.answer];
      ++by_type[QuestionTypeName(r.question.type)][r.question.answer];
    }
  int right = 0, total = 0;
  for (const QuestionRecord& r : d.questions) {
    if (d.SplitOf(r.question) != split) continue;
    ++total;
    auto it = by_text.find(r.question.text);
    const std::string guess = it != by_text.end()
                                  ? MostFrequent(it->second)
                                  : MostFrequent(by_type[QuestionTypeName(r.question.type)]);
    right += guess == r.question.answer;
  }
  return total ? static_cast<double>(right) / total : 0;
}

DatasetStats ComputeStats(const Dataset& d) {
  DatasetStats s;
  for (const auto& [name, split] : d.split_of) ++s.houses[static_cast<int>(split)];
  std::map<std::string, int> per_house;
  for (const sim::House& h : d.houses) per_house[h.name] = 0;
  std::map<std::string, std::vector<std::string>> answers_of_type;
  std::map<std::string, std::map<std::string, int>> prior;
  for (const QuestionRecord& r : d.questions) {
    const Question& q = r.question;
    const std::string type = QuestionTypeName(q.type);
    ++s.questions[static_cast<int>(d.SplitOf(q))];
    ++s.per_type[type];
    ++s.answers[type][q.answer];
    answers_of_type[type].push_back(q.answer);
    ++per_house[q.house];
    s.path_lengths.push_back(r.path.size());
    for (const SpawnPoint& sp : r.spawns) s.d0[sp.k].push_back(sp.d0_m);
    if (d.SplitOf(q) == Split::kTrain) ++prior[type][q.answer];
    // Task share by actions to the target.
    const int n = r.path.size();
    for (const expert::PlanStep& st : r.plan.steps) {
      const expert::Task t = expert::SubgoalTask(st.subgoal);
      ++s.plan_steps[static_cast<int>(t)];
      if (t == expert::Task::kAnswer) continue;
      for (int i = st.start; i < st.end || (i == st.end && t == expert::Task::kFindObject); ++i) {
        const int bin = (n - 1 - i) / kShareBin;
        if (bin >= static_cast<int>(s.task_share.size())) {
          s.task_share.resize(bin + 1, {0, 0, 0});
          s.task_share_counts.resize(bin + 1, 0);
        }
        s.task_share[bin][static_cast<int>(t)] += 1;
        ++s.task_share_counts[bin];
      }
    }
  }
  for (size_t b = 0; b < s.task_share.size(); ++b)
    for (double& v : s.task_share[b])
      if (s.task_share_counts[b] > 0) v /= s.task_share_counts[b];
  for (const auto& [type, a] : answers_of_type) s.answer_entropy[type] = NormalisedEntropy(a);
  for (const auto& [name, c] : per_house) s.per_house.push_back(c);
  s.question_only_test_acc = QuestionOnlyAccuracy(d, Split::kTest);
  int right = 0, total = 0;
  for (const QuestionRecord& r : d.questions) {
    if (d.SplitOf(r.question) != Split::kTest) continue;
    ++total;
    right += MostFrequent(prior[QuestionTypeName(r.question.type)]) == r.question.answer;
  }
  s.answer_prior_test_acc = total ? static_cast<double>(right) / total : 0;
  return s;
}

std::string FormatStats(const DatasetStats& s) {
  std::ostringstream os;
  char buf[256];
  std::snprintf(buf, sizeof buf, "houses: %d train / %d val / %d test\n", s.houses[0], s.houses[1], s.houses[2]);
  os << buf;
  std::snprintf(buf, sizeof buf, "questions: %d train / %d val / %d test\n", s.questions[0], s.questions[1], s.questions[2]);
  os << buf;
  const int total = s.questions[0] + s.questions[1] + s.questions[2];
  for (const auto& [type, c] : s.per_type) {
    std::snprintf(buf, sizeof buf, "  %-12s %5d (%4.1f%%)  %2zu answers, entropy %.2f\n", type.c_str(), c,
                  100.0 * c / std::max(1, total), s.answers.at(type).size(), s.answer_entropy.at(type));
    os << buf;
  }
  std::vector<double> ph(s.per_house.begin(), s.per_house.end());
  std::snprintf(buf, sizeof buf, "questions per house: median %.0f, min %.0f, max %.0f\n", Quantile(ph, 0.5),
                Quantile(ph, 0), Quantile(ph, 1));
  os << buf;
  int ge50 = 0;
  for (double l : s.path_lengths) ge50 += l >= 50;
  std::snprintf(buf, sizeof buf,
                "expert path length (actions): min %.0f, median %.0f, mean %.1f, max %.0f; %.1f%% >= 50\n",
                Quantile(s.path_lengths, 0), Quantile(s.path_lengths, 0.5), Mean(s.path_lengths),
                Quantile(s.path_lengths, 1), 100.0 * ge50 / std::max<size_t>(1, s.path_lengths.size()));
  os << buf;
  for (const auto& [k, v] : s.d0) {
    std::snprintf(buf, sizeof buf, "d0 at T-%d: mean %.2f m (EQA v1: %s)\n", k, Mean(v),
                  k == 10 ? "1.15" : k == 30 ? "4.87" : "9.64");
    os << buf;
  }
  const int steps = s.plan_steps[0] + s.plan_steps[1] + s.plan_steps[2] + s.plan_steps[3];
  std::snprintf(buf, sizeof buf,
                "plan subgoals: %.1f per question; exit-room %.1f%%, find-room %.1f%%, find-object %.1f%%, answer %.1f%%\n",
                static_cast<double>(steps) / std::max(1, total), 100.0 * s.plan_steps[0] / std::max(1, steps),
                100.0 * s.plan_steps[1] / std::max(1, steps), 100.0 * s.plan_steps[2] / std::max(1, steps),
                100.0 * s.plan_steps[3] / std::max(1, steps));
  os << buf;
  std::snprintf(buf, sizeof buf, "question-only baseline (test): %.1f%%; answer prior per type: %.1f%%\n",
                100 * s.question_only_test_acc, 100 * s.answer_prior_test_acc);
  os << buf;
  return os.str();
}

void WriteStats(const std::string& dir, const DatasetStats& s) {
  MakeDirs(dir);
  std::ostringstream types, answers, houses, lengths, d0, share;
  types << "type,count\n";
  std::vector<std::string> tl;
  std::vector<double> tv;
  for (const auto& [t, c] : s.per_type) {
    types << t << "," << c << "\n";
    tl.push_back(t);
    tv.push_back(c);
  }
  answers << "type,answer,count\n";
  for (const auto& [t, m] : s.answers)
    for (const auto& [a, c] : m) answers << t << "," << a << "," << c << "\n";
  houses << "house_index,questions\n";
  for (size_t i = 0; i < s.per_house.size(); ++i) houses << i << "," << s.per_house[i] << "\n";
  lengths << "actions\n";
  for (double l : s.path_lengths) lengths << l << "\n";
  d0 << "k,mean_m,median_m\n";
  for (const auto& [k, v] : s.d0) d0 << k << "," << Mean(v) << "," << Quantile(v, 0.5) << "\n";
  share << "actions_to_target_from,exit_room,find_room,find_object,poses\n";
  std::vector<std::string> bins;
  std::vector<std::vector<double>> shares;
  for (size_t b = 0; b < s.task_share.size(); ++b) {
    share << b * kShareBin << "," << s.task_share[b][0] << "," << s.task_share[b][1] << ","
          << s.task_share[b][2] << "," << s.task_share_counts[b] << "\n";
    bins.push_back(std::to_string(b * kShareBin));
    shares.push_back({s.task_share[b][0], s.task_share[b][1], s.task_share[b][2]});
  }
  WriteFileAtomic(dir + "/questions_per_type.csv", types.str());
  WriteFileAtomic(dir + "/answers.csv", answers.str());
  WriteFileAtomic(dir + "/questions_per_house.csv", houses.str());
  WriteFileAtomic(dir + "/path_lengths.csv", lengths.str());
  WriteFileAtomic(dir + "/d0.csv", d0.str());
  WriteFileAtomic(dir + "/subgoal_share.csv", share.str());
  WriteFileAtomic(dir + "/baselines.csv", "baseline,test_accuracy\nquestion_only," +
                                              std::to_string(s.question_only_test_acc) +
                                              "\nanswer_prior," +
                                              std::to_string(s.answer_prior_test_acc) + "\n");
  SavePng(dir + "/questions_per_type.png", BarChart("questions per type", tl, tv));
  for (const auto& [t, m] : s.answers) {
    std::vector<std::string> al;
    std::vector<double> av;
    for (const auto& [a, c] : m) {
      al.push_back(a);
      av.push_back(c);
    }
    SavePng(dir + "/answers_" + t + ".png", BarChart("answers: " + t, al, av));
  }
  std::vector<double> ph(s.per_house.begin(), s.per_house.end());
  SavePng(dir + "/questions_per_house.png", HistogramChart("questions per house", ph, 15, "questions"));
  SavePng(dir + "/path_lengths.png", HistogramChart("expert path length", s.path_lengths, 20, "actions"));
  for (const auto& [k, v] : s.d0)
    SavePng(dir + "/d0_T" + std::to_string(k) + ".png",
            HistogramChart("d0 at T-" + std::to_string(k), v, 20, "metres"));
  SavePng(dir + "/subgoal_share.png",
          StackedShareChart("subgoal share by distance to target (Fig. 4b)", bins,
                            {"exit-room", "find-room", "find-object"}, shares,
                            "actions to the target"));
}

}  // namespace nmc::eqa

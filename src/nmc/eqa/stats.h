// Dataset statistics (printed, CSV, PNG) and the question-only baseline.
#ifndef NMC_EQA_STATS_H_
#define NMC_EQA_STATS_H_

#include <array>
#include <map>
#include <string>
#include <vector>

#include "nmc/eqa/dataset.h"

namespace nmc::eqa {

struct DatasetStats {
  int houses[3] = {0, 0, 0};     // per split
  int questions[3] = {0, 0, 0};  // per split
  std::map<std::string, int> per_type;                          // type -> count
  std::map<std::string, std::map<std::string, int>> answers;    // type -> answer -> count
  std::map<std::string, double> answer_entropy;                 // type -> normalised entropy
  std::vector<int> per_house;                                    // questions of each house
  std::vector<double> path_lengths;                              // actions
  std::map<int, std::vector<double>> d0;                         // k -> d0 (m)
  // Share of each task (exit-room, find-room, find-object) among the
  // expert's poses, by actions-to-target bins of 10 (paper Fig. 4b).
  std::vector<std::array<double, 3>> task_share;
  std::vector<int> task_share_counts;
  // Plan steps by task (exit-room, find-room, find-object, answer).
  std::array<int, 4> plan_steps = {0, 0, 0, 0};
  // Question-only baseline (most frequent train answer per question string,
  // falling back to the type's) and the answer prior (most frequent train
  // answer per type), accuracy on test.
  double question_only_test_acc = 0;
  double answer_prior_test_acc = 0;
};

DatasetStats ComputeStats(const Dataset& d);
// Human-readable summary.
std::string FormatStats(const DatasetStats& s);
// CSV files and PNG plots into `dir`.
void WriteStats(const std::string& dir, const DatasetStats& s);

// Most frequent train answer per question string (ties: smallest answer);
// scored on the questions of `split`. Exposed for tests and the VQA issue.
double QuestionOnlyAccuracy(const Dataset& d, Split split);

}  // namespace nmc::eqa

#endif  // NMC_EQA_STATS_H_

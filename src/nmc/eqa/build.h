// Building a dataset: houses, questions, expert paths, spawns and plans.
#ifndef NMC_EQA_BUILD_H_
#define NMC_EQA_BUILD_H_

#include "nmc/core/rng.h"
#include "nmc/env/env.h"
#include "nmc/eqa/dataset.h"

namespace nmc::eqa {

// The expert part of one question: the target pose facing the object, a
// spawn among the farthest poses, the A* path between them, the T-k spawns
// and the lifted plan. Tries a few spawns; returns false if none gives a
// path.
bool ComputeExpert(const env::HouseWorld& world, const Question& question,
                   const DatasetConfig& config, Rng* rng, QuestionRecord* out);

// Picks at most `max_per_house` of a house's questions, round-robin over
// question types so that the mix stays balanced; deterministic given rng.
std::vector<Question> SelectQuestions(std::vector<Question> candidates,
                                      int max_per_house, Rng* rng);

// Questions about one house outside any dataset (a demo, a user's house):
// the templates' candidates (no entropy filter: one house has no answer
// distribution), at most `max_questions` picked round-robin over types,
// each with its expert path, spawns and plan; ids from 0. Deterministic
// given the seed.
std::vector<QuestionRecord> BuildHouseQuestions(const env::HouseWorld& world,
                                                const DatasetConfig& config,
                                                int max_questions, uint64_t seed);

// Builds the whole dataset of `config` (parallel over houses, progress bar
// when `progress`). Deterministic given the config, whatever the thread
// count.
Dataset BuildDataset(const DatasetConfig& config, bool progress);

}  // namespace nmc::eqa

#endif  // NMC_EQA_BUILD_H_

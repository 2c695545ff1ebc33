// The EQA dataset: houses in splits, questions with expert paths, T-k
// evaluation spawns and subgoal plans, and the files that hold them.
//
// A dataset directory holds (every file carries a format and a version):
//   dataset.json    config used to build it and the splits (house names)
//   houses/*.json   the houses (sim/house_io.h)
//   vocab.json      question tokens and answers
//   questions.json  questions grouped by house (like EQA v1), with target
//                   poses, T-10/30/50 spawns and path lengths
//   plans.json      each question's subgoal plan with its action spans
//   paths.bin       the expert paths (poses and actions), compact binary
#ifndef NMC_EQA_DATASET_H_
#define NMC_EQA_DATASET_H_

#include <map>
#include <string>
#include <vector>

#include "nmc/core/json_util.h"
#include "nmc/eqa/questions.h"
#include "nmc/eqa/vocab.h"
#include "nmc/expert/lifting.h"
#include "nmc/expert/planner.h"
#include "nmc/expert/targets.h"
#include "nmc/sim/agent.h"
#include "nmc/sim/generator.h"

namespace nmc::eqa {

// Version 2: d0 is EQA's connMap distance to the target object's region.
inline constexpr int kDatasetFormatVersion = 2;
// The evaluation spawns: k actions before the end of the expert path.
inline constexpr int kSpawnKs[3] = {10, 30, 50};

enum class Split : int { kTrain = 0, kVal, kTest };
const char* SplitName(Split s);
// Parses a SplitName; false for another name.
bool ParseSplit(const std::string& name, Split* s);

// Everything that decides a dataset's contents.
struct DatasetConfig {
  std::string preset = "small";
  uint64_t first_seed = 1;          // house i has seed first_seed + i
  int train_houses = 48;
  int val_houses = 6;
  int test_houses = 6;
  int max_questions_per_house = 14; // after the entropy filter
  double min_entropy = 0.5;         // EQA's entropy filter
  int min_houses = 4;
  int max_preposition_share_pct = 6;  // cap, as in EQA's few percent
  sim::GeneratorConfig generator;
  sim::AgentConfig agent;
  expert::TargetConfig target;
  expert::PlannerConfig planner;
  int num_threads = 0;              // 0: every core
};
// The named presets: tiny (tests), small (about 60 houses), paper (EQA v1's
// scale: 648 / 68 / 58 houses).
DatasetConfig PresetConfig(const std::string& name);
const FieldTable<DatasetConfig>& DatasetConfigFields();
Json DatasetConfigToJson(const DatasetConfig& c);
DatasetConfig DatasetConfigFromJson(const JsonReader& r);

struct SpawnPoint {
  int k = 0;         // actions before the end
  int index = 0;     // pose index on the expert path
  sim::Pose pose;
  double d0_m = 0;   // EQA's distance to the target object (NavMap::ConnMapToObject)
};

struct QuestionRecord {
  Question question;
  expert::TargetPose target;
  expert::ExpertPath path;
  std::vector<SpawnPoint> spawns;  // one per kSpawnKs
  expert::Plan plan;
};

struct Dataset {
  DatasetConfig config;
  std::vector<sim::House> houses;
  std::map<std::string, Split> split_of;  // house name -> split
  Vocabulary vocab;
  AnswerSet answers;
  std::vector<QuestionRecord> questions;  // sorted by id
  // Fnv1a64 (hex) of dataset.json, which records every other file's
  // checksum: the identity of a loaded dataset that results, tables and
  // traces record. Empty for a dataset built in memory.
  std::string checksum;

  const sim::House& HouseOf(const Question& q) const;
  Split SplitOf(const Question& q) const { return split_of.at(q.house); }
};

// Writes every file of `d` into `dir` (each atomically; the directory is
// created if missing).
void SaveDataset(const std::string& dir, const Dataset& d);
// Loads and validates a dataset directory. Throws InputError naming the
// file and field of the first problem (a damaged paths.bin fails its
// checksum).
Dataset LoadDataset(const std::string& dir);

// paths.bin on its own (used by SaveDataset / LoadDataset; exposed for
// tests).
std::string EncodePaths(const std::vector<QuestionRecord>& records);
// Fills records[i].path for the ids in the file; throws InputError naming
// `source` on damage or a mismatch.
void DecodePaths(const std::string& bytes, const std::string& source,
                 std::vector<QuestionRecord>* records);

}  // namespace nmc::eqa

#endif  // NMC_EQA_DATASET_H_

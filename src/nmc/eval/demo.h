// Shipped models and the mission: a house the models never saw, EQA
// questions about it, NMC and PACMAN run from T-k spawns with the shipped
// models, and a static page of what they did.
//
// A models directory holds checkpoints without optimizer state and
// manifest.json (task/manifest.h) with the roles cnn, vqa, nmc_bc_master,
// nmc_bc_subpolicies, nmc_rl_master, nmc_rl_subpolicies, pacman_bc,
// pacman_rl.
#ifndef NMC_EVAL_DEMO_H_
#define NMC_EVAL_DEMO_H_

#include <memory>
#include <string>
#include <vector>

#include "nmc/eqa/dataset.h"
#include "nmc/agent/episodes.h"
#include "nmc/agent/models.h"
#include "nmc/core/html.h"
#include "nmc/core/settings.h"
#include "nmc/eval/evaluate.h"
#include "nmc/task/manifest.h"

namespace nmc::eval {

using task::kModelRoles;

// A models directory (task/manifest.h) with the executor settings its
// Table 1 was measured under (the demo runs the agents under them).
struct ShippedModels : task::ModelsManifest {
  agent::ExecutorConfig executor;
  // The question-only baseline's accuracy (percent) on the study's test
  // split (the manifest's baselines.question_only_pct); -1 if not recorded.
  double question_only_pct = -1;
};
// Reads `dir`/manifest.json, checking every field before any model is
// loaded; with `verify`, checks every file's size and checksum (InputError
// naming the file on a mismatch).
ShippedModels LoadShippedModels(const std::string& dir, bool verify = true);

// One agent row of a demo run.
struct DemoAgent {
  std::string label;  // "NMC (BC+A3C)", ...
  std::string agent = "nmc";            // registered agent (agent/registry.h)
  agent::AgentCheckpoints checkpoints;  // the ones it needs
  std::string vqa;  // its own VQA model (empty: the shipped one)
  // How the row was chosen, for the page (the best row: its validation
  // scores, from the manifest's best.selection); empty for the others.
  std::string note;
  // Its Table 1 row in the manifest (means and intervals by "T-k"), to
  // show what to expect beside the page's score; null if the table has none.
  Json expected;
};
// A shipped row by name: "best" (the best row on validation, labelled
// "<row> (best on validation)", with its own VQA model when it has one;
// InputError if the manifest holds none), "nmc" (NMC (BC+A3C)), "pacman"
// (PACMAN (BC+REINFORCE)), "nmc_bc" or "pacman_bc"; InputError naming any
// other name.
DemoAgent ShippedRow(const ShippedModels& m, const std::string& row);
// The shipped rows: the best row on validation when the manifest has one
// (first, labelled "<row> (best on validation)"), NMC (BC+A3C) and PACMAN
// (BC+REINFORCE); with `all`, also NMC (BC), PACMAN (BC) and the oracle
// (expert path + the shipped VQA).
std::vector<DemoAgent> ShippedAgents(const ShippedModels& m, bool all);

struct DemoConfig {
  uint64_t house_seed = 900001;  // far from every preset's houses (1 ...)
  int questions = 6;
  int k = 30;        // spawn: k actions before the end of the expert path
  int threads = 2;
  // A question typed by the user instead of the house's own (nmc ask):
  // matched against the question templates (eqa/typed_question.h) and
  // resolved in the house, with its ground truth and its own expert path
  // and T-k spawns; RunDemo throws InputError naming the reason otherwise.
  std::string question;
  bool progress = false;  // print each stage on stderr
};
// Its fields: questions in [1, 50], k one of 10, 30, 50, threads in [1,
// 256] (RunDemo checks a config against it; `nmc demo`'s flags take the
// same ranges).
const FieldTable<DemoConfig>& DemoConfigFields();

struct DemoRun {
  eqa::Dataset data;                 // one house (test split) and its questions
  std::unique_ptr<env::Worlds> worlds;
  std::vector<EpisodeSpec> specs;    // one per question at T-k
  std::vector<DemoAgent> agents;
  std::vector<std::vector<Trace>> traces;       // [agent][episode]
  std::vector<std::vector<EpisodeMetrics>> metrics;  // [agent][episode]
  std::vector<std::string> skipped;  // house questions the models cannot take, and why
  std::vector<std::string> unknown_words;  // of a typed question
  std::vector<std::string> notes;    // how a typed question was read, what it cannot give
  bool typed_has_truth = false;      // a typed question resolved in the house
  double question_only_pct = -1;     // ShippedModels::question_only_pct
  double seconds = 0;
};

// Generates the house (the models' generator settings, `config.house_seed`),
// builds its questions, keeps those whose words and answer the VQA model
// knows, and runs every agent from the T-k spawns.
std::unique_ptr<DemoRun> RunDemo(const ShippedModels& models, const std::vector<DemoAgent>& agents,
                                 const DemoConfig& config);

// What a run answered, to compare against later runs (the shipped-model
// regression test): {"house_seed", "k", "questions": [...], "agents":
// {label: {"answers": [...], "actions": [...]}}}.
Json DemoRecord(const DemoRun& run, const DemoConfig& config);

// What went wrong in an episode, in words, for the demo page: "stuck"
// (the position did not change over kStuckActions actions or more in a
// row), "hit the action cap" (it never stopped) and "answered away from the
// target" (it stopped outside the target's room). A right answer is not
// flagged stuck, and one given outside the target's room is flagged
// "lucky: right from outside the target's room". Empty for a typed question
// without a target.
inline constexpr int kStuckActions = 20;
std::vector<std::string> EpisodeFlags(const Trace& t, const EpisodeMetrics& m, bool has_target);

// A note for each agent that navigates with the same policy files as one
// before it in `agents` (models ship gives equal checkpoints one file):
// "<label> navigates with the same policies as <other> ...".
std::vector<std::string> SharedNavigationNotes(const std::vector<DemoAgent>& agents);

// Writes `out_dir`/index.html with house.png and, per question and agent,
// episodes/q<i>_<row>/{map,strip}.png: the question, each agent's answer
// against the truth, its path on the map coloured by subgoal and a strip of
// first-person frames with the subgoal on them.
void WriteDemoPage(const DemoRun& run, const DemoConfig& config, const std::string& out_dir);
// The entries WriteDemoPage writes in its directory: index.html, house.png,
// episodes.
std::vector<std::string> DemoPageEntries();

// A number with `digits` decimals (the demo page, the study report).
std::string Fixed(double v, int digits);

}  // namespace nmc::eval

#endif  // NMC_EVAL_DEMO_H_

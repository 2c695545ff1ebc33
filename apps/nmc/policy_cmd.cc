// nmc train bc, nmc eval subpolicies|master|eqa, nmc episode render.
#include <torch/torch.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include "apps/nmc/commands.h"
#include "apps/nmc/common.h"
#include "apps/nmc/dist_flags.h"
#include "nmc/dist/episodes.h"
#include "nmc/core/binary_io.h"
#include "nmc/core/stopwatch.h"
#include "nmc/core/file_io.h"
#include "nmc/eqa/dataset.h"
#include "nmc/eval/demo.h"
#include "nmc/eval/episode_render.h"
#include "nmc/eval/evaluate.h"
#include "nmc/agent/calls.h"
#include "nmc/agent/executor.h"
#include "nmc/agent/models.h"
#include "nmc/agent/registry.h"
#include "nmc/expert/lifting.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/task/table1.h"
#include "nmc/train/bc.h"
#include "nmc/train/dagger.h"
#include "nmc/train/rl.h"
#include "nmc/train/run_record.h"

namespace nmc::app {

namespace {


// Options shared by the evaluation commands.
struct EvalFlags {
  std::string data;
  std::string cnn = "out/cnn.ckpt";
  std::string vqa = "out/vqa.ckpt";
  std::string master = "out/master.ckpt";
  std::string subpolicies = "out/subpolicies.ckpt";
  std::string pacman = "out/pacman.ckpt";
  std::vector<std::string> sets;
  int threads = 2;
  std::string models;  // --models DIR: the shipped checkpoints by role
  std::map<std::string, CLI::Option*> given;  // checkpoint flags, to tell given from default
};

void AddEvalFlags(CLI::App* cmd, EvalFlags* f, bool vqa, bool master, bool sub, bool pacman) {
  AddDataFlag(cmd, &f->data);
  f->given["cnn"] = cmd->add_option("--cnn", f->cnn, "CNN checkpoint")->capture_default_str();
  if (vqa) f->given["vqa"] = cmd->add_option("--vqa", f->vqa, "VQA checkpoint")->capture_default_str();
  if (master)
    f->given["master"] = cmd->add_option("--master", f->master, "master checkpoint")->capture_default_str();
  if (sub)
    f->given["subpolicies"] =
        cmd->add_option("--subpolicies", f->subpolicies, "sub-policies checkpoint")->capture_default_str();
  if (pacman)
    f->given["pacman"] = cmd->add_option("--pacman", f->pacman, "PACMAN checkpoint")->capture_default_str();
  cmd->add_option("--models", f->models,
                  "shipped models directory (nmc models ship): the checkpoints not given by flag "
                  "are its CNN, VQA and fine-tuned (BC+A3C, BC+REINFORCE) policies");
  cmd->add_option("--threads", f->threads, "LibTorch and rendering threads")->capture_default_str()->check(CLI::Range(1, 256));
  cmd->add_option("--set", f->sets, "executor setting, e.g. --set max_actions=100 (nmc settings show ExecutorConfig)")->take_all();
}

// With --models, every checkpoint flag left at its default names the
// shipped file of its role (the fine-tuned policies, as the demo runs).
void ApplyModelsDir(EvalFlags* f) {
  if (f->models.empty()) return;
  const eval::ShippedModels m = eval::LoadShippedModels(f->models);
  const std::pair<const char*, std::pair<const char*, std::string*>> roles[] = {
      {"cnn", {"cnn", &f->cnn}},
      {"vqa", {"vqa", &f->vqa}},
      {"master", {"nmc_rl_master", &f->master}},
      {"subpolicies", {"nmc_rl_subpolicies", &f->subpolicies}},
      {"pacman", {"pacman_rl", &f->pacman}}};
  for (const auto& [flag, role] : roles) {
    auto it = f->given.find(flag);
    if (it != f->given.end() && it->second->count() == 0) *role.second = m.Path(role.first);
  }
}

agent::ExecutorConfig ExecutorFromFlags(const EvalFlags& f) {
  Json j = agent::ExecutorConfigToJson(agent::ExecutorConfig());
  ApplySetOverrides(&j, f.sets);
  return agent::ExecutorConfigFromJson(JsonReader(j, "--set flags"));
}

agent::AgentCheckpoints CheckpointsFromFlags(const EvalFlags& f) {
  agent::AgentCheckpoints c;
  c.master = f.master;
  c.subpolicies = f.subpolicies;
  c.pacman = f.pacman;
  return c;
}

eqa::Split SplitFromFlag(const std::string& name) {
  eqa::Split s;
  if (!eqa::ParseSplit(name, &s)) ThrowInputError("--split", name, "expected train, val or test");
  return s;
}

void PrintTasks(const char* label, const std::vector<agent::TaskSuccess>& s) {
  std::printf("%-8s exit-room %5.1f%% (%d)  find-room %5.1f%% (%d)  find-object %5.1f%% (%d)\n",
              label, s[0].Rate(), s[0].episodes, s[1].Rate(), s[1].episodes, s[2].Rate(),
              s[2].episodes);
}

Json TasksJson(const std::vector<agent::TaskSuccess>& s) {
  Json j;
  for (int t = 0; t < nn::kNumSubTasks; ++t)
    j[expert::TaskName(static_cast<expert::Task>(t))] = {{"success_pct", s[t].Rate()},
                   {"stopped_pct", s[t].episodes ? 100.0 * s[t].stopped / s[t].episodes : 0},
                   {"episodes", s[t].episodes}};
  return j;
}

void RegisterTrainBc(CLI::App* trn) {
  auto* cmd = trn->add_subcommand(
      "bc", "behaviour cloning of the NMC master, the sub-policies or PACMAN on expert paths");
  auto data = std::make_shared<std::string>();
  auto cnn = std::make_shared<std::string>("out/cnn.ckpt");
  auto model = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto preset = std::make_shared<std::string>("cpu");
  AddDataFlag(cmd, data.get());
  AddCnnFlag(cmd, cnn.get());
  cmd->add_option("--model", *model, "master | subpolicies | pacman")->required();
  cmd->add_option("--out", *out, "checkpoint path (default out/<model>.ckpt)");
  cmd->add_option("--preset", *preset, "model sizes: cpu (hidden 256) | paper (hidden 1024)")
      ->capture_default_str();
  const auto tf = AddTrainFlags(
      cmd, "override a setting, e.g. --set epochs=5 policy.hidden=512 (nmc settings show BcConfig)",
      "start over even if a checkpoint exists (default: resume)");
  cmd->callback([=] {
    const train::BcModel m = agent::PolicyKindNames().Parse(*model, "--model", "model");
    Json cj = train::BcConfigToJson(train::BcModelDefaults(m, nn::PolicyPreset(*preset)));
    ApplySetOverrides(&cj, tf->sets);
    const train::BcConfig cfg = train::BcConfigFromJson(JsonReader(cj, "--set flags"));
    if (PrintConfig(tf->print, train::BcConfigToJson(cfg))) return;
    const std::string path = out->empty() ? "out/" + *model + ".ckpt" : *out;
    const dist::DistConfig dc = ResolveDist(tf->dist);
    const auto locks = ClaimOutputsOnRankZero(dc, {{"--data", *data}, {"--cnn", *cnn}}, {{"--out", path}});
    RefuseLostResumeState(path, path + ".last", tf->fresh);
    const bool resuming = !tf->fresh && std::filesystem::exists(path + ".last");
    const bool finished = resuming && std::filesystem::exists(path) &&
                          nn::CheckpointReached(path + ".last", "epoch", cfg.epochs);
    if (resuming)  // a re-run or resume under other settings or data is refused before any feature work
      train::CheckFinishedRun(path + ".last", "train_config", cj,
                              {"epochs", "threads", "checkpoint_every", "policy"},
                              train::RecordInputs(HexChecksum(ReadFile(*data + "/dataset.json")), {{"cnn", *cnn}}),
                              "bc");
    if (KeepFinishedReportOnRanks(dc, path, finished)) return;
    const std::unique_ptr<dist::Group> group = JoinGroup(dc);
    const eqa::Dataset d = eqa::LoadDataset(*data);
    MakeDirs(std::filesystem::path(path).parent_path().string());
    const train::BcReport r =
        train::TrainBc(d, agent::LoadCnn(*cnn), m, cfg, path, !tf->fresh, true, *cnn, group.get());
    if (dc.rank != 0) return;
    const Json report = r.ToJson();
    SaveJsonFile(path + ".json", report);
    std::printf("%s\nwrote %s, %s.json\n", report.dump(2).c_str(), path.c_str(), path.c_str());
  });
}

void RegisterTrainRl(CLI::App* trn) {
  auto* cmd = trn->add_subcommand(
      "rl", "reinforcement fine-tuning: sub-policy or master A2C with GAE, PACMAN REINFORCE");
  auto data = std::make_shared<std::string>();
  auto cnn = std::make_shared<std::string>("out/cnn.ckpt");
  auto model = std::make_shared<std::string>();
  auto task_name = std::make_shared<std::string>();
  auto in = std::make_shared<train::RlInputs>();
  auto out = std::make_shared<std::string>();
  AddDataFlag(cmd, data.get());
  AddCnnFlag(cmd, cnn.get());
  cmd->add_option("--model", *model, "subpolicies | master | pacman")->required();
  cmd->add_option("--task", *task_name, "sub-policies: exit-room | find-room | find-object");
  cmd->add_option("--init", in->init,
                  "start from this checkpoint (BC); sub-policies without it start from scratch");
  cmd->add_option("--subpolicies", in->subpolicies, "master: the sub-policies it runs (RL checkpoint)");
  cmd->add_option("--vqa", in->vqa, "master / PACMAN: the frozen VQA model (answer reward)");
  cmd->add_option("--out", *out, "checkpoint path (default out/rl_<model>[_<task>].ckpt)");
  const auto tf = AddTrainFlags(
      cmd, "override a setting, e.g. --set env_steps=100000 lr=3e-5 (nmc settings show RlConfig)",
      "start over even if a checkpoint exists (default: resume)");
  cmd->callback([=] {
    const train::RlModel m = agent::PolicyKindNames().Parse(*model, "--model", "model");
    Json cj = train::RlConfigToJson(train::RlConfig());
    ApplySetOverrides(&cj, tf->sets);
    train::RlConfig cfg = train::RlConfigFromJson(JsonReader(cj, "--set flags"));
    if (m == train::RlModel::kSubPolicies) {
      const auto t = expert::TaskNames().Find(*task_name);
      if (!t || *t == expert::Task::kAnswer)
        ThrowInputError("--task", "task", "'" + *task_name +
                                              "': give exit-room, find-room or find-object");
      cfg.task = *t;
    } else if (!task_name->empty()) {
      ThrowInputError("--task", "task", "only sub-policies have a task");
    }
    if (PrintConfig(tf->print, train::RlConfigToJson(cfg))) return;
    std::string path = *out;
    if (path.empty())
      path = "out/rl_" + *model + (m == train::RlModel::kSubPolicies ? "_" + *task_name : "") + ".ckpt";
    const dist::DistConfig dc = ResolveDist(tf->dist);
    const std::vector<FileFlag> ins = {{"--data", *data},
                                       {"--cnn", *cnn},
                                       {"--init", in->init},
                                       {"--subpolicies", in->subpolicies},
                                       {"--vqa", in->vqa}};
    const auto locks = ClaimOutputsOnRankZero(dc, ins, {{"--out", path}});
    RefuseLostResumeState(path, path + ".last", tf->fresh);
    const std::unique_ptr<dist::Group> group = JoinGroup(dc);
    const eqa::Dataset d = eqa::LoadDataset(*data);
    MakeDirs(std::filesystem::path(path).parent_path().string());
    train::RlInputs inputs = *in;
    inputs.cnn = *cnn;  // recorded with its checksum
    const train::RlReport r =
        train::TrainRl(d, agent::LoadCnn(*cnn), m, cfg, inputs, path, !tf->fresh, true, group.get());
    if (dc.rank != 0) return;
    if (KeepFinishedReport(path, !r.trained)) return;
    Json report = r.ToJson();
    report["config"] = train::RlConfigToJson(cfg);
    report["evaluations"] = r.history;
    SaveJsonFile(path + ".json", report);
    std::printf("%s\nwrote %s, %s.json, %s.history.json\n", report.dump(2).c_str(), path.c_str(),
                path.c_str(), path.c_str());
  });
}

void RegisterTrainDagger(CLI::App* trn) {
  auto* cmd = trn->add_subcommand(
      "dagger", "DAgger for the sub-policies, the master or PACMAN: roll out, relabel every "
                "decision with the expert, aggregate, retrain (beyond the paper)");
  auto data = std::make_shared<std::string>();
  auto cnn = std::make_shared<std::string>("out/cnn.ckpt");
  auto model = std::make_shared<std::string>("subpolicies");
  auto init = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  auto fresh = std::make_shared<bool>(false);
  AddDataFlag(cmd, data.get());
  AddCnnFlag(cmd, cnn.get());
  auto subpolicies = std::make_shared<std::string>();
  cmd->add_option("--model", *model, "subpolicies | master | pacman")->capture_default_str();
  cmd->add_option("--init", *init, "the behaviour-cloned model to start from")->required();
  cmd->add_option("--subpolicies", *subpolicies, "master: the sub-policies it runs on");
  cmd->add_option("--out", *out, "checkpoint path")->required();
  cmd->add_option("--set", *sets, "override a setting, e.g. --set iterations=4 beta=0.5 bc.lr=1e-3 "
                  "(nmc settings show DaggerConfig)")->take_all();
  cmd->add_flag("--fresh", *fresh, "start over even if a checkpoint exists (default: resume)");
  cmd->callback([=] {
    // Under nmc launch every rank would run the whole DAgger on its own.
    if (dist::DistConfigFromEnv().grouped())
      ThrowInputError("WORLD_SIZE", "train dagger",
                      "runs in one process (it does not join a group): run it without nmc launch");
    const train::BcModel kind = agent::PolicyKindNames().Parse(*model, "--model", "model");
    if (kind == train::BcModel::kMaster && subpolicies->empty())
      ThrowInputError("--subpolicies", "(missing)", "the master's DAgger runs on sub-policies: name them");
    if (kind != train::BcModel::kMaster && !subpolicies->empty())
      ThrowInputError("--subpolicies", *subpolicies, "only the master runs on sub-policies");
    train::DaggerConfig defaults;  // the retraining: BC's per-model defaults (the sizes are init's)
    defaults.bc = train::BcModelDefaults(kind, defaults.bc.policy);
    // The retrained model is the init's, architecture and all: a
    // bc.policy setting would be ignored, so it is refused.
    for (const std::string& s : *sets)
      if (s.rfind("bc.policy.", 0) == 0)
        ThrowInputError("--set", s.substr(0, s.find('=')),
                        "DAgger retrains the --init model as it is: its policy settings come from "
                        "the checkpoint, not from --set");
    Json cj = train::DaggerConfigToJson(defaults);
    ApplySetOverrides(&cj, *sets);
    const train::DaggerConfig cfg = train::DaggerConfigFromJson(JsonReader(cj, "--set flags"));
    std::vector<FileFlag> ins = {{"--data", *data}, {"--cnn", *cnn}, {"--init", *init}};
    if (!subpolicies->empty()) ins.push_back({"--subpolicies", *subpolicies});
    const auto locks = ClaimOutputs(ins, {{"--out", *out}});
    // A finished run keeps its report (it would only resume to find it done).
    RefuseLostResumeState(*out, *out + ".last", *fresh);
    const bool resuming = !*fresh && std::filesystem::exists(*out + ".last");
    const bool finished = resuming && std::filesystem::exists(*out) &&
                          nn::CheckpointReached(*out + ".last", "dagger_iteration", cfg.iterations);
    if (resuming)  // a re-run or resume under other settings or inputs is refused before any work
      train::CheckFinishedRun(*out + ".last", "train_config", train::DaggerResumeKey(cj, kind), {"iterations"},
                              train::DaggerInputs(HexChecksum(ReadFile(*data + "/dataset.json")), *cnn,
                                                  *init, kind, *subpolicies),
                              "dagger");
    if (KeepFinishedReport(*out, finished)) return;
    const eqa::Dataset d = eqa::LoadDataset(*data);
    MakeDirs(std::filesystem::path(*out).parent_path().string());
    const train::DaggerReport r =
        train::TrainDagger(d, agent::LoadCnn(*cnn), cfg, *init, *out, !*fresh, true, *cnn, kind, *subpolicies);
    if (KeepFinishedReport(*out, !r.trained)) return;
    const Json report = r.ToJson();
    SaveJsonFile(*out + ".json", report);
    std::printf("%s\nwrote %s, %s.json\n", report.dump(2).c_str(), out->c_str(), out->c_str());
  });
}

void RegisterEvalSubpolicies(CLI::App* evl) {
  auto* cmd = evl->add_subcommand(
      "subpolicies", "success rate per sub-policy task on validation houses: BC, random, expert");
  auto f = std::make_shared<EvalFlags>();
  auto split = std::make_shared<std::string>("val");
  auto out = std::make_shared<std::string>("out/eval_subpolicies.json");
  auto traces_dir = std::make_shared<std::string>();
  AddEvalFlags(cmd, f.get(), false, false, true, false);
  auto label_flag = std::make_shared<std::string>("bc");
  cmd->add_option("--traces", *traces_dir, "also write traces_<spawns>_<label>.json here");
  cmd->add_option("--label", *label_flag, "name of the policy's row in the report (bc, rl, ...)")
      ->capture_default_str();
  cmd->add_option("--split", *split, "train | val | test")->capture_default_str();
  cmd->add_option("--out", *out, "JSON report")->capture_default_str();
  auto df = std::make_shared<DistFlags>();
  AddDistFlags(cmd, df.get());
  cmd->callback([=] {
    torch::set_num_threads(f->threads);
    const eqa::Split sp = SplitFromFlag(*split);  // before the (slow) load
    // The label names a report entry and a traces file beside the random
    // agent's and the expert's: it must give a file name, and not theirs.
    const std::string slug = eval::RowSlug(*label_flag);
    if (slug.empty() || slug.size() > eval::kMaxRowSlug || slug != *label_flag || slug == "random" ||
        slug == "expert")
      ThrowInputError("--label", *label_flag,
                      "must be a file name of lower-case letters, digits and '_' (at most " +
                          std::to_string(eval::kMaxRowSlug) + "), other than random and expert");
    ApplyModelsDir(f.get());
    const std::vector<FileFlag> inputs = {
        {"--data", f->data}, {"--cnn", f->cnn}, {"--subpolicies", f->subpolicies}};
    const dist::DistConfig dc = ResolveDist(*df);
    std::vector<OutputLock> locks;
    if (dc.rank == 0) {  // in a group rank 0 owns the outputs
      locks = ClaimOutputs(inputs, {{"--out", *out}});
      if (!traces_dir->empty())
        for (OutputLock& l : ClaimOutputDir(inputs, {"--traces", *traces_dir})) locks.push_back(std::move(l));
    }
    const std::unique_ptr<dist::Group> group = JoinGroup(dc);
    const bool main = dc.rank == 0;
    agent::ExecutorConfig ec = ExecutorFromFlags(*f);
    const eqa::Dataset d = eqa::LoadDataset(f->data);
    nn::MultitaskCnn cnn = agent::LoadCnn(f->cnn);
    agent::LoadOptions sub_only;
    sub_only.without_master = true;
    const std::vector<agent::LoadedAgent> agents =
        agent::LoadAgents({"nmc", "random", "oracle"}, CheckpointsFromFlags(*f), sub_only);
    const env::Worlds worlds(d.houses, d.config.agent, cnn->config().image_size);
    agent::FeatureExtractor fx(cnn, f->threads);
    task::TargetCache targets;
    Json report = {{"split", *split},
                   {"subpolicies", nn::CheckpointRecord(f->subpolicies)},
                   {"executor", agent::ExecutorConfigToJson(ec)}};
    for (task::SpawnMode spawns : {task::SpawnMode::kExpert, task::SpawnMode::kSuitableRoom}) {
      const std::vector<agent::EpisodeSpec> specs = agent::SubgoalEpisodes(
          d, sp, worlds, &targets, spawns, expert::Task::kAnswer, ec.seed);
      // "expert-step": the name earlier reports and trace files use.
      const bool expert = spawns == task::SpawnMode::kExpert;
      const std::string mode = expert ? "expert-step" : task::SpawnModeName(spawns);
      if (main) std::printf("spawns: %s\n", mode.c_str());
      for (const agent::LoadedAgent& a : agents) {
        // The expert's path exists only from its own spawns.
        if (!agent::FindAgent(a.name, "agent").free_spawns && !expert) continue;
        const auto t0 = Clock::now();
        const std::vector<task::Trace> traces =
            group ? dist::RunEpisodesSharded(*group, a, specs, &fx, ec, true)
                  : agent::RunEpisodes(a, specs, nullptr, &fx, ec, true);
        if (!main) continue;
        const auto s = agent::ScoreSubgoals(d, specs, traces);
        const std::string label = a.name == "nmc" ? *label_flag
                                  : a.name == "oracle" ? "expert" : a.name;
        PrintTasks(label.c_str(), s);
        Json& slot = expert ? report[label] : report[mode][label];
        slot = TasksJson(s);
        slot["seconds"] = SecondsSince(t0);
        if (!traces_dir->empty()) {
          MakeDirs(*traces_dir);
          task::SaveTraces(*traces_dir + "/traces_" + mode + "_" + label + ".json", traces,
                           d.checksum);
        }
      }
    }
    if (!main) return;
    SaveJsonFile(*out, report);
    std::printf("wrote %s\n", out->c_str());
  });
}

void RegisterEvalMaster(CLI::App* evl) {
  auto* cmd = evl->add_subcommand(
      "master", "IoU of the master's subgoal sequences against the expert's (teacher-forced)");
  auto f = std::make_shared<EvalFlags>();
  auto split = std::make_shared<std::string>("val");
  AddEvalFlags(cmd, f.get(), false, true, false, false);
  auto json = std::make_shared<std::string>();
  cmd->add_option("--split", *split, "train | val | test")->capture_default_str();
  cmd->add_option("--json", *json,
                  "report (default: <master>.eval.json beside the master; with --models, "
                  "out/<master file>.eval.json, never inside the models directory)");
  cmd->callback([=] {
    torch::set_num_threads(f->threads);
    const eqa::Split sp = SplitFromFlag(*split);  // before the (slow) load
    const bool from_models = !f->models.empty() && f->given.at("master")->count() == 0;
    ApplyModelsDir(f.get());
    const std::string report_path =
        !json->empty() ? *json
        : from_models  ? "out/" + std::filesystem::path(f->master).filename().string() + ".eval.json"
                       : f->master + ".eval.json";
    std::vector<FileFlag> inputs = {{"--data", f->data}, {"--cnn", f->cnn}, {"--master", f->master}};
    if (!f->models.empty()) inputs.push_back({"--models", f->models});
    if (!f->models.empty() &&
        std::filesystem::weakly_canonical(std::filesystem::absolute(report_path)).parent_path() ==
            std::filesystem::weakly_canonical(std::filesystem::absolute(f->models)))
      ThrowInputError("--json", report_path, "is inside the models directory --models " + f->models);
    const auto locks = ClaimOutputs(inputs, {{"--json", report_path}});
    const eqa::Dataset d = eqa::LoadDataset(f->data);
    nn::MultitaskCnn cnn = agent::LoadCnn(f->cnn);
    agent::PolicyBundle policies;
    agent::LoadPolicy(f->master, agent::PolicyKind::kMaster, &policies);
    const env::Worlds worlds(d.houses, d.config.agent, cnn->config().image_size);
    agent::FeatureExtractor fx(cnn, f->threads);
    const eval::MasterScores m = eval::EvaluateMaster(d, sp, policies, &fx, worlds);
    const eval::FreeMasterScores fm = eval::EvaluateFreeMaster(d, sp, policies, &fx, worlds);
    // "iou": teacher-forced along the expert's trajectory, multiset (the
    // paper's ~48%); "free_running": the master's own subgoals, each run
    // by an expert, from the path's start.
    const Json j = {{"split", *split}, {"iou", m.iou}, {"accuracy", m.accuracy},
                    {"questions", m.questions},
                    {"free_running", {{"ordered_iou", fm.ordered_iou},
                                      {"multiset_iou", fm.multiset_iou},
                                      {"questions", fm.questions}}}};
    std::printf("%s\n", j.dump(2).c_str());
    MakeDirs(std::filesystem::path(report_path).parent_path().string());
    SaveJsonFile(report_path, j);
  });
}

void RegisterEvalEqa(CLI::App* evl) {
  auto* cmd = evl->add_subcommand(
      "eqa", "full EQA on test from the T-10/30/50 spawns: navigation and answering (Table 1)");
  auto f = std::make_shared<EvalFlags>();
  auto models = std::make_shared<std::vector<std::string>>();
  auto split = std::make_shared<std::string>("test");
  auto out = std::make_shared<std::string>("out/eval");
  AddEvalFlags(cmd, f.get(), true, true, true, true);
  cmd->add_option("--model", *models, "nmc | pacman | random | oracle (repeatable)")
      ->required()
      ->take_all();
  auto label = std::make_shared<std::string>();
  cmd->add_option("--split", *split, "train | val | test")->capture_default_str();
  cmd->add_option("--label", *label,
                  "row name in table1.json (one --model only), e.g. \"NMC (BC+A3C)\"; "
                  "default: the model's name");
  cmd->add_option("--out", *out,
                  "directory: table1.json (rows merged across runs), traces_<row>.json")
      ->capture_default_str();
  auto df = std::make_shared<DistFlags>();
  AddDistFlags(cmd, df.get());
  cmd->callback([=] {
    torch::set_num_threads(f->threads);
    const eqa::Split sp = SplitFromFlag(*split);  // before the (slow) load
    for (const std::string& m : *models) agent::FindAgent(m, "--model");
    if (!label->empty() && models->size() != 1)
      ThrowInputError("--label", "label", "names one row: give exactly one --model with it");
    if (out->empty()) ThrowInputError("--out", "", "is empty: name the table's directory");
    ApplyModelsDir(f.get());
    agent::ExecutorConfig ec = ExecutorFromFlags(*f);
    const dist::DistConfig dc = ResolveDist(*df);
    const auto locks = dc.rank == 0 ? ClaimOutputDir({{"--data", f->data}}, {"--out", *out})
                                    : std::vector<OutputLock>{};
    const std::unique_ptr<dist::Group> group = JoinGroup(dc);
    const eqa::Dataset d = eqa::LoadDataset(f->data);
    ec.expert_planner = d.config.planner;
    // The table this run adds to is read and checked before any episode.
    const std::string table_path = *out + "/table1.json";
    Json table = task::LoadTableToMerge(table_path, d.checksum, *split);
    {
      std::vector<std::string> names;
      for (const std::string& m : *models) names.push_back(label->empty() ? m : *label);
      eval::CheckRowLabels(table, names, table_path, label->empty() ? "--model" : "--label");
    }
    nn::MultitaskCnn cnn = agent::LoadCnn(f->cnn);
    const agent::DatasetWords words = agent::WordsOf(d, f->data + "/dataset.json", &sp);
    agent::VqaBundle vqa = agent::LoadVqa(f->vqa, words);
    agent::LoadOptions load;
    load.without_subpolicies = ec.ideal_subpolicies;
    load.words = words;
    const std::vector<agent::LoadedAgent> agents =
        agent::LoadAgents(*models, CheckpointsFromFlags(*f), load);
    const env::Worlds worlds(d.houses, d.config.agent, cnn->config().image_size);
    agent::FeatureExtractor fx(cnn, f->threads);
    const std::vector<agent::EpisodeSpec> specs = agent::EqaEpisodes(d, sp, worlds);
    table["split"] = *split;
    table["executor"] = agent::ExecutorConfigToJson(ec);
    std::map<std::string, std::map<int, task::MetricMeans>> rows;
    for (const agent::LoadedAgent& a : agents) {
      const auto t0 = Clock::now();
      std::vector<task::Trace> traces =
          group ? dist::RunEpisodesSharded(*group, a, specs, &fx, ec, true) : agent::RunEpisodes(a, specs, &vqa, &fx, ec, true);
      if (group && !group->main()) continue;  // rank 0 answers, scores and writes
      if (group) agent::AnswerEpisodes(specs, vqa, &fx, ec.top_answers, &traces);
      const std::string name = label->empty() ? a.name : *label;
      const eval::Table1RowSource source{f->data, *split, f->cnn, f->vqa, CheckpointsFromFlags(*f), SecondsSince(t0)};
      table["rows"][name] = eval::MakeTable1Row(d, specs, traces, a.name, ec, source, &rows[name]);
      task::SaveTraces(*out + "/traces_" + eval::RowSlug(name) + ".json", traces, d.checksum);
      std::fprintf(stderr, "%s: %zu episodes in %.1f s\n", name.c_str(), specs.size(), source.seconds);
    }
    if (group && !group->main()) return;
    task::SaveTable1(table_path, table);
    // Every row of the table, this run's and earlier runs'.
    for (auto it = table["rows"].begin(); it != table["rows"].end(); ++it)
      if (!rows.count(it.key()))
        rows[it.key()] = task::MetricRowFromJson(JsonReader(it.value(), table_path, it.key()));
    std::printf("%s", eval::FormatTable(rows).c_str());
    // On stderr: the table printed above is what a caller keeps (table1.txt).
    std::fprintf(stderr, "wrote %s and traces_<model>.json there\n", table_path.c_str());
  });
}

void RegisterEvalCompare(CLI::App* evl) {
  auto* cmd = evl->add_subcommand(
      "compare", "paired bootstrap of two Table 1 rows on the same questions and spawns (a - b)");
  auto table = std::make_shared<std::string>("out/eval/table1.json");
  auto a = std::make_shared<std::string>();
  auto b = std::make_shared<std::string>();
  auto json = std::make_shared<std::string>();
  cmd->add_option("--table", *table, "table1.json (nmc eval eqa writes it)")->capture_default_str();
  cmd->add_option("--a", *a, "row label, e.g. \"NMC (BC+A3C)\"")->required();
  cmd->add_option("--b", *b, "row label, e.g. \"PACMAN (BC+REINFORCE)\"")->required();
  cmd->add_option("--json", *json, "also write the comparison here");
  cmd->callback([=] {
    const auto locks = ClaimOutputs({{"--table", *table}}, {{"--json", *json}});
    const Json t = task::LoadTable1(*table);
    const JsonReader rows = JsonReader(t, *table).Field("rows");
    for (const std::string* l : {a.get(), b.get()})
      if (!rows.Has(*l)) ThrowInputError(*table, "rows", "has no row '" + *l + "'");
    Json cmp = task::PairedComparison(rows.Field(*a), rows.Field(*b));
    std::printf("%s - %s (paired bootstrap, 95%%, 10,000 resamples over questions)\n",
                a->c_str(), b->c_str());
    for (auto it = cmp.begin(); it != cmp.end(); ++it) {
      const Json& c = it.value();
      std::printf("%s (%d pairs):", it.key().c_str(), c["pairs"].get<int>());
      for (const char* m : {"dT", "d_delta", "accuracy"})
        std::printf("  %s %+.2f [%+.2f, %+.2f] p(<=0) %.3f", m, c[m]["mean"].get<double>(),
                    c[m]["lo"].get<double>(), c[m]["hi"].get<double>(),
                    c[m]["p_not_above"].get<double>());
      std::printf("\n");
    }
    cmp = {{"a", *a}, {"b", *b}, {"table", *table}, {"columns", cmp}};
    if (!json->empty()) SaveJsonFile(*json, cmp);
  });
}

void RegisterEpisodeRender(CLI::App* app) {
  CLI::App* ep = app->add_subcommand("episode", "look at saved episodes");
  ep->require_subcommand(1);
  auto* cmd = ep->add_subcommand(
      "render", "draw a saved episode: map coloured by subgoal, annotated frames, contact sheet");
  auto traces = std::make_shared<std::string>();
  auto data = std::make_shared<std::string>();
  auto index = std::make_shared<int>(0);
  auto question = std::make_shared<int>(-1);
  auto k = std::make_shared<int>(-1);
  auto out = std::make_shared<std::string>("out/episode");
  auto size = std::make_shared<int>(128);
  cmd->add_option("--traces", *traces, "traces file (nmc eval eqa writes them)")->required();
  cmd->add_option("--data", *data, "dataset directory (for the house)")->required();
  cmd->add_option("--index", *index, "which trace of the file")->capture_default_str()->check(CLI::NonNegativeNumber);
  CLI::Option* question_flag = cmd->add_option("--question", *question, "pick by question id instead (with --k)")
                                   ->check(CLI::NonNegativeNumber);
  cmd->add_option("--k", *k, "with --question: the T-k spawn (10, 30, 50)")->check(CLI::IsMember({10, 30, 50}));
  cmd->add_option("--frame-size", *size, "first-person frame side in pixels")->capture_default_str()->check(CLI::Range(8, 1024));
  cmd->add_option("--out", *out, "output directory")->capture_default_str();
  cmd->callback([=] {
    const auto locks = ClaimOutputDir({{"--traces", *traces}, {"--data", *data}}, {"--out", *out});
    StagingDir staged(*out, {"map.png", "sheet.png", "frames"}, "--out");  // whole or not at all
    std::string recorded;
    const std::vector<task::Trace> all = task::LoadTraces(*traces, &recorded);
    const task::Trace* t = nullptr;
    if (question_flag->count() > 0) {
      for (const task::Trace& c : all)
        if (c.question_id == *question && (*k < 0 || c.k == *k)) t = &c;
      if (!t) ThrowInputError(*traces, "question", "no trace of question " + std::to_string(*question));
    } else {
      if (*index < 0 || *index >= static_cast<int>(all.size()))
        ThrowInputError(*traces, "index", "out of range (" + std::to_string(all.size()) + " traces)");
      t = &all[*index];
    }
    const eqa::Dataset d = eqa::LoadDataset(*data);
    const eqa::QuestionRecord& r = eval::QuestionOfTrace(d, recorded, *t, *traces);
    eval::EpisodeRenderOptions o;
    o.frame_size = *size;
    o.markers.push_back({r.target.pose.x, r.target.pose.z});
    eval::RenderEpisode(*t, d.HouseOf(r.question), d.config.agent, staged.path(), o);
    staged.Commit();
    std::printf("%s\nQ: %s\nA: %s (truth %s)\nwrote %s/map.png, %s/sheet.png, %s/frames/\n",
                t->agent.c_str(), t->question.c_str(), t->answer.c_str(), t->truth.c_str(),
                out->c_str(), out->c_str(), out->c_str());
  });
}

}  // namespace

void RegisterPolicyCommands(CLI::App* app) {
  CLI::App* trn = app->get_subcommand("train");
  CLI::App* evl = app->get_subcommand("eval");
  RegisterTrainBc(trn);
  RegisterTrainRl(trn);
  RegisterTrainDagger(trn);
  RegisterEvalSubpolicies(evl);
  RegisterEvalMaster(evl);
  RegisterEvalEqa(evl);
  RegisterEvalCompare(evl);
  RegisterEpisodeRender(app);
}

}  // namespace nmc::app

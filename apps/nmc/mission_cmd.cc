// nmc demo (the mission with the shipped models), nmc ask, nmc models ship.
#include <torch/torch.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <memory>
#include <set>

#include "apps/nmc/commands.h"
#include "apps/nmc/common.h"
#include "nmc/core/binary_io.h"
#include "nmc/core/file_io.h"
#include "nmc/eqa/dataset.h"
#include "nmc/eval/demo.h"
#include "nmc/task/table1.h"
#include "nmc/eval/report.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/agent/features.h"
#include "nmc/agent/models.h"

namespace nmc::app {

namespace {

namespace fs = std::filesystem;

struct MissionFlags {
  std::string models;  // empty: ResolveModelsDir finds them
  uint64_t house_seed = eval::DemoConfig{}.house_seed;
  int questions = eval::DemoConfig{}.questions;
  int k = 30;
  int threads = 2;
};

void AddMissionFlags(CLI::App* cmd, MissionFlags* f) {
  cmd->add_option("--models", f->models,
                  "shipped models directory (manifest.json); default: ./models, the installed "
                  "share/nmc/models, or the source tree's models/");
  AddSeedOption(cmd, "--house-seed", &f->house_seed, "generator seed of the house");
  cmd->add_option("--k", f->k, "spawn: k expert actions before the target (10, 30, 50)")
      ->capture_default_str()
      ->check(CLI::IsMember({10, 30, 50}));
  cmd->add_option("--threads", f->threads, "CPU threads")
      ->capture_default_str()
      ->check(TableRange(eval::DemoConfigFields(), "threads"));
}

eval::DemoConfig ConfigOf(const MissionFlags& f) {
  eval::DemoConfig c;
  c.house_seed = f.house_seed;
  c.questions = f.questions;
  c.k = f.k;
  c.threads = f.threads;
  return c;
}

void PrintRun(const eval::DemoRun& run) {
  for (size_t i = 0; i < run.specs.size(); ++i) {
    const eqa::Question& q = run.specs[i].record->question;
    std::printf("Q%zu: %s  (truth: %s)\n", i + 1, q.text.c_str(),
                q.answer.empty() ? "unknown" : q.answer.c_str());
    for (size_t a = 0; a < run.agents.size(); ++a) {
      const task::Trace& t = run.traces[a][i];
      if (q.answer.empty())  // a typed question: no target to measure against
        std::printf("    %-24s %-14s %3zu actions\n", run.agents[a].label.c_str(),
                    t.answer.c_str(), t.actions.size());
      else
        std::printf("    %-24s %-14s %s  %3zu actions, dT %.2f m\n", run.agents[a].label.c_str(),
                    t.answer.c_str(), t.answer == q.answer ? "right" : "wrong", t.actions.size(),
                    run.metrics[a][i].dT);
    }
  }
}

// Parses "x,z,h; x,z,h; ..." into poses.
std::vector<sim::Pose> ParsePoses(const std::string& text, int num_headings) {
  std::vector<sim::Pose> out;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find(';', start);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(start, end - start);
    start = end + 1;
    if (item.find_first_not_of(" ") == std::string::npos) continue;
    double x, z;
    int h;
    if (std::sscanf(item.c_str(), " %lf , %lf , %d", &x, &z, &h) != 3 || h < 0 || h >= num_headings)
      ThrowInputError("--poses", item, "expected 'x,z,heading' with heading 0.." +
                                           std::to_string(num_headings - 1));
    out.push_back({x, z, h});
  }
  if (out.empty()) ThrowInputError("--poses", "", "no poses given");
  return out;
}

// The VQA model alone on a dataset's expert path or given poses (the old
// nmc ask).
struct VqaAskFlags {
  std::string data, cnn = "out/cnn.ckpt", vqa = "out/vqa.ckpt", house, poses;
  int question_id = -1, top = 5;
};

void RunVqaAsk(const VqaAskFlags& f, std::string text) {
  const eqa::Dataset d = eqa::LoadDataset(f.data);
  torch::set_num_threads(2);
  nn::MultitaskCnn c = agent::LoadCnn(f.cnn);
  agent::VqaBundle b = agent::LoadVqa(f.vqa, agent::WordsOf(d, f.data + "/dataset.json"));
  const int frames = b.model->config().frames;
  std::vector<sim::Pose> seq;
  std::string house_name = f.house;
  if (f.question_id >= 0) {
    if (f.question_id >= static_cast<int>(d.questions.size()))
      ThrowInputError("--question-id", "", "no such question");
    const eqa::QuestionRecord& r = d.questions[f.question_id];
    house_name = r.question.house;
    seq = r.path.poses;
    if (text.empty()) text = r.question.text;
    std::printf("question %d: %s (true answer: %s)\n", f.question_id, r.question.text.c_str(),
                r.question.answer.c_str());
  } else {
    if (house_name.empty() || f.poses.empty())
      ThrowInputError("nmc ask --data", "", "give --question-id, or --house and --poses");
    seq = ParsePoses(f.poses, d.config.agent.num_headings);
  }
  if (text.empty()) ThrowInputError("--question", "", "no question given");
  const sim::House* h = nullptr;
  for (const sim::House& x : d.houses)
    if (x.name == house_name) h = &x;
  if (!h) ThrowInputError("--house", house_name, "no such house in the dataset");
  sim::AgentConfig agent = d.config.agent;
  agent.image_size = c->config().image_size;
  env::HouseWorld world(*h, agent);
  for (const sim::Pose& p : seq)
    if (!world.nav().IsFree(p.x, p.z))
      ThrowInputError("--poses", std::to_string(p.x) + "," + std::to_string(p.z),
                      "pose is inside a wall or an object, or outside the house");
  std::vector<agent::PoseQuery> q;
  for (int k = 0; k < frames; ++k)
    q.push_back({&world, seq[std::max<int>(0, static_cast<int>(seq.size()) - frames + k)]});
  agent::FeatureExtractor fx(c);
  const torch::Tensor feats = fx.Features(q).unsqueeze(0);
  torch::Tensor tokens, lengths;
  std::vector<std::string> unknown;
  agent::EncodeQuestion(b.vocab, text, &tokens, &lengths, &unknown);
  for (const std::string& u : unknown)
    std::fprintf(stderr, "warning: '%s' is not in the vocabulary; read as <UNK>\n", u.c_str());
  torch::NoGradGuard ng;
  const nn::VqaOutputs o = b.model->Forward(feats, tokens, lengths);
  const torch::Tensor p = torch::softmax(o.logits[0], 0);
  const auto [vals, idx] = p.topk(std::min<int64_t>(f.top, p.size(0)));
  std::printf("%s\n", text.c_str());
  for (int64_t i = 0; i < vals.size(0); ++i)
    std::printf("  %-16s %5.1f%%\n", b.answers.Answer(static_cast<int>(idx[i].item<int64_t>())).c_str(),
                100 * vals[i].item<double>());
  std::printf("attention over the last %d frames:", frames);
  for (int k = 0; k < frames; ++k) std::printf(" %.2f", o.attention[0][k].item<double>());
  std::printf("\n");
}

// Study outputs (scripts/pipeline.sh) by shipped role.
const std::pair<const char*, const char*> kStudyFiles[] = {
    {"cnn", "cnn.ckpt"},
    {"vqa", "vqa.ckpt"},
    {"nmc_bc_master", "master.ckpt"},
    {"nmc_bc_subpolicies", "subpolicies.ckpt"},
    {"nmc_rl_master", "rl/master.ckpt"},
    {"nmc_rl_subpolicies", "rl/sub_find-object_bc_s1.ckpt"},
    {"pacman_bc", "pacman.ckpt"},
    {"pacman_rl", "rl/pacman.ckpt"},
};


void RegisterDemo(CLI::App* app) {
  auto* cmd = app->add_subcommand(
      "demo",
      "the main job: a house the models never saw, EQA questions, NMC and PACMAN with the "
      "shipped models from T-30 spawns, and out/demo/index.html");
  auto f = std::make_shared<MissionFlags>();
  auto out = std::make_shared<std::string>("out/demo");
  auto all = std::make_shared<bool>(false);
  AddMissionFlags(cmd, f.get());
  cmd->add_option("--questions", f->questions, "questions to ask")
      ->capture_default_str()
      ->check(TableRange(eval::DemoConfigFields(), "questions"));
  cmd->add_option("--out", *out, "output directory (index.html)")->capture_default_str();
  cmd->add_flag("--all-agents", *all, "also NMC (BC), PACMAN (BC) and the oracle");
  cmd->callback([=] {
    const std::string models = ResolveModelsDir(f->models, "--models");
    const auto locks = ClaimOutputDir({{"--models", models}}, {"--out", *out});
    StagingDir page(*out, eval::DemoPageEntries(), "--out");  // checked before the agents run
    const eval::ShippedModels m = eval::LoadShippedModels(models);
    const eval::DemoConfig c = ConfigOf(*f);
    const auto run = eval::RunDemo(m, eval::ShippedAgents(m, *all), c);
    PrintRun(*run);
    eval::WriteDemoPage(*run, c, page.path());
    page.Commit();
    std::printf("agents ran in %.1f s; wrote %s/index.html\n", run->seconds, out->c_str());
  });
}

void RegisterAsk(CLI::App* app) {
  auto* cmd = app->add_subcommand(
      "ask",
      "ask a question: the shipped agents navigate a generated house from a spawn and answer "
      "(or, with --data, the VQA model alone on an expert path or given poses)");
  auto f = std::make_shared<MissionFlags>();
  auto v = std::make_shared<VqaAskFlags>();
  auto question = std::make_shared<std::string>();
  auto agent = std::make_shared<std::string>("both");
  auto out = std::make_shared<std::string>();
  CLI::Option* positional = cmd->add_option("question", *question, "the question, e.g. \"what color is the sofa?\"");
  cmd->add_option("--question", *question, "the same as the positional argument")->excludes(positional);
  AddMissionFlags(cmd, f.get());
  CLI::Option* agent_flag = cmd->add_option("--agent", *agent, "nmc | pacman | both")
                                ->capture_default_str()
                                ->check(CLI::IsMember({"nmc", "pacman", "both"}));
  CLI::Option* out_flag = cmd->add_option("--out", *out, "also write a page (index.html) here");
  // The two modes' flags exclude each other: a flag of the other mode would
  // be ignored silently.
  CLI::Option* data = cmd->add_option("--data", v->data, "dataset directory: ask the VQA model alone (no agent)");
  for (const char* agent_only : {"--models", "--house-seed", "--k"}) data->excludes(cmd->get_option(agent_only));
  data->excludes(agent_flag)->excludes(out_flag);
  cmd->add_option("--cnn", v->cnn, "with --data: CNN checkpoint")->capture_default_str()->needs(data);
  cmd->add_option("--vqa", v->vqa, "with --data: VQA checkpoint")->capture_default_str()->needs(data);
  CLI::Option* question_id =
      cmd->add_option("--question-id", v->question_id, "with --data: this question's house and expert path")
          ->check(CLI::NonNegativeNumber)
          ->needs(data);
  CLI::Option* poses = cmd->add_option("--poses", v->poses, "with --data: 'x,z,heading; ...' (the last 5 frames are used)")
                           ->needs(data)
                           ->excludes(question_id);
  cmd->add_option("--house", v->house, "with --data: house name (with --poses)")->needs(poses);
  cmd->add_option("--top", v->top, "with --data: answers to print")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000))
      ->needs(data);
  cmd->callback([=] {
    if (!v->data.empty()) return RunVqaAsk(*v, *question);
    if (question->empty()) ThrowInputError("nmc ask", "question", "give the question to ask");
    const std::string models = ResolveModelsDir(f->models, "--models");
    std::vector<OutputLock> locks;
    std::unique_ptr<StagingDir> page;  // checked before the agents run
    if (!out->empty()) {
      locks = ClaimOutputDir({{"--models", models}}, {"--out", *out});
      page = std::make_unique<StagingDir>(*out, eval::DemoPageEntries(), "--out");
    }
    const eval::ShippedModels m = eval::LoadShippedModels(models);
    eval::DemoConfig c = ConfigOf(*f);
    c.question = *question;
    c.progress = true;
    std::vector<eval::DemoAgent> agents;
    for (const eval::DemoAgent& a : eval::ShippedAgents(m, false))
      if (*agent == "both" || (*agent == "nmc") == (a.agent == "nmc"))
        agents.push_back(a);
    const auto run = eval::RunDemo(m, agents, c);
    for (const std::string& w : run->unknown_words)
      std::fprintf(stderr, "warning: '%s' is not in the models' vocabulary; read as <UNK>\n",
                   w.c_str());
    for (const std::string& n : run->notes) std::fprintf(stderr, "note: %s\n", n.c_str());
    PrintRun(*run);
    if (page) {
      eval::WriteDemoPage(*run, c, page->path());
      page->Commit();
      std::printf("wrote %s/index.html\n", out->c_str());
    }
  });
}

void RegisterReport(CLI::App* app) {
  auto* cmd = app->add_subcommand(
      "report", "one static HTML page over a study (scripts/pipeline.sh output): dataset, Table 1 "
                "with intervals beside the paper's, Fig. 3, sub-policies, VQA, timings, gallery");
  auto study = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("out/report");
  auto opts = std::make_shared<eval::ReportOptions>();
  cmd->add_option("study", *study, "study directory")->required();
  cmd->add_option("--out", *out, "output directory (index.html)")->capture_default_str();
  cmd->add_option("--title", opts->title, "page title")->capture_default_str();
  cmd->add_option("--gallery", opts->gallery_per_kind, "successes and failures per agent")
      ->capture_default_str()
      ->check(CLI::Range(0, 50));
  cmd->callback([=] {
    const auto locks = ClaimOutputDir({{"study", *study}}, {"--out", *out});
    StagingDir page(*out, eval::ReportPageEntries(), "--out");  // whole or not at all
    const int images = eval::WriteStudyReport(*study, page.path(), *opts);
    page.Commit();
    std::printf("wrote %s/index.html (%d images)\n", out->c_str(), images);
  });
}

// The best row's --best-file ROLE=FILE flags as ("best_<role>", FILE):
// each role the agent needs (task::BestPolicyRoles) once, and vqa at most
// once. Throws InputError naming the flag otherwise.
std::vector<std::pair<std::string, std::string>> BestRowFiles(const std::string& agent,
                                                              const std::vector<std::string>& flags) {
  const std::vector<std::string> needed = task::BestPolicyRoles(agent);
  if (needed.empty()) ThrowInputError("--best-agent", "", "'" + agent + "': give nmc or pacman");
  std::string needed_names;  // "master, subpolicies"
  for (const std::string& n : needed) needed_names += (needed_names.empty() ? "" : ", ") + n;
  std::vector<std::pair<std::string, std::string>> files;
  std::set<std::string> given;
  for (const std::string& bf : flags) {
    const size_t eq = bf.find('=');
    const std::string role = bf.substr(0, eq);
    if (eq == std::string::npos || eq + 1 == bf.size())
      ThrowInputError("--best-file", "", "'" + bf + "': give ROLE=FILE");
    if (role != "vqa" && std::find(needed.begin(), needed.end(), role) == needed.end())
      ThrowInputError("--best-file", "", "'" + role + "' is not a model of a " + agent +
                                             " row (give " + needed_names + " or vqa)");
    if (!given.insert(role).second) ThrowInputError("--best-file", "", "'" + role + "' given twice");
    files.emplace_back("best_" + role, bf.substr(eq + 1));  // absolute, or inside --study
  }
  for (const std::string& role : needed)
    if (!given.count(role)) ThrowInputError("--best-file", "", "the best row's " + role + " is missing");
  return files;
}

// The question vocabulary of a study's checkpoints: every question reader
// (VQA, master, PACMAN) must share one.
class QuestionVocabulary {
 public:
  void Check(const nn::Checkpoint& header, const std::string& src) {
    if (header.kind == "cnn" || header.kind == "subpolicies" || !header.config.contains("vocab")) return;
    if (words_.is_null()) {
      words_ = header.config["vocab"];
      from_ = src;
    } else if (header.config["vocab"] != words_) {
      ThrowInputError(src, "vocab",
                      "reads another question vocabulary than " + from_ +
                          ": the study's checkpoints come from different datasets");
    }
  }

 private:
  Json words_;
  std::string from_;
};

void RegisterModelsShip(CLI::App* app) {
  CLI::App* models = app->add_subcommand("models", "ship trained models");
  models->require_subcommand(1);
  auto* cmd = models->add_subcommand(
      "ship", "copy a study's models without optimizer state, with manifest.json (checksums, "
              "dataset config, code version, Table 1, regression answers)");
  auto study = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("models");
  auto code = std::make_shared<std::string>("unknown");
  auto f = std::make_shared<MissionFlags>();
  cmd->add_option("--study", *study, "a scripts/pipeline.sh output directory")->required();
  cmd->add_option("--out", *out, "models directory")->capture_default_str();
  cmd->add_option("--code", *code, "code version that trained them (git commit)")->capture_default_str();
  AddSeedOption(cmd, "--house-seed", &f->house_seed, "regression house");
  cmd->add_option("--questions", f->questions, "regression questions")
      ->capture_default_str()
      ->check(TableRange(eval::DemoConfigFields(), "questions"));
  cmd->add_option("--threads", f->threads, "CPU threads")
      ->capture_default_str()
      ->check(TableRange(eval::DemoConfigFields(), "threads"));
  auto best = std::make_shared<std::string>();
  auto best_agent = std::make_shared<std::string>();
  auto best_files = std::make_shared<std::vector<std::string>>();
  auto best_selection = std::make_shared<std::string>();
  auto table = std::make_shared<std::string>();
  cmd->add_option("--table", *table,
                  "the Table 1 to ship a summary of (default: STUDY/eval/table1.json; "
                  "scripts/beyond.sh's holds the best row)");
  cmd->add_option("--best", *best,
                  "also ship this row as the best on validation (its Table 1 label); the demo "
                  "shows it first");
  cmd->add_option("--best-agent", *best_agent, "the best row's agent: nmc | pacman");
  cmd->add_option("--best-file", *best_files,
                  "ROLE=FILE (FILE absolute or inside --study) for each of the best row's models: master and "
                  "subpolicies (nmc) or pacman, and vqa when it answers with its own")
      ->take_all();
  cmd->add_option("--best-selection", *best_selection,
                  "a JSON file recording how the best row was chosen (its validation scores)");
  cmd->callback([=] {
    std::vector<std::pair<std::string, std::string>> files;  // role, file in the study
    for (const auto& [role, file] : kStudyFiles) files.emplace_back(role, file);
    Json selection;  // how the best row was chosen, read before anything is written
    if (best->empty()) {
      if (!best_agent->empty() || !best_files->empty() || !best_selection->empty())
        ThrowInputError("--best", "", "--best-agent, --best-file and --best-selection need --best");
    } else {
      for (auto& rf : BestRowFiles(*best_agent, *best_files)) files.push_back(rf);
      if (!best_selection->empty()) selection = LoadJsonFile(*best_selection);
    }
    auto in_study = [&](const std::string& file) {  // a study file: absolute, or inside --study
      return fs::path(file).is_absolute() ? file : *study + "/" + file;
    };
    std::vector<FileFlag> inputs = {{"--study", *study}};
    for (size_t i = std::size(kStudyFiles); i < files.size(); ++i)
      inputs.push_back({"--best-file", in_study(files[i].second)});
    if (!best_selection->empty()) inputs.push_back({"--best-selection", *best_selection});
    inputs.push_back({"--table", *table});
    const auto locks = ClaimOutputDir(inputs, {"--out", *out});
    // Every input is read and checked before anything is written; the
    // new directory is built beside the old one and swapped in at the end.
    // Every best-row file is owned, shipped or not: a ship without --best
    // drops an earlier ship's best_*.ckpt rather than refusing the folder.
    std::vector<std::string> owned = {"manifest.json"};
    for (const auto& [role, file] : kStudyFiles) owned.push_back(std::string(role) + ".ckpt");
    for (const char* role : task::kBestRoles) owned.push_back(std::string(role) + ".ckpt");
    StagingDir staged(*out, owned, "--out");
    const std::string dataset_json = *study + "/data/dataset.json";
    task::ModelsManifestWriter manifest(*code, *study, ReadFile(dataset_json), LoadJsonFile(dataset_json),
                                        dataset_json);
    std::vector<std::pair<std::string, std::string>> to_write;  // name, bytes
    QuestionVocabulary words;  // every question reader must share one
    for (const auto& [role, file] : files) {
      const std::string src = in_study(file);
      const std::string original = ReadFile(src);
      const std::string bytes = nn::StripOptimizer(original, src);
      const nn::Checkpoint header = nn::ParseCheckpointHeader(bytes, src);
      words.Check(header, src);
      const std::string name = manifest.AddModel(role, header.kind, file, original, bytes);
      if (!name.empty()) to_write.emplace_back(name, bytes);
    }
    // Table 1 means and intervals (not the per-episode values).
    const std::string table_path = table->empty() ? *study + "/eval/table1.json" : *table;
    if (!table->empty() && !fs::exists(table_path)) ThrowInputError("--table", "", table_path + " not found");
    if (fs::exists(table_path))
      manifest.SetTable1(task::Table1Summary(task::LoadTable1(table_path)), table_path, *best, *best_agent);
    if (!best->empty()) manifest.SetBest(*best, *best_agent, selection);
    // The question-only baseline on the study's test split (nmc eval vqa's
    // report), shown beside the demo's scores.
    if (fs::exists(*study + "/vqa_eval.json")) {
      const Json v = LoadJsonFile(*study + "/vqa_eval.json");
      const JsonReader r(v, *study + "/vqa_eval.json");
      manifest.SetQuestionOnlyBaseline(100 * r.Field("test").Double("question_only_baseline"), "vqa_eval.json");
    }
    for (const auto& [name, bytes] : to_write) WriteFileAtomic(staged.path() + "/" + name, bytes);
    // The manifest without the regression record first, so that the models
    // load; then what they answer.
    manifest.Save(staged.path());
    const eval::ShippedModels m = eval::LoadShippedModels(staged.path());
    const eval::DemoConfig c = ConfigOf(*f);
    const auto run = eval::RunDemo(m, eval::ShippedAgents(m, true), c);
    PrintRun(*run);
    Json record = eval::DemoRecord(*run, c);
    record["threads"] = c.threads;
    manifest.SetRegression(record);
    manifest.Save(staged.path());
    staged.Commit();
    std::printf("wrote %s: %zu models, %.1f MB\n", out->c_str(), to_write.size(), manifest.shipped_bytes() / 1e6);
  });
}

}  // namespace

void RegisterMissionCommands(CLI::App* app) {
  RegisterDemo(app);
  RegisterAsk(app);
  RegisterReport(app);
  RegisterModelsShip(app);
}

}  // namespace nmc::app

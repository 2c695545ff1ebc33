// The nmc._agents extension (LibTorch, imported only by nmc.agents so that
// `import nmc` stays fast): any registered agent (NMC, PACMAN, the
// baselines) run on a dataset's questions through the same executor as
// `nmc eval eqa`, and the registry itself.
#include <torch/torch.h>

#include <set>

#include "nmc/agent/episodes.h"
#include "nmc/agent/executor.h"
#include "nmc/agent/features.h"
#include "nmc/agent/models.h"
#include "nmc/agent/registry.h"
#include "nmc/env/worlds.h"
#include "nmc/eval/demo.h"
#include "nmc/nn/checkpoint.h"
#include "python/bindings/common.h"

namespace nmc::python {

namespace {

// Runs `model` on the EQA episodes of `split` (the questions in
// `question_ids`, all if empty; the T-k spawns in `ks`, all if empty) and
// returns the traces as JSON.
Json RunAgent(const std::string& data_dir, const std::string& model, const std::string& cnn_path,
              const std::string& vqa_path, const std::string& master_path,
              const std::string& subpolicies_path, const std::string& pacman_path,
              const std::string& split, const std::vector<int>& question_ids,
              const std::vector<int>& ks, const Json& executor, int threads) {
  if (threads < 1 || threads > 256)
    ThrowInputError("threads", std::to_string(threads), "expected [1, 256]");
  eqa::Split sp;
  if (!eqa::ParseSplit(split, &sp)) ThrowInputError("split", split, "expected train, val or test");
  agent::FindAgent(model, "model");
  Json ej = agent::ExecutorConfigToJson(agent::ExecutorConfig());
  if (!executor.is_object()) ThrowInputError("executor", executor.dump(), "expected a dict");
  for (auto it = executor.begin(); it != executor.end(); ++it) ej[it.key()] = it.value();
  agent::ExecutorConfig ec = agent::ExecutorConfigFromJson(JsonReader(ej, "executor"));
  torch::set_num_threads(threads);
  const eqa::Dataset d = eqa::LoadDataset(data_dir);
  ec.expert_planner = d.config.planner;
  nn::MultitaskCnn cnn = agent::LoadCnn(cnn_path);
  const agent::DatasetWords words = agent::WordsOf(d, data_dir + "/dataset.json", &sp);
  agent::VqaBundle vqa = agent::LoadVqa(vqa_path, words);
  agent::AgentCheckpoints ckpts;
  ckpts.master = master_path;
  ckpts.subpolicies = subpolicies_path;
  ckpts.pacman = pacman_path;
  agent::LoadOptions load;
  load.without_subpolicies = ec.ideal_subpolicies;
  load.words = words;
  const agent::LoadedAgent loaded = agent::LoadAgent(model, ckpts, load);
  const env::Worlds worlds(d.houses, d.config.agent, cnn->config().image_size);
  agent::FeatureExtractor fx(cnn, threads);
  const std::set<int> ids(question_ids.begin(), question_ids.end());
  const std::set<int> kset(ks.begin(), ks.end());
  std::vector<agent::EpisodeSpec> specs;
  std::set<int> seen;
  for (const agent::EpisodeSpec& s : agent::EqaEpisodes(d, sp, worlds)) {
    const int id = s.record->question.id;
    if (!ids.empty() && !ids.count(id)) continue;
    seen.insert(id);
    if (!kset.empty() && !kset.count(s.k)) continue;
    specs.push_back(s);
  }
  for (int id : ids)
    if (!seen.count(id))
      ThrowInputError("question_ids", std::to_string(id), "no such question in split " + split);
  for (int k : kset)
    if (k != 10 && k != 30 && k != 50) ThrowInputError("ks", std::to_string(k), "expected 10, 30 or 50");
  const std::vector<task::Trace> traces = agent::RunEpisodes(loaded, specs, &vqa, &fx, ec);
  Json out = Json::array();
  for (const task::Trace& t : traces) out.push_back(t.ToJson());
  return out;
}

// A shipped row of a models directory (eval::ShippedRow) as the files
// nmc.agents.run takes: {"label", "agent", "cnn", "vqa", "master",
// "subpolicies", "pacman"} (a policy the row does not need is "").
Json ShippedFiles(const std::string& models_dir, const std::string& row) {
  const eval::ShippedModels m = eval::LoadShippedModels(models_dir);
  const eval::DemoAgent a = eval::ShippedRow(m, row);
  return {{"label", a.label},
          {"agent", a.agent},
          {"cnn", m.Path("cnn")},
          {"vqa", a.vqa.empty() ? m.Path("vqa") : a.vqa},
          {"master", a.checkpoints.master},
          {"subpolicies", a.checkpoints.subpolicies},
          {"pacman", a.checkpoints.pacman}};
}

}  // namespace

}  // namespace nmc::python

PYBIND11_MODULE(_agents, m) {
  namespace py = pybind11;
  using nmc::python::FromJson;
  using nmc::python::ToJson;
  m.doc() = "Trained NMC and PACMAN agents (LibTorch)";
  nmc::python::RegisterErrors();
  m.def("run", [](const std::string& data, const std::string& model, const std::string& cnn,
                  const std::string& vqa, const std::string& master,
                  const std::string& subpolicies, const std::string& pacman,
                  const std::string& split, std::vector<int> question_ids, std::vector<int> ks,
                  py::handle executor, int threads) {
    const nmc::Json ex = ToJson(executor, "executor");
    nmc::Json traces;
    {
      py::gil_scoped_release release;
      traces = nmc::python::RunAgent(data, model, cnn, vqa, master, subpolicies, pacman, split,
                                     question_ids, ks, ex, threads);
    }
    return FromJson(traces);
  }, py::arg("data"), py::arg("model"), py::arg("cnn"), py::arg("vqa"), py::arg("master"),
     py::arg("subpolicies"), py::arg("pacman"), py::arg("split"), py::arg("question_ids"),
     py::arg("ks"), py::arg("executor"), py::arg("threads"));
  m.def("shipped", [](const std::string& models_dir, const std::string& row) {
    return FromJson(nmc::python::ShippedFiles(models_dir, row));
  }, py::arg("models_dir"), py::arg("row"));
  // The registered agents (agent/registry.h): what nmc.agents.run accepts.
  m.def("agents", [] {
    nmc::Json out = nmc::Json::array();
    for (const nmc::agent::AgentEntry& a : nmc::agent::Agents()) {
      nmc::Json needs = nmc::Json::array();
      for (nmc::agent::PolicyKind k : a.needs) needs.push_back(nmc::agent::PolicyKindName(k));
      out.push_back({{"name", a.name}, {"help", a.help}, {"needs", needs},
                     {"free_spawns", a.free_spawns}});
    }
    return FromJson(out);
  });
}

// The nmc._agents extension (LibTorch, imported only by nmc.agents so that
// `import nmc` stays fast): trained NMC / PACMAN agents run on a dataset's
// questions through the same executor as `nmc eval eqa`.
#include <torch/torch.h>

#include <set>

#include "nmc/eval/evaluate.h"
#include "nmc/eval/executor.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/train/bc.h"
#include "nmc/train/cnn_train.h"
#include "nmc/train/features.h"
#include "nmc/train/vqa_train.h"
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
  const eval::AgentKind kind = eval::ParseAgent(model, "model");
  Json ej = eval::ExecutorConfigToJson(eval::ExecutorConfig());
  if (!executor.is_object()) ThrowInputError("executor", executor.dump(), "expected a dict");
  for (auto it = executor.begin(); it != executor.end(); ++it) ej[it.key()] = it.value();
  const eval::ExecutorConfig ec = eval::ExecutorConfigFromJson(JsonReader(ej, "executor"));
  torch::set_num_threads(threads);
  const eqa::Dataset d = eqa::LoadDataset(data_dir);
  nn::MultitaskCnn cnn = train::LoadCnn(cnn_path);
  train::VqaBundle vqa = train::LoadVqa(vqa_path);
  train::PolicyBundle policies;
  if (kind == eval::AgentKind::kNmc) {
    train::LoadPolicy(master_path, train::BcModel::kMaster, &policies);
    if (!ec.ideal_subpolicies)
      train::LoadPolicy(subpolicies_path, train::BcModel::kSubPolicies, &policies);
  }
  if (kind == eval::AgentKind::kPacman)
    train::LoadPolicy(pacman_path, train::BcModel::kPacman, &policies);
  const eval::Worlds worlds(d, cnn->config().image_size);
  train::FeatureExtractor fx(cnn, threads);
  const std::set<int> ids(question_ids.begin(), question_ids.end());
  const std::set<int> kset(ks.begin(), ks.end());
  std::vector<eval::EpisodeSpec> specs;
  std::set<int> seen;
  for (const eval::EpisodeSpec& s : eval::EqaEpisodes(d, sp, worlds)) {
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
  eval::Agents agents{&policies, &vqa};
  const std::vector<eval::Trace> traces = eval::RunEpisodes(kind, specs, agents, &fx, ec);
  Json out = Json::array();
  for (const eval::Trace& t : traces) out.push_back(t.ToJson());
  return out;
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
}

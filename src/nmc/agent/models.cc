#include "nmc/agent/models.h"

#include <algorithm>

#include "nmc/agent/registry.h"
#include "nmc/core/check.h"
#include "nmc/nn/checkpoint.h"

namespace nmc::agent {

const EnumNames<PolicyKind>& PolicyKindNames() {
  static const EnumNames<PolicyKind> names = {{PolicyKind::kMaster, "master"},
                                              {PolicyKind::kSubPolicies, "subpolicies"},
                                              {PolicyKind::kPacman, "pacman"}};
  return names;
}
const char* PolicyKindName(PolicyKind k) { return PolicyKindNames().Name(k); }

nn::MultitaskCnn LoadCnn(const std::string& path) {
  const nn::Checkpoint header = nn::ReadCheckpointHeader(path);
  if (header.kind != "cnn")
    ThrowInputError(path, "kind", "holds a '" + header.kind + "' model, expected 'cnn'");
  nn::MultitaskCnn cnn(nn::CnnConfigFromJson(JsonReader(header.config, path + " config")));
  nn::LoadCheckpoint(path, "cnn", cnn.ptr().get());
  cnn->eval();
  return cnn;
}

VqaBundle LoadVqa(const std::string& path) {
  const nn::Checkpoint header = nn::ReadCheckpointHeader(path);
  if (header.kind != "vqa")
    ThrowInputError(path, "kind", "holds a '" + header.kind + "' model, expected 'vqa'");
  const JsonReader r(header.config, path + " config");
  VqaBundle b;
  b.model = nn::VqaModel(nn::VqaConfigFromJson(r));
  b.vocab = eqa::Vocabulary::FromJson(r.Field("vocab"));
  b.answers = eqa::AnswerSet::FromJson(r.Field("answers"));
  nn::LoadCheckpoint(path, "vqa", b.model.ptr().get());
  b.model->eval();
  return b;
}

DatasetWords WordsOf(const eqa::Dataset& d, const std::string& source, const eqa::Split* split) {
  DatasetWords w;
  w.source = source;
  for (const eqa::QuestionRecord& r : d.questions)
    if (!split || d.SplitOf(r.question) == *split) w.questions.push_back(&r.question);
  return w;
}

void CheckWords(const std::string& checkpoint, const eqa::Vocabulary& vocab,
                const eqa::AnswerSet* answers, const DatasetWords& words) {
  for (const eqa::Question* qp : words.questions) {
    const eqa::Question& q = *qp;
    const std::string which =
        "question " + std::to_string(q.id) + " (\"" + q.text + "\") of " + words.source;
    for (const std::string& w : eqa::Tokenize(q.text))
      if (vocab.Id(w) == eqa::Vocabulary::kUnk)
        ThrowInputError(checkpoint, "vocab",
                        "does not know the word '" + w + "' of " + which + " (its vocabulary has " +
                            std::to_string(vocab.size()) + " tokens)");
    if (answers && answers->Id(q.answer) < 0)
      ThrowInputError(checkpoint, "answers",
                      "cannot give the answer '" + q.answer + "' of " + which + " (it knows " +
                          std::to_string(answers->size()) + " answers)");
  }
}

VqaBundle LoadVqa(const std::string& path, const DatasetWords& words) {
  VqaBundle b = LoadVqa(path);
  CheckWords(path, b.vocab, &b.answers, words);
  return b;
}

torch::nn::Module* LoadPolicy(const std::string& path, PolicyKind kind, PolicyBundle* bundle) {
  const std::string name = PolicyKindName(kind);
  const nn::Checkpoint header = nn::ReadCheckpointHeader(path);
  if (header.kind != name)
    ThrowInputError(path, "kind", "holds a '" + header.kind + "' model, expected '" + name + "'");
  const JsonReader r(header.config, path + " config");
  const nn::PolicyConfig pc = nn::PolicyConfigFromJson(r.Field("policy"));
  // Only a question reader's vocabulary is the bundle's: the sub-policies'
  // checkpoint (loaded after the master) must not replace the master's.
  if (kind != PolicyKind::kSubPolicies) bundle->vocab = eqa::Vocabulary::FromJson(r.Field("vocab"));
  torch::nn::Module* m = nullptr;
  switch (kind) {
    case PolicyKind::kMaster:
      bundle->master = nn::MasterPolicy(pc);
      m = bundle->master.get();
      break;
    case PolicyKind::kSubPolicies:
      bundle->subpolicies = nn::SubPolicies(pc);
      m = bundle->subpolicies.get();
      break;
    case PolicyKind::kPacman:
      bundle->pacman = nn::Pacman(pc);
      m = bundle->pacman.get();
      break;
  }
  nn::LoadCheckpoint(path, name, m);
  m->eval();
  return m;
}

void EncodeQuestion(const eqa::Vocabulary& vocab, const std::string& text,
                    torch::Tensor* tokens, torch::Tensor* lengths,
                    std::vector<std::string>* unknown) {
  const std::vector<int> ids = vocab.Encode(text, unknown);
  *tokens = torch::zeros({1, static_cast<int64_t>(ids.size())}, torch::kLong);
  for (size_t i = 0; i < ids.size(); ++i) (*tokens)[0][i] = ids[i];
  *lengths = torch::full({1}, static_cast<int64_t>(ids.size()), torch::kLong);
}

void EncodeQuestions(const eqa::Vocabulary& vocab, const std::vector<std::string>& texts,
                     torch::Tensor* tokens, torch::Tensor* lengths) {
  std::vector<std::vector<int>> encoded;
  size_t max_len = 1;
  for (const std::string& t : texts) {
    encoded.push_back(vocab.Encode(t));
    max_len = std::max(max_len, encoded.back().size());
  }
  const int64_t n = static_cast<int64_t>(texts.size());
  *tokens = torch::zeros({n, static_cast<int64_t>(max_len)}, torch::kLong);
  *lengths = torch::zeros({n}, torch::kLong);
  auto tok = tokens->accessor<int64_t, 2>();
  auto len = lengths->accessor<int64_t, 1>();
  for (int64_t i = 0; i < n; ++i) {
    for (size_t t = 0; t < encoded[i].size(); ++t) tok[i][t] = encoded[i][t];
    len[i] = static_cast<int64_t>(encoded[i].size());
  }
}

const std::string& AgentCheckpoints::Of(PolicyKind k) const {
  switch (k) {
    case PolicyKind::kMaster: return master;
    case PolicyKind::kSubPolicies: return subpolicies;
    case PolicyKind::kPacman: return pacman;
  }
  return master;
}

LoadedAgent LoadAgent(const std::string& name, const AgentCheckpoints& checkpoints,
                      const LoadOptions& options) {
  const AgentEntry& entry = FindAgent(name, "--model");
  LoadedAgent a;
  a.name = entry.name;
  for (PolicyKind k : entry.needs) {
    if (k == PolicyKind::kMaster && options.without_master) continue;
    if (k == PolicyKind::kSubPolicies && options.without_subpolicies) continue;
    const std::string& path = checkpoints.Of(k);
    if (path.empty())
      ThrowInputError(std::string("--") + PolicyKindName(k), PolicyKindName(k),
                      "agent '" + name + "' needs a " + PolicyKindName(k) + " checkpoint");
    LoadPolicy(path, k, &a.policies);
    if (k != PolicyKind::kSubPolicies) CheckWords(path, a.policies.vocab, nullptr, options.words);
  }
  return a;
}

std::vector<LoadedAgent> LoadAgents(const std::vector<std::string>& names,
                                    const AgentCheckpoints& checkpoints,
                                    const LoadOptions& options) {
  std::vector<LoadedAgent> out;
  for (const std::string& n : names) out.push_back(LoadAgent(n, checkpoints, options));
  return out;
}

}  // namespace nmc::agent

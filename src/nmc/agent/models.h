// Loading the trained models by kind: the perception CNN, the VQA model,
// the policies (NMC's master and sub-policies, PACMAN) with the question
// vocabulary they read, and whole agents by their registered name
// (agent/registry.h). The CLI, the Python module, the demo and the
// trainers all load through here.
#ifndef NMC_AGENT_MODELS_H_
#define NMC_AGENT_MODELS_H_

#include <torch/torch.h>

#include <string>
#include <vector>

#include "nmc/core/settings.h"
#include "nmc/eqa/dataset.h"
#include "nmc/eqa/vocab.h"
#include "nmc/nn/cnn.h"
#include "nmc/nn/policy.h"
#include "nmc/nn/vqa.h"

namespace nmc::agent {

// The policy checkpoints, by the kind their header names.
enum class PolicyKind : int { kMaster = 0, kSubPolicies, kPacman };
const EnumNames<PolicyKind>& PolicyKindNames();  // "master", "subpolicies", "pacman"
const char* PolicyKindName(PolicyKind k);

// Loads a "cnn" checkpoint (architecture from its header), in eval mode.
nn::MultitaskCnn LoadCnn(const std::string& checkpoint_path);

// A VQA checkpoint holds the model and the vocabulary and answers it reads.
struct VqaBundle {
  nn::VqaModel model{nullptr};
  eqa::Vocabulary vocab;
  eqa::AnswerSet answers;
};
VqaBundle LoadVqa(const std::string& checkpoint_path);

// The questions a model is about to read: every question of a dataset
// (or of the episodes run), named by `source` in errors.
struct DatasetWords {
  std::vector<const eqa::Question*> questions;  // empty: nothing checked
  std::string source;  // named in errors: "data/tiny/dataset.json"
};
// The questions of `d` (of `split` only when it is given).
DatasetWords WordsOf(const eqa::Dataset& d, const std::string& source,
                     const eqa::Split* split = nullptr);
// A model encodes questions with its own vocabulary and answers by name,
// so it runs on any dataset whose questions it can read. Throws InputError
// naming `checkpoint`, the word and the question when a question holds a
// word `vocab` does not know, or (when `answers` is given) when its answer
// is not one `answers` can give.
void CheckWords(const std::string& checkpoint, const eqa::Vocabulary& vocab,
                const eqa::AnswerSet* answers, const DatasetWords& words);
// LoadVqa, checked against `words`.
VqaBundle LoadVqa(const std::string& checkpoint_path, const DatasetWords& words);

// Trained policies with the vocabulary their question encoders read: the
// master's or PACMAN's (the sub-policies read no question, so their
// checkpoint's vocabulary is not used).
struct PolicyBundle {
  nn::MasterPolicy master{nullptr};
  nn::SubPolicies subpolicies{nullptr};
  nn::Pacman pacman{nullptr};
  eqa::Vocabulary vocab;
};
// Loads a checkpoint of `kind` into `bundle` (eval mode); the kind and
// every tensor are checked. Only the question readers (master, PACMAN) set
// bundle->vocab. Returns the loaded module.
torch::nn::Module* LoadPolicy(const std::string& path, PolicyKind kind, PolicyBundle* bundle);

// Encodes `text` with `vocab` into a [1, T] token row (and its length);
// unknown words are appended to `unknown`.
void EncodeQuestion(const eqa::Vocabulary& vocab, const std::string& text,
                    torch::Tensor* tokens, torch::Tensor* lengths,
                    std::vector<std::string>* unknown = nullptr);
// Encodes several questions into <NULL>-padded [N, T] tokens and [N]
// lengths (T >= 1).
void EncodeQuestions(const eqa::Vocabulary& vocab, const std::vector<std::string>& texts,
                     torch::Tensor* tokens, torch::Tensor* lengths);

// The checkpoints an agent may need, by policy kind.
struct AgentCheckpoints {
  std::string master, subpolicies, pacman;
  const std::string& Of(PolicyKind k) const;
};
// What LoadAgent leaves out.
struct LoadOptions {
  bool without_master = false;       // sub-policy episodes only (no master needed)
  bool without_subpolicies = false;  // NMC on ideal sub-policies
  DatasetWords words;                // the question readers must read these (CheckWords)
};
// An agent ready to run: its registered name and its policies.
struct LoadedAgent {
  std::string name;
  PolicyBundle policies;
};
// Loads the checkpoints the agent called `name` needs (agent/registry.h),
// each into its own bundle; a needed path that is empty throws InputError
// naming its flag (--master, --subpolicies, --pacman).
LoadedAgent LoadAgent(const std::string& name, const AgentCheckpoints& checkpoints,
                      const LoadOptions& options = {});
// The same for several names.
std::vector<LoadedAgent> LoadAgents(const std::vector<std::string>& names,
                                    const AgentCheckpoints& checkpoints,
                                    const LoadOptions& options = {});

}  // namespace nmc::agent

#endif  // NMC_AGENT_MODELS_H_

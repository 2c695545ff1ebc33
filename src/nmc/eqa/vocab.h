// Question tokens and answers: EQA's vocabulary and tokenizer.
#ifndef NMC_EQA_VOCAB_H_
#define NMC_EQA_VOCAB_H_

#include <map>
#include <string>
#include <vector>

#include "nmc/core/json_util.h"

namespace nmc::eqa {

// Splits a question into lower-case word tokens; punctuation ('?', ',',
// '.') is dropped. "What color is the sofa?" -> what color is the sofa.
// Non-ASCII letters stay in their word ("Café?" -> café), so an encoder
// reports the word as unknown instead of splitting it silently.
std::vector<std::string> Tokenize(const std::string& text);

// Token vocabulary with EQA's specials: <NULL> = 0 (padding), <START> = 1,
// <END> = 2, <UNK> = 3, then the words in sorted order.
class Vocabulary {
 public:
  static constexpr int kNull = 0, kStart = 1, kEnd = 2, kUnk = 3;

  Vocabulary() = default;
  // Builds from every question text (sorted, so it is deterministic).
  static Vocabulary Build(const std::vector<std::string>& questions);

  int size() const { return static_cast<int>(tokens_.size()); }
  const std::string& Token(int id) const { return tokens_.at(id); }
  // Id of `token`, or kUnk.
  int Id(const std::string& token) const;
  // <START> tokens... <END>; words not in the vocabulary become <UNK> and
  // are appended to `unknown` when it is given.
  std::vector<int> Encode(const std::string& text,
                          std::vector<std::string>* unknown = nullptr) const;

  Json ToJson() const;
  static Vocabulary FromJson(const JsonReader& r);

 private:
  std::vector<std::string> tokens_;
  std::map<std::string, int> ids_;
};

// The answer space: single tokens ("living_room", "red", "fruit_bowl").
class AnswerSet {
 public:
  static AnswerSet Build(const std::vector<std::string>& answers);
  int size() const { return static_cast<int>(answers_.size()); }
  const std::string& Answer(int id) const { return answers_.at(id); }
  // Index of `answer`, or -1.
  int Id(const std::string& answer) const;
  Json ToJson() const;
  static AnswerSet FromJson(const JsonReader& r);

 private:
  std::vector<std::string> answers_;
  std::map<std::string, int> ids_;
};

}  // namespace nmc::eqa

#endif  // NMC_EQA_VOCAB_H_

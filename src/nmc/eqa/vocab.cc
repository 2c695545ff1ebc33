#include "nmc/eqa/vocab.h"

#include <algorithm>
#include <cctype>
#include <set>

namespace nmc::eqa {

std::vector<std::string> Tokenize(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    // Bytes of multi-byte UTF-8 characters stay inside their word, so "café"
    // is one (unknown) word instead of "caf" and a silent split.
    if (std::isalnum(c) || c == '_' || c == '\'' || c >= 0x80) {
      cur += c >= 0x80 ? ch : static_cast<char>(std::tolower(c));
    } else if (!cur.empty()) {
      out.push_back(cur);
      cur.clear();
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

Vocabulary Vocabulary::Build(const std::vector<std::string>& questions) {
  std::set<std::string> words;
  for (const std::string& q : questions)
    for (const std::string& t : Tokenize(q)) words.insert(t);
  Vocabulary v;
  v.tokens_ = {"<NULL>", "<START>", "<END>", "<UNK>"};
  v.tokens_.insert(v.tokens_.end(), words.begin(), words.end());
  for (int i = 0; i < v.size(); ++i) v.ids_[v.tokens_[i]] = i;
  return v;
}

int Vocabulary::Id(const std::string& token) const {
  auto it = ids_.find(token);
  return it == ids_.end() ? kUnk : it->second;
}

std::vector<int> Vocabulary::Encode(const std::string& text,
                                    std::vector<std::string>* unknown) const {
  std::vector<int> ids{kStart};
  for (const std::string& t : Tokenize(text)) {
    const int id = Id(t);
    if (id == kUnk && unknown) unknown->push_back(t);
    ids.push_back(id);
  }
  ids.push_back(kEnd);
  return ids;
}

Json Vocabulary::ToJson() const { return Json(tokens_); }

Vocabulary Vocabulary::FromJson(const JsonReader& r) {
  Vocabulary v;
  const size_t n = r.ArraySize();
  for (size_t i = 0; i < n; ++i) v.tokens_.push_back(r.At(i).GetString());
  const char* const specials[4] = {"<NULL>", "<START>", "<END>", "<UNK>"};
  for (int i = 0; i < 4; ++i)
    if (v.tokens_.size() <= static_cast<size_t>(i) || v.tokens_[i] != specials[i])
      r.Fail(std::string("token ") + std::to_string(i) + " must be " + specials[i]);
  for (int i = 0; i < v.size(); ++i)
    if (!v.ids_.emplace(v.tokens_[i], i).second)
      r.At(i).Fail("duplicate token '" + v.tokens_[i] + "'");
  return v;
}

AnswerSet AnswerSet::Build(const std::vector<std::string>& answers) {
  std::set<std::string> s(answers.begin(), answers.end());
  AnswerSet a;
  a.answers_.assign(s.begin(), s.end());
  for (int i = 0; i < a.size(); ++i) a.ids_[a.answers_[i]] = i;
  return a;
}

int AnswerSet::Id(const std::string& answer) const {
  auto it = ids_.find(answer);
  return it == ids_.end() ? -1 : it->second;
}

Json AnswerSet::ToJson() const { return Json(answers_); }

AnswerSet AnswerSet::FromJson(const JsonReader& r) {
  AnswerSet a;
  for (size_t i = 0; i < r.ArraySize(); ++i) {
    a.answers_.push_back(r.At(i).GetString());
    if (!a.ids_.emplace(a.answers_.back(), static_cast<int>(i)).second)
      r.At(i).Fail("duplicate answer '" + a.answers_.back() + "'");
  }
  return a;
}

}  // namespace nmc::eqa

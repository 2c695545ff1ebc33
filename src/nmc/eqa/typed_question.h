// A question typed by a user (nmc ask), matched against the question
// templates (questions.h) and resolved in one house: which template and
// target it names, the ground truth when the house determines it, and a
// clear reason when it does not.
#ifndef NMC_EQA_TYPED_QUESTION_H_
#define NMC_EQA_TYPED_QUESTION_H_

#include <string>
#include <utility>
#include <vector>

#include "nmc/eqa/questions.h"
#include "nmc/sim/house.h"

namespace nmc::eqa {

struct TypedQuestion {
  std::string typed;  // as given
  // Words replaced by the templates' own ("colour" -> "color", "fridge" ->
  // "refrigerator", "where is" -> "what room is ... located in").
  std::vector<std::pair<std::string, std::string>> replaced;
  bool matched = false;
  QuestionType type = QuestionType::kColor;
  int object_type = -1;  // catalogue id
  int room_type = -1;    // sim::RoomType, or -1 (no room named)
  std::string text;      // the template's text ("what color is the sofa in the living room?")
  // Not matched: the closest template texts over the same words.
  std::vector<std::string> nearest;
};

// Matches `typed` (any case and punctuation) against every template text
// for every object and room type, after the replacements above. Never
// throws; `matched` says whether it fits.
TypedQuestion ParseTypedQuestion(const std::string& typed);

// One example per template, for a refusal's message.
std::vector<std::string> TemplateExamples();

struct TypedResolution {
  bool resolved = false;
  std::string why;    // when not resolved: "this house has no piano", ...
  Question question;  // when resolved: the target, its room and the true answer
};

// Resolves a matched question in `house` under the templates' rules: the
// object (in its room, for the room forms) must be the only one of its
// type, the room type the only one of its kind, the object not tiny or
// blacklisted for the template, and (preposition) exactly one object on it.
TypedResolution ResolveTypedQuestion(const TypedQuestion& q, const sim::House& house,
                                     const QuestionRules& rules = {});

}  // namespace nmc::eqa

#endif  // NMC_EQA_TYPED_QUESTION_H_

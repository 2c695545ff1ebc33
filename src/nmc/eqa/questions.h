// EQA v1's question templates, their uniqueness rules and blacklists, and
// the entropy filter.
#ifndef NMC_EQA_QUESTIONS_H_
#define NMC_EQA_QUESTIONS_H_

#include <set>
#include <string>
#include <vector>

#include "nmc/sim/house.h"

namespace nmc::eqa {

enum class QuestionType : int {
  kLocation = 0,  // what room is the <OBJ> located in?
  kColor,         // what color is the <OBJ>?
  kColorRoom,     // what color is the <OBJ> in the <ROOM>?
  kPreposition,   // what is on the <OBJ>[ in the <ROOM>]?
};
inline constexpr int kNumQuestionTypes = 4;
const char* QuestionTypeName(QuestionType t);  // "location", "color", ...
bool ParseQuestionType(const std::string& name, QuestionType* t);

struct Question {
  int id = -1;              // unique within a dataset
  std::string house;        // House::name
  QuestionType type = QuestionType::kColor;
  std::string text;         // "what color is the sofa?"
  std::string answer;       // a single token: "red", "living_room"
  int target_object = -1;   // index in house.objects of the object asked about
  int target_room = -1;     // index in house.rooms of the room that holds it
};

// Which object types each template leaves out (names as in the catalogue),
// because their colour or room says nothing.
struct QuestionRules {
  std::set<std::string> location_blacklist = {"rug", "picture_frame",
                                              "wall_lamp"};
  std::set<std::string> color_blacklist = {"mirror", "wall_lamp"};
  std::set<std::string> preposition_blacklist = {};
};

// Human form of a catalogue or room name: "coffee_machine" -> "coffee
// machine".
std::string Spoken(const std::string& token);

// Every question the templates allow in `house`:
// - location and color: the object type occurs exactly once in the house;
// - color_room: exactly once in its room, and that room's type exactly once
//   in the house (so "the kitchen" names one room);
// - preposition: the object has exactly one object standing on it, and is
//   unique in the house (or, with " in the <ROOM>", in its room);
// tiny objects (catalog) are never asked about.
std::vector<Question> CandidateQuestions(const sim::House& house,
                                         const QuestionRules& rules = {});

// EQA's normalised answer entropy H = -sum p log_n p over the distinct
// answers (n of them); 0 when n <= 1.
double NormalisedEntropy(const std::vector<std::string>& answers);

// Keeps the questions whose text has normalised answer entropy across houses
// >= min_entropy and occurs in >= min_houses distinct houses.
std::vector<Question> EntropyFilter(const std::vector<Question>& candidates,
                                    double min_entropy = 0.5,
                                    int min_houses = 4);

}  // namespace nmc::eqa

#endif  // NMC_EQA_QUESTIONS_H_

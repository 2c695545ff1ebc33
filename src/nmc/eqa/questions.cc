#include "nmc/eqa/questions.h"

#include <cmath>
#include <map>

#include "nmc/core/check.h"
#include "nmc/sim/catalog.h"

namespace nmc::eqa {

const char* QuestionTypeName(QuestionType t) {
  switch (t) {
    case QuestionType::kLocation: return "location";
    case QuestionType::kColor: return "color";
    case QuestionType::kColorRoom: return "color_room";
    case QuestionType::kPreposition: return "preposition";
  }
  return "?";
}

bool ParseQuestionType(const std::string& name, QuestionType* t) {
  for (int i = 0; i < kNumQuestionTypes; ++i)
    if (name == QuestionTypeName(static_cast<QuestionType>(i))) {
      *t = static_cast<QuestionType>(i);
      return true;
    }
  return false;
}

std::string Spoken(const std::string& token) {
  std::string s = token;
  for (char& c : s)
    if (c == '_') c = ' ';
  return s;
}

namespace {

// Plural object names take "are".
bool IsPlural(const std::string& name) { return name == "plates"; }

std::string Be(const std::string& name) { return IsPlural(name) ? "are" : "is"; }

}  // namespace

std::vector<Question> CandidateQuestions(const sim::House& h,
                                         const QuestionRules& rules) {
  const auto& catalog = sim::ObjectCatalog();
  const int no = static_cast<int>(h.objects.size());
  std::map<int, int> in_house;                   // type -> count
  std::map<std::pair<int, int>, int> in_room;    // (room, type) -> count
  std::map<int, int> room_type_count;            // room type -> count
  std::vector<int> on_top(no, 0), top_item(no, -1);
  for (int i = 0; i < no; ++i) {
    const sim::Object& o = h.objects[i];
    ++in_house[o.type];
    ++in_room[{o.room, o.type}];
    if (o.support >= 0) {
      ++on_top[o.support];
      top_item[o.support] = i;
    }
  }
  for (const sim::Room& r : h.rooms) ++room_type_count[static_cast<int>(r.type)];

  std::vector<Question> out;
  auto add = [&](QuestionType t, int obj, std::string text, std::string answer) {
    Question q;
    q.house = h.name;
    q.type = t;
    q.text = std::move(text);
    q.answer = std::move(answer);
    q.target_object = obj;
    q.target_room = h.objects[obj].room;
    out.push_back(std::move(q));
  };
  for (int i = 0; i < no; ++i) {
    const sim::Object& o = h.objects[i];
    const sim::ObjectTypeInfo& info = catalog[o.type];
    if (info.tiny) continue;
    const std::string& name = info.name;
    const std::string obj = Spoken(name);
    const sim::RoomType rt = h.rooms[o.room].type;
    const std::string room = Spoken(sim::RoomTypeName(rt));
    const bool unique_house = in_house[o.type] == 1;
    const bool unique_room = in_room[{o.room, o.type}] == 1;
    const bool room_unique = room_type_count[static_cast<int>(rt)] == 1;
    if (unique_house && !rules.location_blacklist.count(name))
      add(QuestionType::kLocation, i, "what room " + Be(name) + " the " + obj + " located in?",
          sim::RoomTypeName(rt));
    if (unique_house && !rules.color_blacklist.count(name))
      add(QuestionType::kColor, i, "what color " + Be(name) + " the " + obj + "?",
          sim::ColorName(o.color));
    if (unique_room && room_unique && !rules.color_blacklist.count(name))
      add(QuestionType::kColorRoom, i,
          "what color " + Be(name) + " the " + obj + " in the " + room + "?",
          sim::ColorName(o.color));
    if (on_top[i] == 1 && !rules.preposition_blacklist.count(name)) {
      const std::string answer = catalog[h.objects[top_item[i]].type].name;
      if (unique_house)
        add(QuestionType::kPreposition, i, "what is on the " + obj + "?", answer);
      else if (unique_room && room_unique)
        add(QuestionType::kPreposition, i,
            "what is on the " + obj + " in the " + room + "?", answer);
    }
  }
  return out;
}

double NormalisedEntropy(const std::vector<std::string>& answers) {
  std::map<std::string, int> counts;
  for (const std::string& a : answers) ++counts[a];
  const int n = static_cast<int>(counts.size());
  if (n <= 1) return 0;
  double h = 0;
  const double total = static_cast<double>(answers.size());
  for (const auto& [a, c] : counts) {
    const double p = c / total;
    h -= p * std::log(p) / std::log(static_cast<double>(n));
  }
  return h;
}

std::vector<Question> EntropyFilter(const std::vector<Question>& candidates,
                                    double min_entropy, int min_houses) {
  std::map<std::string, std::vector<std::string>> answers;
  std::map<std::string, std::set<std::string>> houses;
  for (const Question& q : candidates) {
    answers[q.text].push_back(q.answer);
    houses[q.text].insert(q.house);
  }
  std::vector<Question> kept;
  for (const Question& q : candidates)
    if (static_cast<int>(houses[q.text].size()) >= min_houses &&
        NormalisedEntropy(answers[q.text]) >= min_entropy)
      kept.push_back(q);
  return kept;
}

}  // namespace nmc::eqa

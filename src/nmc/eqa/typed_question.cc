#include "nmc/eqa/typed_question.h"

#include <algorithm>
#include <map>
#include <set>

#include "nmc/eqa/vocab.h"
#include "nmc/sim/catalog.h"

namespace nmc::eqa {

namespace {

// Words and phrases a user types for the templates' words. Multi-word keys
// are matched on word boundaries before single words.
const std::vector<std::pair<std::string, std::string>>& Replacements() {
  static const std::vector<std::pair<std::string, std::string>> r = {
      {"what's", "what is"},           {"whats", "what is"},
      {"colour", "color"},             {"colours", "color"},
      {"which room", "what room"},     {"which color", "what color"},
      {"fridge", "refrigerator"},      {"couch", "sofa"},
      {"settee", "sofa"},              {"oven", "range oven"},
      {"stove", "range oven"},         {"cooker", "range oven"},
      {"washing machine", "washer"},   {"bin", "trash can"},
      {"trashcan", "trash can"},       {"garbage can", "trash can"},
      {"bookcase", "bookshelf"},       {"speaker", "loudspeaker"},
      {"bath", "bathtub"},             {"tub", "bathtub"},
      {"fan", "pedestal fan"},         {"wardrobe", "wardrobe cabinet"},
      {"closet", "wardrobe cabinet"},  {"painting", "picture frame"},
      {"picture", "picture frame"},    {"bed", "bunker bed"},
      {"lounge", "living room"},       {"sitting room", "living room"},
      {"livingroom", "living room"},   {"study", "office"},
      {"hall", "hallway"},             {"corridor", "hallway"},
      {"laundry", "laundry room"},     {"dining", "dining room"},
      {"television stand", "tv stand"},  {"television", "tv stand"},
      {"tv", "tv stand"},               {"aquarium", "fish tank"},
      {"coffee maker", "coffee machine"}, {"hoover", "vacuum cleaner"},
      {"vacuum", "vacuum cleaner"},     {"tumble dryer", "dryer"},
      {"washing", "washer"},            {"bunk bed", "bunker bed"},
      {"dishes", "plates"},             {"sofa bed", "sofa"},
  };
  return r;
}

std::string Join(const std::vector<std::string>& w, size_t from = 0, size_t to = std::string::npos) {
  std::string s;
  for (size_t i = from; i < std::min(to, w.size()); ++i) s += (s.empty() ? "" : " ") + w[i];
  return s;
}

// Replaces phrases on word boundaries (longest first), recording each.
std::vector<std::string> Normalise(std::vector<std::string> w,
                                   std::vector<std::pair<std::string, std::string>>* replaced) {
  std::vector<std::pair<std::vector<std::string>, std::string>> rules;
  for (const auto& [from, to] : Replacements()) rules.push_back({Tokenize(from), to});
  std::stable_sort(rules.begin(), rules.end(),
                   [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
  std::vector<std::string> out;
  for (size_t i = 0; i < w.size();) {
    bool hit = false;
    for (const auto& [from, to] : rules) {
      if (i + from.size() > w.size() || !std::equal(from.begin(), from.end(), w.begin() + i)) continue;
      // Already the full phrase ("bunker bed", "wardrobe cabinet", "dining
      // room"): `from` sits inside `to` and the words around it spell `to`.
      const std::vector<std::string> target = Tokenize(to);
      bool whole = false;
      for (size_t o = 0; o + from.size() <= target.size() && !whole; ++o)
        whole = std::equal(from.begin(), from.end(), target.begin() + o) && i >= o &&
                i - o + target.size() <= w.size() &&
                std::equal(target.begin(), target.end(), w.begin() + (i - o));
      if (whole) continue;
      for (const std::string& t : target) out.push_back(t);
      replaced->push_back({Join(from), to});
      i += from.size();
      hit = true;
      break;
    }
    if (!hit) out.push_back(w[i++]);
  }
  // "where is the X [in the house]" -> "what room is the X located in"
  if (out.size() >= 4 && out[0] == "where" && (out[1] == "is" || out[1] == "are") && out[2] == "the") {
    std::vector<std::string> rest(out.begin() + 3, out.end());
    if (rest.size() > 3 && Join(rest, rest.size() - 3) == "in the house") rest.resize(rest.size() - 3);
    std::vector<std::string> loc = {"what", "room", out[1], "the"};
    loc.insert(loc.end(), rest.begin(), rest.end());
    loc.push_back("located");
    loc.push_back("in");
    replaced->push_back({"where " + out[1] + " the ...", "what room " + out[1] + " the ... located in"});
    out = std::move(loc);
  }
  // "what room is the X in" -> "... located in"
  if (out.size() >= 5 && out[0] == "what" && out[1] == "room" && out.back() == "in" &&
      out[out.size() - 2] != "located")
    out.insert(out.end() - 1, "located");
  return out;
}

struct Form {
  std::vector<std::string> words;
  QuestionType type;
  int object_type, room_type;
  std::string text;
};

// Every template text for every object and room type.
const std::vector<Form>& AllForms() {
  static const std::vector<Form> forms = [] {
    std::vector<Form> f;
    const auto& catalog = sim::ObjectCatalog();
    for (int t = 0; t < static_cast<int>(catalog.size()); ++t) {
      const std::string obj = Spoken(catalog[t].name);
      const std::string be = catalog[t].name == "plates" ? "are" : "is";
      auto add = [&](QuestionType type, int room, const std::string& text) {
        f.push_back({Tokenize(text), type, t, room, text});
      };
      add(QuestionType::kLocation, -1, "what room " + be + " the " + obj + " located in?");
      add(QuestionType::kColor, -1, "what color " + be + " the " + obj + "?");
      add(QuestionType::kPreposition, -1, "what is on the " + obj + "?");
      for (int r = 0; r < sim::kNumRoomTypes; ++r) {
        const std::string room = Spoken(sim::RoomTypeName(static_cast<sim::RoomType>(r)));
        add(QuestionType::kColorRoom, r, "what color " + be + " the " + obj + " in the " + room + "?");
        add(QuestionType::kPreposition, r, "what is on the " + obj + " in the " + room + "?");
      }
    }
    return f;
  }();
  return forms;
}

// Levenshtein distance between two sequences, with `sub(x, y)` the cost of
// replacing x by y (insertions and deletions cost 1).
template <typename Seq, typename Sub>
double EditDistance(const Seq& a, const Seq& b, Sub sub) {
  std::vector<double> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<double>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<double>(i);
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + sub(a[i - 1], b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

// Words apart, where a misspelt word ("sofaa") costs the share of its
// letters that differ, so that it is nearer its own word than any other.
double WordDistance(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  return EditDistance(a, b, [](const std::string& x, const std::string& y) {
    if (x == y) return 0.0;
    const double letters = EditDistance(x, y, [](char p, char q) { return p == q ? 0.0 : 1.0; });
    return std::min(1.0, letters / static_cast<double>(std::max(x.size(), y.size())));
  });
}

std::string Plural(const std::string& obj) { return obj == "plates" ? obj : obj + "s"; }

}  // namespace

std::vector<std::string> TemplateExamples() {
  return {"what room is the piano located in?", "what color is the sofa?",
          "what color is the sofa in the living room?", "what is on the table?",
          "what is on the table in the kitchen?"};
}

TypedQuestion ParseTypedQuestion(const std::string& typed) {
  TypedQuestion q;
  q.typed = typed;
  const std::vector<std::string> words = Normalise(Tokenize(typed), &q.replaced);
  std::vector<std::pair<double, const Form*>> scored;
  for (const Form& f : AllForms()) {
    if (f.words == words) {
      q.matched = true;
      q.type = f.type;
      q.object_type = f.object_type;
      q.room_type = f.room_type;
      q.text = f.text;
      return q;
    }
    scored.push_back({WordDistance(words, f.words), &f});
  }
  std::stable_sort(scored.begin(), scored.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (size_t i = 0; i < scored.size() && q.nearest.size() < 3; ++i) q.nearest.push_back(scored[i].second->text);
  return q;
}

TypedResolution ResolveTypedQuestion(const TypedQuestion& q, const sim::House& h,
                                     const QuestionRules& rules) {
  TypedResolution res;
  if (!q.matched) {
    res.why = "the question matches no question template";
    return res;
  }
  const auto& catalog = sim::ObjectCatalog();
  const std::string name = catalog[q.object_type].name;
  const std::string obj = Spoken(name);
  if (catalog[q.object_type].tiny) {
    res.why = "the " + obj + " is too small to ask about (the dataset never does)";
    return res;
  }
  const std::set<std::string>& black = q.type == QuestionType::kLocation ? rules.location_blacklist
                                      : q.type == QuestionType::kPreposition ? rules.preposition_blacklist
                                                                             : rules.color_blacklist;
  if (black.count(name)) {
    res.why = "the templates leave the " + obj + " out of this kind of question (its answer says "
              "nothing about the house)";
    return res;
  }
  std::vector<int> in_house, in_room;
  int rooms_of_type = 0, room = -1;
  if (q.room_type >= 0)
    for (size_t r = 0; r < h.rooms.size(); ++r)
      if (static_cast<int>(h.rooms[r].type) == q.room_type) {
        ++rooms_of_type;
        room = static_cast<int>(r);
      }
  for (size_t i = 0; i < h.objects.size(); ++i) {
    if (h.objects[i].type != q.object_type) continue;
    in_house.push_back(static_cast<int>(i));
    if (room >= 0 && h.objects[i].room == room) in_room.push_back(static_cast<int>(i));
  }
  const std::string room_name =
      q.room_type >= 0 ? Spoken(sim::RoomTypeName(static_cast<sim::RoomType>(q.room_type))) : "";
  if (in_house.empty()) {
    res.why = "this house has no " + obj;
    return res;
  }
  int target = -1;
  if (q.room_type < 0) {
    if (in_house.size() > 1) {
      res.why = "this house has " + std::to_string(in_house.size()) + " " + Plural(obj) +
                ", so \"the " + obj + "\" names none of them";
      if (q.type != QuestionType::kLocation)
        res.why += "; name its room (\"... the " + obj + " in the <room>?\")";
      return res;
    }
    target = in_house.front();
  } else {
    if (rooms_of_type == 0) {
      res.why = "this house has no " + room_name;
      return res;
    }
    if (rooms_of_type > 1) {
      res.why = "this house has " + std::to_string(rooms_of_type) + " rooms of type " + room_name +
                ", so \"the " + room_name + "\" names none of them";
      return res;
    }
    if (in_room.empty()) {
      res.why = "the " + room_name + " has no " + obj + " (this house has " +
                std::to_string(in_house.size()) + " elsewhere)";
      return res;
    }
    if (in_room.size() > 1) {
      res.why = "the " + room_name + " has " + std::to_string(in_room.size()) + " " + Plural(obj);
      return res;
    }
    target = in_room.front();
  }
  std::string answer;
  if (q.type == QuestionType::kPreposition) {
    std::vector<int> on;
    for (size_t i = 0; i < h.objects.size(); ++i)
      if (h.objects[i].support == target) on.push_back(static_cast<int>(i));
    if (on.size() != 1) {
      res.why = on.empty() ? "nothing stands on the " + obj
                           : std::to_string(on.size()) + " things stand on the " + obj;
      return res;
    }
    answer = catalog[h.objects[on.front()].type].name;
  } else if (q.type == QuestionType::kLocation) {
    answer = sim::RoomTypeName(h.rooms[h.objects[target].room].type);
  } else {
    answer = sim::ColorName(h.objects[target].color);
  }
  res.resolved = true;
  res.question.house = h.name;
  res.question.type = q.type;
  res.question.text = q.text;
  res.question.answer = answer;
  res.question.target_object = target;
  res.question.target_room = h.objects[target].room;
  return res;
}

}  // namespace nmc::eqa

#include "nmc/eqa/questions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/core/json_util.h"
#include "nmc/eqa/typed_question.h"
#include "nmc/eqa/vocab.h"
#include "nmc/sim/catalog.h"
#include "nmc/sim/test_houses.h"

namespace nmc::eqa {
namespace {

using sim::House;
using sim::Object;
using sim::RoomType;
using namespace sim::testing;

// Colour indices in ColorName's order (types.h).
constexpr int kBlue = 1;
constexpr int kBrown = 2;
constexpr int kGreen = 3;
constexpr int kRed = 10;
constexpr int kWhite = 13;
constexpr int kYellow = 14;

Object Sofa(int room, double x, double z, int color) {
  return MakeObject("sofa", room, x, z, 0, 2.0, 0.85, 0.9, color);
}
Object Fridge(int room, double x, double z, int color) {
  return MakeObject("refrigerator", room, x, z, 1, 0.8, 1.8, 0.7, color);
}
Object Table(int room, double x, double z, int color) {
  return MakeObject("table", room, x, z, 0, 1.6, 0.75, 0.9, color);
}
Object Chair(int room, double x, double z, int color) {
  return MakeObject("chair", room, x, z, 0, 0.45, 0.9, 0.5, color);
}
// An object of `type_name` standing on houses's object `support`.
Object OnTop(const House& h, int support, const std::string& type_name,
             double dx, double size, int color) {
  const Object& s = h.objects[support];
  Object o = MakeObject(type_name, s.room, s.x + dx, s.z, 0, size, size, size,
                        color);
  o.base_y = s.TopY();
  o.support = support;
  return o;
}

// TwoRooms (living room 0, kitchen 1) with a red sofa and a brown table
// holding a blue vase in the living room, and a white fridge in the kitchen.
House Furnished() {
  House h = TwoRooms();
  h.name = "furnished";
  h.objects.push_back(Sofa(0, 2.0, 2.4, kRed));         // 0
  h.objects.push_back(Fridge(1, 7.5, 1.5, kWhite));     // 1
  h.objects.push_back(Table(0, 2.0, 1.0, kBrown));      // 2
  h.objects.push_back(OnTop(h, 2, "vase", 0.3, 0.2, kBlue));  // 3
  return h;
}

// Living room {0,0,4,3}, kitchen {4,0,8,3}, a second kitchen {8,0,12,3}.
House ThreeRooms(RoomType third) {
  House h = EmptyHouse("three_rooms");
  h.rooms.push_back({RoomType::kLivingRoom, {0, 0, 4, 3}});
  h.rooms.push_back({RoomType::kKitchen, {4, 0, 8, 3}});
  h.rooms.push_back({third, {8, 0, 12, 3}});
  h.doors.push_back(MakeDoor(0, 1, 4, 1, 4, 2));
  h.doors.push_back(MakeDoor(1, 2, 8, 1, 8, 2));
  return h;
}

using Key = std::tuple<std::string, std::string, std::string, int, int>;
// (type, text, answer, target_object, target_room) of every question.
std::set<Key> Keys(const std::vector<Question>& qs) {
  std::set<Key> out;
  for (const Question& q : qs)
    out.insert({QuestionTypeName(q.type), q.text, q.answer, q.target_object,
                q.target_room});
  return out;
}

std::vector<const Question*> About(const std::vector<Question>& qs, int obj) {
  std::vector<const Question*> out;
  for (const Question& q : qs)
    if (q.target_object == obj) out.push_back(&q);
  return out;
}

bool HasType(const std::vector<Question>& qs, int obj, QuestionType t) {
  for (const Question& q : qs)
    if (q.target_object == obj && q.type == t) return true;
  return false;
}

TEST(QuestionsTest, FixturesAreValidHouses) {
  EXPECT_NO_THROW(sim::ValidateHouse(Furnished(), "furnished"));
  EXPECT_NO_THROW(
      sim::ValidateHouse(ThreeRooms(RoomType::kKitchen), "three_rooms"));
}

TEST(QuestionsTest, NamesAndSpokenForms) {
  EXPECT_STREQ(sim::ColorName(kRed), "red");
  EXPECT_STREQ(sim::ColorName(kWhite), "white");
  EXPECT_STREQ(sim::ColorName(kBlue), "blue");
  EXPECT_EQ(Spoken("coffee_machine"), "coffee machine");
  EXPECT_EQ(Spoken("living_room"), "living room");
  EXPECT_EQ(Spoken("sofa"), "sofa");
  for (int t = 0; t < kNumQuestionTypes; ++t) {
    QuestionType back;
    ASSERT_TRUE(ParseQuestionType(QuestionTypeName(static_cast<QuestionType>(t)),
                                  &back));
    EXPECT_EQ(static_cast<int>(back), t);
  }
  QuestionType dummy;
  EXPECT_FALSE(ParseQuestionType("counting", &dummy));
  EXPECT_STREQ(QuestionTypeName(QuestionType::kColorRoom), "color_room");
}

TEST(QuestionsTest, EveryTemplateOnAFurnishedHouse) {
  const House h = Furnished();
  const std::vector<Question> qs = CandidateQuestions(h);
  const std::set<Key> want = {
      {"location", "what room is the sofa located in?", "living_room", 0, 0},
      {"color", "what color is the sofa?", "red", 0, 0},
      {"color_room", "what color is the sofa in the living room?", "red", 0, 0},
      {"location", "what room is the refrigerator located in?", "kitchen", 1, 1},
      {"color", "what color is the refrigerator?", "white", 1, 1},
      {"color_room", "what color is the refrigerator in the kitchen?", "white",
       1, 1},
      {"location", "what room is the table located in?", "living_room", 2, 0},
      {"color", "what color is the table?", "brown", 2, 0},
      {"color_room", "what color is the table in the living room?", "brown", 2,
       0},
      {"preposition", "what is on the table?", "vase", 2, 0},
      {"location", "what room is the vase located in?", "living_room", 3, 0},
      {"color", "what color is the vase?", "blue", 3, 0},
      {"color_room", "what color is the vase in the living room?", "blue", 3, 0},
  };
  EXPECT_EQ(Keys(qs), want);
  EXPECT_EQ(qs.size(), want.size());  // no duplicates
  for (const Question& q : qs) {
    EXPECT_EQ(q.house, "furnished");
    EXPECT_EQ(q.id, -1);  // ids are given by the dataset builder
  }
}

TEST(QuestionsTest, ObjectTypeTwiceInTheHouseGetsNoLocationOrColor) {
  House h = Furnished();
  h.objects.push_back(Sofa(1, 6.0, 2.4, kGreen));  // 4: a second sofa
  const std::vector<Question> qs = CandidateQuestions(h);
  for (int sofa : {0, 4}) {
    EXPECT_FALSE(HasType(qs, sofa, QuestionType::kLocation)) << sofa;
    EXPECT_FALSE(HasType(qs, sofa, QuestionType::kColor)) << sofa;
  }
  // Each is still the only sofa of its room, and both room types are unique.
  const std::set<Key> keys = Keys(qs);
  EXPECT_TRUE(keys.count({"color_room", "what color is the sofa in the living room?",
                          "red", 0, 0}));
  EXPECT_TRUE(keys.count({"color_room", "what color is the sofa in the kitchen?",
                          "green", 4, 1}));
  // The other objects are not affected.
  EXPECT_TRUE(HasType(qs, 1, QuestionType::kLocation));
  EXPECT_TRUE(HasType(qs, 3, QuestionType::kColor));
}

TEST(QuestionsTest, ColorRoomNeedsAUniqueObjectInARoomOfAUniqueType) {
  // Chairs in the living room, the kitchen and a second kitchen.
  House h = ThreeRooms(RoomType::kKitchen);
  h.objects.push_back(Chair(0, 2.0, 1.5, kRed));
  h.objects.push_back(Chair(1, 6.0, 1.5, kBlue));
  h.objects.push_back(Chair(2, 10.0, 1.5, kYellow));
  std::vector<Question> qs = CandidateQuestions(h);
  // Only "the living room" names one room.
  EXPECT_EQ(Keys(qs),
            (std::set<Key>{{"color_room", "what color is the chair in the living room?",
                            "red", 0, 0}}));

  // With the third room a bedroom, "the kitchen" names one room too.
  h.rooms[2].type = RoomType::kBedroom;
  qs = CandidateQuestions(h);
  EXPECT_EQ(Keys(qs),
            (std::set<Key>{
                {"color_room", "what color is the chair in the living room?", "red", 0, 0},
                {"color_room", "what color is the chair in the kitchen?", "blue", 1, 1},
                {"color_room", "what color is the chair in the bedroom?", "yellow", 2, 2},
            }));

  // Two chairs in one room: neither is "the chair in the kitchen".
  h.objects.push_back(Chair(1, 5.0, 1.0, kGreen));
  qs = CandidateQuestions(h);
  EXPECT_FALSE(HasType(qs, 1, QuestionType::kColorRoom));
  EXPECT_FALSE(HasType(qs, 3, QuestionType::kColorRoom));
  EXPECT_TRUE(HasType(qs, 0, QuestionType::kColorRoom));
  EXPECT_TRUE(HasType(qs, 2, QuestionType::kColorRoom));
}

TEST(QuestionsTest, PrepositionNeedsExactlyOneObjectOnTop) {
  House h = Furnished();
  h.objects.push_back(OnTop(h, 2, "fruit_bowl", -0.4, 0.3, kGreen));  // 4
  const std::vector<Question> qs = CandidateQuestions(h);
  for (const Question& q : qs) EXPECT_NE(q.type, QuestionType::kPreposition) << q.text;
  // The two items on the table are still asked about.
  EXPECT_TRUE(HasType(qs, 3, QuestionType::kColor));
  EXPECT_TRUE(HasType(qs, 4, QuestionType::kLocation));
  // Nothing stands on the sofa.
  EXPECT_FALSE(HasType(qs, 0, QuestionType::kPreposition));
}

TEST(QuestionsTest, PrepositionInARoomWhenTheSupportIsNotUniqueInTheHouse) {
  House h = TwoRooms();
  h.objects.push_back(Table(0, 2.0, 1.5, kBrown));  // 0
  h.objects.push_back(Table(1, 6.0, 1.5, kWhite));  // 1
  h.objects.push_back(OnTop(h, 1, "vase", 0.0, 0.2, kRed));  // 2
  const std::vector<Question> qs = CandidateQuestions(h);
  const std::set<Key> keys = Keys(qs);
  EXPECT_TRUE(keys.count(
      {"preposition", "what is on the table in the kitchen?", "vase", 1, 1}));
  for (const Question& q : qs) EXPECT_NE(q.text, "what is on the table?");
  EXPECT_FALSE(HasType(qs, 0, QuestionType::kPreposition));
}

TEST(QuestionsTest, TinyObjectsAreNeverAskedAbout) {
  // Plates (the one plural name), a kettle and a toy: all tiny in the
  // catalogue.
  const auto& cat = sim::ObjectCatalog();
  for (const char* name : {"plates", "kettle", "toy", "pan"}) {
    ASSERT_GE(sim::ObjectTypeId(name), 0) << name;
    EXPECT_TRUE(cat[sim::ObjectTypeId(name)].tiny) << name;
  }
  House h = TwoRooms();
  h.objects.push_back(Table(1, 6.0, 1.5, kBrown));                // 0
  h.objects.push_back(OnTop(h, 0, "plates", 0.0, 0.24, kWhite));  // 1
  h.objects.push_back(MakeObject("toy", 0, 2.0, 1.5, 0, 0.25, 0.3, 0.2, kRed));
  h.objects.push_back(MakeObject("kettle", 1, 5.0, 0.5, 0, 0.22, 0.24, 0.16, kRed));
  ASSERT_NO_THROW(sim::ValidateHouse(h, h.name));
  const std::vector<Question> qs = CandidateQuestions(h);
  for (int tiny : {1, 2, 3}) EXPECT_TRUE(About(qs, tiny).empty()) << tiny;
  for (const Question& q : qs) {
    EXPECT_EQ(q.text.find("what color are"), std::string::npos) << q.text;
    EXPECT_EQ(q.text.find("plates"), std::string::npos) << q.text;
  }
  // The table they stand on is asked about, and plates may be an answer.
  EXPECT_TRUE(Keys(qs).count(
      {"preposition", "what is on the table?", "plates", 0, 1}));
}

TEST(QuestionsTest, BlacklistsRemoveTheListedTypes) {
  const House furnished = Furnished();
  QuestionRules rules;
  rules.location_blacklist = {"sofa"};
  rules.color_blacklist = {"refrigerator"};
  rules.preposition_blacklist = {"table"};
  const std::vector<Question> qs = CandidateQuestions(furnished, rules);
  EXPECT_FALSE(HasType(qs, 0, QuestionType::kLocation));
  EXPECT_TRUE(HasType(qs, 0, QuestionType::kColor));
  EXPECT_TRUE(HasType(qs, 0, QuestionType::kColorRoom));
  EXPECT_TRUE(HasType(qs, 1, QuestionType::kLocation));
  EXPECT_FALSE(HasType(qs, 1, QuestionType::kColor));
  EXPECT_FALSE(HasType(qs, 1, QuestionType::kColorRoom));
  EXPECT_FALSE(HasType(qs, 2, QuestionType::kPreposition));
  EXPECT_TRUE(HasType(qs, 2, QuestionType::kColor));
  EXPECT_EQ(qs.size(), 13u - 4u);

  // The default rules: rugs have no location question, mirrors no colour,
  // wall lamps neither.
  House h = TwoRooms();
  h.objects.push_back(MakeObject("rug", 0, 2.0, 1.5, 0, 2.0, 0.01, 1.4, kRed));
  Object mirror = MakeObject("mirror", 1, 6.0, 0.1, 0, 0.6, 0.9, 0.04, kWhite);
  mirror.base_y = 1.0;
  h.objects.push_back(mirror);
  Object lamp = MakeObject("wall_lamp", 1, 7.0, 0.1, 0, 0.2, 0.3, 0.18, kYellow);
  lamp.base_y = 1.8;
  h.objects.push_back(lamp);
  ASSERT_NO_THROW(sim::ValidateHouse(h, h.name));
  const std::vector<Question> d = CandidateQuestions(h);
  EXPECT_FALSE(HasType(d, 0, QuestionType::kLocation));
  EXPECT_TRUE(HasType(d, 0, QuestionType::kColor));
  EXPECT_TRUE(HasType(d, 1, QuestionType::kLocation));
  EXPECT_FALSE(HasType(d, 1, QuestionType::kColor));
  EXPECT_FALSE(HasType(d, 1, QuestionType::kColorRoom));
  EXPECT_TRUE(About(d, 2).empty());
  // With empty rules every one of them is asked about.
  const std::vector<Question> all =
      CandidateQuestions(h, QuestionRules{{}, {}, {}});
  EXPECT_TRUE(HasType(all, 0, QuestionType::kLocation));
  EXPECT_TRUE(HasType(all, 1, QuestionType::kColor));
  EXPECT_EQ(About(all, 2).size(), 3u);
}

TEST(QuestionsTest, NormalisedEntropy) {
  EXPECT_EQ(NormalisedEntropy({}), 0);
  EXPECT_EQ(NormalisedEntropy({"red"}), 0);
  EXPECT_EQ(NormalisedEntropy({"red", "red", "red", "red"}), 0);
  EXPECT_NEAR(NormalisedEntropy({"red", "blue"}), 1.0, 1e-12);
  EXPECT_NEAR(NormalisedEntropy({"red", "blue", "red", "blue"}), 1.0, 1e-12);
  EXPECT_NEAR(NormalisedEntropy({"a", "b", "c"}), 1.0, 1e-12);
  // -(3/4 log2 3/4 + 1/4 log2 1/4) = 0.811278...
  EXPECT_NEAR(NormalisedEntropy({"a", "a", "a", "b"}), 0.8113, 1e-3);
  EXPECT_NEAR(NormalisedEntropy({"b", "a", "a", "a"}), 0.8112781, 1e-6);
  // Three answers: base 3. {a,a,b,c}: -(1/2 log3 1/2 + 2 * 1/4 log3 1/4).
  const double want = -(0.5 * std::log(0.5) + 0.5 * std::log(0.25)) / std::log(3.0);
  EXPECT_NEAR(NormalisedEntropy({"a", "a", "b", "c"}), want, 1e-12);
}

Question Q(const std::string& house, const std::string& text,
           const std::string& answer) {
  Question q;
  q.house = house;
  q.text = text;
  q.answer = answer;
  return q;
}

TEST(QuestionsTest, EntropyFilter) {
  std::vector<Question> table;
  // In 3 houses with varied answers: too few houses.
  table.push_back(Q("h1", "three houses", "red"));
  table.push_back(Q("h2", "three houses", "blue"));
  table.push_back(Q("h3", "three houses", "green"));
  // In 5 houses, always the same answer: entropy 0.
  for (int i = 1; i <= 5; ++i)
    table.push_back(Q("h" + std::to_string(i), "same answer", "kitchen"));
  // In 5 houses with varied answers: kept.
  const char* varied[5] = {"red", "blue", "red", "green", "blue"};
  for (int i = 1; i <= 5; ++i)
    table.push_back(Q("h" + std::to_string(i), "varied", varied[i - 1]));
  // 5 questions but in only 2 distinct houses: houses count, not questions.
  for (int i = 0; i < 5; ++i)
    table.push_back(Q(i % 2 ? "h1" : "h2", "two houses", i % 2 ? "red" : "blue"));
  // In 4 houses, {a, a, a, b}: entropy 0.811.
  for (int i = 1; i <= 4; ++i)
    table.push_back(Q("h" + std::to_string(i), "skewed", i == 4 ? "b" : "a"));

  const std::vector<Question> kept = EntropyFilter(table, 0.5, 4);
  std::vector<std::string> got;
  for (const Question& q : kept) got.push_back(q.text + "/" + q.house + "/" + q.answer);
  const std::vector<std::string> want = {
      "varied/h1/red", "varied/h2/blue",   "varied/h3/red", "varied/h4/green",
      "varied/h5/blue", "skewed/h1/a",     "skewed/h2/a",   "skewed/h3/a",
      "skewed/h4/b"};
  EXPECT_EQ(got, want);

  // A stricter entropy drops the skewed string; fewer houses keep the
  // three-house one.
  std::set<std::string> texts;
  for (const Question& q : EntropyFilter(table, 0.85, 3)) texts.insert(q.text);
  EXPECT_EQ(texts, (std::set<std::string>{"varied", "three houses"}));
  EXPECT_TRUE(EntropyFilter({}, 0.5, 4).empty());
}

TEST(VocabTest, Tokenize) {
  EXPECT_EQ(Tokenize("What color is the sofa?"),
            (std::vector<std::string>{"what", "color", "is", "the", "sofa"}));
  EXPECT_EQ(Tokenize("what is on the coffee_machine, in the Living Room."),
            (std::vector<std::string>{"what", "is", "on", "the", "coffee_machine",
                                      "in", "the", "living", "room"}));
  EXPECT_TRUE(Tokenize(" ?? ").empty());
  // Non-ASCII words stay whole and are reported unknown, not split or dropped.
  EXPECT_EQ(Tokenize("What color is the Caf\xc3\xa9 sofa?"),
            (std::vector<std::string>{"what", "color", "is", "the", "caf\xc3\xa9", "sofa"}));
  const Vocabulary v = Vocabulary::Build({"what color is the sofa"});
  std::vector<std::string> unknown;
  v.Encode("what color is the \xc3\xa9tag\xc3\xa8re?", &unknown);
  EXPECT_EQ(unknown, (std::vector<std::string>{"\xc3\xa9tag\xc3\xa8re"}));
}

TEST(VocabTest, SpecialsSortedWordsAndEncode) {
  const Vocabulary v = Vocabulary::Build(
      {"what room is the sofa located in?", "What color is the sofa?"});
  const std::vector<std::string> words = {"color", "in",   "is",  "located",
                                          "room",  "sofa", "the", "what"};
  ASSERT_EQ(v.size(), 4 + static_cast<int>(words.size()));
  EXPECT_EQ(v.Token(0), "<NULL>");
  EXPECT_EQ(v.Token(1), "<START>");
  EXPECT_EQ(v.Token(2), "<END>");
  EXPECT_EQ(v.Token(3), "<UNK>");
  EXPECT_EQ(Vocabulary::kNull, 0);
  EXPECT_EQ(Vocabulary::kStart, 1);
  EXPECT_EQ(Vocabulary::kEnd, 2);
  EXPECT_EQ(Vocabulary::kUnk, 3);
  for (size_t i = 0; i < words.size(); ++i) {
    EXPECT_EQ(v.Token(4 + static_cast<int>(i)), words[i]);
    EXPECT_EQ(v.Id(words[i]), 4 + static_cast<int>(i));
  }
  EXPECT_EQ(v.Id("zebra"), Vocabulary::kUnk);

  std::vector<std::string> unknown;
  const std::vector<int> ids = v.Encode("What color is the zebra, the piano?", &unknown);
  EXPECT_EQ(ids, (std::vector<int>{1, v.Id("what"), v.Id("color"), v.Id("is"),
                                   v.Id("the"), 3, v.Id("the"), 3, 2}));
  EXPECT_EQ(unknown, (std::vector<std::string>{"zebra", "piano"}));
  unknown.clear();
  EXPECT_EQ(v.Encode("what color is the sofa?", &unknown),
            (std::vector<int>{1, v.Id("what"), v.Id("color"), v.Id("is"),
                              v.Id("the"), v.Id("sofa"), 2}));
  EXPECT_TRUE(unknown.empty());
  EXPECT_EQ(v.Encode("zebra"), (std::vector<int>{1, 3, 2}));  // no out-param
  EXPECT_EQ(v.Encode(""), (std::vector<int>{1, 2}));
}

TEST(VocabTest, JsonRoundTripAndValidation) {
  const Vocabulary v =
      Vocabulary::Build({"what color is the sofa?", "what is on the table?"});
  const Json j = v.ToJson();
  const Vocabulary back = Vocabulary::FromJson(JsonReader(j, "vocab.json"));
  ASSERT_EQ(back.size(), v.size());
  for (int i = 0; i < v.size(); ++i) EXPECT_EQ(back.Token(i), v.Token(i));
  EXPECT_EQ(back.ToJson(), j);
  EXPECT_EQ(back.Id("table"), v.Id("table"));

  auto expect_rejected = [](const Json& bad, const std::string& what) {
    try {
      Vocabulary::FromJson(JsonReader(bad, "vocab.json"));
      ADD_FAILURE() << "accepted " << bad.dump();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("vocab.json"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  Json first_not_null = j;
  first_not_null[0] = "<PAD>";
  expect_rejected(first_not_null, "<NULL>");
  expect_rejected(Json::array({"<NULL>", "<START>"}), "<END>");
  Json dup = j;
  dup.push_back("sofa");
  expect_rejected(dup, "duplicate");
  expect_rejected(Json::object(), "array");

  const AnswerSet a = AnswerSet::Build({"red", "kitchen", "red", "blue"});
  ASSERT_EQ(a.size(), 3);
  EXPECT_EQ(a.Answer(0), "blue");
  EXPECT_EQ(a.Id("red"), 2);
  EXPECT_EQ(a.Id("zebra"), -1);
  const Json aj = a.ToJson();
  const AnswerSet ab = AnswerSet::FromJson(JsonReader(aj, "vocab.json"));
  EXPECT_EQ(ab.ToJson(), aj);
  EXPECT_EQ(ab.Id("kitchen"), 1);
  EXPECT_THROW(AnswerSet::FromJson(JsonReader(Json::array({"red", "red"}), "v")),
               InputError);
}

// Typed questions (nmc ask): matched against the templates after the
// replacements, resolved in a house with its ground truth or a reason.
TEST(TypedQuestionTest, MatchesTheTemplatesThroughSynonymsAndForms) {
  TypedQuestion q = ParseTypedQuestion("What colour is the fridge?");
  ASSERT_TRUE(q.matched);
  EXPECT_EQ(q.type, QuestionType::kColor);
  EXPECT_EQ(q.text, "what color is the refrigerator?");
  EXPECT_EQ(q.replaced.size(), 2u);
  q = ParseTypedQuestion("where is the piano?");
  ASSERT_TRUE(q.matched);
  EXPECT_EQ(q.type, QuestionType::kLocation);
  EXPECT_EQ(q.text, "what room is the piano located in?");
  q = ParseTypedQuestion("what's on the table in the lounge");
  ASSERT_TRUE(q.matched);
  EXPECT_EQ(q.type, QuestionType::kPreposition);
  EXPECT_EQ(q.room_type, static_cast<int>(RoomType::kLivingRoom));
  EXPECT_TRUE(ParseTypedQuestion("what color is the sofa in the living room?").matched);
  // A replacement's own full phrase is left alone.
  for (const char* full : {"what color is the bunker bed?", "what color is the wardrobe cabinet?",
                           "what color is the pedestal fan in the laundry room?",
                           "what is on the table in the dining room?"}) {
    q = ParseTypedQuestion(full);
    EXPECT_TRUE(q.matched) << full;
    EXPECT_EQ(q.text, full);
    EXPECT_TRUE(q.replaced.empty()) << full;
  }
  EXPECT_EQ(ParseTypedQuestion("what colour is the bed?").text, "what color is the bunker bed?");
  EXPECT_TRUE(ParseTypedQuestion("which room is the table in").matched);
  // Outside every template: refused with the nearest phrasings.
  q = ParseTypedQuestion("is there a bed in the bedroom?");
  EXPECT_FALSE(q.matched);
  EXPECT_EQ(q.nearest.size(), 3u);
  EXPECT_FALSE(ParseTypedQuestion("what color is the zeppelin?").matched);
  // A misspelt word is nearest its own word, not any other one-word change.
  q = ParseTypedQuestion("what color is the sofaa?");
  ASSERT_FALSE(q.matched);
  ASSERT_FALSE(q.nearest.empty());
  EXPECT_EQ(q.nearest.front(), "what color is the sofa?");
  q = ParseTypedQuestion("where is the refrigeratr");
  ASSERT_FALSE(q.nearest.empty());
  EXPECT_EQ(q.nearest.front(), "what room is the refrigerator located in?");
  // Common names for the catalogue's objects.
  EXPECT_EQ(ParseTypedQuestion("what color is the tv?").text, "what color is the tv stand?");
  EXPECT_EQ(ParseTypedQuestion("where is the television").text, "what room is the tv stand located in?");
  EXPECT_EQ(ParseTypedQuestion("what color is the tv stand?").text, "what color is the tv stand?");
  EXPECT_EQ(ParseTypedQuestion("what color is the bunk bed?").text, "what color is the bunker bed?");
}

TEST(TypedQuestionTest, ResolvesInTheHouseOrSaysWhyNot) {
  House h = Furnished();
  TypedResolution r = ResolveTypedQuestion(ParseTypedQuestion("what colour is the couch?"), h);
  ASSERT_TRUE(r.resolved) << r.why;
  EXPECT_EQ(r.question.answer, "red");
  EXPECT_EQ(r.question.target_object, 0);
  r = ResolveTypedQuestion(ParseTypedQuestion("where is the fridge"), h);
  ASSERT_TRUE(r.resolved) << r.why;
  EXPECT_EQ(r.question.answer, "kitchen");
  r = ResolveTypedQuestion(ParseTypedQuestion("what is on the table?"), h);
  ASSERT_TRUE(r.resolved) << r.why;
  EXPECT_EQ(r.question.answer, "vase");
  r = ResolveTypedQuestion(ParseTypedQuestion("where is the piano?"), h);
  EXPECT_FALSE(r.resolved);
  EXPECT_EQ(r.why, "this house has no piano");
  r = ResolveTypedQuestion(ParseTypedQuestion("what color is the sofa in the kitchen?"), h);
  EXPECT_FALSE(r.resolved);
  EXPECT_NE(r.why.find("the kitchen has no sofa"), std::string::npos) << r.why;
  r = ResolveTypedQuestion(ParseTypedQuestion("what color is the sofa in the office?"), h);
  EXPECT_EQ(r.why, "this house has no office");
  h.objects.push_back(Sofa(1, 6.0, 2.4, kGreen));
  r = ResolveTypedQuestion(ParseTypedQuestion("what color is the sofa?"), h);
  EXPECT_FALSE(r.resolved);
  EXPECT_NE(r.why.find("has 2 sofas"), std::string::npos) << r.why;
  r = ResolveTypedQuestion(ParseTypedQuestion("what color is the sofa in the kitchen?"), h);
  ASSERT_TRUE(r.resolved) << r.why;
  EXPECT_EQ(r.question.answer, "green");
  r = ResolveTypedQuestion(ParseTypedQuestion("what color is the toy?"), h);
  EXPECT_NE(r.why.find("too small"), std::string::npos) << r.why;
}

}  // namespace
}  // namespace nmc::eqa

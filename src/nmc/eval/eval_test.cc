// Tests of the PACMAN split of a known action sequence, metrics on
// hand-made traces, traces' files, row labels and the demo's episode
// flags (the executors: executor_test.cc; behaviour cloning:
// bc_clone_test.cc).

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "nmc/agent/decompose.h"
#include "nmc/core/file_io.h"
#include "nmc/core/test_files.h"
#include "nmc/eqa/dataset.h"
#include "nmc/eval/demo.h"
#include "nmc/eval/episode_render.h"
#include "nmc/eval/evaluate.h"
#include "nmc/expert/lifting.h"
#include "nmc/nn/policy.h"
#include "nmc/nn/test_util.h"
#include "nmc/sim/test_houses.h"
#include "nmc/task/metrics.h"
#include "nmc/task/table1.h"
#include "nmc/task/trace.h"

namespace nmc::eval {
namespace {

namespace fs = std::filesystem;
using namespace nn::testing;
using namespace sim::testing;
using task::Average;
using task::EpisodeColumn;
using task::EpisodeColumnFromJson;
using task::EpisodeColumnToJson;
using task::LoadTraces;
using task::MetricIntervals;
using task::OrderedSequenceIou;
using task::PairedComparison;
using task::SaveTraces;
using task::ScoreEpisode;
using task::SequenceIou;
using task::TargetDistance;

std::string Scratch(const std::string& name) {
  return nmc::testing::FreshDir("nmc_eval_test", name);
}


// --- PACMAN split ----------------------------------------------------------

// Row labels give traces file names: two labels of one name are refused
// before any episode runs, as are names that are empty or too long.
TEST(RowLabelsTest, LabelsThatShareATracesFileAreRefused) {
  EXPECT_EQ(RowSlug("Run A+B"), RowSlug("run a b"));
  Json table = {{"rows", {{"Run A+B", Json::object()}, {"nmc", Json::object()}}}};
  EXPECT_NO_THROW(CheckRowLabels(table, {"Run A+B"}, "t/table1.json", "--label"));  // a rerun
  EXPECT_NO_THROW(CheckRowLabels(table, {"PACMAN (BC)"}, "t/table1.json", "--label"));
  ExpectInputError([&] { CheckRowLabels(table, {"run a b"}, "t/table1.json", "--label"); },
                   {"--label", "run a b", "Run A+B", "traces_run_a_b.json", "t/table1.json"});
  ExpectInputError([&] { CheckRowLabels(table, {"NMC"}, "t/table1.json", "--label"); }, {"'nmc'"});
  ExpectInputError([&] { CheckRowLabels(Json::object(), {"pacman", "pacman"}, "t", "--model"); },
                   {"--model", "two rows"});
  ExpectInputError([&] { CheckRowLabels(Json::object(), {"+++"}, "t", "--label"); }, {"empty file name"});
  ExpectInputError([&] { CheckRowLabels(Json::object(), {std::string(300, 'a')}, "t", "--label"); },
                   {"too long"});
}

TEST(PacmanSplitTest, KnownSequence) {
  // fwd x7 (5 + 2), left, right x2, stop.
  const std::vector<int> a = {0, 0, 0, 0, 0, 0, 0, 1, 2, 2, 3};
  const agent::PacmanDecisions d = agent::SplitPacman(a, 5);
  EXPECT_EQ(d.plan_pose, (std::vector<int>{0, 5, 7, 8, 10}));
  EXPECT_EQ(d.plan_action, (std::vector<int>{0, 0, 1, 2, 3}));
  EXPECT_EQ(d.ctrl_pose, (std::vector<int>{1, 2, 3, 4, 6, 7, 8, 9, 10}));
  const int C = nn::kControllerContinue, S = nn::kControllerStop;
  // After the fifth forward control returns without a controller call.
  EXPECT_EQ(d.ctrl_target, (std::vector<int>{C, C, C, C, C, S, S, C, S}));
  EXPECT_EQ(d.ctrl_parent, (std::vector<int>{0, 0, 0, 0, 1, 1, 2, 3, 3}));
  EXPECT_EQ(d.ctrl_action, (std::vector<int>{0, 0, 0, 0, 0, 0, 1, 2, 2}));
}

TEST(PacmanSplitTest, RepeatLimitOfOneNeedsNoController) {
  const agent::PacmanDecisions d = agent::SplitPacman({0, 0, 1, 3}, 1);
  EXPECT_EQ(d.plan_pose, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_TRUE(d.ctrl_pose.empty());
}

// --- Metrics on hand-made traces -----------------------------------------------

TEST(MetricsTest, SequenceIou) {
  EXPECT_DOUBLE_EQ(SequenceIou({0, 52, 3, 1}, {0, 3, 1}), 0.75);
  EXPECT_DOUBLE_EQ(SequenceIou({}, {}), 1.0);
  EXPECT_DOUBLE_EQ(SequenceIou({0, 0}, {0}), 0.5);
  EXPECT_DOUBLE_EQ(SequenceIou({2, 3}, {4, 5}), 0.0);
  EXPECT_DOUBLE_EQ(SequenceIou({0, 3, 1}, {1, 3, 0}), 1.0);  // order-free
}

class TwoRoomMetrics : public ::testing::Test {
 protected:
  void SetUp() override {
    house_ = sim::testing::TwoRooms();
    house_.objects.push_back(
        MakeObject("table", 1, 6.0, 1.5, 0, 1.2, 0.75, 0.8, sim::ParseColor("brown")));
    nav_ = std::make_unique<sim::NavMap>(house_, sim::AgentConfig{});
    rec_.question.target_object = 0;
    rec_.question.target_room = 1;
    rec_.target.pose = {6.0, 2.4, 30};
  }
  Trace Walk(std::vector<sim::Pose> poses, bool stopped) {
    Trace t;
    t.poses = std::move(poses);
    t.actions.assign(t.poses.size() - 1, 0);
    t.stopped = stopped;
    t.truth_rank = 2;
    return t;
  }
  sim::House house_;
  std::unique_ptr<sim::NavMap> nav_;
  eqa::QuestionRecord rec_;
};

TEST_F(TwoRoomMetrics, TowardsTheTargetAndAway) {
  const TargetDistance dist(*nav_, rec_);
  // Room 0 -> room 1, ending near the target.
  const EpisodeMetrics in =
      ScoreEpisode(house_, rec_, dist, Walk({{2, 1.5, 0}, {3.5, 1.5, 0}, {5.5, 2.2, 0}}, true));
  EXPECT_GT(in.d_delta, 2.0);
  EXPECT_TRUE(in.entered_room);
  EXPECT_TRUE(in.reached_room);
  EXPECT_TRUE(in.stopped);
  EXPECT_FALSE(in.correct);
  EXPECT_DOUBLE_EQ(in.reciprocal_rank, 0.5);
  EXPECT_NEAR(in.d_delta, in.d0 - in.dT, 1e-12);
  // Into room 1 and back out: entered, not reached; further than at the start.
  const EpisodeMetrics out = ScoreEpisode(
      house_, rec_, dist, Walk({{3.5, 1.5, 0}, {5.5, 1.5, 0}, {3.5, 1.5, 0}, {1.0, 1.0, 0}}, false));
  EXPECT_LT(out.d_delta, 0);
  EXPECT_TRUE(out.entered_room);
  EXPECT_FALSE(out.reached_room);
  EXPECT_LT(out.d_min, out.d0);
  // Never left room 0.
  const EpisodeMetrics stay = ScoreEpisode(house_, rec_, dist, Walk({{1, 1, 0}, {1.5, 1, 0}}, true));
  EXPECT_FALSE(stay.entered_room);
  const MetricMeans m = Average({in, out, stay});
  EXPECT_NEAR(m.r_e, 200.0 / 3, 1e-9);
  EXPECT_NEAR(m.r_T, 100.0 / 3, 1e-9);
  EXPECT_NEAR(m.stop, 200.0 / 3, 1e-9);
}

TEST(TraceTest, JsonRoundTripAndDamage) {
  Trace t;
  t.agent = "nmc";
  t.question_id = 7;
  t.house = "h";
  t.question = "what color is the sofa?";
  t.truth = "red";
  t.poses = {{1.25, 2.5, 3}, {1.75, 2.5, 3}, {1.75, 2.5, 4}};
  t.actions = {0, 2};
  t.collisions = {};
  t.subgoals = {{52, 0, 1}, {2, 1, 2}};
  t.stopped = true;
  t.answer_poses = t.poses;
  t.answer = "red";
  t.truth_rank = 1;
  t.top_answers = {{"red", 0.75}, {"blue", 0.25}};
  const std::string dir = Scratch("trace");
  SaveTraces(dir + "/t.json", {t});
  const std::vector<Trace> back = LoadTraces(dir + "/t.json");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].ToJson(), t.ToJson());
  Json j = t.ToJson();
  j["actions"] = {0, 7};
  SaveJsonFile(dir + "/bad.json", {{"format", "nmc-traces"}, {"version", 1}, {"traces", {j}}});
  ExpectInputError([&] { LoadTraces(dir + "/bad.json"); }, {"bad.json", "actions"});
  j = t.ToJson();
  j["poses"].erase(0);
  SaveJsonFile(dir + "/bad2.json", {{"format", "nmc-traces"}, {"version", 1}, {"traces", {j}}});
  ExpectInputError([&] { LoadTraces(dir + "/bad2.json"); }, {"bad2.json", "poses"});
  // Subgoal ids out of range are input errors (they were internal check
  // failures where a name was looked up).
  for (int bad : {1000000, -5}) {
    j = t.ToJson();
    j["subgoals"][0][0] = bad;
    SaveJsonFile(dir + "/bad3.json", {{"format", "nmc-traces"}, {"version", 1}, {"traces", {j}}});
    ExpectInputError([&] { LoadTraces(dir + "/bad3.json"); }, {"bad3.json", "subgoals"});
  }
  // The spawn label and the collision indices are range-checked too.
  j = t.ToJson();
  j["k"] = -1;
  SaveJsonFile(dir + "/bad4.json", {{"format", "nmc-traces"}, {"version", 1}, {"traces", {j}}});
  ExpectInputError([&] { LoadTraces(dir + "/bad4.json"); }, {"bad4.json", "k"});
  j = t.ToJson();
  j["collisions"] = {static_cast<int>(t.actions.size())};
  SaveJsonFile(dir + "/bad5.json", {{"format", "nmc-traces"}, {"version", 1}, {"traces", {j}}});
  ExpectInputError([&] { LoadTraces(dir + "/bad5.json"); }, {"bad5.json", "collisions"});
  // Answer poses hold coordinates a house can have and a heading index.
  for (const Json& bad : {Json{1e308, 0.0, 0}, Json{0.0, 0.0, -1}}) {
    j = t.ToJson();
    j["answer_poses"] = {bad};
    SaveJsonFile(dir + "/bad6.json", {{"format", "nmc-traces"}, {"version", 1}, {"traces", {j}}});
    ExpectInputError([&] { LoadTraces(dir + "/bad6.json"); }, {"bad6.json", "answer_poses"});
  }
  // The dataset a file records comes back; QuestionOfTrace checks it.
  std::string recorded;
  SaveTraces(dir + "/d.json", {t}, "abc123");
  LoadTraces(dir + "/d.json", &recorded);
  EXPECT_EQ(recorded, "abc123");
  // Traces drawn on the wrong dataset's house are refused.
  eqa::Dataset d;
  d.checksum = "abc123";
  eqa::QuestionRecord r;
  r.question.id = 7;
  r.question.house = "h";
  r.question.text = t.question;
  d.questions.push_back(r);
  EXPECT_EQ(&QuestionOfTrace(d, recorded, t, "d.json"), &d.questions[0]);
  EXPECT_NO_THROW(QuestionOfTrace(d, "", t, "old.json"));  // files before the record
  ExpectInputError([&] { QuestionOfTrace(d, "fff", t, "d.json"); }, {"d.json", "another dataset"});
  Trace moved = t;
  moved.question = "what color is the bed?";
  ExpectInputError([&] { QuestionOfTrace(d, recorded, moved, "d.json"); }, {"question 7", "bed"});
  moved = t;
  moved.question_id = 8;
  ExpectInputError([&] { QuestionOfTrace(d, recorded, moved, "d.json"); }, {"question 8"});
}



TEST(MetricsTest, OrderedIouPenalisesAnotherOrder) {
  EXPECT_DOUBLE_EQ(OrderedSequenceIou({}, {}), 1);
  EXPECT_DOUBLE_EQ(OrderedSequenceIou({1, 2, 3}, {1, 2, 3}), 1);
  // Same multiset, reversed: LCS 1 of 3 + 3 - 1.
  EXPECT_DOUBLE_EQ(OrderedSequenceIou({1, 2, 3}, {3, 2, 1}), 0.2);
  EXPECT_DOUBLE_EQ(SequenceIou({1, 2, 3}, {3, 2, 1}), 1);
  // One missing: LCS 2 of 3 + 2 - 2.
  EXPECT_DOUBLE_EQ(OrderedSequenceIou({1, 2, 3}, {1, 3}), 2.0 / 3);
}

Json HandRow(const std::vector<int>& questions, const std::vector<double>& dT,
             const std::vector<int>& correct) {
  EpisodeColumn c;
  c.question = questions;
  for (size_t i = 0; i < dT.size(); ++i) {
    EpisodeMetrics m;
    m.dT = dT[i];
    m.correct = correct[i];
    c.metrics.push_back(m);
  }
  Json col = Average(c.metrics).ToJson();
  col["ci95"] = MetricIntervals(c);
  col["episodes"] = EpisodeColumnToJson(c);
  return {{"T-30", col}};
}

TEST(MetricsTest, PairedComparisonMatchesEpisodesByQuestion) {
  // b's episodes are in another order and one question only a has; a is
  // 1 m closer on every shared question and right on one more of them.
  const Json a = HandRow({1, 2, 3, 4}, {1, 2, 3, 9}, {1, 1, 0, 0});
  const Json b = HandRow({3, 2, 1}, {4, 3, 2}, {0, 1, 0});
  const Json cmp = PairedComparison(JsonReader(a, "a"), JsonReader(b, "b"));
  const Json& c = cmp["T-30"];
  EXPECT_EQ(c["pairs"].get<int>(), 3);
  EXPECT_DOUBLE_EQ(c["dT"]["mean"].get<double>(), -1);
  EXPECT_DOUBLE_EQ(c["dT"]["lo"].get<double>(), -1);
  EXPECT_DOUBLE_EQ(c["dT"]["hi"].get<double>(), -1);
  EXPECT_DOUBLE_EQ(c["dT"]["p_not_above"].get<double>(), 1);
  EXPECT_NEAR(c["accuracy"]["mean"].get<double>(), 100.0 / 3, 1e-9);
  // The per-episode values survive the JSON round trip.
  const EpisodeColumn back = EpisodeColumnFromJson(JsonReader(a["T-30"]["episodes"], "a"));
  EXPECT_EQ(back.question, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(back.metrics[3].dT, 9);
  EXPECT_TRUE(back.metrics[0].correct);
  // Rows without per-episode values, or with none shared, are input errors.
  Json bare = a;
  bare["T-30"].erase("episodes");
  EXPECT_THROW(PairedComparison(JsonReader(bare, "a"), JsonReader(b, "b")), InputError);
  const Json other = HandRow({7}, {1}, {1});
  EXPECT_THROW(PairedComparison(JsonReader(a, "a"), JsonReader(other, "c")), InputError);
}

// The demo page's flags: stuck, the action cap, an answer away from the
// target.
TEST(DemoTest, EpisodeFlagsSayWhatWentWrong) {
  Trace t;
  t.poses.assign(1, {1, 1, 0});
  for (int i = 0; i < 25; ++i) t.poses.push_back({1, 1, i % 40});  // turning in place
  t.poses.push_back({1.5, 1, 0});
  t.stopped = false;
  t.answer = "red";
  t.truth = "blue";
  EpisodeMetrics m;
  m.reached_room = false;
  const std::vector<std::string> f = EpisodeFlags(t, m, true);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0], "stuck (25 actions without moving)");
  EXPECT_EQ(f[1], "hit the action cap");
  t.stopped = true;
  EXPECT_EQ(EpisodeFlags(t, m, true).back(), "answered away from the target");
  // A right answer is not stuck; from outside the target's room it is lucky.
  t.truth = "red";
  EXPECT_EQ(EpisodeFlags(t, m, true), (std::vector<std::string>{"lucky: right from outside the target's room"}));
  m.reached_room = true;
  EXPECT_TRUE(EpisodeFlags(t, m, true).empty());
  t.truth = "blue";
  t.poses.resize(5);
  EXPECT_TRUE(EpisodeFlags(t, m, true).empty());
  m.reached_room = false;
  EXPECT_TRUE(EpisodeFlags(t, m, false).empty());  // a typed question: no target
}

// The map legend names each subgoal once, and a subgoal called again keeps
// its colour.
TEST(DemoTest, MapLegendNamesEachSubgoalOnce) {
  Trace t;
  const int exit_room = expert::kExitRoomId;
  const int answer = expert::kAnswerId;
  t.subgoals = {{exit_room, 0, 3}, {answer, 3, 3}, {exit_room, 3, 6}};
  std::vector<std::string> labels;
  EXPECT_EQ(SubgoalColours(t, &labels), (std::vector<int>{0, 1, 0}));
  EXPECT_EQ(labels, (std::vector<std::string>{expert::SubgoalName(exit_room), expert::SubgoalName(answer)}));
}

// Labels wrap instead of running off the image.
TEST(DemoTest, WrapTextKeepsEveryLineWithinTheWidth) {
  for (const std::string& s : {std::string("find-object[coffee_machine]"),
                               std::string("what room is the dressing table located in?"),
                               std::string("x")}) {
    const std::vector<std::string> lines = WrapText(s, 1, 60);
    std::string joined;
    for (const std::string& l : lines) {
      int w = 0, h = 0;
      TextSize(l, 1, &w, &h);
      EXPECT_LE(w, 60) << l;
      joined += l;
    }
    std::string compact = s;
    compact.erase(std::remove(compact.begin(), compact.end(), ' '), compact.end());
    joined.erase(std::remove(joined.begin(), joined.end(), ' '), joined.end());
    EXPECT_EQ(joined, compact) << "nothing dropped";
  }
}

// Rows record their dataset and split; rows of another dataset or split do
// not pair, and a table is read and checked before a run adds to it (a
// table of {"rows": 5} fails before any episode runs).
TEST(MetricsTest, RowsOfOtherDatasetsOrSplitsNeitherPairNorMerge) {
  Json a = HandRow({1, 2}, {1, 2}, {1, 0});
  Json b = HandRow({1, 2}, {2, 3}, {0, 0});
  a["dataset"] = b["dataset"] = "abc";
  a["split"] = b["split"] = "test";
  EXPECT_NO_THROW(PairedComparison(JsonReader(a, "a"), JsonReader(b, "b")));
  Json val = b;
  val["split"] = "val";
  ExpectInputError([&] { PairedComparison(JsonReader(a, "a"), JsonReader(val, "b")); },
                   {"split", "do not pair"});
  Json other = b;
  other["dataset"] = "def";
  ExpectInputError([&] { PairedComparison(JsonReader(a, "a"), JsonReader(other, "b")); },
                   {"dataset"});
  const std::string dir = Scratch("table_merge");
  EXPECT_EQ(task::LoadTableToMerge(dir + "/none.json", "abc", "test"), Json::object());
  SaveJsonFile(dir + "/t.json", {{"rows", {{"NMC", a}, {"PACMAN", b}}}});
  EXPECT_NO_THROW(task::LoadTableToMerge(dir + "/t.json", "abc", "test"));
  ExpectInputError([&] { task::LoadTableToMerge(dir + "/t.json", "def", "test"); },
                   {"t.json", "rows.NMC", "dataset abc"});
  ExpectInputError([&] { task::LoadTableToMerge(dir + "/t.json", "abc", "val"); }, {"split"});
  SaveJsonFile(dir + "/five.json", {{"rows", 5}});
  ExpectInputError([&] { task::LoadTableToMerge(dir + "/five.json", "abc", "test"); },
                   {"five.json", "rows"});
  Json unrecorded = a;
  unrecorded.erase("dataset");
  SaveJsonFile(dir + "/old.json", {{"rows", {{"NMC", unrecorded}}}});
  ExpectInputError([&] { task::LoadTableToMerge(dir + "/old.json", "abc", "test"); },
                   {"unrecorded dataset"});
}

}  // namespace
}  // namespace nmc::eval

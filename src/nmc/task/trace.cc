#include "nmc/task/trace.h"

#include <cmath>

#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/expert/lifting.h"
#include "nmc/sim/house.h"

namespace nmc::task {

namespace {

Json PosesToJson(const std::vector<sim::Pose>& poses) {
  Json a = Json::array();
  for (const sim::Pose& p : poses) a.push_back({p.x, p.z, p.heading});
  return a;
}

std::vector<sim::Pose> PosesFromJson(const JsonReader& r) {
  std::vector<sim::Pose> out;
  for (size_t i = 0; i < r.ArraySize(); ++i) {
    const JsonReader p = r.At(i);
    if (p.ArraySize() != 3) p.Fail("expected [x, z, heading]");
    const sim::Pose pose{p.At(0).GetDouble(), p.At(1).GetDouble(), p.At(2).GetInt32()};
    // Coordinates a house can hold; a heading is an index (< 360 headings).
    for (int c = 0; c < 2; ++c) {
      const double v = c == 0 ? pose.x : pose.z;
      if (!std::isfinite(v) || std::abs(v) > sim::kMaxCoordinateM)
        p.At(c).Fail("is outside +-" + std::to_string(static_cast<int>(sim::kMaxCoordinateM)) + " m");
    }
    if (pose.heading < 0 || pose.heading >= 360) p.At(2).Fail("is not a heading index in [0, 360)");
    out.push_back(pose);
  }
  return out;
}

std::vector<int> IntsFromJson(const JsonReader& r) {
  std::vector<int> out;
  for (size_t i = 0; i < r.ArraySize(); ++i) out.push_back(r.At(i).GetInt32());
  return out;
}

}  // namespace

Json Trace::ToJson() const {
  Json spans = Json::array();
  for (const SubgoalSpan& s : subgoals) spans.push_back({s.subgoal, s.start, s.end});
  Json top = Json::array();
  for (const auto& [a, p] : top_answers) top.push_back({a, p});
  return {{"agent", agent},
          {"question_id", question_id},
          {"house", house},
          {"question", question},
          {"truth", truth},
          {"k", k},
          {"spawn_index", spawn_index},
          {"subgoal", subgoal},
          {"poses", PosesToJson(poses)},
          {"actions", actions},
          {"collisions", collisions},
          {"subgoals", spans},
          {"stopped", stopped},
          {"rewards", rewards},
          {"success", success},
          {"answer_poses", PosesToJson(answer_poses)},
          {"answer", answer},
          {"truth_rank", truth_rank},
          {"top_answers", top}};
}

Trace Trace::FromJson(const JsonReader& r) {
  Trace t;
  t.agent = r.String("agent");
  t.question_id = r.Int32("question_id");
  t.house = r.String("house");
  t.question = r.String("question");
  t.truth = r.String("truth");
  t.k = r.Field("k").GetIntIn(0, 100000);
  t.spawn_index = r.Int32("spawn_index");
  t.subgoal = r.Field("subgoal").GetIntIn(-1, expert::kNumSubgoals - 1);
  t.poses = PosesFromJson(r.Field("poses"));
  t.actions = IntsFromJson(r.Field("actions"));
  t.collisions = IntsFromJson(r.Field("collisions"));
  const JsonReader spans = r.Field("subgoals");
  for (size_t i = 0; i < spans.ArraySize(); ++i) {
    const JsonReader s = spans.At(i);
    if (s.ArraySize() != 3) s.Fail("expected [subgoal, start, end]");
    t.subgoals.push_back({s.At(0).GetIntIn(0, expert::kNumSubgoals - 1), s.At(1).GetInt32(),
                          s.At(2).GetInt32()});
    if (t.subgoals.back().start < 0 || t.subgoals.back().start > t.subgoals.back().end)
      s.Fail("expected 0 <= start <= end");
  }
  t.stopped = r.Bool("stopped");
  // Optional: traces written before the task layer have neither.
  if (r.Has("rewards")) {
    const JsonReader rw = r.Field("rewards");
    for (size_t i = 0; i < rw.ArraySize(); ++i) t.rewards.push_back(rw.At(i).GetDouble());
  }
  if (r.Has("success")) t.success = r.Bool("success");
  t.answer_poses = PosesFromJson(r.Field("answer_poses"));
  t.answer = r.String("answer");
  t.truth_rank = r.Double("truth_rank");
  const JsonReader top = r.Field("top_answers");
  for (size_t i = 0; i < top.ArraySize(); ++i) {
    const JsonReader a = top.At(i);
    if (a.ArraySize() != 2) a.Fail("expected [answer, probability]");
    t.top_answers.push_back({a.At(0).GetString(), a.At(1).GetDouble()});
  }
  if (t.poses.size() != t.actions.size() + 1)
    r.Field("poses").Fail("must hold one pose more than there are actions");
  for (int a : t.actions)
    if (a < 0 || a > 2) r.Field("actions").Fail("expected 0 (forward), 1 (left) or 2 (right)");
  for (const SubgoalSpan& s : t.subgoals)
    if (s.end > static_cast<int>(t.actions.size())) r.Field("subgoals").Fail("span past the last action");
  for (int c : t.collisions)
    if (c < 0 || c >= static_cast<int>(t.actions.size()))
      r.Field("collisions").Fail("an action index outside [0, " + std::to_string(t.actions.size()) + ")");
  return t;
}

void SaveTraces(const std::string& path, const std::vector<Trace>& traces,
                const std::string& dataset) {
  Json a = Json::array();
  for (const Trace& t : traces) a.push_back(t.ToJson());
  Json file = {{"format", "nmc-traces"}, {"version", kTraceFormatVersion}};
  if (!dataset.empty()) file["dataset"] = dataset;
  file["traces"] = a;
  SaveJsonFile(path, file);
}

std::vector<Trace> LoadTraces(const std::string& path, std::string* dataset) {
  return ParseTraces(ReadFile(path), path, dataset);
}

std::vector<Trace> ParseTraces(const std::string& text, const std::string& path,
                               std::string* dataset) {
  const Json j = ParseJson(text, path);
  const JsonReader r(j, path);
  if (r.String("format") != "nmc-traces") r.Field("format").Fail("expected \"nmc-traces\"");
  if (r.Int("version") != kTraceFormatVersion)
    r.Field("version").Fail("unsupported version (this build reads " +
                            std::to_string(kTraceFormatVersion) + ")");
  const std::string recorded = r.Has("dataset") ? r.String("dataset") : "";
  if (dataset) *dataset = recorded;
  std::vector<Trace> out;
  const JsonReader ts = r.Field("traces");
  for (size_t i = 0; i < ts.ArraySize(); ++i) out.push_back(Trace::FromJson(ts.At(i)));
  return out;
}

}  // namespace nmc::task

#include "nmc/eval/metrics.h"

#include <algorithm>
#include <cmath>

#include "nmc/core/check.h"
#include "nmc/expert/lifting.h"

namespace nmc::eval {

EpisodeMetrics ScoreEpisode(const sim::House& house, const eqa::QuestionRecord& record,
                            const TargetDistance& dist, const Trace& trace) {
  NMC_CHECK(!trace.poses.empty());
  EpisodeMetrics m;
  const int room = record.question.target_room;
  m.d0 = dist.At(trace.poses.front().x, trace.poses.front().z);
  m.d_min = m.d0;
  for (const sim::Pose& p : trace.poses) {
    m.d_min = std::min(m.d_min, dist.At(p.x, p.z));
    if (house.RoomAt(p.x, p.z) == room) m.entered_room = true;
  }
  const sim::Pose& end = trace.poses.back();
  m.dT = dist.At(end.x, end.z);
  m.d_delta = m.d0 - m.dT;
  m.reached_room = house.RoomAt(end.x, end.z) == room;
  m.stopped = trace.stopped;
  m.correct = trace.truth_rank == 1;
  m.reciprocal_rank = trace.truth_rank > 0 ? 1.0 / trace.truth_rank : 0;
  return m;
}

Json MetricMeans::ToJson() const {
  return {{"count", count}, {"d0", d0},   {"dT", dT},     {"d_delta", d_delta},
          {"d_min", d_min}, {"r_T", r_T}, {"r_e", r_e},   {"stop", stop},
          {"accuracy", accuracy}, {"mrr", mrr}};
}

std::map<int, MetricMeans> MetricRowFromJson(const JsonReader& r) {
  std::map<int, MetricMeans> out;
  for (int k : eqa::kSpawnKs) {
    const std::string key = "T-" + std::to_string(k);
    if (!r.Has(key)) continue;
    const JsonReader m = r.Field(key);
    MetricMeans& a = out[k];
    a.count = m.Int32("count");
    a.d0 = m.Double("d0");
    a.dT = m.Double("dT");
    a.d_delta = m.Double("d_delta");
    a.d_min = m.Double("d_min");
    a.r_T = m.Double("r_T");
    a.r_e = m.Double("r_e");
    a.stop = m.Double("stop");
    a.accuracy = m.Double("accuracy");
    a.mrr = m.Double("mrr");
  }
  return out;
}

MetricMeans Average(const std::vector<EpisodeMetrics>& ms) {
  MetricMeans a;
  a.count = static_cast<int>(ms.size());
  if (ms.empty()) return a;
  for (const EpisodeMetrics& m : ms) {
    a.d0 += m.d0;
    a.dT += m.dT;
    a.d_delta += m.d_delta;
    a.d_min += m.d_min;
    a.r_T += m.reached_room;
    a.r_e += m.entered_room;
    a.stop += m.stopped;
    a.accuracy += m.correct;
    a.mrr += m.reciprocal_rank;
  }
  const double n = static_cast<double>(ms.size());
  for (double* v : {&a.d0, &a.dT, &a.d_delta, &a.d_min, &a.mrr}) *v /= n;
  for (double* v : {&a.r_T, &a.r_e, &a.stop, &a.accuracy}) *v *= 100.0 / n;
  return a;
}

double SequenceIou(const std::vector<int>& a, const std::vector<int>& b) {
  std::map<int, std::pair<int, int>> counts;  // subgoal -> (in a, in b)
  for (int s : a) ++counts[s].first;
  for (int s : b) ++counts[s].second;
  int inter = 0, uni = 0;
  for (const auto& [s, c] : counts) {
    inter += std::min(c.first, c.second);
    uni += std::max(c.first, c.second);
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / uni;
}

}  // namespace nmc::eval

#include "nmc/task/metrics.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "nmc/core/bootstrap.h"
#include "nmc/core/check.h"
#include "nmc/core/json_util.h"
#include "nmc/expert/lifting.h"

namespace nmc::task {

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

namespace {

// The per-episode columns of table1.json: name, read as a number, set from
// one; the flags are written as 0 / 1.
struct EpisodeField {
  const char* name;
  bool flag;
  double (*get)(const EpisodeMetrics&);
  void (*set)(EpisodeMetrics*, double);
};
const EpisodeField kEpisodeFields[] = {
    {"d0", false, [](const EpisodeMetrics& m) { return m.d0; }, [](EpisodeMetrics* m, double x) { m->d0 = x; }},
    {"dT", false, [](const EpisodeMetrics& m) { return m.dT; }, [](EpisodeMetrics* m, double x) { m->dT = x; }},
    {"d_delta", false, [](const EpisodeMetrics& m) { return m.d_delta; },
     [](EpisodeMetrics* m, double x) { m->d_delta = x; }},
    {"d_min", false, [](const EpisodeMetrics& m) { return m.d_min; },
     [](EpisodeMetrics* m, double x) { m->d_min = x; }},
    {"correct", true, [](const EpisodeMetrics& m) { return m.correct ? 1.0 : 0.0; },
     [](EpisodeMetrics* m, double x) { m->correct = x != 0; }},
    {"r_T", true, [](const EpisodeMetrics& m) { return m.reached_room ? 1.0 : 0.0; },
     [](EpisodeMetrics* m, double x) { m->reached_room = x != 0; }},
    {"r_e", true, [](const EpisodeMetrics& m) { return m.entered_room ? 1.0 : 0.0; },
     [](EpisodeMetrics* m, double x) { m->entered_room = x != 0; }},
    {"stop", true, [](const EpisodeMetrics& m) { return m.stopped ? 1.0 : 0.0; },
     [](EpisodeMetrics* m, double x) { m->stopped = x != 0; }},
    {"rr", false, [](const EpisodeMetrics& m) { return m.reciprocal_rank; },
     [](EpisodeMetrics* m, double x) { m->reciprocal_rank = x; }},
};

}  // namespace

Json EpisodeColumnToJson(const EpisodeColumn& c) {
  Json j;
  j["question"] = c.question;
  for (const EpisodeField& f : kEpisodeFields) {
    Json v = Json::array();
    for (const EpisodeMetrics& m : c.metrics) {
      if (f.flag) v.push_back(static_cast<int>(f.get(m)));
      else v.push_back(f.get(m));
    }
    j[f.name] = std::move(v);
  }
  return j;
}

EpisodeColumn EpisodeColumnFromJson(const JsonReader& r) {
  EpisodeColumn c;
  const JsonReader q = r.Field("question");
  const size_t n = q.ArraySize();
  for (size_t i = 0; i < n; ++i) c.question.push_back(q.At(i).GetInt32());
  c.metrics.resize(n);
  for (const EpisodeField& f : kEpisodeFields) {
    const JsonReader v = r.Field(f.name);
    if (v.ArraySize() != n)
      v.Fail("has " + std::to_string(v.ArraySize()) + " values, \"question\" has " + std::to_string(n));
    for (size_t i = 0; i < n; ++i) f.set(&c.metrics[i], v.At(i).GetDouble());
  }
  return c;
}

namespace {

struct MetricGetter {
  const char* name;
  double scale;  // 100 for the percentages
  double (*get)(const EpisodeMetrics&);
};
const MetricGetter kIntervalMetrics[] = {
    {"dT", 1, [](const EpisodeMetrics& m) { return m.dT; }},
    {"d_delta", 1, [](const EpisodeMetrics& m) { return m.d_delta; }},
    {"d_min", 1, [](const EpisodeMetrics& m) { return m.d_min; }},
    {"r_T", 100, [](const EpisodeMetrics& m) { return m.reached_room ? 1.0 : 0.0; }},
    {"stop", 100, [](const EpisodeMetrics& m) { return m.stopped ? 1.0 : 0.0; }},
    {"accuracy", 100, [](const EpisodeMetrics& m) { return m.correct ? 1.0 : 0.0; }},
    {"mrr", 1, [](const EpisodeMetrics& m) { return m.reciprocal_rank; }},
};

std::vector<double> Values(const std::vector<EpisodeMetrics>& ms, const MetricGetter& g) {
  std::vector<double> v;
  v.reserve(ms.size());
  for (const EpisodeMetrics& m : ms) v.push_back(g.scale * g.get(m));
  return v;
}

}  // namespace

Json MetricIntervals(const EpisodeColumn& c, uint64_t seed) {
  BootstrapConfig bc;
  bc.seed = seed;
  Json j;
  for (const MetricGetter& g : kIntervalMetrics)
    j[g.name] = BootstrapMean(Values(c.metrics, g), bc).ToJson();
  return j;
}

Json PairedComparison(const JsonReader& a, const JsonReader& b, uint64_t seed) {
  CheckComparable(a, b);
  BootstrapConfig bc;
  bc.seed = seed;
  Json out;
  for (int k : eqa::kSpawnKs) {
    const std::string key = "T-" + std::to_string(k);
    if (!a.Has(key) || !b.Has(key)) continue;
    for (const JsonReader* r : {&a, &b})
      if (!r->Field(key).Has("episodes"))
        r->Field(key).Fail("has no per-episode values (\"episodes\"): rerun nmc eval eqa");
    const EpisodeColumn ca = EpisodeColumnFromJson(a.Field(key).Field("episodes"));
    const EpisodeColumn cb = EpisodeColumnFromJson(b.Field(key).Field("episodes"));
    std::map<int, size_t> in_b;
    for (size_t i = 0; i < cb.question.size(); ++i) in_b[cb.question[i]] = i;
    std::vector<EpisodeMetrics> pa, pb;
    for (size_t i = 0; i < ca.question.size(); ++i) {
      auto it = in_b.find(ca.question[i]);
      if (it == in_b.end()) continue;
      pa.push_back(ca.metrics[i]);
      pb.push_back(cb.metrics[it->second]);
    }
    if (pa.empty()) a.Field(key).Fail("shares no question with the other row");
    Json col = {{"pairs", pa.size()}};
    for (const MetricGetter& g : kIntervalMetrics)
      col[g.name] = PairedBootstrap(Values(pa, g), Values(pb, g), bc).ToJson();
    out[key] = col;
  }
  if (out.is_null()) a.Fail("shares no T-k column with the other row");
  return out;
}

double OrderedSequenceIou(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.empty() && b.empty()) return 1;
  std::vector<std::vector<int>> l(a.size() + 1, std::vector<int>(b.size() + 1, 0));
  for (size_t i = 1; i <= a.size(); ++i)
    for (size_t j = 1; j <= b.size(); ++j)
      l[i][j] = a[i - 1] == b[j - 1] ? l[i - 1][j - 1] + 1 : std::max(l[i - 1][j], l[i][j - 1]);
  const double lcs = l[a.size()][b.size()];
  return lcs / (static_cast<double>(a.size() + b.size()) - lcs);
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

void CheckComparable(const JsonReader& a, const JsonReader& b) {
  for (const char* key : {"dataset", "split"}) {
    const std::string va = a.Has(key) ? a.String(key) : "";
    const std::string vb = b.Has(key) ? b.String(key) : "";
    if (va != vb)
      a.Fail(std::string("has ") + key + " '" + va + "' but " + b.path() + " has '" + vb +
             "': rows of other datasets or splits do not pair");
  }
}

}  // namespace nmc::task

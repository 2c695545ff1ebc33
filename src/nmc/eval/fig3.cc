#include "nmc/eval/fig3.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/core/image.h"
#include "nmc/core/plot.h"
#include "nmc/nn/checkpoint.h"
#include "nmc/nn/policy.h"

namespace nmc::eval {

namespace {

// exit-room, find-room, find-object (nn::kNumSubTasks).
constexpr int kNumTasks = 3;
constexpr double kMaxPct = 100;
// Runs of one regime may evaluate a little apart (an evaluation waits for the
// update that crosses its threshold); further apart than this share of the
// gap to the neighbouring points they are on different schedules.
constexpr double kMaxScheduleSpread = 0.5;
static_assert(kNumTasks == nn::kNumSubTasks);
// expert::TaskName order (exit-room, find-room, find-object).
const char* const kTaskNames[kNumTasks] = {"exit-room", "find-room",
                                           "find-object"};
const char kPanel[kNumTasks] = {'a', 'b', 'c'};
const Rgb kRandomColor{120, 120, 120};

// Shortest round-trip text of a number for the CSV files; NaN as an empty cell.
std::string Num(double v) {
  if (!std::isfinite(v)) return "";
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

HistoryPoint ReadPoint(const JsonReader& e) {
  HistoryPoint p;
  p.env_steps = e.Int("env_steps");
  if (p.env_steps < 0)
    e.Field("env_steps").Fail("expected a non-negative count");
  if (e.Has("updates")) p.updates = e.Int("updates");
  for (const auto& [key, value] :
       {std::make_pair("success_suitable_room", &p.success_suitable_room),
        std::make_pair("success_expert_step", &p.success_expert_step)}) {
    *value = e.Double(key);
    if (*value < 0 || *value > kMaxPct)
      e.Field(key).Fail("expected a percentage in [0, 100]");
  }
  if (e.Has("episodes_suitable_room"))
    p.episodes_suitable_room = e.Int("episodes_suitable_room");
  if (e.Has("episodes_expert_step"))
    p.episodes_expert_step = e.Int("episodes_expert_step");
  return p;
}

struct Stats {
  double mean = 0, min = 0, max = 0;
};

Stats Summarise(const std::vector<double>& v) {
  NMC_CHECK(!v.empty());
  Stats s;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  return s;
}

Json StatsJson(const Stats& s, int runs) {
  return {{"mean", s.mean}, {"min", s.min}, {"max", s.max}, {"runs", runs}};
}

Json PointJson(const Fig3Point& p) {
  return {{"env_steps", p.env_steps},
          {"mean", p.mean},
          {"min", p.min},
          {"max", p.max},
          {"runs", p.runs},
          {"expert_step_mean", p.expert_step_mean},
          {"expert_step_min", p.expert_step_min},
          {"expert_step_max", p.expert_step_max}};
}

// The random agent's success on `task`: the suitable-room protocol (the
// curves' protocol) and, when the report has it, the expert-step one.
Json RandomLevel(const JsonReader& report, int task) {
  const std::string name = kTaskNames[task];
  if (!report.Has("suitable-room"))
    report.Fail(
        "has no \"suitable-room\" results (written by nmc eval subpolicies "
        "since it "
        "evaluates from suitable-room spawns; rerun it)");
  const JsonReader s =
      report.Field("suitable-room").Field("random").Field(name);
  Json j = {{"success_pct", s.Double("success_pct")}};
  if (s.Has("episodes")) j["episodes"] = s.Int("episodes");
  if (report.Has("random"))
    j["expert_step_success_pct"] =
        report.Field("random").Field(name).Double("success_pct");
  return j;
}

// The series of one regime's averaged curve, with its min-max band.
LineSeries CurveSeries(const std::string& name,
                       const std::vector<Fig3Point>& points, Rgb color) {
  LineSeries s;
  s.name = name;
  s.color = color;
  s.markers = true;
  for (const Fig3Point& p : points) {
    s.x.push_back(p.env_steps);
    s.y.push_back(p.mean);
    s.lower.push_back(p.min);
    s.upper.push_back(p.max);
  }
  return s;
}

LineSeries LevelSeries(const std::string& name, double level, double x_max,
                       Rgb color) {
  LineSeries s;
  s.name = name;
  s.color = color;
  s.dashed = true;
  s.x = {0, x_max};
  s.y = {level, level};
  return s;
}

// Fig. 3d, read before anything is written: the BC master checkpoint's
// training history as a CSV text, the two loss series and a summary.
struct MasterBc {
  std::string csv;
  LineSeries train, val;
  Json summary;
};

MasterBc ReadMasterBc(const std::string& path) {
  const nn::Checkpoint c = nn::ReadCheckpointHeader(path);
  if (c.kind != "master")
    ThrowInputError(
        path, "kind",
        "is '" + c.kind + "', expected 'master' (the BC master checkpoint)");
  const JsonReader state(c.state, path, "state");
  if (state.Has("rl"))
    state.Field("rl").Fail(
        "this is an RL checkpoint; Fig. 3d needs the behaviour-cloned master");
  const JsonReader history = state.Field("history");
  const size_t n = history.ArraySize();
  if (n == 0) history.Fail("is empty: no epoch has been trained");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  MasterBc m;
  m.train.name = "train loss";
  m.val.name = "validation loss";
  m.train.markers = m.val.markers = true;
  m.csv = "epoch,train_loss,val_loss\n";
  double best_val = nan;
  int64_t best_epoch = -1;
  for (size_t i = 0; i < n; ++i) {
    const JsonReader h = history.At(i);
    const int64_t epoch = h.Int("epoch");
    const double tl = h.Double("train_loss");
    // Without validation sequences the loss is not a number (null in JSON).
    const double vl =
        h.Field("val_loss").json().is_null() ? nan : h.Double("val_loss");
    if (std::isfinite(vl) && !(vl >= best_val))
      best_val = vl, best_epoch = epoch;
    m.train.x.push_back(static_cast<double>(epoch));
    m.train.y.push_back(tl);
    m.val.x.push_back(static_cast<double>(epoch));
    m.val.y.push_back(vl);
    m.csv += std::to_string(epoch) + "," + Num(tl) + "," + Num(vl) + "\n";
  }
  m.summary = {{"checkpoint", path},
               {"epochs", n},
               {"final_train_loss", m.train.y.back()},
               {"final_val_loss",
                std::isfinite(m.val.y.back()) ? Json(m.val.y.back()) : Json()}};
  if (best_epoch >= 0)
    m.summary["best_val_loss"] = best_val, m.summary["best_epoch"] = best_epoch;
  return m;
}

// One task's panel, prepared before anything is written.
struct Panel {
  std::string name;
  int task = 0;
  std::string csv;
  std::vector<LineSeries> series;
  Json summary;
};

}  // namespace

const char* Fig3TaskName(int task) {
  NMC_CHECK(task >= 0 && task < kNumTasks);
  return kTaskNames[task];
}

const char* Fig3RegimeName(bool from_bc) { return from_bc ? "BC+A3C" : "A3C"; }

RunHistory LoadRunHistory(const std::string& path) {
  const Json j = LoadJsonFile(path);
  const JsonReader r(j, path);
  const std::string model = r.String("model");
  if (model != "subpolicies")
    r.Field("model").Fail("is '" + model +
                          "': Fig. 3 plots sub-policy runs (\"subpolicies\")");
  RunHistory h;
  h.path = path;
  const int64_t task = r.Int("task");
  if (task < 0 || task >= kNumTasks)
    r.Field("task").Fail(
        "expected 0 (exit-room), 1 (find-room) or 2 (find-object)");
  h.task = static_cast<expert::Task>(task);
  h.from_bc = !r.Field("inputs").String("init").empty();
  const JsonReader ev = r.Field("evaluations");
  const size_t n = ev.ArraySize();
  if (n == 0) ev.Fail("is empty: the run has not been evaluated yet");
  for (size_t i = 0; i < n; ++i) {
    const JsonReader e = ev.At(i);
    h.evaluations.push_back(ReadPoint(e));
    if (i > 0 && h.evaluations[i].env_steps < h.evaluations[i - 1].env_steps)
      e.Field("env_steps")
          .Fail("goes back from " +
                std::to_string(h.evaluations[i - 1].env_steps));
  }
  return h;
}

std::vector<Fig3Point> AverageRuns(const std::vector<RunHistory>& runs) {
  size_t n = 0;
  for (const RunHistory& r : runs) n = std::max(n, r.evaluations.size());
  std::vector<Fig3Point> out(n);
  for (size_t i = 0; i < n; ++i) {
    std::vector<double> steps, suitable, expert;
    for (const RunHistory& r : runs) {
      if (i >= r.evaluations.size()) continue;
      const HistoryPoint& p = r.evaluations[i];
      steps.push_back(static_cast<double>(p.env_steps));
      suitable.push_back(p.success_suitable_room);
      expert.push_back(p.success_expert_step);
    }
    Fig3Point& o = out[i];
    o.runs = static_cast<int>(steps.size());
    o.env_steps = Summarise(steps).mean;
    const Stats s = Summarise(suitable), e = Summarise(expert);
    o.mean = s.mean, o.min = s.min, o.max = s.max;
    o.expert_step_mean = e.mean, o.expert_step_min = e.min,
    o.expert_step_max = e.max;
  }
  // Index alignment only holds if the runs share an evaluation schedule.
  for (size_t i = 0; i < n && n > 1; ++i) {
    double gap = std::numeric_limits<double>::infinity();
    if (i > 0) gap = std::min(gap, out[i].env_steps - out[i - 1].env_steps);
    if (i + 1 < n) gap = std::min(gap, out[i + 1].env_steps - out[i].env_steps);
    const RunHistory* lo = nullptr;
    const RunHistory* hi = nullptr;
    for (const RunHistory& r : runs) {
      if (i >= r.evaluations.size()) continue;
      if (!lo || r.evaluations[i].env_steps < lo->evaluations[i].env_steps)
        lo = &r;
      if (!hi || r.evaluations[i].env_steps > hi->evaluations[i].env_steps)
        hi = &r;
    }
    const double spread = static_cast<double>(hi->evaluations[i].env_steps -
                                              lo->evaluations[i].env_steps);
    if (spread > 0 && spread > kMaxScheduleSpread * gap)
      ThrowInputError(hi->path,
                      "evaluations[" + std::to_string(i) + "].env_steps",
                      "is " + std::to_string(hi->evaluations[i].env_steps) +
                          " but " + lo->path + " evaluates at " +
                          std::to_string(lo->evaluations[i].env_steps) +
                          " there; runs with different evaluation schedules "
                          "(eval_every) cannot "
                          "be averaged point by point");
  }
  return out;
}

Json WriteFig3(const Fig3Inputs& inputs, const std::string& out_dir) {
  if (inputs.histories.empty())
    ThrowInputError("Fig. 3", "histories", "no history files given");
  // Everything is read and checked first, so that bad input leaves out_dir
  // as it was. runs[task][from_bc]:
  std::vector<RunHistory> runs[kNumTasks][2];
  std::set<std::string> seen;
  for (const std::string& path : inputs.histories) {
    std::error_code ec;
    const std::string key =
        std::filesystem::weakly_canonical(path, ec).string();
    if (!seen.insert(ec ? path : key).second)
      ThrowInputError(path, "",
                      "given twice: its run would count twice in the mean");
    RunHistory h = LoadRunHistory(path);
    runs[static_cast<int>(h.task)][h.from_bc].push_back(std::move(h));
  }
  Json random_report;
  if (!inputs.random_eval.empty())
    random_report = LoadJsonFile(inputs.random_eval);

  std::vector<Panel> panels;
  for (int task = 0; task < kNumTasks; ++task) {
    if (runs[task][0].empty() && runs[task][1].empty()) continue;
    Panel panel;
    panel.task = task;
    panel.name = kTaskNames[task];
    Json& tj = panel.summary;
    tj = {{"task", task}};
    panel.csv =
        "regime,env_steps,mean,min,max,runs,expert_step_mean,expert_step_min,"
        "expert_step_max\n";
    double x_max = 0;
    for (bool from_bc : {true, false}) {
      const std::vector<RunHistory>& rs = runs[task][from_bc];
      if (rs.empty()) continue;
      const std::string regime = Fig3RegimeName(from_bc);
      const std::vector<Fig3Point> points = AverageRuns(rs);
      for (const Fig3Point& p : points)
        panel.csv += regime + "," + Num(p.env_steps) + "," + Num(p.mean) + "," +
                     Num(p.min) + "," + Num(p.max) + "," +
                     std::to_string(p.runs) + "," + Num(p.expert_step_mean) +
                     "," + Num(p.expert_step_min) + "," +
                     Num(p.expert_step_max) + "\n";
      x_max = std::max(x_max, points.back().env_steps);
      // The final point is the last one that every run reaches, so that a
      // run still in progress does not leave one seed standing for all.
      size_t common = points.size();
      for (const RunHistory& r : rs)
        common = std::min(common, r.evaluations.size());
      // "last" is the curve's end, however few runs reach it.
      Json rj = {{"runs", rs.size()},
                 {"points", points.size()},
                 {"final", PointJson(points[common - 1])},
                 {"last", PointJson(points.back())},
                 {"histories", Json::array()}};
      for (const RunHistory& r : rs) rj["histories"].push_back(r.path);
      tj["regimes"][regime] = rj;
      const std::string legend = regime + " (" + std::to_string(rs.size()) +
                                 (rs.size() == 1 ? " run)" : " runs, min-max)");
      panel.series.push_back(
          CurveSeries(legend, points, SeriesColor(from_bc ? 0 : 1)));
    }
    // BC: the BC+A3C runs before any reinforcement, at env step 0.
    std::vector<double> bc;
    for (const RunHistory& r : runs[task][1])
      if (r.evaluations.front().env_steps == 0)
        bc.push_back(r.evaluations.front().success_suitable_room);
    if (!bc.empty()) {
      const Stats s = Summarise(bc);
      tj["bc"] = StatsJson(s, static_cast<int>(bc.size()));
      panel.series.push_back(LevelSeries("BC", s.mean, x_max, SeriesColor(2)));
    }
    if (!inputs.random_eval.empty()) {
      tj["random"] =
          RandomLevel(JsonReader(random_report, inputs.random_eval), task);
      panel.series.push_back(
          LevelSeries("random", tj["random"]["success_pct"].get<double>(),
                      x_max, kRandomColor));
    }
    panels.push_back(std::move(panel));
  }
  MasterBc master;
  if (!inputs.master_bc.empty()) master = ReadMasterBc(inputs.master_bc);

  MakeDirs(out_dir);
  Json files = Json::array();
  Json tasks = Json::object();
  for (Panel& panel : panels) {
    const std::string csv_path = out_dir + "/fig3_" + panel.name + ".csv";
    const std::string png_path = out_dir + "/fig3_" + panel.name + ".png";
    WriteFileAtomic(csv_path, panel.csv);
    LineChartOptions axes;
    axes.x_label = "environment steps";
    axes.y_label = "success (%), from a suitable room";
    axes.y_min = 0;
    axes.y_max = kMaxPct;
    SavePng(png_path, LineChart(std::string("Fig. 3") + kPanel[panel.task] +
                                    ": " + panel.name + " sub-policy",
                                panel.series, axes));
    panel.summary["csv"] = csv_path;
    panel.summary["png"] = png_path;
    files.push_back(csv_path);
    files.push_back(png_path);
    tasks[panel.name] = panel.summary;
  }
  Json summary = {
      {"protocol",
       "success from a spawn in a suitable room (expert-step in the CSV)"},
      {"tasks", tasks},
      {"inputs",
       {{"histories", inputs.histories},
        {"random", inputs.random_eval},
        {"master_bc", inputs.master_bc}}},
      {"master_bc", nullptr}};
  if (!inputs.master_bc.empty()) {
    const std::string csv_path = out_dir + "/fig3d_master_bc.csv";
    const std::string png_path = out_dir + "/fig3d_master_bc.png";
    WriteFileAtomic(csv_path, master.csv);
    LineChartOptions axes;
    axes.x_label = "epoch";
    axes.x_integer = true;
    axes.y_label = "loss (cross-entropy per decision)";
    SavePng(png_path, LineChart("Fig. 3d: master behaviour cloning",
                                {master.train, master.val}, axes));
    master.summary["csv"] = csv_path;
    master.summary["png"] = png_path;
    files.push_back(csv_path);
    files.push_back(png_path);
    summary["master_bc"] = master.summary;
  }
  const std::string json_path = out_dir + "/fig3.json";
  files.push_back(json_path);
  summary["files"] = files;
  SaveJsonFile(json_path, summary);
  return summary;
}

}  // namespace nmc::eval

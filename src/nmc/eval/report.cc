#include "nmc/eval/report.h"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/core/json_util.h"
#include "nmc/core/resources.h"
#include "nmc/eqa/dataset.h"
#include "nmc/eval/demo.h"
#include "nmc/eval/episode_render.h"
#include "nmc/task/metrics.h"
#include "nmc/task/table1.h"
#include "nmc/task/trace.h"

namespace nmc::eval {

namespace {

namespace fs = std::filesystem;

// The paper's Table 1 (EQA v1 test): d_T and accuracy at T-10 / 30 / 50.
struct PaperRow {
  const char* label;
  double dT[3], d_delta[3], accuracy[3];
};
constexpr PaperRow kPaperRows[] = {
    {"PACMAN (BC)", {1.19, 4.25, 8.12}, {-0.04, 0.62, 1.52}, {48.48, 40.59, 39.87}},
    {"PACMAN (BC+REINFORCE)", {1.05, 4.22, 8.13}, {0.10, 0.65, 1.51}, {50.21, 42.26, 40.76}},
    {"NMC (BC)", {1.44, 4.14, 8.43}, {-0.29, 0.73, 1.21}, {43.14, 41.96, 38.74}},
    {"NMC (BC+A3C)", {1.06, 3.72, 7.94}, {0.09, 1.15, 1.70}, {53.58, 46.21, 44.32}},
};
constexpr double kPaperD0[3] = {1.15, 4.87, 9.64};

std::string ReadText(const std::string& path) {
  return fs::exists(path) ? ReadFile(path) : std::string();
}

std::string Missing(const std::string& what) {
  return "<p class=\"missing\">missing: " + HtmlEscape(what) + "</p>";
}

// "mean [lo, hi]" of a Table 1 column's ci95 entry (or the bare mean).
std::string CiCell(const Json& col, const char* metric, int digits) {
  if (!col.contains(metric)) return "-";
  std::string s = Fixed(col.at(metric).get<double>(), digits);
  if (col.contains("ci95") && col.at("ci95").contains(metric)) {
    const Json& c = col.at("ci95").at(metric);
    s += " <small>[" + Fixed(c.at("lo").get<double>(), digits) + ", " +
         Fixed(c.at("hi").get<double>(), digits) + "]</small>";
  }
  return s;
}

// Copies `src` to out_dir/rel if it exists; returns an <img> or "missing".
std::string Image(const std::string& src, const std::string& out_dir, const std::string& rel,
                  const std::string& alt, int* images) {
  if (!fs::exists(src)) return Missing(src);
  MakeDirs(fs::path(out_dir + "/" + rel).parent_path().string());
  fs::copy_file(src, out_dir + "/" + rel, fs::copy_options::overwrite_existing);
  ++*images;
  return "<figure><img src=\"" + rel + "\" alt=\"" + HtmlEscape(alt) + "\"><figcaption>" +
         HtmlEscape(alt) + "</figcaption></figure>";
}

// Image() for each {name, caption}: <src_dir>/<name>.png shown as
// <rel_dir>/<name>.png.
template <size_t N>
std::string Figures(const std::string& src_dir, const std::string& out_dir,
                    const std::string& rel_dir,
                    const std::pair<const char*, const char*> (&figures)[N], int* images) {
  std::string h;
  for (const auto& [name, caption] : figures)
    h += Image(src_dir + "/" + name + ".png", out_dir, rel_dir + "/" + name + ".png", caption, images);
  return h;
}

// One part of the page; a damaged or foreign study file shows as missing
// (naming the file and what was wrong) instead of failing the report.
template <typename F>
std::string Guarded(const std::string& what, F make) {
  try {
    return make();
  } catch (const std::exception& e) {
    return Missing(what + " (" + e.what() + ")");
  }
}

std::string Machine() {
  double mem_gb = 0;
  std::ifstream mi("/proc/meminfo");
  for (std::string line; std::getline(mi, line);)
    if (line.rfind("MemTotal:", 0) == 0) mem_gb = std::stod(line.substr(9)) / (1024.0 * 1024.0);
  return CpuModel() + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores, " +
         Fixed(mem_gb, 0) + " GiB";
}

std::string Table1(const Json& table) {
  const int ks[3] = {10, 30, 50};
  std::string h = "<table id=\"table1\"><tr><th rowspan=2>agent</th>";
  for (const char* m : {"d<sub>0</sub>", "d<sub>T</sub> (lower is better)",
                        "d<sub>&Delta;</sub> (higher is better)", "accuracy % (higher is better)"})
    h += std::string("<th colspan=3>") + m + "</th>";
  h += "</tr><tr>";
  for (int i = 0; i < 4; ++i)
    for (int k : ks) h += "<th>T-" + std::to_string(k) + "</th>";
  h += "</tr>";
  for (const auto& [label, row] : table.at("rows").items()) {
    h += "<tr><td>" + HtmlEscape(label) + "</td>";
    for (int k : ks) {
      const std::string key = "T-" + std::to_string(k);
      h += "<td>" + (row.contains(key) ? Fixed(row.at(key).at("d0").get<double>(), 2) : "-") + "</td>";
    }
    for (auto [metric, digits] : {std::pair{"dT", 2}, {"d_delta", 2}, {"accuracy", 1}})
      for (int k : ks) {
        const std::string key = "T-" + std::to_string(k);
        h += "<td>" + (row.contains(key) ? CiCell(row.at(key), metric, digits) : "-") + "</td>";
      }
    h += "</tr>";
  }
  for (const PaperRow& p : kPaperRows) {
    h += "<tr class=\"paper\"><td>paper: " + HtmlEscape(p.label) + "</td>";
    for (double v : kPaperD0) h += "<td>" + Fixed(v, 2) + "</td>";
    for (double v : p.dT) h += "<td>" + Fixed(v, 2) + "</td>";
    for (double v : p.d_delta) h += "<td>" + Fixed(v, 2) + "</td>";
    for (double v : p.accuracy) h += "<td>" + Fixed(v, 1) + "</td>";
    h += "</tr>";
  }
  return h + "</table>";
}

std::string Paired(const Json& table, const std::string& source) {
  const char* a = "NMC (BC+A3C)";
  const char* b = "PACMAN (BC+REINFORCE)";
  const Json& rows = table.at("rows");
  if (!rows.contains(a) || !rows.contains(b)) return Missing(std::string("rows ") + a + " and " + b);
  Json cmp;
  try {
    cmp = task::PairedComparison(JsonReader(rows.at(a), source, a), JsonReader(rows.at(b), source, b));
  } catch (const InputError& e) {
    return Missing(e.what());
  }
  std::string h = "<table id=\"paired\"><tr><th>T-k</th><th>pairs</th>"
                  "<th>d<sub>T</sub> a - b (negative: a ends closer)</th>"
                  "<th>d<sub>&Delta;</sub> a - b (positive: a progresses more)</th>"
                  "<th>accuracy a - b, points (positive: a answers better)</th></tr>";
  for (const auto& [key, c] : cmp.items()) {
    h += "<tr><td>" + key + "</td><td>" + std::to_string(c.at("pairs").get<int>()) + "</td>";
    for (const char* m : {"dT", "d_delta", "accuracy"}) {
      const Json& i = c.at(m);
      h += "<td>" + Fixed(i.at("mean").get<double>(), 2) + " <small>[" +
           Fixed(i.at("lo").get<double>(), 2) + ", " + Fixed(i.at("hi").get<double>(), 2) +
           "]; resamples &le; 0: " + Fixed(i.at("p_not_above").get<double>(), 3) + "</small></td>";
    }
    h += "</tr>";
  }
  return "<p>a = " + HtmlEscape(a) + ", b = " + HtmlEscape(b) +
         "; the same questions and spawns, 10,000 resamples of the questions.</p>" + h + "</table>";
}

// Rows "X", "X seed 2", "X seed 3": mean and range over the seeds.
std::string Seeds(const Json& table) {
  std::string h = "<table id=\"seeds\"><tr><th>agent</th><th>seeds</th><th>T-k</th>"
                  "<th>d<sub>T</sub> mean [min, max]</th><th>accuracy mean [min, max]</th></tr>";
  int found = 0;
  for (const char* base : {"NMC (BC+A3C)", "PACMAN (BC+REINFORCE)"}) {
    std::vector<const Json*> rows;
    for (const auto& [label, row] : table.at("rows").items())
      if (label == base || label.rfind(std::string(base) + " seed ", 0) == 0) rows.push_back(&row);
    if (rows.size() < 2) continue;
    ++found;
    for (int k : {10, 30, 50}) {
      const std::string key = "T-" + std::to_string(k);
      h += "<tr><td>" + HtmlEscape(base) + "</td><td>" + std::to_string(rows.size()) + "</td><td>" +
           key + "</td>";
      for (const char* m : {"dT", "accuracy"}) {
        double sum = 0, lo = 1e30, hi = -1e30;
        for (const Json* r : rows) {
          const double v = r->at(key).at(m).get<double>();
          sum += v;
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
        h += "<td>" + Fixed(sum / rows.size(), 2) + " [" + Fixed(lo, 2) + ", " + Fixed(hi, 2) +
             "]</td>";
      }
      h += "</tr>";
    }
  }
  return found ? h + "</table>" : Missing("RL rows of several seeds (\"... seed 2\")");
}

std::string SubPolicies(const std::string& study) {
  const std::string bc_path = study + "/eval_subpolicies.json";
  if (!fs::exists(bc_path)) return Missing(bc_path);
  const Json bc = LoadJsonFile(bc_path);
  const std::string rl_path = study + "/eval_subpolicies_rl.json";
  const Json rl = fs::exists(rl_path) ? LoadJsonFile(rl_path) : Json::object();
  std::string h = "<table id=\"subpolicies\"><tr><th>spawns</th><th>policy</th>";
  const char* tasks[] = {"exit-room", "find-room", "find-object"};
  for (const char* t : tasks) h += std::string("<th>") + t + " success %</th>";
  h += "</tr>";
  auto rows = [&](const Json& j, const std::string& spawns, bool baselines) {
    for (const auto& [label, v] : j.items()) {
      if (!v.is_object() || !v.contains("exit-room")) continue;
      if (!baselines && (label == "random" || label == "expert")) continue;
      h += "<tr><td>" + spawns + "</td><td>" + HtmlEscape(label) + "</td>";
      for (const char* t : tasks)
        h += "<td>" + Fixed(v.at(t).at("success_pct").get<double>(), 1) + " <small>(" +
             std::to_string(v.at(t).at("episodes").get<int>()) + ")</small></td>";
      h += "</tr>";
    }
  };
  for (const Json* j : {&bc, &rl}) {
    rows(*j, "expert-step", j == &bc);
    if (j->contains("suitable-room")) rows(j->at("suitable-room"), "suitable-room", j == &bc);
  }
  return h + "</table>";
}

std::string Vqa(const std::string& study) {
  const std::string path = study + "/vqa_eval.json";
  if (!fs::exists(path)) return Missing(path);
  const Json v = LoadJsonFile(path);
  std::string h = "<table id=\"vqa\"><tr><th>split</th><th>questions</th><th>accuracy %</th>"
                  "<th>MRR</th><th>question-only %</th><th>answer prior %</th></tr>";
  for (const char* s : {"val", "test"}) {
    if (!v.contains(s)) continue;
    const Json& x = v[s];
    h += std::string("<tr><td>") + s + "</td><td>" + std::to_string(x.at("count").get<int>()) +
         "</td><td>" + Fixed(100 * x.at("accuracy").get<double>(), 1) + "</td><td>" +
         Fixed(x.at("mrr").get<double>(), 3) + "</td><td>" +
         (x.contains("question_only_baseline")
              ? Fixed(100 * x.at("question_only_baseline").get<double>(), 1)
              : "-") +
         "</td><td>" +
         (x.contains("answer_prior_baseline")
              ? Fixed(100 * x.at("answer_prior_baseline").get<double>(), 1)
              : "-") +
         "</td></tr>";
  }
  return h + "</table><p>EQA v1 reports 58.5% test accuracy with ground-truth navigation.</p>";
}

std::string Timings(const std::string& study, const Json& table) {
  std::string h = "<table id=\"timings\"><tr><th>stage</th><th>seconds</th></tr>";
  for (const char* f : {"cnn.ckpt.json", "vqa.ckpt.json", "master.ckpt.json", "subpolicies.ckpt.json",
                        "pacman.ckpt.json", "rl/master.ckpt.json", "rl/pacman.ckpt.json"}) {
    const std::string p = study + "/" + f;
    if (!fs::exists(p)) continue;
    const Json j = LoadJsonFile(p);
    double s = 0;
    for (const char* k : {"seconds", "feature_seconds"})
      if (j.contains(k) && j.at(k).is_number()) s += j.at(k).get<double>();
    h += std::string("<tr><td>train ") + f + "</td><td>" + Fixed(s, 0) + "</td></tr>";
  }
  double rl = 0;
  int runs = 0;
  if (fs::exists(study + "/rl"))
    for (const auto& e : fs::directory_iterator(study + "/rl")) {
      const std::string n = e.path().filename().string();
      if (n.rfind("sub_", 0) != 0 || n.size() < 10 || n.substr(n.size() - 10) != ".ckpt.json") continue;
      const Json j = LoadJsonFile(e.path().string());
      rl += j.value("seconds", 0.0);
      ++runs;
    }
  if (runs) h += "<tr><td>RL sub-policy runs (" + std::to_string(runs) + ")</td><td>" + Fixed(rl, 0) + "</td></tr>";
  for (const auto& [label, row] : table.at("rows").items())
    h += "<tr><td>eval eqa: " + HtmlEscape(label) + " (" + std::to_string(row.value("episodes", 0)) +
         " episodes)</td><td>" + Fixed(row.value("seconds", 0.0), 1) + "</td></tr>";
  return h + "</table>";
}

std::string Gallery(const std::string& study, const Json& table, const std::string& out_dir,
                    const ReportOptions& o, int* images) {
  const std::string data_dir = study + "/data";
  if (!fs::exists(data_dir + "/dataset.json")) return Missing(data_dir);
  const eqa::Dataset d = eqa::LoadDataset(data_dir);
  std::string h;
  for (const auto& [label, row] : table.at("rows").items()) {
    if (label.find(" seed ") != std::string::npos) continue;
    const std::string traces_path = study + "/eval/traces_" + RowSlug(label) + ".json";
    if (!fs::exists(traces_path)) continue;
    std::string recorded;
    const std::vector<Trace> traces = task::LoadTraces(traces_path, &recorded);
    // Each shown trace with its question (checked to be the study's own).
    std::vector<std::pair<const Trace*, const eqa::QuestionRecord*>> right, wrong;
    for (const Trace& t : traces) {
      if (t.k != o.gallery_k) continue;
      auto& v = t.answer == t.truth ? right : wrong;
      if (static_cast<int>(v.size()) < o.gallery_per_kind)
        v.push_back({&t, &QuestionOfTrace(d, recorded, t, traces_path)});
    }
    h += "<h3>" + HtmlEscape(label) + "</h3><div class=\"gallery\">";
    for (const auto* list : {&right, &wrong})
      for (const auto& [t, rec] : *list) {
        const std::string rel = "gallery/" + RowSlug(label) + "_q" + std::to_string(t->question_id);
        const eqa::QuestionRecord& r = *rec;
        EpisodeRenderOptions eo = EpisodeRenderOptions::MapAndStrip(80, 6, 25);
        eo.markers.push_back({r.target.pose.x, r.target.pose.z});
        RenderEpisode(*t, d.HouseOf(r.question), d.config.agent, out_dir + "/" + rel, eo);
        *images += 2;
        const bool ok = t->answer == t->truth;
        h += "<div class=\"episode\"><p><b class=\"" + std::string(ok ? "ok" : "bad") + "\">" +
             (ok ? "right" : "wrong") + "</b>: " + HtmlEscape(t->question) + " &rarr; " +
             HtmlEscape(t->answer) + " (truth " + HtmlEscape(t->truth) + ")</p><img src=\"" + rel +
             "/map.png\" alt=\"map\"><br><img src=\"" + rel + "/strip.png\" alt=\"frames\"></div>";
      }
    h += "</div>";
  }
  return h.empty() ? Missing("traces in " + study + "/eval") : h;
}

}  // namespace

// The headline gaps between this study and the paper, with their reasons:
// the measured figures from the table and the VQA report, the reasons from
// what is known to differ (docs/evaluation.md).
std::string AgainstPaper(const Json& table, const std::string& study) {
  auto accuracy = [&](const std::string& row, const char* k) -> double {
    const Json& rows = table.at("rows");
    if (!rows.contains(row) || !rows[row].is_object() || !rows[row].contains(k)) return -1;
    const Json& c = rows[row][k];
    return c.is_object() && c.contains("accuracy") && c["accuracy"].is_number()
               ? c["accuracy"].get<double>() : -1;
  };
  std::string h = "<div class=\"box\"><b>Against the paper</b><ul>";
  for (const PaperRow& p : kPaperRows) {
    const double t50 = accuracy(p.label, "T-50"), t10 = accuracy(p.label, "T-10");
    if (t50 < 0) continue;
    h += "<li>" + HtmlEscape(p.label) + ": T-10 " + Fixed(t10, 1) + "% (paper " +
         Fixed(p.accuracy[0], 1) + "%), T-50 <b>" + Fixed(t50, 1) + "%</b> (paper " +
         Fixed(p.accuracy[2], 1) + "%, " + (t50 >= p.accuracy[2] ? "+" : "") +
         Fixed(t50 - p.accuracy[2], 1) + " points).</li>";
  }
  const std::string vqa_path = study + "/vqa_eval.json";
  if (fs::exists(vqa_path)) {
    const Json v = LoadJsonFile(vqa_path);
    if (v.contains("test") && v["test"].is_object() && v["test"].value("accuracy", -1.0) >= 0)
      h += "<li>VQA with the expert's frames (test): <b>" +
           Fixed(100 * v["test"]["accuracy"].get<double>(), 1) +
           "%</b> (paper's VQA 58.5%): our houses are generated, with clean renders, fewer "
           "colours and objects, so answering from the right view is easier than in SUNCG.</li>";
  }
  const double oracle = accuracy("oracle", "T-50");
  if (oracle >= 0)
    h += "<li>Oracle (expert path + the same VQA) at T-50: " + Fixed(oracle, 1) +
         "%: an agent's gap to it is navigation and its own final view, not the answering "
         "model's knowledge.</li>";
  h += "<li>Why the agents fall short of the paper far from the target: our houses, "
       "budgets and models are smaller (CPU-sized networks, hours of training on 2 cores, not "
       "days on GPUs), and the houses are not SUNCG's; <code>scripts/call_breakdown.py</code> and "
       "<code>scripts/answer_gap.py</code> on this study's Table 1 show where T-50 episodes end "
       "and how often each ending answers right.</li>";
  return h + "</ul></div>";
}

// Section headings with anchors, and the contents list they make.
struct Sections {
  std::vector<std::pair<std::string, std::string>> list;  // id, title
  std::string Heading(const std::string& id, const std::string& title) {
    list.emplace_back(id, title);
    return "<h2 id=\"" + id + "\">" + HtmlEscape(title) + "</h2>";
  }
  std::string Contents() const {
    std::string h = "<nav><b>Contents</b><ol>";
    for (const auto& [id, title] : list)
      h += "<li><a href=\"#" + id + "\">" + HtmlEscape(title) + "</a></li>";
    return h + "</ol></nav>";
  }
};

std::vector<std::string> ReportPageEntries() { return {"index.html", "stats", "fig3", "gallery"}; }

int WriteStudyReport(const std::string& study, const std::string& out_dir, const ReportOptions& o) {
  const std::string table_path = study + "/eval/table1.json";
  if (!fs::exists(table_path))
    ThrowInputError(table_path, "table1", "not found: STUDY_DIR must be a scripts/pipeline.sh output");
  const Json table = task::LoadTable1(table_path);
  if (!table.contains("rows") || !table.at("rows").is_object())
    ThrowInputError(table_path, "rows", "missing: not a table nmc eval eqa wrote");
  MakeDirs(out_dir);
  int images = 0;
  std::string h =
      "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>" + HtmlEscape(o.title) +
      "</title><style>body{font-family:sans-serif;margin:2em;max-width:1500px;color:#222}"
      "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 7px}"
      "th{background:#eee}tr.paper td{color:#666;font-style:italic}small{color:#555}"
      ".missing{color:#a01818}.ok{color:#186a18}.bad{color:#a01818}"
      "figure{display:inline-block;margin:0.5em;width:46%;vertical-align:top}figure img{width:100%}"
      "img{max-width:100%;border:1px solid #ccc}"
      ".gallery{display:flex;flex-wrap:wrap;gap:1em}.episode{max-width:520px}pre{background:#f5f5f5;"
      "padding:1em}.box{border:2px solid #c08020;background:#fff8ec;padding:0.5em 1em;"
      "max-width:1100px}nav ol{columns:2;max-width:700px}</style></head><body>";
  h += "<h1>" + HtmlEscape(o.title) + "</h1>";
  const std::string code = ReadText(study + "/../CODE_VERSION");
  std::time_t now = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  // The study's folder name, not the machine path it lies at.
  fs::path study_dir = fs::path(study).lexically_normal();
  if (!study_dir.has_filename()) study_dir = study_dir.parent_path();  // "study/"
  const std::string study_name = study_dir.filename().string();
  h += "<p>Study <code>" + HtmlEscape(study_name) + "</code>; report written " + when + " on " +
       HtmlEscape(Machine()) + (code.empty() ? "" : "; study code: " + HtmlEscape(code)) + ".</p>";
  h += Guarded(table_path, [&] { return AgainstPaper(table, study); });
  const size_t contents_at = h.size();  // filled in once every section is known
  Sections sec;

  h += sec.Heading("dataset", "Dataset");
  const std::string stats = ReadText(study + "/stats.txt");
  h += stats.empty() ? Missing(study + "/stats.txt") : "<pre>" + HtmlEscape(stats) + "</pre>";
  const std::pair<const char*, const char*> stats_figures[] = {
      {"path_lengths", "Expert path lengths (actions per question)"},
      {"d0_T30", "Distance to the target at the T-30 spawns (m)"},
      {"questions_per_type", "Questions per type"},
      {"subgoal_share", "Share of each subgoal by distance to the target (Fig. 4b)"}};
  h += Figures(study + "/data/stats", out_dir, "stats", stats_figures, &images);

  h += sec.Heading("table1", "Table 1") + "<p>Split: " + HtmlEscape(table.value("split", std::string("test"))) +
       "; intervals: 95% percentile bootstrap over questions (10,000 resamples). Paper rows "
       "(italic) are EQA v1 test figures, on other houses and a different simulator; d in "
       "EQA's connMap metres both.</p>" +
       Guarded(table_path, [&] { return Table1(table); });
  h += "<h3>NMC (BC+A3C) against PACMAN (BC+REINFORCE), paired</h3>" +
       Guarded(table_path, [&] { return Paired(table, table_path); });
  h += "<h3>RL seeds</h3>" + Guarded(table_path, [&] { return Seeds(table); });

  h += sec.Heading("fig3", "Fig. 3: sub-policy fine-tuning and the master's cloning");
  const std::pair<const char*, const char*> fig3[] = {
      {"fig3_exit-room", "Fig. 3a: exit-room success over RL, BC+A3C and A3C from scratch"},
      {"fig3_find-room", "Fig. 3b: find-room success over RL, BC+A3C and A3C from scratch"},
      {"fig3_find-object", "Fig. 3c: find-object success over RL, BC+A3C and A3C from scratch"},
      {"fig3d_master_bc", "Fig. 3d: the master's behaviour cloning"}};
  h += Figures(study + "/fig3", out_dir, "fig3", fig3, &images);
  const std::string master = study + "/master.ckpt.eval.json";
  h += Guarded(master, [&] {
    std::string part;
    if (fs::exists(master)) {
      const Json m = LoadJsonFile(master);
      part += "<p>Master (BC), teacher-forced along the expert's trajectory, multiset IoU with the "
           "ground-truth subgoal sequence on " + m.value("split", std::string("val")) + ": <b>" +
           Fixed(100 * m.value("iou", 0.0), 1) + "%</b> (" + std::to_string(m.value("questions", 0)) +
           " questions; per-decision accuracy " + Fixed(100 * m.value("accuracy", 0.0), 1) +
           "%; the paper: ~48%).</p>";
      if (m.contains("free_running")) {
        const Json& f = m.at("free_running");
        part += "<p>Master (BC) free-running from the start of the expert path, each of its "
             "subgoals executed by an expert (ideal sub-policies): order-aware IoU (longest common "
             "subsequence) <b>" + Fixed(100 * f.value("ordered_iou", 0.0), 1) + "%</b>, multiset IoU " +
             Fixed(100 * f.value("multiset_iou", 0.0), 1) + "% (answer left out of both; " +
             std::to_string(f.value("questions", 0)) + " questions). Not the paper's measure.</p>";
      }
    } else {
      part += Missing(master);
    }
    return part;
  });
  h += sec.Heading("subpolicies", "Sub-policy success") + Guarded("sub-policy evaluations", [&] { return SubPolicies(study); });
  h += sec.Heading("vqa", "VQA with ground-truth navigation") + Guarded(study + "/vqa_eval.json", [&] { return Vqa(study); });
  h += sec.Heading("timings", "Timings") + Guarded("training reports", [&] { return Timings(study, table); });
  h += sec.Heading("gallery", "Gallery (T-" + std::to_string(o.gallery_k) +
                                  ", successes then failures)") +
       Guarded("gallery", [&] { return Gallery(study, table, out_dir, o, &images); });
  h.insert(contents_at, sec.Contents());
  // Filled in by the browser: what rendered (the report's Chromium check
  // reads it from the DOM).
  h += "<p id=\"render-check\">not rendered by a browser</p><script>window.addEventListener('load',"
       "function(){var im=document.images,ok=0;for(var i=0;i<im.length;i++)if(im[i].complete&&"
       "im[i].naturalWidth>0)ok++;var t=document.getElementsByTagName('table');var rows=0;for(var "
       "j=0;j<t.length;j++)rows+=t[j].rows.length;document.getElementById('render-check')."
       "textContent='rendered: images '+ok+'/'+im.length+', tables '+t.length+', table rows '+"
       "rows;});</script></body></html>\n";
  WriteFileAtomic(out_dir + "/index.html", h);
  return images;
}

}  // namespace nmc::eval

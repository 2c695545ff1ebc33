#include "nmc/eval/demo.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "nmc/core/binary_io.h"
#include "nmc/core/stopwatch.h"
#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/core/image.h"
#include "nmc/core/rng.h"
#include "nmc/eqa/build.h"
#include "nmc/eqa/questions.h"
#include "nmc/eqa/typed_question.h"
#include "nmc/eval/episode_render.h"
#include "nmc/expert/lifting.h"
#include "nmc/render/topdown_map.h"
#include "nmc/sim/catalog.h"
#include "nmc/sim/generator.h"

namespace nmc::eval {

ShippedModels LoadShippedModels(const std::string& dir, bool verify) {
  ShippedModels m;
  static_cast<task::ModelsManifest&>(m) = task::LoadModelsManifest(dir, verify);
  // The protocol the shipped models were evaluated under (their Table 1's
  // executor settings), so that the demo shows what that table measured.
  const Json& t = m.manifest.contains("table1") ? m.manifest["table1"] : Json();
  if (t.is_object() && t.contains("executor"))
    m.executor = agent::ExecutorConfigFromJson(
        JsonReader(t["executor"], dir + "/manifest.json", "table1.executor"));
  if (m.manifest.contains("baselines")) {
    const JsonReader b(m.manifest["baselines"], dir + "/manifest.json", "baselines");
    m.question_only_pct = b.Double("question_only_pct");
    if (!(m.question_only_pct >= 0 && m.question_only_pct <= 100))
      b.Field("question_only_pct").Fail("expected a percentage in [0, 100]");
  }
  return m;
}

namespace {

// The best row's validation scores in words, from the manifest's
// best.selection as scripts/best_row.py writes it ({"chosen_by",
// "validation": {row: {"T-30", "T-50", "questions"}}}); fields of another
// shape are left out (the selection is a record, not checked).
std::string SelectionNote(const Json& best) {
  std::string note = "the best of the shipped study's rows on validation";
  const Json* sel = best.contains("selection") ? &best["selection"] : nullptr;
  if (!sel || !sel->is_object()) return note;
  if (sel->contains("chosen_by") && (*sel)["chosen_by"].is_string())
    note += ", chosen by " + (*sel)["chosen_by"].get<std::string>();
  const Json& v = sel->contains("validation") ? (*sel)["validation"] : Json();
  const std::string label = best.at("label").get<std::string>();
  if (!v.is_object() || !v.contains(label) || !v[label].is_object()) return note;
  const Json& r = v[label];
  auto pct = [&](const char* k) {
    return r.contains(k) && r[k].is_number() ? Fixed(r[k].get<double>(), 1) + "%" : std::string("?");
  };
  note += ", among " + std::to_string(v.size()) + " rows: T-30 " + pct("T-30") + ", T-50 " + pct("T-50");
  if (r.contains("questions") && r["questions"].is_number_integer())
    note += " on " + std::to_string(r["questions"].get<int64_t>()) + " validation questions";
  return note;
}

}  // namespace

DemoAgent ShippedRow(const ShippedModels& m, const std::string& row) {
  DemoAgent a;
  auto nmc = [&](const std::string& label, const char* master, const char* sub) {
    a.label = label;
    a.agent = "nmc";
    a.checkpoints.master = m.Path(master);
    a.checkpoints.subpolicies = m.Path(sub);
  };
  auto pacman = [&](const std::string& label, const char* role) {
    a.label = label;
    a.agent = "pacman";
    a.checkpoints.pacman = m.Path(role);
  };
  if (row == "best") {
    if (!m.manifest.contains("best") || !m.manifest["best"].is_object())
      ThrowInputError(m.dir + "/manifest.json", "best",
                      "holds no best row (nmc models ship --best); the rows it holds: nmc, pacman, "
                      "nmc_bc, pacman_bc");
    const Json& b = m.manifest["best"];
    const std::string label = b.at("label").get<std::string>() + " (best on validation)";
    if (b.at("agent") == "nmc")
      nmc(label, "best_master", "best_subpolicies");
    else
      pacman(label, "best_pacman");
    if (m.Has("best_vqa")) a.vqa = m.Path("best_vqa");
    a.note = SelectionNote(b);
  } else if (row == "nmc") {
    nmc("NMC (BC+A3C)", "nmc_rl_master", "nmc_rl_subpolicies");
  } else if (row == "pacman") {
    pacman("PACMAN (BC+REINFORCE)", "pacman_rl");
  } else if (row == "nmc_bc") {
    nmc("NMC (BC)", "nmc_bc_master", "nmc_bc_subpolicies");
  } else if (row == "pacman_bc") {
    pacman("PACMAN (BC)", "pacman_bc");
  } else {
    ThrowInputError("shipped row", row, "expected best, nmc, pacman, nmc_bc or pacman_bc");
  }
  const std::string table_label =
      row == "best" ? m.manifest["best"].at("label").get<std::string>() : a.label;
  const Json& t = m.manifest.contains("table1") ? m.manifest["table1"] : Json();
  if (t.is_object() && t.contains("rows") && t["rows"].is_object() && t["rows"].contains(table_label))
    a.expected = t["rows"][table_label];
  return a;
}

std::vector<DemoAgent> ShippedAgents(const ShippedModels& m, bool all) {
  std::vector<DemoAgent> out;
  if (m.manifest.contains("best") && m.manifest["best"].is_object())
    out.push_back(ShippedRow(m, "best"));
  out.push_back(ShippedRow(m, "nmc"));
  out.push_back(ShippedRow(m, "pacman"));
  if (all) {
    out.push_back(ShippedRow(m, "nmc_bc"));
    out.push_back(ShippedRow(m, "pacman_bc"));
    DemoAgent o;
    o.label = "oracle";
    o.agent = "oracle";
    out.push_back(o);
  }
  return out;
}

namespace {

std::string Joined(const std::vector<std::string>& tokens) {
  std::string s;
  for (const std::string& t : tokens) s += (s.empty() ? "" : " ") + t;
  return s;
}

void Progress(const DemoConfig& config, const std::string& what) {
  if (config.progress) std::fprintf(stderr, "%s\n", what.c_str());
}

// The typed question's record: matched against the templates, resolved in
// the house (with its ground truth), its expert path and T-k spawns drawn
// as the dataset draws them. Throws InputError with the reason when the
// question fits no template or the house does not determine its answer.
eqa::QuestionRecord TypedQuestionRecord(const env::HouseWorld& world, const eqa::DatasetConfig& dc,
                                        const DemoConfig& config, DemoRun* run) {
  const eqa::TypedQuestion q = eqa::ParseTypedQuestion(config.question);
  for (const auto& [from, to] : q.replaced)
    run->notes.push_back("read '" + from + "' as '" + to + "'");
  if (!q.matched) {
    std::string msg = "matches none of the question templates (";
    for (const std::string& e : eqa::TemplateExamples()) msg += "\"" + e + "\" ";
    msg.back() = ')';
    msg += "; the nearest supported phrasings: ";
    for (size_t i = 0; i < q.nearest.size(); ++i) msg += (i ? ", \"" : "\"") + q.nearest[i] + "\"";
    ThrowInputError("question \"" + config.question + "\"", "", msg);
  }
  const eqa::TypedResolution r = eqa::ResolveTypedQuestion(q, world.house());
  const std::string where = " (house seed " + std::to_string(config.house_seed) + ")";
  if (!r.resolved) {
    std::set<std::string> kinds;  // what the user could ask about instead
    for (const sim::Object& o : world.house().objects)
      if (!sim::ObjectCatalog()[o.type].tiny) kinds.insert(eqa::Spoken(sim::ObjectCatalog()[o.type].name));
    std::string have;
    for (const std::string& k : kinds) have += (have.empty() ? "" : ", ") + k;
    ThrowInputError("question \"" + q.text + "\"", "",
                    r.why + where + ", so it has no single answer; try another question or "
                    "--house-seed (this house has: " + have + ")");
  }
  Rng rng(DeriveSeed(config.house_seed, Fnv1a64(q.text.data(), q.text.size())));
  eqa::QuestionRecord rec;
  if (!eqa::ComputeExpert(world, r.question, dc, &rng, &rec))
    ThrowInputError("question \"" + q.text + "\"", "",
                    "the expert finds no path to the target" + where + "; try another --house-seed");
  rec.question.id = 0;
  run->typed_has_truth = true;
  return rec;
}

}  // namespace

const FieldTable<DemoConfig>& DemoConfigFields() {
  using C = DemoConfig;
  static const FieldTable<C> t =
      FieldTable<C>("DemoConfig", "demo setting")
          .Seed("house_seed", &C::house_seed, "generator seed of the house (far from every preset's)")
          .Int("questions", &C::questions, 1, 50, "questions to ask")
          .Int("k", &C::k, 10, 50, "spawn: k actions before the end of the expert path (10, 30, 50)")
          .Int("threads", &C::threads, 1, 256, "CPU threads")
          .String("question", &C::question, {}, "a typed question (nmc ask) instead of the house's own")
          .Bool("progress", &C::progress, "print each stage on stderr")
          .Check([](const C& c, const auto& fail) {
            if (c.k != 10 && c.k != 30 && c.k != 50) fail("k", std::to_string(c.k) + " is not one of 10, 30, 50");
          });
  return t;
}

std::unique_ptr<DemoRun> RunDemo(const ShippedModels& models, const std::vector<DemoAgent>& agents,
                                 const DemoConfig& config) {
  DemoConfigFields().Validate(config, "demo settings");
  const auto t0 = std::chrono::steady_clock::now();
  torch::set_num_threads(config.threads);
  auto run = std::make_unique<DemoRun>();
  run->agents = agents;
  run->question_only_pct = models.question_only_pct;
  eqa::Dataset& d = run->data;
  d.config = models.dataset;
  d.houses = {sim::GenerateHouse(config.house_seed, models.dataset.generator)};
  const sim::House& house = d.houses.front();
  d.split_of[house.name] = eqa::Split::kTest;
  const env::HouseWorld expert_world(house, models.dataset.agent);
  // A typed question is checked before the models load.
  if (!config.question.empty())
    d.questions = {TypedQuestionRecord(expert_world, models.dataset, config, run.get())};
  agent::VqaBundle vqa = agent::LoadVqa(models.Path("vqa"));
  nn::MultitaskCnn cnn = agent::LoadCnn(models.Path("cnn"));
  d.vocab = vqa.vocab;
  d.answers = vqa.answers;
  Progress(config, "models loaded from " + models.dir);

  if (config.question.empty()) {
    // The house's questions that the models can take.
    std::vector<eqa::QuestionRecord> all = eqa::BuildHouseQuestions(
        expert_world, models.dataset, 4 * config.questions, config.house_seed);
    for (eqa::QuestionRecord& r : all) {
      std::vector<std::string> unknown;
      vqa.vocab.Encode(r.question.text, &unknown);
      if (!unknown.empty())
        run->skipped.push_back("\"" + r.question.text + "\": words outside the vocabulary (" +
                               Joined(unknown) + ")");
      else if (vqa.answers.Id(r.question.answer) < 0)
        run->skipped.push_back("\"" + r.question.text + "\": answer '" + r.question.answer +
                               "' is not among the VQA model's answers");
      else if (static_cast<int>(d.questions.size()) < config.questions)
        d.questions.push_back(std::move(r));
    }
  } else {
    vqa.vocab.Encode(d.questions.front().question.text, &run->unknown_words);
    if (vqa.answers.Id(d.questions.front().question.answer) < 0)
      run->notes.push_back("the true answer '" + d.questions.front().question.answer +
                           "' is not among the VQA model's answers, so no agent can give it");
  }
  Progress(config, "house " + house.name + ": " + std::to_string(d.questions.size()) +
                       " question(s) with expert paths");
  for (size_t i = 0; i < d.questions.size(); ++i) d.questions[i].question.id = static_cast<int>(i);
  if (d.questions.empty())
    ThrowInputError("house seed " + std::to_string(config.house_seed), "questions",
                    "the house has no question the shipped models can take; try another seed");

  run->worlds = std::make_unique<env::Worlds>(d.houses, d.config.agent, cnn->config().image_size);
  for (const EpisodeSpec& s : agent::EqaEpisodes(d, eqa::Split::kTest, *run->worlds))
    if (s.k == config.k) run->specs.push_back(s);
  agent::FeatureExtractor fx(cnn, config.threads);
  const agent::ExecutorConfig& ec = models.executor;
  std::map<std::string, agent::VqaBundle> own_vqa;  // the agents' own VQA models, by path
  for (const DemoAgent& a : agents) {
    // The house's questions were kept for the shipped VQA model's words and
    // answers; every other model must read them too. A typed question may
    // hold words no model knows: they read as <UNK>, and the page says so.
    agent::DatasetWords words;
    if (config.question.empty()) words = agent::WordsOf(d, "the demo house's questions");
    agent::VqaBundle* answers = &vqa;
    if (!a.vqa.empty()) {
      auto it = own_vqa.find(a.vqa);
      if (it == own_vqa.end()) it = own_vqa.emplace(a.vqa, agent::LoadVqa(a.vqa, words)).first;
      answers = &it->second;
    }
    agent::LoadOptions load;
    load.words = words;
    const agent::LoadedAgent loaded = agent::LoadAgent(a.agent, a.checkpoints, load);
    run->traces.push_back(agent::RunEpisodes(loaded, run->specs, answers, &fx, ec, false));
    const auto columns = agent::ScoreEqaEpisodes(d, run->specs, run->traces.back());
    run->metrics.push_back(columns.empty() ? std::vector<EpisodeMetrics>{}
                                           : columns.begin()->second.metrics);
    Progress(config, a.label + ": " + std::to_string(run->specs.size()) + " episode(s) run");
  }
  run->seconds = SecondsSince(t0);
  return run;
}

Json DemoRecord(const DemoRun& run, const DemoConfig& config) {
  Json j = {{"house_seed", config.house_seed}, {"k", config.k}, {"questions", Json::array()}};
  for (const EpisodeSpec& s : run.specs) j["questions"].push_back(s.record->question.text);
  for (size_t a = 0; a < run.agents.size(); ++a) {
    Json answers = Json::array(), actions = Json::array();
    for (const Trace& t : run.traces[a]) {
      answers.push_back(t.answer);
      actions.push_back(t.actions.size());
    }
    j["agents"][run.agents[a].label] = {{"answers", answers}, {"actions", actions}};
  }
  return j;
}

namespace {

constexpr const char* kPageStyle =
    "body{font-family:sans-serif;margin:2em;max-width:1400px;color:#222}"
    "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px 8px;"
    "text-align:left}th{background:#eee}.ok{color:#186a18;font-weight:bold}"
    ".bad{color:#a01818;font-weight:bold}img{max-width:100%;border:1px solid #ccc}"
    ".agents{display:flex;gap:1em;flex-wrap:wrap}.agent{flex:1 1 820px;max-width:820px}"
    ".flag{background:#fde8c8;border-radius:3px;padding:0 4px;font-size:90%}"
    "section{border-top:2px solid #ddd;margin-top:2em}";

// d0 of the question's T-k spawn.
double SpawnD0(const eqa::QuestionRecord& r, int k) {
  for (const eqa::SpawnPoint& s : r.spawns)
    if (s.k == k) return s.d0_m;
  return 0;
}

}  // namespace

std::string Fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::vector<std::string> EpisodeFlags(const Trace& t, const EpisodeMetrics& m, bool has_target) {
  std::vector<std::string> flags;
  // The longest run of actions that left the position where it was.
  int still = 0, longest = 0;
  for (size_t i = 1; i < t.poses.size(); ++i) {
    const bool moved = t.poses[i].x != t.poses[i - 1].x || t.poses[i].z != t.poses[i - 1].z;
    still = moved ? 0 : still + 1;
    longest = std::max(longest, still);
  }
  const bool right = has_target && t.answer == t.truth;
  if (longest >= kStuckActions && !right)
    flags.push_back("stuck (" + std::to_string(longest) + " actions without moving)");
  if (!t.stopped) flags.push_back("hit the action cap");
  if (has_target && !m.reached_room && (right || t.stopped))
    flags.push_back(right ? "lucky: right from outside the target's room" : "answered away from the target");
  return flags;
}

namespace {

std::string FlagsHtml(const std::vector<std::string>& flags) {
  std::string h;
  for (const std::string& f : flags) h += " <span class=\"flag\">" + HtmlEscape(f) + "</span>";
  return h;
}

}  // namespace

namespace {

// What a shipped row scored on the study's test split at T-k, for the score
// cell; empty when the manifest's Table 1 has no such row.
std::string ExpectedHtml(const DemoAgent& a, int k, double question_only_pct) {
  const std::string key = "T-" + std::to_string(k);
  if (!a.expected.is_object() || !a.expected.contains(key) || !a.expected[key].is_object()) return "";
  const Json& col = a.expected[key];
  if (!col.contains("accuracy") || !col["accuracy"].is_number()) return "";
  std::string s = "<br><small>expected on test at " + key + ": " + Fixed(col["accuracy"].get<double>(), 1) + "%";
  if (col.contains("ci95") && col["ci95"].is_object() && col["ci95"].contains("accuracy")) {
    const Json& ci = col["ci95"]["accuracy"];
    if (ci.is_object() && ci.contains("lo") && ci.contains("hi") && ci["lo"].is_number() && ci["hi"].is_number())
      s += " [" + Fixed(ci["lo"].get<double>(), 1) + ", " + Fixed(ci["hi"].get<double>(), 1) + "]";
  }
  if (question_only_pct >= 0) s += "; question-only " + Fixed(question_only_pct, 1) + "%";
  return s + "</small>";
}

}  // namespace

std::vector<std::string> SharedNavigationNotes(const std::vector<DemoAgent>& agents) {
  std::vector<std::string> notes;
  // models ship gives checkpoints of the same bytes one file, which the
  // manifest reader checks, so the same policies are the same paths.
  std::vector<std::string> policies;
  for (const DemoAgent& a : agents)
    policies.push_back(a.agent + ":" + a.checkpoints.master + "," + a.checkpoints.subpolicies + "," +
                       a.checkpoints.pacman);
  for (size_t i = 0; i < agents.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (agents[i].agent != "oracle" && policies[i] == policies[j]) {
        notes.push_back(agents[i].label + " navigates with the same policies as " + agents[j].label +
                        " (the same files): it walks the same paths, and only its VQA model, which "
                        "answers, differs.");
        break;
      }
  return notes;
}

std::vector<std::string> DemoPageEntries() { return {"index.html", "house.png", "episodes"}; }

void WriteDemoPage(const DemoRun& run, const DemoConfig& config, const std::string& out_dir) {
  MakeDirs(out_dir + "/episodes");
  const sim::House& house = run.data.houses.front();
  render::MapOptions mo;
  mo.num_headings = run.data.config.agent.num_headings;
  SavePng(out_dir + "/house.png", render::RenderTopDownMap(house, mo));
  std::string h = "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>NMC demo: " +
                  HtmlEscape(house.name) + "</title><style>" + kPageStyle + "</style></head><body>";
  h += "<h1>Embodied question answering in a house the models never saw</h1>";
  if (!config.question.empty())
    h += "<p>Your question: <b>" + HtmlEscape(config.question) + "</b>, asked as the question "
         "template reads it, with its own expert path and spawn (drawn among the poses farthest "
         "from its target, as the dataset draws them).</p>";
  for (const std::string& n : run.notes) h += "<p><small>Note: " + HtmlEscape(n) + ".</small></p>";
  h += "<p>House <b>" + HtmlEscape(house.name) + "</b> (generator seed " +
       std::to_string(config.house_seed) + ", " + std::to_string(house.rooms.size()) +
       " rooms). Each agent is walked along the expert's path (its recurrent state "
       "teacher-forced) up to " + std::to_string(config.k) +
       " actions before the target (T-" + std::to_string(config.k) +
       "), then navigates from its first-person frames alone and answers (the oracle instead "
       "follows the expert path to its end). On the maps: the green dot is where the agent "
       "started, the red dot where it ended, the line its path coloured by subgoal (NMC; the "
       "legend names them) or in one colour (PACMAN), with a tick for its heading; the magenta "
       "bullseye is the question's target view. " +
       std::to_string(run.specs.size()) + (run.specs.size() == 1 ? " question; " : " questions; ") +
       Fixed(run.seconds, 1) +
       " s in all (house, questions, models and every agent's episodes).</p>";
  for (const DemoAgent& a : run.agents)
    if (!a.note.empty()) h += "<p><b>" + HtmlEscape(a.label) + "</b>: " + HtmlEscape(a.note) + ".</p>";
  h += "<img src=\"house.png\" alt=\"house map\" style=\"max-width:600px\">";
  // Summary table.
  h += "<h2>Answers</h2><table id=\"answers\"><tr><th>#</th><th>question</th><th>truth</th>";
  for (const DemoAgent& a : run.agents)
    h += "<th>" + HtmlEscape(a.label) + "<br>answer (d<sub>T</sub> m)</th>";
  h += "</tr>";
  for (size_t i = 0; i < run.specs.size(); ++i) {
    const eqa::Question& q = run.specs[i].record->question;
    h += "<tr><td><a href=\"#q" + std::to_string(i) + "\">" + std::to_string(i + 1) +
         "</a></td><td>" + HtmlEscape(q.text) + "</td><td>" +
         (q.answer.empty() ? "<i>unknown</i>" : HtmlEscape(eqa::Spoken(q.answer))) + "</td>";
    for (size_t a = 0; a < run.agents.size(); ++a) {
      const Trace& t = run.traces[a][i];
      const bool ok = !q.answer.empty() && t.answer == q.answer;
      h += "<td><span class=\"" + std::string(q.answer.empty() ? "" : ok ? "ok" : "bad") + "\">" +
           HtmlEscape(eqa::Spoken(t.answer)) + (q.answer.empty() ? "" : ok ? " (right)" : " (wrong)") +
           "</span>" + (q.answer.empty() ? "" : " d<sub>T</sub> " + Fixed(run.metrics[a][i].dT, 2)) +
           FlagsHtml(EpisodeFlags(t, run.metrics[a][i], !q.answer.empty())) + "</td>";
    }
    h += "</tr>";
  }
  // The score of each agent over the questions with a ground truth.
  h += "<tr><th></th><th>score</th><th></th>";
  for (size_t a = 0; a < run.agents.size(); ++a) {
    int right = 0, scored = 0;
    for (size_t i = 0; i < run.specs.size(); ++i) {
      const std::string& truth = run.specs[i].record->question.answer;
      if (truth.empty()) continue;
      ++scored;
      right += run.traces[a][i].answer == truth;
    }
    h += "<th>" + HtmlEscape(run.agents[a].label) + ": " + std::to_string(right) + "/" +
         std::to_string(scored) + " right" + ExpectedHtml(run.agents[a], config.k, run.question_only_pct) +
         "</th>";
  }
  h += "</tr></table>";
  h += "<p><small>A handful of questions says little: the expected accuracy is the row's on the "
       "shipped study's test split (T-" + std::to_string(config.k) + ", 95% interval), with the "
       "question-only baseline (the most common answer to the question's text on the training "
       "split) beside it.</small></p>";
  for (const std::string& n : SharedNavigationNotes(run.agents))
    h += "<p><small>" + HtmlEscape(n) + "</small></p>";
  if (!run.unknown_words.empty()) {
    h += "<p class=\"bad\">Words outside the models' vocabulary (read as &lt;UNK&gt;): ";
    for (const std::string& w : run.unknown_words) h += HtmlEscape(w) + " ";
    h += "</p>";
  }
  // One section per question.
  for (size_t i = 0; i < run.specs.size(); ++i) {
    const eqa::QuestionRecord& r = *run.specs[i].record;
    const bool typed = r.question.answer.empty();  // no ground truth, no target
    h += "<section id=\"q" + std::to_string(i) + "\"><h2>" + std::to_string(i + 1) + ". " +
         HtmlEscape(r.question.text) + "</h2><p>Ground truth: <b>" +
         (r.question.answer.empty() ? "unknown (a typed question)" : HtmlEscape(eqa::Spoken(r.question.answer))) +
         "</b>" + (typed ? std::string("; no target (not one of the house's questions)")
                         : "; start d<sub>0</sub> " + Fixed(SpawnD0(r, config.k), 2) +
                               " m from the target") +
         ".</p><div class=\"agents\">";
    for (size_t a = 0; a < run.agents.size(); ++a) {
      const Trace& t = run.traces[a][i];
      const std::string rel = "episodes/q" + std::to_string(i) + "_" + RowSlug(run.agents[a].label);
      EpisodeRenderOptions o = EpisodeRenderOptions::MapAndStrip(96, 8, 30);
      if (!typed) o.markers.push_back({r.target.pose.x, r.target.pose.z});
      RenderEpisode(t, house, run.data.config.agent, out_dir + "/" + rel, o);
      const EpisodeMetrics& m = run.metrics[a][i];
      std::string plan;
      for (const SubgoalSpan& s : t.subgoals) plan += (plan.empty() ? "" : " &rarr; ") +
                                                    HtmlEscape(expert::SubgoalName(s.subgoal));
      const bool right = t.answer == r.question.answer;
      h += "<div class=\"agent\"><h3>" + HtmlEscape(run.agents[a].label) + ": <span class=\"" +
           (typed ? "" : right ? "ok" : "bad") + "\">" + HtmlEscape(eqa::Spoken(t.answer)) +
           (typed ? "" : right ? " (right)" : " (wrong)") + "</span>" +
           FlagsHtml(EpisodeFlags(t, m, !typed)) + "</h3><p>" + std::to_string(t.actions.size()) +
           " actions, " + (t.stopped ? "stopped" : "ran out of actions") +
           (typed ? std::string()
                  : "; d<sub>T</sub> " + Fixed(m.dT, 2) + " m, " +
                        (m.reached_room ? "in" : "not in") + " the target room") +
           (plan.empty() ? "" : "; subgoals: " + plan) + "</p><img src=\"" + rel +
           "/map.png\" alt=\"path of " + HtmlEscape(run.agents[a].label) + "\"><br><img src=\"" +
           rel + "/strip.png\" alt=\"frames of " + HtmlEscape(run.agents[a].label) + "\"></div>";
    }
    h += "</div></section>";
  }
  if (!run.skipped.empty()) {
    h += "<h2>Questions left out</h2><ul>";
    for (const std::string& s : run.skipped) h += "<li>" + HtmlEscape(s) + "</li>";
    h += "</ul>";
  }
  h += "</body></html>\n";
  WriteFileAtomic(out_dir + "/index.html", h);
}

}  // namespace nmc::eval

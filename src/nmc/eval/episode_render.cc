#include "nmc/eval/episode_render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/core/image.h"
#include "nmc/env/env.h"
#include "nmc/expert/lifting.h"
#include "nmc/render/renderer.h"
#include "nmc/render/topdown_map.h"

namespace nmc::eval {

namespace {

const char* kActionNames[] = {"forward", "left", "right", "stop"};

// Index of the span holding action i, or -1.
int SpanAt(const Trace& t, int i) {
  for (size_t s = 0; s < t.subgoals.size(); ++s)
    if (t.subgoals[s].start <= i && i < t.subgoals[s].end) return static_cast<int>(s);
  return -1;
}

std::string Header(const Trace& t) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s  T-%d  %zu actions%s", t.agent.c_str(), t.k, t.actions.size(),
                t.stopped ? ", stopped" : ", hit the cap");
  return buf;
}

}  // namespace

std::string SubgoalAt(const Trace& t, int i) {
  const int s = SpanAt(t, i);
  return s < 0 ? "" : expert::SubgoalName(t.subgoals[s].subgoal);
}

const eqa::QuestionRecord& QuestionOfTrace(const eqa::Dataset& d, const std::string& recorded,
                                           const Trace& t, const std::string& source) {
  if (!recorded.empty() && !d.checksum.empty() && recorded != d.checksum)
    ThrowInputError(source, "dataset",
                    "records dataset " + recorded + ", not the given one (" + d.checksum +
                        "): the traces ran on another dataset");
  for (const eqa::QuestionRecord& r : d.questions)
    if (r.question.id == t.question_id) {
      if (r.question.house != t.house || r.question.text != t.question)
        ThrowInputError(source, "question " + std::to_string(t.question_id),
                        "is \"" + t.question + "\" in " + t.house + " there, but \"" +
                            r.question.text + "\" in " + r.question.house +
                            " in the dataset: the traces ran on another dataset");
      return r;
    }
  ThrowInputError(source, "question " + std::to_string(t.question_id),
                  "is not a question of the dataset: the traces ran on another dataset");
}

std::vector<int> SubgoalColours(const Trace& t, std::vector<std::string>* labels) {
  std::vector<int> colour;
  labels->clear();
  for (const SubgoalSpan& s : t.subgoals) {
    const std::string name = expert::SubgoalName(s.subgoal);
    const auto it = std::find(labels->begin(), labels->end(), name);
    colour.push_back(static_cast<int>(it - labels->begin()));
    if (it == labels->end()) labels->push_back(name);
  }
  return colour;
}

void RenderEpisode(const Trace& t, const sim::House& house, const sim::AgentConfig& agent_in,
                   const std::string& out_dir, const EpisodeRenderOptions& o) {
  NMC_CHECK(house.name == t.house);
  MakeDirs(o.write_frames ? out_dir + "/frames" : out_dir);
  // The map: one colour per subgoal (a subgoal called twice keeps its
  // colour), the legend naming each once, in the order they were first
  // called.
  render::MapOptions mo;
  mo.pixels_per_m = o.pixels_per_m;
  mo.num_headings = agent_in.num_headings;
  mo.markers = o.markers;
  const std::vector<int> colour_of_span = SubgoalColours(t, &mo.segment_labels);
  for (size_t i = 0; i < t.poses.size(); ++i) {
    const int span = i == 0 ? SpanAt(t, 0) : SpanAt(t, static_cast<int>(i) - 1);
    mo.path.push_back({t.poses[i].x, t.poses[i].z, t.poses[i].heading, span < 0 ? -1 : colour_of_span[span]});
  }
  const Image plan = render::RenderTopDownMap(house, mo);
  // The question and the answer under the map, wrapped to its width.
  const std::vector<std::string> q_lines = WrapText("Q: " + t.question, 2, plan.width - 8);
  const std::vector<std::string> a_lines =
      WrapText("A: " + t.answer + " (truth: " + t.truth + ")   " + Header(t), 1, plan.width - 8);
  const int q_h = 22, a_h = 11;
  Image map(plan.width, plan.height + 6 + q_h * static_cast<int>(q_lines.size()) +
                            a_h * static_cast<int>(a_lines.size()),
            {255, 255, 255});
  Paste(&map, plan, 0, 0);
  int y = plan.height + 2;
  for (const std::string& l : q_lines) {
    DrawText(&map, 4, y, l, {20, 20, 20}, 2);
    y += q_h;
  }
  for (const std::string& l : a_lines) {
    DrawText(&map, 4, y, l, {20, 20, 20});
    y += a_h;
  }
  SavePng(out_dir + "/map.png", map);

  // First-person frames with the subgoal and the next action.
  sim::AgentConfig agent = agent_in;
  agent.image_size = o.frame_size;
  const env::HouseWorld world(house, agent);
  const int n = static_cast<int>(t.poses.size());
  const int every = o.sheet_every > 0 ? o.sheet_every : std::max(1, (n + 47) / 48);
  const int cols = 8, cell = o.frame_size + 4, caption = 24;
  std::vector<int> picks;
  for (int i = 0; i < n; i += every) picks.push_back(i);
  if (picks.back() != n - 1) picks.push_back(n - 1);
  const int rows = (static_cast<int>(picks.size()) + cols - 1) / cols;
  const int head = 44;
  Image sheet(cols * cell, head + rows * (cell + caption), {30, 30, 30});
  DrawText(&sheet, 4, 4, "Q: " + t.question, {255, 255, 255}, 2);
  DrawText(&sheet, 4, 24,
           "A: " + t.answer + " (truth: " + t.truth + ")   " + Header(t),
           t.answer == t.truth ? Rgb{120, 230, 120} : Rgb{240, 120, 120}, 1);
  // The strip: strip_frames poses spread evenly from the first to the last.
  std::vector<int> strip_picks;
  for (int j = 0; j < o.strip_frames; ++j)
    strip_picks.push_back(o.strip_frames == 1 ? n - 1
                                              : static_cast<int>(std::lround(
                                                    static_cast<double>(j) * (n - 1) /
                                                    (o.strip_frames - 1))));
  Image strip(std::max(1, o.strip_frames) * cell, cell + caption, {30, 30, 30});
  render::Frame frame;
  size_t next_pick = 0;
  for (int i = 0; i < n; ++i) {
    const bool sheet_pick = next_pick < picks.size() && picks[next_pick] == i;
    const int sheet_slot = sheet_pick ? static_cast<int>(next_pick++) : -1;
    const bool in_sheet = o.write_sheet && sheet_pick;
    const auto strip_it = std::find(strip_picks.begin(), strip_picks.end(), i);
    const bool in_strip = strip_it != strip_picks.end();
    if (!o.write_frames && !in_strip && !in_sheet) continue;  // nothing shows this pose
    render::Render(world.scene(), world.CameraAt(t.poses[i]), render::kRgb, &frame);
    Image img = frame.ToImage();
    const std::string sub = i < static_cast<int>(t.actions.size()) ? SubgoalAt(t, i) : "";
    const std::string act = i < static_cast<int>(t.actions.size())
                                ? kActionNames[t.actions[i]]
                                : (t.stopped ? "stop" : "cap");
    // The subgoal over the frame, wrapped rather than cut at its edge.
    const std::vector<std::string> label = WrapText(sub.empty() ? act : sub, 1, img.width - 4);
    FillRect(&img, 0, 0, img.width - 1, 10 * static_cast<int>(label.size()), {0, 0, 0});
    for (size_t l = 0; l < label.size(); ++l)
      DrawText(&img, 2, 1 + 10 * static_cast<int>(l), label[l], {255, 255, 0});
    if (o.write_frames) {
      char name[64];
      std::snprintf(name, sizeof name, "/frames/step_%04d.png", i);
      SavePng(out_dir + name, img);
    }
    // Evenly spread picks of a short episode can repeat a pose: fill each slot.
    for (auto it = strip_it; it != strip_picks.end(); it = std::find(it + 1, strip_picks.end(), i)) {
      const int cx = static_cast<int>(it - strip_picks.begin()) * cell + 2;
      Paste(&strip, img, cx, 2);
      // Within its own cell (captions of neighbours ran together).
      const std::vector<std::string> cap = WrapText("step " + std::to_string(i) + ": " + act, 1, cell - 4);
      for (size_t l = 0; l < cap.size() && l < 2; ++l)
        DrawText(&strip, cx, o.frame_size + 4 + 10 * static_cast<int>(l), cap[l], {220, 220, 220});
    }
    if (in_sheet) {
      const int cx = (sheet_slot % cols) * cell + 2, cy = head + (sheet_slot / cols) * (cell + caption) + 2;
      Paste(&sheet, img, cx, cy);
      const std::vector<std::string> cap = WrapText("step " + std::to_string(i) + ": " + act, 1, cell - 4);
      for (size_t l = 0; l < cap.size() && l < 2; ++l)
        DrawText(&sheet, cx, cy + o.frame_size + 2 + 10 * static_cast<int>(l), cap[l], {220, 220, 220});
    }
  }
  if (o.write_sheet) SavePng(out_dir + "/sheet.png", sheet);
  if (o.strip_frames > 0) SavePng(out_dir + "/strip.png", strip);
}

}  // namespace nmc::eval

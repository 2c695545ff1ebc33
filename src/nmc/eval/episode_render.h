// Drawing a saved episode: its path on the house map coloured by subgoal,
// first-person frames with the current subgoal written on them, and a
// contact sheet headed by the question and the answer.
#ifndef NMC_EVAL_EPISODE_RENDER_H_
#define NMC_EVAL_EPISODE_RENDER_H_

#include <string>
#include <utility>
#include <vector>

#include "nmc/eqa/dataset.h"
#include "nmc/task/trace.h"
#include "nmc/sim/agent.h"
#include "nmc/sim/house.h"

namespace nmc::eval {

using task::SubgoalSpan;
using task::Trace;

struct EpisodeRenderOptions {
  int frame_size = 128;  // first-person frame side (pixels)
  int sheet_every = 0;   // contact sheet: every n-th frame; 0 picks <= 48 frames
  double pixels_per_m = 40;
  bool write_frames = true;  // frames/step_NNNN.png, one per pose
  bool write_sheet = true;   // sheet.png
  int strip_frames = 0;      // > 0: strip.png, this many frames in one row (first to last)
  // Only map.png and strip.png (pages: the demo, the study report's gallery).
  static EpisodeRenderOptions MapAndStrip(int frame_size, int strip_frames, double pixels_per_m) {
    EpisodeRenderOptions o;
    o.frame_size = frame_size;
    o.write_frames = false;
    o.write_sheet = false;
    o.strip_frames = strip_frames;
    o.pixels_per_m = pixels_per_m;
    return o;
  }
  // Points (x, z) marked on the map, e.g. the question's target pose.
  std::vector<std::pair<double, double>> markers;
};

// The subgoal name shown for action i of `trace` ("" outside every span).
std::string SubgoalAt(const Trace& trace, int action_index);

// Writes into `out_dir`: map.png, frames/step_NNNN.png (one per pose),
// sheet.png and strip.png as the options ask. `house` must be the trace's house.
// The question of dataset `d` that trace `t` ran on. Throws InputError
// naming `source` when the trace belongs to another dataset: the file's
// `recorded` dataset checksum (empty: an older file, not compared) is not
// d's, or d has no question of the trace's id in its house with its text.
const eqa::QuestionRecord& QuestionOfTrace(const eqa::Dataset& d, const std::string& recorded,
                                           const Trace& t, const std::string& source);

// The map colour of each of the trace's subgoal spans: one per distinct
// subgoal (a subgoal called twice keeps its colour), numbered in the order
// first called; `labels` gets their names, each once, for the legend.
std::vector<int> SubgoalColours(const Trace& t, std::vector<std::string>* labels);

void RenderEpisode(const Trace& trace, const sim::House& house, const sim::AgentConfig& agent,
                   const std::string& out_dir, const EpisodeRenderOptions& options = {});

}  // namespace nmc::eval

#endif  // NMC_EVAL_EPISODE_RENDER_H_

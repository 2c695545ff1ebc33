// The study report: one static HTML page (no server, no network) over a
// scripts/pipeline.sh output directory: dataset statistics and plots,
// Table 1 with bootstrap intervals beside the paper's figures, the paired
// NMC - PACMAN difference, RL seeds' spread, Fig. 3 and the master's
// curves, sub-policy success, VQA, timings and the machine, and a gallery
// of episodes (successes and failures of each agent).
#ifndef NMC_EVAL_REPORT_H_
#define NMC_EVAL_REPORT_H_

#include <string>
#include <vector>

namespace nmc::eval {

struct ReportOptions {
  int gallery_per_kind = 2;  // successes and failures shown per agent row
  int gallery_k = 30;        // T-k of the gallery's episodes
  std::string title = "NMC study";
};

// Writes `out_dir`/index.html and its images. Parts of the study that are
// missing are listed as missing on the page; a study without
// eval/table1.json is an InputError naming it. Returns the number of
// images the page links.
int WriteStudyReport(const std::string& study_dir, const std::string& out_dir,
                     const ReportOptions& options = {});
// The entries WriteStudyReport writes in its folder (index.html and the
// image folders), so that a staged report replaces only a report.
std::vector<std::string> ReportPageEntries();

}  // namespace nmc::eval

#endif  // NMC_EVAL_REPORT_H_

#include "nmc/task/curriculum.h"

#include <algorithm>
#include <cmath>

#include "nmc/core/check.h"

namespace nmc::task {

Json CurriculumConfigToJson(const CurriculumConfig& c) {
  return {{"alpha", c.alpha},         {"decay", c.decay},
          {"threshold", c.threshold}, {"window", c.window},
          {"check_every", c.check_every}, {"min_alpha", c.min_alpha}};
}

CurriculumConfig CurriculumConfigFromJson(const JsonReader& r) {
  CurriculumConfig c;
  for (auto it = r.json().begin(); it != r.json().end(); ++it) {
    const std::string& k = it.key();
    const JsonReader f = r.Field(k);
    if (k == "window" || k == "check_every") {
      const int64_t v = f.GetInt();
      if (v < 1 || v > 1000000) f.Fail("must be in [1, 1000000]");
      (k == "window" ? c.window : c.check_every) = static_cast<int>(v);
      continue;
    }
    const double v = f.GetDouble();
    if (!(v >= 0 && v <= 1)) f.Fail("must be in [0, 1]");
    if (k == "alpha") c.alpha = v;
    else if (k == "decay") c.decay = v;
    else if (k == "threshold") c.threshold = v;
    else if (k == "min_alpha") c.min_alpha = v;
    else f.Fail("unknown curriculum setting");
  }
  return c;
}

Curriculum::Curriculum(const CurriculumConfig& config) : config_(config), alpha_(config.alpha) {}

int Curriculum::SampleIndex(int first, int last, Rng* rng) const {
  NMC_CHECK(first <= last);
  const int span = static_cast<int>(std::floor(alpha_ * (last - first) + 1e-9));
  return rng->UniformInt(first, first + std::max(0, span));
}

double Curriculum::Rate() const {
  if (window_.empty()) return 0;
  return static_cast<double>(std::count(window_.begin(), window_.end(), true)) / window_.size();
}

bool Curriculum::Record(bool success, int64_t env_steps) {
  ++episodes_;
  window_.push_back(success);
  if (static_cast<int>(window_.size()) > config_.window) window_.pop_front();
  // Episodes count towards the next check from the start, so the first
  // check comes as soon as the window is full.
  ++since_check_;
  if (static_cast<int>(window_.size()) < config_.window) return false;
  if (since_check_ < config_.check_every) return false;
  since_check_ = 0;
  const double rate = Rate();
  if (rate < config_.threshold) return false;
  alpha_ = std::max(config_.min_alpha, alpha_ * config_.decay);
  history_.push_back({episodes_, env_steps, rate, alpha_});
  window_.clear();
  return true;
}

Json Curriculum::ToJson() const {
  Json hist = Json::array();
  for (const Change& c : history_)
    hist.push_back({{"episodes", c.episodes}, {"env_steps", c.env_steps}, {"rate", c.rate},
                    {"alpha", c.alpha}});
  Json win = Json::array();
  for (bool b : window_) win.push_back(b);
  return {{"alpha", alpha_},     {"window", win},           {"since_check", since_check_},
          {"episodes", episodes_}, {"history", hist}, {"config", CurriculumConfigToJson(config_)}};
}

void Curriculum::LoadState(const JsonReader& r) {
  alpha_ = r.Double("alpha");
  since_check_ = r.Int32("since_check");
  episodes_ = r.Int("episodes");
  window_.clear();
  const JsonReader w = r.Field("window");
  for (size_t i = 0; i < w.ArraySize(); ++i) window_.push_back(w.At(i).GetBool());
  history_.clear();
  const JsonReader h = r.Field("history");
  for (size_t i = 0; i < h.ArraySize(); ++i) {
    const JsonReader c = h.At(i);
    history_.push_back({c.Int("episodes"), c.Int("env_steps"), c.Double("rate"), c.Double("alpha")});
  }
}

}  // namespace nmc::task

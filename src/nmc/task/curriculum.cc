#include "nmc/task/curriculum.h"

#include <algorithm>
#include <cmath>

#include "nmc/core/check.h"

namespace nmc::task {

const FieldTable<CurriculumConfig>& CurriculumConfigFields() {
  using C = CurriculumConfig;
  static const FieldTable<C> t =
      FieldTable<C>("CurriculumConfig", "curriculum setting")
          .Real("alpha", &C::alpha, Range::Closed(0, 1), "initial alpha (paper: 1.0)")
          .Real("decay", &C::decay, Range::Closed(0, 1), "alpha *= decay on each crossing (paper: 0.9)")
          .Real("threshold", &C::threshold, Range::Closed(0, 1),
                "success rate that counts as crossing (paper: 40%)")
          .Int("window", &C::window, 1, 1000000, "episodes the success rate is measured over (ours)")
          .Int("check_every", &C::check_every, 1, 1000000,
               "episodes between checks once the window is full (ours)")
          .Real("min_alpha", &C::min_alpha, Range::Closed(0, 1), "alpha never falls below this");
  return t;
}
Json CurriculumConfigToJson(const CurriculumConfig& c) { return CurriculumConfigFields().ToJson(c); }
CurriculumConfig CurriculumConfigFromJson(const JsonReader& r) {
  return CurriculumConfigFields().FromJson(r);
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

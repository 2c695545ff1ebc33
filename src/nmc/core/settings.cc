#include "nmc/core/settings.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace nmc {

bool Range::Contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::Text() const {
  const bool lo_inf = std::isinf(lo), hi_inf = std::isinf(hi);
  if (lo_inf && hi_inf) return "any";
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return std::string(buf);
  };
  if (hi_inf) return std::string(lo_open ? "> " : ">= ") + num(lo);
  if (lo_inf) return std::string(hi_open ? "< " : "<= ") + num(hi);
  return std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
}

namespace {
// Pipes would end a Markdown cell.
std::string Cell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}
}  // namespace

std::string FieldsMarkdown(const std::vector<FieldInfo>& fields) {
  std::ostringstream os;
  os << "| setting | default | range | meaning |\n|---|---|---|---|\n";
  for (const FieldInfo& f : fields)
    os << "| `" << f.name << "` | `" << Cell(f.value) << "` | " << Cell(f.range) << " | "
       << Cell(f.help) << " |\n";
  return os.str();
}

std::string FieldsText(const std::vector<FieldInfo>& fields) {
  size_t w_name = 0, w_value = 0;
  for (const FieldInfo& f : fields) {
    w_name = std::max(w_name, f.name.size());
    w_value = std::max(w_value, f.value.size());
  }
  std::ostringstream os;
  for (const FieldInfo& f : fields) {
    os << "  " << f.name << std::string(w_name - f.name.size() + 2, ' ') << f.value
       << std::string(w_value - f.value.size() + 2, ' ') << f.help;
    if (!f.range.empty()) os << " (" << f.range << ")";
    os << "\n";
  }
  return os.str();
}

}  // namespace nmc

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

const SettingsTable& FindSettingsTable(const std::vector<SettingsTable>& tables, const std::string& name,
                                       const std::string& field) {
  std::string names;
  for (const SettingsTable& t : tables) {
    if (t.name == name) return t;
    names += (names.empty() ? "" : ", ") + t.name;
  }
  ThrowInputError(field, name, "not a settings table (" + names + ")");
}

std::string FillSettingsMarkers(const std::vector<SettingsTable>& tables, const std::string& doc,
                                const std::string& source) {
  static const std::string kOpen = "<!-- settings:", kClose = "<!-- /settings -->";
  std::string out;
  size_t pos = 0;
  while (true) {
    const size_t open = doc.find(kOpen, pos);
    if (open == std::string::npos) break;
    const size_t name_end = doc.find(" -->", open);
    if (name_end == std::string::npos) ThrowInputError(source, "settings marker", "not closed by -->");
    const std::string name = doc.substr(open + kOpen.size(), name_end - open - kOpen.size());
    const size_t close = doc.find(kClose, name_end);
    if (close == std::string::npos)
      ThrowInputError(source, "settings:" + name, "has no <!-- /settings --> after it");
    const SettingsTable& t = FindSettingsTable(tables, name, source);
    out += doc.substr(pos, name_end + 4 - pos) + "\n";
    out += "Set with `" + t.where + "`.\n\n" + FieldsMarkdown(t.fields);
    pos = close;
  }
  return out + doc.substr(pos);
}

}  // namespace nmc

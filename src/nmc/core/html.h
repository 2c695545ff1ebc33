// Small helpers for the HTML pages the project writes (the demo page, the
// study report).
#ifndef NMC_CORE_HTML_H_
#define NMC_CORE_HTML_H_

#include <string>

namespace nmc {

// `s` with &, <, >, " and ' escaped for HTML text and attribute values.
std::string HtmlEscape(const std::string& s);

}  // namespace nmc

#endif  // NMC_CORE_HTML_H_

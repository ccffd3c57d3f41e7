// Parses the embedded report template into named pieces and fills placeholders.
#include "sightline/eval/report_template.hpp"

#include <stdexcept>
#include <utility>

namespace sightline {
namespace {

using Pieces = std::vector<std::pair<std::string, std::string>>;

// "@@ name" starts a piece, "@@#" is a comment; every other line belongs to the
// current piece with its newline.
Pieces parse(std::string_view text) {
  Pieces out;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    if (line.rfind("@@#", 0) == 0) continue;
    if (line.rfind("@@ ", 0) == 0) {
      out.emplace_back(std::string(line.substr(3)), std::string());
      continue;
    }
    if (!out.empty()) out.back().second.append(line).push_back('\n');
  }
  return out;
}

const Pieces& pieces() {
  static const Pieces p = parse(reportTemplateText("evaluation"));
  return p;
}

}  // namespace

std::string reportPiece(const std::string& name) {
  for (const auto& [n, t] : pieces())
    if (n == name) return t;
  throw std::out_of_range("the report template has no piece '" + name + "'");
}

bool hasReportPiece(const std::string& name) {
  for (const auto& p : pieces())
    if (p.first == name) return true;
  return false;
}

std::vector<std::string> reportPieceNames() {
  std::vector<std::string> names;
  for (const auto& p : pieces()) names.push_back(p.first);
  return names;
}

std::string reportNote(const std::string& name) {
  if (!hasReportPiece(name)) return {};
  std::string s = reportPiece(name);
  while (!s.empty() && s.back() == '\n') s.pop_back();
  return s;
}

std::string fillTemplate(const std::string& text, const TemplateVars& vars) {
  std::string out;
  out.reserve(text.size());
  size_t pos = 0;
  for (;;) {
    const size_t open = text.find("{{", pos);
    if (open == std::string::npos) break;
    const size_t close = text.find("}}", open + 2);
    if (close == std::string::npos) break;
    const std::string key = text.substr(open + 2, close - open - 2);
    const auto it = vars.find(key);
    if (it == vars.end()) throw std::invalid_argument("no value for the report template's {{" + key + "}}");
    out.append(text, pos, open - pos).append(it->second);
    pos = close + 2;
  }
  out.append(text, pos, std::string::npos);
  return out;
}

std::string fillPiece(const std::string& name, const TemplateVars& vars) {
  return fillTemplate(reportPiece(name), vars);
}

}  // namespace sightline

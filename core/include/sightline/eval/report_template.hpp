#pragma once
// The report's fixed text (resources/report/evaluation.md.tpl, embedded into
// the binary at build time) and the small fill-in used to write it.
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace sightline {

using TemplateVars = std::map<std::string, std::string>;

// The embedded text of resources/report/<name>.md.tpl; empty if there is none.
std::string_view reportTemplateText(std::string_view name);

// One piece ("@@ name" up to the next "@@" line) of the report template.
// Throws std::out_of_range naming the piece if it does not exist.
std::string reportPiece(const std::string& name);
// Whether the template has that piece (e.g. a note for a scenario).
bool hasReportPiece(const std::string& name);
// Names of every piece, in template order.
std::vector<std::string> reportPieceNames();
// A piece as a sentence to insert in running text: without its trailing newline.
std::string reportNote(const std::string& name);

// Replaces every {{key}} of `text` with vars[key]. Throws std::invalid_argument
// naming the key if one has no value (a template/code mismatch, caught by the tests).
std::string fillTemplate(const std::string& text, const TemplateVars& vars);
// fillTemplate(reportPiece(name), vars).
std::string fillPiece(const std::string& name, const TemplateVars& vars);

}  // namespace sightline

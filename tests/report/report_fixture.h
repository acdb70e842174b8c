// Shared helpers for the report tests: temporary folders, a real run folder, and a little
// reading of the generated SVG/HTML (elements, attributes, counts).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace carbench::report::testing {

// A fresh folder under the system temp dir, unique to this process and `name`.
std::filesystem::path freshDir(const std::string& name);

// A run folder made by actually running standard_track shortened to a 1 m line and 6 s
// (scenario::loadScenario + runScenario + writeRunFolder); made once per process.
const std::filesystem::path& runFolder();

void writeFile(const std::filesystem::path& p, const std::string& text);
std::string readFile(const std::filesystem::path& p);

// Every `<tag ...>...</tag>` element (not nested) in order, whole.
std::vector<std::string> elements(const std::string& text, const std::string& tag);
// The opening tags `<tag ...>` (or self-closing) whose text contains `contains`.
std::vector<std::string> openTags(const std::string& text, const std::string& tag, const std::string& contains = "");
// The value of attribute `name` in an opening tag; "" when absent.
std::string attr(const std::string& tag, const std::string& name);
double numAttr(const std::string& tag, const std::string& name);
std::size_t count(const std::string& text, const std::string& what);
// The (x, y) pixel pairs of a polyline's points attribute.
std::vector<std::pair<double, double>> polylinePoints(const std::string& tag);

}  // namespace carbench::report::testing

#include "core/params.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "core/assignment.h"
#include "core/error.h"

namespace carbench::core {
namespace {

std::string formatNumber(double v) {
  if (v <= -1e300) return "-inf";
  if (v >= 1e300) return "inf";
  return fmt::format("{:g}", v);
}

std::string describe(const Json& j) {
  std::string s = j.dump();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return fmt::format("{} {}", j.type_name(), s);
}

}  // namespace

std::string params_detail::describeJson(const Json& j) { return describe(j); }

JsonReader::JsonReader(const Json* object, std::string source, std::string prefix)
    : object_(object), source_(std::move(source)), prefix_(std::move(prefix)) {
  if (object_ != nullptr && !object_->is_object()) {
    const std::string where = prefix_.empty() ? "the top level" : prefix_.substr(0, prefix_.size() - 1);
    throw ConfigError(fmt::format("{}: {} must be an object, got {}", source_, where, describe(*object_)));
  }
}

std::string JsonReader::path(std::string_view key) const { return prefix_ + std::string(key); }

void JsonReader::fail(std::string_view key, const std::string& what) const {
  throw ConfigError(fmt::format("{}: {} {}", source_, path(key), what));
}

void JsonReader::failAt(const std::string& where, const std::string& what) const {
  throw ConfigError(fmt::format("{}: {} {}", source_, where, what));
}

const Json* JsonReader::find(std::string_view key) {
  if (object_ == nullptr) return nullptr;
  auto it = object_->find(std::string(key));
  if (it == object_->end()) return nullptr;
  used_.insert(std::string(key));
  return &*it;
}

const Json* JsonReader::sectionObject(std::string_view key) {
  const Json* j = find(key);
  if (j != nullptr && !j->is_object()) fail(key, "must be an object, got " + describe(*j));
  return j;
}

void JsonReader::num(std::string_view key, double& value, const NumSpec& spec) {
  if (const Json* j = find(key)) {
    if (!j->is_number()) fail(key, fmt::format("must be a number ({}), got {}", spec.unit, describe(*j)));
    value = j->get<double>();
  }
  if (!std::isfinite(value) || value < spec.min || value > spec.max) {
    fail(key, fmt::format("= {} is out of range [{}, {}] {}", formatNumber(value), formatNumber(spec.min),
                          formatNumber(spec.max), spec.unit));
  }
}

void JsonReader::integer(std::string_view key, std::int64_t& value, const IntSpec& spec) {
  if (const Json* j = find(key)) {
    if (!j->is_number_integer()) fail(key, "must be an integer, got " + describe(*j));
    value = j->get<std::int64_t>();
  }
  if (value < spec.min || value > spec.max) {
    fail(key, fmt::format("= {} is out of range [{}, {}] {}", value, spec.min, spec.max, spec.unit));
  }
}

void JsonReader::integer(std::string_view key, int& value, const IntSpec& spec) {
  std::int64_t v = value;
  integer(key, v, spec);
  value = static_cast<int>(v);
}

void JsonReader::flag(std::string_view key, bool& value, const char*) {
  if (const Json* j = find(key)) {
    if (!j->is_boolean()) fail(key, "must be true or false, got " + describe(*j));
    value = j->get<bool>();
  }
}

void JsonReader::choice(std::string_view key, std::string& value, std::initializer_list<const char*> allowed,
                        const char*) {
  choose(key, value, {allowed.begin(), allowed.size()});
}

std::size_t JsonReader::choose(std::string_view key, std::string& value, std::span<const char* const> allowed) {
  if (const Json* j = find(key)) {
    if (!j->is_string()) fail(key, "must be a string, got " + describe(*j));
    value = j->get<std::string>();
  }
  std::string list;
  for (std::size_t i = 0; i < allowed.size(); ++i) {
    if (value == allowed[i]) return i;
    list += (list.empty() ? "" : ", ") + std::string(allowed[i]);
  }
  fail(key, fmt::format("= \"{}\" is not one of: {}", value, list));
}

void JsonReader::text(std::string_view key, std::string& value, const char*) {
  if (const Json* j = find(key)) {
    if (!j->is_string()) fail(key, "must be a string, got " + describe(*j));
    value = j->get<std::string>();
  }
}

void JsonReader::num(std::string_view key, std::optional<double>& value, const NumSpec& spec) {
  if (find(key) == nullptr) return;
  double v = 0.0;
  num(key, v, spec);
  value = v;
}

void JsonReader::integer(std::string_view key, std::optional<std::int64_t>& value, const IntSpec& spec) {
  if (find(key) == nullptr) return;
  std::int64_t v = 0;
  integer(key, v, spec);
  value = v;
}

void JsonReader::text(std::string_view key, std::optional<std::string>& value, const char* doc) {
  if (find(key) == nullptr) return;
  std::string v;
  text(key, v, doc);
  value = v;
}

void JsonReader::value(std::string_view key, Json& value, const char*) {
  if (const Json* j = find(key)) value = *j;
}

void JsonReader::readElement(const Json& j, const std::string& where, std::string& out) const {
  if (!j.is_string()) failAt(where, "must be a string, got " + describe(j));
  out = j.get<std::string>();
}

void JsonReader::readElement(const Json& j, const std::string& where, double& out) const {
  if (!j.is_number() || !std::isfinite(j.get<double>())) failAt(where, "must be a finite number, got " + describe(j));
  out = j.get<double>();
}

void JsonReader::readElement(const Json& j, const std::string& where, std::int64_t& out) const {
  if (!j.is_number_integer()) failAt(where, "must be an integer, got " + describe(j));
  out = j.get<std::int64_t>();
}

void JsonReader::finish() const {
  if (object_ == nullptr) return;
  std::string unknown;
  for (const auto& [k, v] : object_->items()) {
    if (!used_.contains(k)) unknown += (unknown.empty() ? "" : ", ") + prefix_ + k;
  }
  if (unknown.empty()) return;
  throw ConfigError(fmt::format("{}: unknown key {} (run `carbench params` for the list of keys)", source_,
                                unknown));
}

void DocCollector::num(std::string_view key, double& value, const NumSpec& spec) {
  rows_.push_back({prefix_ + std::string(key), "number", spec.unit, formatNumber(value),
                   fmt::format("[{}, {}]", formatNumber(spec.min), formatNumber(spec.max)), spec.doc});
}

void DocCollector::integer(std::string_view key, std::int64_t& value, const IntSpec& spec) {
  auto bound = [](std::int64_t b) {
    return b == INT64_MIN ? std::string("-inf") : b == INT64_MAX ? std::string("inf") : std::to_string(b);
  };
  rows_.push_back({prefix_ + std::string(key), "integer", spec.unit, std::to_string(value),
                   fmt::format("[{}, {}]", bound(spec.min), bound(spec.max)), spec.doc});
}

void DocCollector::integer(std::string_view key, int& value, const IntSpec& spec) {
  std::int64_t v = value;
  integer(key, v, spec);
}

void DocCollector::flag(std::string_view key, bool& value, const char* doc) {
  rows_.push_back({prefix_ + std::string(key), "bool", "", value ? "true" : "false", "true, false", doc});
}

void DocCollector::choice(std::string_view key, std::string& value, std::initializer_list<const char*> allowed,
                          const char* doc) {
  addChoice(key, value, {allowed.begin(), allowed.size()}, doc);
}

void DocCollector::addChoice(std::string_view key, const std::string& value, std::span<const char* const> allowed,
                             const char* doc) {
  std::string list;
  for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
  rows_.push_back({prefix_ + std::string(key), "string", "", "\"" + value + "\"", list, doc});
}

void DocCollector::text(std::string_view key, std::string& value, const char* doc) {
  rows_.push_back({prefix_ + std::string(key), "string", "", "\"" + value + "\"", "", doc});
}

void ParamCheck::notAbove(std::string_view low_key, double low, std::string_view high_key, double high) const {
  require(low <= high, low_key, fmt::format("= {} must not exceed {} = {}", low, path(high_key), high));
}

void ParamCheck::require(bool ok, std::string_view key, const std::string& what) const {
  if (!ok) throw ConfigError(fmt::format("{}: {} {}", source_, path(key), what));
}

void ParamCheck::fail(const std::string& what) const { throw ConfigError(fmt::format("{}: {}{}", source_, prefix_, what)); }

void DocCollector::num(std::string_view key, std::optional<double>& value, const NumSpec& spec) {
  double v = 0.0;
  num(key, v, spec);
  rows_.back().default_value = value ? formatNumber(*value) : "(none)";
}

void DocCollector::integer(std::string_view key, std::optional<std::int64_t>& value, const IntSpec& spec) {
  std::int64_t v = 0;
  integer(key, v, spec);
  rows_.back().default_value = value ? std::to_string(*value) : "(none)";
}

void DocCollector::text(std::string_view key, std::optional<std::string>& value, const char* doc) {
  std::string v;
  text(key, v, doc);
  rows_.back().default_value = value ? "\"" + *value + "\"" : "(none)";
}

void DocCollector::value(std::string_view key, Json& value, const char* doc) {
  rows_.push_back({prefix_ + std::string(key), "value", "", value.is_null() ? "(none)" : value.dump(), "any JSON value", doc});
}

std::string componentType(const Json* object, const std::string& source, const std::string& prefix,
                          const std::string& default_type, const std::vector<std::string>& allowed) {
  std::string type = default_type;
  const std::string key = prefix + "type";
  if (object != nullptr) {
    if (!object->is_object()) {
      throw ConfigError(fmt::format("{}: {} must be an object with a \"type\"", source, prefix.substr(0, prefix.size() - 1)));
    }
    if (auto it = object->find("type"); it != object->end()) {
      if (!it->is_string()) throw ConfigError(fmt::format("{}: {} must be a string, got {}", source, key, describe(*it)));
      type = it->get<std::string>();
    }
  }
  for (const auto& a : allowed) {
    if (a == type) return type;
  }
  throw ConfigError(fmt::format("{}: {} = \"{}\" is not one of: {}", source, key, type, fmt::join(allowed, ", ")));
}

std::string formatParamTable(const std::vector<ParamDoc>& rows) {
  std::string out = "| key | default | unit | range | meaning |\n|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    out += fmt::format("| `{}` | {} | {} | {} | {} |\n", r.key, r.default_value, r.unit, r.range, r.doc);
  }
  return out;
}

Json parseJsonText(const std::string& text, const std::string& where) {
  // The depth is checked while parsing: a file of 100000 '[' must not reach code that recurses.
  const Json::parser_callback_t limit = [&](int depth, Json::parse_event_t, Json&) {
    if (depth > kMaxJsonDepth) throw ConfigError(fmt::format("{}: JSON nested deeper than {} levels", where, kMaxJsonDepth));
    return true;
  };
  try {
    return Json::parse(text, limit);
  } catch (const Json::exception& e) {  // a syntax error, or a number that overflows a double (1e400)
    throw ConfigError(fmt::format("{}: invalid JSON: {}", where, e.what()));
  }
}

Json loadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(fmt::format("{}: cannot open file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parseJsonText(ss.str(), path);
}

std::pair<std::string, Json> parseAssignment(std::string_view assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    throw ConfigError(fmt::format("--set {}: expected KEY=VALUE, e.g. car.motor.tau_s=0.12", assignment));
  }
  const std::string text(assignment.substr(eq + 1));
  const std::string key(assignment.substr(0, eq));
  if (!Json::accept(text)) return {key, Json(text)};  // not JSON: the value is the string itself
  return {key, parseJsonText(text, fmt::format("--set {}", key))};
}

void applyOverride(Json& root, std::string_view assignment) {
  const auto [key, value] = parseAssignment(assignment);
  Json* node = &root;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw ConfigError(fmt::format("--set {}: empty key component", assignment));
    if (!node->is_object()) {
      throw ConfigError(fmt::format("--set {}: '{}' is not an object", assignment, key.substr(0, start - 1)));
    }
    if (dot == std::string::npos) {
      (*node)[part] = value;
      return;
    }
    node = &(*node)[part];
    if (node->is_null()) *node = Json::object();
    start = dot + 1;
  }
}

}  // namespace carbench::core

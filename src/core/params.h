// Parameters: every component has a plain Params struct with defaults, plus one
// `template <class V> void visit(V& v)` that lists each field once with its unit, range and
// meaning. Reading from JSON (with errors that name the file and key), writing the effective
// configuration, and the parameter tables in --help and the README all come from that list.
//
//   struct MotorParams {
//     double tau_s = 0.08;
//     template <class V> void visit(V& v) {
//       v.num("tau_s", tau_s, {.unit = "s", .min = 0.001, .max = 2.0, .doc = "motor lag"});
//     }
//   };
//
// A key in the input that no field reads is an error (a misspelt key is never a silent
// default).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

namespace carbench::core {

using Json = nlohmann::json;

struct NumSpec {
  const char* unit = "";
  double min = -1e300;
  double max = 1e300;
  const char* doc = "";
};

struct IntSpec {
  const char* unit = "";
  std::int64_t min = INT64_MIN;
  std::int64_t max = INT64_MAX;
  const char* doc = "";
};

// One value of an enumerated parameter and its name in the configuration files. A Params
// struct keeps the enum (resolved once at load time) and lists the names once:
//   enum class Sampling { kFan, kRectangle };
//   inline constexpr core::EnumName<Sampling> kSamplingNames[] = {{Sampling::kFan, "fan"},
//                                                                 {Sampling::kRectangle, "rectangle"}};
//   v.choice("sampling", sampling, kSamplingNames, "velocity sampling");
// Files, docs and errors see exactly what a string choice with the same names would give.
template <class E>
struct EnumName {
  E value;
  const char* name;
};

// All values of an enum with their names, in the order docs and errors list them.
template <class E>
using EnumNames = std::span<const EnumName<E>>;

// The name of `value` in `names` ("" when it is not listed).
template <class E>
const char* enumName(E value, std::type_identity_t<EnumNames<E>> names) {
  for (const auto& n : names) {
    if (n.value == value) return n.name;
  }
  return "";
}

// The names alone, in order.
template <class E>
std::vector<const char*> enumNameList(EnumNames<E> names) {
  std::vector<const char*> out;
  for (const auto& n : names) out.push_back(n.name);
  return out;
}

// Throws ConfigError "<source>: <prefix><key> <what>": the rules between the fields of a Params
// struct (Ceres' Solver::Options::IsValid style). A struct with such rules has
//   void validate(const core::ParamCheck& check) const;
// which the reader calls once after reading the struct (readParams, readComponentParams and
// every section), so a contradictory combination is a load-time error, not a run-time fix-up.
// Fields visited inline from a nested struct are checked by calling its validate() from the
// parent's.
class ParamCheck {
 public:
  ParamCheck(std::string source, std::string prefix) : source_(std::move(source)), prefix_(std::move(prefix)) {}

  // Fails unless low <= high: "<prefix><low_key> = <low> must not exceed <prefix><high_key> = <high>".
  void notAbove(std::string_view low_key, double low, std::string_view high_key, double high) const;
  // Fails with "<prefix><key> <what>" unless `ok`.
  void require(bool ok, std::string_view key, const std::string& what) const;
  // The full key as the error names it.
  std::string path(std::string_view key) const { return prefix_ + std::string(key); }

 private:
  std::string source_;
  std::string prefix_;
};

// One row of a parameter table.
struct ParamDoc {
  std::string key;
  std::string type;
  std::string unit;
  std::string default_value;
  std::string range;
  std::string doc;
};

// Reads a Params struct from a JSON object; absent keys keep their defaults.
class JsonReader {
 public:
  JsonReader(const Json* object, std::string source, std::string prefix);

  void num(std::string_view key, double& value, const NumSpec& spec);
  void integer(std::string_view key, int& value, const IntSpec& spec);
  void integer(std::string_view key, std::int64_t& value, const IntSpec& spec);
  void flag(std::string_view key, bool& value, const char* doc);
  void choice(std::string_view key, std::string& value, std::initializer_list<const char*> allowed,
              const char* doc);
  template <class E>
    requires std::is_enum_v<E>
  void choice(std::string_view key, E& value, std::type_identity_t<EnumNames<E>> names, const char*) {
    std::string name = enumName(value, names);
    value = names[choose(key, name, enumNameList(names))].value;
  }
  void text(std::string_view key, std::string& value, const char* doc);

  template <class S>
  void section(std::string_view key, S& s) {
    const Json* child = sectionObject(key);
    JsonReader reader(child, source_, path(key) + ".");
    s.visit(reader);
    reader.finish();
    reader.validate(s);
  }

  // Calls s.validate() (see ParamCheck) when S has one, with this reader's file and prefix.
  template <class S>
  void validate(const S& s) const {
    if constexpr (requires(const ParamCheck& c) { s.validate(c); }) s.validate(ParamCheck(source_, prefix_));
  }

  // Marks a key as read without a field (e.g. a component's "type", read by its registry).
  void ignore(std::string_view key) { find(key); }

  // Throws ConfigError naming every key that no field read.
  void finish() const;

 private:
  const Json* find(std::string_view key);
  const Json* sectionObject(std::string_view key);
  // Reads a string choice into `value`; returns its index in `allowed`.
  std::size_t choose(std::string_view key, std::string& value, std::span<const char* const> allowed);
  std::string path(std::string_view key) const;
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;

  const Json* object_;
  std::string source_;
  std::string prefix_;
  std::set<std::string, std::less<>> used_;
};

// Writes a Params struct to JSON (the effective configuration).
class JsonWriter {
 public:
  explicit JsonWriter(Json& out) : out_(out) {}
  void num(std::string_view key, double& value, const NumSpec&) { out_[std::string(key)] = value; }
  template <class I>
  void integer(std::string_view key, I& value, const IntSpec&) { out_[std::string(key)] = value; }
  void flag(std::string_view key, bool& value, const char*) { out_[std::string(key)] = value; }
  void choice(std::string_view key, std::string& value, std::initializer_list<const char*>, const char*) {
    out_[std::string(key)] = value;
  }
  template <class E>
    requires std::is_enum_v<E>
  void choice(std::string_view key, E& value, std::type_identity_t<EnumNames<E>> names, const char*) {
    out_[std::string(key)] = enumName(value, names);
  }
  void text(std::string_view key, std::string& value, const char*) { out_[std::string(key)] = value; }
  template <class S>
  void section(std::string_view key, S& s) {
    Json& child = out_[std::string(key)];
    child = Json::object();
    JsonWriter w(child);
    s.visit(w);
  }

 private:
  Json& out_;
};

// Collects the parameter table of a Params struct.
class DocCollector {
 public:
  explicit DocCollector(std::string prefix = "") : prefix_(std::move(prefix)) {}
  void num(std::string_view key, double& value, const NumSpec& spec);
  void integer(std::string_view key, int& value, const IntSpec& spec);
  void integer(std::string_view key, std::int64_t& value, const IntSpec& spec);
  void flag(std::string_view key, bool& value, const char* doc);
  void choice(std::string_view key, std::string& value, std::initializer_list<const char*> allowed,
              const char* doc);
  template <class E>
    requires std::is_enum_v<E>
  void choice(std::string_view key, E& value, std::type_identity_t<EnumNames<E>> names, const char* doc) {
    addChoice(key, enumName(value, names), enumNameList(names), doc);
  }
  void text(std::string_view key, std::string& value, const char* doc);
  template <class S>
  void section(std::string_view key, S& s) {
    DocCollector child(prefix_ + std::string(key) + ".");
    s.visit(child);
    rows_.insert(rows_.end(), child.rows_.begin(), child.rows_.end());
  }
  const std::vector<ParamDoc>& rows() const { return rows_; }

 private:
  void addChoice(std::string_view key, const std::string& value, std::span<const char* const> allowed, const char* doc);

  std::vector<ParamDoc> rows_;
  std::string prefix_;
};

// Reads `T` from `object` (may be null: all defaults). `source` names the file in errors,
// `prefix` the position of the object in that file ("car." for the car section).
template <class T>
T readParams(const Json* object, const std::string& source, const std::string& prefix = "") {
  T value{};
  JsonReader reader(object, source, prefix);
  value.visit(reader);
  reader.finish();
  reader.validate(value);
  return value;
}

// A component object {"type": NAME, ...params}: the registry reads the type with
// componentType() and the parameters with readComponentParams(), which skips "type".
std::string componentType(const Json* object, const std::string& source, const std::string& prefix,
                          const std::string& default_type, const std::vector<std::string>& allowed);

template <class T>
T readComponentParams(const Json* object, const std::string& source, const std::string& prefix) {
  T value{};
  JsonReader reader(object, source, prefix);
  reader.ignore("type");
  value.visit(reader);
  reader.finish();
  reader.validate(value);
  return value;
}

template <class T>
Json toJson(const T& value) {
  Json out = Json::object();
  T copy = value;
  JsonWriter writer(out);
  copy.visit(writer);
  return out;
}

template <class T>
std::vector<ParamDoc> describeParams(const std::string& prefix = "") {
  T value{};
  DocCollector docs(prefix);
  value.visit(docs);
  return docs.rows();
}

// Formats a parameter table as Markdown (for README and --help).
std::string formatParamTable(const std::vector<ParamDoc>& rows);

// Loads a JSON file; a missing file or a syntax error is a ConfigError naming the file.
Json loadJsonFile(const std::string& path);

// Applies one `a.b.c=value` override to `root`. The value is parsed as JSON when it is valid
// JSON (numbers, true/false, arrays) and taken as a string otherwise.
void applyOverride(Json& root, std::string_view assignment);

}  // namespace carbench::core

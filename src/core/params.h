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
//
// Files other than scenarios (suites, sweeps, goals, criteria) use the same visitors with lists
// (`v.list`), maps with free keys (`v.map`), values written as one of several JSON kinds
// (`v.oneOf` on a std::variant, e.g. "goal": "world" or {"x", "y"}) and keys that may be absent
// (`std::optional` fields). A struct's cross-field rules live in its
// `void validate(const core::ParamCheck&) const` (see ParamCheck), which the reader runs right
// after the struct's keys are read, for nested list, map and variant elements too.
#pragma once

#include <concepts>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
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
  // Fails with "<prefix><what>" (`what` starts with the key it is about, relative to the struct).
  [[noreturn]] void fail(const std::string& what) const;
  // The full key as the error names it.
  std::string path(std::string_view key) const { return prefix_ + std::string(key); }

 private:
  std::string source_;
  std::string prefix_;
};

// A list or map key: `min_size` is checked when the key is present (an absent key keeps the
// default); `item` names what a map's keys are in the parameter table ("metric").
struct ListSpec {
  std::size_t min_size = 0;
  const char* item = "name";
  const char* doc = "";
};

namespace params_detail {

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};
template <class T>
struct IsMap : std::false_type {};
template <class T>
struct IsMap<std::map<std::string, T>> : std::true_type {};
template <class T>
struct IsVariant : std::false_type {};
template <class... T>
struct IsVariant<std::variant<T...>> : std::true_type {};

// A Params-style struct: read from a JSON object by its visit().
template <class T>
concept Struct = std::is_class_v<T> && !std::is_same_v<T, std::string> && !std::is_same_v<T, Json> &&
                 !std::is_same_v<T, std::monostate> && !IsVector<T>::value && !IsMap<T>::value &&
                 !IsVariant<T>::value;

// What a value of type T is written as, for messages and the parameter table: "a string",
// "a number", "an integer", "any value", "a list", "an object {key: ...}" (a map), "an object
// {a, b}" (a struct with keys a and b), "A or B" (a variant).
template <class T>
std::string kindOf();

// The keys of struct S, as "{a, b, c}".
template <class S>
std::string keyList();

std::string describeJson(const Json& j);

// Whether `j` is written the way a value of type T is (for choosing a variant's alternative).
template <class T>
bool writtenAs(const Json& j) {
  if constexpr (std::is_same_v<T, std::string>) return j.is_string();
  else if constexpr (std::is_same_v<T, std::int64_t>) return j.is_number_integer();
  else if constexpr (std::is_same_v<T, double>) return j.is_number();
  else if constexpr (IsVector<T>::value) return j.is_array();
  else if constexpr (IsMap<T>::value || Struct<T>) return j.is_object();
  else return false;
}

}  // namespace params_detail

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

  // A key that may be absent: then `value` stays empty.
  void num(std::string_view key, std::optional<double>& value, const NumSpec& spec);
  void integer(std::string_view key, std::optional<std::int64_t>& value, const IntSpec& spec);
  void text(std::string_view key, std::optional<std::string>& value, const char* doc);
  // Any JSON value, kept as written (a sweep's override values).
  void value(std::string_view key, Json& value, const char* doc);

  // A list whose elements are read as T: std::string, double, std::int64_t, Json, a struct (an
  // object read by its visit()), a std::variant or a nested list or map.
  template <class T>
  void list(std::string_view key, std::vector<T>& items, const ListSpec& spec) {
    if (const Json* j = find(key)) readCollection(key, *j, items, spec);
  }
  // An object with free keys (metric names, scenario keys), each value read as T.
  template <class T>
  void map(std::string_view key, std::map<std::string, T>& entries, const ListSpec& spec) {
    if (const Json* j = find(key)) readCollection(key, *j, entries, spec);
  }
  // A value written as one of several JSON kinds, chosen by the alternatives' types (a string,
  // a list, an object...); std::monostate as an alternative stands for the key being absent.
  template <class... T>
  void oneOf(std::string_view key, std::variant<T...>& value, const char*) {
    if (const Json* j = find(key)) readElement(*j, path(key), value);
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
  [[noreturn]] void failAt(const std::string& where, const std::string& what) const;

  template <class C>
  void readCollection(std::string_view key, const Json& j, C& out, const ListSpec& spec) {
    readElement(j, path(key), out);
    if (out.size() >= spec.min_size) return;
    fail(key, spec.min_size == 1 ? "must not be empty" : "must have at least " + std::to_string(spec.min_size) + " entries");
  }

  // One value at `where` (a key path such as "scenarios[2]" or "grid.car.motor.tau_s").
  void readElement(const Json& j, const std::string& where, std::string& out) const;
  void readElement(const Json& j, const std::string& where, double& out) const;
  void readElement(const Json& j, const std::string& where, std::int64_t& out) const;
  void readElement(const Json& j, const std::string&, Json& out) const { out = j; }
  template <class T>
  void readElement(const Json& j, const std::string& where, std::vector<T>& out) const {
    if (!j.is_array()) failAt(where, "must be a list, got " + params_detail::describeJson(j));
    out.assign(j.size(), T{});
    for (std::size_t i = 0; i < j.size(); ++i) readElement(j[i], where + "[" + std::to_string(i) + "]", out[i]);
  }
  template <class T>
  void readElement(const Json& j, const std::string& where, std::map<std::string, T>& out) const {
    if (!j.is_object()) failAt(where, "must be an object, got " + params_detail::describeJson(j));
    out.clear();
    for (const auto& [k, v] : j.items()) readElement(v, where + "." + k, out[k]);
  }
  template <class... T>
  void readElement(const Json& j, const std::string& where, std::variant<T...>& out) const {
    const bool found = (readAlternative<T>(j, where, out) || ...);
    if (!found) failAt(where, "must be " + params_detail::kindOf<std::variant<T...>>() + ", got " + params_detail::describeJson(j));
  }
  template <params_detail::Struct S>
  void readElement(const Json& j, const std::string& where, S& out) const {
    if (!j.is_object()) failAt(where, "must be " + params_detail::kindOf<S>() + ", got " + params_detail::describeJson(j));
    JsonReader reader(&j, source_, where + ".");
    out.visit(reader);
    reader.finish();
    reader.validate(out);
  }
  // Reads `j` as alternative A of `out` when j is written the way A is; false otherwise.
  template <class A, class V>
  bool readAlternative(const Json& j, const std::string& where, V& out) const {
    if constexpr (std::is_same_v<A, std::monostate>) {
      return false;
    } else {
      if (!params_detail::writtenAs<A>(j)) return false;
      readElement(j, where, out.template emplace<A>());
      return true;
    }
  }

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

  void num(std::string_view key, std::optional<double>& value, const NumSpec&) {
    if (value) out_[std::string(key)] = *value;
  }
  void integer(std::string_view key, std::optional<std::int64_t>& value, const IntSpec&) {
    if (value) out_[std::string(key)] = *value;
  }
  void text(std::string_view key, std::optional<std::string>& value, const char*) {
    if (value) out_[std::string(key)] = *value;
  }
  void value(std::string_view key, Json& value, const char*) { out_[std::string(key)] = value; }
  template <class T>
  void list(std::string_view key, std::vector<T>& items, const ListSpec&) { out_[std::string(key)] = element(items); }
  template <class T>
  void map(std::string_view key, std::map<std::string, T>& entries, const ListSpec&) {
    out_[std::string(key)] = element(entries);
  }
  template <class... T>
  void oneOf(std::string_view key, std::variant<T...>& value, const char*) {
    if (!std::holds_alternative<std::monostate>(value)) out_[std::string(key)] = element(value);
  }

  // One value as JSON (a struct as the object its visit() writes).
  template <class T>
  static Json element(const T& value) {
    if constexpr (params_detail::IsVector<T>::value) {
      Json out = Json::array();
      for (const auto& v : value) out.push_back(element(v));
      return out;
    } else if constexpr (params_detail::IsMap<T>::value) {
      Json out = Json::object();
      for (const auto& [k, v] : value) out[k] = element(v);
      return out;
    } else if constexpr (params_detail::IsVariant<T>::value) {
      return std::visit([](const auto& v) { return element(v); }, value);
    } else if constexpr (std::is_same_v<T, std::monostate>) {
      return Json();
    } else if constexpr (params_detail::Struct<T>) {
      Json out = Json::object();
      T copy = value;
      JsonWriter w(out);
      copy.visit(w);
      return out;
    } else {
      return Json(value);
    }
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

  void num(std::string_view key, std::optional<double>& value, const NumSpec& spec);
  void integer(std::string_view key, std::optional<std::int64_t>& value, const IntSpec& spec);
  void text(std::string_view key, std::optional<std::string>& value, const char* doc);
  void value(std::string_view key, Json& value, const char* doc);
  // One row for the key, then rows for the keys of its struct elements ("scenarios[].file",
  // "criteria.<metric>.max").
  template <class T>
  void list(std::string_view key, std::vector<T>& items, const ListSpec& spec) {
    addCollection(key, items, spec);
    describeItems<T>(prefix_ + std::string(key) + "[].");
  }
  template <class T>
  void map(std::string_view key, std::map<std::string, T>& entries, const ListSpec& spec) {
    addCollection(key, entries, spec);
    describeItems<T>(prefix_ + std::string(key) + ".<" + spec.item + ">.");
  }
  template <class... T>
  void oneOf(std::string_view key, std::variant<T...>& value, const char* doc) {
    const std::string fallback =
        std::holds_alternative<std::monostate>(value) ? "(none)" : JsonWriter::element(value).dump();
    rows_.push_back({prefix_ + std::string(key), "variant", "", fallback, params_detail::kindOf<std::variant<T...>>(), doc});
    describeItems<std::variant<T...>>(prefix_ + std::string(key) + ".");
  }

  const std::vector<ParamDoc>& rows() const { return rows_; }

 private:
  void addChoice(std::string_view key, const std::string& value, std::span<const char* const> allowed, const char* doc);
  template <class C>
  void addCollection(std::string_view key, const C& value, const ListSpec& spec) {
    std::string range = params_detail::kindOf<C>();
    if (spec.min_size > 0) range += ", at least " + std::to_string(spec.min_size);
    rows_.push_back({prefix_ + std::string(key), "list", "", JsonWriter::element(value).dump(), range, spec.doc});
  }
  // Rows of the keys inside a struct (or a variant's struct alternatives) written at `prefix`.
  template <class T>
  void describeItems(const std::string& prefix) {
    if constexpr (params_detail::Struct<T>) {
      T value{};
      DocCollector child(prefix);
      value.visit(child);
      rows_.insert(rows_.end(), child.rows_.begin(), child.rows_.end());
    } else if constexpr (params_detail::IsVariant<T>::value) {
      describeAlternatives(prefix, static_cast<T*>(nullptr));
    } else if constexpr (params_detail::IsMap<T>::value) {
      describeItems<typename T::mapped_type>(prefix + "<key>.");
    }
  }
  template <class... T>
  void describeAlternatives(const std::string& prefix, std::variant<T...>*) {
    (describeItems<T>(prefix), ...);
  }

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

// Reads `value` from `object` in place: present keys replace fields, absent ones keep what
// `value` holds (defaults that depend on the file, such as a name taken from the file name).
template <class T>
void readParamsInto(T& value, const Json* object, const std::string& source, const std::string& prefix = "") {
  JsonReader reader(object, source, prefix);
  value.visit(reader);
  reader.finish();
  reader.validate(value);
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

namespace params_detail {

template <class T>
struct KindOf {
  static std::string text() {
    if constexpr (std::is_same_v<T, std::string>) return "a string";
    else if constexpr (std::is_same_v<T, double>) return "a number";
    else if constexpr (std::is_same_v<T, std::int64_t>) return "an integer";
    else if constexpr (std::is_same_v<T, Json>) return "any value";
    else if constexpr (Struct<T>) return "an object " + keyList<T>();
    else return "";
  }
};
template <class T>
struct KindOf<std::vector<T>> {
  static std::string text() { return "a list"; }
};
template <class T>
struct KindOf<std::map<std::string, T>> {
  static std::string text() { return "an object {key: ...}"; }
};
template <class... T>
struct KindOf<std::variant<T...>> {
  static std::string text() {
    std::string out;
    ((out += std::is_same_v<T, std::monostate> ? "" : (out.empty() ? "" : " or ") + KindOf<T>::text()), ...);
    return out;
  }
};

template <class T>
std::string kindOf() {
  return KindOf<T>::text();
}

template <class S>
std::string keyList() {
  std::string out;
  for (const auto& row : describeParams<S>()) {
    if (row.key.find_first_of(".[") == std::string::npos) out += (out.empty() ? "" : ", ") + row.key;
  }
  return "{" + out + "}";
}

}  // namespace params_detail

// Formats a parameter table as Markdown (for README and --help).
std::string formatParamTable(const std::vector<ParamDoc>& rows);

// Loads a JSON file; a missing file, a syntax error, a number that overflows a double or nesting
// deeper than kMaxJsonDepth is a ConfigError naming the file.
inline constexpr int kMaxJsonDepth = 64;
Json loadJsonFile(const std::string& path);
// Parses JSON text under the same rules; `where` names the source in the error.
Json parseJsonText(const std::string& text, const std::string& where);

// Applies one `a.b.c=value` override to `root`. The value is parsed as JSON when it is valid
// JSON (numbers, true/false, arrays) and taken as a string otherwise.
void applyOverride(Json& root, std::string_view assignment);

}  // namespace carbench::core

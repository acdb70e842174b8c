// One table per component kind. A kind (path tracker, estimator, planner, localization back end,
// ...) is a ComponentTable: each row names an implementation, says in one line what it is, and
// knows how to read its Params from a scenario's component object {"type": NAME, ...params},
// build the component, write the effective configuration and list its parameters. `carbench
// list`, `carbench params`, docs/parameters.md and scenario validation all come from the table,
// so adding an implementation is its own file plus one row:
//
//   const ControllerTable& controllerTable() {
//     static const ControllerTable table("controller", "pure_pursuit", {
//         ControllerTable::row<PurePursuit, PurePursuitParams>("pure_pursuit", "pure pursuit ..."),
//         ControllerTable::row<Stanley, StanleyParams>("stanley", "Stanley ..."),
//     });
//     return table;
//   }
//
// `Args` are what every implementation of the kind is built with besides its Params (e.g. the
// car's nominal geometry for an estimator); an implementation is constructed as
// Impl(params, args...), Impl(args..., params) or Impl(params), whichever it declares.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "core/error.h"
#include "core/params.h"

namespace carbench::core {

// How one Params type travels to and from JSON and into the docs. The defaults use the type's
// visit(); a type with fields the visitor cannot express (arrays, masks) supplies its own.
template <class Params>
struct ParamsCodec {
  Params (*read)(const Json* object, const std::string& source, const std::string& prefix) = &readComponentParams<Params>;
  Json (*write)(const Params& params) = &toJson<Params>;
  std::vector<ParamDoc> (*describe)(const std::string& prefix) = &describeParams<Params>;
};

template <class Interface, class... Args>
class ComponentTable {
 public:
  struct Row {
    std::string name;
    std::string description;  // one line, for `carbench list` and the docs
    std::function<std::unique_ptr<Interface>(const Json*, const std::string&, const std::string&, Args...)> make;
    std::function<Json(const Json*, const std::string&, const std::string&)> effective;
    std::function<std::vector<ParamDoc>(const std::string&)> describe;
  };

  // The row of implementation `Impl` with parameters `Params`.
  template <class Impl, class Params>
  static Row row(std::string name, std::string description, ParamsCodec<Params> codec = {}) {
    Row r;
    r.name = std::move(name);
    r.description = std::move(description);
    r.make = [codec](const Json* object, const std::string& source, const std::string& prefix, Args... args) {
      return construct<Impl>(codec.read(object, source, prefix), args...);
    };
    r.effective = [codec](const Json* object, const std::string& source, const std::string& prefix) {
      return codec.write(codec.read(object, source, prefix));
    };
    r.describe = codec.describe;
    return r;
  }

  // `kind` names the component in messages and docs ("controller"); `default_type` is used when
  // a scenario gives no "type".
  ComponentTable(std::string kind, std::string default_type, std::vector<Row> rows)
      : kind_(std::move(kind)), default_type_(std::move(default_type)), rows_(std::move(rows)) {
    for (const auto& r : rows_) names_.push_back(r.name);
  }

  const std::string& kind() const { return kind_; }
  const std::string& defaultType() const { return default_type_; }
  const std::vector<Row>& rows() const { return rows_; }
  const std::vector<std::string>& names() const { return names_; }

  // The row that `object` names by its "type" (null or no "type": the default). A type that is
  // not in the table is a ConfigError naming `source`, prefix + "type" and the allowed names.
  const Row& find(const Json* object, const std::string& source, const std::string& prefix) const {
    const std::string type = componentType(object, source, prefix, default_type_, names_);
    for (const auto& r : rows_) {
      if (r.name == type) return r;
    }
    throw ConfigError(fmt::format("{}: {}type = \"{}\" is not registered", source, prefix, type));
  }

  std::unique_ptr<Interface> make(const Json* object, const std::string& source, const std::string& prefix,
                                  Args... args) const {
    return find(object, source, prefix).make(object, source, prefix, args...);
  }

  // {"type": name, every parameter with its effective value}, for config.json.
  Json effective(const Json* object, const std::string& source, const std::string& prefix) const {
    const Row& r = find(object, source, prefix);
    Json out = r.effective(object, source, prefix);
    out["type"] = r.name;
    return out;
  }

  // The parameter table: the row prefix + "type", then each implementation's rows named
  // prefix + name + "." + key (written prefix + key next to "type" in a scenario).
  std::vector<ParamDoc> describe(const std::string& prefix) const {
    std::string types, meaning = kind_ + ": ";
    for (const auto& r : rows_) {
      types += (types.empty() ? "" : ", ") + r.name;
      meaning += (r.name == rows_.front().name ? "" : "; ") + r.name + " (" + r.description + ")";
    }
    meaning += "; the rows " + prefix + "<type>.<key> below are written " + prefix + "<key> in a scenario";
    std::vector<ParamDoc> out{{prefix + "type", "string", "", "\"" + default_type_ + "\"", types, meaning}};
    for (const auto& r : rows_) {
      const auto rows = r.describe(prefix + r.name + ".");
      out.insert(out.end(), rows.begin(), rows.end());
    }
    return out;
  }

 private:
  template <class Impl, class Params>
  static std::unique_ptr<Interface> construct(const Params& params, Args... args) {
    if constexpr (std::is_constructible_v<Impl, const Params&, Args...>) {
      return std::make_unique<Impl>(params, args...);
    } else if constexpr (std::is_constructible_v<Impl, Args..., const Params&>) {
      return std::make_unique<Impl>(args..., params);
    } else {
      return std::make_unique<Impl>(params);
    }
  }

  std::string kind_;
  std::string default_type_;
  std::vector<Row> rows_;
  std::vector<std::string> names_;
};

}  // namespace carbench::core

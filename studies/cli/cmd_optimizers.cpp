// beamride optimizers [KIND] [--format table|csv|json] [--schema] [--algorithms]
// Lists every optimizer kind with each option, its type, default and description; the NLopt
// algorithms (with those this NLopt build lacks marked); or the JSON Schema of an optimizer spec.
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "optimizers/nearest_names.hpp"
#include "optimizers/nlopt_adapter.hpp"
#include "optimizers/registry.hpp"
#include "studies/cli/commands.hpp"
#include "studies/cli/format.hpp"
#include "studies/files/input_error.hpp"

namespace beamride::cli {

namespace {

std::string default_text(const opt::OptionInfo& o) {
  if (!o.default_text.empty()) return o.default_text;
  if (o.default_value.is_string())
    return o.default_value.get<std::string>().empty() ? "\"\"" : o.default_value.get<std::string>();
  return o.default_value.dump();
}

std::string type_text(const opt::OptionInfo& o) {
  if (o.choices.empty() || o.choices.size() > 8) return o.type;
  std::string s;
  for (const auto& c : o.choices) s += (s.empty() ? "" : "|") + (c.empty() ? std::string("\"\"") : c);
  return s;
}

// "ga, nlopt or ipopt" (separator ", ") or "ga, nlopt, ipopt".
std::string kind_names(const std::string& last_separator) {
  const auto& kinds = opt::optimizer_kinds();
  std::string s;
  for (std::size_t i = 0; i < kinds.size(); ++i)
    s += (i == 0 ? "" : i + 1 == kinds.size() ? last_separator : ", ") + kinds[i].kind;
  return s;
}

}  // namespace

void add_optimizers_command(CLI::App& app, Action& action) {
  struct Options {
    std::string kind, format = "table";
    bool schema = false, algorithms = false;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("optimizers",
                                 "List the optimizers, their options and defaults, and the NLopt algorithms");
  cmd->add_option("kind", o->kind, "only this kind (" + kind_names(", ") + ")");
  cmd->add_option("--format", o->format, "table, csv or json")->capture_default_str();
  cmd->add_flag("--schema", o->schema, "print the JSON Schema of an optimizer spec");
  cmd->add_flag("--algorithms", o->algorithms, "list the NLopt algorithms");
  cmd->callback([o, &action] {
    action = [o] {
      const Format format = parse_format(o->format);
      if (o->schema) {
        fmt::print("{}\n", opt::optimizer_spec_schema().dump(2));
        return 0;
      }
      const auto& kinds = opt::optimizer_kinds();
      if (!o->kind.empty()) {
        bool known = false;
        std::vector<std::string> names;
        for (const auto& k : kinds) known = known || k.kind == o->kind, names.push_back(k.kind);
        if (!known)
          throw studies::InputError(
              "command line", studies::InputIssue{"kind", kind_names(" or "),
                                                  "'" + o->kind + "'" + opt::did_you_mean(o->kind, names)});
      }
      if (o->algorithms) {
        db::QueryResult t;
        t.columns = {"algorithm", "available", "description"};
        for (const auto& [name, description] : opt::nlopt_algorithms())
          t.rows.push_back(
              {name, std::string(opt::nlopt_algorithm_available(name) ? "yes" : "no"), description});
        fmt::print("{}", format_result(t, format));
        return 0;
      }
      db::QueryResult t;
      t.columns = {"kind", "option", "type", "default", "description"};
      for (const auto& k : kinds) {
        if (!o->kind.empty() && k.kind != o->kind) continue;
        for (const auto& opt : k.options) {
          if (opt.name == "kind") continue;
          t.rows.push_back({k.kind, opt.name, type_text(opt), default_text(opt), opt.description});
        }
      }
      if (format == Format::table) {
        for (const auto& k : kinds)
          if (o->kind.empty() || k.kind == o->kind) fmt::print("{}: {}\n", k.kind, k.description);
        fmt::print("\n");
      }
      fmt::print("{}", format_result(t, format));
      if (format == Format::table && (o->kind.empty() || o->kind == "nlopt"))
        fmt::print("\nNLopt algorithms: `beamride optimizers --algorithms`.\n");
      return 0;
    };
  });
}

}  // namespace beamride::cli

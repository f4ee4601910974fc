// The optimizer table: every kind and every option of an optimizer spec, declared once
// (optimizers/option_table.hpp). The listing, the JSON Schema and the parsing all come from it.
#include "optimizers/registry.hpp"

#include <map>

#include "optimizers/nearest_names.hpp"
#include "optimizers/option_table.hpp"

namespace beamride::opt {

using nlohmann::json;

SpecError::SpecError(std::string p, std::string e, std::string f)
    : std::runtime_error((p.empty() ? std::string("(document)") : p) + ": expected " + e + ", found " + f),
      path(std::move(p)),
      expected(std::move(e)),
      found(std::move(f)) {}

namespace {

const Fields<Budget> budget(&Settings::budget);
const Fields<GaOptions> ga(&Settings::ga);
const Fields<NloptOptions> nlopt(&Settings::nlopt);
const Fields<IpoptOptions> ipopt(&Settings::ipopt);
const Fields<DlibOptions> dlib(&Settings::dlib);

const std::vector<std::pair<std::string, FiniteDifference>> kDifferences = {
    {"forward", FiniteDifference::forward}, {"central", FiniteDifference::central}};

// The options every kind takes: they set the Budget.
std::vector<Option> budget_options() {
  return {budget.integer("max_evals", &Budget::max_evaluations, at_least(0),
                         "evaluation budget, every evaluation counted (0 = unlimited)"),
          budget.number("max_time_s", &Budget::max_time_s, at_least(0.0),
                        "wall-time budget in seconds (0 = unlimited)"),
          budget.number("target", &Budget::target, any_value(),
                        "stop once a feasible evaluation has f <= target", "none")};
}

std::vector<std::string> nlopt_names() {
  std::vector<std::string> v;
  for (const auto& [n, d] : nlopt_algorithms()) v.push_back(n);
  return v;
}

// An NLopt algorithm name: the whole list in the message, and refused when this build lacks it.
Option nlopt_algorithm(Option o) {
  o.expected = "an NLopt algorithm name, one of: " + join(o.info.choices);
  o.also_check = [](const json& v, const std::string& path) {
    if (!v.get<std::string>().empty() && !nlopt_algorithm_available(v.get<std::string>()))
      throw SpecError(path, "an NLopt algorithm included in this NLopt build", describe(v) + " (not built)");
  };
  return o;
}

Kind ga_kind() {
  Kind k{"ga",
         "real-coded genetic algorithm of the paper (Section II.G): BLX-alpha crossover, Minimal "
         "Generation Gap alternation, no mutation by default",
         budget_options(),
         {},
         [](const Settings& s) { return std::make_unique<GeneticAlgorithm>(s.ga); }};
  k.options.insert(
      k.options.end(),
      {ga.integer("population", &GaOptions::population, at_least(2),
                  "individuals; the start, when given, is the first"),
       ga.integer("children", &GaOptions::children, at_least(1), "BLX-alpha children per generation"),
       ga.number("alpha", &GaOptions::alpha, at_least(0.0), "BLX-alpha extension of the parents' interval"),
       ga.integer("generations", &GaOptions::generations, at_least(0), "generation limit"),
       ga.choice("roulette", &GaOptions::roulette, {{"rank", Roulette::rank}, {"fitness", Roulette::fitness}},
                 "selection of the second survivor from the family"),
       ga.choice("mutation", &GaOptions::mutation, {{"off", Mutation::off}, {"gaussian", Mutation::gaussian}},
                 "mutation of the children"),
       ga.number("mutation_rate", &GaOptions::mutation_rate, between(0.0, 1.0),
                 "per-gene mutation probability (0 = 1/dimension)"),
       ga.number("mutation_sigma", &GaOptions::mutation_sigma, at_least(0.0),
                 "mutation standard deviation, fraction of the bound range"),
       ga.choice("bounds", &GaOptions::bounds,
                 {{"clamp", BoundHandling::clamp}, {"reflect", BoundHandling::reflect}},
                 "bringing children back into the bounds"),
       ga.integer("threads", &GaOptions::threads, at_least(0),
                  "threads evaluating children when the problem is thread-safe (0 = OpenMP's default); "
                  "results do not depend on it")});
  return k;
}

Kind nlopt_kind() {
  Kind k{"nlopt",
         "any NLopt algorithm by its name; gradients by finite differences",
         budget_options(),
         {},
         [](const Settings& s) { return std::make_unique<NloptOptimizer>(s.nlopt); }};
  std::vector<std::string> locals = nlopt_names();
  locals.insert(locals.begin(), "");
  k.options.insert(
      k.options.end(),
      {nlopt_algorithm(nlopt
                           .name("algorithm", &NloptOptions::algorithm, nlopt_names(),
                                 "NLopt algorithm name (see the list below)")
                           .require()),
       nlopt.number("ftol_rel", &NloptOptions::ftol_rel, at_least(0.0), "relative tolerance on f (0 = off)"),
       nlopt.number("ftol_abs", &NloptOptions::ftol_abs, at_least(0.0), "absolute tolerance on f (0 = off)"),
       nlopt.number("xtol_rel", &NloptOptions::xtol_rel, at_least(0.0), "relative tolerance on x (0 = off)"),
       nlopt.number("xtol_abs", &NloptOptions::xtol_abs, at_least(0.0),
                    "absolute tolerance on x, every component (0 = off)"),
       nlopt.number("stopval", &NloptOptions::stopval, any_value(), "NLopt's stopval: stop when f <= stopval",
                    "none"),
       nlopt.number("initial_step", &NloptOptions::initial_step, at_least(0.0),
                    "initial step, every component (0 = NLopt's choice)"),
       nlopt.integer("population", &NloptOptions::population, at_least(0),
                     "population of CRS, ISRES, ESCH, MLSL (0 = NLopt's)"),
       nlopt_algorithm(nlopt.name("local_algorithm", &NloptOptions::local_algorithm, locals,
                                  "local optimizer of MLSL/AUGLAG (\"\" = NLopt's; LN_BOBYQA for G_MLSL*, "
                                  "AUGLAG*)")),
       nlopt.number("local_ftol_rel", &NloptOptions::local_ftol_rel, at_least(0.0),
                    "local optimizer's ftol_rel (0 = off)"),
       nlopt.number("local_xtol_rel", &NloptOptions::local_xtol_rel, at_least(0.0),
                    "local optimizer's xtol_rel (0 = off)"),
       nlopt.integer("local_max_evals", &NloptOptions::local_max_evals, at_least(0),
                     "local optimizer's maxeval (0 = unlimited)"),
       nlopt.choice("gradient", &NloptOptions::gradient, kDifferences,
                    "finite differences for gradient algorithms"),
       nlopt.number("fd_step", &NloptOptions::fd_step, at_least(0.0),
                    "relative difference step (0 = sqrt(eps) forward, cbrt(eps) central)"),
       nlopt.choice("on_failure", &NloptOptions::on_failure,
                    {{"penalty", NloptFailure::penalty}, {"stop", NloptFailure::stop}},
                    "a failed evaluation: return a penalty value, or stop the run"),
       nlopt.number("failure_value", &NloptOptions::failure_value, any_value(),
                    "penalty value of a failed evaluation",
                    "worst ok value so far + its magnitude + 1 (1e10 before any)"),
       nlopt.number("constraint_tol", &NloptOptions::constraint_tol, at_least(0.0),
                    "NLopt's tolerance on each constraint")});
  return k;
}

// An Ipopt option passed through: a string, an integer or a finite number; nothing else.
std::optional<IpoptValue> ipopt_value(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_integer()) return v.get<std::int64_t>();
  if (v.is_number() && std::isfinite(v.get<double>())) return v.get<double>();
  return std::nullopt;
}

// The passed-through options, each checked with Ipopt itself.
void check_ipopt_options(const Kind& kind, const json& spec, const std::string& path) {
  if (!spec.contains("options")) return;
  for (const auto& [name, v] : spec["options"].items()) {
    const std::string p = path + "/options/" + name;
    const auto value = ipopt_value(v);
    if (!value) throw SpecError(p, "a string, integer or number (an Ipopt option value)", describe(v));
    if (kind.find(name))
      throw SpecError(p, "an Ipopt option not set directly (set " + name + " at the top level)", describe(v));
    if (name == "hessian_approximation")
      throw SpecError(p, "an option other than hessian_approximation (the adapter has no exact Hessian)",
                      describe(v));
    const std::string why = ipopt_option_problem(name, *value);
    if (!why.empty()) throw SpecError(p, "an Ipopt option Ipopt accepts", describe(v) + " (" + why + ")");
  }
}

Kind ipopt_kind() {
  Kind k{"ipopt",
         "Ipopt interior point with a limited-memory Hessian and finite-difference gradients; other Ipopt "
         "options under \"options\"",
         budget_options(), check_ipopt_options,
         [](const Settings& s) { return std::make_unique<IpoptOptimizer>(s.ipopt); }};
  k.options.insert(
      k.options.end(),
      {ipopt.integer("max_iter", &IpoptOptions::max_iter, at_least(0), "Ipopt's max_iter"),
       ipopt.number("tol", &IpoptOptions::tol, above(0.0), "Ipopt's tol"),
       ipopt.number("acceptable_tol", &IpoptOptions::acceptable_tol, above(0.0), "Ipopt's acceptable_tol"),
       ipopt.choice("gradient", &IpoptOptions::gradient, kDifferences,
                    "finite differences for gradient and Jacobian"),
       ipopt.number("fd_step", &IpoptOptions::fd_step, at_least(0.0),
                    "relative difference step (0 = cbrt(eps) central, sqrt(eps) forward)"),
       ipopt.integer("print_level", &IpoptOptions::print_level, between(0, 12),
                     "Ipopt's print_level (reaches only an output_file)"),
       ipopt.object<std::map<std::string, IpoptValue>>(
           "options", &IpoptOptions::options,
           "any other Ipopt option by its name: a string, integer or number (e.g. {\"mu_strategy\": "
           "\"adaptive\"})",
           [](const json& v) {
             std::map<std::string, IpoptValue> out;
             for (const auto& [name, value] : v.items()) out[name] = *ipopt_value(value);
             return out;
           })});
  return k;
}

// find_min_global never stops by itself: a spec without an evaluation or time budget is refused.
void check_dlib_budget(const Kind&, const json& spec, const std::string& path) {
  const auto positive = [&](const char* name) {
    const auto it = spec.find(name);
    return it != spec.end() && it->is_number() && it->get<double>() > 0;
  };
  if (!positive("max_evals") && !positive("max_time_s"))
    throw SpecError(path + "/max_evals",
                    "an evaluation budget > 0 (or max_time_s > 0): dlib's search never stops by itself",
                    spec.contains("max_evals") ? describe(spec.at("max_evals")) : "nothing");
}

Kind dlib_kind() {
  Kind k{"dlib",
         "dlib's find_min_global (LIPO upper bound + trust region), for expensive objectives with few "
         "evaluations; bounds required, no constraints; needs max_evals or max_time_s",
         budget_options(), check_dlib_budget,
         [](const Settings& s) { return std::make_unique<DlibOptimizer>(s.dlib); }};
  k.schema_rules["anyOf"] = json::array(
      {{{"required", {"max_evals"}}, {"properties", {{"max_evals", {{"minimum", 1}}}}}},
       {{"required", {"max_time_s"}}, {"properties", {{"max_time_s", {{"exclusiveMinimum", 0}}}}}}});
  k.options.insert(
      k.options.end(),
      {dlib.integer(
           "batch", &DlibOptions::batch, at_least(1),
           "points requested before they are evaluated, together (1 = find_min_global's serial loop)"),
       dlib.number("solver_epsilon", &DlibOptions::solver_epsilon, at_least(0.0),
                   "find_min_global's solver_epsilon: trust-region steps stop improving below it"),
       dlib.number("relative_noise_magnitude", &DlibOptions::relative_noise_magnitude, at_least(0.0),
                   "noise term of the LIPO upper bound, relative to |f|"),
       dlib.integer(
           "monte_carlo_samples", &DlibOptions::monte_carlo_samples, at_least(1),
           "random points searched for the upper bound's maximum (find_min_global tunes it by timing; "
           "fixed here so that runs are reproducible)"),
       dlib.number("pure_random_probability", &DlibOptions::pure_random_probability, between(0.0, 1.0),
                   "probability of a uniform random point instead of the model's"),
       dlib.choice("log_scale", &DlibOptions::log_scale,
                   {{"auto", LogScale::automatic}, {"off", LogScale::off}},
                   "search a positive variable spanning >= 1000x in log x (auto, as find_min_global)")});
  return k;
}

// The table. "kind" comes first in each kind's options: the name of one of the kinds.
const std::vector<Kind>& kinds() {
  static const std::vector<Kind> table = [] {
    std::vector<Kind> t = {ga_kind(), nlopt_kind(), ipopt_kind(), dlib_kind()};
    std::vector<std::string> names;
    for (const auto& k : t) names.push_back(k.name);
    for (auto& k : t) {
      Option kind;
      kind.info.name = "kind";
      kind.info.type = "string";
      kind.info.default_value = k.name;
      kind.info.description = "the optimizer";
      kind.info.choices = names;
      kind.info.required = true;
      k.options.insert(k.options.begin(), std::move(kind));
    }
    return t;
  }();
  return table;
}

const Kind& kind_of(const json& spec, const std::string& path) {
  if (!spec.is_object()) throw SpecError(path, "an optimizer spec object {\"kind\": …}", describe(spec));
  std::vector<std::string> names;
  for (const auto& k : kinds()) names.push_back("\"" + k.name + "\"");
  const auto it = spec.find("kind");
  if (it == spec.end())
    throw SpecError(path + "/kind", "one of " + join(names), "nothing (kind is required)");
  for (const auto& k : kinds())
    if (it->is_string() && it->get<std::string>() == k.name) return k;
  std::vector<std::string> plain;
  for (const auto& k : kinds()) plain.push_back(k.name);
  throw SpecError(path + "/kind", "one of " + join(names),
                  describe(*it) + (it->is_string() ? did_you_mean(it->get<std::string>(), plain) : ""));
}

}  // namespace

const std::vector<KindInfo>& optimizer_kinds() {
  static const std::vector<KindInfo> listing = [] {
    std::vector<KindInfo> out;
    for (const auto& k : kinds()) {
      KindInfo info{k.name, k.description, {}};
      for (const auto& o : k.options) info.options.push_back(o.info);
      out.push_back(std::move(info));
    }
    return out;
  }();
  return listing;
}

void check_optimizer_spec(const json& spec, const std::string& path) {
  const Kind& kind = kind_of(spec, path);
  for (const auto& [key, value] : spec.items()) {
    const Option* o = kind.find(key);
    if (!o) {
      std::vector<std::string> names;
      for (const auto& opt : kind.options) names.push_back(opt.info.name);
      throw SpecError(path + "/" + key, "an option of " + kind.name + " (" + join(names) + ")",
                      "unknown option \"" + key + "\"" + did_you_mean(key, names));
    }
    check_option(*o, value, path + "/" + key);
  }
  for (const auto& o : kind.options)
    if (o.info.required && !spec.contains(o.info.name))
      throw SpecError(path + "/" + o.info.name, "the option " + o.info.name + " (" + o.info.description + ")",
                      "nothing (it is required)");
  if (kind.check_spec) kind.check_spec(kind, spec, path);
}

std::unique_ptr<Optimizer> make_optimizer(const json& spec, const std::string& path) {
  check_optimizer_spec(spec, path);
  const Kind& kind = kind_of(spec, path);
  Settings settings;
  for (const auto& o : kind.options) {
    const auto it = spec.find(o.info.name);
    if (o.set && it != spec.end() && !it->is_null()) o.set(settings, *it);
  }
  std::unique_ptr<Optimizer> optimizer = kind.make(settings);
  optimizer->set_budget(settings.budget);
  return optimizer;
}

bool takes_constraints(const json& spec) {
  const std::string kind = spec.at("kind").get<std::string>();
  if (kind == "ga" || kind == "ipopt") return true;
  if (kind != "nlopt") return false;
  return nlopt_takes_inequality_constraints(spec.value("algorithm", NloptOptions{}.algorithm));
}

json optimizer_spec_schema() {
  json all_of = json::array();
  json names = json::array();
  for (const auto& k : kinds()) {
    names.push_back(k.name);
    json props = json::object();
    json required = json::array();
    for (const auto& o : k.options) {
      props[o.info.name] = option_schema(o.info, k.name);
      if (o.info.required) required.push_back(o.info.name);
    }
    json then = {{"properties", props}, {"required", required}, {"additionalProperties", false}};
    for (const auto& [key, rule] : k.schema_rules.items()) then[key] = rule;
    all_of.push_back(
        {{"if", {{"properties", {{"kind", {{"const", k.name}}}}}, {"required", {"kind"}}}}, {"then", then}});
  }
  return {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
          {"$id", "optimizer.schema.json"},
          {"title", "beamride optimizer spec"},
          {"description",
           "An optimizer and its options (docs/optimizers.md). Generated from the optimizer registry: "
           "`beamride optimizers --schema`."},
          {"type", "object"},
          {"required", {"kind"}},
          {"properties", {{"kind", {{"enum", names}, {"description", "the optimizer"}}}}},
          {"allOf", all_of}};
}

}  // namespace beamride::opt

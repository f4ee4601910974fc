#include "optimizers/registry.hpp"

#include <cmath>
#include <sstream>

#include "optimizers/ga.hpp"
#include "optimizers/ipopt_adapter.hpp"
#include "optimizers/nlopt_adapter.hpp"

namespace beamride::opt {

using nlohmann::json;

SpecError::SpecError(std::string p, std::string e, std::string f)
    : std::runtime_error((p.empty() ? std::string("(document)") : p) + ": expected " + e + ", found " + f),
      path(std::move(p)),
      expected(std::move(e)),
      found(std::move(f)) {}

namespace {

std::string describe(const json& v) {
  if (v.is_null()) return "null";
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  if (v.is_object()) return "an object " + s;
  if (v.is_array()) return "an array " + s;
  if (v.is_string()) return "the string " + s;
  if (v.is_boolean()) return "the boolean " + s;
  return s;
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

OptionInfo make(std::string name, std::string type, json def, std::string desc) {
  OptionInfo o;
  o.name = std::move(name);
  o.type = std::move(type);
  o.default_value = std::move(def);
  o.description = std::move(desc);
  return o;
}
OptionInfo integer(std::string name, json def, std::string desc, double min) {
  OptionInfo o = make(std::move(name), "integer", std::move(def), std::move(desc));
  o.minimum = min;
  return o;
}
OptionInfo number(std::string name, json def, std::string desc, std::optional<double> min = std::nullopt,
                  bool exclusive = false) {
  OptionInfo o = make(std::move(name), "number", std::move(def), std::move(desc));
  o.minimum = min;
  o.exclusive_minimum = exclusive;
  return o;
}
OptionInfo choice(std::string name, std::string def, std::string desc, std::vector<std::string> choices) {
  OptionInfo o = make(std::move(name), "string", def, std::move(desc));
  o.choices = std::move(choices);
  return o;
}

std::vector<OptionInfo> common(const std::string& kind) {
  OptionInfo k = choice("kind", kind, "the optimizer", {"ga", "nlopt", "ipopt"});
  k.required = true;
  OptionInfo target = number("target", nullptr, "stop once a feasible evaluation has f <= target");
  target.default_text = "none";
  return {k, integer("max_evals", 0, "evaluation budget, every evaluation counted (0 = unlimited)", 0),
          number("max_time_s", 0.0, "wall-time budget in seconds (0 = unlimited)", 0.0), target};
}

std::vector<std::string> nlopt_names() {
  std::vector<std::string> v;
  for (const auto& [n, d] : nlopt_algorithms()) v.push_back(n);
  return v;
}

std::vector<KindInfo> build_kinds() {
  std::vector<KindInfo> kinds;
  {
    const GaOptions d;
    KindInfo k{"ga",
               "real-coded genetic algorithm of the paper (Section II.G): BLX-alpha crossover, Minimal "
               "Generation Gap alternation, no mutation by default",
               common("ga")};
    auto& o = k.options;
    o.push_back(integer("population", d.population, "individuals; the start, when given, is the first", 2));
    o.push_back(integer("children", d.children, "BLX-alpha children per generation", 1));
    o.push_back(number("alpha", d.alpha, "BLX-alpha extension of the parents' interval", 0.0));
    o.push_back(integer("generations", d.generations, "generation limit", 0));
    o.push_back(
        choice("roulette", "rank", "selection of the second survivor from the family", {"rank", "fitness"}));
    o.push_back(choice("mutation", "off", "mutation of the children", {"off", "gaussian"}));
    OptionInfo rate =
        number("mutation_rate", d.mutation_rate, "per-gene mutation probability (0 = 1/dimension)", 0.0);
    rate.maximum = 1.0;
    o.push_back(rate);
    o.push_back(number("mutation_sigma", d.mutation_sigma,
                       "mutation standard deviation, fraction of the bound range", 0.0));
    o.push_back(choice("bounds", "clamp", "bringing children back into the bounds", {"clamp", "reflect"}));
    o.push_back(integer("threads", d.threads,
                        "threads evaluating children when the problem is thread-safe (0 = OpenMP's default); "
                        "results do not depend on it",
                        0));
    kinds.push_back(std::move(k));
  }
  {
    const NloptOptions d;
    KindInfo k{"nlopt", "any NLopt algorithm by its name; gradients by finite differences", common("nlopt")};
    auto& o = k.options;
    OptionInfo alg = choice("algorithm", "", "NLopt algorithm name (see the list below)", nlopt_names());
    alg.default_value = nullptr;
    alg.required = true;
    alg.default_text = "required";
    o.push_back(alg);
    o.push_back(number("ftol_rel", d.ftol_rel, "relative tolerance on f (0 = off)", 0.0));
    o.push_back(number("ftol_abs", d.ftol_abs, "absolute tolerance on f (0 = off)", 0.0));
    o.push_back(number("xtol_rel", d.xtol_rel, "relative tolerance on x (0 = off)", 0.0));
    o.push_back(number("xtol_abs", d.xtol_abs, "absolute tolerance on x, every component (0 = off)", 0.0));
    OptionInfo stopval = number("stopval", nullptr, "NLopt's stopval: stop when f <= stopval");
    stopval.default_text = "none";
    o.push_back(stopval);
    o.push_back(
        number("initial_step", d.initial_step, "initial step, every component (0 = NLopt's choice)", 0.0));
    o.push_back(integer("population", d.population, "population of CRS, ISRES, ESCH, MLSL (0 = NLopt's)", 0));
    auto locals = nlopt_names();
    locals.insert(locals.begin(), "");
    OptionInfo local =
        choice("local_algorithm", "",
               "local optimizer of MLSL/AUGLAG (\"\" = NLopt's; LN_BOBYQA for G_MLSL*, AUGLAG*)", locals);
    o.push_back(local);
    o.push_back(number("local_ftol_rel", d.local_ftol_rel, "local optimizer's ftol_rel (0 = off)", 0.0));
    o.push_back(number("local_xtol_rel", d.local_xtol_rel, "local optimizer's xtol_rel (0 = off)", 0.0));
    o.push_back(
        integer("local_max_evals", d.local_max_evals, "local optimizer's maxeval (0 = unlimited)", 0));
    o.push_back(
        choice("gradient", "forward", "finite differences for gradient algorithms", {"forward", "central"}));
    o.push_back(number("fd_step", d.fd_step,
                       "relative difference step (0 = sqrt(eps) forward, cbrt(eps) central)", 0.0));
    o.push_back(choice("on_failure", "penalty",
                       "a failed evaluation: return a penalty value, or stop the run", {"penalty", "stop"}));
    OptionInfo fv = number("failure_value", nullptr, "penalty value of a failed evaluation");
    fv.default_text = "worst ok value so far + its magnitude + 1 (1e10 before any)";
    o.push_back(fv);
    o.push_back(number("constraint_tol", d.constraint_tol, "NLopt's tolerance on each constraint", 0.0));
    kinds.push_back(std::move(k));
  }
  {
    const IpoptOptions d;
    KindInfo k{
        "ipopt",
        "Ipopt interior point with a limited-memory Hessian and finite-difference gradients; other Ipopt "
        "options under \"options\"",
        common("ipopt")};
    auto& o = k.options;
    o.push_back(integer("max_iter", d.max_iter, "Ipopt's max_iter", 0));
    o.push_back(number("tol", d.tol, "Ipopt's tol", 0.0, true));
    o.push_back(number("acceptable_tol", d.acceptable_tol, "Ipopt's acceptable_tol", 0.0, true));
    o.push_back(choice("gradient", "central", "finite differences for gradient and Jacobian",
                       {"forward", "central"}));
    o.push_back(number("fd_step", d.fd_step,
                       "relative difference step (0 = cbrt(eps) central, sqrt(eps) forward)", 0.0));
    OptionInfo pl =
        integer("print_level", d.print_level, "Ipopt's print_level (reaches only an output_file)", 0);
    pl.maximum = 12;
    o.push_back(pl);
    OptionInfo opts =
        make("options", "object", json::object(),
             "any other Ipopt option by its name: a string, integer or number (e.g. {\"mu_strategy\": "
             "\"adaptive\"})");
    o.push_back(opts);
    kinds.push_back(std::move(k));
  }
  return kinds;
}

std::string expected_of(const OptionInfo& o) {
  if (!o.choices.empty()) {
    if (o.choices.size() > 12)
      return "one of the " + std::to_string(o.choices.size()) + " names listed by `beamride optimizers`";
    std::vector<std::string> q;
    for (const auto& c : o.choices) q.push_back("\"" + c + "\"");
    return "one of " + join(q);
  }
  std::ostringstream s;
  s << (o.type == "integer"  ? "an integer"
        : o.type == "number" ? "a number"
        : o.type == "object" ? "an object"
                             : "a string");
  if (o.minimum) s << (o.exclusive_minimum ? " > " : " >= ") << *o.minimum;
  if (o.maximum) s << (o.minimum ? " and <= " : " <= ") << *o.maximum;
  return s.str();
}

void check_option(const OptionInfo& o, const json& v, const std::string& path) {
  if (v.is_null() && o.default_value.is_null() && !o.required)
    return;  // null = "none" where that is the default
  bool ok = false;
  if (o.type == "integer")
    ok = v.is_number_integer();
  else if (o.type == "number")
    ok = v.is_number() && std::isfinite(v.get<double>());
  else if (o.type == "string")
    ok = v.is_string();
  else if (o.type == "object")
    ok = v.is_object();
  if (ok && v.is_number()) {
    const double x = v.get<double>();
    if (o.minimum && (o.exclusive_minimum ? !(x > *o.minimum) : !(x >= *o.minimum))) ok = false;
    if (o.maximum && !(x <= *o.maximum)) ok = false;
  }
  if (ok && !o.choices.empty())
    ok = std::find(o.choices.begin(), o.choices.end(), v.get<std::string>()) != o.choices.end();
  const bool is_algorithm = o.name == "algorithm" || o.name == "local_algorithm";
  if (ok && is_algorithm && !v.get<std::string>().empty() && !nlopt_algorithm_available(v.get<std::string>()))
    throw SpecError(path, "an NLopt algorithm included in this NLopt build", describe(v) + " (not built)");
  if (ok) return;
  if (is_algorithm) throw SpecError(path, "an NLopt algorithm name, one of: " + join(o.choices), describe(v));
  throw SpecError(path, expected_of(o), describe(v));
}

const KindInfo& kind_of(const json& spec, const std::string& path) {
  if (!spec.is_object()) throw SpecError(path, "an optimizer spec object {\"kind\": …}", describe(spec));
  std::vector<std::string> names;
  for (const auto& k : optimizer_kinds()) names.push_back("\"" + k.kind + "\"");
  const auto it = spec.find("kind");
  if (it == spec.end())
    throw SpecError(path + "/kind", "one of " + join(names), "nothing (kind is required)");
  for (const auto& k : optimizer_kinds())
    if (it->is_string() && it->get<std::string>() == k.kind) return k;
  throw SpecError(path + "/kind", "one of " + join(names), describe(*it));
}

template <class T>
T get(const json& spec, const std::string& name, T def) {
  const auto it = spec.find(name);
  return it == spec.end() || it->is_null() ? def : it->get<T>();
}

}  // namespace

const std::vector<KindInfo>& optimizer_kinds() {
  static const std::vector<KindInfo> kinds = build_kinds();
  return kinds;
}

void check_optimizer_spec(const json& spec, const std::string& path) {
  const KindInfo& kind = kind_of(spec, path);
  for (const auto& [key, value] : spec.items()) {
    const OptionInfo* o = nullptr;
    for (const auto& opt : kind.options)
      if (opt.name == key) o = &opt;
    if (!o) {
      std::vector<std::string> names;
      for (const auto& opt : kind.options) names.push_back(opt.name);
      throw SpecError(path + "/" + key, "an option of " + kind.kind + " (" + join(names) + ")",
                      "unknown option \"" + key + "\"");
    }
    check_option(*o, value, path + "/" + key);
  }
  for (const auto& opt : kind.options)
    if (opt.required && !spec.contains(opt.name))
      throw SpecError(
          path + "/" + opt.name,
          expected_of(opt) == "" ? opt.type : "the option " + opt.name + " (" + opt.description + ")",
          "nothing (it is required)");
  if (kind.kind == "ipopt" && spec.contains("options")) {
    for (const auto& [name, v] : spec["options"].items()) {
      const std::string p = path + "/options/" + name;
      IpoptValue value;
      if (v.is_string())
        value = v.get<std::string>();
      else if (v.is_number_integer())
        value = v.get<std::int64_t>();
      else if (v.is_number() && std::isfinite(v.get<double>()))
        value = v.get<double>();
      else
        throw SpecError(p, "a string, integer or number (an Ipopt option value)", describe(v));
      for (const auto& own : kind.options)
        if (own.name == name)
          throw SpecError(p, "an Ipopt option not set directly (set " + name + " at the top level)",
                          describe(v));
      if (name == "hessian_approximation")
        throw SpecError(p, "an option other than hessian_approximation (the adapter has no exact Hessian)",
                        describe(v));
      const std::string why = ipopt_option_problem(name, value);
      if (!why.empty()) throw SpecError(p, "an Ipopt option Ipopt accepts", describe(v) + " (" + why + ")");
    }
  }
}

std::unique_ptr<Optimizer> make_optimizer(const json& spec, const std::string& path) {
  check_optimizer_spec(spec, path);
  const std::string kind = spec["kind"].get<std::string>();
  std::unique_ptr<Optimizer> opt;
  if (kind == "ga") {
    GaOptions o;
    o.population = get<std::size_t>(spec, "population", o.population);
    o.children = get<std::size_t>(spec, "children", o.children);
    o.alpha = get<double>(spec, "alpha", o.alpha);
    o.generations = get<std::size_t>(spec, "generations", o.generations);
    o.roulette = get<std::string>(spec, "roulette", "rank") == "rank" ? Roulette::rank : Roulette::fitness;
    o.mutation = get<std::string>(spec, "mutation", "off") == "off" ? Mutation::off : Mutation::gaussian;
    o.mutation_rate = get<double>(spec, "mutation_rate", o.mutation_rate);
    o.mutation_sigma = get<double>(spec, "mutation_sigma", o.mutation_sigma);
    o.bounds =
        get<std::string>(spec, "bounds", "clamp") == "clamp" ? BoundHandling::clamp : BoundHandling::reflect;
    o.threads = get<std::size_t>(spec, "threads", o.threads);
    opt = std::make_unique<GeneticAlgorithm>(o);
  } else if (kind == "nlopt") {
    NloptOptions o;
    o.algorithm = spec["algorithm"].get<std::string>();
    o.ftol_rel = get<double>(spec, "ftol_rel", o.ftol_rel);
    o.ftol_abs = get<double>(spec, "ftol_abs", o.ftol_abs);
    o.xtol_rel = get<double>(spec, "xtol_rel", o.xtol_rel);
    o.xtol_abs = get<double>(spec, "xtol_abs", o.xtol_abs);
    o.stopval = get<double>(spec, "stopval", o.stopval);
    o.initial_step = get<double>(spec, "initial_step", o.initial_step);
    o.population = get<unsigned>(spec, "population", o.population);
    o.local_algorithm = get<std::string>(spec, "local_algorithm", o.local_algorithm);
    o.local_ftol_rel = get<double>(spec, "local_ftol_rel", o.local_ftol_rel);
    o.local_xtol_rel = get<double>(spec, "local_xtol_rel", o.local_xtol_rel);
    o.local_max_evals = get<int>(spec, "local_max_evals", o.local_max_evals);
    o.gradient = get<std::string>(spec, "gradient", "forward") == "forward" ? FiniteDifference::forward
                                                                            : FiniteDifference::central;
    o.fd_step = get<double>(spec, "fd_step", o.fd_step);
    o.on_failure = get<std::string>(spec, "on_failure", "penalty") == "penalty" ? NloptFailure::penalty
                                                                                : NloptFailure::stop;
    o.failure_value = get<double>(spec, "failure_value", o.failure_value);
    o.constraint_tol = get<double>(spec, "constraint_tol", o.constraint_tol);
    opt = std::make_unique<NloptOptimizer>(o);
  } else {
    IpoptOptions o;
    o.max_iter = get<int>(spec, "max_iter", o.max_iter);
    o.tol = get<double>(spec, "tol", o.tol);
    o.acceptable_tol = get<double>(spec, "acceptable_tol", o.acceptable_tol);
    o.gradient = get<std::string>(spec, "gradient", "central") == "forward" ? FiniteDifference::forward
                                                                            : FiniteDifference::central;
    o.fd_step = get<double>(spec, "fd_step", o.fd_step);
    o.print_level = get<int>(spec, "print_level", o.print_level);
    if (spec.contains("options"))
      for (const auto& [name, v] : spec["options"].items()) {
        if (v.is_string())
          o.options[name] = v.get<std::string>();
        else if (v.is_number_integer())
          o.options[name] = v.get<std::int64_t>();
        else
          o.options[name] = v.get<double>();
      }
    opt = std::make_unique<IpoptOptimizer>(o);
  }
  Budget b;
  b.max_evaluations = get<std::uint64_t>(spec, "max_evals", 0);
  b.max_time_s = get<double>(spec, "max_time_s", 0.0);
  b.target = get<double>(spec, "target", b.target);
  opt->set_budget(b);
  return opt;
}

json optimizer_spec_schema() {
  json all_of = json::array();
  json kinds = json::array();
  for (const auto& k : optimizer_kinds()) {
    kinds.push_back(k.kind);
    json props = json::object();
    json required = json::array();
    for (const auto& o : k.options) {
      json p;
      if (o.name == "kind")
        p["const"] = k.kind;
      else if (!o.choices.empty())
        p["enum"] = o.choices;
      else
        p["type"] = o.type;
      if (o.minimum) p[o.exclusive_minimum ? "exclusiveMinimum" : "minimum"] = *o.minimum;
      if (o.maximum) p["maximum"] = *o.maximum;
      if (!o.default_value.is_null() && o.name != "kind") p["default"] = o.default_value;
      p["description"] = o.description + (o.default_text.empty() ? "" : " (default: " + o.default_text + ")");
      props[o.name] = p;
      if (o.required) required.push_back(o.name);
    }
    json then = {{"properties", props}, {"required", required}, {"additionalProperties", false}};
    all_of.push_back(
        {{"if", {{"properties", {{"kind", {{"const", k.kind}}}}}, {"required", {"kind"}}}}, {"then", then}});
  }
  return {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
          {"$id", "optimizer.schema.json"},
          {"title", "beamride optimizer spec"},
          {"description",
           "An optimizer and its options (docs/optimizers.md). Generated from the optimizer registry: "
           "`beamride optimizers --schema`."},
          {"type", "object"},
          {"required", {"kind"}},
          {"properties", {{"kind", {{"enum", kinds}, {"description", "the optimizer"}}}}},
          {"allOf", all_of}};
}

}  // namespace beamride::opt

/* ----------------------------------------------------------------------
   fix mbs_flow: the keyword table and its parser (mbs_flow_keywords.h)
------------------------------------------------------------------------- */

#include "mbs_flow_keywords.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace MbsFlow {

// clang-format off
// name, kind, lower bound, upper bound, words, unit, meaning, default, derived default, config key,
// member
const Keyword KEYWORDS[] = {
  {"rho", KIND_REAL, BOUND_OPEN, 0.0, BOUND_NONE, 0.0, "", "kg/m^3", "water density", "1000.0", false, "material.rho",
   &Settings::rho, nullptr},
  {"s", KIND_REAL, BOUND_OPEN, 1.0, BOUND_NONE, 0.0, "", "", "specific gravity of the grains sigma/rho",
   "2.65", false, "material.s", &Settings::s, nullptr},
  {"c_d", KIND_REAL, BOUND_CLOSED, 0.0, BOUND_NONE, 0.0, "", "", "drag coefficient C_D", "0.4", false, "material.c_d",
   &Settings::c_d, nullptr},
  {"c_m", KIND_REAL, BOUND_CLOSED, 0.0, BOUND_NONE, 0.0, "", "",
   "added-mass coefficient C_M (only for the mass check, see below)", "0.5", false, "material.c_m",
   &Settings::c_m, nullptr},
  {"kappa", KIND_REAL, BOUND_OPEN, 0.0, BOUND_NONE, 0.0, "", "", "von Karman constant", "0.4", false, "flow.kappa",
   &Settings::kappa, nullptr},
  {"ar", KIND_REAL, BOUND_CLOSED, 0.0, BOUND_NONE, 0.0, "", "", "rough-wall log-law constant A_r", "8.5",
   false, "flow.ar", &Settings::ar, nullptr},
  {"depth", KIND_REAL, BOUND_OPEN, 0.0, BOUND_NONE, 0.0, "", "m", "flow depth h in Nezu's turbulence profiles",
   "0.20", false, "flow.depth", &Settings::depth, nullptr},
  {"g", KIND_REAL, BOUND_CLOSED, 0.0, BOUND_NONE, 0.0, "", "m/s^2", "gravitational acceleration", "9.81",
   false, "", &Settings::g, nullptr},
  {"turbulence", KIND_SWITCH, BOUND_NONE, 0.0, BOUND_NONE, 0.0, "", "", "Monte-Carlo velocity fluctuations",
   "yes", false, "flow.turbulence", nullptr, &Settings::turbulence},
  {"turbulence_interval", KIND_COUNT, BOUND_CLOSED, 0.0, BOUND_NONE, 0.0, "", "",
   "steps a turbulence draw is held (0: 0.02 s, the paper's 50 Hz, at the run's time step)", "0",
   false, "flow.turbulence_interval", nullptr, &Settings::turbulence_interval},
  {"seed", KIND_COUNT, BOUND_CLOSED, 1.0, BOUND_NONE, 0.0, "", "", "seed of the counter-based generator",
   "1", false, "flow.seed", nullptr, &Settings::seed},
  {"band", KIND_REAL, BOUND_OPEN, 0.0, BOUND_NONE, 0.0, "", "m", "thickness of the surface band below `y_top`",
   "largest diameter in the group", true, "", &Settings::band, nullptr},
  {"shelter", KIND_CHOICE, BOUND_NONE, 0.0, BOUND_NONE, 0.0, "none|below|exposed", "",
   "sheltering rule for grains in the bed (`drag centre` only)", "exposed", false, "flow.shelter", nullptr,
   &Settings::shelter},
  {"surface", KIND_CHOICE, BOUND_NONE, 0.0, BOUND_NONE, 0.0, "highest|packed|contact", "",
   "what `y_top` is: the highest grain centre (the paper's words), the highest centre in the "
   "packed bed, or the highest centre of a grain touching another (the bed's grains: one in "
   "flight touches none)", "contact", false, "flow.surface", nullptr, &Settings::surface},
  {"packed_fraction", KIND_REAL, BOUND_OPEN, 0.0, BOUND_OPEN, 1.0, "", "",
   "solid fraction of a strip that counts as packed bed (`surface packed`)", "0.2", false, "flow.packed_fraction",
   &Settings::packed_fraction, nullptr},
  {"surface_every", KIND_COUNT, BOUND_CLOSED, 1.0, BOUND_NONE, 0.0, "", "",
   "steps between solid-fraction profiles (`surface packed`)", "10", false, "flow.surface_every", nullptr,
   &Settings::surface_every},
  {"roughness", KIND_CHOICE, BOUND_NONE, 0.0, BOUND_NONE, 0.0, "fraction|number", "",
   "weighting of `k_s` over the surface grains: by size fraction (area in 2-D, volume in 3-D) or "
   "plain number mean", "fraction", false, "flow.roughness", nullptr, &Settings::roughness},
  {"fluid", KIND_CHOICE, BOUND_NONE, 0.0, BOUND_NONE, 0.0, "loglaw|rans", "",
   "imposed log-law mean flow, or the 1-D fluid solved from the grains", "rans", false, "flow.fluid",
   nullptr, &Settings::fluid},
  {"drag", KIND_CHOICE, BOUND_NONE, 0.0, BOUND_NONE, 0.0, "frontal|centre|volume", "",
   "the flow a grain's drag is taken from: integrated over its frontal area, at its centre, or "
   "averaged over its volume", "frontal", false, "flow.drag", nullptr, &Settings::drag},
  {"nu", KIND_REAL, BOUND_OPEN, 0.0, BOUND_NONE, 0.0, "", "m^2/s", "kinematic viscosity of the water (`fluid rans`; the config's `material.nu` is the contacts' Poisson ratio)",
   "1.0e-6", false, "", &Settings::nu, nullptr},
  {"phi_max", KIND_REAL, BOUND_OPEN, 0.0, BOUND_OPEN, 1.0, "measured", "",
   "packed solid fraction of the mixing length (`fluid rans`)", "0.82 in 2-D, 0.60 in 3-D", true, "flow.phi_max",
   &Settings::phi_max, nullptr},
  {"grid", KIND_REAL, BOUND_OPEN, 0.0, BOUND_CLOSED, 0.5, "", "",
   "cell height of the fluid grid / smallest diameter in the group (`fluid rans`)", "0.25", false, "flow.grid",
   &Settings::grid, nullptr},
  {"coupling_every", KIND_COUNT, BOUND_CLOSED, 1.0, BOUND_NONE, 0.0, "", "",
   "DEM steps per fluid step (`fluid rans`)", "10", false, "flow.coupling_every", nullptr, &Settings::coupling_every},
  {"hindrance", KIND_REAL, BOUND_CLOSED, 0.0, BOUND_CLOSED, 10.0, "", "",
   "exponent xi of the drag factor (1 - phi)^-xi (`fluid rans`)", "0", false, "flow.hindrance",
   &Settings::hindrance, nullptr},
  {"cd_law", KIND_CHOICE, BOUND_NONE, 0.0, BOUND_NONE, 0.0, "constant|newton_stokes", "",
   "the drag coefficient: the constant `c_d`, or 0.44 + 24.4/Re_p of the particle Reynolds number "
   "Re_p = |w| d / nu, the sum of Newton's and Stokes's limits that YADE's HydroForceEngine uses "
   "(`fluid rans`)", "newton_stokes", false, "flow.cd_law", nullptr, &Settings::cd_law},
  {"lift", KIND_REAL, BOUND_CLOSED, 0.0, BOUND_CLOSED, 2.0, "", "",
   "coefficient C_L of the shear lift 0.5 rho C_L A2 d^2 (w_top^2 - w_bottom^2) on the mean "
   "flow's relative velocity at a grain's top and bottom (Wiberg & Smith 1985: 0.2; 0: none; "
   "`fluid rans`)", "0.2", false, "flow.lift", &Settings::lift, nullptr},
  {"profile_bottom", KIND_SWITCH, BOUND_NONE, 0.0, BOUND_NONE, 0.0, "", "",
   "the atoms outside the group (the frozen bottom) count in the column's solid fraction "
   "(`fluid rans`)", "yes", false, "flow.profile_bottom", nullptr, &Settings::profile_bottom},
  {"mixing_length", KIND_SWITCH, BOUND_NONE, 0.0, BOUND_NONE, 0.0, "", "",
   "eddy viscosity on, or a laminar fluid (`fluid rans`)", "yes", false, "", nullptr,
   &Settings::mixing_length},
  {"bottom", KIND_LEVEL, BOUND_NONE, 0.0, BOUND_NONE, 0.0, "", "m",
   "height of the fluid grid's bottom, where U = 0 (`fluid rans`)",
   "lowest point of the group's grains", true, "", &Settings::bottom, nullptr},
};
// clang-format on

const int N_KEYWORDS = static_cast<int>(sizeof(KEYWORDS) / sizeof(KEYWORDS[0]));

namespace {

  std::string num(double value)
  {
    char buf[32];
    snprintf(buf, sizeof(buf), "%g", value);
    return buf;
  }

  // the "|"-separated words of a choice
  std::vector<std::string> words_of(const Keyword &keyword)
  {
    std::vector<std::string> words;
    const char *start = keyword.words;
    while (*start) {
      const char *end = strchr(start, '|');
      if (!end) end = start + strlen(start);
      words.push_back(std::string(start, end));
      start = *end ? end + 1 : end;
    }
    return words;
  }

  std::string bounds_text(const Keyword &keyword)
  {
    if (keyword.lower == BOUND_OPEN && keyword.upper == BOUND_OPEN)
      return "between " + num(keyword.lo) + " and " + num(keyword.hi);
    std::string text;
    if (keyword.lower != BOUND_NONE)
      text = std::string(keyword.lower == BOUND_OPEN ? "> " : ">= ") + num(keyword.lo);
    if (keyword.upper != BOUND_NONE)
      text += std::string(text.empty() ? "" : " and ") +
          (keyword.upper == BOUND_OPEN ? "< " : "<= ") + num(keyword.hi);
    return text;
  }

  bool within(const Keyword &keyword, double value)
  {
    if (keyword.lower == BOUND_OPEN && !(value > keyword.lo)) return false;
    if (keyword.lower == BOUND_CLOSED && !(value >= keyword.lo)) return false;
    if (keyword.upper == BOUND_OPEN && !(value < keyword.hi)) return false;
    if (keyword.upper == BOUND_CLOSED && !(value <= keyword.hi)) return false;
    return true;
  }

  std::string must_be(const Keyword &keyword, const char *value)
  {
    return std::string("fix mbs_flow ") + keyword.name + " must be " +
        (keyword.kind == KIND_COUNT ? "an " : "") + value_text(keyword, '\'', false) + ", got '" +
        value + "'";
  }

}    // namespace

Settings::Settings() :
    rho(0.0), s(0.0), c_d(0.0), c_m(0.0), kappa(0.0), ar(0.0), depth(0.0), g(0.0), turbulence(0),
    turbulence_interval(0), seed(0), band(0.0), shelter(0), surface(0), packed_fraction(0.0),
    surface_every(0), roughness(0), fluid(0), drag(0), nu(0.0), phi_max(0.0), grid(0.0),
    coupling_every(0), hindrance(0.0), cd_law(0), lift(0.0), profile_bottom(0), mixing_length(0),
    bottom(NO_LEVEL), given(N_KEYWORDS, false)
{
  // the defaults are the table's, through the parser that reads the deck
  for (int k = 0; k < N_KEYWORDS; k++)
    if (!KEYWORDS[k].derived_default) parse_value(KEYWORDS[k], KEYWORDS[k].default_value, *this);
  given.assign(N_KEYWORDS, false);
}

bool Settings::was_given(const char *name) const
{
  const Keyword *keyword = find_keyword(name);
  return keyword && given[keyword - KEYWORDS];
}

const Keyword *find_keyword(const char *name)
{
  for (int k = 0; k < N_KEYWORDS; k++)
    if (strcmp(KEYWORDS[k].name, name) == 0) return &KEYWORDS[k];
  return nullptr;
}

std::string keyword_names()
{
  std::string names;
  for (int k = 0; k < N_KEYWORDS; k++) names += std::string(k ? ", " : "") + KEYWORDS[k].name;
  return names;
}

std::string value_text(const Keyword &keyword, char quote, bool with_unit)
{
  const std::string q(1, quote);
  std::string text;
  switch (keyword.kind) {
    case KIND_REAL:
      text = bounds_text(keyword);
      if (*keyword.words) text += ", or " + q + keyword.words + q;
      break;
    case KIND_LEVEL:
      text = "number";
      break;
    case KIND_COUNT:
      text = "integer " + bounds_text(keyword);
      break;
    case KIND_SWITCH:
      text = q + "yes" + q + " or " + q + "no" + q;
      break;
    case KIND_CHOICE: {
      const std::vector<std::string> words = words_of(keyword);
      for (size_t k = 0; k < words.size(); k++)
        text += (k == 0 ? "" : (k + 1 < words.size() ? ", " : " or ")) + q + words[k] + q;
      break;
    }
  }
  if (with_unit && *keyword.unit) text += std::string(" (") + keyword.unit + ")";
  return text;
}

std::string parse_value(const Keyword &keyword, const char *value, Settings &settings)
{
  const std::string name = std::string("fix mbs_flow ") + keyword.name;
  switch (keyword.kind) {
    case KIND_REAL:
    case KIND_LEVEL: {
      if (keyword.kind == KIND_REAL && *keyword.words && strcmp(value, keyword.words) == 0) {
        settings.*keyword.real = MEASURED;
        break;
      }
      char *end = nullptr;
      const double number = strtod(value, &end);
      if (end == value || *end != '\0' || !std::isfinite(number))
        return name + ": expected a number, got '" + value + "'";
      if (!within(keyword, number)) return must_be(keyword, value);
      settings.*keyword.real = number;
      break;
    }
    case KIND_COUNT: {
      char *end = nullptr;
      const long number = strtol(value, &end, 10);
      if (end == value || *end != '\0' || number > 2147483647L || number < -2147483647L)
        return name + ": expected an integer, got '" + value + "'";
      if (!within(keyword, static_cast<double>(number))) return must_be(keyword, value);
      settings.*keyword.integer = static_cast<int>(number);
      break;
    }
    case KIND_SWITCH:
    case KIND_CHOICE: {
      const std::vector<std::string> words =
          (keyword.kind == KIND_SWITCH) ? std::vector<std::string>{"no", "yes"} : words_of(keyword);
      size_t k = 0;
      while (k < words.size() && words[k] != value) k++;
      if (k == words.size()) return must_be(keyword, value);
      settings.*keyword.integer = static_cast<int>(k);
      break;
    }
  }
  settings.given[&keyword - KEYWORDS] = true;
  return "";
}

std::string parse_keywords(int narg, char **arg, Settings &settings)
{
  for (int iarg = 0; iarg < narg; iarg += 2) {
    const Keyword *keyword = find_keyword(arg[iarg]);
    if (!keyword)
      return std::string("Unknown fix mbs_flow keyword '") + arg[iarg] +
          "' (allowed: " + keyword_names() + ")";
    if (iarg + 1 >= narg)
      return std::string("fix mbs_flow keyword '") + arg[iarg] + "' needs a value";
    const std::string error = parse_value(*keyword, arg[iarg + 1], settings);
    if (!error.empty()) return error;
  }
  return "";
}

}    // namespace MbsFlow

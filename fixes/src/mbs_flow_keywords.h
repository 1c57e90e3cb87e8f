/* -*- c++ -*- ----------------------------------------------------------
   fix mbs_flow: the keywords of the fix command, one table (name, kind,
   range, default, meaning, the workflow's config key) that drives the
   parsing, the "allowed" list of the errors and the documentation
   (fixes/README.md, held equal to this table by
   tests/fix/test_keyword_table.py, which also holds each keyword's name and
   default to its config key's in workflow/config.py: a deck without the
   keyword does what `mbs run` does without the key). Free of LAMMPS: C++11.
------------------------------------------------------------------------- */

#ifndef MBS_FLOW_KEYWORDS_H
#define MBS_FLOW_KEYWORDS_H

#include <string>
#include <vector>

namespace MbsFlow {

// the values of the choice keywords, in the order of their words in the table
enum Shelter { SHELTER_NONE, SHELTER_BELOW, SHELTER_EXPOSED };
enum Surface { SURFACE_HIGHEST, SURFACE_PACKED };
enum Roughness { ROUGHNESS_FRACTION, ROUGHNESS_NUMBER };
enum Fluid { FLUID_LOGLAW, FLUID_RANS };
enum Drag { DRAG_FRONTAL, DRAG_CENTRE, DRAG_VOLUME };

constexpr double NO_LEVEL = -1.0e300;    // "not given" for a height: below any height
constexpr double MEASURED = -1.0;        // phi_max measured at the first setup

// the settings of one fix command; a keyword whose default is derived from the grains (band,
// phi_max, bottom) keeps the value below until the deck names it
struct Settings {
  double rho, s, c_d, c_m, kappa, ar, depth, g;
  int turbulence, turbulence_interval, seed;
  double band;
  int shelter, surface;
  double packed_fraction;
  int surface_every, roughness, fluid, drag;
  double nu, phi_max, grid;
  int coupling_every;
  double hindrance;
  int mixing_length;
  double bottom;
  std::vector<bool> given;    // per keyword of the table: named by the deck

  Settings();
  bool was_given(const char *name) const;
};

enum Kind {
  KIND_REAL,      // a number within the range; `words` may name one word that stands for MEASURED
  KIND_LEVEL,     // any finite number (a height)
  KIND_COUNT,     // an integer within the range
  KIND_SWITCH,    // yes (1) or no (0)
  KIND_CHOICE,    // one of `words`, "|"-separated; the value is its index
};
enum Bound { BOUND_NONE, BOUND_OPEN, BOUND_CLOSED };    // > or <, >= or <=

struct Keyword {
  const char *name;
  Kind kind;
  Bound lower;
  double lo;
  Bound upper;
  double hi;
  const char *words;
  const char *unit;
  const char *meaning;
  const char *default_value;    // as a deck writes it, or how it is derived (derived_default)
  bool derived_default;
  const char *config;    // the config key of `mbs run` that sets it (section.key), or ""
  double Settings::*real;
  int Settings::*integer;
};

extern const Keyword KEYWORDS[];
extern const int N_KEYWORDS;

const Keyword *find_keyword(const char *name);
std::string keyword_names();    // "rho, s, cd, ...", for the errors
// the allowed values as the documentation states them, words quoted with `quote`, the unit
// appended in parentheses if `with_unit`
std::string value_text(const Keyword &keyword, char quote, bool with_unit);
// parse `value` into settings; returns an empty string, or the error (naming the keyword)
std::string parse_value(const Keyword &keyword, const char *value, Settings &settings);
// parse keyword/value pairs; returns an empty string, or the error of the first bad pair
std::string parse_keywords(int narg, char **arg, Settings &settings);

}    // namespace MbsFlow

#endif

/* emit_fuzzylite.c: `--emit fuzzylite`, FCL as Debian's fuzzylite 6.0 imports it.
 *
 * fuzzylite's FCL importer reads its own exporter's dialect: lower-case rule
 * keywords and no rule terminator, ACCU inside DEFUZZIFY, a RANGE in every
 * FUZZIFY and DEFUZZIFY (it has no estimated ranges), fuzzylite's shape
 * names (Triangle, Trapezoid, Rectangle, Ramp; other point lists as Discrete
 * points), COGS and COGSS for its weighted average and sum, `//` comments
 * (it does not know `(* *)`), and `DEFAULT := nan | NC` to keep the previous
 * output.  It silently drops a rule it cannot parse, so anything it cannot
 * say (a negated compound premise, intermediate variables, terms with a
 * variable as parameter, singletons in a Mamdani output, DSIGM) is an error
 * here rather than a quietly different model.  The printing itself is the
 * FCL printer's (emit_fcl.c).
 */
#include "emit.h"

int emit_fuzzylite(const fz_model *m, const emit_opts *o, FILE *c, FILE *h)
{
  (void)h;
  return emit_fcl_dialect(m, o, c, 1);
}

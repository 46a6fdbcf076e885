/* fz_model_real.h: the parts of the flat model (fz_model.h) that hold real
 * numbers, fz_var, fz_rule and fz_model, written once and included by
 * fz_model.h once per precision: FZ_MR double names them fz_var, fz_rule,
 * fz_model (what fclc builds and runtime/fz_eval.c evaluates); FZ_MR float
 * names them fz_var_f, fz_rule_f, fz_model_f (the float general path,
 * runtime/fz_eval_f.c, with no double anywhere).  Not a header of its own. */
#if !defined(FZ_MR) || !defined(FZ_MS)
#error "fz_model_real.h is included by fz_model.h only"
#endif

typedef struct {
  const char *name;       /* as written in the FCL file                    */
  uint8_t kind;           /* fz_var_kind                                   */
  uint8_t has_range;      /* RANGE given; else min/max are from the terms  */
  uint16_t first_term;    /* index into fz_model.terms                     */
  uint16_t nterms;
  FZ_MR min, max;         /* universe of discourse                         */
  /* outputs only */
  uint8_t method;         /* fz_method                                     */
  uint8_t accu;           /* fz_snorm used to accumulate this output       */
  uint8_t default_kind;   /* fz_default_kind                               */
  FZ_MR default_value;
  const char *doc;        /* the comment after its declaration, or NULL:   */
                          /* `a : REAL; (* acceleration [g] *)`            */
} FZ_MS(fz_var);

typedef struct {
  uint32_t first_code, ncode;     /* premise, into fz_model.code           */
  uint32_t first_concl;           /* into fz_model.concls                  */
  uint16_t nconcl;
  uint16_t block;                 /* owning rule block                     */
  FZ_MR weight;                  /* WITH w; 1 when absent                 */
  uint32_t number;                /* the number written after RULE         */
  uint32_t line;                  /* source line, for diagnostics          */
} FZ_MS(fz_rule);

typedef struct {
  const char *name;               /* FUNCTION_BLOCK name                   */
  const char *source;             /* file it came from (for printers)      */
  uint8_t dialect;                /* fz_dialect the file was read in       */
  /* A rule fires only when its degree is at least this (and > 0): 0, or
   * fuzzylite's 1e-6 (the tolerance of its comparisons). */
  FZ_MR min_degree;
  uint16_t nvars, nterms, nblocks;
  uint32_t nparams, ncode, nconcls, nrules;
  const FZ_MS(fz_var) *vars;
  const fz_term *terms;
  const FZ_MR *params;
  const int16_t *param_var;       /* NULL when no parameter names a variable */
  const fz_block *blocks;
  const FZ_MS(fz_rule) *rules;
  const fz_code *code;
  const fz_concl *concls;
  /* Convenience, filled by the front end: inputs and outputs in declaration
   * order (indices into vars), so an evaluator's in[]/out[] arrays follow
   * them.  Locals (VAR) are neither. */
  uint16_t ninputs, noutputs;
  const uint16_t *inputs;
  const uint16_t *outputs;
} FZ_MS(fz_model);

#undef FZ_MR
#undef FZ_MS

/* jsonl.c: reading JSON lines (evsim summary, batch --resume) with jansson.
 *
 * jansson (Debian's libjansson) parses and reports where a line is broken;
 * its API names (json_object, json_string, ...) are those of evsim's own
 * writer (json.c), so it is wrapped here, in the one file that includes
 * jansson.h and not evsim.h, behind the few jl_ calls evsim.h lists.
 */
#include <jansson.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "jsonl.h"

jl_value *jl_parse(const char *s, size_t n, jl_error *e) {
  json_error_t je;
  json_t *j = json_loadb(s, n, 0, &je);
  memset(e, 0, sizeof *e);
  if (!j) {
    snprintf(e->text, sizeof e->text, "%s", je.text);
    e->line = je.line > 0 ? je.line : 1;
    e->col = je.column > 0 ? je.column : 0;
    e->incomplete = json_error_code(&je) == json_error_premature_end_of_input;
  }
  return (jl_value *)j;
}

void jl_free(jl_value *v) { json_decref((json_t *)v); }
jl_value *jl_get(const jl_value *o, const char *key) {
  return (jl_value *)json_object_get((const json_t *)o, key);
}
jl_value *jl_at(const jl_value *a, size_t i) {
  return (jl_value *)json_array_get((const json_t *)a, i);
}
size_t jl_len(const jl_value *a) { return json_array_size((const json_t *)a); }
bool jl_is_object(const jl_value *v) { return v && json_is_object((const json_t *)v); }
bool jl_is_array(const jl_value *v) { return v && json_is_array((const json_t *)v); }
bool jl_is_true(const jl_value *v) { return v && json_is_true((const json_t *)v); }
const char *jl_str(const jl_value *v) {
  return v && json_is_string((const json_t *)v) ? json_string_value((const json_t *)v) : NULL;
}
double jl_num(const jl_value *v) {
  return v && json_is_number((const json_t *)v) ? json_number_value((const json_t *)v)
                                                 : (double)NAN;
}

void jl_each(const jl_value *o, void (*fn)(void *ctx, const char *key, const jl_value *v),
             void *ctx) {
  const char *key;
  json_t *v;
  if (!jl_is_object(o))
    return;
  json_object_foreach((json_t *)o, key, v) fn(ctx, key, (const jl_value *)v);
}

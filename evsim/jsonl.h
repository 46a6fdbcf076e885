/* jsonl.h: JSON lines read with jansson (jsonl.c), under names that do not
 * clash with evsim's JSON writer.  A jl_value is jansson's json_t; what
 * jl_get and jl_at return belongs to the parsed line (jl_free it once).
 * Absent keys and wrong types give NULL, NULL strings and NaN numbers. */
#ifndef EVSIM_JSONL_H
#define EVSIM_JSONL_H

#include <stdbool.h>
#include <stddef.h>

typedef struct jl_value jl_value;
/* A syntax error: its text, where (line 1 is s's first; col 0: none), and
 * whether the text only ends too soon (a value spread over more lines). */
typedef struct {
  char text[160];
  long line, col;
  bool incomplete;
} jl_error;
/* One JSON value from s[0..n), or NULL with *e said */
jl_value *jl_parse(const char *s, size_t n, jl_error *e);
void jl_free(jl_value *v);
jl_value *jl_get(const jl_value *o, const char *key);
jl_value *jl_at(const jl_value *a, size_t i);
size_t jl_len(const jl_value *a);
bool jl_is_object(const jl_value *v);
bool jl_is_array(const jl_value *v);
bool jl_is_true(const jl_value *v);
const char *jl_str(const jl_value *v);
double jl_num(const jl_value *v);
/* fn for each member of object o, in order */
void jl_each(const jl_value *o, void (*fn)(void *ctx, const char *key, const jl_value *v),
             void *ctx);

#endif

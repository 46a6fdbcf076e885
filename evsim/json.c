/* json.c: evsim's one JSON writer (run --json, gap --json).
 *
 * Containers are "block" (each member on its own line, indented two
 * spaces per level) or "inline" (members on one line after ", "), so a
 * document can keep one record per line where tools grep for them (gap's
 * effects) and a whole document can be one line (JSON Lines, for batch
 * runs).  Numbers are written in the shortest form that reads back as the
 * same double (%.15g, %.16g or %.17g, whichever round-trips first), so no
 * digit is lost and none is invented; a non-finite number is null.
 * Strings are escaped as RFC 8259 asks (", \, control characters); bytes
 * above 0x7f pass through (evsim's strings are UTF-8).
 */
#include "evsim.h"

#include <stdlib.h>

void json_num_fmt(char *buf, size_t len, double x) {
  if (!isfinite(x)) {
    snprintf(buf, len, "null");
    return;
  }
  for (int prec = 15; prec <= 17; prec++) {
    snprintf(buf, len, "%.*g", prec, x);
    if (strtod(buf, NULL) == x)
      return;
  }
}

static void put_string(FILE *fp, const char *s) {
  fputc('"', fp);
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\')
      fprintf(fp, "\\%c", c);
    else if (c < 0x20)
      fprintf(fp, "\\u%04x", c);
    else
      fputc(c, fp);
  }
  fputc('"', fp);
}

static void indent(json_writer *w, int depth) {
  for (int i = 0; i < depth; i++)
    fputs("  ", w->fp);
}

/* Before a value: the separator, the line break and indent of a block
 * container, and the key (NULL in an array or at the top). */
static void member(json_writer *w, const char *key) {
  if (w->depth > 0) {
    json_level *l = &w->level[w->depth - 1];
    if (!l->first)
      fputc(',', w->fp);
    if (l->block) {
      fputc('\n', w->fp);
      indent(w, w->depth);
    } else if (!l->first) {
      fputc(' ', w->fp);
    }
    l->first = false;
  }
  if (key) {
    put_string(w->fp, key);
    fputs(": ", w->fp);
  }
}

void json_begin(json_writer *w, FILE *fp) {
  w->fp = fp;
  w->depth = 0;
  w->compact = false;
}

static void begin(json_writer *w, const char *key, bool block, char c) {
  member(w, key);
  fputc(c, w->fp);
  if (w->depth < JSON_MAX_DEPTH) {
    w->level[w->depth].block =
        block && !w->compact && (w->depth == 0 || w->level[w->depth - 1].block);
    w->level[w->depth].first = true;
    w->level[w->depth].close = c == '{' ? '}' : ']';
  }
  w->depth++;
}

void json_object(json_writer *w, const char *key, bool block) { begin(w, key, block, '{'); }
void json_array(json_writer *w, const char *key, bool block) { begin(w, key, block, '['); }

void json_end(json_writer *w) {
  json_level *l = &w->level[--w->depth];
  if (l->block && !l->first) {
    fputc('\n', w->fp);
    indent(w, w->depth);
  }
  fputc(l->close, w->fp);
  if (w->depth == 0)
    fputc('\n', w->fp);
}

void json_number(json_writer *w, const char *key, double x) {
  char buf[40];
  member(w, key);
  json_num_fmt(buf, sizeof buf, x);
  fputs(buf, w->fp);
}

void json_count(json_writer *w, const char *key, size_t n) {
  member(w, key);
  fprintf(w->fp, "%zu", n);
}

void json_bool(json_writer *w, const char *key, bool b) {
  member(w, key);
  fputs(b ? "true" : "false", w->fp);
}

void json_string(json_writer *w, const char *key, const char *s) {
  member(w, key);
  if (s)
    put_string(w->fp, s);
  else
    fputs("null", w->fp);
}

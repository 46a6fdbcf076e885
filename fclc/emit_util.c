/* emit_util.c: what every back end needs to print safely.
 *
 * Nothing from the FCL text may reach a generated C file except as a
 * sanitised identifier or a number, so this file owns the three ways text
 * gets out: C identifiers (emit_c_ident / emit_c_names, with a documented
 * mangling rule), numbers (shortest text that reads back to the same double,
 * so a printed model is the model), and comment text (a name holding
 * a comment terminator cannot close a comment, because only a small safe
 * alphabet survives).
 */
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#include "emit.h"
#include "fclc.h"

/* The back ends allocate from one arena, freed once by emit_release. */
static Arena *emit_arena;

void *emit_alloc(size_t n)
{
  if (!emit_arena)
    emit_arena = fclc_arena_new();
  return fclc_arena_alloc(emit_arena, n ? n : 1);
}

void emit_release(void)
{
  if (emit_arena)
    fclc_arena_free(emit_arena);
  emit_arena = NULL;
}

char *emit_strdup(const char *s)
{
  size_t n = strlen(s) + 1;
  char *d = emit_alloc(n);
  memcpy(d, s, n);
  return d;
}

/* C99 and C11 keywords, plus names the generated code or a C library
 * header may define as macros in the same scope. */
static const char *const c_reserved[] = {
  "auto", "break", "case", "char", "const", "continue", "default", "do",
  "double", "else", "enum", "extern", "float", "for", "goto", "if", "inline",
  "int", "long", "register", "restrict", "return", "short", "signed", "sizeof",
  "static", "struct", "switch", "typedef", "union", "unsigned", "void",
  "volatile", "while", "_Alignas", "_Alignof", "_Atomic", "_Bool", "_Complex",
  "_Generic", "_Imaginary", "_Noreturn", "_Static_assert", "_Thread_local",
  "bool", "true", "false", "alignas", "alignof", "noreturn", "static_assert",
  "asm", "typeof", "NULL", "NAN", "INFINITY", "complex", "imaginary",
};

static int is_alnum_(int c)
{
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
         (c >= '0' && c <= '9') || c == '_';
}

char *emit_c_ident(const char *name)
{
  size_t n = strlen(name);
  char *s = emit_alloc(n + 4);
  size_t j = 0;
  if (n == 0 || (name[0] >= '0' && name[0] <= '9')) {
    s[j++] = 'v';
    s[j++] = '_';
  }
  for (size_t i = 0; i < n; i++)
    s[j++] = is_alnum_((unsigned char)name[i]) ? name[i] : '_';
  s[j] = 0;
  int bad = (s[0] == '_' && (s[1] == '_' || (s[1] >= 'A' && s[1] <= 'Z')));
  for (size_t k = 0; !bad && k < sizeof c_reserved / sizeof *c_reserved; k++)
    bad = strcmp(s, c_reserved[k]) == 0;
  if (bad) {
    s[j++] = '_';
    s[j] = 0;
  }
  return s;
}

void emit_c_names(char **names, unsigned n)
{
  for (unsigned i = 1; i < n; i++) {
    unsigned dup = 0;
    for (unsigned k = 0; k < i; k++)
      if (strcmp(names[k], names[i]) == 0)
        dup = 1;
    if (!dup)
      continue;
    /* try name_2, name_3, ... until it is new among all names */
    size_t len = strlen(names[i]);
    char *t = emit_alloc(len + 24);
    for (unsigned long suffix = 2;; suffix++) {
      snprintf(t, len + 24, "%s_%lu", names[i], suffix);
      int clash = 0;
      for (unsigned k = 0; k < n && !clash; k++)
        clash = k != i && strcmp(names[k], t) == 0;
      if (!clash)
        break;
    }
    names[i] = t;
  }
}

void emit_make_names(const fz_model *m, emit_names *n)
{
  n->in = emit_alloc(sizeof *n->in * (m->ninputs + 1u));
  n->out = emit_alloc(sizeof *n->out * (m->noutputs + 1u));
  for (unsigned i = 0; i < m->ninputs; i++)
    n->in[i] = emit_c_ident(m->vars[m->inputs[i]].name);
  for (unsigned i = 0; i < m->noutputs; i++)
    n->out[i] = emit_c_ident(m->vars[m->outputs[i]].name);
  emit_c_names(n->in, m->ninputs);
  emit_c_names(n->out, m->noutputs);
}

void emit_num(char *buf, size_t size, double v)
{
  for (int prec = 15; prec <= 17; prec++) {
    snprintf(buf, size, "%.*g", prec, v);
    if (strtod(buf, NULL) == v)
      return;
  }
}

void emit_c_real(char *buf, size_t size, double v, int real_float, int paren)
{
  char t[64];
  if (v != v || v - v != 0) {
    /* NAN and INFINITY come from <math.h>, which a file printing them includes */
    const char *w = v != v ? "NAN" : v > 0 ? "INFINITY" : "-INFINITY";
    snprintf(buf, size, real_float ? "%s" : "(double)%s", w);
    if (paren && v < 0 && v == v)
      snprintf(buf, size, real_float ? "(-INFINITY)" : "(-(double)INFINITY)");
    return;
  }
  if (real_float) {
    float f = (float)v;
    for (int prec = 6; prec <= 9; prec++) {
      snprintf(t, sizeof t, "%.*g", prec, (double)f);
      if (strtof(t, NULL) == f)
        break;
    }
  } else {
    emit_num(t, sizeof t, v);
  }
  /* make it a floating literal: 1 -> 1.0 */
  if (!strpbrk(t, ".eEn"))
    strcat(t, ".0");
  if (real_float)
    strcat(t, "f");
  if (paren && t[0] == '-')
    snprintf(buf, size, "(%s)", t);
  else
    snprintf(buf, size, "%s", t);
}

void emit_put_real(FILE *f, double v, int real_float)
{
  char b[80];
  emit_c_real(b, sizeof b, v, real_float, 0);
  fputs(b, f);
}

void emit_comment_text(char *buf, size_t size, const char *s)
{
  size_t j = 0;
  for (; *s && j + 1 < size; s++) {
    int c = (unsigned char)*s;
    int ok = is_alnum_(c) || c == '.' || c == '/' || c == '+' || c == '-' || c == ' ';
    /* a '/' next to another '/' could still not end a comment, but a '/'
     * after a '*' would: '*' never survives, so '/' is safe */
    buf[j++] = ok ? (char)c : '_';
  }
  buf[j] = 0;
}

void emit_banner(FILE *f, const emit_opts *o, const char *open, const char *close)
{
  char src[512];
  emit_comment_text(src, sizeof src, o->source ? o->source : "(unknown)");
  static const char *const kinds[] = {
#define X(e, name, h) name,
    EMIT_KINDS(X)
#undef X
  };
  fprintf(f, "%s Generated by fclc compile --emit %s from %s; do not edit.%s\n", open,
          kinds[o->kind], src, close);
}

int emit_default_nan(const fz_model *m)
{
  for (unsigned k = 0; k < m->noutputs; k++) {
    const fz_var *v = &m->vars[m->outputs[k]];
    double d = v->default_value;
    if (v->default_kind == FZ_DEFAULT_NAN || d != d || d - d != 0)
      return 1;
  }
  return 0;
}

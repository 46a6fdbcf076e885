/* lexer.l: the FCL scanner.
 *
 * Keywords are case-insensitive (IEC 61131-7, and fuzzylite writes `if is
 * then and or with` in lower case); names keep their case.  Only the words
 * that shape the grammar are keywords: shape names (Triangle, TRIAN, ...),
 * operator names (MIN, PROD, ...), methods, hedges, REAL, nan and NC are
 * plain identifiers that sema.c looks up, so a model may use them as names.
 * Comments: (* *), / * * /, // and # to the end of the line.  An OPTION or
 * OPTIONS block is skipped whole and returned as one token.  Numbers carry
 * no sign: the grammar takes a unary '-' or '+' in front.
 *
 * Every token gets a 1-based line and column span (yylloc).
 */
%option noyywrap nounput noinput nodefault reentrant bison-bridge bison-locations
%option case-insensitive warn never-interactive
%option extra-type="Parser *"

%top{
#include "fclc.h"
}

%{
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parser.h"

/* Lines end at "\n", "\r\n" or a lone "\r" (old Mac files), as diag.c
 * and fld.c count them; a "\r\n" split across two tokens is one end. */
static void advance(Parser *p, Loc *l, const char *t, size_t n) {
  l->first_line = p->line;
  l->first_column = p->col;
  for (size_t i = 0; i < n; i++) {
    bool lf_of_crlf = t[i] == '\n' && p->after_cr;
    p->after_cr = t[i] == '\r';
    if (lf_of_crlf) continue;
    if (t[i] == '\n' || t[i] == '\r') {
      p->line++;
      p->col = 1;
    } else {
      p->col++;
    }
  }
  l->last_line = p->line;
  l->last_column = p->col > 1 ? p->col - 1 : 1;
}

/* Keeps the token's text for a syntax error message about it. */
static void keep_text(Parser *p, const char *t, size_t n) {
  if (n >= sizeof p->last_text) n = sizeof p->last_text - 1;
  memcpy(p->last_text, t, n);
  p->last_text[n] = '\0';
}

static void lex_error(Parser *p, Loc loc, const char *fmt, const char *text) {
  p->syntax_errors++;
  fclc_diag_error(loc, fmt, text);
}

#define YY_USER_ACTION advance(yyextra, yylloc, yytext, (size_t)yyleng);
/* The scanner proper; yylex below wraps it to supply missing END_xxx. */
#define YY_DECL int fclc_raw_lex(YYSTYPE *yylval_param, YYLTYPE *yylloc_param, yyscan_t yyscanner)
int fclc_raw_lex(YYSTYPE *yylval_param, YYLTYPE *yylloc_param, yyscan_t yyscanner);
/* Stop scanning once the error cap is reached: the parser then ends. */
#define CAPPED() do { if (fclc_diag_capped()) return YYEOF; } while (0)
%}

D       [0-9]
EXP     [eE][-+]?{D}+
ID      [A-Za-z_][A-Za-z0-9_]*
WS      [ \t\r\f\v\n]

%x CCOMMENT PCOMMENT OPTBODY

%%

%{
  CAPPED();
%}

[ \t\r\f\v\n]+          ;
"//"[^\r\n]*             { fclc_ast_comment(yyextra, *yylloc, *yylloc); }
"#"[^\r\n]*              { fclc_ast_comment(yyextra, *yylloc, *yylloc); }
"/*"                    { yyextra->comment = *yylloc; BEGIN(CCOMMENT); }
<CCOMMENT>"*/"          { BEGIN(INITIAL); fclc_ast_comment(yyextra, yyextra->comment, *yylloc); }
<CCOMMENT>[^*]+         ;
<CCOMMENT>"*"           ;
"(*"                    { yyextra->comment = *yylloc; BEGIN(PCOMMENT); }
<PCOMMENT>"*)"          { BEGIN(INITIAL); fclc_ast_comment(yyextra, yyextra->comment, *yylloc); }
<PCOMMENT>[^*]+         ;
<PCOMMENT>"*"           ;
<CCOMMENT,PCOMMENT><<EOF>> {
                          Loc l = yyextra->comment;
                          l.last_line = l.first_line;
                          l.last_column = l.first_column + 1;
                          lex_error(yyextra, l, "unterminated comment%s", "");
                          yyextra->eof_error = true;
                          BEGIN(INITIAL);
                          return YYEOF;
                        }

"OPTION"S?              { yyextra->comment = *yylloc; BEGIN(OPTBODY); }
<OPTBODY>"END_OPTION"S? { BEGIN(INITIAL); *yylloc = yyextra->comment; return OPTION_BLOCK; }
<OPTBODY>[^Ee]+         ;
<OPTBODY>[Ee]           ;
<OPTBODY><<EOF>>        {
                          lex_error(yyextra, yyextra->comment, "unterminated %s block (no END_OPTION)", "OPTION");
                          yyextra->eof_error = true;
                          BEGIN(INITIAL);
                          return YYEOF;
                        }

"FUNCTION_BLOCK"        return FUNCTION_BLOCK;
"END_FUNCTION_BLOCK"    return END_FUNCTION_BLOCK;
"VAR_INPUT"             return VAR_INPUT;
"VAR_OUTPUT"            return VAR_OUTPUT;
"VAR"                   return VAR;
"END_VAR"               return END_VAR;
"FUZZIFY"               return FUZZIFY;
"END_FUZZIFY"           return END_FUZZIFY;
"DEFUZZIFY"             return DEFUZZIFY;
"END_DEFUZZIFY"         return END_DEFUZZIFY;
"RULEBLOCK"             return RULEBLOCK;
"END_RULEBLOCK"         return END_RULEBLOCK;
"TERM"                  return TERM;
"RANGE"                 return RANGE;
"METHOD"                return METHOD;
"DEFAULT"               return DEFAULT;
"ACCU"                  return ACCU;
"ACT"                   return ACT;
 /* `AND : MIN` sets the operator; `AND` alone joins premises or
    conclusions.  One token of lookahead cannot tell them apart after a
    rule with no ';', so the scanner looks ahead for the ':'. */
"AND"/{WS}*":"[^=]      return AND_DEF;
"AND"                   return AND;
"OR"                    return OR;
"NOT"                   return NOT;
"IF"                    return IF;
"IS"                    return IS;
"THEN"                  return THEN;
"WITH"                  return WITH;
"RULE"                  return RULE;
"FUNCTION"              return FUNCTION;

{D}+("."{D}+)?{EXP}?    |
"."{D}+{EXP}?           {
                          keep_text(yyextra, yytext, (size_t)yyleng);
                          yylval->num = strtod(yytext, NULL);
                          if (!isfinite(yylval->num)) {
                            lex_error(yyextra, *yylloc, "number out of range: '%s'", yytext);
                            yylval->num = 0;
                          } else if (yylval->num == 0 && strcspn(yytext, "123456789") < strcspn(yytext, "eE")) {
                            /* below the smallest subnormal: say what it became */
                            fclc_diag_warning(*yylloc, "number '%s' is too small for a double and reads as 0", yytext);
                          }
                          return NUMBER;
                        }
{D}+{ID}                {
                          lex_error(yyextra, *yylloc, "invalid number '%s'", yytext);
                          yylval->num = 0;
                          return NUMBER;
                        }
{ID}                    {
                          keep_text(yyextra, yytext, (size_t)yyleng);
                          yylval->str = fclc_arena_strndup(yyextra->arena, yytext, (size_t)yyleng);
                          return IDENT;
                        }
":="                    return ASSIGN;
".."                    return DOTS;
[():;,=|+\-*/^%]        return yytext[0];

.                       {
                          char buf[8];
                          unsigned char c = (unsigned char)yytext[0];
                          if (c > ' ' && c < 127) snprintf(buf, sizeof buf, "%c", c);
                          else snprintf(buf, sizeof buf, "\\x%02x", c);
                          lex_error(yyextra, *yylloc, "stray '%s' in program", buf);
                          CAPPED();
                        }

%%

/* The END keyword that closes a block, 0 for other tokens. */
static int block_end(int tok) {
  switch (tok) {
  case VAR_INPUT: case VAR_OUTPUT: case VAR: return END_VAR;
  case FUZZIFY: return END_FUZZIFY;
  case DEFUZZIFY: return END_DEFUZZIFY;
  case RULEBLOCK: return END_RULEBLOCK;
  default: return 0;
  }
}

static const char *end_name(int tok) {
  switch (tok) {
  case END_VAR: return "END_VAR";
  case END_FUZZIFY: return "END_FUZZIFY";
  case END_DEFUZZIFY: return "END_DEFUZZIFY";
  case END_RULEBLOCK: return "END_RULEBLOCK";
  default: return "END_FUNCTION_BLOCK";
  }
}

/* A block keyword (or the end of the file) while a block is open means its
 * END_xxx is missing: say so, supply it, then hand over the token itself.
 * The parser never sees the hole, so one slip costs one error, not a
 * cascade through the rest of the file. */
int yylex(YYSTYPE *lval, YYLTYPE *lloc, yyscan_t scanner) {
  Parser *p = yyget_extra(scanner);
  int tok;
  if (p->held) {
    p->held = false;
    tok = p->held_tok;
    *lloc = p->held_loc;
  } else {
    tok = fclc_raw_lex(lval, lloc, scanner);
  }
  bool decl = block_end(tok) || tok == OPTION_BLOCK || tok == FUNCTION_BLOCK || tok == END_FUNCTION_BLOCK ||
              tok == YYEOF;
  int end = 0;
  Loc opened = {0, 0, 0, 0};
  if (p->open_tok && decl) {
    end = block_end(p->open_tok);
    opened = p->open_loc;
    p->open_tok = 0;
  } else if (p->fb_open && (tok == FUNCTION_BLOCK || tok == YYEOF)) {
    end = END_FUNCTION_BLOCK;
    opened = p->fb_loc;
    p->fb_open = false;
  }
  if (end) {
    if (!p->eof_error && !fclc_diag_capped()) {
      p->syntax_errors++;
      if (tok == YYEOF) fclc_diag_error(*lloc, "missing %s at the end of the file", end_name(end));
      else fclc_diag_error(*lloc, "missing %s before this", end_name(end));
      fclc_diag_note(opened, "the block began here");
    }
    p->held = true;
    p->held_tok = tok;
    p->held_loc = *lloc;
    lloc->last_line = lloc->first_line;
    lloc->last_column = lloc->first_column;
    return end;
  }
  bool closer = tok == END_VAR || tok == END_FUZZIFY || tok == END_DEFUZZIFY || tok == END_RULEBLOCK;
  if (closer && p->open_tok && tok != block_end(p->open_tok)) {
    /* FUZZIFY ... END_DEFUZZIFY: read it as the END that fits */
    p->syntax_errors++;
    fclc_diag_error(*lloc, "%s does not close this block; expected %s", end_name(tok), end_name(block_end(p->open_tok)));
    fclc_diag_note(p->open_loc, "the block began here");
    tok = block_end(p->open_tok);
  }
  if (block_end(tok)) {
    p->open_tok = tok;
    p->open_loc = *lloc;
  } else if (p->open_tok && tok == block_end(p->open_tok)) {
    p->open_tok = 0;
  } else if (tok == FUNCTION_BLOCK) {
    p->fb_open = true;
    p->fb_loc = *lloc;
  } else if (tok == END_FUNCTION_BLOCK) {
    p->fb_open = false;
  }
  return tok;
}

int fclc_parse(Parser *p, const char *text, size_t len) {
  yyscan_t scanner;
  if (len > INT_MAX - 2) { /* flex counts in int */
    fclc_diag_fatal("the file is too large (%zu bytes)", len);
    return 1;
  }
  if (yylex_init_extra(p, &scanner)) {
    fclc_diag_fatal("cannot start the scanner");
    return 1;
  }
  p->line = p->col = 1;
  YY_BUFFER_STATE buf = yy_scan_bytes(text, (int)len, scanner);
  int rc = fclc_yyparse(scanner, p);
  fclc_ast_docs(p, text, len);
  yy_delete_buffer(buf, scanner);
  yylex_destroy(scanner);
  if (rc != 0 && p->syntax_errors == 0) p->syntax_errors = 1;
  return p->syntax_errors;
}

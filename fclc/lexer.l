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
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "parser.h"

static void advance(Parser *p, Loc *l, const char *t, size_t n) {
  l->first_line = p->line;
  l->first_column = p->col;
  for (size_t i = 0; i < n; i++) {
    if (t[i] == '\n') {
      p->line++;
      p->col = 1;
    } else {
      p->col++;
    }
  }
  l->last_line = p->line;
  l->last_column = p->col > 1 ? p->col - 1 : 1;
}

static void lex_error(Parser *p, Loc loc, const char *fmt, const char *text) {
  p->syntax_errors++;
  diag_error(loc, fmt, text);
}

#define YY_USER_ACTION advance(yyextra, yylloc, yytext, (size_t)yyleng);
/* Stop scanning once the error cap is reached: the parser then ends. */
#define CAPPED() do { if (diag_capped()) return YYEOF; } while (0)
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
"//"[^\n]*              ;
"#"[^\n]*               ;
"/*"                    { yyextra->comment = *yylloc; BEGIN(CCOMMENT); }
<CCOMMENT>"*/"          { BEGIN(INITIAL); }
<CCOMMENT>[^*]+         ;
<CCOMMENT>"*"           ;
"(*"                    { yyextra->comment = *yylloc; BEGIN(PCOMMENT); }
<PCOMMENT>"*)"          { BEGIN(INITIAL); }
<PCOMMENT>[^*]+         ;
<PCOMMENT>"*"           ;
<CCOMMENT,PCOMMENT><<EOF>> {
                          Loc l = yyextra->comment;
                          l.last_line = l.first_line;
                          l.last_column = l.first_column + 1;
                          lex_error(yyextra, l, "unterminated comment%s", "");
                          BEGIN(INITIAL);
                          return YYEOF;
                        }

"OPTION"S?              { yyextra->comment = *yylloc; BEGIN(OPTBODY); }
<OPTBODY>"END_OPTION"S? { BEGIN(INITIAL); *yylloc = yyextra->comment; return OPTION_BLOCK; }
<OPTBODY>[^Ee]+         ;
<OPTBODY>[Ee]           ;
<OPTBODY><<EOF>>        {
                          lex_error(yyextra, yyextra->comment, "unterminated %s block (no END_OPTION)", "OPTION");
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
                          yylval->num = strtod(yytext, NULL);
                          if (!isfinite(yylval->num)) {
                            lex_error(yyextra, *yylloc, "number out of range: '%s'", yytext);
                            yylval->num = 0;
                          }
                          return NUMBER;
                        }
{D}+{ID}                {
                          lex_error(yyextra, *yylloc, "invalid number '%s'", yytext);
                          yylval->num = 0;
                          return NUMBER;
                        }
{ID}                    {
                          yylval->str = arena_strndup(yyextra->arena, yytext, (size_t)yyleng);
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

int fclc_parse(Parser *p, const char *text, size_t len) {
  yyscan_t scanner;
  if (yylex_init_extra(p, &scanner)) {
    diag_fatal("cannot start the scanner");
    return 1;
  }
  p->line = p->col = 1;
  YY_BUFFER_STATE buf = yy_scan_bytes(text, (int)len, scanner);
  int rc = yyparse(scanner, p);
  yy_delete_buffer(buf, scanner);
  yylex_destroy(scanner);
  if (rc != 0 && p->syntax_errors == 0) p->syntax_errors = 1;
  return p->syntax_errors;
}

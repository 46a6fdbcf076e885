/* parser.y: the FCL grammar (IEC 61131-7 and the dialects of fuzzylite 6
 * and jFuzzyLogic).
 *
 * Every action is one call to a builder in ast.c, so the grammar reads like
 * the standard's.  The grammar is deliberately loose where dialects differ
 * (which items a FUZZIFY or DEFUZZIFY block holds, optional ';' after
 * settings and rules, shape and operator names as plain identifiers) and
 * sema.c says precisely what is wrong with a well-formed but bad model.
 * Syntax errors are recovered at the item and block level, so one run
 * reports several (up to the cap); with any syntax error sema.c is skipped.
 */
%code requires {
#include "fclc.h"
typedef void *yyscan_t;
}

%code provides {
int yylex(YYSTYPE *yylval_param, YYLTYPE *yylloc_param, yyscan_t yyscanner);
}

%code {
#include <string.h>

/* Bison's message, with the text of an unexpected identifier or number:
 * "unexpected identifier 'COG'". */
static void yyerror(YYLTYPE *loc, yyscan_t scanner, Parser *p, const char *msg) {
  (void)scanner;
  p->syntax_errors++;
  const char *kinds[] = {"unexpected identifier", "unexpected number"};
  for (int k = 0; k < 2; k++) {
    const char *at = strstr(msg, kinds[k]);
    if (!at) continue;
    size_t head = (size_t)(at - msg) + strlen(kinds[k]);
    fclc_diag_error(*loc, "%.*s '%s'%s", (int)head, msg, p->last_text, msg + head);
    return;
  }
  if (strcmp(msg, "memory exhausted") == 0)
    msg = "nested too deeply for the parser (its stack holds 10000 levels)";
  fclc_diag_error(*loc, "%s", msg);
}
static const List NOLIST;
}

%define api.pure full
%define api.location.type {Loc}
%locations
%define parse.error detailed
%define parse.lac full
%param {yyscan_t scanner}
%parse-param {Parser *p}
%expect 0

%union {
  double num;
  const char *str;
  Atom *atom;
  Name *name;
  List list;
  Item *item;
  TermDef *term;
  Cond *cond;
  FExpr *fexpr;
  Block *block;
  FBlock *fblock;
  int kind;
}

%token <str> IDENT "identifier"
%token <num> NUMBER "number"
%token FUNCTION_BLOCK "'FUNCTION_BLOCK'" END_FUNCTION_BLOCK "'END_FUNCTION_BLOCK'"
%token VAR_INPUT "'VAR_INPUT'" VAR_OUTPUT "'VAR_OUTPUT'" VAR "'VAR'" END_VAR "'END_VAR'"
%token FUZZIFY "'FUZZIFY'" END_FUZZIFY "'END_FUZZIFY'"
%token DEFUZZIFY "'DEFUZZIFY'" END_DEFUZZIFY "'END_DEFUZZIFY'"
%token RULEBLOCK "'RULEBLOCK'" END_RULEBLOCK "'END_RULEBLOCK'"
%token OPTION_BLOCK "OPTION block"
%token TERM "'TERM'" RANGE "'RANGE'" METHOD "'METHOD'" DEFAULT "'DEFAULT'"
%token ACCU "'ACCU'" ACT "'ACT'" AND_DEF "'AND' (operator setting)"
%token RULE "'RULE'" IF "'IF'" IS "'IS'" THEN "'THEN'" WITH "'WITH'" FUNCTION "'FUNCTION'"
%token AND "'AND'" OR "'OR'" NOT "'NOT'"
%token ASSIGN "':='" DOTS "'..'"

%left OR
%left AND
%precedence NOT
%left '+' '-'
%left '*' '/' '%'
%right '^'
%precedence UMINUS

%type <fblock> fblock
%type <block> decl var_block io_block rule_block
%type <kind> var_kw
%type <list> decls var_items var_names io_items rb_items atoms points point words concls
%type <item> io_item rb_item term_item range_spec opt_range default_item rule
%type <term> term_value
%type <atom> signed atom rule_name opt_with default_value
%type <name> word opt_nc
%type <cond> cond concl
%type <fexpr> fexpr
%type <str> opt_ident

%%

file
  : %empty
  | file fblock       { fclc_list_push(p, &p->fblocks, $2); }
  | file error        /* skip to the next FUNCTION_BLOCK */
  ;

/* function_block_declaration ::= FUNCTION_BLOCK [name] {declaration} END_FUNCTION_BLOCK */
fblock
  : FUNCTION_BLOCK opt_ident decls END_FUNCTION_BLOCK
                      { $$ = fclc_ast_fblock(p, @1, $2, @2, $3); }
  ;

opt_ident
  : %empty            { $$ = NULL; }
  | IDENT
  ;

decls
  : %empty            { $$ = NOLIST; }
  | decls decl        { $$ = $1; if ($2) fclc_list_push(p, &$$, $2); }
  ;

decl
  : var_block
  | io_block
  | rule_block
  | OPTION_BLOCK      { $$ = fclc_ast_block(p, BK_OPTION, @1, NULL, @1, NOLIST); }
  | error             { $$ = NULL; }
  ;

/* VAR_INPUT name : REAL; [RANGE := (lo .. hi);] ... END_VAR */
var_block
  : var_kw var_items END_VAR
                      { $$ = fclc_ast_block(p, $1, @1, NULL, @1, $2); }
  ;

var_kw
  : VAR_INPUT         { $$ = BK_VAR_INPUT; }
  | VAR_OUTPUT        { $$ = BK_VAR_OUTPUT; }
  | VAR               { $$ = BK_VAR; }
  ;

var_items
  : %empty            { $$ = NOLIST; }
  | var_items var_names ':' IDENT opt_range ';'
                      { $$ = $1; fclc_ast_var_items(p, &$$, $2, $4, @4, $5); }
  | var_items range_spec opt_semi
                      { $$ = $1; fclc_list_push(p, &$$, $2); }
  | var_items error ';'
                      { $$ = $1; }
  ;

var_names
  : IDENT             { $$ = NOLIST; fclc_list_push(p, &$$, fclc_ast_name(p, @1, $1)); }
  | var_names ',' IDENT
                      { $$ = $1; fclc_list_push(p, &$$, fclc_ast_name(p, @3, $3)); }
  ;

opt_range
  : %empty            { $$ = NULL; }
  | range_spec
  ;

/* RANGE := (lo .. hi) */
range_spec
  : RANGE opt_assign '(' signed DOTS signed ')'
                      { $$ = fclc_ast_range(p, @$, $4, $6); }
  ;

opt_assign: %empty | ASSIGN ;
opt_semi: %empty | ';' ;

/* FUZZIFY var {TERM | RANGE} END_FUZZIFY, and DEFUZZIFY var {TERM | RANGE |
 * METHOD | DEFAULT | ACCU} END_DEFUZZIFY: sema.c says which fits where. */
io_block
  : FUZZIFY IDENT io_items END_FUZZIFY
                      { $$ = fclc_ast_block(p, BK_FUZZIFY, @1, $2, @2, $3); }
  | DEFUZZIFY IDENT io_items END_DEFUZZIFY
                      { $$ = fclc_ast_block(p, BK_DEFUZZIFY, @1, $2, @2, $3); }
  ;

io_items
  : %empty            { $$ = NOLIST; }
  | io_items io_item  { $$ = $1; if ($2) fclc_list_push(p, &$$, $2); }
  ;

io_item
  : term_item
  | range_spec opt_semi
  | METHOD ':' IDENT opt_semi
                      { $$ = fclc_ast_setting(p, IT_METHOD, @1, $3, @3); }
  | default_item
  | ACCU ':' IDENT opt_semi
                      { $$ = fclc_ast_setting(p, IT_ACCU, @1, $3, @3); }
  | error             { $$ = NULL; }
  ;

/* DEFAULT := number | nan | NC [| NC]   (jFuzzyLogic also reads `DEFAULT = 0`) */
default_item
  : DEFAULT default_assign default_value opt_nc opt_semi
                      { $$ = fclc_ast_default(p, @1, $3, $4 ? $4->s : NULL, $4 ? $4->loc : @3); }
  ;

default_assign: ASSIGN | '=' ;

default_value
  : signed
  | IDENT             { $$ = fclc_ast_ident(p, @1, $1); }
  ;

opt_nc
  : %empty            { $$ = NULL; }
  | '|' IDENT         { $$ = fclc_ast_name(p, @2, $2); }
  ;

/* TERM name := membership_function ; */
term_item
  : TERM IDENT ASSIGN term_value opt_semi
                      { $$ = fclc_ast_term(p, @1, $2, @2, $4); }
  ;

term_value
  : points            { $$ = fclc_ast_tv(p, TV_POINTS, @$, NULL, @$, $1, NULL); }
  | IDENT atoms       { $$ = fclc_ast_tv(p, TV_SHAPE, @$, $1, @1, $2, NULL); }
  | IDENT points      { $$ = fclc_ast_tv(p, TV_SHAPE_POINTS, @$, $1, @1, $2, NULL); }
  | signed            { List l = NOLIST; fclc_list_push(p, &l, $1);
                        $$ = fclc_ast_tv(p, TV_NUMBER, @$, NULL, @$, l, NULL); }
  | FUNCTION fexpr    { $$ = fclc_ast_tv(p, TV_FUNCTION, @$, NULL, @1, NOLIST, $2); }
  ;

atoms
  : %empty            { $$ = NOLIST; }
  | atoms atom        { $$ = $1; fclc_list_push(p, &$$, $2); }
  ;

atom
  : signed
  | IDENT             { $$ = fclc_ast_ident(p, @1, $1); }
  ;

signed
  : NUMBER            { $$ = fclc_ast_number(p, @$, $1, false); }
  | '-' NUMBER        { $$ = fclc_ast_number(p, @$, $2, true); }
  | '+' NUMBER        { $$ = fclc_ast_number(p, @$, $2, false); }
  ;

points
  : point
  | points point      { $$ = $1; fclc_list_push(p, &$$, $2.head->item);
                        fclc_list_push(p, &$$, $2.tail->item); }
  ;

point
  : '(' atom ',' atom ')'
                      { $$ = NOLIST; fclc_list_push(p, &$$, $2); fclc_list_push(p, &$$, $4); }
  ;

/* Sugeno FUNCTION expressions: parsed so sema.c can fold the linear ones. */
fexpr
  : NUMBER            { $$ = fclc_ast_fexpr(p, 'n', @$, NULL, NULL, $1, NULL); }
  | IDENT             { $$ = fclc_ast_fexpr(p, 'i', @$, NULL, NULL, 0, $1); }
  | IDENT '(' fexpr ')'
                      { $$ = fclc_ast_fexpr(p, 'c', @$, $3, NULL, 0, $1); }
  | '(' fexpr ')'     { $$ = $2; }
  | '-' fexpr %prec UMINUS
                      { $$ = fclc_ast_fexpr(p, 'u', @$, $2, NULL, 0, NULL); }
  | fexpr '+' fexpr   { $$ = fclc_ast_fexpr(p, '+', @$, $1, $3, 0, NULL); }
  | fexpr '-' fexpr   { $$ = fclc_ast_fexpr(p, '-', @$, $1, $3, 0, NULL); }
  | fexpr '*' fexpr   { $$ = fclc_ast_fexpr(p, '*', @$, $1, $3, 0, NULL); }
  | fexpr '/' fexpr   { $$ = fclc_ast_fexpr(p, '/', @$, $1, $3, 0, NULL); }
  | fexpr '%' fexpr   { $$ = fclc_ast_fexpr(p, '%', @$, $1, $3, 0, NULL); }
  | fexpr '^' fexpr   { $$ = fclc_ast_fexpr(p, '^', @$, $1, $3, 0, NULL); }
  ;

/* RULEBLOCK [name] {AND | OR | ACT | ACCU | RULE} END_RULEBLOCK */
rule_block
  : RULEBLOCK opt_ident rb_items END_RULEBLOCK
                      { $$ = fclc_ast_block(p, BK_RULEBLOCK, @1, $2, $2 ? @2 : @1, $3); }
  ;

rb_items
  : %empty            { $$ = NOLIST; }
  | rb_items rb_item  { $$ = $1; if ($2) fclc_list_push(p, &$$, $2); }
  ;

rb_item
  : AND_DEF ':' IDENT opt_semi
                      { $$ = fclc_ast_setting(p, IT_AND, @1, $3, @3); }
  | OR ':' IDENT opt_semi
                      { $$ = fclc_ast_setting(p, IT_OR, @1, $3, @3); }
  | ACT ':' IDENT opt_semi
                      { $$ = fclc_ast_setting(p, IT_ACT, @1, $3, @3); }
  | ACCU ':' IDENT opt_semi
                      { $$ = fclc_ast_setting(p, IT_ACCU, @1, $3, @3); }
  | rule
  | error             { $$ = NULL; }
  ;

/* RULE n : IF condition THEN conclusion {, conclusion} [WITH w] [;] */
rule
  : RULE rule_name ':' IF cond THEN concls opt_with opt_semi
                      { $$ = fclc_ast_rule(p, @1, $2, $5, $7, $8); }
  ;

rule_name
  : NUMBER            { $$ = fclc_ast_number(p, @1, $1, false); }
  | IDENT             { $$ = fclc_ast_ident(p, @1, $1); }
  ;

cond
  : cond OR cond      { $$ = fclc_ast_cond(p, C_OR, @$, @2, $1, $3); }
  | cond AND cond     { $$ = fclc_ast_cond(p, C_AND, @$, @2, $1, $3); }
  | NOT cond          { $$ = fclc_ast_cond(p, C_NOT, @$, @1, $2, NULL); }
  | '(' cond ')'      { $$ = fclc_ast_paren($2, @$); }
  | IDENT IS words    { $$ = fclc_ast_is(p, @$, $1, @1, $3); }
  ;

/* hedges, then the term: `very good`, `NOT high`, `not extremely Old` */
words
  : word              { $$ = NOLIST; fclc_list_push(p, &$$, $1); }
  | words word        { $$ = $1; fclc_list_push(p, &$$, $2); }
  ;

word
  : IDENT             { $$ = fclc_ast_name(p, @1, $1); }
  | NOT               { $$ = fclc_ast_name(p, @1, "not"); }
  ;

concls
  : concl             { $$ = NOLIST; fclc_list_push(p, &$$, $1); }
  | concls ',' concl  { $$ = $1; fclc_list_push(p, &$$, $3); }
  | concls AND concl  { $$ = $1; fclc_list_push(p, &$$, $3); }
  ;

concl
  : IDENT IS words    { $$ = fclc_ast_is(p, @$, $1, @1, $3); }
  ;

opt_with
  : %empty            { $$ = NULL; }
  | WITH signed       { $$ = $2; }
  ;

%%

/* ast.c: builders for the syntax tree, one per grammar action.
 *
 * The tree mirrors the text: a file is a list of FUNCTION_BLOCKs, each a list
 * of blocks (VAR_*, FUZZIFY, DEFUZZIFY, RULEBLOCK, OPTION), each a list of
 * items.  Nothing is checked or resolved here; sema.c does that, with the
 * locations recorded here.
 */
#include "fclc.h"

void fclc_list_push(Parser *p, List *l, void *item) {
  ListNode *n = fclc_arena_alloc(p->arena, sizeof *n);
  n->item = item;
  if (l->tail) l->tail->next = n;
  else l->head = n;
  l->tail = n;
  l->n++;
}

Atom *fclc_ast_number(Parser *p, Loc loc, double v, bool negate) {
  Atom *a = fclc_arena_alloc(p->arena, sizeof *a);
  a->loc = loc;
  a->v = negate ? -v : v;
  return a;
}

Atom *fclc_ast_ident(Parser *p, Loc loc, const char *id) {
  Atom *a = fclc_arena_alloc(p->arena, sizeof *a);
  a->loc = loc;
  a->id = id;
  return a;
}

Name *fclc_ast_name(Parser *p, Loc loc, const char *s) {
  Name *n = fclc_arena_alloc(p->arena, sizeof *n);
  n->s = s;
  n->loc = loc;
  return n;
}

FBlock *fclc_ast_fblock(Parser *p, Loc loc, const char *name, Loc name_loc, List blocks) {
  FBlock *f = fclc_arena_alloc(p->arena, sizeof *f);
  f->loc = loc;
  f->name.s = name;
  f->name.loc = name ? name_loc : loc;
  f->blocks = blocks;
  return f;
}

Block *fclc_ast_block(Parser *p, BlockKind kind, Loc loc, const char *name, Loc name_loc, List items) {
  Block *b = fclc_arena_alloc(p->arena, sizeof *b);
  b->kind = kind;
  b->loc = loc;
  b->name.s = name;
  b->name.loc = name_loc;
  b->items = items;
  return b;
}

static Item *item(Parser *p, ItemKind kind, Loc loc) {
  Item *it = fclc_arena_alloc(p->arena, sizeof *it);
  it->kind = kind;
  it->loc = loc;
  return it;
}

/* `a, b : REAL RANGE(...);` declares each name with the same type. */
void fclc_ast_var_items(Parser *p, List *out, List names, const char *type, Loc type_loc,
                   Item *range) {
  for (ListNode *n = names.head; n; n = n->next) {
    Name *nm = n->item;
    Item *it = item(p, IT_VAR, nm->loc);
    it->var = *nm;
    it->value.s = type;
    it->value.loc = type_loc;
    if (range) {
      it->has_range = true;
      it->lo = range->lo;
      it->hi = range->hi;
      it->range_loc = range->range_loc;
    }
    fclc_list_push(p, out, it);
  }
}

Item *fclc_ast_range(Parser *p, Loc loc, Atom *lo, Atom *hi) {
  Item *it = item(p, IT_RANGE, loc);
  it->has_range = true;
  it->lo = *lo;
  it->hi = *hi;
  it->range_loc = loc;
  return it;
}

Item *fclc_ast_setting(Parser *p, ItemKind kind, Loc loc, const char *word, Loc word_loc) {
  Item *it = item(p, kind, loc);
  it->value.s = word;
  it->value.loc = word_loc;
  return it;
}

Item *fclc_ast_default(Parser *p, Loc loc, Atom *value, const char *nc, Loc nc_loc) {
  Item *it = item(p, IT_DEFAULT, loc);
  it->def = *value;
  it->def_nc.s = nc;
  it->def_nc.loc = nc_loc;
  return it;
}

Item *fclc_ast_term(Parser *p, Loc loc, const char *name, Loc name_loc, TermDef *value) {
  Item *it = item(p, IT_TERM, loc);
  value->name.s = name;
  value->name.loc = name_loc;
  it->term = value;
  return it;
}

TermDef *fclc_ast_tv(Parser *p, TermKind kind, Loc loc, const char *shape, Loc shape_loc,
                List params, FExpr *fn) {
  TermDef *t = fclc_arena_alloc(p->arena, sizeof *t);
  t->kind = kind;
  t->loc = loc;
  t->shape.s = shape;
  t->shape.loc = shape_loc;
  t->params = params;
  t->fn = fn;
  return t;
}

FExpr *fclc_ast_fexpr(Parser *p, char op, Loc loc, FExpr *l, FExpr *r, double v, const char *id) {
  FExpr *e = fclc_arena_alloc(p->arena, sizeof *e);
  e->op = op;
  e->loc = loc;
  e->l = l;
  e->r = r;
  e->v = v;
  e->id = id;
  return e;
}

Item *fclc_ast_rule(Parser *p, Loc loc, Atom *name, Cond *premise, List concls, Atom *weight) {
  Item *it = item(p, IT_RULE, loc);
  Rule *r = fclc_arena_alloc(p->arena, sizeof *r);
  r->loc = loc;
  r->name = *name;
  r->premise = premise;
  r->concls = concls;
  if (weight) {
    r->has_weight = true;
    r->weight = *weight;
  }
  it->rule = r;
  return it;
}

Cond *fclc_ast_is(Parser *p, Loc loc, const char *var, Loc var_loc, List words) {
  Cond *c = fclc_arena_alloc(p->arena, sizeof *c);
  c->kind = C_IS;
  c->loc = loc;
  c->var.s = var;
  c->var.loc = var_loc;
  c->words = words;
  return c;
}

Cond *fclc_ast_cond(Parser *p, CondKind kind, Loc loc, Loc op_loc, Cond *l, Cond *r) {
  Cond *c = fclc_arena_alloc(p->arena, sizeof *c);
  c->kind = kind;
  c->loc = loc;
  c->op_loc = op_loc;
  c->l = l;
  c->r = r;
  return c;
}

Cond *fclc_ast_paren(Cond *c, Loc loc) {
  c->paren = true;
  c->loc = loc;
  return c;
}

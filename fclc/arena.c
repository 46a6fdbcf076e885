/* arena.c: the compiler's one allocator.
 *
 * Everything the front end builds (tokens' text, the syntax tree, the flat
 * models) lives in one arena of large chunks that is freed once, at the end
 * (chibicc's never-free policy with QBE's pool), so nothing has to track
 * ownership and the leak checker stays quiet.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fclc.h"

typedef struct Chunk {
  struct Chunk *next;
  size_t size, used;
  max_align_t data[]; /* aligned for any type */
} Chunk;

struct Arena {
  Chunk *chunks;
};

enum { CHUNK_SIZE = 64 * 1024 };

static void *xmalloc(size_t n) {
  void *p = malloc(n);
  if (!p) {
    fprintf(stderr, "fclc: error: out of memory\n");
    exit(2);
  }
  return p;
}

Arena *fclc_arena_new(void) {
  Arena *a = xmalloc(sizeof *a);
  a->chunks = NULL;
  return a;
}

void *fclc_arena_alloc(Arena *a, size_t n) {
  const size_t align = sizeof(max_align_t);
  n = (n + align - 1) / align * align;
  if (n == 0) n = align;
  Chunk *c = a->chunks;
  if (!c || c->size - c->used < n) {
    size_t size = n > CHUNK_SIZE ? n : CHUNK_SIZE;
    c = xmalloc(sizeof *c + size);
    c->size = size;
    c->used = 0;
    c->next = a->chunks;
    a->chunks = c;
  }
  void *p = (char *)c->data + c->used;
  c->used += n;
  memset(p, 0, n);
  return p;
}

char *fclc_arena_strndup(Arena *a, const char *s, size_t n) {
  char *d = fclc_arena_alloc(a, n + 1);
  memcpy(d, s, n);
  d[n] = '\0';
  return d;
}

/* Doubling keeps pushes amortised O(1); the old copy stays in the arena. */
void fclc_arena_grow(Arena *a, void **v, size_t *cap, size_t sz) {
  size_t ncap = *cap ? *cap * 2 : 8;
  void *nv = fclc_arena_alloc(a, ncap * sz);
  if (*v) memcpy(nv, *v, *cap * sz);
  *v = nv;
  *cap = ncap;
}

void fclc_arena_free(Arena *a) {
  if (!a) return;
  for (Chunk *c = a->chunks, *next; c; c = next) {
    next = c->next;
    free(c);
  }
  free(a);
}

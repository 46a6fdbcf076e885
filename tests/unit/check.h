/* check.h: the assertions of the C unit tests (tests/unit/), one copy.
 *
 *   ASSERT(e)              counts a check; on failure prints the expression
 *                          with file and line, counts it and goes on
 *   CLOSE(got, want, tol)  |got - want| <= tol, printing both values
 *   REQUIRE(e)             as ASSERT, but stops the program (exit 1): for
 *                          harnesses where nothing after it makes sense
 *   check_summary(name)    prints "name: N checks, N failures" and returns
 *                          the exit status (0 when nothing failed)
 * Include it once, from the test's one translation unit.
 */
#ifndef TESTS_UNIT_CHECK_H
#define TESTS_UNIT_CHECK_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static int checks, failures;

#define ASSERT(e)                                                               \
  do {                                                                          \
    checks++;                                                                   \
    if (!(e)) {                                                                 \
      failures++;                                                               \
      fprintf(stderr, "%s:%d: assertion failed: %s\n", __FILE__, __LINE__, #e); \
    }                                                                           \
  } while (0)

#define CLOSE(got, want, tol)                                                                    \
  do {                                                                                           \
    double g_ = (got), w_ = (want);                                                              \
    checks++;                                                                                    \
    if (!(fabs(g_ - w_) <= (tol))) {                                                             \
      failures++;                                                                                \
      fprintf(stderr, "%s:%d: %s = %.17g, want %s = %.17g (tol %g)\n", __FILE__, __LINE__, #got, \
              g_, #want, w_, (double)(tol));                                                     \
    }                                                                                            \
  } while (0)

#define REQUIRE(e)                                                              \
  do {                                                                          \
    if (!(e)) {                                                                 \
      fprintf(stderr, "%s:%d: assertion failed: %s\n", __FILE__, __LINE__, #e); \
      exit(1);                                                                  \
    }                                                                           \
  } while (0)

static inline int check_summary(const char *name)
{
  printf("%s: %d checks, %d failures\n", name, checks, failures);
  return failures != 0;
}

#endif

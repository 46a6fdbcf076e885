/* evsim_util_test.c: evsim's line reader and JSON numbers.
 *  - line_reader: LF, CR LF and lone CR ends, mixed, a CR LF split across
 *    the 64 KB block, lines longer than a block, NUL bytes, no final end:
 *    against a plain reference splitter, on generated texts;
 *  - json_num_fmt: every number reads back as the same double, in the
 *    shortest of %.15g, %.16g, %.17g; non-finite numbers are null;
 *  - parse_double: its fast path for plain decimals gives strtod's double
 *    bit for bit (random digits, signs and point positions, 1-17 digits),
 *    and what it must refuse it refuses.
 * Run by tests/evsim_util.sh. */
#include "evsim.h"
#include "libfclc.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static int checks, failures;
#define ASSERT(e) do { checks++; if (!(e)) { failures++; \
  fprintf(stderr, "%s:%d: assertion failed: %s\n", __FILE__, __LINE__, #e); } } while (0)

/* The reference: split s (n bytes) at LF, CR LF or CR; each line with one
 * '\n' (the last without, if the text has no end); lines joined by \001. */
static size_t reference(const char *s, size_t n, char *out)
{
  size_t k = 0;
  for (size_t i = 0; i < n; i++) {
    if (s[i] == '\r' || s[i] == '\n') {
      out[k++] = '\n';
      out[k++] = '\001';
      if (s[i] == '\r' && i + 1 < n && s[i + 1] == '\n') i++;
    } else {
      out[k++] = s[i];
    }
  }
  if (n > 0 && s[n - 1] != '\r' && s[n - 1] != '\n') out[k++] = '\001';
  return k;
}

static size_t read_all(char *s, size_t n, char *out, size_t *nlines)
{
  FILE *fp = fmemopen(s, n ? n : 1, "rb");
  line_reader r;
  size_t k = 0;
  ssize_t len;
  *nlines = 0;
  if (!fp) return 0;
  if (n == 0) fgetc(fp);   /* an empty stream */
  line_reader_init(&r, fp);
  while ((len = line_reader_next(&r)) > 0) {
    memcpy(out + k, r.line, (size_t)len);
    k += (size_t)len;
    out[k++] = '\001';
    ASSERT(r.line[len] == '\0');
    (*nlines)++;
  }
  ASSERT(len == 0);
  line_reader_free(&r);
  fclose(fp);
  return k;
}

static uint64_t rng = 88172645463325252ull;
static uint64_t next(void)
{
  rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
  return rng;
}

static void test_lines(void)
{
  enum { MAX = 400000 };
  char *s = malloc(MAX), *a = malloc(2 * MAX + 8), *b = malloc(2 * MAX + 8);
  const char *fixed[] = { "", "x", "x\n", "\n", "\r", "\r\n", "a\rb\rc", "a\r\nb\nc\rd\r\n",
                          "\r\r\n\n\r", "a\0b\nc\r\0" };
  size_t fixed_len[] = { 0, 1, 2, 1, 1, 2, 5, 11, 5, 7 };
  for (size_t t = 0; t < sizeof fixed / sizeof fixed[0] + 60; t++) {
    size_t n;
    if (t < sizeof fixed / sizeof fixed[0]) {
      n = fixed_len[t];
      memcpy(s, fixed[t], n);
    } else {
      /* random texts around the block size: lines of 0 .. 2 blocks, each
       * end LF, CR LF or CR, the odd NUL byte */
      n = 0;
      size_t target = 60000 + next() % 300000;
      while (n < target) {
        size_t len = next() % 8 == 0 ? next() % 140000 : next() % 90;
        for (size_t i = 0; i < len && n < MAX - 2; i++)
          s[n++] = next() % 500 == 0 ? '\0' : (char)('a' + next() % 26);
        int e = (int)(next() % 3);
        if (n < MAX - 2) {
          if (e == 0) s[n++] = '\n';
          else if (e == 1) { s[n++] = '\r'; s[n++] = '\n'; }
          else s[n++] = '\r';
        }
      }
      /* a CR LF split exactly at the 64 KB block edge */
      if (t % 3 == 0 && n > 65537) { s[65535] = '\r'; s[65536] = '\n'; }
    }
    size_t nl, ka = reference(s, n, a), kb = read_all(s, n, b, &nl);
    ASSERT(ka == kb && memcmp(a, b, ka) == 0);
    if (ka != kb || memcmp(a, b, ka) != 0) fprintf(stderr, "  case %zu (%zu bytes)\n", t, n);
  }
  free(s);
  free(a);
  free(b);
}

static void test_json_numbers(void)
{
  char buf[40];
  json_num_fmt(buf, sizeof buf, 0.1);
  ASSERT(strcmp(buf, "0.1") == 0);
  json_num_fmt(buf, sizeof buf, 1.0 / 3);
  ASSERT(strcmp(buf, "0.3333333333333333") == 0);
  json_num_fmt(buf, sizeof buf, 18);
  ASSERT(strcmp(buf, "18") == 0);
  json_num_fmt(buf, sizeof buf, NAN_D);
  ASSERT(strcmp(buf, "null") == 0);
  json_num_fmt(buf, sizeof buf, -INF_D);
  ASSERT(strcmp(buf, "null") == 0);
  int bad = 0;
  for (int i = 0; i < 200000; i++) {
    uint64_t u = next();
    double x;
    memcpy(&x, &u, sizeof x);
    if (!isfinite(x)) continue;
    json_num_fmt(buf, sizeof buf, x);
    bad += strtod(buf, NULL) != x;
  }
  ASSERT(bad == 0);
}

static void test_parse_double(void)
{
  char buf[40];
  int bad = 0;
  for (int i = 0; i < 300000; i++) {
    uint64_t u = next();
    int nd = 1 + (int)(u % 17), point = (int)((u >> 8) % (unsigned)(nd + 1)), k = 0;
    if (u >> 16 & 1) buf[k++] = '-';
    for (int d = 0; d < nd; d++) {
      if (d == point && d > 0) buf[k++] = '.';
      buf[k++] = (char)('0' + (next() % 10));
    }
    buf[k] = '\0';
    double x = NAN_D, y = strtod(buf, NULL);
    bad += !parse_double(buf, &x) || memcmp(&x, &y, sizeof x) != 0;
  }
  ASSERT(bad == 0);
  double x;
  ASSERT(parse_double(" 12.5\r", &x) && x == 12.5);
  ASSERT(parse_double("1e3", &x) && x == 1000);
  ASSERT(parse_double("-0", &x) && x == 0 && signbit(x));
  ASSERT(!parse_double("nan", &x) && !parse_double("1.2.3", &x) && !parse_double("-", &x));
  ASSERT(!parse_double(".", &x) && !parse_double("", &x) && !parse_double("12a", &x));
  ASSERT(strcmp(not_number_why("1e999"), "is beyond the range of a double (+-1.8e308)") == 0);
  ASSERT(strcmp(not_number_why("nan"), "is not a number (NaN)") == 0);
  ASSERT(strcmp(not_number_why("12a"), "is not a number") == 0);
}

/* The distance behind the "did you mean" hints, and where fields start. */
static void test_hints(void)
{
  char longer[60];
  memset(longer, 'a', sizeof longer - 1);
  longer[sizeof longer - 1] = '\0';
  ASSERT(fclc_edit_distance("kitten", "sitting") == 3);
  ASSERT(fclc_edit_distance("gpa", "gap") == 1); /* a swap is one edit */
  ASSERT(fclc_edit_distance("", "abc") == 3 && fclc_edit_distance("abc", "") == 3);
  ASSERT(fclc_edit_distance("--vehicel", "--vehicle") == 1);
  ASSERT(fclc_edit_distance("same", "same") == 0);
  ASSERT(fclc_edit_distance(longer, "a") == 1000);
  ASSERT(csv_field_col("1,\"a,\"\"b\",zz,0", 14, ',', 2) == 11); /* quotes skipped */
  ASSERT(csv_field_col("a, b", 4, ',', 1) == 4); /* past the blank */
  ASSERT(csv_field_col("a,b", 3, ',', 2) == 0);  /* no third field */
  ASSERT(csv_field_col("a;b", 3, ';', 1) == 3);
}

int main(void)
{
  test_lines();
  test_json_numbers();
  test_parse_double();
  test_hints();
  printf("evsim_util_test: %d checks, %d failures\n", checks, failures);
  return failures != 0;
}

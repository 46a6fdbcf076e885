/* fileio.c: whole-file reading and all-or-nothing output sets (fileio.h).
 *
 * An output is classified once, when it is added: where it will land (a
 * symbolic link resolved to its file), whether it can be replaced at all,
 * and how (a temporary beside it, or in place for a special file).  Every
 * refusal therefore happens before anything is written, and commit is left
 * with flushes, closes and renames, in that order, so that a failure in any
 * of the first two lands nothing.
 */
#define _XOPEN_SOURCE 700 /* mkstemp, mkdtemp, realpath, fchmod, fdopen, lstat */
#include "fileio.h"

#include <dirent.h>
#include <errno.h>
#include <stdint.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

enum { OUT_STDOUT, OUT_FILE, OUT_IN_PLACE, OUT_DIR };

struct fclc_output {
  int kind;
  FILE *fp;        /* NULL for a directory */
  char *name;      /* as the user gave it, for messages */
  char *target;    /* where it lands: name, or the file its links lead to */
  char *tmp;       /* temporary file or directory beside target */
  mode_t mode;     /* the replaced file's permissions, or 0666 & ~umask */
  bool dir_exists; /* OUT_DIR: target is a directory already */
};

#if defined(__GNUC__)
static void say(fclc_outputs *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
#endif

static void say(fclc_outputs *o, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(o->msg, sizeof o->msg, fmt, ap);
  va_end(ap);
}

static char *dup_str(const char *s)
{
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  return d ? memcpy(d, s, n) : NULL;
}

/* name + suffix, from malloc */
static char *concat(const char *name, const char *suffix)
{
  size_t a = strlen(name), b = strlen(suffix);
  char *s = malloc(a + b + 1);
  if (s) {
    memcpy(s, name, a);
    memcpy(s + a, suffix, b + 1);
  }
  return s;
}

static mode_t current_umask(void)
{
  mode_t um = umask(0);
  umask(um);
  return um;
}

/* Removes the temporary directory dir and what we put in it. */
static void remove_tree(const char *dir)
{
  DIR *d = opendir(dir);
  if (d) {
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
      if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
      char *p = malloc(strlen(dir) + strlen(e->d_name) + 2);
      if (!p) continue;
      sprintf(p, "%s/%s", dir, e->d_name);
      struct stat st;
      if (lstat(p, &st) == 0 && S_ISDIR(st.st_mode))
        remove_tree(p);
      else
        unlink(p);
      free(p);
    }
    closedir(d);
  }
  rmdir(dir);
}

static void release(fclc_output *f, bool remove_tmp)
{
  if (f->fp && f->kind != OUT_STDOUT) fclose(f->fp);
  f->fp = NULL;
  if (f->tmp && remove_tmp) {
    if (f->kind == OUT_DIR)
      remove_tree(f->tmp);
    else
      unlink(f->tmp);
  }
  free(f->name);
  free(f->target);
  free(f->tmp);
  memset(f, 0, sizeof *f);
}

void fclc_output_discard(fclc_outputs *o)
{
  for (size_t i = 0; i < o->n; i++) release(&o->v[i], true);
  free(o->v);
  o->v = NULL;
  o->n = o->cap = 0;
}

/* A new slot at the end of the set, or NULL (out of memory). */
static fclc_output *slot(fclc_outputs *o, const char *name)
{
  if (o->n == o->cap) {
    size_t cap = o->cap ? 2 * o->cap : 4;
    fclc_output *v = realloc(o->v, cap * sizeof *v);
    if (!v) return NULL;
    o->v = v;
    o->cap = cap;
  }
  fclc_output *f = &o->v[o->n];
  memset(f, 0, sizeof *f);
  if (!(f->name = dup_str(name))) return NULL;
  o->n++;
  return f;
}

/* Where name lands, into f->target, with its status in *st (exists false
 * for a new name).  false after saying why. */
/* The regular files read so far (device, inode); duplicates are kept (a
 * batch reads thousands of trips and is checked once, at commit). */
typedef struct {
  dev_t dev;
  ino_t ino;
} file_id;
static file_id *inputs;
static size_t ninputs, inputs_cap;

void fclc_input_note(FILE *fp)
{
  struct stat st;
  if (!fp || fstat(fileno(fp), &st) != 0 || !S_ISREG(st.st_mode)) return;
  if (ninputs == inputs_cap) {
    size_t cap = inputs_cap ? 2 * inputs_cap : 16;
    file_id *v = realloc(inputs, cap * sizeof *v);
    if (!v) return; /* out of memory: the check is lost, not the read */
    inputs = v;
    inputs_cap = cap;
  }
  inputs[ninputs].dev = st.st_dev;
  inputs[ninputs++].ino = st.st_ino;
}

/* Is the existing file st one of the inputs? */
static bool is_input(const struct stat *st)
{
  for (size_t i = 0; i < ninputs; i++)
    if (inputs[i].dev == st->st_dev && inputs[i].ino == st->st_ino) return true;
  return false;
}

int fclc_is_input(const char *path)
{
  struct stat st;
  return path && stat(path, &st) == 0 && S_ISREG(st.st_mode) && is_input(&st);
}

static bool refuse_input(fclc_outputs *o, const fclc_output *f, const struct stat *st)
{
  if (!S_ISREG(st->st_mode) || !is_input(st)) return false;
  say(o, "cannot write '%s': it is an input of this command, and writing it would replace it "
      "(name another output)", f->name);
  return true;
}

static bool resolve(fclc_outputs *o, fclc_output *f, struct stat *st, bool *exists)
{
  *exists = false;
  if (lstat(f->name, st) != 0) {
    if (errno != ENOENT) {
      say(o, "cannot write '%s': %s", f->name, strerror(errno));
      return false;
    }
    if (!(f->target = dup_str(f->name))) {
      say(o, "out of memory");
      return false;
    }
    return true;
  }
  if (S_ISLNK(st->st_mode)) {
    char *real = realpath(f->name, NULL);
    if (!real) {
      if (errno == ENOENT)
        say(o, "cannot write '%s': it is a symbolic link to a file that does not exist", f->name);
      else
        say(o, "cannot write '%s': %s", f->name, strerror(errno));
      return false;
    }
    f->target = real;
    if (stat(real, st) != 0) {
      say(o, "cannot write '%s': %s", f->name, strerror(errno));
      return false;
    }
  } else if (!(f->target = dup_str(f->name))) {
    say(o, "out of memory");
    return false;
  }
  *exists = true;
  return true;
}

/* Refuses a file or directory we may not write (as cp does without -f);
 * a file no one may write is refused even where we could (as root). */
static bool writable(fclc_outputs *o, const fclc_output *f, const struct stat *st)
{
  if (access(f->target, W_OK) == 0 && (st->st_mode & 0222)) return true;
  if (errno == EROFS)
    say(o, "cannot write '%s': %s", f->name, strerror(errno));
  else
    say(o, "cannot write '%s': it is read-only (not replaced)", f->name);
  return false;
}

FILE *fclc_output_file(fclc_outputs *o, const char *path)
{
  o->msg[0] = '\0';
  fclc_output *f = slot(o, path ? path : "-");
  struct stat st;
  bool exists;
  if (!f) {
    say(o, "out of memory");
    goto fail;
  }
  if (!path || strcmp(path, "-") == 0) {
    f->kind = OUT_STDOUT;
    return f->fp = stdout;
  }
  if (!resolve(o, f, &st, &exists)) goto fail;
  if (exists && S_ISDIR(st.st_mode)) {
    say(o, "cannot write '%s': it is a directory", path);
    goto fail;
  }
  if (exists && !S_ISREG(st.st_mode)) {
    /* a device, FIFO or socket: written in place, never replaced */
    f->kind = OUT_IN_PLACE;
    if (!(f->fp = fopen(f->target, "w"))) {
      say(o, "cannot write '%s': %s", path, strerror(errno));
      goto fail;
    }
    return f->fp;
  }
  if (exists && !writable(o, f, &st)) goto fail;
  if (exists && refuse_input(o, f, &st)) goto fail;
  f->kind = OUT_FILE;
  f->mode = exists ? (st.st_mode & 07777) : (0666 & ~current_umask());
  if (!(f->tmp = concat(f->target, ".tmpXXXXXX"))) {
    say(o, "out of memory");
    goto fail;
  }
  int fd = mkstemp(f->tmp);
  if (fd < 0 && (errno == ENOENT || errno == ENOTDIR)) {
    say(o, "cannot write '%s': %s", path, strerror(errno));
    free(f->tmp);
    f->tmp = NULL;
    goto fail;
  }
  if (fd < 0) {
    say(o, "cannot write '%s': cannot create a temporary file beside it: %s", path,
        strerror(errno));
    free(f->tmp);
    f->tmp = NULL;
    goto fail;
  }
  if (fchmod(fd, f->mode) != 0 || !(f->fp = fdopen(fd, "w"))) {
    say(o, "cannot write '%s': %s", path, strerror(errno));
    close(fd);
    goto fail;
  }
  return f->fp;
fail:
  fclc_output_discard(o);
  return NULL;
}

const char *fclc_output_dir(fclc_outputs *o, const char *path)
{
  o->msg[0] = '\0';
  fclc_output *f = slot(o, path);
  struct stat st;
  bool exists;
  if (!f) {
    say(o, "out of memory");
    goto fail;
  }
  f->kind = OUT_DIR;
  if (!resolve(o, f, &st, &exists)) goto fail;
  if (exists && !S_ISDIR(st.st_mode)) {
    say(o, "cannot write the directory '%s': a file of that name exists", path);
    goto fail;
  }
  if (exists && !writable(o, f, &st)) goto fail;
  f->dir_exists = exists;
  f->mode = 0777 & ~current_umask(); /* mkdtemp makes it 0700 */
  if (!(f->tmp = concat(f->target, ".tmpXXXXXX"))) {
    say(o, "out of memory");
    goto fail;
  }
  if (!mkdtemp(f->tmp)) {
    if (errno == ENOENT || errno == ENOTDIR)
      say(o, "cannot create directory '%s': %s", path, strerror(errno));
    else
      say(o, "cannot create directory '%s': cannot create a temporary directory beside it: %s",
          path, strerror(errno));
    free(f->tmp);
    f->tmp = NULL;
    goto fail;
  }
  return f->tmp;
fail:
  fclc_output_discard(o);
  return NULL;
}

/* Moves every entry of the temporary directory f->tmp into f->target. */
static int merge_dir(fclc_outputs *o, fclc_output *f)
{
  DIR *d = opendir(f->tmp);
  if (!d) {
    say(o, "cannot write '%s': %s", f->name, strerror(errno));
    return -1;
  }
  struct dirent *e;
  int rc = 0;
  while (rc == 0 && (e = readdir(d)) != NULL) {
    if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
    size_t n = strlen(e->d_name) + 2;
    char *from = malloc(strlen(f->tmp) + n), *to = malloc(strlen(f->target) + n);
    if (!from || !to) {
      say(o, "out of memory");
      rc = -1;
    } else {
      sprintf(from, "%s/%s", f->tmp, e->d_name);
      sprintf(to, "%s/%s", f->target, e->d_name);
      if (rename(from, to) != 0) {
        say(o, "cannot write '%s': %s", to, strerror(errno));
        rc = -1;
      }
    }
    free(from);
    free(to);
  }
  closedir(d);
  return rc;
}

int fclc_output_commit(fclc_outputs *o)
{
  o->msg[0] = '\0';
  errno = 0;
  if (fflush(stdout) != 0 || ferror(stdout)) {
    if (errno)
      say(o, "error writing standard output: %s", strerror(errno));
    else
      say(o, "error writing standard output");
    goto fail;
  }
  for (size_t i = 0; i < o->n; i++) {
    fclc_output *f = &o->v[i];
    if (!f->fp || f->kind == OUT_STDOUT) continue;
    errno = 0;
    bool bad = fflush(f->fp) != 0 || ferror(f->fp);
    int e = errno;
    if (fclose(f->fp) != 0 && !bad) {
      bad = true;
      e = errno;
    }
    f->fp = NULL;
    if (bad) {
      if (e)
        say(o, "error writing '%s': %s", f->name, strerror(e));
      else
        say(o, "error writing '%s'", f->name);
      goto fail;
    }
  }
  for (size_t i = 0; i < o->n; i++) {
    /* an input read after the output was opened (run opens -o first) */
    struct stat st;
    if (o->v[i].kind == OUT_FILE && stat(o->v[i].target, &st) == 0 &&
        refuse_input(o, &o->v[i], &st))
      goto fail;
  }
  size_t landed = 0;
  for (size_t i = 0; i < o->n; i++) {
    fclc_output *f = &o->v[i];
    int rc = 0;
    if (f->kind == OUT_FILE) {
      if (rename(f->tmp, f->target) != 0) {
        say(o, "cannot write '%s': %s", f->name, strerror(errno));
        rc = -1;
      }
    } else if (f->kind == OUT_DIR) {
      chmod(f->tmp, f->mode);
      if (f->dir_exists || rename(f->tmp, f->target) != 0) rc = merge_dir(o, f);
      if (rc == 0) rmdir(f->tmp);
    } else {
      continue;
    }
    if (rc != 0) {
      if (landed) {
        size_t k = strlen(o->msg);
        snprintf(o->msg + k, sizeof o->msg - k, " (after %zu other output%s had landed)", landed,
                 landed == 1 ? "" : "s");
      }
      goto fail;
    }
    free(f->tmp);
    f->tmp = NULL; /* landed: nothing to remove */
    landed++;
  }
  for (size_t i = 0; i < o->n; i++) release(&o->v[i], false);
  free(o->v);
  o->v = NULL;
  o->n = o->cap = 0;
  return 0;
fail:
  fclc_output_discard(o);
  return -1;
}

char *fclc_read_file(const char *path, size_t *len, char *msg, size_t size)
{
  bool in = strcmp(path, "-") == 0;
  const char *shown = in ? "standard input" : path;
  FILE *f = in ? stdin : fopen(path, "rb");
  if (!f) {
    snprintf(msg, size, "cannot open '%s': %s", shown, strerror(errno));
    return NULL;
  }
  fclc_input_note(f); /* standard input too, when it is a file */
  size_t cap = 1 << 16, n = 0;
  char *buf = malloc(cap);
  const char *why = buf ? NULL : "out of memory";
  while (!why) {
    if (n + 1 >= cap) {
      char *nb = cap <= SIZE_MAX / 2 ? realloc(buf, cap * 2) : NULL;
      if (!nb) {
        why = "out of memory";
        break;
      }
      buf = nb;
      cap *= 2;
    }
    errno = 0;
    size_t got = fread(buf + n, 1, cap - n - 1, f);
    n += got;
    if (got == 0) {
      if (ferror(f)) why = strerror(errno ? errno : EIO);
      break;
    }
  }
  if (!in) fclose(f);
  if (why) {
    free(buf);
    snprintf(msg, size, "cannot read '%s': %s", shown, why);
    return NULL;
  }
  buf[n] = '\0';
  *len = n;
  return buf;
}

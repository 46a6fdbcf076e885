/* fileio.h: reading a whole file, and the output files of one command, which
 * land together or not at all.  Part of libfclc.a; fclc and evsim both use
 * it, so that every command that writes a file behaves the same way.
 *
 * An output set (fclc_outputs) collects a command's outputs; nothing it
 * writes is visible under its final name until fclc_output_commit:
 *   - "-" (or NULL) is standard output, written directly;
 *   - a new or regular file is written to a temporary beside it (mkstemp,
 *     PATH.tmpXXXXXX) that is renamed over it on commit; a replaced file
 *     keeps its permission bits, a new one gets 0666 less the umask;
 *   - a symbolic link is followed: the file it leads to is replaced and the
 *     link stays (a link to nothing is refused);
 *   - a device, FIFO or other special file (/dev/null, /dev/stdout) is
 *     written in place and never replaced (so it cannot be taken back);
 *   - a directory (where a file is wanted), a read-only file (no write
 *     permission for us, or none for anyone, as cp without -f) and a file
 *     in a directory we cannot write are refused when opened.
 * A directory output (fclc_output_dir) is a fresh temporary directory beside
 * PATH to write into; on commit it becomes PATH, or, when PATH is already a
 * directory, its files are moved into PATH one by one.
 * Commit first flushes standard output and checks it, then flushes and
 * closes every file, and renames only when all of that succeeded; on any
 * error every temporary is removed.  Only a rename failing after an earlier
 * one of the same set succeeded (which needs the directory to change under
 * us) can leave part of a set in place; the message says so.
 *
 * Every function that can fail leaves a whole sentence in msg, such as
 * "cannot write 'D.c': it is a directory", for the caller to print with its
 * program's prefix.
 */
#ifndef FCLC_FILEIO_H
#define FCLC_FILEIO_H

#include <stddef.h>
#include <stdio.h>

enum { FCLC_IO_MSG = 640 };

typedef struct fclc_output fclc_output; /* one output (fileio.c) */

typedef struct {
  fclc_output *v;
  size_t n, cap;
  char msg[FCLC_IO_MSG]; /* why the last call failed */
} fclc_outputs;          /* zero-initialise: fclc_outputs o = {0}; */

/* Adds the file path to the set and returns where to write it, or NULL
 * after discarding the whole set (the reason in o->msg). */
FILE *fclc_output_file(fclc_outputs *o, const char *path);
/* Adds the directory path and returns the temporary directory to fill, or
 * NULL after discarding the whole set.  The name stays valid until commit
 * or discard. */
const char *fclc_output_dir(fclc_outputs *o, const char *path);
/* Lands every output of the set; returns 0, or -1 with nothing landed
 * (except special files, written in place) and the reason in o->msg.
 * Either way the set is empty afterwards. */
int fclc_output_commit(fclc_outputs *o);
/* Closes and removes every temporary of the set; lands nothing. */
void fclc_output_discard(fclc_outputs *o);

/* Inputs: the regular files a process reads are noted (fclc_read_file
 * notes its own; a reader that opens a file itself calls fclc_input_note),
 * and an output that is one of them (the same file, by any name or link)
 * is refused when it is added and again at commit, before anything lands:
 * `evsim run log.csv -o log.csv` must not replace the log with its
 * simulation, nor `fclc compile m.fcl -o m.fcl` the model with C. */
void fclc_input_note(FILE *fp);
/* Is path (links followed) an input noted so far?  For an output written
 * outside an output set (evsim batch appends to its -o). */
int fclc_is_input(const char *path);

/* The whole of path ("-" is standard input), NUL-terminated (the NUL not
 * counted in *len), in memory from malloc for the caller to free; NULL on
 * error with the reason in msg[size] ("cannot open 'x': No such file or
 * directory"). */
char *fclc_read_file(const char *path, size_t *len, char *msg, size_t size);

#endif

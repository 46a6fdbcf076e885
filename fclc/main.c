/* main.c: the fclc driver, and `fclc check`.
 *
 * Dispatches `fclc COMMAND ...` through a table (COMMANDS below); each
 * command parses its own options and answers --help.
 */
#include <stdio.h>
#include <string.h>

#include "fclc.h"

#define COMMANDS(X)                                                              \
  X("check", fclc_cmd_check, "check MODEL.fcl...   report diagnostics; exit 0 when there is no error") \
  X("info", fclc_cmd_info, "info MODEL.fcl       variables, terms, rule blocks and rule coverage")   \
  X("eval", fclc_cmd_eval, "eval MODEL.fcl [INPUTS.fld]  evaluate rows of inputs (FLD) to outputs")  \
  X("compile", fclc_cmd_compile, "compile MODEL.fcl ...  generate C (see fclc compile --help)")  \
  X("plot", cmd_plot, "plot MODEL.fcl --x VAR [--y VAR] -o F.svg  control surface, curves, terms") \
  X("diff", cmd_diff, "diff A.fcl B.fcl     structural and behavioural changes; exit 0 same, 1 different") \
  X("simplify", cmd_simplify, "simplify MODEL.fcl -o OUT.fcl  an equivalent model with fewer rules")

static const struct {
  const char *name;
  int (*run)(int, char **);
  const char *help;
} commands[] = {
#define X(n, f, h) {n, f, h},
    COMMANDS(X)
#undef X
};

static void usage(FILE *f) {
  fprintf(f, "usage: fclc COMMAND [--block NAME] [--dialect D] MODEL.fcl ...\n\ncommands:\n");
  for (size_t i = 0; i < sizeof commands / sizeof *commands; i++) fprintf(f, "  fclc %s\n", commands[i].help);
  fprintf(f,
          "\n--block NAME picks a FUNCTION_BLOCK when a file has several.\n"
          "--dialect iec|jfuzzylogic|fuzzylite reads FCL as that tool does where they\n"
          "differ (default iec, IEC 61131-7).\n"
          "fclc COMMAND --help tells more; fclc --version prints the version.\n");
}

/* check [--block NAME] [-q] FILE...: all FUNCTION_BLOCKs unless --block. */
int fclc_cmd_check(int argc, char **argv) {
  const char *block = NULL;
  bool quiet = false;
  int nfiles = 0, bad = 0;
  for (int i = 1; i < argc; i++) {
    int r = fclc_opt_model(argc, argv, &i, &block);
    if (r < 0) return 2;
    if (r) continue;
    if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
      printf("usage: fclc check [--block NAME] [--dialect iec|jfuzzylogic|fuzzylite] [-q] MODEL.fcl...\n"
             "Parses and checks each model and prints its errors, warnings and notes on\n"
             "stderr, in GNU format (file:line:col: error: ...); nothing goes to stdout.\n"
             "  --block NAME  check only the FUNCTION_BLOCK NAME of each file (default:\n"
             "                every one; a file without it is an error)\n"
             "  --dialect D   iec (default), jfuzzylogic or fuzzylite: read the files as\n"
             "                that tool does where they differ\n"
             "  -q            print errors only, no warnings or notes\n"
             "  -h, --help    print this help\n"
             "MODEL - reads standard input.  Exit status 0 when no file has an error, 1\n"
             "when one has, 2 for a bad command line.\n");
      return 0;
    }
    if (strcmp(argv[i], "-q") == 0) {
      quiet = true;
      continue;
    }
    if (argv[i][0] == '-' && argv[i][1]) {
      fprintf(stderr, "fclc: error: unknown option '%s' for check%s\n", argv[i],
              fclc_did_you_mean("[--block NAME] [--dialect D] [-q]", argv[i]));
      return 2;
    }
    nfiles++;
  }
  if (nfiles == 0) {
    fprintf(stderr, "usage: fclc check [--block NAME] [-q] MODEL.fcl...\n");
    return 2;
  }
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--block") == 0 || strcmp(argv[i], "--dialect") == 0) {
      i++;
      continue;
    }
    if ((argv[i][0] == '-' && argv[i][1]) || strncmp(argv[i], "--block=", 8) == 0) continue;
    fclc_configure(&(fclc_options){.show = quiet ? FCLC_SHOW_ERRORS : FCLC_SHOW_ALL,
                                    .dialect = fclc_dialect()});
    if (block) {
      if (!fclc_load(argv[i], block)) bad++;
    } else {
      const fz_model *const *ms;
      if (fclc_load_all(argv[i], &ms) < 0) bad++;
    }
    fclc_release();
  }
  return bad ? 1 : 0;
}

int main(int argc, char **argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "help") == 0) {
    usage(stdout);
    return 0;
  }
  if (strcmp(argv[1], "--version") == 0) {
    printf("fclc %s\n", fclc_version());
    return 0;
  }
  for (size_t i = 0; i < sizeof commands / sizeof *commands; i++)
    if (strcmp(argv[1], commands[i].name) == 0) return commands[i].run(argc - 1, argv + 1);
  fclc_hint h = {argv[1], NULL, 0};
  for (size_t i = 0; i < sizeof commands / sizeof *commands; i++) fclc_hint_try(&h, commands[i].name);
  if (h.best) {
    fprintf(stderr, "fclc: error: unknown command '%s'; did you mean '%s'? (fclc --help lists "
            "them)\n", argv[1], h.best);
    return 2;
  }
  fprintf(stderr, "fclc: error: unknown command '%s'\n", argv[1]);
  usage(stderr);
  return 2;
}

/* host.c: the platform of run.c on the build machine (stdout, exit). */
#include <stdio.h>
#include <stdlib.h>

#include "fw.h"

void fw_write(const char *s)
{
  fputs(s, stdout);
}

void fw_exit(int code)
{
  exit(code);
}

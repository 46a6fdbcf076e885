/* fw.h: what the FLmRB vector runner (run.c) needs from its platform:
 * startup.c on the Cortex-M targets, host.c on the build machine. */
#ifndef FW_H
#define FW_H
void fw_write(const char *s);
void fw_exit(int code);
#endif

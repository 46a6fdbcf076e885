/* startup.c: just enough of a Cortex-M runtime to run the FLmRB vectors
 * under QEMU: the vector table, a reset handler that sets up .data and
 * .bss and turns the FPU on where there is one, and ARM semihosting
 * (`bkpt 0xab`) for writing text and exiting. */
#include <stdint.h>

#include "fw.h"

extern uint32_t _etext, _sdata, _edata, _sbss, _ebss, _estack;
int main(void);
void fw_reset(void);

static void fw_hang(void)
{
  for (;;)
    ;
}

__attribute__((section(".vectors"), used)) static const void *const vectors[16] = {
  &_estack, (const void *)fw_reset, (const void *)fw_hang, (const void *)fw_hang,
};

static int semihost(int op, const void *arg)
{
  register int r0 __asm__("r0") = op;
  register const void *r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void fw_write(const char *s)
{
  semihost(0x04, s); /* SYS_WRITE0 */
}

void fw_exit(int code)
{
  /* SYS_EXIT: on 32-bit ARM r1 is the reason itself; QEMU exits 0 for
   * ADP_Stopped_ApplicationExit and 1 for anything else */
  semihost(0x18, (const void *)(uintptr_t)(code == 0 ? 0x20026u : 0x20023u));
  fw_hang();
}

void fw_reset(void)
{
  const uint32_t *src = &_etext;
  for (uint32_t *d = &_sdata; d < &_edata;)
    *d++ = *src++;
  for (uint32_t *d = &_sbss; d < &_ebss;)
    *d++ = 0;
#if defined(__ARM_FP)
  /* CPACR: full access to CP10 and CP11 */
  *(volatile uint32_t *)0xE000ED88 |= 0xFu << 20;
  __asm__ volatile("dsb\n\tisb");
#endif
  fw_exit(main());
}

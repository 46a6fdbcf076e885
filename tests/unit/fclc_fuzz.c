/* fclc_fuzz.c: libFuzzer target for the front end (make fuzz).
 *
 * Every input is parsed and checked as an FCL file, diagnostics off, with
 * everything it allocated freed again; ASan and UBSan watch.  A crash found
 * here becomes a file in tests/fclc/fuzz-regress/, which fclc_fuzz_regress.sh
 * runs through `fclc check` in make check.
 */
#include <stddef.h>
#include <stdint.h>

#include "libfclc.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fclc_check_buffer("fuzz.fcl", (const char *)data, size, true);
  return 0;
}

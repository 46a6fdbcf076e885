# fclc: FCL fuzzy systems compiled to C, and evsim, the EV model they plug into.
# One flat GNU Makefile.  Every program and test has an explicit file list.
# Sections are owned by the part of the tree they build; keep them apart.

CC      ?= cc
CFLAGS  ?= -O2 -g
WARN     = -std=c11 -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes \
           -Wmissing-prototypes -Wwrite-strings -Wdouble-promotion
ifeq ($(CI),true)
WARN    += -Werror
endif
ifeq ($(SAN),1)
CFLAGS  += -fsanitize=address,undefined -fno-omit-frame-pointer
LDFLAGS += -fsanitize=address,undefined
endif
CPPFLAGS += -Iruntime -Ifclc -Ibuild/gen
ALL_CFLAGS = $(WARN) $(CFLAGS) $(CPPFLAGS)
B = build
# Test programs `make check` builds; each section adds its own.
TEST_BINS =

.PHONY: all check bench demo fuzz firmware clean
all: $(B)/fclc $(B)/evsim

$(B)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -MMD -MP -c $< -o $@

# ---------------------------------------------------------------- runtime
# Freestanding C, no heap, no stdio: fuzzy evaluators and the EV model.
RUNTIME_FZ_SRC = runtime/fz_eval.c
RUNTIME_EV_SRC = runtime/ev.c
RUNTIME_FZ_OBJ = $(RUNTIME_FZ_SRC:%.c=$(B)/obj/%.o)
RUNTIME_EV_OBJ = $(RUNTIME_EV_SRC:%.c=$(B)/obj/%.o)

# ---------------------------------------------------------------- fclc
# lexer.l -> parser.y -> ast -> sema -> flat model (runtime/fz_model.h) -> back ends
FCLC_SRC = fclc/main.c fclc/arena.c fclc/diag.c fclc/ast.c fclc/sema.c fclc/info.c fclc/coverage.c
# `fclc eval` (fld.c, eval.c) joins when its files exist; main.c has weak
# fallbacks for cmd_eval and cmd_compile, so the front end links without them.
FCLC_SRC += $(wildcard fclc/fld.c fclc/eval.c)
FCLC_SRC += fclc/compile.c fclc/emit_util.c fclc/emit_plan.c fclc/emit_table.c fclc/emit_unrolled.c fclc/emit_fcl.c fclc/emit_fuzzylite.c fclc/emit_fis.c
FCLC_GEN = $(B)/gen/parser.c $(B)/gen/lexer.c
FCLC_OBJ = $(FCLC_SRC:%.c=$(B)/obj/%.o) $(B)/obj/gen/parser.o $(B)/obj/gen/lexer.o

# One run makes both files: the header follows the source, so that a
# parallel make does not run bison (or flex) twice at once.
$(B)/gen/parser.c: fclc/parser.y
	@mkdir -p $(B)/gen
	bison -Wall -Werror --defines=$(B)/gen/parser.h -o $(B)/gen/parser.c $<
$(B)/gen/parser.h: $(B)/gen/parser.c ;
$(B)/gen/lexer.c: fclc/lexer.l $(B)/gen/parser.h
	@mkdir -p $(B)/gen
	flex --header-file=$(B)/gen/lexer.h -o $(B)/gen/lexer.c $<
$(B)/gen/lexer.h: $(B)/gen/lexer.c ;
# Generated scanners and parsers do not meet our warning list.
$(B)/obj/gen/%.o: $(B)/gen/%.c
	@mkdir -p $(dir $@)
	$(CC) -std=c11 $(CFLAGS) $(CPPFLAGS) -Wno-unused-function -MMD -MP -c $< -o $@
$(FCLC_SRC:%.c=$(B)/obj/%.o): $(B)/gen/parser.h $(B)/gen/lexer.h

$(B)/fclc: $(FCLC_OBJ) $(RUNTIME_FZ_OBJ)
	$(CC) $(LDFLAGS) -o $@ $^ -lm

# The front end without the commands: fclc_load and fclc_check_buffer, for
# unit tests and the fuzz target.
FCLC_FE_SRC = fclc/arena.c fclc/diag.c fclc/ast.c fclc/sema.c fclc/info.c fclc/coverage.c
FCLC_FE_OBJ = $(FCLC_FE_SRC:%.c=$(B)/obj/%.o) $(B)/obj/gen/parser.o $(B)/obj/gen/lexer.o

# make bench: the front end's time on the 770-rule FLmRB, from memory.
$(B)/fclc_bench: $(B)/obj/tests/unit/fclc_bench.o $(FCLC_FE_OBJ) $(RUNTIME_FZ_OBJ)
	$(CC) $(LDFLAGS) -o $@ $^ -lm
$(B)/obj/tests/unit/fclc_bench.o: $(B)/gen/parser.h
.PHONY: bench-fclc
bench: bench-fclc
bench-fclc: $(B)/fclc_bench
	$(B)/fclc_bench models/flmrb.fcl 200

# make fuzz: libFuzzer with ASan and UBSan on three targets in turn, each
# for FUZZ_SECONDS (tests/unit/fclc_fuzz.c): parse (parser and sema), eval
# (fz_eval's output contract on every model) and emit (every back end; the
# FCL printers read back and compared).  Seeded from tests/fclc and
# ../shared's FCL corpus; each grows build/fuzz/corpus-TARGET, and a crash
# lands in build/fuzz/TARGET-crash-* (keep each as a test in
# tests/fclc/fuzz-regress/).  make fuzz-cc then compiles the table and
# unrolled C of every input in corpus-emit (cc -fsyntax-only).  Needs clang.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?= parse eval emit
FUZZ_CC ?= clang
FUZZ_FLAGS = -std=c11 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
             $(CPPFLAGS)
FCLC_EMIT_SRC = fclc/emit_util.c fclc/emit_plan.c fclc/emit_table.c fclc/emit_unrolled.c \
                fclc/emit_fcl.c fclc/emit_fuzzylite.c fclc/emit_fis.c
FUZZ_SRC = tests/unit/fclc_fuzz.c $(FCLC_FE_SRC) $(FCLC_EMIT_SRC) $(RUNTIME_FZ_SRC) $(FCLC_GEN)
FUZZ_N_parse = 1
FUZZ_N_eval = 2
FUZZ_N_emit = 3
# emit keeps going after a finding (its seeds hold known ones in the back
# ends, tests/fclc/fuzz-regress/known.txt): each lands in emit-crash-*
FUZZ_ARGS_emit = -fork=1 -ignore_crashes=1
$(B)/fuzz/fclc_fuzz_parse $(B)/fuzz/fclc_fuzz_eval $(B)/fuzz/fclc_fuzz_emit: $(B)/fuzz/fclc_fuzz_%: $(FUZZ_SRC)
	@mkdir -p $(B)/fuzz
	$(FUZZ_CC) $(FUZZ_FLAGS) -DFCLC_FUZZ=$(FUZZ_N_$*) -Wno-unused-function -o $@ $(filter %.c,$^) -lm
.PHONY: fuzz-fclc fuzz-cc
fuzz: fuzz-fclc
fuzz-fclc: $(FUZZ_TARGETS:%=$(B)/fuzz/fclc_fuzz_%) $(B)/fclc_fuzz_replay
	@rm -rf $(B)/fuzz/seeds && mkdir -p $(B)/fuzz/seeds
	@for f in tests/fclc/*/*.fcl tests/eval/*.fcl models/*.fcl $$(find ../shared/fcl-corpus -name '*.fcl' 2>/dev/null); do \
	    cp "$$f" $(B)/fuzz/seeds/$$(echo "$$f" | tr '/' '_'); done
	@st=0; for t in $(FUZZ_TARGETS); do mkdir -p $(B)/fuzz/corpus-$$t; \
	  echo "fuzz $$t: $(FUZZ_SECONDS) s"; \
	  (cd $(B)/fuzz && ./fclc_fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -max_len=8192 -timeout=10 \
	    -artifact_prefix=$$t- -print_final_stats=1 -dict=../../tests/fclc/fuzz.dict $(FUZZ_ARGS) \
	    $$(case $$t in emit) echo "$(FUZZ_ARGS_emit)";; esac) corpus-$$t seeds) || st=1; done; \
	for f in $$(ls $(B)/fuzz/*-crash-* $(B)/fuzz/*-timeout-* $(B)/fuzz/*-oom-* 2>/dev/null); do st=1; \
	  echo "finding $$f: $$($(B)/fclc_fuzz_replay $$f 2>&1 | grep -m1 ' error: \|fclc_fuzz:\|ERROR\|runtime error')"; \
	done; exit $$st
fuzz-cc: $(B)/fclc
	sh tests/fclc/fuzz_cc.sh $(B)/fuzz/corpus-emit

# The targets without libFuzzer: every file through all three (make check
# replays tests/fclc/fuzz-regress/ with it, tests/fclc_fuzz_regress.sh).
TEST_BINS += $(B)/fclc_fuzz_replay
$(B)/fclc_fuzz_replay: $(B)/obj/tests/unit/fclc_fuzz.o $(B)/libfclc.a
	$(CC) $(LDFLAGS) -o $@ $^ -lm
$(B)/obj/tests/unit/fclc_fuzz.o: $(B)/gen/parser.h

# ---------------------------------------------------------------- backends
# fclc compile's back ends (fclc/compile.c, fclc/emit_*.c, runtime/fz_table.c).
# Their tests (tests/be_*.sh) compile generated C per model and link it with
# the front end (this archive: fclc without main.o) to compare with fz_eval.
BE_LIB = $(B)/libfclc.a
$(BE_LIB): $(filter-out $(B)/obj/fclc/main.o,$(FCLC_OBJ)) $(RUNTIME_FZ_OBJ)
	rm -f $@
	ar rcs $@ $^
TEST_BINS += $(BE_LIB) $(B)/be_same
$(B)/be_same: $(B)/obj/tests/unit/be_same.o $(BE_LIB)
	$(CC) $(LDFLAGS) -o $@ $^ -lm

# ---------------------------------------------------------------- bench
# `make bench` runs bench-backends: FLmRB compiled by the table and unrolled
# back ends against fz_eval and Debian's fuzzylite (tests/be/bench.sh).
.PHONY: bench-backends
bench: bench-backends
bench-backends: $(B)/fclc $(BE_LIB)
	sh tests/be/bench.sh

# ---------------------------------------------------------------- firmware
# `make firmware`: FLmRB compiled for Cortex-M4F and Cortex-M0 with
# arm-none-eabi-gcc -Os, flash and RAM per variant and back end, and a run
# under qemu-system-arm compared bit for bit with the host
# (examples/firmware/build.sh; tests/be_firmware.sh runs it in make check).
firmware: $(B)/fclc
	sh examples/firmware/build.sh

# ---------------------------------------------------------------- evsim
EVSIM_SRC = evsim/main.c evsim/util.c evsim/trip.c evsim/signal.c evsim/vehicle_ini.c \
            evsim/sim.c evsim/beta.c evsim/report.c evsim/fit.c
EVSIM_SRC += evsim/gap.c evsim/gap_stats.c evsim/effects.c evsim/synth.c evsim/gap_report.c
EVSIM_OBJ = $(EVSIM_SRC:%.c=$(B)/obj/%.o)
EVSIM_LIBS = -linih -lcsv -llapacke -llapack -lm

# fclc's front end goes into evsim (for --fis F.fcl) as ONE object that
# exports only the loader (fclc_load, fclc_release): its internal names
# (diag_error, arena_*, ...) are made local, so they cannot clash with
# evsim's own.  OBJCOPY comes with binutils, as ld does.
OBJCOPY ?= objcopy
EVSIM_FCLC_OBJ = $(B)/obj/fclc/arena.o $(B)/obj/fclc/diag.o $(B)/obj/fclc/ast.o \
                 $(B)/obj/fclc/sema.o $(B)/obj/fclc/info.o $(B)/obj/fclc/coverage.o \
                 $(B)/obj/gen/parser.o $(B)/obj/gen/lexer.o
$(B)/obj/evsim/fclc_loader.o: $(EVSIM_FCLC_OBJ)
	$(CC) $(LDFLAGS) -r -nostdlib -o $@.tmp $^
	$(OBJCOPY) --keep-global-symbol=fclc_load --keep-global-symbol=fclc_release $@.tmp $@
	rm -f $@.tmp
# The FLmRB of --regen fuzzy: `fclc compile` (table back end) writes
# build/gen/flmrb.c, which runs on runtime/fz_table.c, and evsim links it
# (EVSIM_COMPILED_FLMRB).  `--fis models/flmrb.fcl` reads the same file at run
# time instead; tests/evsim_fuzzy_paths.sh checks the two agree exactly.
EVSIM_FLMRB_OBJ = $(B)/obj/gen/flmrb.o \
                  $(filter-out $(RUNTIME_FZ_OBJ),$(B)/obj/runtime/fz_table.o)
$(B)/gen/flmrb.c: models/flmrb.fcl $(B)/fclc
	@mkdir -p $(B)/gen
	$(B)/fclc compile models/flmrb.fcl -o $@
$(B)/gen/flmrb.h: $(B)/gen/flmrb.c
$(B)/obj/evsim/beta.o: $(B)/gen/flmrb.h
$(B)/obj/evsim/beta.o: CPPFLAGS += -DEVSIM_COMPILED_FLMRB \
                                   -DEVSIM_FLMRB_FCL='"$(CURDIR)/models/flmrb.fcl"'

$(B)/evsim: $(EVSIM_OBJ) $(B)/obj/evsim/fclc_loader.o $(EVSIM_FLMRB_OBJ) $(RUNTIME_EV_OBJ) \
            $(RUNTIME_FZ_OBJ)
	$(CC) $(LDFLAGS) -o $@ $^ $(EVSIM_LIBS)

# The README's quick start: the demo trip under full and fuzzy regeneration,
# side by side in the layout of the paper's Tables 3-6.
demo: $(B)/evsim
	$(B)/evsim compare --vehicle models/leaf2011.ini examples/trips/demo.csv

# Steps/s of `evsim run` on a 112 km, 10 Hz trip (the demo route six times):
# the simulation loop alone, per strategy, then whole runs with hyperfine;
# then, with ../shared, simulated vs measured energy and current on the TUM
# i3 summer trips (examples/trips/tum_i3_summary.sh).
.PHONY: bench-evsim
bench: bench-evsim
$(B)/bench/trip112km_10hz.csv: examples/trips/gen_demo.sh
	@mkdir -p $(dir $@)
	sh $< 10 6 > $@.tmp && mv $@.tmp $@
bench-evsim: $(B)/evsim $(B)/bench/trip112km_10hz.csv
	@for r in full none fuzzy; do \
	  $(B)/evsim run --vehicle models/leaf2011.ini --regen $$r --profile \
	    $(B)/bench/trip112km_10hz.csv 2>&1 >/dev/null | sed "s/^evsim: profile:/bench-evsim $$r:/"; \
	done
	@if command -v hyperfine >/dev/null; then \
	  hyperfine -N -w 2 -r 10 "$(B)/evsim run --vehicle models/leaf2011.ini $(B)/bench/trip112km_10hz.csv"; fi
	@sh examples/trips/tum_i3_summary.sh || [ $$? -eq 77 ]

# ---------------------------------------------------------------- tests
# Each tests/*.sh is one test: exit 0 pass, 77 skip, anything else fail.
# C unit tests are built here and run by their .sh wrappers.

# EV model (runtime/ev.c): unit tests, and the ev_step speed bench.  Each
# part hangs its bench on `bench` as a prerequisite (bench-ev here), so the
# sections never fight over one recipe.
EV_FIXTURE_OBJ = $(B)/obj/tests/unit/ev_fixture.o
TEST_BINS += $(B)/ev_test
$(B)/ev_test: $(B)/obj/tests/unit/ev_test.o $(EV_FIXTURE_OBJ) $(RUNTIME_EV_OBJ)
	$(CC) $(LDFLAGS) -o $@ $^ -lm
$(B)/ev_bench: $(B)/obj/tests/unit/ev_bench.o $(EV_FIXTURE_OBJ) $(RUNTIME_EV_OBJ)
	$(CC) $(LDFLAGS) -o $@ $^ -lm
.PHONY: bench-ev
bench: bench-ev
bench-ev: $(B)/ev_bench
	$(B)/ev_bench

# Exact evaluator (runtime/fz_eval.c): unit tests against hand-computed
# centroids, and `fclc eval` conformance (tests/fz_*.sh, tests/eval_*.sh).
TEST_BINS += $(B)/fz_eval_test
$(B)/fz_eval_test: $(B)/obj/tests/unit/fz_eval_test.o $(RUNTIME_FZ_OBJ)
	$(CC) $(LDFLAGS) -o $@ $^ -lm

# fclc front end: jFuzzyLogic's membership tables (tests/fclc_jfl.sh).
TEST_BINS += $(B)/fclc_jfl_test
$(B)/fclc_jfl_test: $(B)/obj/tests/unit/fclc_jfl_test.o $(FCLC_FE_OBJ) $(RUNTIME_FZ_OBJ)
	$(CC) $(LDFLAGS) -o $@ $^ -lm
$(B)/obj/tests/unit/fclc_jfl_test.o: $(B)/gen/parser.h

# evsim: the differentiator and grade against analytic profiles
# (tests/evsim_signal.sh runs it).
TEST_BINS += $(B)/evsim_signal_test
$(B)/obj/tests/unit/evsim_signal_test.o: CPPFLAGS += -Ievsim
$(B)/evsim_signal_test: $(B)/obj/tests/unit/evsim_signal_test.o $(B)/obj/evsim/signal.o \
                        $(B)/obj/evsim/util.o $(B)/obj/evsim/trip.o
	$(CC) $(LDFLAGS) -o $@ $^ -lcsv -lm

# evsim gap: statistics and the effect kernel against ev_step
# (tests/gap_unit.sh); bench-gap times gap on ten 1-hour trips.
TEST_BINS += $(B)/gap_test
$(B)/obj/tests/unit/gap_test.o: CPPFLAGS += -Ievsim
$(B)/gap_test: $(B)/obj/tests/unit/gap_test.o $(B)/obj/evsim/gap_stats.o $(B)/obj/evsim/effects.o \
               $(B)/obj/evsim/util.o $(B)/obj/evsim/vehicle_ini.o $(RUNTIME_EV_OBJ)
	$(CC) $(LDFLAGS) -o $@ $^ -linih -lcsv -lm
.PHONY: bench-gap
bench: bench-gap
bench-gap: $(B)/evsim
	sh tests/gap/bench.sh

check: all $(TEST_BINS)
	@tests/run.sh

clean:
	rm -rf $(B)

-include $(shell find $(B)/obj -name '*.d' 2>/dev/null)

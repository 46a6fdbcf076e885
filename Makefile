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
# evsim's compiled model and where it is built (see the evsim section)
FLMRB ?= models/flmrb.fcl
FIS_DIR ?= $(B)/fis
EVSIM_BIN ?= $(B)/evsim
# Test programs `make check` builds; each section adds its own.
TEST_BINS =

.PHONY: all check bench demo fuzz firmware clean
all: $(B)/fclc $(EVSIM_BIN)

# Objects remember the flags they were built with: when CC, CFLAGS or SAN
# change, build/flags changes and everything is rebuilt (so `make check
# SAN=1` after a plain build tests instrumented code, and back).  -Werror
# (CI=true) is left out: it changes no object, and CI builds from clean.
FLAGS_NOW := $(CC) $(filter-out -Werror,$(ALL_CFLAGS)) $(LDFLAGS)
$(shell mkdir -p $(B) && { [ "$$(cat $(B)/flags 2>/dev/null)" = '$(FLAGS_NOW)' ] || \
        echo '$(FLAGS_NOW)' > $(B)/flags; })

$(B)/obj/%.o: %.c $(B)/flags
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -MMD -MP -c $< -o $@

# ---------------------------------------------------------------- runtime
# Freestanding C, no heap, no stdio: fuzzy evaluators and the EV model.
RUNTIME_FZ_SRC = runtime/fz_eval.c runtime/fz_eval_f.c
RUNTIME_EV_SRC = runtime/ev.c runtime/ev_trip.c
RUNTIME_FZ_OBJ = $(RUNTIME_FZ_SRC:%.c=$(B)/obj/%.o)
RUNTIME_EV_OBJ = $(RUNTIME_EV_SRC:%.c=$(B)/obj/%.o)

# ---------------------------------------------------------------- fclc
# lexer.l -> parser.y -> ast -> sema -> flat model (runtime/fz_model.h) -> back ends
# The front end is a library, build/libfclc.a (public header fclc/libfclc.h,
# every global symbol fclc_ or fz_; tests/lib_symbols.sh checks): load.c runs
# the stages, fileio.c holds the file reader and the output files, and the
# archive carries runtime/fz_eval.c, which evaluates what it loads.
# coverage.c and cover.c are in it for sema.c's coverage warnings.
# The fclc program is the commands over it.
FCLC_LIB = $(B)/libfclc.a
FCLC_LIB_SRC = fclc/load.c fclc/arena.c fclc/diag.c fclc/ast.c fclc/sema.c fclc/coverage.c fclc/cover.c fclc/fileio.c \
               fclc/hint.c
FCLC_GEN = $(B)/gen/parser.c $(B)/gen/lexer.c
FCLC_LIB_OBJ = $(FCLC_LIB_SRC:%.c=$(B)/obj/%.o) $(B)/obj/gen/parser.o $(B)/obj/gen/lexer.o \
               $(RUNTIME_FZ_OBJ)
FCLC_SRC = fclc/main.c fclc/info.c fclc/fld.c fclc/eval.c
# the model tools: plot, diff, simplify (grid.c is what they share)
FCLC_SRC += fclc/grid.c fclc/plot.c fclc/diff.c fclc/simplify.c
FCLC_SRC += fclc/compile.c fclc/emit_util.c fclc/emit_plan.c fclc/emit_table.c fclc/emit_unrolled.c fclc/emit_fcl.c fclc/emit_fuzzylite.c fclc/emit_fis.c
FCLC_OBJ = $(FCLC_SRC:%.c=$(B)/obj/%.o)

$(FCLC_LIB): $(FCLC_LIB_OBJ)
	rm -f $@
	ar rcs $@ $^

# One run makes both files: the header follows the source, so that a
# parallel make does not run bison (or flex) twice at once.
$(B)/gen/parser.c: fclc/parser.y
	@mkdir -p $(B)/gen
	bison -Wall -Werror -p fclc_yy --defines=$(B)/gen/parser.h -o $(B)/gen/parser.c $<
$(B)/gen/parser.h: $(B)/gen/parser.c ;
$(B)/gen/lexer.c: fclc/lexer.l $(B)/gen/parser.h
	@mkdir -p $(B)/gen
	flex -P fclc_yy --header-file=$(B)/gen/lexer.h -o $(B)/gen/lexer.c $<
$(B)/gen/lexer.h: $(B)/gen/lexer.c ;
# Generated scanners and parsers do not meet our warning list.
$(B)/obj/gen/%.o: $(B)/gen/%.c $(B)/flags
	@mkdir -p $(dir $@)
	$(CC) -std=c11 $(CFLAGS) $(CPPFLAGS) -Wno-unused-function -MMD -MP -c $< -o $@
$(FCLC_SRC:%.c=$(B)/obj/%.o) $(FCLC_LIB_SRC:%.c=$(B)/obj/%.o): $(B)/gen/parser.h $(B)/gen/lexer.h

$(B)/fclc: $(FCLC_OBJ) $(FCLC_LIB)
	$(CC) $(LDFLAGS) -o $@ $^ -lm

# make bench: the front end's time on the 770-rule FLmRB, from memory.
$(B)/fclc_bench: $(B)/obj/tests/unit/fclc_bench.o $(FCLC_LIB)
	$(CC) $(LDFLAGS) -o $@ $^ -lm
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
FUZZ_SRC = tests/unit/fclc_fuzz.c $(FCLC_LIB_SRC) $(FCLC_EMIT_SRC) $(RUNTIME_FZ_SRC) $(FCLC_GEN)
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
$(B)/fclc_fuzz_replay: $(B)/obj/tests/unit/fclc_fuzz.o $(FCLC_EMIT_SRC:%.c=$(B)/obj/%.o) $(B)/libfclc.a
	$(CC) $(LDFLAGS) -o $@ $^ -lm
$(B)/obj/tests/unit/fclc_fuzz.o: $(B)/gen/parser.h

# ---------------------------------------------------------------- backends
# fclc compile's back ends (fclc/compile.c, fclc/emit_*.c) and the table
# engine, one object per precision (runtime/fz_table_d.c, _f.c, _q16.c).
# Their tests (tests/be_*.sh) compile generated C per model and link it with
# the front end (build/libfclc.a) to compare with fz_eval.
BE_LIB = $(FCLC_LIB)
# fclc compile names the runtime directory in what it prints.
$(B)/obj/fclc/compile.o: CPPFLAGS += -DFCLC_RUNTIME_DIR='"$(CURDIR)/runtime"'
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
# arm-none-eabi-gcc -Os in float, double and q16, both back ends: flash, RAM,
# worst stack over the call graph, modelled cycles per evaluation, a run
# under qemu-system-arm compared bit for bit with the host, and cppcheck's
# MISRA C:2012 addon against examples/firmware/README.md's deviation list
# (examples/firmware/build.sh; tests/be_firmware.sh runs the builds and the
# QEMU check in make check).
firmware: $(B)/fclc
	sh examples/firmware/build.sh

# ---------------------------------------------------------------- evsim
EVSIM_SRC = evsim/main.c evsim/util.c evsim/json.c evsim/trip.c evsim/signal.c \
            evsim/vehicle_ini.c evsim/setup.c evsim/sim.c evsim/fis.c evsim/rulestats.c evsim/report.c evsim/fit.c \
            evsim/tune.c
EVSIM_SRC += evsim/gap.c evsim/gap_data.c evsim/gap_where.c evsim/gap_lin.c evsim/gap_which.c evsim/gap_out.c \
             evsim/gap_report.c evsim/gap_stats.c evsim/effects.c evsim/synth.c
EVSIM_SRC += evsim/lint.c evsim/fitmotor.c
# fleets: SUMO's fcd-output (fcd.c, expat), JSON lines, batch, summary (jansson)
EVSIM_SRC += evsim/fcd.c evsim/fleet.c evsim/batch.c evsim/summary.c evsim/jsonl.c
EVSIM_OBJ = $(EVSIM_SRC:%.c=$(B)/obj/%.o)
EVSIM_LIBS = -linih -lcsv -llapacke -llapack -lexpat -ljansson -lm

# evsim links fclc's front end (--fis F.fcl; and fileio.c, its output
# files) from build/libfclc.a, and the runtime's fz_eval with it.
# The model of --regen fuzzy: FLMRB (default models/flmrb.fcl; `make
# FLMRB=path/to/model.fcl` compiles any other, whatever its FUNCTION_BLOCK
# is called).  `fclc compile --prefix evsim_fis` writes it to FIS_DIR (table
# back end, runtime/fz_table_d.c; a model off the fast path runs on
# fz_eval), and build/evsim_fisgen (evsim/fisgen.c) the header that binds
# its inputs to evsim's signals by name, or stops the build when it has an
# input evsim does not provide.  evsim links them, so it needs no file at
# run time.  `--fis models/flmrb.fcl` reads the same file at run time
# instead; tests/evsim_fuzzy_paths.sh checks the two agree.  FIS_DIR and
# EVSIM_BIN let a test build an evsim with another model beside the usual
# one (tests/evsim_i3_fcl.sh), sharing every other object.
# (FLMRB, FIS_DIR and EVSIM_BIN are set at the top.)
# the model's path is part of what it is built from: another FLMRB rebuilds
$(shell mkdir -p $(FIS_DIR) && { [ "$$(cat $(FIS_DIR)/model 2>/dev/null)" = '$(FLMRB)' ] || \
        echo '$(FLMRB)' > $(FIS_DIR)/model; })
EVSIM_FIS_OBJ = $(FIS_DIR)/evsim_fis.o $(FIS_DIR)/beta.o \
                $(filter-out $(RUNTIME_FZ_OBJ),$(B)/obj/runtime/fz_table_d.o)
$(B)/evsim_fisgen: $(B)/obj/evsim/fisgen.o $(B)/obj/evsim/fis.o $(B)/obj/evsim/util.o \
                   $(B)/obj/fclc/emit_util.o $(FCLC_LIB)
	$(CC) $(LDFLAGS) -o $@ $^ -lm
$(FIS_DIR)/evsim_fis.c: $(FLMRB) $(FIS_DIR)/model $(B)/fclc
	$(B)/fclc compile -q --prefix evsim_fis $(FLMRB) -o $@
$(FIS_DIR)/evsim_fis.h: $(FIS_DIR)/evsim_fis.c ;
$(FIS_DIR)/evsim_fis_map.h: $(FLMRB) $(FIS_DIR)/model $(B)/evsim_fisgen
	$(B)/evsim_fisgen $(FLMRB) $(FLMRB) -o $@
$(FIS_DIR)/evsim_fis.o: $(FIS_DIR)/evsim_fis.c $(B)/flags
	$(CC) -std=c11 $(CFLAGS) $(CPPFLAGS) -c $< -o $@
$(FIS_DIR)/beta.o: evsim/beta.c evsim/evsim.h $(FIS_DIR)/evsim_fis.h $(FIS_DIR)/evsim_fis_map.h \
                   $(B)/flags
	$(CC) $(ALL_CFLAGS) -I$(FIS_DIR) -MMD -MP -c $< -o $@
-include $(FIS_DIR)/beta.d

$(EVSIM_BIN): $(EVSIM_OBJ) $(EVSIM_FIS_OBJ) $(RUNTIME_EV_OBJ) $(FCLC_LIB)
	$(CC) $(LDFLAGS) -o $@ $^ $(EVSIM_LIBS)

# make fuzz-evsim: libFuzzer (tests/unit/evsim_fuzz.c) on evsim's readers, one
# target after the other for FUZZ_SECONDS each: the trip CSV reader (then the
# derivation and a run, so the model sees what it reads), the vehicle INI
# reader and the --map parser.  Seeds: the test fixtures and models; a crash
# lands in build/fuzz/ (keep it in tests/evsim/fuzz/TARGET/, which
# tests/evsim_fuzz_regress.sh replays).  Needs clang.
# (--regen full only: the beta source would pull in fclc's loader; a stub
# stands in for it.)
EVSIM_FUZZ_SRC = evsim/util.c evsim/trip.c evsim/lint.c evsim/signal.c evsim/vehicle_ini.c \
                 evsim/setup.c evsim/sim.c evsim/fis.c evsim/fcd.c fclc/fileio.c fclc/hint.c \
                 $(RUNTIME_EV_SRC) \
                 $(RUNTIME_FZ_SRC)
$(B)/fuzz/evsim_%: tests/unit/evsim_fuzz.c $(EVSIM_FUZZ_SRC) evsim/evsim.h runtime/ev.h \
                   runtime/ev_trip.h runtime/ev_eq.h
	@mkdir -p $(B)/fuzz
	$(FUZZ_CC) $(FUZZ_FLAGS) -Ievsim -DFUZZ_$$(echo $* | tr a-z A-Z) -o $@ \
	    tests/unit/evsim_fuzz.c $(EVSIM_FUZZ_SRC) -linih -lcsv -lexpat -lm
.PHONY: fuzz-evsim
fuzz: fuzz-evsim
fuzz-evsim: $(B)/fuzz/evsim_trip $(B)/fuzz/evsim_ini $(B)/fuzz/evsim_map
	@for t in trip ini map; do \
	  rm -rf $(B)/fuzz/evsim_$$t.seeds && mkdir -p $(B)/fuzz/evsim_$$t.seeds $(B)/fuzz/evsim_$$t.corpus; \
	  case $$t in trip) seeds="tests/evsim/*.csv examples/trips/demo.csv" ;; \
	    ini) seeds="tests/evsim/*.ini models/*.ini" ;; map) seeds="tests/evsim/fuzz/map-seeds/*" ;; esac; \
	  for f in $$seeds tests/evsim/fuzz/$$t/*; do [ -f "$$f" ] && cp "$$f" $(B)/fuzz/evsim_$$t.seeds/$$(echo "$$f" | tr '/' '_'); done; \
	  echo "fuzz-evsim: $$t for $(FUZZ_SECONDS) s"; \
	  $(B)/fuzz/evsim_$$t -max_total_time=$(FUZZ_SECONDS) -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
	    -artifact_prefix=$(B)/fuzz/evsim_$$t- $(B)/fuzz/evsim_$$t.corpus $(B)/fuzz/evsim_$$t.seeds || exit 1; \
	done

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

# ---------------------------------------------------------------- sumo / fcd
# SUMO's fcd-output XML streamed into trips with expat (evsim/fcd.c, fcd.h;
# evsim's --format sumo-fcd).  build/fcd_test checks the reader
# (tests/fcd_unit.sh, tests/fcd_files.sh) and reads SUMO's own output
# (tests/sumo_scenario.sh); bench-fcd times it on a generated 1 GB file;
# `make sumo-demo` runs the scenario of examples/sumo/ and prints evsim's
# energy per vehicle beside SUMO's battery device (tests/sumo_evsim.sh).
# (the reader lints what it reads: trip.o needs lint.o, and lint.o the setup)
EVSIM_READ_OBJ = $(B)/obj/evsim/trip.o $(B)/obj/evsim/lint.o $(B)/obj/evsim/setup.o \
                 $(B)/obj/evsim/signal.o $(B)/obj/evsim/vehicle_ini.o $(B)/obj/evsim/util.o \
                 $(B)/obj/evsim/fis.o $(B)/obj/evsim/fcd.o
FCD_OBJ = $(EVSIM_READ_OBJ) $(RUNTIME_EV_OBJ)
FCD_LIBS = -linih -lexpat -lcsv -lm
TEST_BINS += $(B)/fcd_test
$(B)/obj/tests/unit/fcd_test.o: CPPFLAGS += -Ievsim
$(B)/fcd_test: $(B)/obj/tests/unit/fcd_test.o $(FCD_OBJ) $(FCLC_LIB)
	$(CC) $(LDFLAGS) -o $@ $^ $(FCD_LIBS)
# 2000 vehicles in flight, 10 min each, for 1 h at 1 Hz: 7.2 million samples
# in about 1.2 GB, generated once, then read under /usr/bin/time -v.
.PHONY: bench-fcd sumo-demo
bench: bench-fcd
$(B)/bench/fcd_1gb.xml: $(B)/fcd_test
	@mkdir -p $(dir $@)
	$(B)/fcd_test --gen 2000 3600 600 > $@.tmp && mv $@.tmp $@
bench-fcd: $(B)/fcd_test $(B)/bench/fcd_1gb.xml
	@if [ -x /usr/bin/time ]; then \
	  /usr/bin/time -v $(B)/fcd_test --bench $(B)/bench/fcd_1gb.xml 2> $(B)/bench/fcd_time.txt; \
	  grep -E 'Maximum resident|Elapsed' $(B)/bench/fcd_time.txt | sed 's/^[[:space:]]*/bench-fcd: /'; \
	else $(B)/fcd_test --bench $(B)/bench/fcd_1gb.xml; fi
# bench-fleet: fleets at scale (tests/fleet/bench.sh): a 10,000-vehicle fcd
# file and 1,000 trip CSVs through batch and GNU parallel, per stage and core.
.PHONY: bench-fleet
bench: bench-fleet
bench-fleet: $(B)/evsim $(B)/fcd_test
	sh tests/fleet/bench.sh
sumo-demo: $(B)/evsim
	sh examples/sumo/demo.sh || [ $$? -eq 77 ]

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
$(B)/fclc_jfl_test: $(B)/obj/tests/unit/fclc_jfl_test.o $(FCLC_LIB)
	$(CC) $(LDFLAGS) -o $@ $^ -lm

# evsim: the differentiator and grade against analytic profiles
# (tests/evsim_signal.sh runs it).
TEST_BINS += $(B)/evsim_signal_test
$(B)/obj/tests/unit/evsim_signal_test.o: CPPFLAGS += -Ievsim
$(B)/evsim_signal_test: $(B)/obj/tests/unit/evsim_signal_test.o $(EVSIM_READ_OBJ) \
                        $(RUNTIME_EV_OBJ) $(FCLC_LIB)
	$(CC) $(LDFLAGS) -o $@ $^ -linih -lcsv -lexpat -lm

# evsim: the line reader and JSON numbers (tests/evsim_util.sh).
TEST_BINS += $(B)/evsim_util_test
$(B)/obj/tests/unit/evsim_util_test.o: CPPFLAGS += -Ievsim
$(B)/evsim_util_test: $(B)/obj/tests/unit/evsim_util_test.o $(B)/obj/evsim/util.o \
                      $(B)/obj/evsim/json.o $(FCLC_LIB)
	$(CC) $(LDFLAGS) -o $@ $^ -lm

# evsim gap: statistics and the effect kernel against ev_step
# (tests/gap_unit.sh); bench-gap times gap on ten 1-hour trips.
TEST_BINS += $(B)/gap_test
$(B)/obj/tests/unit/gap_test.o: CPPFLAGS += -Ievsim
$(B)/gap_test: $(B)/obj/tests/unit/gap_test.o $(B)/obj/evsim/gap_stats.o $(B)/obj/evsim/effects.o \
               $(B)/obj/evsim/json.o \
               $(B)/obj/evsim/util.o $(B)/obj/evsim/vehicle_ini.o $(RUNTIME_EV_OBJ) $(FCLC_LIB)
	$(CC) $(LDFLAGS) -o $@ $^ -linih -lcsv -lm
# The evsim fuzz targets without libFuzzer, built by the project's compiler
# so that make check links them (tests/evsim_fuzz_regress.sh replays the
# kept inputs through each, with the targets' own checks).
EVSIM_FUZZ_REPLAYS = $(B)/evsim_fuzz_trip $(B)/evsim_fuzz_ini $(B)/evsim_fuzz_map
TEST_BINS += $(EVSIM_FUZZ_REPLAYS)
EVSIM_FUZZ_REPLAY_OBJ = $(EVSIM_FUZZ_REPLAYS:$(B)/%=$(B)/obj/tests/unit/%.o)
$(EVSIM_FUZZ_REPLAY_OBJ): $(B)/obj/tests/unit/evsim_fuzz_%.o: tests/unit/evsim_fuzz.c $(B)/flags
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -Ievsim -DFUZZ_REPLAY -DFUZZ_$$(echo $* | tr a-z A-Z) -MMD -MP -c $< -o $@
$(EVSIM_FUZZ_REPLAYS): $(B)/evsim_fuzz_%: $(B)/obj/tests/unit/evsim_fuzz_%.o $(EVSIM_READ_OBJ) \
                      $(B)/obj/evsim/sim.o $(RUNTIME_EV_OBJ) $(RUNTIME_FZ_OBJ) $(FCLC_LIB)
	$(CC) $(LDFLAGS) -o $@ $^ -linih -lcsv -lexpat -lm
# evsim lint: the fill finder and the accessory channel choice
# (tests/evsim_lint_unit.sh).
TEST_BINS += $(B)/lint_test
$(B)/obj/tests/unit/lint_test.o: CPPFLAGS += -Ievsim
$(B)/lint_test: $(B)/obj/tests/unit/lint_test.o $(EVSIM_READ_OBJ) $(RUNTIME_EV_OBJ) $(FCLC_LIB)
	$(CC) $(LDFLAGS) -o $@ $^ -linih -lcsv -lexpat -lm

.PHONY: bench-gap
bench: bench-gap
bench-gap: $(B)/evsim
	sh tests/gap/bench.sh
# bench-gap-tum: gap against run on 10 h of the shared i3 logs (skips without ../shared).
.PHONY: bench-gap-tum
bench: bench-gap-tum
bench-gap-tum: $(B)/evsim
	@sh tests/gap/bench_tum.sh || [ $$? -eq 77 ]

# make check: every tests/*.sh, CHECK_JOBS at a time, a line each, the logs
# of failures at the end (tests/run.sh; logs in build/tests/).  CI=true makes
# it strict: a test may skip only through tests/lib.sh (an outside input is
# absent).  make check-quick: QUICK_TESTS, a subset that covers each part
# in under 30 s, for the edit loop.  SAN=1 builds and tests with ASan and
# UBSan; the tests that link build/libfclc.a themselves get TEST_LDFLAGS.
CHECK_JOBS ?= 2
QUICK_TESTS = ev_unit fz_eval_unit gap_unit evsim_signal fclc_diag fclc_info flmrb_fclc eval_fld \
              fclc_fuzz_regress evsim_errors evsim_demo evsim_fuzzy_paths gap_errors be_cli \
              lib_symbols cli_help out_all_or_nothing evsim_fastsim_format
# CHECK_SKIP names tests make check leaves out (CHECK_SKIP="be_corpus be_fcl"
# when the corpus-wide back-end tests are not what you are changing).
CHECK_SKIP =
CHECK_TESTS = $(filter-out tests/run.sh tests/lib.sh $(CHECK_SKIP:%=tests/%.sh),$(wildcard tests/*.sh))
CHECK_ENV = CI='$(CI)' TEST_LDFLAGS='$(LDFLAGS)'
ifeq ($(SAN),1)
CHECK_ENV += TEST_TIMEOUT=5400
endif
.PHONY: check-quick
check: all $(TEST_BINS)
	@$(CHECK_ENV) tests/run.sh -j$(CHECK_JOBS) $(CHECK_TESTS)
check-quick: all $(TEST_BINS)
	@$(CHECK_ENV) tests/run.sh -j$(CHECK_JOBS) $(QUICK_TESTS:%=tests/%.sh)

clean:
	rm -rf $(B)

-include $(shell find $(B)/obj -name '*.d' 2>/dev/null)

#!/bin/sh
# gen_flmrb.sh: prints models/flmrb.fcl, our IEC 61131-7 reconstruction of the
# FLmRB of Maia et al. (2015), on stdout.
#
# The paper publishes the variables, ranges, term names, operators and seven
# of the 770 rules; every term parameter and the other consequents are ours.
# They live here as small tables (peaks of each partition, and the four
# tables of the consequent pattern), the record of how the reconstruction
# was made.  models/flmrb.fcl is the model every tool reads and the one a
# user copies and edits by hand to retune it; this generator reproduces it:
#     sh models/gen_flmrb.sh > models/flmrb.fcl
# tests/flmrb_model.sh fails when the committed file and this output differ,
# so a change to the committed reconstruction goes into these tables.
#
# Numbers are written from strings, never recomputed, and the pattern uses
# only multiples of 1/8, which awk's doubles hold exactly: the output is the
# same byte for byte with any POSIX awk.
set -eu
exec awk '
function floor(x,  t) { t = int(x); return (t > x) ? t - 1 : t }

# One FUZZIFY/DEFUZZIFY term list: a strong partition over the peaks pk[1..n],
# trapezoid shoulders at the range ends lo and hi, triangles inside.
function partition(name, lo, hi, n, pk, pre,   t) {
    for (t = 1; t <= n; t++) {
        printf "\tTERM %s%d := ", pre, t
        if (t == 1)
            printf "(%s, 1) (%s, 1) (%s, 0);\n", lo, pk[1], pk[2]
        else if (t == n)
            printf "(%s, 0) (%s, 1) (%s, 1);\n", pk[n - 1], pk[n], hi
        else
            printf "(%s, 0) (%s, 1) (%s, 0);\n", pk[t - 1], pk[t], pk[t + 1]
    }
}

function consequent(i, j, k,   s, x) {
    if ((i, j, k) in EXC) return EXC[i, j, k]
    s = B[i] + J[j] + W[i] * S[k]
    x = floor(s + 0.5)
    return x < 1 ? 1 : x > 10 ? 10 : x
}

function row(label, n, v, fmt,   t) {
    printf "     %-4s", label
    for (t = 1; t <= n; t++) printf fmt, v[t]
    printf "\n"
}

BEGIN {
    # Peaks of the partitions (as written in the file).
    na = split("-0.6 -0.45 -0.35 -0.27 -0.2 -0.15 -0.1 -0.06 -0.03 0", PA, " ")
    nj = split("-3 -2.2 -1.5 -0.9 -0.4 0 0.4 0.9 1.5 2.2 3", PJ, " ")
    ni = split("-16 -8 -4 0 4 8 16", PI, " ")
    nr = split("0.05 0.15 0.25 0.35 0.45 0.55 0.65 0.75 0.85 0.95", PR, " ")

    # The consequent pattern: score = B[i] + J[j] + W[i] * S[k].
    split("5 6 7 8 9 9 9 8.5 7.5 7", B, " ")
    split("-2 -1.5 -1 -0.5 -0.25 0 0.25 0.25 0.5 0.75 1", J, " ")
    split("0 0.25 0.5 0.75 1 1.5 1.5 1.5 1.5 1.5", W, " ")
    split("-2 -1 -0.5 0 0.5 1 2", S, " ")
    # Table 1 values the pattern does not give.
    EXC[8, 1, 1] = 1
    # Table 1 of the paper, for the comments that mark the published rules.
    PUB[1] = PUB[2] = PUB[386] = PUB[539] = PUB[540] = PUB[541] = PUB[770] = 1

    print "(* models/flmrb.fcl: the FLmRB as a model to read and to edit by hand."
    print "   This file is the model (the source of truth: every tool reads it).  To"
    print "   retune it for another car, copy it and edit the copy (README: Retuning"
    print "   the FLmRB for a heavier car), or fit the copy to logs with evsim tune;"
    print "   make FLMRB=copy.fcl compiles it into evsim."
    print "   models/gen_flmrb.sh wrote this file from the pattern documented below"
    print "   and reproduces it byte for byte (tests/flmrb_model.sh checks that, so"
    print "   that the pattern and the consequent map below stay a true account of"
    print "   the rules).  So a change to this committed reconstruction itself is"
    print "   made in the generator'"'"'s tables, or as an exception there, and then"
    print "       sh models/gen_flmrb.sh > models/flmrb.fcl"
    print ""
    print "   FLmRB, the Fuzzy Logic model for Regenerative Braking of Maia, Silva,"
    print "   Araujo and Nunes, \"Electrical Vehicle Modeling: A Fuzzy Logic Model for"
    print "   Regenerative Braking\", Expert Systems with Applications (2015), section"
    print "   4.2, written in standard IEC 61131-7 FCL.  It maps the acceleration a,"
    print "   the jerk and the road inclination of a braking EV to beta, the share of"
    print "   the braking torque that the motor regenerates (0: friction brake only,"
    print "   1: motor only).  beta means nothing while the car accelerates (a > 0)."
    print ""
    print "   WHAT IS THE PAPER AND WHAT IS OURS"
    print "   The paper gives the variables, their ranges and term names, that every"
    print "   term is a triangle or a trapezoid (Figure 7, which prints no numbers),"
    print "   the operators (singleton fuzzifier, MIN t-norm, MIN implication, MAX"
    print "   aggregation, centroid), one rule for each of the 10 x 11 x 7 = 770 term"
    print "   combinations, and the consequents of SEVEN rules only (Table 1: rules 1,"
    print "   2, 386, 539, 540, 541 and 770).  Everything else here -- every term"
    print "   parameter, the other 763 consequents and the DEFAULT -- is OUR"
    print "   RECONSTRUCTION from the behaviour the paper describes in words (sections"
    print "   4.1, 4.2 and Figure 5).  It is not the authors\047 tuned model: do not quote"
    print "   its numbers as theirs."
    print ""
    print "   RULE NUMBERS: rule n reads IF a IS Ai AND jerk IS Jj AND inclination IS Ik"
    print "   with i = (n-1)/77 + 1, j = ((n-1)/7) mod 11 + 1, k = (n-1) mod 7 + 1"
    print "   (integer division): a major, then jerk, then inclination.  The seven"
    print "   rules of Table 1 agree with this numbering (e.g. 386 = A6 J1 I1,"
    print "   539 = A7 J11 I7, 540 = A8 J1 I1)."
    print ""
    print "   INPUT TERMS.  Each variable is a strong (Ruspini) partition of its range:"
    print "   peaks p1 < ... < pn; term 1 is the trapezoid (lo,1)(p1,1)(p2,0), term n"
    print "   is (p(n-1),0)(pn,1)(hi,1), every other term the triangle"
    print "   (p(t-1),0)(pt,1)(p(t+1),0).  Each input value lies under at most two"
    print "   terms of its variable and their memberships sum to 1, so at most"
    print "   2 x 2 x 2 = 8 rules fire at once, and at a point (pi, pj, pk) exactly one"
    print "   rule fires, at degree 1.  Code generators rely on this; keep it when"
    print "   retuning (move peaks, do not add gaps or overlaps)."
    printf "     a [g]:            "; for (t = 1; t <= na; t++) printf " %s", PA[t]; print ""
    print "                       finer near 0, where most urban braking happens; A1"
    print "                       is the abrupt braking of about -0.7 g the paper cites,"
    print "                       A10 covers a >= 0 (traction and coasting)."
    printf "     jerk [m/s^3]:     "; for (t = 1; t <= nj; t++) printf " %s", PJ[t]; print ""
    print "                       negative: deceleration building up (braking onset)."
    printf "     inclination [%%]:  "; for (t = 1; t <= ni; t++) printf " %s", PI[t]; print ""
    print "                       positive uphill; finer near a flat road."
    print ""
    print "   OUTPUT TERMS.  R1..R10 are a strong partition of [0, 1] the same way, with"
    print "   peaks 0.05, 0.15, ..., 0.95: Rx stands for the x-th tenth of [0, 1]."
    print "   Alone, R2..R9 defuzzify to their peaks (2x-1)/20, R1 to 13/240 = 0.05417"
    print "   and R10 to 227/240 = 0.94583.  These two bound beta: only R1 has area"
    print "   below 0.05, R1 clipped at h < 1 has its centroid further right, and"
    print "   every other term puts its area further right still.  So beta lies in"
    print "   [13/240, 227/240]; a centroid over [0, 1] cannot reach 0 or 1.  In this"
    print "   rule base the low end is reached only near rule 540 (R1); R10 covers"
    print "   a large plateau of mild braking uphill."
    print ""
    print "   DEFAULT := 0.  Inside the ranges some rule always fires (the partitions"
    print "   cover every point), and inputs outside a range are clamped to it, so the"
    print "   DEFAULT is taken only when no rule fires at all, i.e. for a NaN input."
    print "   Then we take all braking as mechanical: the friction brake can always"
    print "   stop the car, and a simulator credits no regenerated energy that the"
    print "   inputs do not justify (a conservative state of charge).  DEFAULT := 1 is"
    print "   the no-FLmRB baseline (100 % regeneration) that the paper shows to"
    print "   overestimate the recovered energy."
    print ""
    print "   CONSEQUENTS: THE PATTERN.  Rule (i, j, k) concludes beta IS Rx with"
    print "       score = B[i] + J[j] + W[i] * S[k]"
    print "       x     = score rounded half up, then clamped to 1..10"
    print "   B: base level on a flat road at steady deceleration (zero jerk).  The"
    print "      paper says beta grows with the deceleration (4.2.1), and that large"
    print "      decelerations need more force than the motor can supply or the"
    print "      battery accept (4.2, Figure 5a): B rises from A10 to a plateau at"
    print "      A5..A7 (-0.2 to -0.1 g) and falls towards the harsh braking of A1."
    print "   J: Figure 5b, with high jerk most energy goes to the mechanical brake:"
    print "      a braking onset (negative jerk) costs about 2/3 of an R step per"
    print "      m/s^3; easing off (positive jerk: the deceleration fades and the"
    print "      motor can carry what is left) gains about 1/3 step per m/s^3.  Table 1 gives R1..R4 for its J1"
    print "      rules and R10 for its J11 rules, so beta grows with the signed jerk."
    print "   S: the inclination in units of 8 % (peak / 8).  Uphill, gravity helps to"
    print "      slow the car and the motor carries more of the braking; downhill the"
    print "      friction brake carries more."
    print "   W: how much the slope counts.  Its share of the braking force is"
    print "      largest at mild deceleration; at A1 the motor is saturated whatever"
    print "      the slope.  Table 1: rules 1 and 2 (A1, I1 and I2) are both R3, rules"
    print "      540 and 541 (A8, I1 and I2) are R1 and R5."
    row("", na, PA, " %5s"); row("B", na, B, " %5s"); row("W", na, W, " %5s")
    row("", nj, PJ, " %5s"); row("J", nj, J, " %5s")
    row("", ni, PI, " %5s"); row("S", ni, S, " %5s")
    print "   EXCEPTIONS, forced by Table 1:"
    print "     rule 540 (A8 J1 I1) is R1 as published; the pattern gives R4.  No pattern"
    print "     monotone in jerk and inclination that gives R4 at rule 386 and R5 at"
    print "     rule 541 also gives R1 here.  The other six published rules follow"
    print "     from the pattern."
    print "   PROPERTIES.  Of the rules (tests/flmrb_model.sh checks them): for fixed"
    print "   a and inclination, x never decreases as the jerk term rises; for fixed"
    print "   a and jerk, x never decreases as the inclination term rises; every term"
    print "   R1..R10 is used; rules one term apart in a single input differ by at"
    print "   most 2 terms, except next to rule 540.  Of the response beta(a, jerk,"
    print "   inclination) (tests/flmrb_response.sh, with fclc eval): at a rule centre"
    print "   (each input at the peak of its term) one rule fires and beta is the"
    print "   centroid of its R term; beta stays in [13/240, 227/240]; and beta rises"
    print "   with jerk and with inclination only up to the ripple of MIN/MAX"
    print "   inference (where two terms of an input overlap, the MAX of their"
    print "   clipped consequents dips even when the rules agree): a step up in jerk"
    print "   or inclination may lower beta, by less than 0.02 (at most 0.012 on a"
    print "   16 x 57 x 33 grid).  The paper specifies MIN and MAX; we keep them."
    print ""
    print "   THE CONSEQUENTS AT A GLANCE: x for each a term (rows) and jerk term"
    print "   (columns), one table per inclination term."
    for (k = 1; k <= ni; k++) {
        printf "     I%d (%s %%)    ", k, PI[k]
        for (j = 1; j <= nj; j++) printf " J%-2d", j
        print ""
        for (i = 1; i <= na; i++) {
            printf "       A%-2d           ", i
            for (j = 1; j <= nj; j++) printf " %3d", consequent(i, j, k)
            print ""
        }
    }
    print "*)"
    print ""
    print "FUNCTION_BLOCK flmrb"
    print ""
    print "VAR_INPUT"
    print "\ta : REAL;             (* vehicle acceleration [g] *)"
    print "\tjerk : REAL;          (* da/dt [m/s^3] *)"
    print "\tinclination : REAL;   (* road grade [%], positive uphill *)"
    print "END_VAR"
    print ""
    print "VAR_OUTPUT"
    print "\tbeta : REAL;          (* regenerative share of the braking torque *)"
    print "END_VAR"
    print ""
    print "FUZZIFY a"
    partition("a", "-0.7", "0.05", na, PA, "A")
    print "\tRANGE := (-0.7 .. 0.05);"
    print "END_FUZZIFY"
    print ""
    print "FUZZIFY jerk"
    partition("jerk", "-3.5", "3.5", nj, PJ, "J")
    print "\tRANGE := (-3.5 .. 3.5);"
    print "END_FUZZIFY"
    print ""
    print "FUZZIFY inclination"
    partition("inclination", "-20", "20", ni, PI, "I")
    print "\tRANGE := (-20 .. 20);"
    print "END_FUZZIFY"
    print ""
    print "DEFUZZIFY beta"
    partition("beta", "0", "1", nr, PR, "R")
    print "\tMETHOD : COG;"
    print "\tDEFAULT := 0;"
    print "\tRANGE := (0 .. 1);"
    print "END_DEFUZZIFY"
    print ""
    print "RULEBLOCK flmrb_rules"
    print "\tAND : MIN;"
    print "\tACT : MIN;"
    print "\tACCU : MAX;"
    n = 0
    for (i = 1; i <= na; i++)
        for (j = 1; j <= nj; j++)
            for (k = 1; k <= ni; k++) {
                n++
                if (j == 1 && k == 1) print ""
                if (n in PUB)
                    print "\t(* published in Table 1 of the paper *)"
                if ((i, j, k) in EXC)
                    print "\t(* exception to the pattern, which gives R" \
                        floor(B[i] + J[j] + W[i] * S[k] + 0.5) " *)"
                printf "\tRULE %d : IF a IS A%d AND jerk IS J%d AND inclination IS I%d THEN beta IS R%d;\n", \
                    n, i, j, k, consequent(i, j, k)
            }
    print "END_RULEBLOCK"
    print ""
    print "END_FUNCTION_BLOCK"
}'

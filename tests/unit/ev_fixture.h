/* ev_fixture.h: the Nissan LEAF of Table 2 as a filled ev_vehicle, and a
 * reader for the motor map CSV, shared by ev_test and ev_bench (evsim has
 * its own INI and CSV loaders; these are only test scaffolding). */
#ifndef EV_FIXTURE_H
#define EV_FIXTURE_H

#include "ev.h"

/* Table 2 (a) and (b) with a constant eta_m = 0.9 (has_map = 0). */
void ev_fixture_leaf(ev_vehicle *v);

/* Reads a map CSV in the layout of ev.h into v->map and sets has_map.
 * Returns 0, or -1 if the file is missing or a row's width is wrong. */
int ev_fixture_map(const char *path, ev_vehicle *v);

#endif

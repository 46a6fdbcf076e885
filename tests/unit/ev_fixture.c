/* ev_fixture.c: Table 2 of Maia et al. (2015) typed in once for the EV
 * tests and the bench, and a small reader of the motor map CSV. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "ev_fixture.h"

void ev_fixture_leaf(ev_vehicle *v)
{
  static const double rp[10] = { 0.0830, 0.0830, 0.0892, 0.0997, 0.1051,
                                 0.0894, 0.0919, 0.1135, 0.1026, 0.0997 };
  static const double rm[10] = { 0.0620, 0.0620, 0.0587, 0.0691, 0.0593,
                                 0.0928, 0.0906, 0.0664, 0.0892, 0.0250 };
  memset(v, 0, sizeof *v);
  v->mass_kg = 1761; v->curb_mass_kg = 1521; v->frontal_area_m2 = 2.29;
  v->drag_coefficient = 0.28; v->rolling_resistance = 0.007;
  v->wheel_radius_m = 0.309; v->gear_ratio = 7.937;
  v->transmission_efficiency = 0.83; v->accessory_power_w = 269;
  v->max_torque_nm = 280; v->min_torque_nm = -127; v->efficiency = 0.9;
  v->k[0] = 367.7789; v->k[1] = 3.2085; v->k[2] = 14.3522; v->k[3] = 1.138;
  v->k[4] = 6.0957; v->capacity_ah = 65; v->charge_efficiency = 0.97;
  v->n_soc = 10;
  for (int i = 0; i < 10; i++) {
    v->soc_points[i] = (i + 1) / 10.0;
    v->r_discharge_ohm[i] = rp[i];
    v->r_charge_ohm[i] = rm[i];
  }
  v->air_density_kg_m3 = 1.25; v->gravity_m_s2 = 9.8;
}

/* Parses the numbers after each comma of line into out[]; returns the count. */
static int cells(const char *line, double *out, int max)
{
  const char *p = strchr(line, ',');
  int n = 0;
  while (p && n < max) {
    char *end;
    out[n++] = strtod(p + 1, &end);
    p = strchr(end, ',');
  }
  return n;
}

int ev_fixture_map(const char *path, ev_vehicle *v)
{
  FILE *f = fopen(path, "r");
  char line[1024];
  int row = -1, ok = 1;
  if (!f) return -1;
  v->has_map = 1;
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '#' || line[0] == '\n') continue;
    if (row < 0) {
      v->map.n_rpm = cells(line, v->map.rpm, EV_MAP_MAX);
    } else if (row < EV_MAP_MAX) {
      v->map.torque_nm[row] = strtod(line, NULL);
      ok &= cells(line, v->map.eff[row], EV_MAP_MAX) == v->map.n_rpm;
    }
    row++;
  }
  v->map.n_torque = row;
  fclose(f);
  return ok ? 0 : -1;
}

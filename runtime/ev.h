/* ev.h: the EV powertrain and battery model of Maia et al. (2015), section 3.
 *
 * Freestanding C (libm only): no heap, no stdio, no hidden state.  The
 * caller owns every struct; a filled ev_vehicle is read-only to the model,
 * so one vehicle can drive many ev_state instances (runs, threads).  Three
 * subsystems, one function each, in the paper's order:
 *
 *   Wheel & Gear    ev_wheel_gear()      eq 1-3   v, a, grade -> F_te, tau_g, omega
 *   Power Driver    ev_power_driver()    eq 4-7   tau_g, beta -> tau_req, tau_mech, P_req
 *   Energy Storage  ev_battery_solve()   eq 8-11  P_req, SOC -> I_bat, V_t
 *                   (ev_ocv, ev_resistance, ev_battery_current: its parts)
 *                   ev_coulomb_count()   eq 12    I_bat, dt -> new SOC
 *
 * and ev_step(), which chains them for one sample, sanitizes its inputs and
 * accumulates the energies of eq 15-20 in an ev_state.  The regeneration
 * factor beta is an argument: the caller computes it (compiled FLmRB, the
 * fz_eval interpreter, anything), so this model does not depend on the
 * fuzzy code.
 *
 * Units are SI throughout: m, s, kg, N, N m, W, J, A, V, ohm; SOC is a
 * fraction 0..1 (evsim prints soc_pct = 100 * soc); efficiencies are
 * fractions in (0, 1]; the road grade is in percent (rise/run * 100).
 * Sign conventions follow the paper: positive torque, power and current
 * mean traction / discharge; negative mean braking / charge.
 *
 * Vehicle file (INI) <-> struct field: every [section] key of
 * models/leaf2011.ini is a field of ev_vehicle with the same name (k0..k4
 * are k[0]..k[4]; the list keys fill the arrays and n_soc).  ev_check_info()
 * gives the section and key of each check, so a loader can point at the
 * file line of a bad value.
 *
 * Motor efficiency map CSV (the file named by `efficiency_map = F.csv` in
 * [motor], path relative to the INI file; read by the tool, not here):
 *   - lines starting with '#' are comments, blank lines are ignored;
 *   - first data row: a label cell (any text, by convention `torque_nm\rpm`)
 *     then the rpm grid, strictly ascending, >= 0: `torque_nm\rpm,0,1000,...`;
 *   - then one row per torque, strictly ascending torques >= 0 (N m, motor
 *     side): the torque, then one efficiency per rpm column, as fractions in
 *     (0, 1] (0.95, not 95);
 *   - 2..EV_MAP_MAX rows and 2..EV_MAP_MAX rpm columns; every row has the
 *     same number of cells as the header.
 *   The map is looked up at (|tau_req|, |rpm|), bilinear, clamped at the
 *   edges.  Motoring and generating share it (the paper gives one map),
 *   unless the vehicle has a generating-side map too (`efficiency_map_regen
 *   = F.csv`, the same format): then braking samples (tau_req < 0) use
 *   that one.  A motor's losses make the two sides differ: with losses L
 *   at |T| w, eta = T w / (T w + L) motoring and (|T| w - L) / (|T| w)
 *   generating, so one map overstates the recovered power by L x / (1 + x),
 *   x = L / |T| w (`evsim fit-motor --regen-map` writes both).
 *
 * Extensions: the vehicle-file forms of `evsim gap`'s effects (accessory
 * heating, a regeneration cut-off and cap, a cold pack's regeneration
 * cap, warm-up losses of the drivetrain and tyres, battery resistance over
 * temperature, a grade
 * offset of the logs' elevation source), optional fields that are 0 for
 * the paper's model; the trip kernel (ev_trip.h) applies them, through
 * ev_ext_neutral.  ev_step applies those that need no per-sample
 * temperature or time (the cut-off, the cap, the efficiency scale, the
 * generating map, the grade offset).
 */
#ifndef EV_H
#define EV_H

#ifdef __cplusplus
extern "C" {
#endif

/* Units: the one place evsim and the runtime take their conversions from. */
#define EV_PI            3.14159265358979323846
#define EV_RPM_PER_RAD_S (60.0 / (2.0 * EV_PI))
#define EV_KMH_PER_MS    3.6        /* km/h in 1 m/s                      */
#define EV_S_PER_H       3600.0
#define EV_J_PER_KWH     3.6e6

#define EV_SOC_MAX 32       /* most SOC bins in the resistance tables     */
#define EV_MAP_MAX 32       /* most torque rows / rpm columns in the map  */
#define EV_SOC_EPS 1e-4     /* SOC clamp for the logs of eq 10, see ev_ocv */

/* Input limits of ev_step: values beyond them are clamped and counted
 * (ev_state.n_bad_inputs), so extreme or broken inputs cannot overflow
 * into inf/NaN.  They are far outside anything a road car does. */
#define EV_SPEED_MAX   200.0   /* m/s (720 km/h)                     */
#define EV_ACCEL_MAX   100.0   /* |m/s^2| (about 10 g)               */
#define EV_GRADE_MAX  1000.0   /* |%| (84 degrees)                   */
#define EV_DT_MAX     3600.0   /* s, one step                         */
#define EV_AUX_MAX       1e6   /* W accessory power (never negative)  */

/* ------------------------------------------------------------ strategies */

/* Regeneration strategies: X(enum suffix, name used by --regen). */
#define EV_REGEN_LIST(X) \
  X(FULL,  "full")   /* eq 4: all braking electric up to tau_min        */ \
  X(FUZZY, "fuzzy")  /* eq 5: tau_reg = beta tau_g, then limited by tau_min */ \
  X(NONE,  "none")   /* no regeneration: all braking mechanical          */

typedef enum {
#define EV_X(e, s) EV_REGEN_##e,
  EV_REGEN_LIST(EV_X)
#undef EV_X
  EV_REGEN_COUNT
} ev_regen;

/* "full", "fuzzy", "none"; "?" for an out-of-range value. */
const char *ev_regen_name(ev_regen r);
/* Parses a strategy name; returns 0 and sets *out, or -1 if unknown. */
int ev_regen_parse(const char *name, ev_regen *out);

/* ------------------------------------------------------------ vehicle */

/* Motor efficiency over a torque x speed grid.  eff[i][j] is the efficiency
 * at torque_nm[i], rpm[j]. */
typedef struct {
  int n_torque, n_rpm;                   /* 2..EV_MAP_MAX each            */
  double torque_nm[EV_MAP_MAX];          /* strictly ascending, >= 0      */
  double rpm[EV_MAP_MAX];                /* strictly ascending, >= 0      */
  double eff[EV_MAP_MAX][EV_MAP_MAX];    /* fractions in (0, 1]           */
} ev_eff_map;

typedef struct {
  /* [vehicle] */
  double mass_kg;                 /* m_v: curb mass + load and occupants   */
  double curb_mass_kg;            /* m_c: used by eq 2 for m_I             */
  double frontal_area_m2;         /* A                                      */
  double drag_coefficient;        /* C_d                                    */
  double rolling_resistance;      /* mu_rr                                  */
  double wheel_radius_m;          /* r                                      */
  double gear_ratio;              /* G                                      */
  double transmission_efficiency; /* eta_t                                  */
  double accessory_power_w;       /* P_acc: the default for ev_input.aux_w  */
  /* [motor] */
  double max_torque_nm;           /* tau_max > 0                            */
  double min_torque_nm;           /* tau_min < 0 (largest braking torque)   */
  double efficiency;              /* constant eta_m, used when !has_map     */
  int has_map;                    /* 1: eta_m from map (efficiency unused)  */
  ev_eff_map map;
  /* [battery] */
  double k[5];                    /* K0..K4 of eq 10 (keys k0..k4)          */
  double capacity_ah;             /* C                                      */
  double charge_efficiency;       /* eta_b of eq 12                         */
  int n_soc;                      /* entries in the three lists below       */
  double soc_points[EV_SOC_MAX];  /* bin upper edges, ascending, in (0, 1]  */
  double r_discharge_ohm[EV_SOC_MAX]; /* R+ per bin (used when I > 0)       */
  double r_charge_ohm[EV_SOC_MAX];    /* R- per bin (used when I < 0)       */
  /* [environment] */
  double air_density_kg_m3;       /* rho                                    */
  double gravity_m_s2;            /* g                                      */
  /* ---- extensions: optional, 0 is the paper's model (ev_trip.h) ------- */
  /* [motor] */
  int has_map_regen;              /* 1: braking uses map_regen             */
  ev_eff_map map_regen;           /* efficiency_map_regen: generating side */
  double efficiency_scale;        /* x eta_m (capped at 1); 0 means 1       */
  /* [accessory]: cabin heating, P = k (T_set - T_amb)+ (steady) + k_w
   * (T_set - T_amb)+ exp(-t / tau) (warm-up from the trip's start) */
  double acc_temp_coeff_w_per_k;  /* k, W/K                                 */
  double acc_warmup_w_per_k;      /* k_w, W/K                               */
  double acc_set_point_c;         /* T_set, degC                            */
  double acc_warmup_s;            /* tau, s (0: no warm-up term)            */
  /* [regen] */
  double regen_cutoff_kmh;        /* no regeneration at or below this speed */
  double regen_ramp_kmh;          /* ... full from cut-off + ramp           */
  double regen_power_cap_w;       /* largest regenerative electrical power (0: none) */
  /* ... and a cold pack's: the pack accepts less charge when cold, so the
   * regenerative power is held at P_c - k_c (T_c - T)+ (never below 0), T
   * the pack temperature (the log's battery_c) */
  double regen_cold_max_w;        /* P_c, W (0: no cold cap)                */
  double regen_cold_c;            /* T_c, degC                              */
  double regen_cold_w_per_k;      /* k_c, W/K                               */
  /* [drivetrain]: reducer and bearing drag falling as the oil warms, a
   * force at the wheel dF = k_d (T_warm - T_amb)+ exp(-t / tau_d) */
  double drive_cold_n_per_k;      /* k_d, N/K                               */
  double drive_warm_c;            /* T_warm, degC                           */
  double drive_warmup_s;          /* tau_d, s (0: no term)                  */
  /* [vehicle] tyres warming over distance: mu_rr x (1 + k_t (T_warm -
   * T_amb)+ exp(-s / s_t)) */
  double tyre_cold_per_k;         /* k_t, 1/K                               */
  double tyre_warm_c;             /* T_warm, degC                           */
  double tyre_warmup_m;           /* s_t, m (0: no term)                    */
  /* [battery] resistance over the pack temperature T (Arrhenius):
   * R(T) = R exp(B (1/T - 1/T_ref)), T from the log's battery_c */
  double r_temp_b_k;              /* B = E_a / R_gas, K (0: none)           */
  double r_ref_c;                 /* T_ref, degC: where R was fitted        */
  /* [log] the logs' elevation source */
  double grade_offset_pct;        /* added to every sample's grade, %       */
} ev_vehicle;

/* Validation results, in the order they are checked.  Two kinds:
 *   R(enum suffix, INI section, INI key, lo, hi, " unit"): a physical range,
 *     lo <= value <= hi (every item of a list key); the bounds hold every
 *     road vehicle from a city car to a bus, and keep the model finite
 *     (gear_ratio 1e300 or capacity_ah 1e-300 are errors, not a run);
 *   S(enum suffix, INI section, INI key, message): any other rule.
 * A message completes "'<key>' ...", e.g. "'mass_kg' must be between 100
 * and 100000 kg"; ev_check_desc gives the range's numbers too. */
#define EV_CHECK_LIST(R, S)                                                   \
  S(OK, "", "", "is valid")                                                   \
  R(MASS, "vehicle", "mass_kg", 100, 100000, " kg")                           \
  S(CURB_MASS, "vehicle", "curb_mass_kg",                                     \
    "must be at least 50 kg and not above mass_kg")                           \
  R(FRONTAL_AREA, "vehicle", "frontal_area_m2", 0, 20, " m^2")                \
  R(DRAG, "vehicle", "drag_coefficient", 0, 2, "")                            \
  R(ROLLING, "vehicle", "rolling_resistance", 0, 0.1, "")                     \
  R(WHEEL_RADIUS, "vehicle", "wheel_radius_m", 0.1, 2, " m")                  \
  R(GEAR_RATIO, "vehicle", "gear_ratio", 0.5, 50, "")                         \
  R(TRANS_EFF, "vehicle", "transmission_efficiency", 0.5, 1, "")              \
  R(ACCESSORY, "vehicle", "accessory_power_w", 0, 100000, " W")               \
  R(MAX_TORQUE, "motor", "max_torque_nm", 1, 100000, " N m")                  \
  R(MIN_TORQUE, "motor", "min_torque_nm", -100000, -1, " N m")                \
  R(EFFICIENCY, "motor", "efficiency", 0.05, 1, "")                           \
  S(MAP_SIZE, "motor", "efficiency_map",                                      \
    "must have 2 to 32 torque rows and 2 to 32 rpm columns")                  \
  S(MAP_TORQUE, "motor", "efficiency_map",                                    \
    "torques (first column) must be strictly ascending, from 0 to 100000 N m") \
  S(MAP_RPM, "motor", "efficiency_map",                                       \
    "rpm values (header row) must be strictly ascending, from 0 to 100000")   \
  S(MAP_VALUE, "motor", "efficiency_map",                                     \
    "efficiencies must be between 0.01 and 1")                                \
  R(K0, "battery", "k0", -1e6, 1e6, " V")                                     \
  R(K1, "battery", "k1", -1e6, 1e6, " V")                                     \
  R(K2, "battery", "k2", -1e6, 1e6, " V")                                     \
  R(K3, "battery", "k3", -1e6, 1e6, " V")                                     \
  R(K4, "battery", "k4", -1e6, 1e6, " V")                                     \
  S(OCV, "battery", "k0",                                                     \
    "with k1..k4 gives an open-circuit voltage (eq 10) outside 1 to 2000 V at 50 % SOC") \
  R(CAPACITY, "battery", "capacity_ah", 0.1, 10000, " Ah")                    \
  R(CHARGE_EFF, "battery", "charge_efficiency", 0.5, 1, "")                   \
  S(SOC_COUNT, "battery", "soc_points", "must have 1 to 32 entries")          \
  S(SOC_POINTS, "battery", "soc_points",                                      \
    "must be strictly ascending and in (0, 1]")                               \
  R(R_DISCHARGE, "battery", "r_discharge_ohm", 1e-5, 10, " ohm")              \
  R(R_CHARGE, "battery", "r_charge_ohm", 1e-5, 10, " ohm")                    \
  R(AIR_DENSITY, "environment", "air_density_kg_m3", 0, 5, " kg/m^3")         \
  R(GRAVITY, "environment", "gravity_m_s2", 1, 30, " m/s^2")                  \
  S(MAP_REGEN_SIZE, "motor", "efficiency_map_regen",                          \
    "must have 2 to 32 torque rows and 2 to 32 rpm columns")                  \
  S(MAP_REGEN_TORQUE, "motor", "efficiency_map_regen",                        \
    "torques (first column) must be strictly ascending, from 0 to 100000 N m") \
  S(MAP_REGEN_RPM, "motor", "efficiency_map_regen",                           \
    "rpm values (header row) must be strictly ascending, from 0 to 100000")   \
  S(MAP_REGEN_VALUE, "motor", "efficiency_map_regen",                         \
    "efficiencies must be between 0.01 and 1")                                \
  S(EFF_SCALE, "motor", "efficiency_scale", "must be between 0.5 and 1.5")    \
  R(ACC_TEMP, "accessory", "temp_coeff_w_per_k", -500, 2000, " W/K")          \
  R(ACC_WARMUP, "accessory", "warmup_w_per_k", -500, 5000, " W/K")            \
  R(ACC_SET, "accessory", "set_point_c", -20, 40, " degC")                    \
  R(ACC_WARMUP_S, "accessory", "warmup_s", 0, 36000, " s")                    \
  R(REGEN_CUT, "regen", "cutoff_speed_kmh", 0, 60, " km/h")                   \
  R(REGEN_RAMP, "regen", "cutoff_ramp_kmh", 0, 60, " km/h")                   \
  R(REGEN_CAP, "regen", "power_cap_w", 0, 10000000, " W")                     \
  R(REGEN_COLD_MAX, "regen", "cold_cap_max_w", 0, 10000000, " W")             \
  R(REGEN_COLD_C, "regen", "cold_c", -40, 80, " degC")                        \
  R(REGEN_COLD_K, "regen", "cold_w_per_k", 0, 1000000, " W/K")                \
  R(DRIVE_COLD, "drivetrain", "cold_force_n_per_k", -50, 500, " N/K")         \
  R(DRIVE_WARM, "drivetrain", "warm_c", -20, 60, " degC")                     \
  R(DRIVE_WARMUP, "drivetrain", "warmup_s", 0, 36000, " s")                   \
  R(TYRE_COLD, "vehicle", "tyre_cold_coeff_per_k", -0.01, 0.1, " /K")         \
  R(TYRE_WARM, "vehicle", "tyre_warm_c", -20, 60, " degC")                    \
  R(TYRE_WARMUP, "vehicle", "tyre_warmup_m", 0, 1000000, " m")                \
  R(R_TEMP_B, "battery", "resistance_b_k", -2000, 20000, " K")                \
  R(R_REF, "battery", "resistance_ref_c", -40, 80, " degC")                   \
  R(GRADE_OFFSET, "log", "grade_offset_pct", -10, 10, " %")

typedef enum {
#define EV_R(e, sec, key, lo, hi, unit) EV_CHECK_##e,
#define EV_S(e, sec, key, msg) EV_CHECK_##e,
  EV_CHECK_LIST(EV_R, EV_S)
#undef EV_R
#undef EV_S
  EV_CHECK_COUNT
} ev_check;

typedef struct {
  const char *section;   /* "vehicle", "motor", "battery", "environment" */
  const char *key;       /* the INI key, e.g. "mass_kg"                   */
  const char *message;   /* e.g. "must be between 0.5 and 50"             */
  int is_range;          /* an R check: the value must lie in [lo, hi]     */
  double lo, hi;
} ev_check_desc;

/* The static description of a check code (never NULL; out-of-range codes
 * get a generic entry). */
const ev_check_desc *ev_check_info(ev_check c);

/* Validates a filled vehicle.  Returns EV_CHECK_OK or the first failing
 * check in EV_CHECK_LIST order.  Only the fields in use are checked:
 * `efficiency` when !has_map, `map` when has_map. */
ev_check ev_vehicle_check(const ev_vehicle *veh);

/* Writes up to max failing checks (in list order) to out[] and returns how
 * many fail in all (may exceed max), so a loader can report every error. */
int ev_vehicle_check_all(const ev_vehicle *veh, ev_check *out, int max);

/* ------------------------------------------------------------ Wheel & Gear */

typedef struct {
  double alpha_rad;          /* road angle, atan(grade_pct / 100)         */
  double f_rr_n;             /* rolling resistance, mu_rr m_v g cos(alpha) */
  double f_ad_n;             /* aerodynamic drag, rho A C_d v^2 / 2        */
  double f_hc_n;             /* hill climbing, m_v g sin(alpha)            */
  double f_la_n;             /* linear acceleration, (m_v + m_I) a         */
  double f_te_n;             /* eq 1: the sum                               */
  double torque_gearbox_nm;  /* tau_g, eq 3                                 */
  double omega_rad_s;        /* motor speed v G / r                         */
  double rpm;                /* omega * 60 / (2 pi)                         */
} ev_wheel_out;

/* eq 2: m_I = m_c (0.04 + 0.0025 G^2). */
double ev_inertial_mass(const ev_vehicle *veh);
/* Road angle of a grade in percent: atan(grade_pct / 100). */
double ev_grade_angle(double grade_pct);
/* a / g: the acceleration in g units, as the FLmRB's input `a` expects. */
double ev_accel_g(const ev_vehicle *veh, double accel_ms2);

/* eq 1-3 for one sample at speed v (m/s, >= 0), acceleration a (m/s^2) and
 * grade (%).  tau_g = F_te r / (G eta_t) if F_te > 0, F_te r eta_t / G
 * otherwise.  Expects finite inputs (ev_step sanitizes them). */
void ev_wheel_gear(const ev_vehicle *veh, double v_ms, double a_ms2,
                   double grade_pct, ev_wheel_out *out);

/* ------------------------------------------------------------ Power Driver */

typedef struct {
  double torque_req_nm;      /* tau_req: motor torque, eq 4/5 (+ traction) */
  double torque_mech_nm;     /* tau_mech = tau_g - tau_req when braking (<= 0), else 0 */
  double motor_efficiency;   /* eta_m used in eq 7                          */
  double power_w;            /* P_req, eq 7 (+ drawn from the battery)      */
  int torque_limited;        /* 1 when traction tau_g > tau_max was cut     */
} ev_driver_out;

/* Motor efficiency at a torque (N m) and speed (rpm): the constant, or the
 * map at (|torque|, |rpm|), bilinear and clamped to the grid's edges (the
 * generating-side map for a negative torque when the vehicle has one),
 * times efficiency_scale, capped at 1. */
double ev_motor_efficiency(const ev_vehicle *veh, double torque_nm, double rpm);

/* The beta of eq 5 a strategy applies: 1 under full (eq 4), 0 under
 * none, beta itself under fuzzy. */
double ev_regen_beta(ev_regen regen, double beta);

/* eq 4-7.  Traction (tau_g > 0): tau_req = min(tau_g, tau_max).  Braking
 * (tau_g < 0): full: tau_req = max(tau_g, tau_min); fuzzy: tau_req =
 * max(beta tau_g, tau_min) with beta clamped to [0, 1] (NaN read as 0);
 * none: tau_req = 0; then tau_mech = tau_g - tau_req.  P_req = tau_req
 * omega / eta_m + aux_w (traction) or tau_req omega eta_m + aux_w
 * (braking), eta_m at (tau_req, rpm).  beta is read only by EV_REGEN_FUZZY;
 * aux_w is the accessory power (the vehicle constant, or a measured value).
 * Expects a finite wheel output. */
void ev_power_driver(const ev_vehicle *veh, ev_regen regen, double beta,
                     const ev_wheel_out *wheel, double aux_w,
                     ev_driver_out *out);

/* ------------------------------------------------------------ Energy Storage */

/* eq 10, Plett's combined model: E_oc = K0 - K1/s - K2 s + K3 ln s +
 * K4 ln(1 - s), with s = soc clamped to [EV_SOC_EPS, 1 - EV_SOC_EPS] so the
 * 1/s and log terms stay finite outside (0, 1) (the coulomb count may step
 * past 0 or 1; the model has no meaning there, but it must not be NaN). */
double ev_ocv(const ev_vehicle *veh, double soc);

/* The internal resistance at soc: R+ (r_discharge_ohm) if discharging,
 * R- (r_charge_ohm) if charging.  Piecewise constant; soc_points are bin
 * upper edges: bin i is (soc_points[i-1], soc_points[i]] and bin 0 is
 * (-inf, soc_points[0]]; the first i with soc <= soc_points[i] wins, and an
 * soc above the last edge uses the last bin.  With Table 2b: soc 0.10 ->
 * bin 0, 0.1000001 -> bin 1, 1.0 and above -> bin 9. */
double ev_resistance(const ev_vehicle *veh, double soc, int charging);

typedef struct {
  double current_a;          /* I_bat, + discharge                           */
  double voltage_v;          /* V_t = E_oc - R I_bat, eq 8                    */
  double ocv_v;              /* E_oc, eq 10                                   */
  double r_ohm;              /* the R used                                    */
  double power_w;            /* power actually delivered, V_t I_bat           */
  int clamped;               /* 1: P_req above the maximum power E^2/(4R)     */
} ev_battery_out;

/* eq 8-11: the current that delivers P_req (W, + discharge) at this soc,
 * from P = E I - R I^2:  I = (E - sqrt(E^2 - 4 R P)) / (2 R).
 *
 * R+ for discharge (P > 0), R- for charge (P < 0).  The paper's eq 11 and
 * the sentence before it swap R+ and R-; eq 8 and the least-squares
 * derivation (I+ multiplies R+) fix the meaning, and we follow them.
 *
 * Computed in the equivalent form I = 2P / (E + sqrt(E^2 - 4 R P)), which
 * has no cancellation when 4 R P << E^2 and gives I = 0 at P = 0 exactly.
 * When E^2 - 4 R P < 0 the battery cannot deliver P: the current is clamped
 * to the maximum power point I = E / (2R) (V_t = E/2) and clamped = 1.
 * When E <= 0 (soc far outside the fitted range) a discharge gives I = 0,
 * also clamped.  Outputs are finite for any finite input. */
void ev_battery_solve(const ev_vehicle *veh, double soc, double power_w,
                      ev_battery_out *out);

/* The core of ev_battery_solve for a given E_oc and R (> 0): the same
 * quadratic, clamps and outputs.  For callers that adjust E_oc or R (a
 * temperature or ageing model) and still want the paper's current solve. */
void ev_battery_current(double ocv_v, double r_ohm, double power_w,
                        ev_battery_out *out);

/* eq 12, coulomb counting: returns soc - eff I dt / (3600 C), with eff = 1
 * for discharge (I > 0) and eta_b (charge_efficiency) for charge (I < 0).
 * The result is not clamped to [0, 1] (so energy books stay consistent);
 * ev_ocv clamps where it needs to. */
double ev_coulomb_count(const ev_vehicle *veh, double soc, double current_a,
                        double dt_s);

/* A full battery takes no charge.  The most negative current that keeps
 * the coulomb count of eq 12 at or below full (SOC 1) over dt_s:
 * -(1 - soc) 3600 C / (eta_b dt), 0 at or above full, -HUGE_VAL when
 * dt_s <= 0 (no charge moves).  capacity_ah and charge_eff as in eq 12. */
double ev_charge_limit(double soc, double dt_s, double capacity_ah, double charge_eff);

/* Holds a charging current at the limit i_min (ev_charge_limit): when
 * out->current_a < i_min it becomes i_min, with V_t and the delivered
 * power recomputed at the same E_oc and R.  Returns 1 when it did: the
 * regenerative power the battery refused, power_w before minus after,
 * goes to the friction brakes (ev_step shifts the motor's braking torque
 * to the mechanical brake by that share). */
int ev_battery_full(ev_battery_out *out, double i_min);

/* ------------------------------------------------------------ one sample */

typedef struct {
  double speed_ms;     /* v >= 0                                            */
  double accel_ms2;    /* a                                                 */
  double grade_pct;    /* road grade in %                                   */
  double dt_s;         /* the sample's duration (inputs held constant for it) */
  double beta;         /* regeneration factor in [0, 1]; read by EV_REGEN_FUZZY */
  double aux_w;        /* accessory power: pass veh->accessory_power_w or a measured value */
} ev_input;

/* Per-sample outputs: everything evsim writes for a row, and more. */
typedef struct {
  double torque_gearbox_nm;  /* tau_g                                  */
  double torque_motor_nm;    /* tau_req                                */
  double torque_mech_nm;     /* tau_mech (<= 0)                        */
  double motor_efficiency;   /* eta_m                                  */
  double power_w;            /* P_req                                  */
  double current_a;          /* I_bat                                  */
  double voltage_v;          /* V_t                                    */
  double soc;                /* SOC the current was computed at (before this
                                step's coulomb count), fraction 0..1    */
  double force_n;            /* F_te                                   */
  double omega_rad_s;        /* motor speed                            */
  double rpm;
  double ocv_v;              /* E_oc                                   */
  double r_ohm;              /* R used                                 */
  unsigned flags;            /* EV_FLAG_* bits for this sample         */
} ev_out;

#define EV_FLAG_BAD_INPUT      1u  /* an input was non-finite or out of range */
#define EV_FLAG_TORQUE_LIMITED 2u  /* traction tau_g > tau_max was cut        */
#define EV_FLAG_POWER_CLAMPED  4u  /* battery could not deliver P_req         */
#define EV_FLAG_BATTERY_FULL   8u  /* a full battery refused regenerated power,
                                      which went to the friction brakes    */

/* Running state and the energy books.  Every integral is a rectangle sum of
 * the sample's value times its dt (the paper's rectangle rule).  Wheel-side
 * energies use eq 15-17: E = G/r * (eta_t or 1/eta_t) * sum v |tau| dt,
 * i.e. eta_t omega tau for traction and omega |tau| / eta_t for braking. */
typedef struct {
  double soc;                /* state of charge, fraction                    */
  double time_s;             /* sum of dt                                     */
  double distance_m;         /* sum of v dt                                   */
  double e_traction_j;       /* eq 15: G/r eta_t  sum v tau+_req dt           */
  double e_mech_brake_j;     /* eq 16: G/r /eta_t sum v |tau_mech| dt         */
  double e_regen_j;          /* eq 17: G/r /eta_t sum v |tau-_req| dt         */
  double e_supplied_j;       /* eq 18: sum V_t max(0, I) dt                   */
  double e_regenerated_j;    /* eq 19: sum V_t |min(0, I)| dt                 */
  double e_battery_j;        /* eq 20: sum V_t I dt                           */
  double e_request_j;        /* sum P_req dt (= e_battery_j + e_unmet_j)      */
  double e_unmet_j;          /* sum (P_req - V_t I) dt over clamped samples   */
  double e_accessory_j;      /* sum aux_w dt                                  */
  double e_resistive_j;      /* sum R I^2 dt, battery internal loss           */
  unsigned long n_steps;
  unsigned long n_bad_inputs;      /* samples with EV_FLAG_BAD_INPUT       */
  unsigned long n_torque_limited;  /* samples with EV_FLAG_TORQUE_LIMITED  */
  unsigned long n_power_clamped;   /* samples with EV_FLAG_POWER_CLAMPED   */
  unsigned long n_battery_full;    /* samples with EV_FLAG_BATTERY_FULL    */
  double e_full_j;           /* wheel-side braking energy a full battery sent
                                to the friction brakes (part of eq 16)       */
} ev_state;

/* Zeroes the books and sets soc (fraction; a non-finite value becomes 0). */
void ev_state_init(ev_state *st, double soc0);

/* One sample: Wheel & Gear, Power Driver, Energy Storage, then the books and
 * the coulomb count: the trip kernel (ev_trip.h) on one sample, with the
 * exact eq 10 and motor map (no tables) and no extensions.  Input rule: a non-finite input is replaced by 0 and an
 * out-of-range one is clamped (v to [0, EV_SPEED_MAX], |a| to EV_ACCEL_MAX,
 * |grade| to EV_GRADE_MAX, dt to [0, EV_DT_MAX], aux_w to [0, EV_AUX_MAX], and
 * beta to [0, 1], checked only under EV_REGEN_FUZZY); either sets EV_FLAG_BAD_INPUT and
 * counts in n_bad_inputs.
 * So every output is finite for a checked vehicle (ev_vehicle_check OK) and
 * any input, NaN included.  out may be NULL.  Returns the sample's flags. */
unsigned ev_step(const ev_vehicle *veh, ev_regen regen, const ev_input *in,
                 ev_state *st, ev_out *out);

#ifdef __cplusplus
}
#endif

#endif

/* fitmotor.h: the motor + inverter loss model of `evsim fit-motor`
 * (fitmotor.c): losses in torque T (N m, motor side) and motor speed w
 * (rad/s), electrical power P_el = T w + L(T, w) on both sides (a
 * generating motor returns T w + L, less than T w):
 *     L = k_c T^2 + k_i w + k_e w^2 + c        (iron "linquad")
 *     L = k_c T^2 + k_i w^a + c                (iron "power", a fitted)
 * copper (current squared, so torque squared), iron (hysteresis ~ w, eddy
 * ~ w^2, or one power law) and constant (inverter, control, cooling pump).
 */
#ifndef EVSIM_FITMOTOR_H
#define EVSIM_FITMOTOR_H

#include <stdbool.h>

typedef enum { FM_IRON_LINQUAD, FM_IRON_POWER } fm_iron;

typedef struct {
  fm_iron iron;
  double kc;     /* W / (N m)^2                                  */
  double ki;     /* W / (rad/s) (linquad) or W / (rad/s)^a       */
  double ke;     /* W / (rad/s)^2 (linquad only)                 */
  double a;      /* exponent (power only; 1 for linquad)         */
  double c;      /* W                                            */
} fm_loss;

/* L(T, w) in W (T may be negative: losses depend on |T|, |w|). */
double fm_loss_w(const fm_loss *m, double torque_nm, double omega_rad_s);
/* Efficiency as runtime/ev.h's map means it: traction T w / (T w + L),
 * generating (|T| w - L) / (|T| w); clamped to [FM_ETA_MIN, 1]. */
#define FM_ETA_MIN 0.01
double fm_efficiency(const fm_loss *m, double torque_nm, double omega_rad_s, bool generating);

int cmd_fit_motor(int argc, char **argv);

#endif

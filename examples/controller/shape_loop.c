/* A 1 kHz loop around an exported DAK model without a gripper (dak export MODEL.json --lang c -o dak_shape.h).
 *
 * A finger alone, or one whose two-finger opening is not monotone (dak export then refuses
 * --gripper-base-gap-mm), still has its shape: each tick reads the finger's pressure (here a simulated
 * regulator following a ramp; on the actuator, the pressure sensor) and computes where every joint is, the
 * tip's position and the tip angle, from dak_shape and dak_angles alone.
 * Build and run:  make run-shape   (or: cc -std=c99 -O2 shape_loop.c -o shape_loop -lm && ./shape_loop)
 */
#include <stdio.h>

#include "dak_shape.h"

#define TICK_S 0.001 /* 1 kHz */

int main(void)
{
    double pressure_bar = DAK_P_MIN_BAR;
    double x_mm[DAK_N_LINKS + 1], y_mm[DAK_N_LINKS + 1], phi_deg[DAK_N_LINKS];
    for (int tick = 0; tick < 2000; ++tick) {
        /* a ramp over the calibrated range in 2 s, followed by the regulator with a 20 ms lag */
        double command_bar = DAK_P_MIN_BAR + (DAK_P_MAX_BAR - DAK_P_MIN_BAR) * tick / 1999.0;
        pressure_bar += (command_bar - pressure_bar) * (TICK_S / 0.020);
        int status = dak_shape(pressure_bar, x_mm, y_mm);
        if (status < 0) return 1; /* NaN pressure: sensor fault */
        if (dak_angles(pressure_bar, phi_deg) < 0) return 1;
        if (tick % 250 == 0 || tick == 1999)
            printf("t = %4d ms  pressure %.4f bar  tip (%7.3f, %7.3f) mm  tip angle %6.2f deg%s\n", tick,
                   pressure_bar, x_mm[DAK_N_LINKS], y_mm[DAK_N_LINKS], phi_deg[DAK_N_LINKS - 1],
                   status == 1 ? "  (outside the calibrated range)" : "");
    }
    return 0;
}

/* A 1 kHz control loop around an exported DAK model (dak export ... -o dak_model.h).
 *
 * Each tick reads the finger's pressure (here a simulated regulator that follows the command with a
 * 20 ms lag; on a real gripper, the pressure sensor or the regulator's set point), computes the
 * gripper's opening from it, and, for the opening the grasp wants, the pressure to command.
 * Build and run:  make run   (or: cc -std=c99 -O2 controller.c -o controller -lm && ./controller)
 */
#include <stdio.h>

#include "dak_model.h"

#define TICK_S 0.001 /* 1 kHz */

/* the simulated pressure regulator: first order, 20 ms time constant */
static double simulated_pressure_bar(double command_bar, double pressure_bar)
{
    return pressure_bar + (command_bar - pressure_bar) * (TICK_S / 0.020);
}

int main(void)
{
    /* a grasp: open to 60 mm around the object, then close to the object's 35 mm width */
    const double targets_mm[2] = {60.0, 35.0};
    double pressure_bar = 0.0, command_bar = 0.0;
    for (int tick = 0; tick < 2000; ++tick) {
        double target_mm = targets_mm[tick < 1000 ? 0 : 1];
        /* 1. the opening now, from the pressure the finger has */
        double opening_mm = 0.0;
        if (dak_opening(pressure_bar, &opening_mm) < 0) return 1; /* NaN pressure: sensor fault */
        /* 2. the pressure that gives the opening the grasp wants */
        int status = dak_pressure_for_opening(target_mm, &command_bar);
        if (status == 2) command_bar = DAK_P_MAX_BAR; /* narrower than the gripper can close: close fully */
        pressure_bar = simulated_pressure_bar(command_bar, pressure_bar);
        if (tick % 250 == 0 || tick == 1999)
            printf("t = %4d ms  pressure %.4f bar  opening %7.3f mm  target %5.1f mm  command %.6f bar\n",
                   tick, pressure_bar, opening_mm, target_mm, command_bar);
    }
    return 0;
}

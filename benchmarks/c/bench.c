/* Speed of the exported C header (make bench): median nanoseconds per call over rounds of calls.
 * Built twice by benchmarks/c_speed.py, in double and with -DDAK_REAL=float; prints one JSON object. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "dak_model.h"

#define CALLS 200000
#define ROUNDS 9

static volatile double sink;

static double now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

static int compare(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v)
{
    qsort(v, ROUNDS, sizeof v[0], compare);
    return v[ROUNDS / 2];
}

int main(void)
{
    double shape[ROUNDS], sincos_loop[ROUNDS], inverse[ROUNDS];
    const DAK_REAL span = (DAK_REAL)(DAK_P_MAX_BAR - DAK_P_MIN_BAR);
    const DAK_REAL wspan = (DAK_REAL)(DAK_OPENING_MAX_MM - DAK_OPENING_MIN_MM);
    for (int r = 0; r < ROUNDS; ++r) {
        DAK_REAL x[DAK_N_LINKS + 1], y[DAK_N_LINKS + 1], acc = 0;
        double t0 = now_ns();
        for (int i = 0; i < CALLS; ++i) {
            dak_shape((DAK_REAL)DAK_P_MIN_BAR + span * (DAK_REAL)(i % 1000) / 1000, x, y);
            acc += y[DAK_N_LINKS];
        }
        shape[r] = (now_ns() - t0) / CALLS;
        /* the reference: the sines and cosines a shape cannot avoid, in a plain loop */
        t0 = now_ns();
        for (int i = 0; i < CALLS; ++i) {
            DAK_REAL a = (DAK_REAL)(i % 1000) / 1000;
            for (int j = 0; j < DAK_N_LINKS; ++j) acc += DAK_SIN_(a + (DAK_REAL)j) + DAK_COS_(a + (DAK_REAL)j);
        }
        sincos_loop[r] = (now_ns() - t0) / CALLS;
        t0 = now_ns();
        for (int i = 0; i < CALLS / 10; ++i) {
            DAK_REAL p = 0;
            dak_pressure_for_opening((DAK_REAL)DAK_OPENING_MIN_MM + wspan * (DAK_REAL)(i % 997) / 997, &p);
            acc += p;
        }
        inverse[r] = (now_ns() - t0) / (CALLS / 10);
        sink = (double)acc;
    }
    printf("{\"shape_ns\": %.3f, \"sincos_loop_ns\": %.3f, \"pressure_for_opening_ns\": %.3f, \"calls\": %d, \"rounds\": %d}\n",
           median(shape), median(sincos_loop), median(inverse), CALLS, ROUNDS);
    return 0;
}

/*
 * harness.c: drives the pam-firmware static library from C, as a firmware
 * main loop would, and checks what comes out.
 *
 * Linking this program against the release library is itself the
 * panic-never check (see firmware/src/lib.rs); running it checks the ABI
 * (sizes, error codes, NULL handling), the first tick against a hand
 * computation, the safety gate (NaN in, valves closed out, latched fault),
 * and a closed-loop run against a simple plant written here.
 *
 * Exit status 0 when every check passed, 1 otherwise.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "pam_firmware.h"

static const double PI = 3.14159265358979323846;
static const float TS = 0.002f; /* seed 000: 2 ms */
static const float BAR = 1.0e5f;
enum { CLOSED_LOOP_TICKS = 500 }; /* 1 s */

static int passed;
static int failed;

#define CHECK(cond, ...)                                              \
    do {                                                              \
        if (cond) {                                                   \
            passed++;                                                 \
        } else {                                                      \
            failed++;                                                 \
            fprintf(stderr, "firmware harness: FAILED %s:%d: ",       \
                    __FILE__, __LINE__);                              \
            fprintf(stderr, __VA_ARGS__);                             \
            fputc('\n', stderr);                                      \
        }                                                             \
    } while (0)

static float rad(double deg) { return (float)(deg * PI / 180.0); }

static int near(double a, double b, double tol) { return fabs(a - b) <= tol; }

static int valve_ok(float v) { return isfinite(v) && v >= 0.0f && v <= 10.0f; }

/* Zero-filled, like any firmware's .bss: must read as "not initialised". */
static PamCascade never_initialised;

static void check_abi(void) {
    CHECK(pam_cascade_size() == sizeof(PamCascade),
          "sizeof(PamCascade) = %zu in C, %zu in Rust", sizeof(PamCascade),
          pam_cascade_size());
    CHECK(pam_cascade_align() == _Alignof(PamCascade),
          "_Alignof(PamCascade) = %zu in C, %zu in Rust", _Alignof(PamCascade),
          pam_cascade_align());
}

static void check_bad_calls(void) {
    PamCascade c;
    float up = -1.0f, down = -1.0f;

    CHECK(pam_cascade_init(NULL, TS) == PAM_ERR_BAD_POINTER, "init(NULL)");
    CHECK(pam_cascade_step(NULL, 0.0f, 0.0f, 3 * BAR, 3 * BAR, &up, &down) ==
              PAM_ERR_BAD_POINTER,
          "step(NULL, ...)");
    CHECK(pam_cascade_reset(NULL) == PAM_ERR_BAD_POINTER, "reset(NULL)");
    CHECK(pam_cascade_fault(NULL) == PAM_ERR_BAD_POINTER, "fault(NULL)");
    CHECK(pam_cascade_pressure_refs(NULL, &up, &down) == PAM_ERR_BAD_POINTER,
          "pressure_refs(NULL, ...)");

    /* Zero-filled storage is refused until init. */
    CHECK(pam_cascade_step(&never_initialised, 0.0f, 0.0f, 3 * BAR, 3 * BAR, &up,
                           &down) == PAM_ERR_NOT_INITIALIZED,
          "step before init");
    CHECK(pam_cascade_reset(&never_initialised) == PAM_ERR_NOT_INITIALIZED,
          "reset before init");
    CHECK(pam_cascade_fault(&never_initialised) == PAM_ERR_NOT_INITIALIZED,
          "fault before init");
    CHECK(up == -1.0f && down == -1.0f, "a refused step wrote its outputs");

    /* Invalid sample times, and a failed init leaves c unusable. */
    const float bad_ts[] = {0.0f, -0.002f, NAN, INFINITY, -INFINITY};
    for (size_t i = 0; i < sizeof bad_ts / sizeof bad_ts[0]; i++) {
        CHECK(pam_cascade_init(&c, TS) == PAM_OK, "init before bad init");
        CHECK(pam_cascade_init(&c, bad_ts[i]) == PAM_ERR_INVALID_TS,
              "init(ts = %g) not refused", (double)bad_ts[i]);
        CHECK(pam_cascade_step(&c, 0.0f, 0.0f, 3 * BAR, 3 * BAR, &up, &down) ==
                  PAM_ERR_NOT_INITIALIZED,
              "step after a failed init(ts = %g)", (double)bad_ts[i]);
    }

    /* A misaligned PamCascade is refused, not dereferenced. */
    union {
        PamCascade aligned;
        unsigned char raw[sizeof(PamCascade) + PAM_CASCADE_ALIGN];
    } buf;
    memset(&buf, 0, sizeof buf);
    PamCascade *misaligned = (PamCascade *)(void *)(buf.raw + 4);
    CHECK(pam_cascade_init(misaligned, TS) == PAM_ERR_BAD_POINTER, "misaligned init");
}

/* Setpoint 1 deg above the angle, both muscles at 3 bar, fresh loop. By
 * hand (seed 000 gains, cascade.rs): position PID, no integral or
 * derivative kick yet: dP = 0.21 bar/deg * 1 deg = 0.21 bar; eq. (7):
 * P_up = 3 - 0.21 = 2.79 bar, P_down = 3.21 bar; pressure PI, 4 V/bar around
 * 5 V: up = 5 + 4 (2.79 - 3) = 4.16 V, down = 5.84 V. */
static void check_first_tick(void) {
    PamCascade c;
    float up = -1.0f, down = -1.0f, ref_up = 0.0f, ref_down = 0.0f;

    CHECK(pam_cascade_init(&c, TS) == PAM_OK, "init(0.002)");
    CHECK(pam_cascade_fault(&c) == PAM_OK, "fresh loop has a fault");
    CHECK(pam_cascade_pressure_refs(&c, &ref_up, &ref_down) == PAM_OK &&
              ref_up == 3 * BAR && ref_down == 3 * BAR,
          "references after init: %g, %g Pa", (double)ref_up, (double)ref_down);

    /* Bad output pointers are refused before the loop advances (if they
     * advanced it, the integrators would spoil the hand computation). */
    CHECK(pam_cascade_step(&c, rad(31), rad(30), 3 * BAR, 3 * BAR, NULL, &down) ==
              PAM_ERR_BAD_POINTER,
          "step(valve_up_v = NULL)");
    CHECK(pam_cascade_step(&c, rad(31), rad(30), 3 * BAR, 3 * BAR, &up, NULL) ==
              PAM_ERR_BAD_POINTER,
          "step(valve_down_v = NULL)");
    CHECK(pam_cascade_pressure_refs(&c, NULL, &ref_down) == PAM_ERR_BAD_POINTER,
          "pressure_refs(up_pa = NULL)");
    CHECK(up == -1.0f && down == -1.0f, "a refused step wrote its outputs");

    int32_t rc = pam_cascade_step(&c, rad(31), rad(30), 3 * BAR, 3 * BAR, &up, &down);
    CHECK(rc == PAM_OK, "first tick returned %d", rc);
    CHECK(near(up, 4.16, 1e-3), "first tick valve_up = %.6f V, expected 4.16", (double)up);
    CHECK(near(down, 5.84, 1e-3), "first tick valve_down = %.6f V, expected 5.84",
          (double)down);
    CHECK(pam_cascade_pressure_refs(&c, &ref_up, &ref_down) == PAM_OK, "pressure_refs");
    CHECK(near(ref_up / BAR, 2.79, 1e-3), "first tick P_up ref = %.6f bar, expected 2.79",
          (double)(ref_up / BAR));
    CHECK(near(ref_down / BAR, 3.21, 1e-3),
          "first tick P_down ref = %.6f bar, expected 3.21", (double)(ref_down / BAR));

    /* reset brings the loop back to its first tick. */
    CHECK(pam_cascade_step(&c, rad(31), rad(30), 3 * BAR, 3 * BAR, &up, &down) == PAM_OK,
          "second tick");
    CHECK(!near(up, 4.16, 1e-3), "second tick equals the first: integrators idle?");
    CHECK(pam_cascade_reset(&c) == PAM_OK, "reset");
    CHECK(pam_cascade_step(&c, rad(31), rad(30), 3 * BAR, 3 * BAR, &up, &down) == PAM_OK &&
              near(up, 4.16, 1e-3) && near(down, 5.84, 1e-3),
          "first tick after reset: %.6f, %.6f V", (double)up, (double)down);
}

/* The safety gate: a non-finite input, or a non-finite computed command,
 * closes both valves (5 V) and latches a fault until reset. */
static void check_faults(void) {
    PamCascade c;
    float up = -1.0f, down = -1.0f;
    int32_t rc;

    CHECK(pam_cascade_init(&c, TS) == PAM_OK, "init");
    CHECK(pam_cascade_step(&c, rad(31), rad(30), 3 * BAR, 3 * BAR, &up, &down) == PAM_OK,
          "finite tick");

    rc = pam_cascade_step(&c, rad(31), NAN, 3 * BAR, 3 * BAR, &up, &down);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT, "NaN angle returned %d", rc);
    CHECK(up == 5.0f && down == 5.0f, "NaN angle gave %g, %g V, not the safe 5, 5",
          (double)up, (double)down);
    CHECK(pam_cascade_fault(&c) == PAM_FAULT_NONFINITE_MEASUREMENT, "fault not latched");

    rc = pam_cascade_step(&c, rad(31), rad(30), 3 * BAR, 3 * BAR, &up, &down);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && up == 5.0f && down == 5.0f,
          "fault not held on finite input: %d, %g, %g V", rc, (double)up, (double)down);

    CHECK(pam_cascade_reset(&c) == PAM_OK && pam_cascade_fault(&c) == PAM_OK,
          "reset did not clear the fault");
    CHECK(pam_cascade_step(&c, rad(31), rad(30), 3 * BAR, 3 * BAR, &up, &down) == PAM_OK &&
              near(up, 4.16, 1e-3),
          "tick after reset");

    pam_cascade_reset(&c);
    rc = pam_cascade_step(&c, rad(31), rad(30), NAN, 3 * BAR, &up, &down);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && up == 5.0f && down == 5.0f,
          "NaN pressure_up: %d, %g, %g V", rc, (double)up, (double)down);

    pam_cascade_reset(&c);
    rc = pam_cascade_step(&c, rad(31), rad(30), 3 * BAR, INFINITY, &up, &down);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && up == 5.0f && down == 5.0f,
          "infinite pressure_down: %d, %g, %g V", rc, (double)up, (double)down);

    pam_cascade_reset(&c);
    rc = pam_cascade_step(&c, NAN, rad(30), 3 * BAR, 3 * BAR, &up, &down);
    CHECK(rc == PAM_FAULT_NONFINITE_SETPOINT && up == 5.0f && down == 5.0f,
          "NaN set-point: %d, %g, %g V", rc, (double)up, (double)down);

    /* A finite but absurd angle overflows to infinity in degrees inside the
     * position PID; the derivative becomes NaN and the gate catches the
     * computed command. */
    pam_cascade_reset(&c);
    rc = pam_cascade_step(&c, rad(31), 1.0e38f, 3 * BAR, 3 * BAR, &up, &down);
    CHECK(rc == PAM_FAULT_NONFINITE_COMMAND && up == 5.0f && down == 5.0f,
          "overflowing angle: %d, %g, %g V", rc, (double)up, (double)down);
}

/* A first-order plant: each valve fills or vents its muscle at a rate
 * proportional to its opening v - 5 V (10 bar/s per volt; the pressure
 * clamped to 0..6 bar gauge), and the joint angle settles with time
 * constant TAU to an equilibrium that rises GAIN per Pa of P_down - P_up
 * (the lower muscle raises the angle). Explicit Euler at the loop's 2 ms. */
typedef struct {
    double angle, p_up, p_down;
} Plant;

static const double FILL_RATE = 1.0e6; /* Pa/s per volt of opening */
static const double TAU = 0.05;        /* s */
static const double GAIN_DEG_PER_BAR = 5.0;
static const double START_DEG = 30.0;
static const double TARGET_DEG = 40.0; /* a 10 deg step */

static double clampd(double x, double lo, double hi) { return x < lo ? lo : x > hi ? hi : x; }

static void plant_step(Plant *p, double v_up, double v_down, double dt) {
    p->p_up = clampd(p->p_up + dt * FILL_RATE * (v_up - 5.0), 0.0, 6.0e5);
    p->p_down = clampd(p->p_down + dt * FILL_RATE * (v_down - 5.0), 0.0, 6.0e5);
    double equilibrium =
        rad(START_DEG) + rad(GAIN_DEG_PER_BAR) * (p->p_down - p->p_up) / 1.0e5;
    p->angle += dt / TAU * (equilibrium - p->angle);
}

/* The seed 000 PID on this unshaped 10 deg step overshoots by 1.26 deg
 * (at 0.56 s) and is back within 0.48 deg of the target over the last 50
 * ticks (0.9..1 s); the bounds leave about a 2x margin. */
static void check_closed_loop(void) {
    PamCascade c;
    Plant plant = {rad(START_DEG), 3.0e5, 3.0e5};
    const float target = rad(TARGET_DEG);
    float up = 0.0f, down = 0.0f;
    double peak_deg = START_DEG, late_error_deg = 0.0;

    CHECK(pam_cascade_init(&c, TS) == PAM_OK, "init");
    for (int k = 0; k < CLOSED_LOOP_TICKS; k++) {
        int32_t rc = pam_cascade_step(&c, target, (float)plant.angle, (float)plant.p_up,
                                      (float)plant.p_down, &up, &down);
        int ok = rc == PAM_OK && valve_ok(up) && valve_ok(down);
        CHECK(ok, "tick %d: returned %d, valves %g, %g V", k, rc, (double)up, (double)down);
        if (!ok) {
            return;
        }
        plant_step(&plant, up, down, TS);
        double deg = plant.angle * 180.0 / PI;
        peak_deg = deg > peak_deg ? deg : peak_deg;
        if (k >= CLOSED_LOOP_TICKS - 50 && fabs(deg - TARGET_DEG) > late_error_deg) {
            late_error_deg = fabs(deg - TARGET_DEG);
        }
    }
    CHECK(peak_deg - TARGET_DEG < 3.0, "overshoot %.3f deg", peak_deg - TARGET_DEG);
    CHECK(late_error_deg < 1.0, "error %.3f deg over the last 50 ticks, not settled",
          late_error_deg);
}

int main(void) {
    check_abi();
    check_bad_calls();
    check_first_tick();
    check_faults();
    check_closed_loop();
    FILE *out = failed ? stderr : stdout;
    fprintf(out, "firmware harness: %d ticks, %d passed, %d failed\n", CLOSED_LOOP_TICKS,
            passed, failed);
    return failed ? 1 : 0;
}

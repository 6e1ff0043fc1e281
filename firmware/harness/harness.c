/*
 * harness.c: drives the pam-firmware static library from C, as a firmware
 * main loop would, and checks what comes out.
 *
 * Linking this program against the release library is itself the
 * panic-never check (see firmware/src/lib.rs); running it checks, for the
 * cascade and the hybrid position/force loop, the ABI (sizes, error codes,
 * NULL handling), the first tick against a hand computation and the safety
 * gate (NaN in, valves closed out, latched fault); then a cascade step
 * against a simple plant written here, and a collision of the hybrid loop
 * with the lower stop of pam-core's seed 000 rig (exported as pam_rig_*).
 * For the seed 003 7-axis arm loop (pam_arm7_*), against pam-core's seed
 * 003 arm (pam_arm7_plant_*): the ABI and argument checks, a cold start
 * holding with and without feed-forward, a move of joint 2, a preset
 * start, and the safety gate holding every joint; then seed 003's loop
 * (pam_arm7_init_options: flatness-based pressure control and the
 * disturbance observer) on the same hold and move against the PI loops,
 * its sensorless tool force under a push at the tool
 * (pam_arm7_plant_set_wrench), its preset start and its safety gate.
 *
 * Exit status 0 when every check passed, 1 otherwise.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pam_firmware.h"

static const double PI = 3.14159265358979323846;
static const float TS = 0.002f; /* seed 000: 2 ms */
static const float BAR = 1.0e5f;
enum { CLOSED_LOOP_TICKS = 500 }; /* 1 s */
/* The collision: 9 s, 30 N until 5 s, then 50 N (seed 000's schedule),
 * and a held-fault phase after it; 4 s of the constant-force variant. */
enum { COLLISION_TICKS = 4500, HOLD_TICKS = 100, CONSTANT_FORCE_TICKS = 2000 };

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

static double deg(double r) { return r * 180.0 / PI; }

/* Zero-filled, like any firmware's .bss: must read as "not initialised". */
static PamCascade never_initialised;

/* Closed-loop ticks run, for the summary line. */
static int cascade_ticks;
static int hybrid_ticks;

static void check_abi(void) {
    CHECK(pam_cascade_size() == sizeof(PamCascade),
          "sizeof(PamCascade) = %zu in C, %zu in Rust", sizeof(PamCascade),
          pam_cascade_size());
    CHECK(pam_cascade_align() == _Alignof(PamCascade),
          "_Alignof(PamCascade) = %zu in C, %zu in Rust", _Alignof(PamCascade),
          pam_cascade_align());
    CHECK(pam_hybrid_size() == sizeof(PamHybrid), "sizeof(PamHybrid) = %zu in C, %zu in Rust",
          sizeof(PamHybrid), pam_hybrid_size());
    CHECK(pam_hybrid_align() == _Alignof(PamHybrid), "_Alignof(PamHybrid) = %zu in C, %zu in Rust",
          _Alignof(PamHybrid), pam_hybrid_align());
    CHECK(pam_rig_size() == sizeof(PamRig), "sizeof(PamRig) = %zu in C, %zu in Rust",
          sizeof(PamRig), pam_rig_size());
    CHECK(pam_rig_align() == _Alignof(PamRig), "_Alignof(PamRig) = %zu in C, %zu in Rust",
          _Alignof(PamRig), pam_rig_align());
    /* The Rust side asserts the same sizes at compile time. */
    CHECK(sizeof(PamHybridReport) == 28 && sizeof(PamRigReading) == 16,
          "report structs: %zu, %zu bytes", sizeof(PamHybridReport), sizeof(PamRigReading));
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
 * hand (seed 000 gains, control/cascade.rs): position PID, no integral or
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

    /* A finite but absurd angle is beyond any encoder's range: the gate
     * refuses it before the controller sees it. */
    pam_cascade_reset(&c);
    rc = pam_cascade_step(&c, rad(31), 1.0e38f, 3 * BAR, 3 * BAR, &up, &down);
    CHECK(rc == PAM_FAULT_MEASUREMENT_OUT_OF_RANGE && up == 5.0f && down == 5.0f,
          "absurd angle: %d, %g, %g V", rc, (double)up, (double)down);

    /* A set-point that overflows to infinity in degrees inside the position
     * PID: the gate catches the computed command. */
    pam_cascade_reset(&c);
    rc = pam_cascade_step(&c, 1.0e38f, rad(30), 3 * BAR, 3 * BAR, &up, &down);
    CHECK(rc == PAM_FAULT_NONFINITE_COMMAND && up == 5.0f && down == 5.0f,
          "overflowing set-point: %d, %g, %g V", rc, (double)up, (double)down);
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
        cascade_ticks++;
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

/* ------------------------------------------------------------------ */
/* The hybrid position/force loop, against pam-core's seed 000 rig.    */

static const float TIP_KG = 3.0f;          /* seed 000's tip mass */
static const double STOP_DEG = 61.5;       /* seed 000 Fig. 9-10's lower stop */
static const double HYBRID_START_DEG = 55.0;
static const double RAMP_DEG_S = 20.0;     /* the set-point's ascent */
static const double RAMP_END_DEG = 70.0;   /* beyond the stop */
static const uint32_t SUBSTEPS = 20;       /* 0.1 ms plant steps, as pam-core's simulator */
static const double ENCODER_RAD = 2.0 * 3.14159265358979323846 / 180000.0; /* FAGOR S-D90 */

static PamHybrid hybrid_never_initialised;
static PamRig rig_never_initialised;

/* NULL, zero-filled, foreign and misaligned handles; bad configurations;
 * the rig's argument checks. */
static void check_hybrid_bad_calls(void) {
    static PamHybrid h;
    static PamRig rig;
    float up = -1.0f, down = -1.0f, dp = -1.0f;
    float x[PAM_RIG_STATES] = {0}, x0[PAM_RIG_STATES];
    PamHybridReport rep;
    PamRigReading reading;

    CHECK(pam_hybrid_init(NULL, TS, TIP_KG) == PAM_ERR_BAD_POINTER, "hybrid_init(NULL)");
    CHECK(pam_hybrid_init_force(NULL, TS, TIP_KG, 30, 5, 50) == PAM_ERR_BAD_POINTER,
          "hybrid_init_force(NULL)");
    CHECK(pam_hybrid_step(NULL, 0, 0, 3 * BAR, 3 * BAR, 0, &up, &down) == PAM_ERR_BAD_POINTER,
          "hybrid_step(NULL, ...)");
    CHECK(pam_hybrid_preset(NULL, 0) == PAM_ERR_BAD_POINTER, "hybrid_preset(NULL)");
    CHECK(pam_hybrid_reset(NULL) == PAM_ERR_BAD_POINTER, "hybrid_reset(NULL)");
    CHECK(pam_hybrid_fault(NULL) == PAM_ERR_BAD_POINTER, "hybrid_fault(NULL)");
    CHECK(pam_hybrid_mode(NULL) == PAM_ERR_BAD_POINTER, "hybrid_mode(NULL)");
    CHECK(pam_hybrid_report(NULL, &rep) == PAM_ERR_BAD_POINTER, "hybrid_report(NULL, ...)");
    CHECK(pam_hybrid_pressure_refs(NULL, &up, &down) == PAM_ERR_BAD_POINTER,
          "hybrid_pressure_refs(NULL, ...)");
    CHECK(pam_rig_init(NULL, TIP_KG, rad(STOP_DEG)) == PAM_ERR_BAD_POINTER, "rig_init(NULL)");
    CHECK(pam_rig_equilibrium(NULL, rad(55), 3 * BAR, x, &dp) == PAM_ERR_BAD_POINTER,
          "rig_equilibrium(NULL, ...)");
    CHECK(pam_rig_step(NULL, x, 5, 5, TS, SUBSTEPS) == PAM_ERR_BAD_POINTER, "rig_step(NULL, ...)");
    CHECK(pam_rig_read(NULL, x, &reading) == PAM_ERR_BAD_POINTER, "rig_read(NULL, ...)");

    /* Zero-filled storage is refused until init, and nothing is written. */
    CHECK(pam_hybrid_step(&hybrid_never_initialised, 0, 0, 3 * BAR, 3 * BAR, 0, &up, &down) ==
              PAM_ERR_NOT_INITIALIZED,
          "hybrid_step before init");
    CHECK(pam_hybrid_preset(&hybrid_never_initialised, 0) == PAM_ERR_NOT_INITIALIZED,
          "hybrid_preset before init");
    CHECK(pam_hybrid_reset(&hybrid_never_initialised) == PAM_ERR_NOT_INITIALIZED,
          "hybrid_reset before init");
    CHECK(pam_hybrid_fault(&hybrid_never_initialised) == PAM_ERR_NOT_INITIALIZED,
          "hybrid_fault before init");
    CHECK(pam_hybrid_mode(&hybrid_never_initialised) == PAM_ERR_NOT_INITIALIZED,
          "hybrid_mode before init");
    CHECK(pam_hybrid_report(&hybrid_never_initialised, &rep) == PAM_ERR_NOT_INITIALIZED,
          "hybrid_report before init");
    CHECK(pam_hybrid_pressure_refs(&hybrid_never_initialised, &up, &down) ==
              PAM_ERR_NOT_INITIALIZED,
          "hybrid_pressure_refs before init");
    CHECK(pam_rig_equilibrium(&rig_never_initialised, rad(55), 3 * BAR, x, &dp) ==
              PAM_ERR_NOT_INITIALIZED,
          "rig_equilibrium before init");
    CHECK(pam_rig_step(&rig_never_initialised, x, 5, 5, TS, SUBSTEPS) == PAM_ERR_NOT_INITIALIZED,
          "rig_step before init");
    CHECK(pam_rig_read(&rig_never_initialised, x, &reading) == PAM_ERR_NOT_INITIALIZED,
          "rig_read before init");
    CHECK(up == -1.0f && down == -1.0f && dp == -1.0f && x[0] == 0.0f,
          "a refused call wrote its outputs");

    /* Each handle has its own magic word: a cascade is not a hybrid. */
    union {
        PamHybrid h;
        PamCascade c;
    } both;
    memset(&both, 0, sizeof both);
    CHECK(pam_cascade_init(&both.c, TS) == PAM_OK, "cascade_init in shared storage");
    CHECK(pam_hybrid_step(&both.h, 0, 0, 3 * BAR, 3 * BAR, 0, &up, &down) ==
              PAM_ERR_NOT_INITIALIZED,
          "a PamCascade accepted as a PamHybrid");
    CHECK(pam_hybrid_init(&both.h, TS, TIP_KG) == PAM_OK &&
              pam_cascade_step(&both.c, 0, 0, 3 * BAR, 3 * BAR, &up, &down) ==
                  PAM_ERR_NOT_INITIALIZED,
          "a PamHybrid accepted as a PamCascade");

    /* Bad configurations; a failed init leaves the handle unusable. */
    const struct {
        float ts, tip, f1, t_switch, f2;
        int32_t want;
    } bad[] = {
        {0.0f, 3, 30, 5, 50, PAM_ERR_INVALID_TS},
        {-0.002f, 3, 30, 5, 50, PAM_ERR_INVALID_TS},
        {NAN, 3, 30, 5, 50, PAM_ERR_INVALID_TS},
        {INFINITY, 3, 30, 5, 50, PAM_ERR_INVALID_TS},
        {0.02f, 3, 30, 5, 50, PAM_ERR_CONFIG}, /* too slow for the differentiator */
        {TS, -1, 30, 5, 50, PAM_ERR_CONFIG},
        {TS, NAN, 30, 5, 50, PAM_ERR_CONFIG},
        {TS, 3, NAN, 5, 50, PAM_ERR_CONFIG},
        {TS, 3, INFINITY, 5, 50, PAM_ERR_CONFIG},
        {TS, 3, 30, -1, 50, PAM_ERR_CONFIG},
        {TS, 3, 30, NAN, 50, PAM_ERR_CONFIG},
        {TS, 3, 30, 5, NAN, PAM_ERR_CONFIG},
        {TS, 3, 30, INFINITY, NAN, PAM_ERR_CONFIG},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        CHECK(pam_hybrid_init(&h, TS, TIP_KG) == PAM_OK, "hybrid_init before a bad init");
        int32_t rc = pam_hybrid_init_force(&h, bad[i].ts, bad[i].tip, bad[i].f1, bad[i].t_switch,
                                           bad[i].f2);
        CHECK(rc == bad[i].want, "hybrid_init_force(ts %g, tip %g, %g N, %g s, %g N) = %d, not %d",
              (double)bad[i].ts, (double)bad[i].tip, (double)bad[i].f1, (double)bad[i].t_switch,
              (double)bad[i].f2, rc, bad[i].want);
        CHECK(pam_hybrid_step(&h, 0, 0, 3 * BAR, 3 * BAR, 0, &up, &down) ==
                  PAM_ERR_NOT_INITIALIZED,
              "hybrid_step after failed init %zu", i);
    }
    CHECK(pam_hybrid_init_force(&h, TS, TIP_KG, 40, INFINITY, 0) == PAM_OK,
          "a constant force set-point (t_switch = INFINITY)");
    CHECK(pam_hybrid_preset(&h, NAN) == PAM_ERR_INVALID_ARG, "hybrid_preset(NaN)");
    CHECK(pam_hybrid_preset(&h, INFINITY) == PAM_ERR_INVALID_ARG, "hybrid_preset(inf)");
    CHECK(pam_hybrid_report(&h, NULL) == PAM_ERR_BAD_POINTER, "hybrid_report(out = NULL)");
    CHECK(pam_hybrid_pressure_refs(&h, &up, NULL) == PAM_ERR_BAD_POINTER,
          "hybrid_pressure_refs(down = NULL)");

    union {
        PamHybrid aligned;
        unsigned char raw[sizeof(PamHybrid) + PAM_HYBRID_ALIGN];
    } buf;
    memset(&buf, 0, sizeof buf);
    CHECK(pam_hybrid_init((PamHybrid *)(void *)(buf.raw + 4), TS, TIP_KG) == PAM_ERR_BAD_POINTER,
          "misaligned hybrid_init");

    /* The rig. */
    CHECK(pam_rig_init(&rig, -1.0f, rad(STOP_DEG)) == PAM_ERR_CONFIG, "rig_init(tip -1 kg)");
    CHECK(pam_rig_init(&rig, TIP_KG, NAN) == PAM_ERR_CONFIG, "rig_init(stop NaN)");
    CHECK(pam_rig_init(&rig, TIP_KG, rad(3)) == PAM_ERR_CONFIG, "rig_init(stop above 5 deg)");
    CHECK(pam_rig_read(&rig, x, &reading) == PAM_ERR_NOT_INITIALIZED, "rig_read after a bad init");
    CHECK(pam_rig_init(&rig, TIP_KG, rad(STOP_DEG)) == PAM_OK, "rig_init");
    CHECK(pam_rig_equilibrium(&rig, rad(70), 3 * BAR, x, &dp) == PAM_ERR_INVALID_ARG &&
              dp == -1.0f && x[0] == 0.0f,
          "rig_equilibrium beyond the stop");
    CHECK(pam_rig_equilibrium(&rig, rad(55), 0.0f, x, &dp) == PAM_ERR_INVALID_ARG,
          "rig_equilibrium at 0 bar");
    CHECK(pam_rig_equilibrium(&rig, rad(55), 3 * BAR, NULL, &dp) == PAM_ERR_BAD_POINTER,
          "rig_equilibrium(state = NULL)");
    CHECK(pam_rig_equilibrium(&rig, rad(55), 3 * BAR, x, &dp) == PAM_OK, "rig_equilibrium");
    memcpy(x0, x, sizeof x);
    const struct {
        float up, dt;
        uint32_t n;
    } bad_steps[] = {{5, 0.0f, 20}, {5, -TS, 20}, {5, NAN, 20},  {5, INFINITY, 20},
                     {5, TS, 0},    {5, TS, PAM_RIG_MAX_SUBSTEPS + 1}, {NAN, TS, 20}};
    for (size_t i = 0; i < sizeof bad_steps / sizeof bad_steps[0]; i++) {
        CHECK(pam_rig_step(&rig, x, bad_steps[i].up, 5, bad_steps[i].dt, bad_steps[i].n) ==
                      PAM_ERR_INVALID_ARG &&
                  memcmp(x, x0, sizeof x) == 0,
              "rig_step(%g V, dt %g, %u substeps) not refused", (double)bad_steps[i].up,
              (double)bad_steps[i].dt, bad_steps[i].n);
    }
    CHECK(pam_rig_step(&rig, NULL, 5, 5, TS, SUBSTEPS) == PAM_ERR_BAD_POINTER,
          "rig_step(state = NULL)");
    CHECK(pam_rig_read(&rig, x, NULL) == PAM_ERR_BAD_POINTER, "rig_read(out = NULL)");
    CHECK(pam_rig_read(&rig, x, &reading) == PAM_OK && reading.angle_rad == x[0] &&
              near(reading.pressure_up_pa + reading.pressure_down_pa, 2 * 3 * BAR, 1.0) &&
              reading.contact_force_n == 0.0f,
          "rig_read at rest: %g rad, %g + %g Pa, %g N", (double)reading.angle_rad,
          (double)reading.pressure_up_pa, (double)reading.pressure_down_pa,
          (double)reading.contact_force_n);
}

/* In free motion the hybrid loop is the cascade: the same first tick as
 * check_first_tick. Its estimator starts at rest, so tau_newt = S(theta),
 * the hybrid estimate is tau_newt, and the force estimate is exactly 0. */
static void check_hybrid_first_tick(void) {
    static PamHybrid h;
    PamHybridReport rep;
    float up = -1.0f, down = -1.0f, ref_up = 0.0f, ref_down = 0.0f;

    CHECK(pam_hybrid_init(&h, TS, TIP_KG) == PAM_OK, "hybrid_init(0.002, 3 kg)");
    CHECK(pam_hybrid_fault(&h) == PAM_OK && pam_hybrid_mode(&h) == PAM_MODE_POSITION,
          "fresh hybrid loop: fault %d, mode %d", pam_hybrid_fault(&h), pam_hybrid_mode(&h));
    CHECK(pam_hybrid_report(&h, &rep) == PAM_OK && isnan(rep.torque_pressure_nm) &&
              isnan(rep.torque_newton_nm) && isnan(rep.torque_estimate_nm) &&
              isnan(rep.force_estimate_n) && isnan(rep.force_reference_n) && rep.contact == 0 &&
              rep.mode == PAM_MODE_POSITION,
          "report before the first tick is not all NaN, no contact, position");
    CHECK(pam_hybrid_pressure_refs(&h, &ref_up, &ref_down) == PAM_OK && ref_up == 3 * BAR &&
              ref_down == 3 * BAR,
          "hybrid references after init: %g, %g Pa", (double)ref_up, (double)ref_down);
    CHECK(pam_hybrid_step(&h, rad(31), rad(30), 3 * BAR, 3 * BAR, 0, NULL, &down) ==
                  PAM_ERR_BAD_POINTER &&
              pam_hybrid_step(&h, rad(31), rad(30), 3 * BAR, 3 * BAR, 0, &up, NULL) ==
                  PAM_ERR_BAD_POINTER &&
              up == -1.0f && down == -1.0f,
          "hybrid_step with a NULL valve output");

    int32_t rc = pam_hybrid_step(&h, rad(31), rad(30), 3 * BAR, 3 * BAR, 0, &up, &down);
    CHECK(rc == PAM_OK && near(up, 4.16, 1e-3) && near(down, 5.84, 1e-3),
          "hybrid first tick: %d, %.6f, %.6f V, expected 4.16, 5.84", rc, (double)up,
          (double)down);
    CHECK(pam_hybrid_pressure_refs(&h, &ref_up, &ref_down) == PAM_OK &&
              near(ref_up / BAR, 2.79, 1e-3) && near(ref_down / BAR, 3.21, 1e-3),
          "hybrid first tick references %.6f, %.6f bar, expected 2.79, 3.21",
          (double)(ref_up / BAR), (double)(ref_down / BAR));
    CHECK(pam_hybrid_report(&h, &rep) == PAM_OK && isfinite(rep.torque_pressure_nm) &&
              isfinite(rep.torque_newton_nm) && rep.torque_estimate_nm == rep.torque_newton_nm &&
              fabsf(rep.force_estimate_n) < 1e-4f && isnan(rep.force_reference_n) &&
              rep.contact == 0 && rep.mode == PAM_MODE_POSITION,
          "hybrid first-tick report: tau %g %g %g N*m, F %g N, ref %g N, contact %d, mode %d",
          (double)rep.torque_pressure_nm, (double)rep.torque_newton_nm,
          (double)rep.torque_estimate_nm, (double)rep.force_estimate_n,
          (double)rep.force_reference_n, rep.contact, rep.mode);

    CHECK(pam_hybrid_step(&h, rad(31), rad(30), 3 * BAR, 3 * BAR, 0, &up, &down) == PAM_OK &&
              !near(up, 4.16, 1e-3),
          "hybrid second tick equals the first");
    CHECK(pam_hybrid_reset(&h) == PAM_OK, "hybrid_reset");
    CHECK(pam_hybrid_step(&h, rad(31), rad(30), 3 * BAR, 3 * BAR, 0, &up, &down) == PAM_OK &&
              near(up, 4.16, 1e-3) && near(down, 5.84, 1e-3),
          "hybrid first tick after reset: %.6f, %.6f V", (double)up, (double)down);
}

/* The rig, its state, and what one tick saw and commanded. */
typedef struct {
    PamRig rig;
    float x[PAM_RIG_STATES];
    PamRigReading reading;
    float up, down, ref_up, ref_down;
    PamHybridReport report;
} Bench;

/* Rig and loop from rest at equilibrium at `start_deg`, the loop preset
 * to the dP that holds it there (bumpless start). */
static int bench_start(Bench *b, PamHybrid *h, double start_deg) {
    float dp = 0.0f;
    int ok = pam_rig_init(&b->rig, TIP_KG, rad(STOP_DEG)) == PAM_OK &&
             pam_rig_equilibrium(&b->rig, rad(start_deg), 3 * BAR, b->x, &dp) == PAM_OK &&
             pam_hybrid_preset(h, dp) == PAM_OK;
    CHECK(ok, "bench start at %g deg (dP %g Pa)", start_deg, (double)dp);
    return ok;
}

/* One control tick: the encoder-quantised angle (180 000 counts a turn,
 * as pam-core's sensors), noise-free pressures and the load cell into the
 * loop; its valve commands into 2 ms of rig. Returns the loop's code, or
 * a negative code if any other call failed. */
static int32_t bench_tick(Bench *b, PamHybrid *h, double setpoint_rad) {
    if (pam_rig_read(&b->rig, b->x, &b->reading) != PAM_OK) {
        return PAM_ERR_CONFIG;
    }
    float angle = (float)(round(b->reading.angle_rad / ENCODER_RAD) * ENCODER_RAD);
    int32_t rc = pam_hybrid_step(h, (float)setpoint_rad, angle, b->reading.pressure_up_pa,
                                 b->reading.pressure_down_pa, b->reading.contact_force_n, &b->up,
                                 &b->down);
    if (pam_hybrid_report(h, &b->report) != PAM_OK ||
        pam_hybrid_pressure_refs(h, &b->ref_up, &b->ref_down) != PAM_OK ||
        pam_rig_step(&b->rig, b->x, b->up, b->down, TS, SUBSTEPS) != PAM_OK) {
        return rc < 0 ? rc : PAM_ERR_CONFIG;
    }
    return rc;
}

/* Mean of one signal over a time window. */
typedef struct {
    double sum;
    int n;
} Mean;

static void mean_add(Mean *m, double x) {
    m->sum += x;
    m->n++;
}

static double mean_of(const Mean *m) { return m->n ? m->sum / m->n : NAN; }

/* The collision (seed 000 section 7, Fig. 9-10): 3 kg at the tip, at rest
 * at 55 deg; the set-point ascends at 20 deg/s toward 70 deg and drives
 * the arm into the 61.5 deg lower stop; the contact observer hands the
 * muscles to the force PID, which tracks seed 000's force set-point (30 N,
 * 50 N from 5 s). With Table 1's gains on this rig the force settles with
 * a time constant of about 1.2 s (30 N: 28.4 N at 1 s, 29.9 N at 5 s;
 * 50 N: 48.8 N 3 s after the step), hence the windows. The arm bounces
 * once at the impact (force, position, force mode within 80 ms). Then a
 * NaN reading closes the valves and latches. */
static void check_collision(void) {
    static PamHybrid h;
    static Bench b;
    double touch_t = -1.0, first_force_t = -1.0, prev_dp_bar = NAN;
    double max_jump_bar = 0.0, max_step_bar = 0.0;
    double ref_lo_bar = 1e9, ref_hi_bar = -1e9, late_lo_deg = 1e9, late_hi_deg = -1e9;
    int mode = PAM_MODE_POSITION, handovers = 0, late_free_ticks = 0;
    Mean f30 = {0}, load30 = {0}, f50 = {0}, load50 = {0};
    float ref30 = NAN, ref50 = NAN;

    CHECK(pam_hybrid_init(&h, TS, TIP_KG) == PAM_OK, "hybrid_init");
    if (!bench_start(&b, &h, HYBRID_START_DEG)) {
        return;
    }
    for (int k = 0; k < COLLISION_TICKS; k++) {
        double t = k * (double)TS;
        double sp_deg = fmin(HYBRID_START_DEG + RAMP_DEG_S * t, RAMP_END_DEG);
        int32_t rc = bench_tick(&b, &h, rad(sp_deg));
        int ok = rc == PAM_OK && valve_ok(b.up) && valve_ok(b.down) &&
                 isfinite(b.report.force_estimate_n);
        CHECK(ok, "collision tick %d: returned %d, valves %g, %g V, force estimate %g N", k, rc,
              (double)b.up, (double)b.down, (double)b.report.force_estimate_n);
        if (!ok) {
            return;
        }
        hybrid_ticks++;
        double angle_deg = deg(b.reading.angle_rad);
        double dp_bar = (b.ref_down - b.ref_up) / 2.0 / BAR;
        if (touch_t < 0.0 && angle_deg >= STOP_DEG) {
            touch_t = t;
        }
        if (b.report.mode != mode) {
            handovers++;
            if (first_force_t < 0.0) {
                first_force_t = t;
            }
            max_jump_bar = fmax(max_jump_bar, fabs(dp_bar - prev_dp_bar));
            mode = b.report.mode;
        }
        if (k > 0) {
            max_step_bar = fmax(max_step_bar, fabs(dp_bar - prev_dp_bar));
        }
        prev_dp_bar = dp_bar;
        ref_lo_bar = fmin(ref_lo_bar, fmin(b.ref_up, b.ref_down) / BAR);
        ref_hi_bar = fmax(ref_hi_bar, fmax(b.ref_up, b.ref_down) / BAR);
        if (t >= 1.0) {
            late_free_ticks += b.report.mode != PAM_MODE_FORCE || !b.report.contact;
            late_lo_deg = fmin(late_lo_deg, angle_deg);
            late_hi_deg = fmax(late_hi_deg, angle_deg);
        }
        if (t >= 4.5 && t < 5.0) {
            mean_add(&f30, b.report.force_estimate_n);
            mean_add(&load30, b.reading.contact_force_n);
            ref30 = b.report.force_reference_n;
        }
        if (t >= 8.5) {
            mean_add(&f50, b.report.force_estimate_n);
            mean_add(&load50, b.reading.contact_force_n);
            ref50 = b.report.force_reference_n;
        }
    }
    CHECK(touch_t > 0.0, "the arm never reached the %g deg stop", STOP_DEG);
    CHECK(first_force_t >= touch_t && first_force_t - touch_t < 0.05,
          "force mode from %.3f s, the arm reached the stop at %.3f s", first_force_t, touch_t);
    /* Seed 000's supervisor hands over bumplessly: at a hand-over tick dP
     * moves by no more than an ordinary controller step (pam-core's own
     * test: 0.05 bar). The force PID's first steps after the impact move it
     * by about 0.5 bar a tick (the estimate swings as the estimator cross-
     * fades to tau_pres); no tick moves it by 1 bar. */
    CHECK(max_jump_bar < 0.05, "dP jumped %.4f bar at a hand-over (%d hand-overs)", max_jump_bar,
          handovers);
    CHECK(max_step_bar < 1.0, "dP moved %.4f bar in one tick", max_step_bar);
    CHECK(late_free_ticks == 0, "%d ticks after 1 s out of force mode or contact", late_free_ticks);
    CHECK(late_lo_deg > STOP_DEG - 0.2 && late_hi_deg < STOP_DEG + 0.5,
          "after 1 s the angle spans %.3f..%.3f deg, not held at the %g deg stop", late_lo_deg,
          late_hi_deg, STOP_DEG);
    CHECK(ref_lo_bar >= 0.0 && ref_hi_bar <= 6.0, "pressure references %.3f..%.3f bar", ref_lo_bar,
          ref_hi_bar);
    CHECK(ref30 == 30.0f && fabs(mean_of(&f30) - 30.0) < 3.0,
          "4.5..5 s: force estimate %.2f N, reference %g N; want 30 +/- 3 N", mean_of(&f30),
          (double)ref30);
    /* The estimator's model is the rig's (same muscle, geometry and arm),
     * so at rest in contact it reads the load cell. */
    CHECK(fabs(mean_of(&load30) - 30.0) < 3.0 && fabs(mean_of(&f30) - mean_of(&load30)) < 1.0,
          "4.5..5 s: load cell %.2f N, estimate %.2f N", mean_of(&load30), mean_of(&f30));
    CHECK(ref50 == 50.0f && fabs(mean_of(&f50) - 50.0) < 3.0 &&
              fabs(mean_of(&f50) - mean_of(&load50)) < 1.0,
          "8.5..9 s: force estimate %.2f N, load cell %.2f N, reference %g N; want 50 +/- 3 N",
          mean_of(&f50), mean_of(&load50), (double)ref50);

    /* The safety gate, pushing against the stop: a NaN angle closes both
     * valves, and they stay closed on finite readings until reset. */
    int32_t rc = pam_hybrid_step(&h, rad(RAMP_END_DEG), NAN, b.reading.pressure_up_pa,
                                 b.reading.pressure_down_pa, b.reading.contact_force_n, &b.up,
                                 &b.down);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && b.up == 5.0f && b.down == 5.0f,
          "NaN angle in force mode: %d, %g, %g V", rc, (double)b.up, (double)b.down);
    for (int k = 0; k < HOLD_TICKS; k++) {
        rc = bench_tick(&b, &h, rad(RAMP_END_DEG));
        CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && b.up == 5.0f && b.down == 5.0f,
              "held fault, tick %d: %d, %g, %g V", k, rc, (double)b.up, (double)b.down);
        hybrid_ticks++;
    }
    CHECK(pam_hybrid_fault(&h) == PAM_FAULT_NONFINITE_MEASUREMENT, "hybrid fault not latched");
    CHECK(pam_hybrid_reset(&h) == PAM_OK && pam_hybrid_fault(&h) == PAM_OK &&
              pam_hybrid_mode(&h) == PAM_MODE_POSITION,
          "hybrid reset: fault %d, mode %d", pam_hybrid_fault(&h), pam_hybrid_mode(&h));

    const struct {
        float sp, angle, p_up, load;
        int32_t want;
    } bad_inputs[] = {
        {rad(60), rad(60), 3 * BAR, NAN, PAM_FAULT_NONFINITE_MEASUREMENT},
        {rad(60), rad(60), INFINITY, 0, PAM_FAULT_NONFINITE_MEASUREMENT},
        {NAN, rad(60), 3 * BAR, 0, PAM_FAULT_NONFINITE_SETPOINT},
        {rad(60), 1.0e38f, 3 * BAR, 0, PAM_FAULT_MEASUREMENT_OUT_OF_RANGE},
        {1.0e38f, rad(60), 3 * BAR, 0, PAM_FAULT_NONFINITE_COMMAND},
    };
    for (size_t i = 0; i < sizeof bad_inputs / sizeof bad_inputs[0]; i++) {
        pam_hybrid_reset(&h);
        rc = pam_hybrid_step(&h, bad_inputs[i].sp, bad_inputs[i].angle, bad_inputs[i].p_up,
                             3 * BAR, bad_inputs[i].load, &b.up, &b.down);
        CHECK(rc == bad_inputs[i].want && b.up == 5.0f && b.down == 5.0f,
              "bad input %zu: %d (want %d), %g, %g V", i, rc, bad_inputs[i].want, (double)b.up,
              (double)b.down);
    }
}

/* pam_hybrid_init_force: the same collision tracking a constant 40 N. */
static void check_constant_force(void) {
    static PamHybrid h;
    static Bench b;
    Mean f = {0};
    int late_free_ticks = 0;

    CHECK(pam_hybrid_init_force(&h, TS, TIP_KG, 40.0f, INFINITY, 0.0f) == PAM_OK,
          "hybrid_init_force(40 N)");
    if (!bench_start(&b, &h, HYBRID_START_DEG)) {
        return;
    }
    for (int k = 0; k < CONSTANT_FORCE_TICKS; k++) {
        double t = k * (double)TS;
        int32_t rc = bench_tick(&b, &h, rad(fmin(HYBRID_START_DEG + RAMP_DEG_S * t, RAMP_END_DEG)));
        int ok = rc == PAM_OK && valve_ok(b.up) && valve_ok(b.down);
        CHECK(ok, "40 N tick %d: returned %d, valves %g, %g V", k, rc, (double)b.up,
              (double)b.down);
        if (!ok) {
            return;
        }
        hybrid_ticks++;
        if (t >= 1.0) {
            late_free_ticks += b.report.mode != PAM_MODE_FORCE ||
                               b.report.force_reference_n != 40.0f;
        }
        if (t >= 3.5) {
            mean_add(&f, b.report.force_estimate_n);
        }
    }
    CHECK(late_free_ticks == 0 && fabs(mean_of(&f) - 40.0) < 3.0,
          "40 N set-point: %.2f N over 3.5..4 s, %d ticks after 1 s off force mode or 40 N",
          mean_of(&f), late_free_ticks);

    /* pam_hybrid_set_force at run time: down to 25 N, pressing on. */
    CHECK(pam_hybrid_set_force(&h, NAN) == PAM_ERR_INVALID_ARG, "set_force(NaN) accepted");
    CHECK(pam_hybrid_set_force(NULL, 25.0f) < 0, "set_force(NULL) accepted");
    CHECK(pam_hybrid_set_force(&h, 25.0f) == PAM_OK, "set_force(25 N)");
    Mean g = {0};
    for (int k = 0; k < CONSTANT_FORCE_TICKS; k++) {
        int32_t rc = bench_tick(&b, &h, rad(RAMP_END_DEG));
        CHECK(rc == PAM_OK && valve_ok(b.up) && valve_ok(b.down), "25 N tick %d: %d", k, rc);
        if (rc != PAM_OK) {
            return;
        }
        hybrid_ticks++;
        if (k * (double)TS >= 3.5) {
            mean_add(&g, b.report.force_estimate_n);
        }
    }
    CHECK(b.report.mode == PAM_MODE_FORCE && fabs(mean_of(&g) - 25.0) < 3.0,
          "25 N after set_force: %.2f N over the last 0.5 s, mode %d", mean_of(&g),
          b.report.mode);
}

/* ------------------------------------------------------------------ */
/* The seed 003 7-axis arm, against pam-core's seed 003 arm.           */

static const float ARM_TS = 0.0005f;      /* seed 003: 0.5 ms */
static const uint32_t ARM_SUBSTEPS = 5;   /* 0.1 ms RK4 steps, as pam-core's simulator */
static const float ARM_P0 = 3.0e5f;       /* the seed 000 cascade's mean pressure */
/* Inside every joint's travel (muscle joints about +/-38, 46, 49, 43, 43 deg). */
static const double ARM_POSE_DEG[PAM_ARM7_JOINTS] = {0, 30, 0, 45, 0, 20, 0};
static const double ARM_MOVE_DEG = 10.0;  /* joint 2 (index 1) */
static const double ARM_MOVE_S = 0.5;     /* a minimum-jerk move */
enum {
    ARM_HOLD_TICKS = 4000,   /* 2 s */
    ARM_MOVE_TICKS = 4000,   /* the 0.5 s move and 1.5 s after it */
    ARM_SETTLED_TICKS = 3000, /* from 1.5 s after the move's start */
    ARM_FAULT_TICKS = 100,
};

static PamArm7 arm_never_initialised;
static PamArm7Plant arm_plant_never_initialised;
/* Closed-loop arm ticks, and how many of them ran seed 003's loop
 * (flatness-based pressure control and the disturbance observer). */
static int arm_ticks;
static int arm_seed003_ticks;

/* Joints 3 and 5 are motors, the others muscle pairs. */
static int arm_is_motor(int k) { return k == 2 || k == 4; }

static void arm_pose(float q[PAM_ARM7_JOINTS]) {
    for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
        q[k] = rad(ARM_POSE_DEG[k]);
    }
}

/* Finite; valves within 0..10 V on the muscle joints and 0 on the motors;
 * motor torques within the larger drive's 20 N*m, 0 on the muscles. */
static int arm_command_ok(const PamArm7Command *c) {
    for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
        int ok = arm_is_motor(k)
                     ? c->valve_up_v[k] == 0.0f && c->valve_down_v[k] == 0.0f &&
                           isfinite(c->motor_torque_nm[k]) && fabsf(c->motor_torque_nm[k]) <= 20.0f
                     : valve_ok(c->valve_up_v[k]) && valve_ok(c->valve_down_v[k]) &&
                           c->motor_torque_nm[k] == 0.0f;
        if (!ok) {
            return 0;
        }
    }
    return 1;
}

/* The safe command: muscle valves at 5 V with references at P0, motors
 * at 0 N*m (their valves at 0: they have none). */
static int arm_command_safe(const PamArm7Command *c) {
    for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
        int ok = arm_is_motor(k) ? c->motor_torque_nm[k] == 0.0f && c->valve_up_v[k] == 0.0f &&
                                       c->valve_down_v[k] == 0.0f
                                 : c->valve_up_v[k] == 5.0f && c->valve_down_v[k] == 5.0f &&
                                       c->pressure_ref_up_pa[k] == ARM_P0 &&
                                       c->pressure_ref_down_pa[k] == ARM_P0 &&
                                       c->motor_torque_nm[k] == 0.0f;
        if (!ok) {
            return 0;
        }
    }
    return 1;
}

/* The arm, its state, the loop's target and what one tick saw and did. */
typedef struct {
    PamArm7Plant plant;
    float x[PAM_ARM7_STATES];
    float hold[PAM_ARM7_JOINTS];
    PamArm7Target target;
    PamArm7Reading reading;
    PamArm7Command cmd;
    int seed003; /* the loop runs flatness and the observer */
    int blind;   /* the loop reads the tool's force/torque sensor as 0 */
} ArmBench;

/* Counts one closed-loop tick of b's loop. */
static void arm_count(const ArmBench *b) {
    arm_ticks++;
    arm_seed003_ticks += b->seed003;
}

/* Arm at rest at equilibrium at ARM_POSE_DEG (hysteresis unloaded there),
 * the target the pose at rest, the plant without wrench; the loop not yet
 * built. */
static int arm_bench_plant(ArmBench *b) {
    float q[PAM_ARM7_JOINTS];
    arm_pose(q);
    memset(&b->target, 0, sizeof b->target);
    memcpy(b->target.position_rad, q, sizeof q);
    b->seed003 = 0;
    b->blind = 0;
    return pam_arm7_plant_init(&b->plant) == PAM_OK &&
           pam_arm7_plant_equilibrium(&b->plant, q, ARM_P0, b->x, b->hold) == PAM_OK;
}

/* The plant of arm_bench_plant, the loop built for the pose by
 * pam_arm7_init with feed-forward `ff`. The loop is not preset: a cold
 * start. */
static int arm_bench_start(ArmBench *b, PamArm7 *a, int32_t ff) {
    float q[PAM_ARM7_JOINTS];
    arm_pose(q);
    int ok = arm_bench_plant(b) && pam_arm7_init(a, q, ff, ARM_TS) == PAM_OK;
    CHECK(ok, "arm bench start (feed-forward %d)", ff);
    return ok;
}

/* The same with the loop of pam_arm7_init_options(*o), cold. */
static int arm_bench_start_options(ArmBench *b, PamArm7 *a, const PamArm7Options *o) {
    float q[PAM_ARM7_JOINTS];
    arm_pose(q);
    int ok = arm_bench_plant(b) && pam_arm7_init_options(a, q, o) == PAM_OK;
    b->seed003 = o->pressure == PAM_PRESSURE_FLATNESS && o->observer_gain_per_s > 0.0f;
    CHECK(ok, "arm bench start (feed-forward %d, pressure %d, K_O %g)", o->feedforward,
          o->pressure, (double)o->observer_gain_per_s);
    return ok;
}

/* One control tick: the noise-free readings into the loop, its command
 * into 0.5 ms of arm (5 RK4 steps). Returns the loop's code, or a negative
 * code if any other call failed. */
static int32_t arm_bench_tick(ArmBench *b, PamArm7 *a) {
    if (pam_arm7_plant_read(&b->plant, b->x, &b->reading) != PAM_OK) {
        return PAM_ERR_CONFIG;
    }
    if (b->blind) {
        memset(b->reading.wrench, 0, sizeof b->reading.wrench);
    }
    int32_t rc = pam_arm7_step(a, &b->target, &b->reading, &b->cmd);
    if (pam_arm7_plant_step(&b->plant, b->x, &b->cmd, ARM_TS, ARM_SUBSTEPS) != PAM_OK) {
        return rc < 0 ? rc : PAM_ERR_CONFIG;
    }
    return rc;
}

/* |q_k - target_k| (deg) after the tick's plant step, the true angle. */
static double arm_error_deg(const ArmBench *b, int k) {
    return fabs(deg((double)b->x[6 * k] - (double)b->target.position_rad[k]));
}

/* Runs `ticks` ticks holding (or moving) as the target says; the largest
 * error of each joint into err_deg (max-accumulated). 0 on a failed tick. */
static int arm_run(ArmBench *b, PamArm7 *a, int ticks, double err_deg[PAM_ARM7_JOINTS],
                   const char *what) {
    for (int i = 0; i < ticks; i++) {
        int32_t rc = arm_bench_tick(b, a);
        int ok = rc == PAM_OK && arm_command_ok(&b->cmd);
        CHECK(ok, "arm %s tick %d: returned %d", what, i, rc);
        if (!ok) {
            return 0;
        }
        arm_count(b);
        for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
            err_deg[k] = fmax(err_deg[k], arm_error_deg(b, k));
        }
    }
    return 1;
}

static double max_of(const double v[PAM_ARM7_JOINTS]) {
    double m = 0.0;
    for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
        m = fmax(m, v[k]);
    }
    return m;
}

static int all_nan(const float *v, int n) {
    for (int i = 0; i < n; i++) {
        if (!isnan(v[i])) {
            return 0;
        }
    }
    return 1;
}

static int all_finite(const float *v, int n) {
    for (int i = 0; i < n; i++) {
        if (!isfinite(v[i])) {
            return 0;
        }
    }
    return 1;
}

/* Minimum-jerk position, velocity, acceleration of a `dist` move over
 * `dur` seconds at time t from its start. */
static void min_jerk(double t, double dur, double dist, double *p, double *v, double *acc) {
    double s = t <= 0.0 ? 0.0 : t >= dur ? 1.0 : t / dur;
    *p = dist * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    *v = dist * s * s * (30.0 - 60.0 * s + 30.0 * s * s) / dur;
    *acc = dist * s * (60.0 - 180.0 * s + 120.0 * s * s) / (dur * dur);
    if (t <= 0.0 || t >= dur) {
        *v = 0.0;
        *acc = 0.0;
    }
}

static void check_arm_abi_and_bad_calls(void) {
    static PamArm7 a;
    static PamArm7Plant plant;
    float q[PAM_ARM7_JOINTS], hold[PAM_ARM7_JOINTS], tau[PAM_ARM7_JOINTS], f3[3] = {-1, -1, -1};
    float x[PAM_ARM7_STATES];
    const float push[6] = {1.0f, -2.0f, 3.0f, 0.1f, -0.2f, 0.3f};
    PamArm7Target target;
    PamArm7Reading reading;
    PamArm7Command cmd, untouched;

    CHECK(pam_arm7_size() == sizeof(PamArm7) && pam_arm7_align() == _Alignof(PamArm7),
          "PamArm7: %zu bytes, %zu-aligned in C; %zu, %zu in Rust", sizeof(PamArm7),
          _Alignof(PamArm7), pam_arm7_size(), pam_arm7_align());
    CHECK(pam_arm7_plant_size() == sizeof(PamArm7Plant) &&
              pam_arm7_plant_align() == _Alignof(PamArm7Plant),
          "PamArm7Plant: %zu bytes, %zu-aligned in C; %zu, %zu in Rust", sizeof(PamArm7Plant),
          _Alignof(PamArm7Plant), pam_arm7_plant_size(), pam_arm7_plant_align());
    /* The Rust side asserts the same at compile time. */
    CHECK(sizeof(PamArm7Target) == 84 && sizeof(PamArm7Reading) == 108 &&
              sizeof(PamArm7Command) == 140,
          "arm structs: %zu, %zu, %zu bytes", sizeof(PamArm7Target), sizeof(PamArm7Reading),
          sizeof(PamArm7Command));

    arm_pose(q);
    memset(&target, 0, sizeof target);
    memcpy(target.position_rad, q, sizeof q);
    memset(&reading, 0, sizeof reading);
    memcpy(reading.angle_rad, q, sizeof q);
    memset(&untouched, 0x5a, sizeof untouched); /* a pattern no call writes */
    cmd = untouched;
    for (int i = 0; i < PAM_ARM7_STATES; i++) {
        x[i] = -1.0f;
    }
    for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
        hold[k] = -1.0f;
        tau[k] = -1.0f;
    }

    /* NULL handles and pointers. */
    CHECK(pam_arm7_init(NULL, q, PAM_FEEDFORWARD_GRAVITY, ARM_TS) == PAM_ERR_BAD_POINTER,
          "arm7_init(NULL)");
    CHECK(pam_arm7_step(NULL, &target, &reading, &cmd) == PAM_ERR_BAD_POINTER,
          "arm7_step(NULL, ...)");
    CHECK(pam_arm7_preset(NULL, &target, &reading, hold) == PAM_ERR_BAD_POINTER,
          "arm7_preset(NULL, ...)");
    CHECK(pam_arm7_reset(NULL) == PAM_ERR_BAD_POINTER, "arm7_reset(NULL)");
    CHECK(pam_arm7_fault(NULL) == PAM_ERR_BAD_POINTER, "arm7_fault(NULL)");
    CHECK(pam_arm7_feedforward(NULL, tau) == PAM_ERR_BAD_POINTER, "arm7_feedforward(NULL)");
    CHECK(pam_arm7_disturbance(NULL, tau) == PAM_ERR_BAD_POINTER, "arm7_disturbance(NULL)");
    CHECK(pam_arm7_tool_force(NULL, f3) == PAM_ERR_BAD_POINTER, "arm7_tool_force(NULL)");
    CHECK(pam_arm7_init_options(&a, NULL, NULL) == PAM_ERR_BAD_POINTER,
          "arm7_init_options(pose, options NULL)");
    CHECK(pam_arm7_plant_set_wrench(NULL, push) == PAM_ERR_BAD_POINTER,
          "arm7_plant_set_wrench(NULL, ...)");
    CHECK(pam_arm7_plant_init(NULL) == PAM_ERR_BAD_POINTER, "arm7_plant_init(NULL)");
    CHECK(pam_arm7_plant_equilibrium(NULL, q, ARM_P0, x, hold) == PAM_ERR_BAD_POINTER,
          "arm7_plant_equilibrium(NULL, ...)");
    CHECK(pam_arm7_plant_step(NULL, x, &cmd, ARM_TS, ARM_SUBSTEPS) == PAM_ERR_BAD_POINTER,
          "arm7_plant_step(NULL, ...)");
    CHECK(pam_arm7_plant_read(NULL, x, &reading) == PAM_ERR_BAD_POINTER,
          "arm7_plant_read(NULL, ...)");

    /* Zero-filled storage is refused until init. */
    CHECK(pam_arm7_step(&arm_never_initialised, &target, &reading, &cmd) ==
              PAM_ERR_NOT_INITIALIZED,
          "arm7_step before init");
    CHECK(pam_arm7_preset(&arm_never_initialised, &target, &reading, hold) ==
              PAM_ERR_NOT_INITIALIZED,
          "arm7_preset before init");
    CHECK(pam_arm7_reset(&arm_never_initialised) == PAM_ERR_NOT_INITIALIZED,
          "arm7_reset before init");
    CHECK(pam_arm7_fault(&arm_never_initialised) == PAM_ERR_NOT_INITIALIZED,
          "arm7_fault before init");
    CHECK(pam_arm7_feedforward(&arm_never_initialised, tau) == PAM_ERR_NOT_INITIALIZED,
          "arm7_feedforward before init");
    CHECK(pam_arm7_disturbance(&arm_never_initialised, tau) == PAM_ERR_NOT_INITIALIZED,
          "arm7_disturbance before init");
    CHECK(pam_arm7_tool_force(&arm_never_initialised, f3) == PAM_ERR_NOT_INITIALIZED,
          "arm7_tool_force before init");
    CHECK(pam_arm7_plant_set_wrench(&arm_plant_never_initialised, push) ==
              PAM_ERR_NOT_INITIALIZED,
          "arm7_plant_set_wrench before init");
    CHECK(pam_arm7_plant_equilibrium(&arm_plant_never_initialised, q, ARM_P0, x, hold) ==
              PAM_ERR_NOT_INITIALIZED,
          "arm7_plant_equilibrium before init");
    CHECK(pam_arm7_plant_step(&arm_plant_never_initialised, x, &cmd, ARM_TS, ARM_SUBSTEPS) ==
              PAM_ERR_NOT_INITIALIZED,
          "arm7_plant_step before init");
    CHECK(pam_arm7_plant_read(&arm_plant_never_initialised, x, &reading) ==
              PAM_ERR_NOT_INITIALIZED,
          "arm7_plant_read before init");
    CHECK(memcmp(&cmd, &untouched, sizeof cmd) == 0 && x[0] == -1.0f && hold[0] == -1.0f &&
              tau[0] == -1.0f && f3[0] == -1.0f && reading.wrench[0] == 0.0f,
          "a refused arm call wrote its outputs");

    /* Each handle has its own magic word. */
    union {
        PamArm7 a;
        PamArm7Plant p;
        PamHybrid h;
    } both;
    memset(&both, 0, sizeof both);
    CHECK(pam_arm7_plant_init(&both.p) == PAM_OK &&
              pam_arm7_step(&both.a, &target, &reading, &cmd) == PAM_ERR_NOT_INITIALIZED,
          "a PamArm7Plant accepted as a PamArm7");
    CHECK(pam_arm7_init(&both.a, q, PAM_FEEDFORWARD_GRAVITY, ARM_TS) == PAM_OK &&
              pam_arm7_plant_read(&both.p, x, &reading) == PAM_ERR_NOT_INITIALIZED &&
              pam_hybrid_fault(&both.h) == PAM_ERR_NOT_INITIALIZED,
          "a PamArm7 accepted as a PamArm7Plant or a PamHybrid");
    CHECK(pam_hybrid_init(&both.h, TS, TIP_KG) == PAM_OK &&
              pam_arm7_fault(&both.a) == PAM_ERR_NOT_INITIALIZED,
          "a PamHybrid accepted as a PamArm7");

    /* Bad init arguments; a failed init leaves the handle unusable. */
    float nan_pose[PAM_ARM7_JOINTS], far_pose[PAM_ARM7_JOINTS], inf_pose[PAM_ARM7_JOINTS];
    memcpy(nan_pose, q, sizeof q);
    memcpy(far_pose, q, sizeof q);
    memcpy(inf_pose, q, sizeof q);
    nan_pose[3] = NAN;
    far_pose[1] = rad(60);      /* joint 2's travel is about +/-46 deg */
    inf_pose[2] = -INFINITY;
    const struct {
        const float *pose;
        int32_t ff;
        float ts;
        int32_t want;
    } bad[] = {
        {q, PAM_FEEDFORWARD_GRAVITY, 0.0f, PAM_ERR_INVALID_TS},
        {q, PAM_FEEDFORWARD_GRAVITY, -ARM_TS, PAM_ERR_INVALID_TS},
        {q, PAM_FEEDFORWARD_GRAVITY, NAN, PAM_ERR_INVALID_TS},
        {q, PAM_FEEDFORWARD_GRAVITY, INFINITY, PAM_ERR_INVALID_TS},
        {q, -1, ARM_TS, PAM_ERR_INVALID_ARG},
        {q, 3, ARM_TS, PAM_ERR_INVALID_ARG},
        {nan_pose, PAM_FEEDFORWARD_GRAVITY, ARM_TS, PAM_ERR_INVALID_ARG},
        {far_pose, PAM_FEEDFORWARD_GRAVITY, ARM_TS, PAM_ERR_INVALID_ARG},
        {inf_pose, PAM_FEEDFORWARD_NONE, ARM_TS, PAM_ERR_INVALID_ARG},
        {NULL, PAM_FEEDFORWARD_GRAVITY, ARM_TS, PAM_ERR_BAD_POINTER},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        CHECK(pam_arm7_init(&a, q, PAM_FEEDFORWARD_GRAVITY, ARM_TS) == PAM_OK,
              "arm7_init before a bad init");
        int32_t rc = pam_arm7_init(&a, bad[i].pose, bad[i].ff, bad[i].ts);
        CHECK(rc == bad[i].want, "bad arm7_init %zu (ff %d, ts %g) = %d, not %d", i, bad[i].ff,
              (double)bad[i].ts, rc, bad[i].want);
        CHECK(pam_arm7_step(&a, &target, &reading, &cmd) == PAM_ERR_NOT_INITIALIZED &&
                  pam_arm7_fault(&a) == PAM_ERR_NOT_INITIALIZED,
              "arm7 usable after failed init %zu", i);
    }
    union {
        PamArm7 aligned;
        unsigned char raw[sizeof(PamArm7) + PAM_ARM7_ALIGN];
    } buf;
    memset(&buf, 0, sizeof buf);
    CHECK(pam_arm7_init((PamArm7 *)(void *)(buf.raw + 4), q, PAM_FEEDFORWARD_GRAVITY, ARM_TS) ==
              PAM_ERR_BAD_POINTER,
          "misaligned arm7_init");

    /* The options: the defaults are seed 003's loop; init_options
     * refuses what init refuses, and the new options on their own. */
    PamArm7Options opt, seed003;
    PamArm7Command some;
    memset(&seed003, 0x5a, sizeof seed003);
    CHECK(sizeof(PamArm7Options) == 20 && pam_arm7_options_default(NULL) == PAM_ERR_BAD_POINTER &&
              pam_arm7_options_default(&seed003) == PAM_OK && seed003.ts_s == ARM_TS &&
              seed003.feedforward == PAM_FEEDFORWARD_FULL &&
              seed003.pressure == PAM_PRESSURE_FLATNESS && seed003.observer_gain_per_s == 20.0f &&
              seed003.safe_state == PAM_SAFE_HOLD_PRESSURE,
          "arm7_options_default: %zu bytes, ts %g, feed-forward %d, pressure %d, K_O %g, safe "
          "state %d",
          sizeof(PamArm7Options), (double)seed003.ts_s, seed003.feedforward, seed003.pressure,
          (double)seed003.observer_gain_per_s, seed003.safe_state);
    CHECK(pam_arm7_init_options(NULL, q, &seed003) == PAM_ERR_BAD_POINTER &&
              pam_arm7_init_options((PamArm7 *)(void *)(buf.raw + 4), q, &seed003) ==
                  PAM_ERR_BAD_POINTER,
          "arm7_init_options(out NULL or misaligned)");
    union {
        PamArm7Options o;
        unsigned char raw[sizeof(PamArm7Options) + 4];
    } obuf;
    memset(&obuf, 0, sizeof obuf);
    memcpy(obuf.raw + 1, &seed003, sizeof seed003);
    const struct {
        float ts;
        int32_t ff, pressure;
        float k_o;
        const float *pose;
        int32_t want;
        int32_t safe_state;
    } bad_options[] = {
        {0.0f, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_FLATNESS, 20.0f, q, PAM_ERR_INVALID_TS, PAM_SAFE_HOLD_PRESSURE},
        {-ARM_TS, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_FLATNESS, 20.0f, q, PAM_ERR_INVALID_TS, PAM_SAFE_HOLD_PRESSURE},
        {NAN, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_FLATNESS, 20.0f, q, PAM_ERR_INVALID_TS, PAM_SAFE_HOLD_PRESSURE},
        {INFINITY, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_PI, 0.0f, q, PAM_ERR_INVALID_TS, PAM_SAFE_HOLD_PRESSURE},
        {ARM_TS, 3, PAM_PRESSURE_FLATNESS, 20.0f, q, PAM_ERR_INVALID_ARG, PAM_SAFE_HOLD_PRESSURE},
        {ARM_TS, -1, PAM_PRESSURE_PI, 0.0f, q, PAM_ERR_INVALID_ARG, PAM_SAFE_HOLD_PRESSURE},
        {ARM_TS, PAM_FEEDFORWARD_FULL, 2, 20.0f, q, PAM_ERR_INVALID_ARG, PAM_SAFE_HOLD_PRESSURE},
        {ARM_TS, PAM_FEEDFORWARD_FULL, -1, 0.0f, q, PAM_ERR_INVALID_ARG, PAM_SAFE_HOLD_PRESSURE},
        {ARM_TS, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_FLATNESS, -1.0f, q, PAM_ERR_INVALID_ARG, PAM_SAFE_HOLD_PRESSURE},
        {ARM_TS, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_FLATNESS, NAN, q, PAM_ERR_INVALID_ARG, PAM_SAFE_HOLD_PRESSURE},
        {ARM_TS, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_PI, INFINITY, q, PAM_ERR_INVALID_ARG, PAM_SAFE_HOLD_PRESSURE},
        {ARM_TS, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_FLATNESS, 20.0f, far_pose,
         PAM_ERR_INVALID_ARG, PAM_SAFE_HOLD_PRESSURE},
        {ARM_TS, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_FLATNESS, 20.0f, nan_pose,
         PAM_ERR_INVALID_ARG, PAM_SAFE_HOLD_PRESSURE},
        /* 10 ms: 2 pi 30 Hz ts = 1.9, beyond the velocity filters' reach */
        {0.01f, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_FLATNESS, 0.0f, q, PAM_ERR_CONFIG, PAM_SAFE_HOLD_PRESSURE},
        {0.01f, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_PI, 20.0f, q, PAM_ERR_CONFIG, PAM_SAFE_HOLD_PRESSURE},
        {ARM_TS, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_FLATNESS, 20.0f, NULL, PAM_ERR_BAD_POINTER, PAM_SAFE_HOLD_PRESSURE},
        {ARM_TS, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_FLATNESS, 20.0f, q, PAM_ERR_INVALID_ARG, 3},
        {ARM_TS, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_PI, 0.0f, q, PAM_ERR_INVALID_ARG, -1},
    };
    for (size_t i = 0; i < sizeof bad_options / sizeof bad_options[0]; i++) {
        opt = (PamArm7Options){bad_options[i].ts, bad_options[i].ff, bad_options[i].pressure,
                               bad_options[i].k_o, bad_options[i].safe_state};
        CHECK(pam_arm7_init_options(&a, q, &seed003) == PAM_OK,
              "arm7_init_options before a bad one");
        int32_t rc = pam_arm7_init_options(&a, bad_options[i].pose, &opt);
        CHECK(rc == bad_options[i].want &&
                  pam_arm7_step(&a, &target, &reading, &some) == PAM_ERR_NOT_INITIALIZED &&
                  pam_arm7_fault(&a) == PAM_ERR_NOT_INITIALIZED,
              "bad arm7_init_options %zu (ts %g, ff %d, pressure %d, K_O %g) = %d, not %d, or "
              "the handle stayed usable",
              i, (double)opt.ts_s, opt.feedforward, opt.pressure, (double)opt.observer_gain_per_s,
              rc, bad_options[i].want);
    }
    CHECK(pam_arm7_init_options(&a, q, &seed003) == PAM_OK &&
              pam_arm7_init_options(&a, q, NULL) == PAM_ERR_BAD_POINTER &&
              pam_arm7_fault(&a) == PAM_ERR_NOT_INITIALIZED &&
              pam_arm7_init_options(&a, q, &seed003) == PAM_OK &&
              pam_arm7_init_options(&a, q, (const PamArm7Options *)(const void *)(obuf.raw + 1)) ==
                  PAM_ERR_BAD_POINTER &&
              pam_arm7_fault(&a) == PAM_ERR_NOT_INITIALIZED,
          "arm7_init_options(options NULL or misaligned)");
    /* 0 switches the observer off; slow loops without flatness or observer
     * build as pam_arm7_init builds them. */
    opt = (PamArm7Options){0.01f, PAM_FEEDFORWARD_GRAVITY, PAM_PRESSURE_PI, 0.0f,
                           PAM_SAFE_HOLD_PRESSURE};
    CHECK(pam_arm7_init_options(&a, q, &opt) == PAM_OK && pam_arm7_init(&a, q, 0, 0.01f) == PAM_OK,
          "a 10 ms loop with PI pressure loops and no observer");
    opt = (PamArm7Options){ARM_TS, PAM_FEEDFORWARD_GRAVITY, PAM_PRESSURE_FLATNESS, 0.0f,
                           PAM_SAFE_HOLD_PRESSURE};
    CHECK(pam_arm7_init_options(&a, q, &opt) == PAM_OK &&
              pam_arm7_step(&a, &target, &reading, &some) == PAM_OK &&
              pam_arm7_disturbance(&a, tau) == PAM_OK && all_nan(tau, 7) &&
              pam_arm7_tool_force(&a, f3) == PAM_OK && all_nan(f3, 3) &&
              pam_arm7_feedforward(&a, tau) == PAM_OK && all_finite(tau, 7),
          "flatness without observer: disturbance %g, tool force %g", (double)tau[0],
          (double)f3[0]);

    /* A refused step does not advance the loop: after one with a NULL
     * output, the next tick equals a fresh loop's first. */
    static PamArm7 fresh;
    PamArm7Command first;
    CHECK(pam_arm7_init(&a, q, PAM_FEEDFORWARD_NONE, ARM_TS) == PAM_OK &&
              pam_arm7_init(&fresh, q, PAM_FEEDFORWARD_NONE, ARM_TS) == PAM_OK,
          "arm7_init");
    for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
        reading.pressure_up_pa[k] = arm_is_motor(k) ? 0.0f : ARM_P0;
        reading.pressure_down_pa[k] = arm_is_motor(k) ? 0.0f : ARM_P0;
    }
    target.position_rad[1] += rad(1);
    unsigned char odd[sizeof(PamArm7Reading) + 4];
    memcpy(odd + 1, &reading, sizeof reading);
    CHECK(pam_arm7_step(&a, &target, &reading, NULL) == PAM_ERR_BAD_POINTER &&
              pam_arm7_step(&a, NULL, &reading, &cmd) == PAM_ERR_BAD_POINTER &&
              pam_arm7_step(&a, &target, NULL, &cmd) == PAM_ERR_BAD_POINTER &&
              pam_arm7_step(&a, &target, (const PamArm7Reading *)(const void *)(odd + 1), &cmd) ==
                  PAM_ERR_BAD_POINTER &&
              memcmp(&cmd, &untouched, sizeof cmd) == 0,
          "arm7_step with a NULL or misaligned pointer");
    CHECK(pam_arm7_step(&a, &target, &reading, &cmd) == PAM_OK &&
              pam_arm7_step(&fresh, &target, &reading, &first) == PAM_OK &&
              memcmp(&cmd, &first, sizeof cmd) == 0 && arm_command_ok(&cmd),
          "a refused arm7_step advanced the loop");
    /* Joint 2 one degree below its target at 3 bar: it is commanded up
     * (more pressure in the +q muscle). */
    CHECK(cmd.pressure_ref_down_pa[1] > ARM_P0 && cmd.pressure_ref_up_pa[1] < ARM_P0 &&
              cmd.valve_down_v[1] > 5.0f && cmd.valve_up_v[1] < 5.0f,
          "joint 2 below its target: references %g, %g Pa, valves %g, %g V",
          (double)cmd.pressure_ref_up_pa[1], (double)cmd.pressure_ref_down_pa[1],
          (double)cmd.valve_up_v[1], (double)cmd.valve_down_v[1]);
    CHECK(pam_arm7_reset(&a) == PAM_OK && pam_arm7_step(&a, &target, &reading, &cmd) == PAM_OK &&
              memcmp(&cmd, &first, sizeof cmd) == 0,
          "arm7_reset does not bring back the first tick");
    CHECK(pam_arm7_feedforward(&a, tau) == PAM_OK && isnan(tau[0]) && isnan(tau[6]),
          "feed-forward torque %g without feed-forward", (double)tau[0]);
    CHECK(pam_arm7_feedforward(&a, NULL) == PAM_ERR_BAD_POINTER, "arm7_feedforward(out NULL)");
    CHECK(pam_arm7_disturbance(&a, NULL) == PAM_ERR_BAD_POINTER &&
              pam_arm7_tool_force(&a, NULL) == PAM_ERR_BAD_POINTER,
          "arm7_disturbance or arm7_tool_force(out NULL)");
    CHECK(pam_arm7_disturbance(&a, tau) == PAM_OK && all_nan(tau, 7) &&
              pam_arm7_tool_force(&a, f3) == PAM_OK && all_nan(f3, 3),
          "disturbance %g, tool force %g without observer", (double)tau[0], (double)f3[0]);

    /* pam_arm7_init_options with {ts, feed-forward, PAM_PRESSURE_PI, 0,
     * PAM_SAFE_HOLD_PRESSURE} is pam_arm7_init: the same commands, tick
     * after tick. */
    static PamArm7 same;
    opt = (PamArm7Options){ARM_TS, PAM_FEEDFORWARD_FULL, PAM_PRESSURE_PI, 0.0f,
                           PAM_SAFE_HOLD_PRESSURE};
    int same_ok = pam_arm7_init(&a, q, PAM_FEEDFORWARD_FULL, ARM_TS) == PAM_OK &&
                  pam_arm7_init_options(&same, q, &opt) == PAM_OK;
    for (int i = 0; same_ok && i < 50; i++) {
        same_ok = pam_arm7_step(&a, &target, &reading, &cmd) == PAM_OK &&
                  pam_arm7_step(&same, &target, &reading, &first) == PAM_OK &&
                  memcmp(&cmd, &first, sizeof cmd) == 0;
    }
    CHECK(same_ok, "arm7_init_options(PI, no observer) differs from arm7_init");

    /* Preset arguments. */
    for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
        hold[k] = 0.0f;
    }
    hold[3] = NAN;
    CHECK(pam_arm7_preset(&a, &target, &reading, hold) == PAM_ERR_INVALID_ARG,
          "arm7_preset(hold NaN)");
    hold[3] = 0.0f;
    CHECK(pam_arm7_preset(&a, &target, &reading, NULL) == PAM_ERR_BAD_POINTER,
          "arm7_preset(hold NULL)");
    reading.wrench[2] = INFINITY;
    CHECK(pam_arm7_preset(&a, &target, &reading, hold) == PAM_ERR_INVALID_ARG,
          "arm7_preset(wrench inf)");
    reading.wrench[2] = 0.0f;
    CHECK(pam_arm7_preset(&a, &target, &reading, hold) == PAM_OK, "arm7_preset");

    /* The plant's argument checks. */
    CHECK(pam_arm7_plant_init(&plant) == PAM_OK, "arm7_plant_init");
    CHECK(pam_arm7_plant_equilibrium(&plant, far_pose, ARM_P0, x, hold) == PAM_ERR_INVALID_ARG &&
              pam_arm7_plant_equilibrium(&plant, nan_pose, ARM_P0, x, hold) ==
                  PAM_ERR_INVALID_ARG &&
              pam_arm7_plant_equilibrium(&plant, q, 0.0f, x, hold) == PAM_ERR_INVALID_ARG &&
              pam_arm7_plant_equilibrium(&plant, q, NAN, x, hold) == PAM_ERR_INVALID_ARG &&
              pam_arm7_plant_equilibrium(&plant, NULL, ARM_P0, x, hold) == PAM_ERR_BAD_POINTER &&
              pam_arm7_plant_equilibrium(&plant, q, ARM_P0, NULL, hold) == PAM_ERR_BAD_POINTER &&
              pam_arm7_plant_equilibrium(&plant, q, ARM_P0, x, NULL) == PAM_ERR_BAD_POINTER &&
              x[0] == -1.0f,
          "arm7_plant_equilibrium accepted a bad argument or wrote on refusal");
    CHECK(pam_arm7_plant_equilibrium(&plant, q, ARM_P0, x, hold) == PAM_OK, "equilibrium");
    float x0[PAM_ARM7_STATES];
    memcpy(x0, x, sizeof x);
    PamArm7Command idle;
    memset(&idle, 0, sizeof idle);
    for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
        if (!arm_is_motor(k)) {
            idle.valve_up_v[k] = 5.0f;
            idle.valve_down_v[k] = 5.0f;
        }
    }
    PamArm7Command nan_cmd = idle;
    nan_cmd.motor_torque_nm[4] = NAN;
    PamArm7Command inf_cmd = idle;
    inf_cmd.valve_down_v[6] = INFINITY;
    CHECK(pam_arm7_plant_step(&plant, x, &idle, 0.0f, ARM_SUBSTEPS) == PAM_ERR_INVALID_ARG &&
              pam_arm7_plant_step(&plant, x, &idle, -ARM_TS, ARM_SUBSTEPS) ==
                  PAM_ERR_INVALID_ARG &&
              pam_arm7_plant_step(&plant, x, &idle, NAN, ARM_SUBSTEPS) == PAM_ERR_INVALID_ARG &&
              pam_arm7_plant_step(&plant, x, &idle, INFINITY, ARM_SUBSTEPS) ==
                  PAM_ERR_INVALID_ARG &&
              pam_arm7_plant_step(&plant, x, &idle, ARM_TS, 0) == PAM_ERR_INVALID_ARG &&
              pam_arm7_plant_step(&plant, x, &idle, ARM_TS, PAM_ARM7_MAX_SUBSTEPS + 1) ==
                  PAM_ERR_INVALID_ARG &&
              pam_arm7_plant_step(&plant, x, &nan_cmd, ARM_TS, ARM_SUBSTEPS) ==
                  PAM_ERR_INVALID_ARG &&
              pam_arm7_plant_step(&plant, x, &inf_cmd, ARM_TS, ARM_SUBSTEPS) ==
                  PAM_ERR_INVALID_ARG &&
              pam_arm7_plant_step(&plant, NULL, &idle, ARM_TS, ARM_SUBSTEPS) ==
                  PAM_ERR_BAD_POINTER &&
              pam_arm7_plant_step(&plant, x, NULL, ARM_TS, ARM_SUBSTEPS) == PAM_ERR_BAD_POINTER &&
              memcmp(x, x0, sizeof x) == 0,
          "arm7_plant_step accepted a bad argument or moved the state on refusal");
    CHECK(pam_arm7_plant_read(&plant, NULL, &reading) == PAM_ERR_BAD_POINTER &&
              pam_arm7_plant_read(&plant, x, NULL) == PAM_ERR_BAD_POINTER,
          "arm7_plant_read with a NULL pointer");

    /* The wrench at the tool: the sensor reads what is applied; a NaN or
     * infinite component changes nothing; zero removes it. */
    float bad_push[6];
    memcpy(bad_push, push, sizeof push);
    bad_push[4] = NAN;
    int wrench_ok = pam_arm7_plant_set_wrench(&plant, NULL) == PAM_ERR_BAD_POINTER &&
                    pam_arm7_plant_set_wrench(&plant, push) == PAM_OK &&
                    pam_arm7_plant_set_wrench(&plant, bad_push) == PAM_ERR_INVALID_ARG &&
                    pam_arm7_plant_read(&plant, x, &reading) == PAM_OK &&
                    memcmp(reading.wrench, push, sizeof push) == 0;
    bad_push[4] = 0.0f;
    bad_push[1] = -INFINITY;
    const float none[6] = {0};
    wrench_ok = wrench_ok && pam_arm7_plant_set_wrench(&plant, bad_push) == PAM_ERR_INVALID_ARG &&
                pam_arm7_plant_set_wrench(&plant, none) == PAM_OK &&
                pam_arm7_plant_read(&plant, x, &reading) == PAM_OK &&
                memcmp(reading.wrench, none, sizeof none) == 0;
    CHECK(wrench_ok, "arm7_plant_set_wrench: the tool sensor reads %g, %g, ...",
          (double)reading.wrench[0], (double)reading.wrench[1]);

    /* The rest state reads back: the pose, the equilibrium pressures, no
     * wrench; the motors hold their joints with torque, not air. */
    int rest_ok = pam_arm7_plant_read(&plant, x, &reading) == PAM_OK;
    for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
        float want_up = arm_is_motor(k) ? 0.0f : ARM_P0 - hold[k];
        float want_down = arm_is_motor(k) ? 0.0f : ARM_P0 + hold[k];
        rest_ok = rest_ok && reading.angle_rad[k] == q[k] &&
                  fabsf(reading.pressure_up_pa[k] - want_up) < 0.1f &&
                  fabsf(reading.pressure_down_pa[k] - want_down) < 0.1f &&
                  x[6 * k + 1] == 0.0f && (!arm_is_motor(k) || x[6 * k + 2] == hold[k]);
    }
    for (int i = 0; i < 6; i++) {
        rest_ok = rest_ok && reading.wrench[i] == 0.0f;
    }
    /* Joint 2 carries the most gravity: its dP is the largest. */
    CHECK(rest_ok && fabsf(hold[1]) > 0.1f * BAR, "arm rest state reads back (joint 2 dP %g Pa)",
          (double)hold[1]);
}

/* (a) A cold start with gravity feed-forward: the arm at rest at
 * equilibrium at ARM_POSE_DEG, the loop not preset (integrators at zero).
 * The feed-forward alone gives the first tick the equilibrium pressures
 * and motor torques, so the arm holds from the first tick on. Measured on
 * the host (f64 kernel, same plant and timing) the largest joint error over
 * the 2 s hold is 0.074 deg (joint 4), and the same in f32 here; the
 * bound leaves a 2x margin. Then joint 2 moves +10 deg in 0.5 s (minimum
 * jerk, with velocity and acceleration): measured, it is within 0.031 deg
 * of the target from 1.5 s after the move's start, the largest error of
 * another joint during the move is 0.68 deg (joint 4: gravity feed-forward
 * does not cancel the coupling inertia) and 0.017 deg once settled. The
 * full inverse dynamics cancels that too: 0.12 deg during the same move.
 * (b) The same cold start without feed-forward sags: the halved scaled
 * gains' integrators need seconds (13.2 deg, joint 6, within 2 s). */
static double arm_cold_hold(int32_t ff, double err_deg[PAM_ARM7_JOINTS], ArmBench *b,
                            PamArm7 *a) {
    for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
        err_deg[k] = 0.0;
    }
    if (!arm_bench_start(b, a, ff) || !arm_run(b, a, ARM_HOLD_TICKS, err_deg, "hold")) {
        return NAN;
    }
    return max_of(err_deg);
}

/* Moves joint 2 by ARM_MOVE_DEG from where the hold left it; returns the
 * largest error of joint 2 from 1.5 s after the start, the largest error
 * of the others during the move and after it settled, into *other and
 * *other_settled, and joint 2's largest error on the way into *moving
 * (unless NULL). */
static double arm_move(ArmBench *b, PamArm7 *a, double *other, double *other_settled,
                       double *moving) {
    const float q2 = b->target.position_rad[1];
    double settled = 0.0, on_the_way = 0.0;
    *other = 0.0;
    *other_settled = 0.0;
    for (int i = 0; i < ARM_MOVE_TICKS; i++) {
        double p, v, acc;
        min_jerk(i * (double)ARM_TS, ARM_MOVE_S, ARM_MOVE_DEG * PI / 180.0, &p, &v, &acc);
        b->target.position_rad[1] = (float)(q2 + p);
        b->target.velocity_rad_s[1] = (float)v;
        b->target.acceleration_rad_s2[1] = (float)acc;
        int32_t rc = arm_bench_tick(b, a);
        int ok = rc == PAM_OK && arm_command_ok(&b->cmd);
        CHECK(ok, "arm move tick %d: returned %d", i, rc);
        if (!ok) {
            return NAN;
        }
        arm_count(b);
        for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
            double e = arm_error_deg(b, k);
            if (k == 1) {
                settled = i >= ARM_SETTLED_TICKS ? fmax(settled, e) : settled;
                on_the_way = fmax(on_the_way, e);
            } else {
                *other = fmax(*other, e);
                *other_settled = i >= ARM_SETTLED_TICKS ? fmax(*other_settled, e) : *other_settled;
            }
        }
    }
    if (moving) {
        *moving = on_the_way;
    }
    return settled;
}

/* The other faults, each from a reset loop, at b's state and target:
 * every one holds every joint safe. */
static void arm_bad_inputs(ArmBench *b, PamArm7 *a, const char *what) {
    PamArm7Reading good;
    CHECK(pam_arm7_plant_read(&b->plant, b->x, &good) == PAM_OK, "arm7_plant_read");
    const PamArm7Target target = b->target;
    const struct {
        int field; /* 0 angle, 1 wrench, 2 target position, 3 target velocity */
        int index;
        float value;
        int32_t want;
    } bad_inputs[] = {
        {0, 3, INFINITY, PAM_FAULT_NONFINITE_MEASUREMENT},
        {1, 4, NAN, PAM_FAULT_NONFINITE_MEASUREMENT},
        {0, 0, 1.0e38f, PAM_FAULT_MEASUREMENT_OUT_OF_RANGE},
        {1, 2, 1.0e6f, PAM_FAULT_MEASUREMENT_OUT_OF_RANGE},
        {2, 6, NAN, PAM_FAULT_NONFINITE_SETPOINT},
        {3, 2, INFINITY, PAM_FAULT_NONFINITE_SETPOINT},
        {2, 4, 1.0e38f, PAM_FAULT_NONFINITE_COMMAND}, /* overflows in degrees */
    };
    for (size_t i = 0; i < sizeof bad_inputs / sizeof bad_inputs[0]; i++) {
        PamArm7Reading r = good;
        PamArm7Target t = target;
        int j = bad_inputs[i].index;
        float v = bad_inputs[i].value;
        switch (bad_inputs[i].field) {
        case 0: r.angle_rad[j] = v; break;
        case 1: r.wrench[j] = v; break;
        case 2: t.position_rad[j] = v; break;
        default: t.velocity_rad_s[j] = v; break;
        }
        pam_arm7_reset(a);
        int32_t rc = pam_arm7_step(a, &t, &r, &b->cmd);
        CHECK(rc == bad_inputs[i].want && arm_command_safe(&b->cmd),
              "%s, bad arm input %zu: %d (want %d)", what, i, rc, bad_inputs[i].want);
    }
}

/* Prints measured figures when PAM_HARNESS_VERBOSE is set (to refresh the
 * numbers quoted in the comments and the README). */
static int verbose;

/* What a cold-start hold and joint 2's move gave (deg). */
typedef struct {
    double hold;          /* largest error of any joint over the 2 s hold */
    double moving;        /* joint 2's largest error during its move */
    double arrived;       /* joint 2's from 1.5 s after the move's start */
    double other;         /* the other joints' during the move */
    double other_settled; /* theirs from 1.5 s after the start */
} ArmTracking;

/* The PI loops' (pam_arm7_init's) figures with gravity and with the full
 * feed-forward, for seed 003's loop to be compared with. */
static ArmTracking arm_pi_gravity = {NAN, NAN, NAN, NAN, NAN};
static ArmTracking arm_pi_full = {NAN, NAN, NAN, NAN, NAN};

static void print_tracking(const char *what, const ArmTracking *t) {
    if (verbose) {
        printf("arm %s: hold %.4f, joint 2 moving %.4f, arrived %.4f; others %.4f, settled %.4f "
               "deg\n",
               what, t->hold, t->moving, t->arrived, t->other, t->other_settled);
    }
}

static void check_arm_closed_loop(void) {
    static PamArm7 a;
    static ArmBench b;
    double ff_err[PAM_ARM7_JOINTS], nf_err[PAM_ARM7_JOINTS];
    float tau[PAM_ARM7_JOINTS];

    /* (a) The first tick of the cold start, by hand: the gravity torques
     * through seed 003's affine model are the equilibrium dP (the
     * equilibrium balances the same model), the motors' torques their
     * holding torques, and the loop reports them. */
    if (!arm_bench_start(&b, &a, PAM_FEEDFORWARD_GRAVITY)) {
        return;
    }
    CHECK(pam_arm7_feedforward(&a, tau) == PAM_OK && isnan(tau[1]),
          "feed-forward before the first tick: %g", (double)tau[1]);
    CHECK(pam_arm7_plant_read(&b.plant, b.x, &b.reading) == PAM_OK &&
              pam_arm7_step(&a, &b.target, &b.reading, &b.cmd) == PAM_OK,
          "arm first tick");
    int first_ok = pam_arm7_feedforward(&a, tau) == PAM_OK;
    double worst_pa = 0.0, worst_nm = 0.0;
    for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
        if (arm_is_motor(k)) {
            worst_nm = fmax(worst_nm, fabs(b.cmd.motor_torque_nm[k] - b.hold[k]));
            worst_nm = fmax(worst_nm, fabs(tau[k] - b.hold[k]));
        } else {
            worst_pa = fmax(worst_pa, fabs(b.cmd.pressure_ref_up_pa[k] - (ARM_P0 - b.hold[k])));
            worst_pa = fmax(worst_pa, fabs(b.cmd.pressure_ref_down_pa[k] - (ARM_P0 + b.hold[k])));
        }
        first_ok = first_ok && isfinite(tau[k]);
    }
    CHECK(first_ok && worst_pa < 1.0 && worst_nm < 1e-6,
          "cold first tick: references %.3g Pa, motor torques %.3g N*m off the equilibrium",
          worst_pa, worst_nm);

    double ff_hold = arm_cold_hold(PAM_FEEDFORWARD_GRAVITY, ff_err, &b, &a);
    CHECK(ff_hold < 0.15, "gravity feed-forward, cold start: %.4f deg off during the 2 s hold",
          ff_hold);
    double other = NAN, other_settled = NAN, moving = NAN;
    double arrived = arm_move(&b, &a, &other, &other_settled, &moving);
    arm_pi_gravity = (ArmTracking){ff_hold, moving, arrived, other, other_settled};
    print_tracking("PI, gravity feed-forward", &arm_pi_gravity);
    CHECK(arrived < 0.1, "joint 2's 10 deg move: %.4f deg off from 1.5 s after its start",
          arrived);
    CHECK(other < 1.5 && other_settled < 0.1,
          "during joint 2's move another joint was %.4f deg off (%.4f deg once settled)", other,
          other_settled);

    /* The full inverse dynamics on the same move keeps the others closer. */
    double full_other = NAN, full_settled = NAN, full_moving = NAN;
    double full_hold = arm_cold_hold(PAM_FEEDFORWARD_FULL, ff_err, &b, &a);
    double full_arrived = arm_move(&b, &a, &full_other, &full_settled, &full_moving);
    arm_pi_full = (ArmTracking){full_hold, full_moving, full_arrived, full_other, full_settled};
    print_tracking("PI, full feed-forward", &arm_pi_full);
    CHECK(full_hold < 0.15 && full_arrived < 0.1 && full_other < 0.5 * other,
          "full feed-forward: hold %.4f deg, move %.4f deg off, others %.4f deg (gravity: %.4f)",
          full_hold, full_arrived, full_other, other);

    /* (b) The same cold start without feed-forward sags: the point of it. */
    double nf_hold = arm_cold_hold(PAM_FEEDFORWARD_NONE, nf_err, &b, &a);
    CHECK(nf_hold > 1.0 && nf_hold > 10.0 * ff_hold,
          "without feed-forward the cold start sags %.4f deg, with gravity feed-forward %.4f deg",
          nf_hold, ff_hold);
    CHECK(pam_arm7_feedforward(&a, tau) == PAM_OK && isnan(tau[1]),
          "feed-forward torque %g without feed-forward", (double)tau[1]);

    /* And pam_arm7_preset: the same start without feed-forward, preset to
     * the equilibrium's dP and motor torques, holds (bumpless start). */
    double preset_err[PAM_ARM7_JOINTS] = {0};
    int preset_ok = arm_bench_start(&b, &a, PAM_FEEDFORWARD_NONE) &&
                    pam_arm7_plant_read(&b.plant, b.x, &b.reading) == PAM_OK &&
                    pam_arm7_preset(&a, &b.target, &b.reading, b.hold) == PAM_OK &&
                    arm_run(&b, &a, ARM_HOLD_TICKS / 4, preset_err, "preset hold");
    CHECK(preset_ok && max_of(preset_err) < 0.15,
          "preset, no feed-forward: %.4f deg off during 0.5 s", max_of(preset_err));

    /* (c) The safety gate, holding with gravity feed-forward: a NaN
     * pressure of joint 6 latches the fault; every joint gets its safe
     * command, on finite readings too, until reset. */
    double fault_err[PAM_ARM7_JOINTS] = {0};
    if (!arm_bench_start(&b, &a, PAM_FEEDFORWARD_GRAVITY) ||
        !arm_run(&b, &a, 200, fault_err, "before the fault")) {
        return;
    }
    CHECK(pam_arm7_plant_read(&b.plant, b.x, &b.reading) == PAM_OK, "arm7_plant_read");
    b.reading.pressure_up_pa[5] = NAN;
    int32_t rc = pam_arm7_step(&a, &b.target, &b.reading, &b.cmd);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && arm_command_safe(&b.cmd),
          "NaN pressure of joint 6: %d, not every joint safe", rc);
    CHECK(pam_arm7_feedforward(&a, tau) == PAM_OK && isnan(tau[1]),
          "feed-forward %g while faulted", (double)tau[1]);
    int held = 0;
    for (int i = 0; i < ARM_FAULT_TICKS; i++) {
        rc = arm_bench_tick(&b, &a);
        held += rc == PAM_FAULT_NONFINITE_MEASUREMENT && arm_command_safe(&b.cmd);
        arm_count(&b);
    }
    CHECK(held == ARM_FAULT_TICKS && pam_arm7_fault(&a) == PAM_FAULT_NONFINITE_MEASUREMENT,
          "fault held on %d of %d finite ticks", held, ARM_FAULT_TICKS);
    CHECK(pam_arm7_reset(&a) == PAM_OK && pam_arm7_fault(&a) == PAM_OK &&
              arm_bench_tick(&b, &a) == PAM_OK && arm_command_ok(&b.cmd),
          "arm7_reset did not clear the fault");
    arm_count(&b);

    arm_bad_inputs(&b, &a, "PI loops");
}

/* ------------------------------------------------------------------ */
/* Seed 003's loop (pam_arm7_init_options): flatness-based pressure    */
/* control, the disturbance observer and the sensorless tool force.     */

/* pam_arm7_options_default's with the feed-forward, pressure control and
 * observer gain replaced. */
static PamArm7Options arm_options(int32_t ff, int32_t pressure, float k_o) {
    PamArm7Options o;
    memset(&o, 0, sizeof o);
    CHECK(pam_arm7_options_default(&o) == PAM_OK, "arm7_options_default");
    o.feedforward = ff;
    o.pressure = pressure;
    o.observer_gain_per_s = k_o;
    return o;
}

/* A cold start of the loop of *o at ARM_POSE_DEG, held 2 s, then joint
 * 2's move (as check_arm_closed_loop runs the PI loops); NaN figures on a
 * failed tick. */
static ArmTracking arm_track(ArmBench *b, PamArm7 *a, const PamArm7Options *o) {
    ArmTracking t = {NAN, NAN, NAN, NAN, NAN};
    double err[PAM_ARM7_JOINTS] = {0};
    if (!arm_bench_start_options(b, a, o) || !arm_run(b, a, ARM_HOLD_TICKS, err, "hold")) {
        return t;
    }
    t.hold = max_of(err);
    t.arrived = arm_move(b, a, &t.other, &t.other_settled, &t.moving);
    return t;
}

/* |f - w[0..3]| (N). */
static double force_error(const float f[3], const float w[6]) {
    double e = 0.0;
    for (int i = 0; i < 3; i++) {
        e += ((double)f[i] - w[i]) * ((double)f[i] - w[i]);
    }
    return sqrt(e);
}

/* Every report of a: the feed-forward, the disturbance, the tool force. */
static int arm_reports(const PamArm7 *a, float tau[PAM_ARM7_JOINTS], float d[PAM_ARM7_JOINTS],
                       float f[3]) {
    return pam_arm7_feedforward(a, tau) == PAM_OK && pam_arm7_disturbance(a, d) == PAM_OK &&
           pam_arm7_tool_force(a, f) == PAM_OK;
}

/* (a) Seed 003's loop against the PI loops on check_arm_closed_loop's
 * cold start, 2 s hold and joint 2's move, measured (deg):
 *
 *                             hold    joint 2 moving  arrived  others  settled
 *   PI, gravity               0.0738  1.604           0.0306   0.679   0.0166
 *   PI, full                  0.0738  0.856           0.0695   0.120   0.0088
 *   flatness+observer, grav.  0.0049  1.275           0.162    1.088   0.323
 *   flatness+observer, full   0.0049  0.177           0.0480   0.138   0.0201
 *
 * Flatness holds the pose 15 times closer (it tracks the pressure
 * references the PIs lag behind, and the hysteresis the observer takes
 * back), and with the full feed-forward joint 2 follows its move 4.8 times
 * closer and arrives closer. The other joints do not gain: with gravity
 * feed-forward the observer's estimate of the coupling torques lags them
 * by 1/K_O = 50 ms, so they are pushed about during and after the move
 * (1.09 deg, 0.32 deg a second later, where the PIs give 0.68 and 0.017);
 * with the full feed-forward, which models those torques, they stay about
 * as close as with the PIs (0.138 against 0.120 deg). Asserted: what is
 * better, with margins (hold under a fifth, joint 2 under 0.9 and 0.3 of
 * the PIs'), and the rest within about 2x of what is measured. */
static void check_arm_seed003_tracking(void) {
    static PamArm7 a;
    static ArmBench b;
    const float k_o = 20.0f;

    PamArm7Options og = arm_options(PAM_FEEDFORWARD_GRAVITY, PAM_PRESSURE_FLATNESS, k_o);
    ArmTracking g = arm_track(&b, &a, &og);
    print_tracking("flatness + observer, gravity feed-forward", &g);
    CHECK(g.hold < 0.01 && g.hold < 0.2 * arm_pi_gravity.hold,
          "seed 003 loop, gravity feed-forward: hold %.4f deg (PI loops %.4f)", g.hold,
          arm_pi_gravity.hold);
    CHECK(g.moving < 0.9 * arm_pi_gravity.moving,
          "seed 003 loop, gravity feed-forward: joint 2 %.4f deg off during its move (PI %.4f)",
          g.moving, arm_pi_gravity.moving);
    CHECK(g.arrived < 0.3 && g.other < 2.0 && g.other_settled < 0.6,
          "seed 003 loop, gravity feed-forward: joint 2 %.4f deg off once arrived, others %.4f "
          "(%.4f settled)",
          g.arrived, g.other, g.other_settled);

    if (verbose) {
        /* Not asserted, for the README: the observer over the PI loops. */
        PamArm7Options op = arm_options(PAM_FEEDFORWARD_GRAVITY, PAM_PRESSURE_PI, k_o);
        ArmTracking p = arm_track(&b, &a, &op);
        print_tracking("PI + observer, gravity feed-forward", &p);
    }

    PamArm7Options of = arm_options(PAM_FEEDFORWARD_FULL, PAM_PRESSURE_FLATNESS, k_o);
    ArmTracking f = arm_track(&b, &a, &of);
    print_tracking("flatness + observer, full feed-forward", &f);
    float force[3] = {NAN, NAN, NAN};
    CHECK(pam_arm7_tool_force(&a, force) == PAM_OK && all_finite(force, 3),
          "seed 003 loop: tool force after the move");
    if (verbose) {
        printf("arm tool force after joint 2's move, no force applied: (%.3f, %.3f, %.3f) N\n",
               (double)force[0], (double)force[1], (double)force[2]);
    }
    CHECK(f.hold < 0.01 && f.hold < 0.2 * arm_pi_full.hold,
          "seed 003 loop: hold %.4f deg (PI loops %.4f)", f.hold, arm_pi_full.hold);
    CHECK(f.moving < 0.35 && f.moving < 0.3 * arm_pi_full.moving &&
              f.arrived < arm_pi_full.arrived && f.arrived < 0.1,
          "seed 003 loop: joint 2 %.4f deg off during its move, %.4f once arrived (PI loops "
          "%.4f, %.4f)",
          f.moving, f.arrived, arm_pi_full.moving, arm_pi_full.arrived);
    CHECK(f.other < 0.3 && f.other < 1.5 * arm_pi_full.other && f.other_settled < 0.05,
          "seed 003 loop: others %.4f deg off during joint 2's move (PI loops %.4f), %.4f settled",
          f.other, arm_pi_full.other, f.other_settled);
}

/* (b) The sensorless tool force: seed 003's loop (the defaults) holds the
 * pose from a cold start, reading the tool's force/torque sensor as 0
 * (the estimate is sensorless); 0.5 s in, the plant applies ARM_PUSH at
 * the tool for 3 s, then removes it. Measured: at rest the estimate is
 * 0.005 N (the disturbances 0.002 N*m); from 1 s after the push on, the
 * estimate is at worst 2.9 N off the 12.2 N applied, and its mean over
 * those 2 s (4.81, -3.99, -10.65) N is 1.35 N off; the arm gives way by
 * 1.8 deg at most (joint 6, as the push starts); 2 s after the release
 * it reads 1.2 N. What is off is the muscles' hysteresis, which the
 * observer takes for a force: with the plant's hysteresis off (host
 * measurement, same loop) the estimate is within 0.2 N of the push. It
 * also means that after a move the estimate carries the moved joints'
 * hysteresis: -10 N along x after joint 2's 10 deg move, with no force
 * applied; read the tool force relative to a tare taken at rest before
 * contact. Asserted with margins of about 1.4x to 10x. */
static const float ARM_PUSH[6] = {6.0f, -4.0f, -10.0f, 0.0f, 0.0f, 0.0f}; /* N, 12.2 N */
enum { ARM_PUSH_TICKS = 6000, ARM_PUSH_SETTLE_TICKS = 2000, ARM_RELEASE_TICKS = 4000 };

static void check_arm_tool_force(void) {
    static PamArm7 a;
    static ArmBench b;
    float tau[PAM_ARM7_JOINTS], d[PAM_ARM7_JOINTS], f[3];
    double err[PAM_ARM7_JOINTS] = {0};
    PamArm7Options o;
    CHECK(pam_arm7_options_default(&o) == PAM_OK, "arm7_options_default");
    if (!arm_bench_start_options(&b, &a, &o)) {
        return;
    }
    b.blind = 1;
    CHECK(arm_reports(&a, tau, d, f) && all_nan(tau, 7) && all_nan(d, 7) && all_nan(f, 3),
          "seed 003 loop: reports before the first tick: %g, %g, %g", (double)tau[1],
          (double)d[1], (double)f[0]);
    if (!arm_run(&b, &a, 1000, err, "tool hold")) {
        return;
    }
    const float none[6] = {0};
    CHECK(arm_reports(&a, tau, d, f) && all_finite(tau, 7) && all_finite(d, 7) &&
              all_finite(f, 3),
          "seed 003 loop: reports not finite while holding");
    double rest = force_error(f, none);
    double rest_d = 0.0;
    for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
        rest_d = fmax(rest_d, fabs(d[k]));
    }
    CHECK(rest < 0.05 && rest_d < 0.01,
          "seed 003 loop at rest: tool force %.4f N, disturbance %.4f N*m", rest, rest_d);

    CHECK(pam_arm7_plant_set_wrench(&b.plant, ARM_PUSH) == PAM_OK, "arm7_plant_set_wrench");
    double worst = 0.0, mean[3] = {0}, deflection = 0.0;
    int n = 0;
    for (int i = 0; i < ARM_PUSH_TICKS; i++) {
        double e[PAM_ARM7_JOINTS] = {0};
        if (!arm_run(&b, &a, 1, e, "push") || !arm_reports(&a, tau, d, f)) {
            return;
        }
        deflection = fmax(deflection, max_of(e));
        if (i >= ARM_PUSH_SETTLE_TICKS) {
            worst = fmax(worst, force_error(f, ARM_PUSH));
            for (int c = 0; c < 3; c++) {
                mean[c] += f[c];
            }
            n++;
        }
    }
    float mean_f[3] = {(float)(mean[0] / n), (float)(mean[1] / n), (float)(mean[2] / n)};
    double mean_error = force_error(mean_f, ARM_PUSH);
    CHECK(pam_arm7_plant_set_wrench(&b.plant, none) == PAM_OK, "arm7_plant_set_wrench(0)");
    if (!arm_run(&b, &a, ARM_RELEASE_TICKS, err, "release") || !arm_reports(&a, tau, d, f)) {
        return;
    }
    double released = force_error(f, none);
    if (verbose) {
        printf("arm tool force: at rest %.4f N (disturbance %.4f N*m); pushed by 12.2 N: %.3f N "
               "off at worst, the mean (%.3f, %.3f, %.3f) N %.3f N off, the arm %.3f deg off; "
               "released: %.3f N\n",
               rest, rest_d, worst, (double)mean_f[0], (double)mean_f[1], (double)mean_f[2],
               mean_error, deflection, released);
    }
    CHECK(worst < 4.0 && mean_error < 2.0 && deflection < 3.0 && released < 2.0,
          "seed 003 loop, tool force pushed: %.3f N off at worst, %.3f N on average, the arm "
          "%.3f deg off; %.3f N after the release",
          worst, mean_error, deflection, released);
}

/* (c) A preset start of seed 003's loop: its first tick commands the
 * equilibrium's pressures (measured: within 0.03 Pa) and motor torques
 * (exactly; the observer's nominal motor torques are the preset's
 * hold). Then the safety gate, as for the PI loops'; and the reports while
 * faulted and after reset. */
static void check_arm_seed003_faults(void) {
    static PamArm7 a;
    static ArmBench b;
    float tau[PAM_ARM7_JOINTS], d[PAM_ARM7_JOINTS], f[3];
    double err[PAM_ARM7_JOINTS] = {0};
    PamArm7Options o;
    CHECK(pam_arm7_options_default(&o) == PAM_OK, "arm7_options_default");
    int preset_ok = arm_bench_start_options(&b, &a, &o) &&
                    pam_arm7_plant_read(&b.plant, b.x, &b.reading) == PAM_OK &&
                    pam_arm7_preset(&a, &b.target, &b.reading, b.hold) == PAM_OK &&
                    pam_arm7_step(&a, &b.target, &b.reading, &b.cmd) == PAM_OK;
    double worst_pa = 0.0, worst_nm = 0.0;
    for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
        if (arm_is_motor(k)) {
            worst_nm = fmax(worst_nm, fabs(b.cmd.motor_torque_nm[k] - b.hold[k]));
        } else {
            worst_pa = fmax(worst_pa, fabs(b.cmd.pressure_ref_up_pa[k] - (ARM_P0 - b.hold[k])));
            worst_pa = fmax(worst_pa, fabs(b.cmd.pressure_ref_down_pa[k] - (ARM_P0 + b.hold[k])));
        }
    }
    if (verbose) {
        printf("arm seed 003 loop, preset: first references %.3g Pa, motor torques %.3g N*m off\n",
               worst_pa, worst_nm);
    }
    CHECK(preset_ok && worst_pa < 1.0 && worst_nm < 1e-4,
          "seed 003 loop, preset: references %.3g Pa, motor torques %.3g N*m off the equilibrium",
          worst_pa, worst_nm);

    if (!arm_bench_start_options(&b, &a, &o) || !arm_run(&b, &a, 200, err, "before the fault")) {
        return;
    }
    CHECK(pam_arm7_plant_read(&b.plant, b.x, &b.reading) == PAM_OK, "arm7_plant_read");
    b.reading.pressure_up_pa[5] = NAN;
    int32_t rc = pam_arm7_step(&a, &b.target, &b.reading, &b.cmd);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && arm_command_safe(&b.cmd),
          "seed 003 loop, NaN pressure of joint 6: %d, not every joint safe", rc);
    CHECK(arm_reports(&a, tau, d, f) && all_nan(tau, 7) && all_nan(d, 7) && all_nan(f, 3),
          "seed 003 loop: reports while faulted: %g, %g, %g", (double)tau[1], (double)d[1],
          (double)f[0]);
    int held = 0;
    for (int i = 0; i < ARM_FAULT_TICKS; i++) {
        rc = arm_bench_tick(&b, &a);
        held += rc == PAM_FAULT_NONFINITE_MEASUREMENT && arm_command_safe(&b.cmd);
        arm_count(&b);
    }
    CHECK(held == ARM_FAULT_TICKS && pam_arm7_fault(&a) == PAM_FAULT_NONFINITE_MEASUREMENT,
          "seed 003 loop: fault held on %d of %d finite ticks", held, ARM_FAULT_TICKS);
    CHECK(pam_arm7_reset(&a) == PAM_OK && pam_arm7_fault(&a) == PAM_OK &&
              arm_reports(&a, tau, d, f) && all_nan(tau, 7) && all_nan(d, 7) && all_nan(f, 3),
          "seed 003 loop: reset did not clear the fault or the reports");
    CHECK(arm_bench_tick(&b, &a) == PAM_OK && arm_command_ok(&b.cmd) &&
              arm_reports(&a, tau, d, f) && all_finite(tau, 7) && all_finite(d, 7) &&
              all_finite(f, 3),
          "seed 003 loop: no finite tick after reset");
    arm_count(&b);
    arm_bad_inputs(&b, &a, "seed 003 loop");
}

/* ------------------------------------------------------------------ */
/* The safe states on the ABI (PAM_SAFE_*): what a faulted loop commands. */

/* One cascade built with safe state `s`: a finite tick 1 deg below the
 * set-point at 3 bar (references 2.79 / 3.21 bar, check_first_tick), then a
 * NaN angle; the valves of the faulted tick into *up, *down. */
static int32_t cascade_faulted(int32_t s, float p_up, float *up, float *down) {
    PamCascade c;
    PamCascadeOptions o = {TS, s};
    if (pam_cascade_init_options(&c, &o) != PAM_OK ||
        pam_cascade_step(&c, rad(31), rad(30), 3 * BAR, 3 * BAR, up, down) != PAM_OK) {
        return -100;
    }
    int32_t rc = pam_cascade_step(&c, rad(31), NAN, p_up, 3 * BAR, up, down);
    /* latched: a finite tick holds the same state */
    float up2, down2;
    int32_t again = pam_cascade_step(&c, rad(31), rad(30), p_up, 3 * BAR, &up2, &down2);
    return again == rc ? rc : -101;
}

static void check_safe_states(void) {
    PamCascadeOptions co;
    memset(&co, 0x5a, sizeof co);
    CHECK(sizeof(PamCascadeOptions) == 8 && pam_cascade_options_default(NULL) == PAM_ERR_BAD_POINTER &&
              pam_cascade_options_default(&co) == PAM_OK && co.ts_s == TS &&
              co.safe_state == PAM_SAFE_HOLD_PRESSURE,
          "cascade_options_default: ts %g, safe state %d", (double)co.ts_s, co.safe_state);
    PamCascade c;
    const PamCascadeOptions bad_c[] = {{TS, 3}, {TS, -1}, {0.0f, PAM_SAFE_VENT}, {NAN, PAM_SAFE_VENT}};
    const int32_t want_c[] = {PAM_ERR_INVALID_ARG, PAM_ERR_INVALID_ARG, PAM_ERR_INVALID_TS,
                              PAM_ERR_INVALID_TS};
    float up = -1.0f, down = -1.0f;
    for (size_t i = 0; i < sizeof bad_c / sizeof bad_c[0]; i++) {
        CHECK(pam_cascade_init(&c, TS) == PAM_OK && pam_cascade_init_options(&c, &bad_c[i]) == want_c[i] &&
                  pam_cascade_step(&c, 0.0f, 0.0f, 3 * BAR, 3 * BAR, &up, &down) ==
                      PAM_ERR_NOT_INITIALIZED,
              "cascade_init_options(bad options %zu)", i);
    }
    CHECK(pam_cascade_init_options(NULL, &co) == PAM_ERR_BAD_POINTER &&
              pam_cascade_init_options(&c, NULL) == PAM_ERR_BAD_POINTER &&
              pam_cascade_fault(&c) == PAM_ERR_NOT_INITIALIZED,
          "cascade_init_options(NULL)");
    /* The default options build what pam_cascade_init builds, but for the
     * hold: the same first tick. */
    CHECK(pam_cascade_init_options(&c, &co) == PAM_OK &&
              pam_cascade_step(&c, rad(31), rad(30), 3 * BAR, 3 * BAR, &up, &down) == PAM_OK &&
              near(up, 4.16, 1e-3) && near(down, 5.84, 1e-3),
          "default options' first tick %g, %g V", (double)up, (double)down);

    int32_t rc = cascade_faulted(PAM_SAFE_HOLD_CLOSED, 3 * BAR, &up, &down);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && up == 5.0f && down == 5.0f,
          "cascade, hold closed: %d, %g, %g V", rc, (double)up, (double)down);
    rc = cascade_faulted(PAM_SAFE_VENT, 3 * BAR, &up, &down);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && up == 0.0f && down == 0.0f,
          "cascade, vent: %d, %g, %g V", rc, (double)up, (double)down);
    /* Hold pressure: the PIs keep tracking 2.79 / 3.21 bar on the measured
     * 3 bar, so the upper valve exhausts (< 5 V) and the lower one fills
     * (> 5 V), by about the first tick's 4 V/bar * 0.21 bar. */
    rc = cascade_faulted(PAM_SAFE_HOLD_PRESSURE, 3 * BAR, &up, &down);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && near(up, 4.16, 0.05) && near(down, 5.84, 0.05),
          "cascade, hold pressure: %d, %g, %g V (4.16, 5.84 expected)", rc, (double)up,
          (double)down);
    /* ... and holds closed once a pressure reading is bad. */
    rc = cascade_faulted(PAM_SAFE_HOLD_PRESSURE, NAN, &up, &down);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && up == 5.0f && down == 5.0f,
          "cascade, hold pressure with a NaN pressure: %d, %g, %g V", rc, (double)up,
          (double)down);

    /* The hybrid loop, in free motion (the same cascade). */
    PamHybridOptions ho;
    memset(&ho, 0x5a, sizeof ho);
    CHECK(sizeof(PamHybridOptions) == 24 && pam_hybrid_options_default(&ho) == PAM_OK &&
              ho.ts_s == TS && ho.tip_mass_kg == 3.0f && ho.force_1_n == 30.0f &&
              ho.t_switch_s == 5.0f && ho.force_2_n == 50.0f &&
              ho.safe_state == PAM_SAFE_HOLD_PRESSURE && pam_hybrid_options_default(NULL) == PAM_ERR_BAD_POINTER,
          "hybrid_options_default: %g s, %g kg, %g N, %g s, %g N, %d", (double)ho.ts_s,
          (double)ho.tip_mass_kg, (double)ho.force_1_n, (double)ho.t_switch_s,
          (double)ho.force_2_n, ho.safe_state);
    static PamHybrid h;
    PamHybridOptions hb = ho;
    hb.safe_state = 7;
    CHECK(pam_hybrid_init(&h, TS, 3.0f) == PAM_OK && pam_hybrid_init_options(&h, &hb) == PAM_ERR_INVALID_ARG &&
              pam_hybrid_fault(&h) == PAM_ERR_NOT_INITIALIZED &&
              pam_hybrid_init_options(&h, NULL) == PAM_ERR_BAD_POINTER &&
              pam_hybrid_init_options(NULL, &ho) == PAM_ERR_BAD_POINTER,
          "hybrid_init_options(bad)");
    const int32_t states[] = {PAM_SAFE_HOLD_CLOSED, PAM_SAFE_VENT, PAM_SAFE_HOLD_PRESSURE};
    for (size_t i = 0; i < 3; i++) {
        hb = ho;
        hb.safe_state = states[i];
        up = down = -1.0f;
        int ok = pam_hybrid_init_options(&h, &hb) == PAM_OK &&
                 pam_hybrid_step(&h, rad(31), rad(30), 3 * BAR, 3 * BAR, 0.0f, &up, &down) == PAM_OK;
        rc = pam_hybrid_step(&h, rad(31), rad(30), 3 * BAR, 3 * BAR, NAN, &up, &down);
        int held = states[i] == PAM_SAFE_HOLD_CLOSED ? (up == 5.0f && down == 5.0f)
                   : states[i] == PAM_SAFE_VENT      ? (up == 0.0f && down == 0.0f)
                                                     : (up < 5.0f && down > 5.0f);
        CHECK(ok && rc == PAM_FAULT_NONFINITE_MEASUREMENT && held,
              "hybrid, safe state %d, NaN load cell: %d, %g, %g V", states[i], rc, (double)up,
              (double)down);
    }

    /* The arm: the muscle joints vent or close, the motors go to 0 N m. */
    static PamArm7 a;
    PamArm7Options ao;
    float q[PAM_ARM7_JOINTS];
    arm_pose(q);
    PamArm7Target target;
    PamArm7Reading reading;
    PamArm7Command cmd;
    memset(&target, 0, sizeof target);
    memcpy(target.position_rad, q, sizeof q);
    memset(&reading, 0, sizeof reading);
    memcpy(reading.angle_rad, q, sizeof q);
    static const int muscle[PAM_ARM7_JOINTS] = {1, 1, 0, 1, 0, 1, 1};
    for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
        reading.pressure_up_pa[k] = reading.pressure_down_pa[k] = muscle[k] ? 3 * BAR : 0.0f;
    }
    for (size_t i = 0; i < 3; i++) {
        for (int dead_angle = 0; dead_angle < 2; dead_angle++) {
            pam_arm7_options_default(&ao);
            ao.safe_state = states[i];
            PamArm7Command good;
            int ok = pam_arm7_init_options(&a, q, &ao) == PAM_OK &&
                     pam_arm7_step(&a, &target, &reading, &good) == PAM_OK;
            PamArm7Reading bad = reading;
            if (dead_angle) {
                bad.angle_rad[0] = NAN;
            } else {
                bad.pressure_up_pa[5] = NAN;
            }
            rc = pam_arm7_step(&a, &target, &bad, &cmd);
            /* hold pressure tracks the good tick's references while the
             * pressures are valid (a dead encoder), and holds closed once a
             * pressure reading is not */
            int tracks = states[i] == PAM_SAFE_HOLD_PRESSURE && dead_angle;
            float v = states[i] == PAM_SAFE_VENT ? 0.0f : 5.0f;
            float p = states[i] == PAM_SAFE_VENT ? 0.0f : 3 * BAR;
            int held = 1;
            for (int k = 0; k < PAM_ARM7_JOINTS; k++) {
                if (!muscle[k]) {
                    held = held && cmd.motor_torque_nm[k] == 0.0f;
                } else if (tracks) {
                    held = held && cmd.pressure_ref_up_pa[k] == good.pressure_ref_up_pa[k] &&
                           cmd.pressure_ref_down_pa[k] == good.pressure_ref_down_pa[k] &&
                           cmd.valve_up_v[k] >= 0.0f && cmd.valve_up_v[k] <= 10.0f &&
                           cmd.valve_down_v[k] >= 0.0f && cmd.valve_down_v[k] <= 10.0f;
                } else {
                    held = held && cmd.valve_up_v[k] == v && cmd.valve_down_v[k] == v &&
                           cmd.pressure_ref_up_pa[k] == p && cmd.pressure_ref_down_pa[k] == p;
                }
            }
            CHECK(ok && rc == PAM_FAULT_NONFINITE_MEASUREMENT && held,
                  "arm, safe state %d, dead %s: %d, joint 1 %g V, %g Pa", states[i],
                  dead_angle ? "encoder" : "pressure sensor", rc, (double)cmd.valve_up_v[0],
                  (double)cmd.pressure_ref_up_pa[0]);
        }
    }
}

/* ------------------------------------------------------------------ */
/* The RST controller, the RLS and seed 002's adaptive loop.           */

/* Seed 002 (Caldwell et al.): Table 3's model (eq. 11), delay 3, and the
 * closed-loop polynomial Td of eq. (16). */
static const double SEED002_A[3] = {-2.4463, 2.0028, -0.5529};
static const double SEED002_B[3] = {0.0078, 0.0529, -0.0212};
static const double SEED002_D = -0.0237;
static const float SEED002_TD[4] = {1.0f, -2.64f, 2.3228f, -0.68112f};

static int rst_ticks;
static int rls_samples;
static int adaptive_ticks;

/* Coefficient k of x * y (x_len and y_len coefficients). */
static double conv_at(const float *x, int x_len, const float *y, int y_len, int k) {
    double s = 0.0;
    for (int i = 0; i < x_len; i++) {
        if (k - i >= 0 && k - i < y_len) {
            s += (double)x[i] * (double)y[k - i];
        }
    }
    return s;
}

/* max |A R + B G - T| over the coefficients of the closed loop: the
 * pole-placement equation (eq. 17) checked on the law the library hands
 * back, so the closed-loop poles are T's (and z = 0). */
static double placement_residual(const float *a, int na, const float *b, int nb, const float *t,
                                 int nt, const PamRstLaw *law) {
    double worst = 0.0;
    for (int k = 0; k < na + law->r_len + nb + law->g_len; k++) {
        double tk = k < nt ? t[k] : 0.0;
        double e = conv_at(a, na, law->r, law->r_len, k) + conv_at(b, nb, law->g, law->g_len, k) - tk;
        worst = fmax(worst, fabs(e));
    }
    return worst;
}

/* An ARX plant A y = B u + d in double: y(k) from the past (u(k) applied
 * after), as seed 002's (kernel test ArxPlant). */
typedef struct {
    int na, nb, delay;
    double a[4], b[4], d;
    double past_y[4], past_u[8]; /* newest first */
} Arx;

static double arx_output(Arx *p) {
    double y = p->d;
    for (int i = 0; i < p->na; i++) {
        y -= p->a[i] * p->past_y[i];
    }
    for (int j = 0; j < p->nb; j++) {
        y += p->b[j] * p->past_u[p->delay + j - 1];
    }
    memmove(p->past_y + 1, p->past_y, sizeof p->past_y - sizeof p->past_y[0]);
    p->past_y[0] = y;
    return y;
}

static void arx_apply(Arx *p, double u) {
    memmove(p->past_u + 1, p->past_u, sizeof p->past_u - sizeof p->past_u[0]);
    p->past_u[0] = u;
}

/* The duty that holds y at rest: A(1) y = B(1) u + d. */
static double arx_steady_u(const Arx *p, double y) {
    double a1 = 1.0, b1 = 0.0;
    for (int i = 0; i < p->na; i++) a1 += p->a[i];
    for (int j = 0; j < p->nb; j++) b1 += p->b[j];
    return (a1 * y - p->d) / b1;
}

static void arx_rest(Arx *p, double y) {
    double u = arx_steady_u(p, y);
    for (int i = 0; i < 4; i++) p->past_y[i] = y;
    for (int i = 0; i < 8; i++) p->past_u[i] = u;
}

static Arx table3(double y0) {
    Arx p = {3, 3, 3, {0}, {0}, SEED002_D, {0}, {0}};
    memcpy(p.a, SEED002_A, sizeof SEED002_A);
    memcpy(p.b, SEED002_B, sizeof SEED002_B);
    arx_rest(&p, y0);
    return p;
}

static void check_rst_calls(void) {
    static PamRst never, c;
    PamRstOptions o, bad;
    PamRstLaw law;
    float u = -1.0f;
    const float one[1] = {1.0f}, f2[2] = {2.0f, 1.0f}, g1[1] = {4.0f};
    const float nan2[2] = {1.0f, NAN}, zero1[1] = {0.0f};
    float long13[13] = {1.0f};

    CHECK(pam_rst_size() == sizeof(PamRst) && pam_rst_align() == _Alignof(PamRst) &&
              sizeof(PamRstOptions) == 32 && sizeof(PamRstLaw) == 208,
          "PamRst %zu/%zu bytes, options %zu, law %zu", sizeof(PamRst), pam_rst_size(),
          sizeof(PamRstOptions), sizeof(PamRstLaw));
    memset(&o, 0x5a, sizeof o);
    CHECK(pam_rst_options_default(NULL) == PAM_ERR_BAD_POINTER && pam_rst_options_default(&o) == PAM_OK &&
              o.ts_s == 0.025f && o.u_min == 0.0f && o.u_max == 1.0f && o.safe_command == 0.0f &&
              o.integrator == 1 && o.order == PAM_DESIGN_HIGH && o.np == 2 &&
              o.demand_filter_hz == 0.0f,
          "rst_options_default");
    CHECK(pam_rst_step(&never, 0.0f, 0.0f, &u) == PAM_ERR_NOT_INITIALIZED &&
              pam_rst_reset(&never) == PAM_ERR_NOT_INITIALIZED &&
              pam_rst_fault(&never) == PAM_ERR_NOT_INITIALIZED &&
              pam_rst_preset(&never, 0.5f) == PAM_ERR_NOT_INITIALIZED &&
              pam_rst_law(&never, &law) == PAM_ERR_NOT_INITIALIZED && u == -1.0f,
          "zero-filled PamRst");
    CHECK(pam_rst_step(NULL, 0.0f, 0.0f, &u) == PAM_ERR_BAD_POINTER &&
              pam_rst_fault(NULL) == PAM_ERR_BAD_POINTER && pam_rst_reset(NULL) == PAM_ERR_BAD_POINTER &&
              pam_rst_init_law(NULL, one, 1, one, 1, one, 1, &o) == PAM_ERR_BAD_POINTER,
          "NULL PamRst");
    {
        /* Each handle has its own magic word: a rig is not an RST controller. */
        union {
            PamRst s;
            PamRig r;
        } both;
        memset(&both, 0, sizeof both);
        CHECK(pam_rig_init(&both.r, 3.0f, rad(65)) == PAM_OK &&
                  pam_rst_step(&both.s, 0.0f, 0.0f, &u) == PAM_ERR_NOT_INITIALIZED,
              "a PamRig accepted as a PamRst");
    }

    /* F = 2 + z^-1, G = H = 4 is normalised by F(0) = 2 (RstLaw::new). */
    CHECK(pam_rst_init_law(&c, f2, 2, g1, 1, g1, 1, &o) == PAM_OK && pam_rst_law(&c, &law) == PAM_OK &&
              law.f_len == 2 && law.f[0] == 1.0f && law.f[1] == 0.5f && law.g_len == 1 &&
              law.g[0] == 2.0f && law.r_len == 3 && law.r[1] == -0.5f && law.r[2] == -0.5f,
          "init_law normalises F(0) and forms R = (1 - z^-1) F");
    CHECK(pam_rst_step(&c, 0.0f, 0.0f, NULL) == PAM_ERR_BAD_POINTER && pam_rst_law(&c, NULL) == PAM_ERR_BAD_POINTER,
          "rst_step(command NULL)");

    /* Bad arguments: each refused with its code, the handle unusable. */
    struct {
        const float *f;
        size_t f_len;
        const float *g;
        size_t g_len;
        float ts, u_min, u_max, safe;
        int32_t integrator;
        int32_t want;
    } law_cases[] = {
        {NULL, 1, one, 1, 0.025f, 0, 1, 0, 1, PAM_ERR_BAD_POINTER},
        {one, 0, one, 1, 0.025f, 0, 1, 0, 1, PAM_ERR_INVALID_ARG},
        {one, 1, one, 0, 0.025f, 0, 1, 0, 1, PAM_ERR_INVALID_ARG},
        {long13, 13, one, 1, 0.025f, 0, 1, 0, 1, PAM_ERR_INVALID_ARG},
        {one, 1, nan2, 2, 0.025f, 0, 1, 0, 1, PAM_ERR_INVALID_ARG},
        {zero1, 1, one, 1, 0.025f, 0, 1, 0, 1, PAM_ERR_CONFIG}, /* F(0) = 0 */
        {long13, 12, one, 1, 0.025f, 0, 1, 0, 1, PAM_ERR_CONFIG}, /* R needs 13 */
        {one, 1, one, 1, 0.0f, 0, 1, 0, 1, PAM_ERR_INVALID_TS},
        {one, 1, one, 1, NAN, 0, 1, 0, 1, PAM_ERR_INVALID_TS},
        {one, 1, one, 1, -INFINITY, 0, 1, 0, 1, PAM_ERR_INVALID_TS},
        {one, 1, one, 1, 0.025f, 1, 0, 0, 1, PAM_ERR_INVALID_ARG},      /* unordered */
        {one, 1, one, 1, 0.025f, NAN, 1, 0, 1, PAM_ERR_INVALID_ARG},    /* NaN limit */
        {one, 1, one, 1, 0.025f, 0, 1, 2, 1, PAM_ERR_INVALID_ARG},      /* safe outside */
        {one, 1, one, 1, 0.025f, 0, 1, NAN, 1, PAM_ERR_INVALID_ARG},
        {one, 1, one, 1, 0.025f, 0, 1, 0, 2, PAM_ERR_INVALID_ARG},      /* integrator flag */
        {one, 1, one, 1, 0.025f, -INFINITY, INFINITY, 0, 0, PAM_OK},    /* unlimited */
    };
    long13[12] = 1.0f;
    for (size_t i = 0; i < sizeof law_cases / sizeof law_cases[0]; i++) {
        bad = o;
        bad.ts_s = law_cases[i].ts;
        bad.u_min = law_cases[i].u_min;
        bad.u_max = law_cases[i].u_max;
        bad.safe_command = law_cases[i].safe;
        bad.integrator = law_cases[i].integrator;
        pam_rst_init_law(&c, one, 1, one, 1, one, 1, &o);
        int32_t rc = pam_rst_init_law(&c, law_cases[i].f, law_cases[i].f_len, law_cases[i].g,
                                      law_cases[i].g_len, one, 1, &bad);
        CHECK(rc == law_cases[i].want &&
                  (rc == PAM_OK) == (pam_rst_step(&c, 0.0f, 0.0f, &u) == PAM_OK),
              "rst_init_law case %zu: %d, not %d (or the handle's state is wrong)", i, rc,
              law_cases[i].want);
    }
    CHECK(pam_rst_init_law(&c, one, 1, one, 1, one, 1, NULL) == PAM_ERR_BAD_POINTER &&
              pam_rst_fault(&c) == PAM_ERR_NOT_INITIALIZED,
          "rst_init_law(options NULL)");

    /* Designs: singular ones and bad design flags. */
    const float a2[3] = {1.0f, -0.7f, 0.1f};  /* roots 0.5, 0.2 */
    const float b_common[3] = {0.0f, 1.0f, -0.5f}; /* shares the root 0.5 */
    const float b_ok[2] = {0.0f, 1.0f};
    const float b_zero[2] = {0.0f, 0.0f};
    const float t2[3] = {1.0f, -0.6f, 0.0925f};
    struct {
        const float *b;
        size_t b_len;
        int32_t order, np;
        float hz;
        int32_t want;
    } design_cases[] = {
        {b_common, 3, PAM_DESIGN_MINIMUM, 0, 0.0f, PAM_ERR_CONFIG}, /* not coprime */
        {b_zero, 2, PAM_DESIGN_MINIMUM, 0, 0.0f, PAM_ERR_CONFIG},   /* B = 0 */
        {b_ok, 2, 2, 0, 0.0f, PAM_ERR_INVALID_ARG},                 /* unknown order */
        {b_ok, 2, PAM_DESIGN_HIGH, -1, 0.0f, PAM_ERR_INVALID_ARG},
        {b_ok, 2, PAM_DESIGN_HIGH, 12, 0.0f, PAM_ERR_INVALID_ARG},
        {b_ok, 2, PAM_DESIGN_HIGH, 1000000, 0.0f, PAM_ERR_INVALID_ARG}, /* huge order */
        {b_ok, 2, PAM_DESIGN_HIGH, 11, 0.0f, PAM_ERR_CONFIG},       /* F, G do not fit */
        {b_ok, 2, PAM_DESIGN_MINIMUM, 0, -1.0f, PAM_ERR_INVALID_ARG},
        {b_ok, 2, PAM_DESIGN_MINIMUM, 0, NAN, PAM_ERR_INVALID_ARG},
        {b_ok, 2, PAM_DESIGN_MINIMUM, 0, 20.0f, PAM_ERR_CONFIG},    /* Nyquist at 25 ms */
        {b_ok, 2, PAM_DESIGN_MINIMUM, 0, 6.0f, PAM_OK},
        {b_ok, 2, PAM_DESIGN_HIGH, 2, 0.0f, PAM_OK},
    };
    for (size_t i = 0; i < sizeof design_cases / sizeof design_cases[0]; i++) {
        bad = o;
        bad.order = design_cases[i].order;
        bad.np = design_cases[i].np;
        bad.demand_filter_hz = design_cases[i].hz;
        int32_t rc = pam_rst_init_design(&c, a2, 3, design_cases[i].b, design_cases[i].b_len, t2, 3, &bad);
        CHECK(rc == design_cases[i].want &&
                  (rc == PAM_OK) == (pam_rst_fault(&c) == PAM_OK),
              "rst_init_design case %zu: %d, not %d", i, rc, design_cases[i].want);
    }
    CHECK(pam_rst_init_design(&c, NULL, 3, b_ok, 2, t2, 3, &o) == PAM_ERR_BAD_POINTER &&
              pam_rst_init_design(&c, a2, 3, b_ok, 2, t2, 0, &o) == PAM_ERR_INVALID_ARG &&
              pam_rst_init_design(&c, a2, 3, b_ok, 2, (const float *)(const void *)((const char *)t2 + 1), 2, &o) ==
                  PAM_ERR_BAD_POINTER,
          "rst_init_design pointers and lengths");
}

/* A first-order plant y(k+1) = 0.9 y(k) + 0.1 u(k) under the PI-like RST
 * law designed by hand: with R = 1 - z^-1 (F = 1) and G = g0 + g1 z^-1,
 * A R + B G = 1 + (0.1 g0 - 1.9) z^-1 + (0.9 + 0.1 g1) z^-2, which is
 * (1 - 0.5 z^-1)^2 for g0 = 9, g1 = -6.5; H = G(1) = 2.5. */
static void check_rst_first_order(void) {
    static PamRst byhand, designed;
    PamRstOptions o;
    PamRstLaw law;
    pam_rst_options_default(&o);
    o.ts_s = 0.01f;
    o.u_min = -10.0f;
    o.u_max = 10.0f;
    o.order = PAM_DESIGN_MINIMUM;
    const float f[1] = {1.0f}, g[2] = {9.0f, -6.5f}, h[1] = {2.5f};
    const float a[2] = {1.0f, -0.9f}, b[2] = {0.0f, 0.1f}, t[3] = {1.0f, -1.0f, 0.25f};
    CHECK(pam_rst_init_law(&byhand, f, 1, g, 2, h, 1, &o) == PAM_OK &&
              pam_rst_init_design(&designed, a, 2, b, 2, t, 3, &o) == PAM_OK &&
              pam_rst_law(&designed, &law) == PAM_OK,
          "first-order RST laws");
    CHECK(law.f_len == 1 && law.g_len == 2 && near(law.g[0], 9.0, 1e-4) && near(law.g[1], -6.5, 1e-4) &&
              law.h_len == 1 && near(law.h[0], 2.5, 1e-4),
          "designed law F %d, G %d: %g %g, H %g (by hand 9, -6.5, 2.5)", law.f_len, law.g_len,
          (double)law.g[0], (double)law.g[1], (double)law.h[0]);
    /* Closed loop from rest, a unit step from k = 1: both controllers
     * against the designed response, the difference equation T y = B H r
     * in double (a double pole at 0.5). */
    double y = 0.0, y_ref[3] = {0.0, 0.0, 0.0}, r_hist[3] = {0.0, 0.0, 0.0};
    double worst = 0.0, worst_u = 0.0;
    for (int k = 0; k < 60; k++) {
        float ua, ub;
        double r = k >= 1 ? 1.0 : 0.0;
        int32_t ra = pam_rst_step(&byhand, (float)r, (float)y, &ua);
        int32_t rb = pam_rst_step(&designed, (float)r, (float)y, &ub);
        rst_ticks += 2;
        if (ra != PAM_OK || rb != PAM_OK) {
            worst = INFINITY;
        }
        worst_u = fmax(worst_u, fabs((double)ua - (double)ub));
        worst = fmax(worst, fabs(y - y_ref[0]));
        /* the reference model: y(k+1) = y(k) - 0.25 y(k-1) + 0.25 r(k) (T y = B H r) */
        memmove(r_hist + 1, r_hist, 2 * sizeof r_hist[0]);
        r_hist[0] = r;
        double next = y_ref[0] - 0.25 * y_ref[1] + 0.25 * r_hist[0];
        y_ref[2] = y_ref[1];
        y_ref[1] = y_ref[0];
        y_ref[0] = next;
        y = 0.9 * y + 0.1 * ua;
    }
    CHECK(worst < 1e-5 && worst_u < 1e-4 && near(y, 1.0, 1e-5),
          "first-order loop: worst deviation from the designed response %.2e, law vs design "
          "%.2e, y(60) = %.6f",
          worst, worst_u, y);

    /* The safe command: a NaN reference or measurement latches a fault;
     * the command is the options' safe command (here 0.3) until reset. */
    o.safe_command = 0.3f;
    float u = -1.0f;
    CHECK(pam_rst_init_law(&byhand, f, 1, g, 2, h, 1, &o) == PAM_OK &&
              pam_rst_step(&byhand, 1.0f, 0.0f, &u) == PAM_OK && near(u, 2.5, 1e-6),
          "first step from rest: u = H r = %g, expected 2.5", (double)u);
    int32_t rc = pam_rst_step(&byhand, 1.0f, NAN, &u);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && u == 0.3f && pam_rst_fault(&byhand) == rc,
          "NaN measurement: %d, u = %g", rc, (double)u);
    rc = pam_rst_step(&byhand, 1.0f, 0.5f, &u);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && u == 0.3f, "fault not latched: %d, %g", rc, (double)u);
    CHECK(pam_rst_preset(&byhand, NAN) == PAM_ERR_INVALID_ARG && pam_rst_preset(&byhand, 0.5f) == PAM_OK &&
              pam_rst_fault(&byhand) == PAM_FAULT_NONFINITE_MEASUREMENT,
          "preset keeps the fault");
    CHECK(pam_rst_reset(&byhand) == PAM_OK && pam_rst_fault(&byhand) == PAM_OK &&
              pam_rst_step(&byhand, INFINITY, 0.0f, &u) == PAM_FAULT_NONFINITE_SETPOINT && u == 0.3f,
          "infinite reference after reset: u = %g", (double)u);
    /* Preset: with the integrator and r = y the next command is the preset. */
    CHECK(pam_rst_reset(&byhand) == PAM_OK && pam_rst_preset(&byhand, 4.0f) == PAM_OK &&
              pam_rst_step(&byhand, 0.7f, 0.7f, &u) == PAM_OK && near(u, 4.0, 1e-6) &&
              pam_rst_preset(&byhand, 50.0f) == PAM_OK && pam_rst_step(&byhand, 0.7f, 0.7f, &u) == PAM_OK &&
              u == 10.0f,
          "bumpless preset (limited to 10): %g", (double)u);
}

/* Seed 002's designs (eq. 18-24) and the closed loop on Table 3's plant. */
static void check_rst_seed002(void) {
    static PamRst c;
    PamRstOptions o;
    PamRstLaw law;
    pam_rst_options_default(&o);
    float a[4] = {1.0f}, b[6] = {0.0f, 0.0f, 0.0f};
    for (int i = 0; i < 3; i++) {
        a[i + 1] = (float)SEED002_A[i];
        b[i + 3] = (float)SEED002_B[i];
    }
    /* The minimum-order controller, eq. (18)-(19) as printed. */
    o.order = PAM_DESIGN_MINIMUM;
    static const double F0[5] = {1.0, 0.8063, 0.6525, 0.4321, -0.3403};
    static const double G0[4] = {13.3012, -34.5306, 30.1477, -8.8757};
    int ok = pam_rst_init_design(&c, a, 4, b, 6, SEED002_TD, 4, &o) == PAM_OK &&
             pam_rst_law(&c, &law) == PAM_OK && law.f_len == 5 && law.g_len == 4;
    double worst = 0.0;
    for (int i = 0; ok && i < 5; i++) worst = fmax(worst, fabs(law.f[i] - F0[i]));
    for (int i = 0; ok && i < 4; i++) worst = fmax(worst, fabs(law.g[i] - G0[i]) / 30.0);
    CHECK(ok && worst < 2e-4, "seed 002 eq. 18-19 at f32: worst (relative for G) %.2e", worst);
    /* The high-order controller (np = 2), eq. (22)-(24): H = G(1) = 0.0425. */
    pam_rst_options_default(&o);
    ok = pam_rst_init_design(&c, a, 4, b, 6, SEED002_TD, 4, &o) == PAM_OK &&
         pam_rst_law(&c, &law) == PAM_OK;
    double g1 = 0.0;
    for (int i = 0; i < law.g_len; i++) g1 += law.g[i];
    double res = placement_residual(a, 4, b, 6, SEED002_TD, 4, &law);
    CHECK(ok && law.f_len == 8 && law.g_len == 7 && near(law.g[0], 1.6653, 0.005) &&
              near(law.h[0], 0.0425, 5e-5) && near(g1, law.h[0], 1e-5) && law.r_len == 9,
          "seed 002 eq. 22-24: F %d, G %d coefficients, g0 %g, H %g (0.0425 printed)", law.f_len,
          law.g_len, (double)law.g[0], (double)law.h[0]);
    /* (1 - z^-1) A F + B G = Td: closed-loop poles 0.86, 0.88, 0.90 and z = 0. */
    CHECK(res < 2e-5, "seed 002 high-order law misses Td by %.2e", res);

    /* On Table 3's plant (with its offset d) at rest at 1.0 V, preset to
     * the holding duty; the reference steps to 1.2 V. Unsaturated, the
     * deviation from rest follows Td dy = B H dr exactly (the integrator
     * cancels d): compare with that difference equation in double. */
    Arx p = table3(1.0);
    double u0 = arx_steady_u(&p, 1.0);
    CHECK(pam_rst_preset(&c, (float)u0) == PAM_OK, "preset");
    double dy_ref[4] = {0}, dr[8] = {0};
    double worst_dev = 0.0, u_lo = 1.0, u_hi = 0.0, y = 1.0;
    int steps_ok = 1;
    for (int k = 0; k < 400; k++) {
        y = arx_output(&p);
        double r = k >= 10 ? 1.2 : 1.0;
        float u;
        steps_ok = steps_ok && pam_rst_step(&c, (float)r, (float)y, &u) == PAM_OK;
        rst_ticks++;
        arx_apply(&p, u);
        u_lo = fmin(u_lo, u);
        u_hi = fmax(u_hi, u);
        worst_dev = fmax(worst_dev, fabs((y - 1.0) - dy_ref[0]));
        /* Td dy(k+1) = (B H dr)(k+1): dy(k+1) = 2.64 dy(k) - 2.3228 dy(k-1)
         * + 0.68112 dy(k-2) + H (b0 dr(k-2) + b1 dr(k-3) + b2 dr(k-4)) */
        memmove(dr + 1, dr, 7 * sizeof dr[0]);
        dr[0] = r - 1.0;
        double next = 2.64 * dy_ref[0] - 2.3228 * dy_ref[1] + 0.68112 * dy_ref[2] +
                      law.h[0] * (SEED002_B[0] * dr[2] + SEED002_B[1] * dr[3] + SEED002_B[2] * dr[4]);
        memmove(dy_ref + 1, dy_ref, 3 * sizeof dy_ref[0]);
        dy_ref[0] = next;
    }
    CHECK(steps_ok && u_lo > 0.0 && u_hi < 1.0 && worst_dev < 2e-4 && near(y, 1.2, 1e-4),
          "seed 002 RST on Table 3: deviation from B H / Td %.2e V, u in [%.3f, %.3f], y(400) "
          "= %.5f V",
          worst_dev, u_lo, u_hi, y);
}

/* A known ARX system, y = 1.5 y(k-1) - 0.7 y(k-2) + u(k-1) + 0.5 u(k-2)
 * + 0.2, driven by a deterministic pseudo-random +/-1 input (a 32-bit
 * LCG's top bit): the RLS recovers theta = [-1.5, 0.7, 1, 0.5, 0.2]. */
static void check_rls(void) {
    static PamRls never, r;
    PamRlsOptions o;
    PamRlsReport rep;
    float theta[PAM_RLS_MAX_PARAMS];
    const float zeros[5] = {0};

    CHECK(pam_rls_size() == sizeof(PamRls) && pam_rls_align() == _Alignof(PamRls) &&
              sizeof(PamRlsOptions) == 24 && sizeof(PamRlsReport) == 20,
          "PamRls sizes");
    memset(&o, 0x5a, sizeof o);
    CHECK(pam_rls_options_default(NULL) == PAM_ERR_BAD_POINTER && pam_rls_options_default(&o) == PAM_OK &&
              o.na == 3 && o.nb == 3 && o.delay == 3 && o.offset == 1 && o.forgetting == 0.0f &&
              o.p0 == 1e6f,
          "rls_options_default");
    CHECK(pam_rls_update(&never, 0.0f, 0.0f) == PAM_ERR_NOT_INITIALIZED &&
              pam_rls_theta(&never, theta, 12) == PAM_ERR_NOT_INITIALIZED &&
              pam_rls_report(&never, &rep) == PAM_ERR_NOT_INITIALIZED &&
              pam_rls_reset(&never) == PAM_ERR_NOT_INITIALIZED && pam_rls_update(NULL, 0, 0) == PAM_ERR_BAD_POINTER,
          "zero-filled or NULL PamRls");
    o = (PamRlsOptions){2, 2, 1, 1, 1.0f, 1e4f};
    struct {
        PamRlsOptions o;
        const float *theta0;
        size_t len;
        int32_t want;
    } cases[] = {
        {{2, 2, 1, 1, 1.0f, 1e4f}, NULL, 5, PAM_ERR_BAD_POINTER},
        {{2, 2, 1, 1, 1.0f, 1e4f}, zeros, 4, PAM_ERR_INVALID_ARG}, /* length */
        {{2, 2, 1, 1, 1.0f, 1e4f}, zeros, 0, PAM_ERR_INVALID_ARG},
        {{-1, 2, 1, 1, 1.0f, 1e4f}, zeros, 5, PAM_ERR_INVALID_ARG},
        {{2, 0, 1, 1, 1.0f, 1e4f}, zeros, 5, PAM_ERR_INVALID_ARG},
        {{2, 2, -3, 1, 1.0f, 1e4f}, zeros, 5, PAM_ERR_INVALID_ARG},
        {{2, 2, 1, 2, 1.0f, 1e4f}, zeros, 5, PAM_ERR_INVALID_ARG},  /* offset flag */
        {{1000000, 2, 1, 0, 1.0f, 1e4f}, zeros, 5, PAM_ERR_INVALID_ARG}, /* huge order */
        {{2, 2, 16, 1, 1.0f, 1e4f}, zeros, 5, PAM_ERR_INVALID_ARG}, /* history 17 */
        {{6, 6, 1, 1, 1.0f, 1e4f}, zeros, 5, PAM_ERR_INVALID_ARG},  /* 13 parameters */
        {{2, 2, 1, 1, 1.5f, 1e4f}, zeros, 5, PAM_ERR_INVALID_ARG},
        {{2, 2, 1, 1, -0.5f, 1e4f}, zeros, 5, PAM_ERR_INVALID_ARG},
        {{2, 2, 1, 1, NAN, 1e4f}, zeros, 5, PAM_ERR_INVALID_ARG},
        {{2, 2, 1, 1, 1.0f, 0.0f}, zeros, 5, PAM_ERR_INVALID_ARG},
        {{2, 2, 1, 1, 1.0f, INFINITY}, zeros, 5, PAM_ERR_INVALID_ARG},
        {{2, 2, 1, 1, 1.0f, 1e4f}, zeros, 5, PAM_OK},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        pam_rls_init(&r, &o, zeros, 5);
        int32_t rc = pam_rls_init(&r, &cases[i].o, cases[i].theta0, cases[i].len);
        CHECK(rc == cases[i].want && (rc == PAM_OK) == (pam_rls_update(&r, 0.0f, 0.0f) == PAM_OK),
              "rls_init case %zu: %d, not %d", i, rc, cases[i].want);
    }
    const float nan_theta[5] = {0, 0, NAN, 0, 0};
    CHECK(pam_rls_init(&r, &o, nan_theta, 5) == PAM_ERR_INVALID_ARG &&
              pam_rls_init(&r, NULL, zeros, 5) == PAM_ERR_BAD_POINTER &&
              pam_rls_init(NULL, &o, zeros, 5) == PAM_ERR_BAD_POINTER,
          "rls_init NaN theta0, NULL options");

    static const double truth[5] = {-1.5, 0.7, 1.0, 0.5, 0.2};
    const float forgetting[2] = {1.0f, 0.0f}; /* constant; seed 002's variable */
    for (int f = 0; f < 2; f++) {
        o.forgetting = forgetting[f];
        CHECK(pam_rls_init(&r, &o, zeros, 5) == PAM_OK, "rls_init");
        uint32_t lcg = 12345u;
        double y1 = 0.0, y2 = 0.0, u1 = 0.0, u2 = 0.0;
        int filling = 0, updated = 0;
        for (int k = 0; k < 400; k++) {
            double y = 1.5 * y1 - 0.7 * y2 + u1 + 0.5 * u2 + 0.2;
            lcg = lcg * 1664525u + 1013904223u;
            double u = (lcg >> 31) ? 1.0 : -1.0;
            CHECK(pam_rls_update(&r, (float)u, (float)y) == PAM_OK, "rls_update");
            rls_samples++;
            pam_rls_report(&r, &rep);
            filling += rep.outcome == PAM_RLS_FILLING;
            updated += rep.outcome == PAM_RLS_UPDATED;
            y2 = y1;
            y1 = y;
            u2 = u1;
            u1 = u;
        }
        double worst = 0.0;
        CHECK(pam_rls_theta(&r, theta, 5) == PAM_OK && pam_rls_report(&r, &rep) == PAM_OK, "theta");
        for (int i = 0; i < 5; i++) worst = fmax(worst, fabs(theta[i] - truth[i]));
        CHECK(worst < 1e-3 && filling == 2 && updated == 398 && rep.n_params == 5 &&
                  fabs(rep.error) < 1e-3 && rep.lambda <= 1.0f && rep.trace > 0.0f,
              "RLS (forgetting %g) recovers the ARX system to %.1e (theta %g %g %g %g %g), "
              "%d filling, %d updated, last error %g",
              (double)forgetting[f], worst, (double)theta[0], (double)theta[1], (double)theta[2],
              (double)theta[3], (double)theta[4], filling, updated, (double)rep.error);
    }
    /* A NaN sample: the fault code, the estimate kept, the history refilled. */
    float before[5], after[5];
    pam_rls_theta(&r, before, 5);
    int32_t rc = pam_rls_update(&r, NAN, 1.0f);
    pam_rls_theta(&r, after, 5);
    pam_rls_report(&r, &rep);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && memcmp(before, after, sizeof before) == 0 &&
              rep.outcome == PAM_RLS_REJECTED && isnan(rep.error) &&
              pam_rls_update(&r, 0.0f, INFINITY) == PAM_FAULT_NONFINITE_MEASUREMENT &&
              pam_rls_update(&r, 1.0f, 1.0f) == PAM_OK && pam_rls_report(&r, &rep) == PAM_OK &&
              rep.outcome == PAM_RLS_FILLING,
          "NaN sample: %d, outcome %d", rc, rep.outcome);
    CHECK(pam_rls_theta(&r, theta, 4) == PAM_ERR_INVALID_ARG && pam_rls_theta(&r, NULL, 5) == PAM_ERR_BAD_POINTER &&
              pam_rls_report(&r, NULL) == PAM_ERR_BAD_POINTER,
          "rls_theta too short or NULL");
    CHECK(pam_rls_reset(&r) == PAM_OK && pam_rls_theta(&r, theta, 12) == PAM_OK && theta[0] == 0.0f &&
              theta[4] == 0.0f && pam_rls_report(&r, &rep) == PAM_OK && rep.outcome == PAM_RLS_FILLING &&
              near(rep.trace, 5e4, 1.0),
          "reset: theta0 and P(0) = 1e4 I (trace %g)", (double)rep.trace);
}

/* max over 0.05..1 Hz of |B/A (model) - B/A (plant)| / |B/A (plant)| (Ts
 * 25 ms, delay 3), as the kernel's gain-step test measures convergence. */
static double response_error(const float *theta, const Arx *p) {
    static const double freqs[5] = {0.05, 0.1, 0.2, 0.5, 1.0};
    double worst = 0.0;
    for (int f = 0; f < 5; f++) {
        double w = 2.0 * PI * freqs[f] * 0.025, ar[2][2] = {{1, 0}, {1, 0}}, br[2][2] = {{0}};
        for (int i = 0; i < 3; i++) {
            double c = cos(-w * (i + 1)), s = sin(-w * (i + 1));
            ar[0][0] += theta[i] * c, ar[0][1] += theta[i] * s;
            ar[1][0] += p->a[i] * c, ar[1][1] += p->a[i] * s;
            c = cos(-w * (i + 3)), s = sin(-w * (i + 3));
            br[0][0] += theta[3 + i] * c, br[0][1] += theta[3 + i] * s;
            br[1][0] += p->b[i] * c, br[1][1] += p->b[i] * s;
        }
        double g[2][2];
        for (int m = 0; m < 2; m++) {
            double den = ar[m][0] * ar[m][0] + ar[m][1] * ar[m][1];
            g[m][0] = (br[m][0] * ar[m][0] + br[m][1] * ar[m][1]) / den;
            g[m][1] = (br[m][1] * ar[m][0] - br[m][0] * ar[m][1]) / den;
        }
        worst = fmax(worst, hypot(g[0][0] - g[1][0], g[0][1] - g[1][1]) / hypot(g[1][0], g[1][1]));
    }
    return worst;
}

/* Seed 002's adaptive loop on Table 3's plant (with its offset) tracking
 * the 0.1 Hz square wave 0.7 <-> 1.3 V; after 2 min the plant's gain B
 * rises by 30 % (the supply 200 -> 300 kPa of Fig. 11). As the kernel's
 * gain_step_keeps_tracking, at f32 and noise-free. */
static void check_adaptive(void) {
    static PamAdaptive never, a;
    PamAdaptiveOptions o, bad;
    PamAdaptiveReport rep;
    PamRstLaw law, designed;
    float theta[PAM_ADAPTIVE_PARAMS], u = -1.0f;

    CHECK(pam_adaptive_size() == sizeof(PamAdaptive) && pam_adaptive_align() == _Alignof(PamAdaptive) &&
              sizeof(PamAdaptiveOptions) == 16 && sizeof(PamAdaptiveReport) == 36,
          "PamAdaptive sizes");
    memset(&o, 0x5a, sizeof o);
    CHECK(pam_adaptive_options_default(NULL) == PAM_ERR_BAD_POINTER &&
              pam_adaptive_options_default(&o) == PAM_OK && o.order == PAM_DESIGN_HIGH && o.np == 2 &&
              o.regressors == PAM_REGRESSORS_HIGH_PASS && o.safe_command == 0.0f,
          "adaptive_options_default");
    CHECK(pam_adaptive_step(&never, 1, 1, &u) == PAM_ERR_NOT_INITIALIZED &&
              pam_adaptive_model(&never, theta) == PAM_ERR_NOT_INITIALIZED &&
              pam_adaptive_step(NULL, 1, 1, &u) == PAM_ERR_BAD_POINTER && u == -1.0f &&
              pam_adaptive_init(NULL, &o) == PAM_ERR_BAD_POINTER,
          "zero-filled or NULL PamAdaptive");
    {
        /* Each handle has its own magic word: an arm's plant is not an adaptive loop. */
        union {
            PamAdaptive a;
            PamArm7Plant p;
        } both;
        memset(&both, 0, sizeof both);
        CHECK(pam_arm7_plant_init(&both.p) == PAM_OK &&
                  pam_adaptive_step(&both.a, 1, 1, &u) == PAM_ERR_NOT_INITIALIZED,
              "a PamArm7Plant accepted as a PamAdaptive");
    }
    const struct {
        int32_t order, np, regressors;
        float safe;
        int32_t want;
    } cases[] = {
        {5, 2, 0, 0.0f, PAM_ERR_INVALID_ARG},
        {PAM_DESIGN_HIGH, -2, 0, 0.0f, PAM_ERR_INVALID_ARG},
        {PAM_DESIGN_HIGH, 100000, 0, 0.0f, PAM_ERR_INVALID_ARG},
        {PAM_DESIGN_HIGH, 6, 0, 0.0f, PAM_ERR_CONFIG}, /* R outgrows the capacity */
        {PAM_DESIGN_HIGH, 2, 2, 0.0f, PAM_ERR_INVALID_ARG},
        {PAM_DESIGN_HIGH, 2, 0, 1.5f, PAM_ERR_INVALID_ARG},
        {PAM_DESIGN_HIGH, 2, 0, NAN, PAM_ERR_INVALID_ARG},
        {PAM_DESIGN_MINIMUM, 0, PAM_REGRESSORS_LEVELS, 1.0f, PAM_OK},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        bad = (PamAdaptiveOptions){cases[i].order, cases[i].np, cases[i].regressors, cases[i].safe};
        pam_adaptive_init(&a, &o);
        int32_t rc = pam_adaptive_init(&a, &bad);
        CHECK(rc == cases[i].want && (rc == PAM_OK) == (pam_adaptive_fault(&a) == PAM_OK),
              "adaptive_init case %zu: %d, not %d", i, rc, cases[i].want);
    }
    CHECK(pam_adaptive_init(&a, NULL) == PAM_ERR_BAD_POINTER && pam_adaptive_fault(&a) == PAM_ERR_NOT_INITIALIZED,
          "adaptive_init(options NULL)");

    /* The initial law is seed 002's high-order design from Table 3, as
     * pam_rst_init_design makes it. */
    static PamRst rst;
    PamRstOptions ro;
    pam_rst_options_default(&ro);
    float am[4] = {1.0f}, bm[6] = {0};
    for (int i = 0; i < 3; i++) {
        am[i + 1] = (float)SEED002_A[i];
        bm[i + 3] = (float)SEED002_B[i];
    }
    CHECK(pam_adaptive_init(&a, &o) == PAM_OK && pam_adaptive_law(&a, &law) == PAM_OK &&
              pam_rst_init_design(&rst, am, 4, bm, 6, SEED002_TD, 4, &ro) == PAM_OK &&
              pam_rst_law(&rst, &designed) == PAM_OK && memcmp(&law, &designed, sizeof law) == 0 &&
              pam_adaptive_model(&a, theta) == PAM_OK && theta[0] == (float)SEED002_A[0] &&
              theta[5] == (float)SEED002_B[2] && theta[6] == 0.0f,
          "the adaptive loop starts from Table 3 and its law (H %g)", (double)law.h[0]);

    Arx p = table3(0.7);
    CHECK(pam_adaptive_preset(&a, (float)arx_steady_u(&p, 0.7)) == PAM_OK &&
              pam_adaptive_preset(&a, NAN) == PAM_ERR_INVALID_ARG,
          "adaptive preset");
    const int n = 14400, step_at = 4800, half = 200;
    double acc = 0.0, worst_before = 0.0, worst_after = 0.0, u_lo = 1.0, u_hi = 0.0;
    int ok = 1;
    for (int k = 0; k < n; k++) {
        if (k == step_at) {
            for (int j = 0; j < 3; j++) p.b[j] *= 1.3;
        }
        double y = arx_output(&p);
        double r = (k / half) % 2 == 0 ? 0.7 : 1.3;
        ok = ok && pam_adaptive_step(&a, (float)r, (float)y, &u) == PAM_OK;
        adaptive_ticks++;
        arx_apply(&p, u);
        u_lo = fmin(u_lo, u);
        u_hi = fmax(u_hi, u);
        int phase = k % half;
        if (phase >= half - 40) acc += r - y;
        if (phase == half - 1) {
            double e = fabs(acc / 40.0);
            acc = 0.0;
            if (k >= 1200 && k < step_at) worst_before = fmax(worst_before, e);
            if (k >= step_at + 2 * half) worst_after = fmax(worst_after, e);
        }
    }
    const float table3_theta[7] = {(float)SEED002_A[0], (float)SEED002_A[1], (float)SEED002_A[2],
                                   (float)SEED002_B[0], (float)SEED002_B[1], (float)SEED002_B[2], 0};
    double from = response_error(table3_theta, &p);
    CHECK(pam_adaptive_model(&a, theta) == PAM_OK && pam_adaptive_report(&a, &rep) == PAM_OK, "model");
    double to = response_error(theta, &p);
    if (verbose) {
        printf("adaptive: steady error before the gain step %.1e V, after %.1e V; response error "
               "to the new plant %.3f (Table 3) -> %.3f; u in [%.3f, %.3f]; %u steps, %u "
               "redesigns, %u projections, %u frozen, %u refused\n",
               worst_before, worst_after, from, to, u_lo, u_hi, rep.steps, rep.redesigns,
               rep.projections, rep.frozen, rep.refused);
    }
    CHECK(ok && worst_before < 1e-4 && worst_after < 1e-4 && u_lo > 0.0 && u_hi < 1.0,
          "adaptive loop across the gain step: steady error %.1e V before, %.1e V after, u in "
          "[%.3f, %.3f]",
          worst_before, worst_after, u_lo, u_hi);
    CHECK(near(from, 0.23, 0.01) && to < 0.9 * from && rep.steps == (uint32_t)n &&
              rep.redesigns > 0 && rep.redesigns <= rep.steps,
          "the model moves toward the new plant: response error %.3f -> %.3f; %u redesigns", from,
          to, rep.redesigns);

    /* A NaN reading latches the fault: the safe duty, the estimate and
     * the law stay, until reset (back to Table 3). */
    PamRstLaw held;
    float kept[PAM_ADAPTIVE_PARAMS];
    pam_adaptive_law(&a, &law);
    int32_t rc = pam_adaptive_step(&a, 1.0f, NAN, &u);
    int held_ok = u == 0.0f;
    for (int k = 0; k < 50; k++) {
        held_ok = held_ok && pam_adaptive_step(&a, 1.0f, 1.0f, &u) == rc && u == 0.0f;
    }
    pam_adaptive_law(&a, &held);
    pam_adaptive_model(&a, kept);
    CHECK(rc == PAM_FAULT_NONFINITE_MEASUREMENT && held_ok && memcmp(&law, &held, sizeof law) == 0 &&
              memcmp(kept, theta, sizeof kept) == 0 && pam_adaptive_fault(&a) == rc &&
              pam_adaptive_step(&a, INFINITY, 1.0f, &u) == rc,
          "adaptive NaN reading: %d, u %g", rc, (double)u);
    CHECK(pam_adaptive_reset(&a) == PAM_OK && pam_adaptive_fault(&a) == PAM_OK &&
              pam_adaptive_law(&a, &law) == PAM_OK && memcmp(&law, &designed, sizeof law) == 0 &&
              pam_adaptive_report(&a, &rep) == PAM_OK && rep.steps == 0 &&
              pam_adaptive_step(&a, NAN, 1.0f, &u) == PAM_FAULT_NONFINITE_SETPOINT,
          "adaptive reset");
}

/* ------------------------------------------------------------------ */
/* Seed 004's task-space PID (pam_task7_*) on the EXO-UL7, the tool its */
/* handle. The plant is a stand-in written here, the chain's joints     */
/* moving at q' = tau / d (no inertia, no gravity: the loop runs        */
/* without gravity compensation): the law's sign and convergence, not   */
/* the arm's dynamics, are checked.                                     */

static const float TASK_TS = 0.001f;
static const double TASK_DAMPING = 1.0; /* N m s/rad */
/* Shoulder flexed 30 deg, abducted 20, rotated 10; elbow at 90 deg;    */
/* the wrist pronated 20, flexed -20, deviated 10: inside a human arm's */
/* ranges, away from the straight elbow's singularity.                  */
static const double TASK_POSE_DEG[PAM_TASK7_JOINTS] = {30, 20, 10, 90, 20, -20, 10};
/* The EXO-UL7's motor limits (SEED004_TORQUE_LIMIT, N m). */
static const float TASK_TORQUE_LIMIT[PAM_TASK7_JOINTS] = {60, 60, 60, 30, 10, 10, 10};
static const double TASK_STEP_M = 0.02; /* along x */
enum { TASK_TICKS = 3000 };             /* 3 s */

static PamTask7 task_never_initialised;
static int task_ticks;

static void task_options(PamTask7Options *o) {
    memset(o, 0, sizeof *o);
    o->ts_s = TASK_TS;
    for (int k = 0; k < PAM_TASK7_JOINTS; k++) {
        o->kp[k] = k < 3 ? 400.0f : k < 6 ? 50.0f : 5.0f;
        o->kd[k] = k < 3 ? 0.5f : k < 6 ? 0.05f : 0.0f;
        o->torque_limit_nm[k] = TASK_TORQUE_LIMIT[k];
    }
    o->null_vector[2] = 1.0f; /* J3, the elbow's swivel: seed 004's b (SEED004_NULL_VECTOR) */
}

static void task_reading(const double q[PAM_TASK7_JOINTS], PamArm7Reading *r) {
    memset(r, 0, sizeof *r);
    for (int k = 0; k < PAM_TASK7_JOINTS; k++) {
        r->angle_rad[k] = (float)q[k];
    }
}

static double task_distance(const float *a, const float *b) {
    double s = 0.0;
    for (int i = 0; i < 3; i++) {
        s += ((double)a[i] - b[i]) * ((double)a[i] - b[i]);
    }
    return sqrt(s);
}

static int task_torques_zero(const PamArm7Command *c) {
    for (int k = 0; k < PAM_TASK7_JOINTS; k++) {
        if (c->motor_torque_nm[k] != 0.0f || c->valve_up_v[k] != 0.0f ||
            c->valve_down_v[k] != 0.0f) {
            return 0;
        }
    }
    return 1;
}

static void check_task7(void) {
    static PamTask7 t;
    PamTask7Options o, bad;
    PamTask7Target target, here, now;
    PamArm7Reading reading;
    PamArm7Command cmd, untouched;
    double q[PAM_TASK7_JOINTS];
    float qf[PAM_TASK7_JOINTS];

    CHECK(pam_task7_size() == sizeof(PamTask7) && pam_task7_align() == _Alignof(PamTask7),
          "PamTask7: %zu bytes, %zu-aligned in C; %zu, %zu in Rust", sizeof(PamTask7),
          _Alignof(PamTask7), pam_task7_size(), pam_task7_align());
    CHECK(sizeof(PamTask7Target) == 28 && sizeof(PamTask7Options) == 152,
          "task structs: %zu, %zu bytes", sizeof(PamTask7Target), sizeof(PamTask7Options));

    for (int k = 0; k < PAM_TASK7_JOINTS; k++) {
        q[k] = rad(TASK_POSE_DEG[k]);
        qf[k] = (float)q[k];
    }
    task_options(&o);
    task_reading(q, &reading);
    memset(&target, 0, sizeof target);
    memset(&untouched, 0x5a, sizeof untouched);
    cmd = untouched;

    /* NULL, misuse and bad options. */
    CHECK(pam_task7_init(NULL, &o) == PAM_ERR_BAD_POINTER &&
              pam_task7_init(&t, NULL) == PAM_ERR_BAD_POINTER &&
              pam_task7_fault(&t) == PAM_ERR_NOT_INITIALIZED,
          "task7_init(NULL)");
    CHECK(pam_task7_step(&task_never_initialised, &target, &reading, &cmd) ==
                  PAM_ERR_NOT_INITIALIZED &&
              pam_task7_step(NULL, &target, &reading, &cmd) == PAM_ERR_BAD_POINTER &&
              memcmp(&cmd, &untouched, sizeof cmd) == 0 &&
              pam_task7_reset(&task_never_initialised) == PAM_ERR_NOT_INITIALIZED &&
              pam_task7_fault(NULL) == PAM_ERR_BAD_POINTER &&
              pam_task7_holding(&task_never_initialised) == PAM_ERR_NOT_INITIALIZED &&
              pam_task7_holding(NULL) == PAM_ERR_BAD_POINTER,
          "zero-filled or NULL PamTask7");
    const struct {
        int field;
        float value;
        int32_t want;
    } cases[] = {
        {0, 0.0f, PAM_ERR_INVALID_TS},  {0, NAN, PAM_ERR_INVALID_TS},
        {1, -1.0f, PAM_ERR_CONFIG},     {2, NAN, PAM_ERR_CONFIG},
        {3, -0.1f, PAM_ERR_CONFIG},     {4, 0.0f, PAM_ERR_CONFIG},
        {5, INFINITY, PAM_ERR_CONFIG},  {6, 2.0f, PAM_ERR_INVALID_ARG},
        {6, 1.0f, PAM_OK},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        bad = o;
        switch (cases[i].field) {
        case 0: bad.ts_s = cases[i].value; break;
        case 1: bad.kp[3] = cases[i].value; break;
        case 2: bad.kd[0] = cases[i].value; break;
        case 3: bad.derivative_filter_s = cases[i].value; break;
        case 4: bad.torque_limit_nm[6] = cases[i].value; break;
        case 5: bad.null_vector[1] = cases[i].value; break;
        default: bad.gravity = (int32_t)cases[i].value; break;
        }
        pam_task7_init(&t, &o);
        int32_t rc = pam_task7_init(&t, &bad);
        CHECK(rc == cases[i].want && (rc == PAM_OK) == (pam_task7_fault(&t) == PAM_OK),
              "task7_init case %zu: %d, not %d", i, rc, cases[i].want);
    }
    qf[3] = NAN;
    CHECK(pam_task7_tool_pose(NULL, &here) == PAM_ERR_BAD_POINTER &&
              pam_task7_tool_pose(qf, NULL) == PAM_ERR_BAD_POINTER &&
              pam_task7_tool_pose(qf, &here) == PAM_ERR_INVALID_ARG,
          "task7_tool_pose bad calls");
    qf[3] = (float)q[3];

    /* A 2 cm step along x from where the tool is, against the stand-in. */
    CHECK(pam_task7_init(&t, &o) == PAM_OK && pam_task7_tool_pose(qf, &here) == PAM_OK,
          "task7_init, tool_pose");
    target = here;
    target.position_m[0] += (float)TASK_STEP_M;
    int ok = 1, valves = 1;
    double first = 0.0;
    for (int n = 0; n < TASK_TICKS; n++) {
        task_reading(q, &reading);
        ok = ok && pam_task7_step(&t, &target, &reading, &cmd) == PAM_OK &&
             pam_task7_holding(&t) == 0;
        task_ticks++;
        for (int k = 0; k < PAM_TASK7_JOINTS; k++) {
            ok = ok && isfinite(cmd.motor_torque_nm[k]) && fabsf(cmd.motor_torque_nm[k]) <= TASK_TORQUE_LIMIT[k];
            valves = valves && cmd.valve_up_v[k] == 0.0f && cmd.valve_down_v[k] == 0.0f;
            if (n == 0) first += (double)cmd.motor_torque_nm[k] * cmd.motor_torque_nm[k];
            q[k] += TASK_TS * cmd.motor_torque_nm[k] / TASK_DAMPING;
            qf[k] = (float)q[k];
        }
    }
    pam_task7_tool_pose(qf, &now);
    double err = task_distance(now.position_m, target.position_m);
    double turn = task_distance(now.rotation_rad, here.rotation_rad);
    if (verbose) {
        printf("task7: 2 cm step, after %.1f s: position error %.2e m, orientation %.2e rad "
               "(first torque %.2f N m)\n",
               TASK_TICKS * TASK_TS, err, turn, sqrt(first));
    }
    CHECK(ok && valves && sqrt(first) > 1.0 && err < 1e-4 && turn < 1e-3,
          "task7 step toward the reference: error %.2e m, orientation %.2e rad", err, turn);

    /* The arm hanging straight, the wrist flexed 90 deg, is singular
     * twice over (the straight elbow: the handle cannot move along the
     * arm; J5 and J7 on one line): the loop holds its last command (zero
     * after a reset), without a fault. (At a singular pose the f32 Gram
     * matrix J1 J1^T keeps pivots of rounding size, and their sign decides
     * whether the Cholesky refuses it: with the elbow straight alone,
     * q = 0, it does not; at this pose it does.) */
    double singular[PAM_TASK7_JOINTS] = {0, 0, 0, 0, 0, rad(90), 0};
    task_reading(singular, &reading);
    CHECK(pam_task7_reset(&t) == PAM_OK &&
              pam_task7_step(&t, &target, &reading, &cmd) == PAM_OK &&
              pam_task7_holding(&t) == 1 && task_torques_zero(&cmd),
          "task7 singular pose: holding %d", pam_task7_holding(&t));

    /* A NaN reading latches the fault: zero torque until reset. */
    task_reading(q, &reading);
    pam_task7_reset(&t);
    int32_t good = pam_task7_step(&t, &target, &reading, &cmd);
    reading.angle_rad[4] = NAN;
    int32_t rc = pam_task7_step(&t, &target, &reading, &cmd);
    int held = task_torques_zero(&cmd);
    task_reading(q, &reading);
    held = held && pam_task7_step(&t, &target, &reading, &cmd) == rc && task_torques_zero(&cmd);
    CHECK(good == PAM_OK && rc == PAM_FAULT_NONFINITE_MEASUREMENT && held &&
              pam_task7_fault(&t) == rc,
          "task7 NaN reading: %d", rc);
    target.rotation_rad[1] = NAN;
    CHECK(pam_task7_reset(&t) == PAM_OK && pam_task7_fault(&t) == PAM_OK &&
              pam_task7_step(&t, &target, &reading, &cmd) == PAM_FAULT_NONFINITE_SETPOINT &&
              task_torques_zero(&cmd),
          "task7 reset, then a NaN reference");
}

int main(void) {
    verbose = getenv("PAM_HARNESS_VERBOSE") != NULL;
    check_abi();
    check_bad_calls();
    check_first_tick();
    check_faults();
    check_closed_loop();
    check_hybrid_bad_calls();
    check_hybrid_first_tick();
    check_collision();
    check_constant_force();
    check_arm_abi_and_bad_calls();
    check_arm_closed_loop();
    check_arm_seed003_tracking();
    check_arm_tool_force();
    check_arm_seed003_faults();
    check_safe_states();
    check_rst_calls();
    check_rst_first_order();
    check_rst_seed002();
    check_rls();
    check_adaptive();
    check_task7();
    FILE *out = failed ? stderr : stdout;
    fprintf(out,
            "firmware harness: %d ticks (cascade %d, hybrid %d, arm %d, of which seed 003's "
            "loop %d, rst %d, adaptive %d, task %d), %d RLS samples, %d passed, %d failed\n",
            cascade_ticks + hybrid_ticks + arm_ticks + rst_ticks + adaptive_ticks + task_ticks,
            cascade_ticks, hybrid_ticks, arm_ticks, arm_seed003_ticks, rst_ticks, adaptive_ticks,
            task_ticks, rls_samples, passed, failed);
    return failed ? 1 : 0;
}

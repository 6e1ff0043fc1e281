/*
 * pam_firmware.h: C ABI of the pam-firmware static library
 * (firmware/src/): loops of pam-core in single precision, no heap, no
 * globals, never panics:
 *   pam_cascade_*     the seed 000 cascade position loop (Fig. 7),
 *   pam_hybrid_*      the seed 000 hybrid position/force loop (Fig. 5) with
 *                     its torque/force estimator (eq. 4-6),
 *   pam_rig_*         a test plant: pam-core's seed 000 rig and RK4 step,
 *   pam_arm7_*        the seed 003 7-axis arm's decentralised cascade with
 *                     gravity or inverse-dynamics feed-forward,
 *   pam_arm7_plant_*  a test plant: pam-core's seed 003 arm and RK4 step,
 *   pam_rst_*         the RST pole-placement controller (seeds 001, 002),
 *   pam_rls_*         on-line ARX identification (UD recursive least squares),
 *   pam_adaptive_*    seed 002's adaptive pole-placement loop,
 *   pam_task7_*       seed 004's task-space PID on the EXO-UL7.
 *
 * Units are SI: rad, Pa (gauge), s, N, N*m; valve commands in V (0..10,
 * 5 = closed).
 *
 * Return codes: 0 is success, negative codes are caller errors (nothing
 * was done), positive codes mean the loop is holding its safe command.
 *
 * Keep in sync with firmware/src/; harness/harness.c checks the sizes and
 * alignments of the handles against the library at run time.
 */
#ifndef PAM_FIRMWARE_H
#define PAM_FIRMWARE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Success. */
#define PAM_OK 0
/* A pointer argument was NULL or misaligned for its type. */
#define PAM_ERR_BAD_POINTER (-1)
/* The handle was never initialised, or its last init failed. */
#define PAM_ERR_NOT_INITIALIZED (-2)
/* The sample time is NaN, infinite, zero or negative. */
#define PAM_ERR_INVALID_TS (-3)
/* pam-core rejected the loop configuration for another reason. */
#define PAM_ERR_CONFIG (-4)
/* Another argument is NaN, infinite or out of its range. */
#define PAM_ERR_INVALID_ARG (-5)
/* Holding the safe command: a measurement was NaN or infinite. */
#define PAM_FAULT_NONFINITE_MEASUREMENT 1
/* Holding the safe command: the set-point was NaN or infinite. */
#define PAM_FAULT_NONFINITE_SETPOINT 2
/* Holding the safe command: the controller computed a non-finite command. */
#define PAM_FAULT_NONFINITE_COMMAND 3
/* Holding the safe command: a reading was finite but beyond any sensor's
 * range (|angle| > 2 pi, gauge pressure outside vacuum (-1.013 bar)..15 bar,
 * |load| > 1e5 N). */
#define PAM_FAULT_MEASUREMENT_OUT_OF_RANGE 4
/* Holding the safe command: an angle moved more in one tick than a joint at
 * 20 rad/s can (an encoder glitch). */
#define PAM_FAULT_ANGLE_JUMP 5
/* Holding the safe command: the valves sat at a rail (0 or 10 V) for 0.25 s
 * while the angle stayed within one encoder quantum (a frozen encoder). */
#define PAM_FAULT_FROZEN_SENSOR 6

/* What a loop commands while a fault is latched (the options' safe_state,
 * pam-core's SafeState; docs/safety.md). */
#define PAM_SAFE_HOLD_CLOSED 0   /* both valves at the null, 5 V (they leak: a
                                  * loaded arm sags, 8.9 deg in 10 s on the
                                  * simulated seed 000 rig with 3 kg) */
#define PAM_SAFE_VENT 1          /* both valves to exhaust, 0 V */
#define PAM_SAFE_HOLD_PRESSURE 2 /* pam-core's default: the pressure PIs keep
                                  * tracking the last good references while
                                  * the pressure readings are valid (finite,
                                  * within range; not after a frozen encoder),
                                  * else hold closed for good until reset */

#define PAM_CASCADE_SIZE 384
#define PAM_CASCADE_ALIGN 8

#ifdef __cplusplus
#define PAM_ALIGNAS(n) alignas(n)
#else
#define PAM_ALIGNAS(n) _Alignas(n)
#endif

/*
 * Storage for one loop, allocated by the caller (a static is typical).
 * Opaque: only the functions below may touch it. Zero-filled storage
 * (any C static) reports PAM_ERR_NOT_INITIALIZED until pam_cascade_init.
 */
typedef struct PamCascade {
    PAM_ALIGNAS(PAM_CASCADE_ALIGN) unsigned char opaque[PAM_CASCADE_SIZE];
} PamCascade;

/*
 * Builds the seed 000 cascade (CascadeConfig::<f32>::seed000()) with
 * sample time ts_s seconds (the paper uses 0.002) into *out; the previous
 * contents of *out do not matter.
 * Returns PAM_OK, PAM_ERR_BAD_POINTER, PAM_ERR_INVALID_TS or PAM_ERR_CONFIG;
 * on failure *out is marked not initialised.
 */
int32_t pam_cascade_init(PamCascade *out, float ts_s);

/*
 * One tick: set-point and measured joint angle (rad), measured gauge
 * pressures of the upper and lower muscle (Pa) in; valve command voltages
 * out. Returns PAM_OK; or PAM_FAULT_* (> 0) while the loop holds its safe
 * state (both valves 5 V after pam_cascade_init), latched by a NaN/infinite
 * input or command until pam_cascade_reset; or a negative code, in which case nothing is
 * written and the loop does not advance.
 */
int32_t pam_cascade_step(PamCascade *c, float setpoint_rad, float angle_rad,
                         float pressure_up_pa, float pressure_down_pa,
                         float *valve_up_v, float *valve_down_v);

/* How pam_cascade_init_options builds the loop. 8 bytes. */
typedef struct PamCascadeOptions {
    float ts_s;         /* sample time (s), finite and > 0; seed 000's 0.002 */
    int32_t safe_state; /* PAM_SAFE_* while a fault is latched */
} PamCascadeOptions;

/* CascadeConfig::seed000()'s options into *out: ts_s 0.002,
 * PAM_SAFE_HOLD_PRESSURE (pam-core's default). PAM_OK or PAM_ERR_BAD_POINTER. */
int32_t pam_cascade_options_default(PamCascadeOptions *out);

/*
 * As pam_cascade_init, with the sample time and the safe state of *options
 * (pam_cascade_init is this with {ts_s, PAM_SAFE_HOLD_CLOSED}).
 * PAM_ERR_BAD_POINTER also for a NULL/misaligned options,
 * PAM_ERR_INVALID_ARG for an unknown safe state.
 */
int32_t pam_cascade_init_options(PamCascade *out, const PamCascadeOptions *options);

/* Clears integrators, filters and any latched fault; keeps the configuration. */
int32_t pam_cascade_reset(PamCascade *c);

/* The latched fault: PAM_OK, a PAM_FAULT_* code, or a negative error code. */
int32_t pam_cascade_fault(const PamCascade *c);

/*
 * The gauge pressure references (Pa) of the last tick (the mean pressure,
 * 3 bar, right after init). Returns PAM_OK or a negative code.
 */
int32_t pam_cascade_pressure_refs(const PamCascade *c, float *up_pa, float *down_pa);

/* sizeof / _Alignof PamCascade as the library sees them. */
size_t pam_cascade_size(void);
size_t pam_cascade_align(void);

/* ------------------------------------------------------------------ */
/* The hybrid position/force loop (seed 000 section 5, Fig. 5).        */

#define PAM_HYBRID_SIZE 1024
#define PAM_HYBRID_ALIGN 8

/* pam_hybrid_mode, PamHybridReport.mode: the controller in charge. */
#define PAM_MODE_POSITION 0
#define PAM_MODE_FORCE 1

/*
 * Storage for one hybrid loop, allocated by the caller; opaque. Zero-filled
 * storage reports PAM_ERR_NOT_INITIALIZED until an init succeeds.
 */
typedef struct PamHybrid {
    PAM_ALIGNAS(PAM_HYBRID_ALIGN) unsigned char opaque[PAM_HYBRID_SIZE];
} PamHybrid;

/*
 * What the loop estimated in its last tick. Torques in N*m, lifting sense
 * (positive holds the arm up); forces in N at the tip, positive pushing
 * toward the lower stop. All NaN before the first tick; force_reference_n
 * is NaN in position mode. 28 bytes.
 */
typedef struct PamHybridReport {
    float torque_pressure_nm; /* tau_pres, eq. (4): muscle model at the pressures */
    float torque_newton_nm;   /* tau_newt, eq. (5): Newton's law, free arm */
    float torque_estimate_nm; /* the hybrid estimate the loop uses */
    float force_estimate_n;   /* eq. (6) on the hybrid estimate */
    float force_reference_n;  /* the force reference tracked (NaN: none) */
    int32_t contact;          /* 1 while the contact observer says contact */
    int32_t mode;             /* PAM_MODE_POSITION or PAM_MODE_FORCE */
} PamHybridReport;

/*
 * Builds the seed 000 hybrid loop:
 *   HybridConfig::<f32, Dmsp20, PulleyGeometry>::seed000(
 *     HybridEstimatorConfig::seed000(RigModel::new(
 *       ArmConfig::seed000(tip_mass_kg), Dmsp20::new(0.2),
 *       PulleyGeometry::seed000(), 0.367)))
 * with sample time ts_s (0.002 in the paper) everywhere, into *out. The
 * force set-point is seed 000's: 30 N, then 50 N from 5 s on the loop's
 * clock (ticks since init or reset).
 * Returns PAM_OK, PAM_ERR_BAD_POINTER, PAM_ERR_INVALID_TS or PAM_ERR_CONFIG
 * (bad tip mass; ts_s above ~15.9 ms, too slow for the estimator); on
 * failure *out is marked not initialised.
 */
int32_t pam_hybrid_init(PamHybrid *out, float ts_s, float tip_mass_kg);

/*
 * As pam_hybrid_init with the force set-point f1_n (N) from time zero and
 * f2_n from t_switch_s (s); t_switch_s = INFINITY keeps f1_n for ever. The
 * force reference starts at the force estimated at impact and moves toward
 * the set-point at 100 N/s at most. The schedule is fixed once built: to
 * change it, init again (the loop state starts over).
 * PAM_ERR_CONFIG also for a non-finite force or a NaN/negative t_switch_s.
 */
int32_t pam_hybrid_init_force(PamHybrid *out, float ts_s, float tip_mass_kg, float f1_n,
                              float t_switch_s, float f2_n);

/* How pam_hybrid_init_options builds the loop. 24 bytes. */
typedef struct PamHybridOptions {
    float ts_s;        /* sample time (s), finite, > 0, up to ~15.9 ms */
    float tip_mass_kg; /* the tip mass the estimator assumes, finite, >= 0 */
    float force_1_n;   /* force set-point from time zero */
    float t_switch_s;  /* when force_2_n takes over; INFINITY: never */
    float force_2_n;
    int32_t safe_state; /* PAM_SAFE_* while a fault is latched */
} PamHybridOptions;

/* Seed 000's options into *out: 0.002 s, 3 kg, 30 N then 50 N from 5 s,
 * PAM_SAFE_HOLD_PRESSURE (pam-core's default). PAM_OK or PAM_ERR_BAD_POINTER. */
int32_t pam_hybrid_options_default(PamHybridOptions *out);

/*
 * As pam_hybrid_init_force with the fields of *options (pam_hybrid_init and
 * pam_hybrid_init_force hold closed: PAM_SAFE_HOLD_CLOSED).
 * PAM_ERR_BAD_POINTER also for a NULL/misaligned options,
 * PAM_ERR_INVALID_ARG for an unknown safe state.
 */
int32_t pam_hybrid_init_options(PamHybrid *out, const PamHybridOptions *options);

/*
 * Bumpless start: the position PID outputs the pressure difference dp_pa
 * (P_up = P0 - dP, P_down = P0 + dP, Pa) for zero error, typically the dP
 * that holds the arm at rest where it starts (pam_rig_equilibrium gives
 * it). Call after init or reset, before the first tick.
 * Returns PAM_OK, PAM_ERR_INVALID_ARG (non-finite dp_pa, nothing changed)
 * or a negative code for a bad handle.
 */
int32_t pam_hybrid_preset(PamHybrid *h, float dp_pa);

/*
 * Replaces the force set-point with a constant force_n (N) from the next
 * tick; the force reference moves to it at 100 N/s.
 * Returns PAM_OK, PAM_ERR_INVALID_ARG (non-finite force, nothing changed)
 * or a negative code for a bad handle.
 */
int32_t pam_hybrid_set_force(PamHybrid *h, float force_n);

/*
 * One tick: angle set-point and measured joint angle (rad), measured gauge
 * pressures (Pa) and the load cell (N; the loop estimates the force itself,
 * the reading only has to be finite) in; valve command voltages out.
 * The angle set-point steers position mode (free motion); on impact the
 * contact observer hands the muscles to the force PID, at separation back.
 * Returns PAM_OK; or PAM_FAULT_* (> 0) while the loop holds its safe
 * state (both valves 5 V after pam_hybrid_init), latched by a NaN/infinite
 * input or command until pam_hybrid_reset; or a negative code, in which case nothing is
 * written and the loop does not advance.
 */
int32_t pam_hybrid_step(PamHybrid *h, float angle_setpoint_rad, float angle_rad,
                        float pressure_up_pa, float pressure_down_pa, float contact_force_n,
                        float *valve_up_v, float *valve_down_v);

/*
 * Clears controllers, estimator, the force schedule's clock, the preset and
 * any latched fault; back to position mode; keeps the configuration.
 */
int32_t pam_hybrid_reset(PamHybrid *h);

/* The latched fault: PAM_OK, a PAM_FAULT_* code, or a negative error code. */
int32_t pam_hybrid_fault(const PamHybrid *h);

/* PAM_MODE_POSITION, PAM_MODE_FORCE, or a negative error code. */
int32_t pam_hybrid_mode(const PamHybrid *h);

/* The estimates of the last tick into *out; PAM_OK or a negative code. */
int32_t pam_hybrid_report(const PamHybrid *h, PamHybridReport *out);

/* The gauge pressure references (Pa) of the last tick (3 bar after init). */
int32_t pam_hybrid_pressure_refs(const PamHybrid *h, float *up_pa, float *down_pa);

/* sizeof / _Alignof PamHybrid as the library sees them. */
size_t pam_hybrid_size(void);
size_t pam_hybrid_align(void);

/* ------------------------------------------------------------------ */
/* Test plant: pam-core's seed 000 rig (Seed000Rig<f32>) and rk4_step.  */
/* Not firmware; here so C harnesses can close the loops on the same    */
/* physics as the host simulator (and the panic-never check covers it). */

#define PAM_RIG_SIZE 1024
#define PAM_RIG_ALIGN 8
/* A rig state: theta (rad), omega (rad/s), p_up, p_down (ABSOLUTE Pa),
 * spool_up, spool_down (-1..1). */
#define PAM_RIG_STATES 6
#define PAM_RIG_MAX_SUBSTEPS 10000u

/* The rig's configuration (the state is the caller's float[6]); opaque. */
typedef struct PamRig {
    PAM_ALIGNAS(PAM_RIG_ALIGN) unsigned char opaque[PAM_RIG_SIZE];
} PamRig;

/* What the rig's sensors read: noise-free, unquantised, gauge pressures. */
typedef struct PamRigReading {
    float angle_rad;
    float pressure_up_pa;
    float pressure_down_pa;
    float contact_force_n; /* load cell at the lower stop, >= 0 */
} PamRigReading;

/*
 * RigConfig::seed000(tip_mass_kg) with the lower stop at lower_stop_rad
 * (seed 000's collision tests: 61.5 deg; pam-core's default is 65 deg).
 * Returns PAM_OK, PAM_ERR_BAD_POINTER or PAM_ERR_CONFIG.
 */
int32_t pam_rig_init(PamRig *out, float tip_mass_kg, float lower_stop_rad);

/*
 * At rest at angle_rad with the muscles at mean_pressure_pa -/+ dP (gauge)
 * balancing gravity: the state into state[6], dP (Pa) into *dp_pa.
 * PAM_ERR_INVALID_ARG if there is no such rest state (nothing written).
 */
int32_t pam_rig_equilibrium(const PamRig *rig, float angle_rad, float mean_pressure_pa,
                            float state[PAM_RIG_STATES], float *dp_pa);

/*
 * Advances state by dt_s in `substeps` RK4 steps, valve voltages held
 * (pam-core's simulator: 0.1 ms steps, 20 per 2 ms tick).
 * PAM_ERR_INVALID_ARG (state untouched) for a non-finite or non-positive
 * dt_s, substeps outside 1..PAM_RIG_MAX_SUBSTEPS, non-finite voltages.
 */
int32_t pam_rig_step(PamRig *rig, float state[PAM_RIG_STATES], float valve_up_v,
                     float valve_down_v, float dt_s, uint32_t substeps);

/* The sensor readings in state into *out; PAM_OK or a negative code. */
int32_t pam_rig_read(const PamRig *rig, const float state[PAM_RIG_STATES],
                     PamRigReading *out);

/* sizeof / _Alignof PamRig as the library sees them. */
size_t pam_rig_size(void);
size_t pam_rig_align(void);

/* ------------------------------------------------------------------ */
/* The seed 003 7-axis arm (Kastner et al.): decentralised cascade.    */
/* Joints 1, 2, 4, 6, 7 (indices 0, 1, 3, 5, 6) are antagonistic muscle */
/* pairs, each running the seed 000 cascade with its gains scaled to    */
/* the joint; joints 3 and 5 (indices 2, 4) are motors, in N*m.         */
/* "up" is the muscle pulling toward -q, "down" the one toward +q.      */

#define PAM_ARM7_JOINTS 7
#define PAM_ARM7_SIZE 16384
#define PAM_ARM7_ALIGN 8

/* The feed-forward (pam_arm7_init, PamArm7Options.feedforward): the model
 * torque the loop adds, from its own chain model on the reference. A
 * muscle joint turns it into the dP that gives it at the measured angle
 * (seed 003's affine torque model); a motor adds it to its command. */
#define PAM_FEEDFORWARD_NONE 0    /* the joint laws alone */
#define PAM_FEEDFORWARD_GRAVITY 1 /* g(q_d) */
#define PAM_FEEDFORWARD_FULL 2    /* M(q_d) q_d'' + C(q_d, q_d') q_d' + g(q_d) + d q_d' */

/* The muscle joints' pressure control (PamArm7Options.pressure). */
#define PAM_PRESSURE_PI 0       /* seed 000's two PI loops (pam_arm7_init's) */
#define PAM_PRESSURE_FLATNESS 1 /* seed 003's flatness-based control: the flat
                                 * chamber model inverted on the reference, a
                                 * 60/s P term on the error, the joint velocity
                                 * from a 30 Hz filter of the encoder */

/*
 * Storage for one arm loop, allocated by the caller; opaque. Zero-filled
 * storage reports PAM_ERR_NOT_INITIALIZED until pam_arm7_init succeeds.
 */
typedef struct PamArm7 {
    PAM_ALIGNAS(PAM_ARM7_ALIGN) unsigned char opaque[PAM_ARM7_SIZE];
} PamArm7;

/* What the joints should do this tick, joint 1 first. 84 bytes. */
typedef struct PamArm7Target {
    float position_rad[PAM_ARM7_JOINTS];
    float velocity_rad_s[PAM_ARM7_JOINTS];      /* only the full feed-forward uses */
    float acceleration_rad_s2[PAM_ARM7_JOINTS]; /* these two */
} PamArm7Target;

/* What the arm's sensors read this tick. 108 bytes. */
typedef struct PamArm7Reading {
    float angle_rad[PAM_ARM7_JOINTS];
    float pressure_up_pa[PAM_ARM7_JOINTS];   /* gauge; 0 on the motor joints */
    float pressure_down_pa[PAM_ARM7_JOINTS]; /* gauge; 0 on the motor joints */
    /* The tool's force/torque sensor, Fx Fy Fz (N) Mx My Mz (N*m), base
     * frame. The loop does not use it (its tool force is sensorless); the
     * safety gate checks it (finite, |component| <= 1e5). */
    float wrench[6];
} PamArm7Reading;

/* What the loop commands this tick. 140 bytes. */
typedef struct PamArm7Command {
    float valve_up_v[PAM_ARM7_JOINTS];           /* 0..10 V, 5 = closed; 0 on motors */
    float valve_down_v[PAM_ARM7_JOINTS];         /* 0 on the motor joints */
    float motor_torque_nm[PAM_ARM7_JOINTS];      /* 0 on the muscle joints */
    float pressure_ref_up_pa[PAM_ARM7_JOINTS];   /* gauge; 0 on the motor joints */
    float pressure_ref_down_pa[PAM_ARM7_JOINTS]; /* gauge; 0 on the motor joints */
} PamArm7Command;

/* How pam_arm7_init_options builds the loop. 20 bytes. */
typedef struct PamArm7Options {
    /* Sample time (s), finite and > 0; seed 003's 0.0005. With flatness or
     * the observer at most about 5.3 ms (their 30 Hz velocity filters). */
    float ts_s;
    int32_t feedforward; /* PAM_FEEDFORWARD_* */
    int32_t pressure;    /* PAM_PRESSURE_* */
    /* The disturbance observer's bandwidth K_O on every joint (1/s), finite
     * and >= 0; 0: no observer (no disturbance torques, no tool force). */
    float observer_gain_per_s;
    /* PAM_SAFE_* of the muscle joints while a fault is latched: HOLD_CLOSED
     * (valves 5 V, references 3 bar) or VENT (0 V, references 0);
     * HOLD_PRESSURE, pam-core's default: each muscle joint's PI pressure
     * loops track the references of the last good tick while every pressure
     * reading is valid, else as HOLD_CLOSED. The motors always go to 0 N*m. */
    int32_t safe_state;
} PamArm7Options;

/*
 * Seed 003's loop into *out: ts_s 0.0005, PAM_FEEDFORWARD_FULL,
 * PAM_PRESSURE_FLATNESS, observer_gain_per_s 20 (SEED003_OBSERVER_GAIN),
 * PAM_SAFE_HOLD_PRESSURE (pam-core's default; closed on the arm).
 * PAM_OK or PAM_ERR_BAD_POINTER (nothing written).
 */
int32_t pam_arm7_options_default(PamArm7Options *out);

/*
 * Builds the seed 003 arm's joint loop as *options says into *out: the
 * gains scaled to each joint at pose_rad as by pam_arm7_init, the
 * feed-forward, the muscle joints' pressure control and, for
 * observer_gain_per_s > 0, the disturbance torque observer
 *   Q_dis,i = K_O integral([M q'' + h + d q' - Q]_i - Q_dis,i) dt
 * (velocities and accelerations from a 30 Hz filter of each encoder; the
 * loop adds tau_ff - Q_dis) with the sensorless tool force at the flange
 * centre (0.07 m out on link 7). The previous contents of *out do not
 * matter.
 * Returns PAM_OK; PAM_ERR_BAD_POINTER (out, pose_rad or options
 * NULL/misaligned); PAM_ERR_INVALID_TS; PAM_ERR_INVALID_ARG for an unknown
 * feed-forward, pressure or safe-state flag, an observer gain NaN, infinite
 * or < 0, or a pose as for pam_arm7_init; PAM_ERR_CONFIG (e.g. a sample time too long
 * for the velocity filters). On failure *out is marked not initialised.
 */
int32_t pam_arm7_init_options(PamArm7 *out, const float pose_rad[PAM_ARM7_JOINTS],
                              const PamArm7Options *options);

/*
 * Builds seed003_control::<f32>(&pose) with sample time ts_s in place of
 * its 0.5 ms (pass 0.0005f for seed 003's) and feed-forward `feedforward`
 * (PAM_FEEDFORWARD_*) into *out: the seed 003 arm's decentralised cascade,
 * the seed 000 gains scaled to each joint at pose_rad (its inertia and its
 * muscle pair's torque per bar there), times 0.5, with seed 000's PI
 * pressure loops and no observer: pam_arm7_init_options with
 * {ts_s, feedforward, PAM_PRESSURE_PI, 0, PAM_SAFE_HOLD_PRESSURE}. The previous contents of *out
 * do not matter.
 * Returns PAM_OK; PAM_ERR_BAD_POINTER (out or pose_rad NULL/misaligned);
 * PAM_ERR_INVALID_TS; PAM_ERR_INVALID_ARG for an unknown feed-forward flag
 * or a pose angle that is not finite or outside its joint's travel (muscle
 * joints 1, 2, 4, 6, 7: about +/-38, 46, 49, 43, 43 deg; motors +/-170
 * deg); PAM_ERR_CONFIG. On failure *out is marked not initialised.
 */
int32_t pam_arm7_init(PamArm7 *out, const float pose_rad[PAM_ARM7_JOINTS], int32_t feedforward,
                      float ts_s);

/*
 * One tick: targets and readings in, the command out.
 * Returns PAM_OK; or PAM_FAULT_* (> 0) while the loop holds its safe
 * command (every muscle joint's valves at 5 V with references at the mean
 * pressure, 3 bar, or with PAM_SAFE_VENT at 0 V with references 0; every
 * motor at 0 N*m), latched by a NaN/infinite target,
 * reading or command, or a reading beyond any sensor's range, of any joint,
 * until pam_arm7_reset; or a negative code, in which case nothing is
 * written and the loop does not advance.
 */
int32_t pam_arm7_step(PamArm7 *a, const PamArm7Target *target, const PamArm7Reading *reading,
                      PamArm7Command *out);

/*
 * Bumpless start: presets every joint's law so that, with the feed-forward
 * for *target at the angles of *reading, its first output at zero error is
 * hold[k]: dP (Pa; P_up = P0 - dP, P_down = P0 + dP) on a muscle joint,
 * N*m on a motor joint (pam_arm7_plant_equilibrium gives both). Call after
 * init or reset, before the first tick. Without it the loop starts cold
 * (integrators at zero), which with gravity feed-forward holds the arm too.
 * Returns PAM_OK; PAM_ERR_INVALID_ARG for a NaN/infinite input or a reading
 * beyond any sensor's range (nothing changed), or if the preset fails
 * anyway (then the joint laws are cleared as by a reset; a latched fault
 * stays); or a negative code for a bad handle or pointer.
 */
int32_t pam_arm7_preset(PamArm7 *a, const PamArm7Target *target, const PamArm7Reading *reading,
                        const float hold[PAM_ARM7_JOINTS]);

/* Clears every joint's law and pressure PIs, the preset and any latched
 * fault; keeps the configuration. */
int32_t pam_arm7_reset(PamArm7 *a);

/* The latched fault: PAM_OK, a PAM_FAULT_* code, or a negative error code. */
int32_t pam_arm7_fault(const PamArm7 *a);

/*
 * The feed-forward torques (N*m, +q) of the last tick into torque_nm[7]:
 * all NaN without feed-forward, before the first tick, after
 * pam_arm7_reset and while a fault is latched. PAM_OK or a negative code
 * (nothing written).
 */
int32_t pam_arm7_feedforward(const PamArm7 *a, float torque_nm[PAM_ARM7_JOINTS]);

/*
 * The disturbance observer's estimate Q_dis (N*m, +q) after the last tick
 * into torque_nm[7]: what each joint needed beyond its actuator's nominal
 * torque (a muscle pair's affine model at the measured angle and
 * pressures, a motor's last command). All NaN without observer, before the
 * first tick, after pam_arm7_reset and while a fault is latched. PAM_OK or
 * a negative code (nothing written).
 */
int32_t pam_arm7_disturbance(const PamArm7 *a, float torque_nm[PAM_ARM7_JOINTS]);

/*
 * The sensorless force (N, base frame, Fx Fy Fz) acting on the tool (the
 * flange centre) after the last tick, into force_n[3]: the force whose
 * J^T f best explains Q_dis (damped least squares). The muscles'
 * hysteresis, which the model lacks, puts it off by a few N; the
 * force/torque sensor's reading plays no part. NaN as for
 * pam_arm7_disturbance. PAM_OK or a negative code (nothing written).
 */
int32_t pam_arm7_tool_force(const PamArm7 *a, float force_n[3]);

/* sizeof / _Alignof PamArm7 as the library sees them. */
size_t pam_arm7_size(void);
size_t pam_arm7_align(void);

/* ------------------------------------------------------------------ */
/* Test plant: pam-core's seed 003 arm (seed003_arm::<f32>()) and       */
/* rk4_step. Not firmware; here so C harnesses can close the arm loop   */
/* on the same physics as the host simulator.                           */

#define PAM_ARM7_PLANT_SIZE 8192
#define PAM_ARM7_PLANT_ALIGN 8
/* An arm state: 6 x 7 floats, column-major, one column per joint:
 * muscle joint [q (rad), q' (rad/s), p_up, p_down (ABSOLUTE Pa),
 * spool_up, spool_down (-1..1)]; motor joint [q, q', tau_m (N*m), 0, 0, 0].
 * Element (row i, joint k) is state[6 * k + i]. */
#define PAM_ARM7_STATES 42
#define PAM_ARM7_MAX_SUBSTEPS 10000u

/* The arm (and its muscles' committed hysteresis; the state is the
 * caller's float[42]); opaque. */
typedef struct PamArm7Plant {
    PAM_ALIGNAS(PAM_ARM7_PLANT_ALIGN) unsigned char opaque[PAM_ARM7_PLANT_SIZE];
} PamArm7Plant;

/* seed003_arm::<f32>(): no external wrench, hysteresis unloaded at q = 0.
 * PAM_OK, PAM_ERR_BAD_POINTER or PAM_ERR_CONFIG. */
int32_t pam_arm7_plant_init(PamArm7Plant *out);

/*
 * At rest at pose_rad with every muscle joint at mean_pressure_pa -/+ dP
 * (gauge) and every motor at its torque, holding the arm against gravity:
 * the state into state[42], and per joint what pam_arm7_preset needs into
 * hold[7] (dP in Pa on a muscle joint, the motor's torque in N*m). Also
 * unloads the muscles' hysteresis at the pose (as the host simulator does
 * at a run's start), so the state is a rest state.
 * PAM_ERR_INVALID_ARG (nothing written, plant untouched) for a pose angle
 * not finite or outside its travel, a mean pressure not positive, or a
 * joint its actuator cannot hold there.
 */
int32_t pam_arm7_plant_equilibrium(PamArm7Plant *plant, const float pose_rad[PAM_ARM7_JOINTS],
                                   float mean_pressure_pa, float state[PAM_ARM7_STATES],
                                   float hold[PAM_ARM7_JOINTS]);

/*
 * Applies wrench[6] (Fx Fy Fz in N, Mx My Mz in N*m, base frame) to the
 * arm at its tool (the force/torque sensor site, the flange centre) from
 * the next pam_arm7_plant_step on; all zeros removes it, pam_arm7_plant_init
 * too. pam_arm7_plant_read reports it as the sensor's reading and
 * pam_arm7_plant_equilibrium holds the arm against it.
 * PAM_ERR_INVALID_ARG (nothing changed) for a NaN or infinite component.
 */
int32_t pam_arm7_plant_set_wrench(PamArm7Plant *plant, const float wrench[6]);

/*
 * Advances state by dt_s in `substeps` RK4 steps with *command held,
 * committing the hysteresis after each (seed 003's 0.5 ms tick: 5 steps of
 * 0.1 ms). The plant obeys the muscle joints' valve voltages and the motor
 * joints' torques. PAM_ERR_INVALID_ARG (state and plant untouched) for a
 * non-finite or non-positive dt_s, substeps outside 1..PAM_ARM7_MAX_SUBSTEPS,
 * or a non-finite valve voltage or motor torque.
 */
int32_t pam_arm7_plant_step(PamArm7Plant *plant, float state[PAM_ARM7_STATES],
                            const PamArm7Command *command, float dt_s, uint32_t substeps);

/* The sensor readings in state into *out: noise-free, unquantised, gauge
 * pressures (0 on the motors), the tool wrench the applied one (0 unless
 * pam_arm7_plant_set_wrench set one). PAM_OK or a negative code. */
int32_t pam_arm7_plant_read(const PamArm7Plant *plant, const float state[PAM_ARM7_STATES],
                            PamArm7Reading *out);

/* sizeof / _Alignof PamArm7Plant as the library sees them. */
size_t pam_arm7_plant_size(void);
size_t pam_arm7_plant_align(void);

/* ------------------------------------------------------------------ */
/* Seed 004's task-space PID (Yu, Rosen, Li, section IV, eq. 17-19, 25) */
/* on the 7-joint EXO-UL7: u = J^T u_x, J the tool's six task          */
/* rows over one augmented row h' = ((1 - J1^T (J1 J1^T)^-1 J1) b)^T    */
/* (eq. 3-4), u_x a PID per row (derivative on the measurement, the     */
/* velocity J q' from the angles' backward difference), optionally plus */
/* g^_x = J^-T g^(q) from the chain's model. The chain is seed 004's    */
/* EXO-UL7 with its wearer's arm (pam-core presets::seed004, modified   */
/* DH, a right arm hanging straight down at q = 0); the tool is its     */
/* handle, force site 0 on link 7. Readings and command are the arm's   */
/* structs: pressures 0; valves and references 0 out, motor_torque_nm.  */

#define PAM_TASK7_JOINTS 7
#define PAM_TASK7_SIZE 4096
#define PAM_TASK7_ALIGN 8

/*
 * Storage for one task-space loop, allocated by the caller; opaque.
 * Zero-filled storage reports PAM_ERR_NOT_INITIALIZED until pam_task7_init
 * succeeds.
 */
typedef struct PamTask7 {
    PAM_ALIGNAS(PAM_TASK7_ALIGN) unsigned char opaque[PAM_TASK7_SIZE];
} PamTask7;

/* The task-space reference, base frame. 28 bytes. */
typedef struct PamTask7Target {
    float position_m[3];   /* the tool point */
    float rotation_rad[3]; /* the tool's orientation as a rotation vector (axis * angle);
                            * its error is r sin(theta) of R_d R^T */
    float augmented;       /* x_a, x_a' = h' q' (seed 004: 0) */
} PamTask7Target;

/* How pam_task7_init builds the loop. Rows in PamTask7Target's order:
 * x, y, z (N/m, N/(m s), N s/m), the three rotation rows (N m/rad, ...),
 * the augmented row. 152 bytes. */
typedef struct PamTask7Options {
    float ts_s;                /* sample time (s), finite and > 0 */
    float kp[PAM_TASK7_JOINTS];
    float ki[PAM_TASK7_JOINTS];
    float kd[PAM_TASK7_JOINTS]; /* on the measurement (eq. 19) */
    float derivative_filter_s;  /* the derivative's filter (s), >= 0; 0: none */
    float null_vector[PAM_TASK7_JOINTS];     /* b of eq. (4); seed 004: J3, {0, 0, 1, 0, 0, 0, 0} */
    float torque_limit_nm[PAM_TASK7_JOINTS]; /* per joint, finite and > 0; the EXO-UL7's
                                              * motors: {60, 60, 60, 30, 10, 10, 10} */
    int32_t gravity;           /* 1: eq. (25)'s gravity compensation; 0: none */
} PamTask7Options;

/*
 * Builds the loop of *options into *out (its previous contents do not
 * matter). Returns PAM_OK; PAM_ERR_BAD_POINTER (out or options
 * NULL/misaligned); PAM_ERR_INVALID_TS; PAM_ERR_INVALID_ARG for a gravity
 * flag other than 0 or 1; PAM_ERR_CONFIG for a gain or filter negative or
 * not finite, a torque limit not finite and > 0, a non-finite b. On
 * failure *out is marked not initialised.
 */
int32_t pam_task7_init(PamTask7 *out, const PamTask7Options *options);

/*
 * One tick: the reference and the readings in, the torques out.
 * Returns PAM_OK, also while a numerically singular Jacobian (or a
 * non-finite torque) holds the last command (pam_task7_holding); a
 * PAM_FAULT_* code (> 0) while the loop holds its safe command (every
 * torque 0), latched by a NaN or infinite reference, reading or command,
 * a reading beyond any sensor's range or an angle jump, until
 * pam_task7_reset; or a negative code (nothing written, loop not advanced).
 * out may overlap the inputs.
 */
int32_t pam_task7_step(PamTask7 *a, const PamTask7Target *target, const PamArm7Reading *reading,
                       PamArm7Command *out);

/* Clears the PIDs, the last command and any latched fault. PAM_OK or < 0. */
int32_t pam_task7_reset(PamTask7 *a);

/* The latched fault: PAM_OK, PAM_FAULT_* (> 0), or < 0. */
int32_t pam_task7_fault(const PamTask7 *a);

/* 1 when the last tick held the command before it (singular Jacobian),
 * 0 when it computed its own; < 0 for a bad or uninitialised a. */
int32_t pam_task7_holding(const PamTask7 *a);

/* The tool's pose at angle_rad as a reference (augmented 0): the target
 * that holds the tool where it is. PAM_OK, PAM_ERR_BAD_POINTER, or
 * PAM_ERR_INVALID_ARG for a non-finite angle (nothing written). */
int32_t pam_task7_tool_pose(const float angle_rad[PAM_TASK7_JOINTS], PamTask7Target *out);

/* sizeof / _Alignof PamTask7 as the library sees them. */
size_t pam_task7_size(void);
size_t pam_task7_align(void);

/* ------------------------------------------------------------------ */
/* The RST pole-placement controller (seeds 001, 002): R u = H r - G y, */
/* R = (1 - z^-1) F with the integrator (Caldwell et al., Fig. 5,       */
/* eq. 12-15), F monic. Polynomials in z^-1, coefficient k at index k.  */

#define PAM_RST_SIZE 1024
#define PAM_RST_ALIGN 8
/* Coefficients a polynomial holds (degree 11 at most). */
#define PAM_RST_CAPACITY 12

/* PamRstOptions.order, PamAdaptiveOptions.order: the pole-placement design. */
#define PAM_DESIGN_MINIMUM 0 /* the minimum-order F0, G0 (seed 002 eq. 18-19) */
#define PAM_DESIGN_HIGH 1    /* F0 + B P, G0 - A_R P, P of degree np minimising
                              * the sum of squares of G (eq. 20-23) */

/* Storage for one RST controller; opaque. Zero-filled storage reports
 * PAM_ERR_NOT_INITIALIZED until an init succeeds. */
typedef struct PamRst {
    PAM_ALIGNAS(PAM_RST_ALIGN) unsigned char opaque[PAM_RST_SIZE];
} PamRst;

/* How pam_rst_init_law / pam_rst_init_design build it. 32 bytes. */
typedef struct PamRstOptions {
    float ts_s;         /* sample time (s), finite and > 0 */
    float u_min, u_max; /* command limits, not NaN, u_min < u_max; +/-INFINITY: none */
    float safe_command; /* the command while a fault is latched, within the limits */
    int32_t integrator; /* 1: R = (1 - z^-1) F (a design solves for A_R = (1 - z^-1) A); 0: R = F */
    int32_t order;      /* design only: PAM_DESIGN_* */
    int32_t np;         /* design only, PAM_DESIGN_HIGH: degree of P, 0..PAM_RST_CAPACITY - 1 */
    float demand_filter_hz; /* design only: Richardson et al.'s demand filter
                             * 1 / (1 - h z^-1), h = exp(-2 pi f_c ts), cut-off
                             * below 1 / (2 ts_s); 0: none */
} PamRstOptions;

/* An RST law's polynomials: f_len (degree + 1) coefficients of f are used,
 * the rest 0; likewise g, h, r. 208 bytes. */
typedef struct PamRstLaw {
    float f[PAM_RST_CAPACITY]; /* F, monic */
    float g[PAM_RST_CAPACITY]; /* G, the feedback polynomial */
    float h[PAM_RST_CAPACITY]; /* H, the demand polynomial (1 coefficient without filter) */
    float r[PAM_RST_CAPACITY]; /* R = (1 - z^-1) F with the integrator, F without */
    int32_t f_len, g_len, h_len, r_len;
} PamRstLaw;

/* Seed 002's controller options into *out: ts_s 0.025, limits 0..1 (the
 * duty cycle), safe_command 0, integrator 1, PAM_DESIGN_HIGH with np 2, no
 * demand filter. PAM_OK or PAM_ERR_BAD_POINTER (nothing written). */
int32_t pam_rst_options_default(PamRstOptions *out);

/*
 * The controller of the given F, G, H (1..PAM_RST_CAPACITY coefficients
 * each, F(0) != 0; all three are divided by F(0)) with the options' sample
 * time, limits, safe command and integrator (RstLaw::new); the design
 * fields are not read. The previous contents of *out do not matter.
 * Returns PAM_OK; PAM_ERR_BAD_POINTER (a NULL/misaligned pointer);
 * PAM_ERR_INVALID_TS; PAM_ERR_INVALID_ARG (a length of 0 or above the
 * capacity, a NaN/infinite coefficient, an integrator flag other than 0/1,
 * NaN or unordered limits, a safe command outside them); PAM_ERR_CONFIG
 * (F(0) = 0; R too long for the capacity). On failure *out is marked not
 * initialised.
 */
int32_t pam_rst_init_law(PamRst *out, const float *f, size_t f_len, const float *g,
                         size_t g_len, const float *h, size_t h_len,
                         const PamRstOptions *options);

/*
 * Pole placement for the plant A y = B u (B with its delay as leading
 * zeros) and the closed-loop polynomial T (1..PAM_RST_CAPACITY coefficients
 * each): solves A_R F + B G = T (eq. 17) and sets H for unit static gain,
 * H = G(1) with the integrator (eq. 15), T(1) / B(1) without
 * (RstLaw::from_design); with a demand filter H_o, A_R F + B G = T H_o and
 * H = k H_o (RstLaw::with_demand_filter): the reference response stays
 * B k / T, the measurement noise is low-passed. If deg T is below
 * deg A_R + deg F, the remaining closed-loop poles sit at z = 0.
 * Returns as pam_rst_init_law; PAM_ERR_INVALID_ARG also for an unknown
 * order, np out of range, a cut-off NaN/infinite/< 0; PAM_ERR_CONFIG when
 * pam-core refuses the design: A_R and B not coprime (a common root, to
 * working precision), B(1) = 0 without the integrator, a system beyond the
 * solver's 16 unknowns or the capacity (seed 002's plant: np above 5), a
 * cut-off at or above Nyquist.
 */
int32_t pam_rst_init_design(PamRst *out, const float *a, size_t a_len, const float *b,
                            size_t b_len, const float *t, size_t t_len,
                            const PamRstOptions *options);

/*
 * One sample: reference r and measurement y (the plant's output unit) in,
 * the limited command out. The controller keeps the applied (limited)
 * command in its memory: no wind-up at the limits.
 * Returns PAM_OK; PAM_FAULT_NONFINITE_MEASUREMENT / _SETPOINT (> 0) for a
 * NaN/infinite y / r, latched until pam_rst_reset, while *command is the
 * safe command; or a negative code (nothing written, nothing advanced). A
 * finite sample whose command would overflow keeps the last command.
 */
int32_t pam_rst_step(PamRst *c, float r, float y, float *command);

/* Bumpless start at the command u (limited): with the integrator and r = y
 * the next command is u. PAM_ERR_INVALID_ARG for NaN/infinite u. A latched
 * fault stays. */
int32_t pam_rst_preset(PamRst *c, float u);

/* Clears the histories (at rest at u = 0) and any latched fault. */
int32_t pam_rst_reset(PamRst *c);

/* The latched fault: PAM_OK, a PAM_FAULT_* code, or a negative error code. */
int32_t pam_rst_fault(const PamRst *c);

/* The law into *out; PAM_OK or a negative code (nothing written). */
int32_t pam_rst_law(const PamRst *c, PamRstLaw *out);

/* sizeof / _Alignof PamRst as the library sees them. */
size_t pam_rst_size(void);
size_t pam_rst_align(void);

/* ------------------------------------------------------------------ */
/* On-line ARX identification: A(q^-1) y = B(q^-1) u + d (seed 002     */
/* eq. 11), theta = [a1..a_na, b0..b_{nb-1}, d], by recursive least     */
/* squares in Bierman's UD form (no sqrt, no heap).                     */

#define PAM_RLS_SIZE 2048
#define PAM_RLS_ALIGN 8
/* na + nb + offset at most; max(na, delay + nb - 1) at most. */
#define PAM_RLS_MAX_PARAMS 12
#define PAM_RLS_MAX_HISTORY 16

/* PamRlsReport.outcome, PamAdaptiveReport.rls_outcome. */
#define PAM_RLS_FILLING 0  /* the regressor is filling; nothing moved */
#define PAM_RLS_UPDATED 1  /* the estimate was updated */
#define PAM_RLS_FROZEN 2   /* a zero regressor; nothing changed */
#define PAM_RLS_REJECTED 3 /* non-finite, or an update that would not stay
                            * finite and positive definite; nothing changed */

typedef struct PamRls {
    PAM_ALIGNAS(PAM_RLS_ALIGN) unsigned char opaque[PAM_RLS_SIZE];
} PamRls;

/* The ARX structure and the estimator. 24 bytes. */
typedef struct PamRlsOptions {
    int32_t na;       /* output lags, >= 0 */
    int32_t nb;       /* input coefficients, >= 1 */
    int32_t delay;    /* samples from u to b0's term, >= 0 */
    int32_t offset;   /* 1: estimate d; 0: no offset */
    float forgetting; /* constant 0 < lambda <= 1, or 0: seed 002's variable
                       * factor (0.95 after an a-priori error above 0.01, else
                       * 0.99999, smoothed by 0.95) */
    float p0;         /* initial covariance P(0) = p0 I, finite, > 0 */
} PamRlsOptions;

/* What the last update did. 20 bytes. */
typedef struct PamRlsReport {
    int32_t outcome;  /* PAM_RLS_* */
    int32_t n_params; /* na + nb + offset */
    float error;      /* a-priori prediction error y - phi^T theta; NaN if none */
    float lambda;     /* forgetting factor of the last update */
    float trace;      /* trace P */
} PamRlsReport;

/* Seed 002's options into *out: na = nb = 3, delay 3, offset 1, forgetting
 * 0 (variable), p0 1e6. PAM_OK or PAM_ERR_BAD_POINTER. */
int32_t pam_rls_options_default(PamRlsOptions *out);

/*
 * The estimator of *options starting at theta0 (theta0_len = na + nb +
 * offset entries) into *out; the previous contents do not matter.
 * Returns PAM_OK; PAM_ERR_BAD_POINTER (out, options or theta0
 * NULL/misaligned); PAM_ERR_INVALID_ARG (a negative order, nb = 0, an
 * offset flag other than 0/1, too many parameters or too long a history,
 * theta0_len not na + nb + offset, a NaN/infinite theta0 entry, p0 or
 * forgetting out of range). On failure *out is marked not initialised.
 */
int32_t pam_rls_init(PamRls *out, const PamRlsOptions *options, const float *theta0,
                     size_t theta0_len);

/*
 * One sample: the output y(k) and the input u(k) computed from it (u(k)
 * enters the regressor delay samples later). PAM_OK for a finite sample
 * (pam_rls_report says what happened); PAM_FAULT_NONFINITE_MEASUREMENT for
 * a NaN/infinite u or y: the estimate stays, the history restarts (not
 * latched); a negative code for a bad handle (nothing changed).
 */
int32_t pam_rls_update(PamRls *r, float u, float y);

/* Back to theta0 and P(0), the history emptied. */
int32_t pam_rls_reset(PamRls *r);

/* The estimate into theta[0 .. na + nb + offset - 1]; len is the room there
 * (PAM_ERR_INVALID_ARG if too small; nothing written on failure). */
int32_t pam_rls_theta(const PamRls *r, float *theta, size_t len);

/* What the last update did into *out. */
int32_t pam_rls_report(const PamRls *r, PamRlsReport *out);

size_t pam_rls_size(void);
size_t pam_rls_align(void);

/* ------------------------------------------------------------------ */
/* Seed 002's adaptive pole-placement loop: per 25 ms sample the RST    */
/* law with the integrator, an RLS update of the ARX model (eq. 11, na  */
/* = nb = 3, delay 3) and the redesign (1 - z^-1) A F + B G = Td (eq.    */
/* 16-17) behind pam-core's safeguards; Table 3's model to start.       */

#define PAM_ADAPTIVE_SIZE 4096
#define PAM_ADAPTIVE_ALIGN 8
/* The model [a1, a2, a3, b0, b1, b2, d]. */
#define PAM_ADAPTIVE_PARAMS 7

/* PamAdaptiveOptions.regressors: what the estimator is fed. */
#define PAM_REGRESSORS_HIGH_PASS 0 /* y, u through (1 - z^-1) / (1 - 0.9 z^-1);
                                    * pam-core's default */
#define PAM_REGRESSORS_LEVELS 1    /* y, u themselves: seed 002 as printed */

/* PamAdaptiveReport.redesign: what the last sample's redesign did. */
#define PAM_REDESIGN_DONE 0                 /* a new law */
#define PAM_REDESIGN_PROJECTED 1            /* a new law, B(1) projected into bounds */
#define PAM_REDESIGN_KEPT_NO_UPDATE 2       /* the estimate did not move */
#define PAM_REDESIGN_KEPT_POOR_EXCITATION 3 /* estimator frozen */
#define PAM_REDESIGN_KEPT_BAD_INPUT 4       /* (never here: a bad input latches a fault) */
#define PAM_REDESIGN_KEPT_GAIN_SIGN 5       /* refused: B(1) zero or wrong sign */
#define PAM_REDESIGN_KEPT_POLE_MODULUS 6    /* refused: a root of A too large */
#define PAM_REDESIGN_KEPT_DESIGN 7          /* refused: the design failed */
#define PAM_REDESIGN_KEPT_ILL_CONDITIONED 8 /* refused: an ill-conditioned law */

typedef struct PamAdaptive {
    PAM_ALIGNAS(PAM_ADAPTIVE_ALIGN) unsigned char opaque[PAM_ADAPTIVE_SIZE];
} PamAdaptive;

/* How pam_adaptive_init builds the loop. 16 bytes. */
typedef struct PamAdaptiveOptions {
    int32_t order;      /* PAM_DESIGN_*; seed 002's is PAM_DESIGN_HIGH */
    int32_t np;         /* with PAM_DESIGN_HIGH: 0..5 fit the capacity (seed 002: 2) */
    int32_t regressors; /* PAM_REGRESSORS_* */
    float safe_command; /* the duty cycle while a fault is latched, 0..1 */
} PamAdaptiveOptions;

/* What the last sample did, and counts since init or reset (saturating).
 * 36 bytes. */
typedef struct PamAdaptiveReport {
    uint32_t steps, redesigns, projections, frozen, refused;
    int32_t redesign;    /* PAM_REDESIGN_* */
    int32_t rls_outcome; /* PAM_RLS_* (FILLING when the estimator did not run) */
    float excitation;    /* RMS input increment the excitation check saw */
    float lambda;        /* the RLS forgetting factor now */
} PamAdaptiveReport;

/* AdaptiveConfig::seed002()'s options into *out: PAM_DESIGN_HIGH, np 2,
 * PAM_REGRESSORS_HIGH_PASS, safe_command 0. PAM_OK or PAM_ERR_BAD_POINTER. */
int32_t pam_adaptive_options_default(PamAdaptiveOptions *out);

/*
 * Seed 002's loop (25 ms; the position sensor's volts in, the duty cycle
 * 0..1 out) with the options' design, regressors and safe command, into
 * *out. Returns PAM_OK; PAM_ERR_BAD_POINTER; PAM_ERR_INVALID_ARG (an unknown
 * flag, np out of range, a safe command NaN or outside 0..1);
 * PAM_ERR_CONFIG (pam-core refuses: e.g. np above 5, whose R = (1 - z^-1) F
 * outgrows the 12 coefficients).
 * On failure *out is marked not initialised.
 */
int32_t pam_adaptive_init(PamAdaptive *out, const PamAdaptiveOptions *options);

/*
 * One sample, seed 002's steps 1-4: r and y (V) in, the duty cycle out; the
 * model update and the redesign (the new law acts from the next sample)
 * run inside. PAM_OK; PAM_FAULT_NONFINITE_MEASUREMENT / _SETPOINT (> 0) for
 * a NaN/infinite y / r, latched until pam_adaptive_reset, while *command is
 * the safe command and the estimate and law stay; or a negative code
 * (nothing written, nothing advanced).
 */
int32_t pam_adaptive_step(PamAdaptive *a, float r, float y, float *command);

/* Bumpless start at the duty u (limited): with r = y the next command is u. */
int32_t pam_adaptive_preset(PamAdaptive *a, float u);

/* Back to Table 3's model and law, at rest at duty 0, counts and fault cleared. */
int32_t pam_adaptive_reset(PamAdaptive *a);

/* The latched fault: PAM_OK, a PAM_FAULT_* code, or a negative error code. */
int32_t pam_adaptive_fault(const PamAdaptive *a);

/* What the last sample did into *out. */
int32_t pam_adaptive_report(const PamAdaptive *a, PamAdaptiveReport *out);

/* The current RLS estimate [a1, a2, a3, b0, b1, b2, d] (with the high-pass
 * regressors d belongs to the filtered equation: about 0). */
int32_t pam_adaptive_model(const PamAdaptive *a, float theta[PAM_ADAPTIVE_PARAMS]);

/* The law in use into *out (Table 3's after init and reset). */
int32_t pam_adaptive_law(const PamAdaptive *a, PamRstLaw *out);

size_t pam_adaptive_size(void);
size_t pam_adaptive_align(void);

#ifdef __cplusplus
}
#endif

#endif /* PAM_FIRMWARE_H */

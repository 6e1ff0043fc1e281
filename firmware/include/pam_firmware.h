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
 *   pam_arm7_plant_*  a test plant: pam-core's seed 003 arm and RK4 step.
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
 * command (both valves 5 V), latched by a NaN/infinite input or command
 * until pam_cascade_reset; or a negative code, in which case nothing is
 * written and the loop does not advance.
 */
int32_t pam_cascade_step(PamCascade *c, float setpoint_rad, float angle_rad,
                         float pressure_up_pa, float pressure_down_pa,
                         float *valve_up_v, float *valve_down_v);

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
 * command (both valves 5 V), latched by a NaN/infinite input or command
 * until pam_hybrid_reset; or a negative code, in which case nothing is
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

/* How pam_arm7_init_options builds the loop. 16 bytes. */
typedef struct PamArm7Options {
    /* Sample time (s), finite and > 0; seed 003's 0.0005. With flatness or
     * the observer at most about 5.3 ms (their 30 Hz velocity filters). */
    float ts_s;
    int32_t feedforward; /* PAM_FEEDFORWARD_* */
    int32_t pressure;    /* PAM_PRESSURE_* */
    /* The disturbance observer's bandwidth K_O on every joint (1/s), finite
     * and >= 0; 0: no observer (no disturbance torques, no tool force). */
    float observer_gain_per_s;
} PamArm7Options;

/*
 * Seed 003's loop into *out: ts_s 0.0005, PAM_FEEDFORWARD_FULL,
 * PAM_PRESSURE_FLATNESS, observer_gain_per_s 20 (SEED003_OBSERVER_GAIN).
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
 * feed-forward or pressure flag, an observer gain NaN, infinite or < 0, or
 * a pose as for pam_arm7_init; PAM_ERR_CONFIG (e.g. a sample time too long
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
 * {ts_s, feedforward, PAM_PRESSURE_PI, 0}. The previous contents of *out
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
 * pressure, 3 bar; every motor at 0 N*m), latched by a NaN/infinite target,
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

#define PAM_ARM7_PLANT_SIZE 6144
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

#ifdef __cplusplus
}
#endif

#endif /* PAM_FIRMWARE_H */

/*
 * pam_firmware.h: C ABI of the pam-firmware static library
 * (firmware/src/lib.rs): the seed 000 cascade position loop of pam-core,
 * in single precision, no heap, no globals, never panics.
 *
 * Units are SI: rad, Pa (gauge), s; valve commands in V (0..10, 5 = closed).
 *
 * Return codes: 0 is success, negative codes are caller errors (nothing
 * was done), positive codes mean the loop is holding its safe command.
 *
 * Keep in sync with firmware/src/lib.rs; harness/harness.c checks the size
 * and alignment of PamCascade against the library at run time.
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
/* The PamCascade was never initialised, or its last pam_cascade_init failed. */
#define PAM_ERR_NOT_INITIALIZED (-2)
/* The sample time is NaN, infinite, zero or negative. */
#define PAM_ERR_INVALID_TS (-3)
/* pam-core rejected the loop configuration for another reason. */
#define PAM_ERR_CONFIG (-4)
/* Holding the safe command: a measurement was NaN or infinite. */
#define PAM_FAULT_NONFINITE_MEASUREMENT 1
/* Holding the safe command: the set-point was NaN or infinite. */
#define PAM_FAULT_NONFINITE_SETPOINT 2
/* Holding the safe command: the controller computed a non-finite command. */
#define PAM_FAULT_NONFINITE_COMMAND 3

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

#ifdef __cplusplus
}
#endif

#endif /* PAM_FIRMWARE_H */

/*
 * amb.h: the C ABI of the amb-embedded run time (offset-free MPC of a
 * magnetic bearing axis), for the paper's shape: 2 states, 1 disturbance,
 * 1 input, 1 output, horizon N = 12 (amb_paper_*); and for that rig with
 * one harmonic pair besides (3 disturbance states: a 1x force or runout
 * that follows a measured frequency, amb_harmonic_*). No heap: the caller
 * owns the storage.
 *
 * Build the static library:
 *   cargo build --manifest-path amb-capi/Cargo.toml --release
 *   -> amb-capi/target/release/libamb_capi.a
 * Export a design:
 *   amb-rig export --format bin --out design.bin
 * Link:
 *   cc main.c -I amb-capi/include amb-capi/target/release/libamb_capi.a -lm
 *
 * Kept by hand; amb-rig's test c_abi.rs checks it against the Rust
 * signatures and AMB_PAPER_BYTES, AMB_HARMONIC_BYTES against the library.
 */
#ifndef AMB_H
#define AMB_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bytes of the controller storage (design and state), 8-byte aligned. */
#define AMB_PAPER_BYTES 10240

typedef union {
    unsigned char bytes[AMB_PAPER_BYTES];
    double align_;
} amb_paper_t;

/* What happened in one period. */
typedef struct {
    int32_t estimator;           /* 0 corrected, 1 input rejected, 2 non-finite y, 3 y out of range */
    int32_t target;              /* 0 exact, 1 least squares, 2 saturated, 3 rejected */
    int32_t solve;               /* 0 unconstrained, 1 optimal, 2 iteration limit, 3 failed */
    uint32_t iterations;         /* active-set iterations */
    int32_t fallback_used;       /* 1: the clipped LQ law gave the input */
    int32_t held_previous_input; /* 1: the previous input was held */
} amb_status_t;

/* sizeof the storage the library uses (<= AMB_PAPER_BYTES). */
size_t amb_paper_size(void);

/* Reads a design (amb-rig export --format bin) and starts at rest.
 * 0 ok; -1 null pointer; -2 not a design of this shape; -3 non-finite design. */
int32_t amb_paper_init(amb_paper_t *storage, const uint8_t *design, size_t len);

/* One period: reference r and measurement y [m] in, current u [A] out.
 * status may be NULL. 0 ok; -1 not initialised or u NULL. */
int32_t amb_paper_step(amb_paper_t *storage, double r, double y, double *u, amb_status_t *status);

/* Restarts the estimator at position q [m], velocity v [m/s], force d [N].
 * 0 ok; -1 not initialised; -2 non-finite value. */
int32_t amb_paper_reset(amb_paper_t *storage, double q, double v, double d);

/* The estimate after the last period: q [m], v [m/s], d [N] into out[0..3]. */
int32_t amb_paper_estimate(amb_paper_t *storage, double *out);

/* The paper's rig with one harmonic pair (amb-rig export of a configuration
 * with one [controller.harmonic] harmonic: nd = 3). */
#define AMB_HARMONIC_BYTES 16384

typedef union {
    unsigned char bytes[AMB_HARMONIC_BYTES];
    double align_;
} amb_harmonic_t;

/* sizeof the storage the library uses (<= AMB_HARMONIC_BYTES). */
size_t amb_harmonic_size(void);

/* As amb_paper_init, for a design with nd = 3. */
int32_t amb_harmonic_init(amb_harmonic_t *storage, const uint8_t *design, size_t len);

/* As amb_paper_step. */
int32_t amb_harmonic_step(amb_harmonic_t *storage, double r, double y, double *u, amb_status_t *status);

/* The harmonic states turn at the measured frequency f [Hz] from the next
 * period on (call it before each step with the spin frequency).
 * 0 ok; -1 not initialised; -2 f not finite and > 0, or at/beyond Nyquist. */
int32_t amb_harmonic_follow(amb_harmonic_t *storage, double f_hz);

/* Restarts the estimator at q [m], v [m/s] and the disturbance states
 * d[0..3] (constant force, the pair's cosine and sine [N]).
 * 0 ok; -1 not initialised or d NULL; -2 non-finite value. */
int32_t amb_harmonic_reset(amb_harmonic_t *storage, double q, double v, const double *d);

/* The estimate after the last period: q, v and d[0..3] into out[0..5]. */
int32_t amb_harmonic_estimate(amb_harmonic_t *storage, double *out);

#ifdef __cplusplus
}
#endif

#endif /* AMB_H */

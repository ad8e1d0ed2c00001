/* Replays a measurement file through the C ABI's harmonic shape:
 * design.bin (nd = 3), ryf.bin (triples of doubles r, y, f per period) in;
 * u.bin (one double per period) out. Each period tells the controller the
 * measured frequency f [Hz] (amb_harmonic_follow), then steps it. Used by
 * amb-rig's test c_abi.rs. */
#include <stdio.h>
#include <stdlib.h>
#include "amb.h"

static unsigned char *slurp(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *buf = malloc((size_t)n);
    if (!buf || fread(buf, 1, (size_t)n, f) != (size_t)n) { fclose(f); return NULL; }
    fclose(f);
    *len = (size_t)n;
    return buf;
}

int main(int argc, char **argv) {
    if (argc != 4) { fprintf(stderr, "usage: replay_harmonic design.bin ryf.bin u.bin\n"); return 2; }
    size_t dlen, len;
    unsigned char *design = slurp(argv[1], &dlen);
    double *ryf = (double *)slurp(argv[2], &len);
    if (!design || !ryf) { fprintf(stderr, "cannot read inputs\n"); return 1; }
    if (amb_harmonic_size() > AMB_HARMONIC_BYTES) { fprintf(stderr, "storage too small\n"); return 1; }
    static amb_harmonic_t ctl;
    int32_t rc = amb_harmonic_init(&ctl, design, dlen);
    if (rc != 0) { fprintf(stderr, "init failed: %d\n", rc); return 1; }
    size_t periods = len / (3 * sizeof(double));
    FILE *out = fopen(argv[3], "wb");
    long refused = 0;
    for (size_t k = 0; k < periods; k++) {
        double u;
        refused += amb_harmonic_follow(&ctl, ryf[3 * k + 2]) != 0;
        if (amb_harmonic_step(&ctl, ryf[3 * k], ryf[3 * k + 1], &u, NULL) != 0) return 1;
        fwrite(&u, sizeof u, 1, out);
    }
    fclose(out);
    double est[5];
    amb_harmonic_estimate(&ctl, est);
    printf("%zu periods, %ld frequencies refused; last estimate d = [%g %g %g] N\n",
           periods, refused, est[2], est[3], est[4]);
    return 0;
}

/* Replays a measurement file through the C ABI: design.bin, y.bin (pairs
 * of doubles r, y per period) in; u.bin (one double per period) and the
 * status counts out. Used by amb-rig's test c_abi.rs; also a template for
 * a firmware's control interrupt. */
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
    if (argc != 4) { fprintf(stderr, "usage: replay design.bin ry.bin u.bin\n"); return 2; }
    size_t dlen, ylen;
    unsigned char *design = slurp(argv[1], &dlen);
    double *ry = (double *)slurp(argv[2], &ylen);
    if (!design || !ry) { fprintf(stderr, "cannot read inputs\n"); return 1; }
    if (amb_paper_size() > AMB_PAPER_BYTES) { fprintf(stderr, "storage too small\n"); return 1; }
    static amb_paper_t ctl;
    int32_t rc = amb_paper_init(&ctl, design, dlen);
    if (rc != 0) { fprintf(stderr, "init failed: %d\n", rc); return 1; }
    size_t periods = ylen / (2 * sizeof(double));
    FILE *out = fopen(argv[3], "wb");
    long counts[4] = {0, 0, 0, 0};
    for (size_t k = 0; k < periods; k++) {
        double u;
        amb_status_t st;
        if (amb_paper_step(&ctl, ry[2 * k], ry[2 * k + 1], &u, &st) != 0) return 1;
        fwrite(&u, sizeof u, 1, out);
        counts[st.solve]++;
    }
    fclose(out);
    printf("%zu periods: %ld unconstrained, %ld optimal, %ld iteration limit, %ld failed\n",
           periods, counts[0], counts[1], counts[2], counts[3]);
    return 0;
}

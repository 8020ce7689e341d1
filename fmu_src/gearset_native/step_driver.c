/*
 * A minimal host of the native library, for tests: the same source runs on linux (dlopen) and
 * on Windows (LoadLibrary), so two builds can be compared on identical inputs.
 *
 * usage: step_driver LIBRARY REALS INTS TRAJECTORY T0 H N
 *   REALS, INTS: the float64 and int64 arenas as raw little-endian files (numpy tofile);
 *   steps N times from T0 by H (t += H after each step), appending the float arena after every
 *   step to TRAJECTORY (N x n_reals doubles); prints "status k s" for a step whose status s is
 *   not 0, then "steps N failed F" (F: gearset_runtime_failed()). Exit code 0 unless it could
 *   not run.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#if defined(_WIN32)
#include <windows.h>
#define OPEN_LIBRARY(path) ((void *)LoadLibraryA(path))
#define SYMBOL(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#else
#include <dlfcn.h>
#define OPEN_LIBRARY(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define SYMBOL(lib, name) dlsym(lib, name)
#endif

typedef int64_t (*dostep_fn)(double *, int64_t, int64_t *, int64_t, double, double);
typedef int (*failed_fn)(void);

static void *read_file(const char *path, long *size) {
    FILE *f = fopen(path, "rb");
    if (f == NULL) return NULL;
    fseek(f, 0, SEEK_END);
    *size = ftell(f);
    fseek(f, 0, SEEK_SET);
    void *data = malloc(*size > 0 ? (size_t)*size : 1);
    if (data != NULL && fread(data, 1, (size_t)*size, f) != (size_t)*size) {
        free(data);
        data = NULL;
    }
    fclose(f);
    return data;
}

int main(int argc, char **argv) {
    if (argc != 8) {
        fprintf(stderr, "usage: %s LIBRARY REALS INTS TRAJECTORY T0 H N\n", argv[0]);
        return 2;
    }
    void *lib = OPEN_LIBRARY(argv[1]);
    if (lib == NULL) {
        fprintf(stderr, "cannot load %s\n", argv[1]);
        return 3;
    }
    dostep_fn dostep = (dostep_fn)SYMBOL(lib, "gearset_dostep");
    failed_fn failed = (failed_fn)SYMBOL(lib, "gearset_runtime_failed");
    if (dostep == NULL || failed == NULL) {
        fprintf(stderr, "%s lacks gearset_dostep or gearset_runtime_failed\n", argv[1]);
        return 3;
    }
    long real_bytes = 0, int_bytes = 0;
    double *reals = read_file(argv[2], &real_bytes);
    int64_t *ints = read_file(argv[3], &int_bytes);
    FILE *out = fopen(argv[4], "wb");
    if (reals == NULL || ints == NULL || out == NULL) {
        fprintf(stderr, "cannot read the arenas or write the trajectory\n");
        return 4;
    }
    int64_t n_reals = real_bytes / 8, n_ints = int_bytes / 8;
    double t = strtod(argv[5], NULL), h = strtod(argv[6], NULL);
    long n = strtol(argv[7], NULL, 10);
    for (long k = 0; k < n; k++) {
        int64_t status = dostep(reals, n_reals, ints, n_ints, t, h);
        if (status != 0) printf("status %ld %lld\n", k, (long long)status);
        if (fwrite(reals, 8, (size_t)n_reals, out) != (size_t)n_reals) return 4;
        t += h;
    }
    fclose(out);
    printf("steps %ld failed %d\n", n, failed());
    return 0;
}

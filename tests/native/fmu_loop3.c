/* fmu_loop.c for FMI 3.0: instantiate / initialise / step / roll back one step
 * every 50 / serialise / free a native FMI 3.0 FMU, several instances at once,
 * inputs driven by a signal chosen from their names. For valgrind; prints
 * "libpython mapped: no|yes" last.
 *     fmu_loop3 <extracted FMU folder> <instances> <steps> */
#define _DEFAULT_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

static void logger(fmi3InstanceEnvironment e, fmi3Status s, fmi3String c, fmi3String m) {
    (void)e; (void)c;
    if (s >= fmi3Error) fprintf(stderr, "%d %s\n", (int)s, m);
}

static int field(const char *tag, const char *end, const char *key, char *out, size_t size) {
    char k[64];
    const char *at, *q;
    snprintf(k, sizeof k, " %s=\"", key);
    at = strstr(tag, k);
    if (!at || at > end) return 0;
    at += strlen(k); q = strchr(at, '"');
    snprintf(out, size, "%.*s", (int)(q - at), at);
    return 1;
}

#define LOAD(name) name##TYPE *name = (name##TYPE *)dlsym(lib, #name); if (!name) return 2;

int main(int argc, char **argv) {
    char path[4096], res[4300], token[128], model[128], value[256], name[256], *xml, *p;
    fmi3ValueReference in[256], out[256];
    unsigned int n_in = 0, n_out = 0;
    int kind[256], instances, steps, i, k, failed = 0;
    double h = 1e-3, u[256], y[256], sum = 0.0;
    long size;
    FILE *f;
    void *lib;
    fmi3Instance comp[16];
    if (argc != 4) return 2;
    instances = atoi(argv[2]); steps = atoi(argv[3]);
    if (instances > 16) instances = 16;
    snprintf(path, sizeof path, "%s/modelDescription.xml", argv[1]);
    if (!(f = fopen(path, "rb"))) return 2;
    fseek(f, 0, SEEK_END); size = ftell(f); fseek(f, 0, SEEK_SET);
    xml = (char *)malloc((size_t)size + 1);
    if (fread(xml, 1, (size_t)size, f) != (size_t)size) return 2;
    xml[size] = 0; fclose(f);
    field(xml, xml + size, "instantiationToken", token, sizeof token);
    field(xml, xml + size, "modelIdentifier", model, sizeof model);
    for (p = strstr(xml, "<Float64 "); p; p = strstr(p + 1, "<Float64 ")) {
        const char *end = strchr(p, '>');
        field(p, end, "valueReference", value, sizeof value);
        {
            fmi3ValueReference vr = (fmi3ValueReference)strtoul(value, NULL, 10);
            field(p, end, "name", name, sizeof name);
            field(p, end, "causality", value, sizeof value);
            if (strcmp(value, "input") == 0) {
                kind[n_in] = strstr(name, "position") ? 1 : strstr(name, "force") ? 2 : 0;
                in[n_in++] = vr;
            } else if (strcmp(value, "output") == 0) {
                out[n_out++] = vr;
            }
        }
    }
    snprintf(path, sizeof path, "%s/binaries/x86_64-linux/%s.so", argv[1], model);
    if (!(lib = dlopen(path, RTLD_NOW | RTLD_LOCAL))) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    {
        LOAD(fmi3InstantiateCoSimulation) LOAD(fmi3EnterInitializationMode)
        LOAD(fmi3ExitInitializationMode) LOAD(fmi3SetFloat64) LOAD(fmi3GetFloat64)
        LOAD(fmi3DoStep) LOAD(fmi3GetFMUState) LOAD(fmi3SetFMUState) LOAD(fmi3FreeFMUState)
        LOAD(fmi3SerializedFMUStateSize) LOAD(fmi3SerializeFMUState)
        LOAD(fmi3DeserializeFMUState) LOAD(fmi3Terminate) LOAD(fmi3FreeInstance)
        snprintf(res, sizeof res, "%s/resources/", realpath(argv[1], path));
        for (i = 0; i < instances; i++) {
            snprintf(name, sizeof name, "i%d", i);
            comp[i] = fmi3InstantiateCoSimulation(name, token, res, fmi3False, fmi3False, fmi3False,
                                                  fmi3False, NULL, 0, NULL, logger, NULL);
            if (!comp[i] || fmi3EnterInitializationMode(comp[i], fmi3False, 0, 0, fmi3False, 0))
                return 1;
        }
        for (k = 0; k <= steps && !failed; k++) {
            double t = k * h;
            for (i = 0; i < instances; i++) {
                unsigned int j;
                fmi3Boolean ev, term, early;
                fmi3Float64 last;
                for (j = 0; j < n_in; j++)
                    u[j] = kind[j] == 1 ? -1.0 + 40.0 * (t + h) - 1.3 * j
                         : kind[j] == 2 ? 1e5 : 0.05 * sin(30.0 * (t + h) + j + i);
                if (fmi3SetFloat64(comp[i], in, n_in, u, n_in)) { failed = 1; break; }
                if (k == 0) {
                    if (fmi3ExitInitializationMode(comp[i])) { failed = 1; break; }
                    continue;
                }
                if (k % 50 == 0) {        /* a rollback through a serialised state */
                    fmi3FMUState s = NULL, r = NULL;
                    size_t n = 0;
                    fmi3Byte *bytes;
                    if (fmi3GetFMUState(comp[i], &s) || fmi3SerializedFMUStateSize(comp[i], s, &n))
                        { failed = 1; break; }
                    bytes = (fmi3Byte *)malloc(n);
                    if (fmi3SerializeFMUState(comp[i], s, bytes, n)
                        || fmi3DoStep(comp[i], t - h, h, fmi3False, &ev, &term, &early, &last)
                        || fmi3DeserializeFMUState(comp[i], bytes, n, &r)
                        || fmi3SetFMUState(comp[i], r) || fmi3FreeFMUState(comp[i], &s)
                        || fmi3FreeFMUState(comp[i], &r)) { free(bytes); failed = 1; break; }
                    free(bytes);
                }
                if (fmi3DoStep(comp[i], t - h, h, fmi3False, &ev, &term, &early, &last)) { failed = 1; break; }
                if (fmi3GetFloat64(comp[i], out, n_out, y, n_out)) { failed = 1; break; }
                for (j = 0; j < n_out; j++) sum += y[j];
            }
        }
        for (i = 0; i < instances; i++) { fmi3Terminate(comp[i]); fmi3FreeInstance(comp[i]); }
        printf("steps %d, instances %d, checksum %.17g, %s\n", steps, instances, sum,
               failed ? "FAILED" : "ok");
    }
    {
        char line[4096];
        int found = 0;
        FILE *maps = fopen("/proc/self/maps", "r");
        while (maps && fgets(line, sizeof line, maps)) if (strstr(line, "libpython")) found = 1;
        if (maps) fclose(maps);
        printf("libpython mapped: %s\n", found ? "yes" : "no");
    }
    dlclose(lib);
    free(xml);
    return failed;
}

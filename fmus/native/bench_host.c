/* The step cost of a native FMI 2.0 FMU in a C host: per step one fmi2SetReal of
 * every Real input, one fmi2DoStep, one fmi2GetReal of every Real output (inputs
 * named *position move at 20 m/s, *force hold 1e5 N, the others a 1 mm sine),
 * CPU time of the loop divided by the steps, printed in microseconds.
 *     bench_host <extracted FMU folder> <steps> <step [s]> */
#define _DEFAULT_SOURCE             /* realpath, clock_gettime */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment e, fmi2String n, fmi2Status s, fmi2String c,
                   fmi2String m, ...) {
    (void)e; (void)c;
    if (s >= fmi2Error) fprintf(stderr, "[%s] %s\n", n, m);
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

int main(int argc, char **argv) {
    char path[4096], uri[4300], guid[128], model[128], value[256], name[256], *xml, *p;
    unsigned int in[512], out[512], n_in = 0, n_out = 0;
    int kind[512], steps, k;
    double h, u[512], y[512], sum = 0.0;
    long size;
    FILE *f;
    void *lib;
    struct timespec t0, t1;
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c;
    if (argc != 4) return 2;
    steps = atoi(argv[2]); h = atof(argv[3]);
    snprintf(path, sizeof path, "%s/modelDescription.xml", argv[1]);
    if (!(f = fopen(path, "rb"))) return 2;
    fseek(f, 0, SEEK_END); size = ftell(f); fseek(f, 0, SEEK_SET);
    xml = (char *)malloc((size_t)size + 1);
    if (fread(xml, 1, (size_t)size, f) != (size_t)size) return 2;
    xml[size] = 0; fclose(f);
    field(xml, xml + size, "guid", guid, sizeof guid);
    field(xml, xml + size, "modelIdentifier", model, sizeof model);
    for (p = strstr(xml, "<ScalarVariable "); p; p = strstr(p + 1, "<ScalarVariable ")) {
        const char *end = strchr(p, '>'), *body = strstr(p, "</ScalarVariable>");
        unsigned int vr;
        if (!strstr(p, "<Real") || strstr(p, "<Real") > body) continue;
        field(p, end, "valueReference", value, sizeof value);
        vr = (unsigned int)strtoul(value, NULL, 10);
        field(p, end, "name", name, sizeof name);
        field(p, end, "causality", value, sizeof value);
        if (strcmp(value, "input") == 0 && n_in < 512) {
            kind[n_in] = strstr(name, "position") ? 1 : strstr(name, "force") ? 2 : 0;
            in[n_in++] = vr;
        } else if (strcmp(value, "output") == 0 && n_out < 512) {
            out[n_out++] = vr;
        }
    }
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", argv[1], model);
    if (!(lib = dlopen(path, RTLD_NOW | RTLD_LOCAL))) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    {
        fmi2InstantiateTYPE *inst = (fmi2InstantiateTYPE *)dlsym(lib, "fmi2Instantiate");
        fmi2SetupExperimentTYPE *setup = (fmi2SetupExperimentTYPE *)dlsym(lib, "fmi2SetupExperiment");
        fmi2EnterInitializationModeTYPE *enter = (fmi2EnterInitializationModeTYPE *)dlsym(lib, "fmi2EnterInitializationMode");
        fmi2ExitInitializationModeTYPE *leave = (fmi2ExitInitializationModeTYPE *)dlsym(lib, "fmi2ExitInitializationMode");
        fmi2SetRealTYPE *set = (fmi2SetRealTYPE *)dlsym(lib, "fmi2SetReal");
        fmi2GetRealTYPE *get = (fmi2GetRealTYPE *)dlsym(lib, "fmi2GetReal");
        fmi2DoStepTYPE *step = (fmi2DoStepTYPE *)dlsym(lib, "fmi2DoStep");
        fmi2FreeInstanceTYPE *release = (fmi2FreeInstanceTYPE *)dlsym(lib, "fmi2FreeInstance");
        double *signal = (double *)malloc(sizeof(double) * (size_t)(steps + 1) * (n_in ? n_in : 1));
        unsigned int j;
        for (k = 0; k <= steps; k++)          /* the inputs, computed before the clock runs */
            for (j = 0; j < n_in; j++)
                signal[(size_t)k * n_in + j] = kind[j] == 1 ? -5.0 + 20.0 * k * h - 1.3 * j
                                             : kind[j] == 2 ? 1e5 : 1e-3 * sin(30.0 * k * h + j);
        snprintf(uri, sizeof uri, "file://%s/resources/", realpath(argv[1], path));
        c = inst("bench", fmi2CoSimulation, guid, uri, &cb, fmi2False, fmi2False);
        if (!c || setup(c, fmi2False, 0, 0, fmi2False, 0) || enter(c)) return 1;
        if (set(c, in, n_in, signal) || leave(c)) return 1;
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t0);
        for (k = 1; k <= steps; k++) {
            if (set(c, in, n_in, signal + (size_t)k * n_in)) return 1;
            if (step(c, (k - 1) * h, h, fmi2True)) return 1;
            if (get(c, out, n_out, y)) return 1;
            sum += y[0];
        }
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t1);
        release(c);
        free(signal);
        (void)u;
    }
    printf("%.4f us/step (checksum %.6g)\n",
           ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / 1e3 / steps, sum);
    dlclose(lib);
    free(xml);
    return 0;
}

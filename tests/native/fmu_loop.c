/* Instantiate / initialise / step / free a native FMI 2.0 FMU from C, several
 * instances at once, with every input driven by a signal chosen from its name
 * (positions move at 40 m/s from -1 m, forces 1e5 N, everything else a 5 cm sine, so that
 * wheels of a unilateral vehicle lift off). For valgrind and for the check that
 * no libpython is mapped: prints "libpython mapped: no|yes" last.
 *     fmu_loop <extracted FMU folder> <instances> <steps> */
#define _DEFAULT_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment e, fmi2String n, fmi2Status s, fmi2String c,
                   fmi2String m, ...) {
    (void)e; (void)c;
    if (s >= fmi2Error) fprintf(stderr, "[%s] %d %s\n", n, (int)s, m);
}

static char *slurp(const char *path) {
    FILE *f = fopen(path, "rb");
    long n;
    char *t;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END); n = ftell(f); fseek(f, 0, SEEK_SET);
    t = (char *)malloc((size_t)n + 1);
    if (fread(t, 1, (size_t)n, f) != (size_t)n) { free(t); fclose(f); return NULL; }
    t[n] = 0; fclose(f);
    return t;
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
    char path[4096], uri[4300], guid[128], model[128], value[256], name[256];
    char *xml, *p;
    unsigned int in[256], out[256], real_in = 0, real_out = 0, kind[256];
    int instances, steps, i, k, failed = 0;
    double h = 1e-3;
    void *lib;
    fmi2Component comp[16];
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    if (argc != 4) return 2;
    instances = atoi(argv[2]); steps = atoi(argv[3]);
    if (instances > 16) instances = 16;
    snprintf(path, sizeof path, "%s/modelDescription.xml", argv[1]);
    xml = slurp(path);
    if (!xml) return 2;
    field(xml, xml + strlen(xml), "guid", guid, sizeof guid);
    field(xml, xml + strlen(xml), "modelIdentifier", model, sizeof model);
    for (p = strstr(xml, "<ScalarVariable "); p; p = strstr(p + 1, "<ScalarVariable ")) {
        const char *end = strchr(p, '>'), *body = strstr(p, "</ScalarVariable>");
        unsigned int vr;
        field(p, end, "valueReference", value, sizeof value);
        vr = (unsigned int)strtoul(value, NULL, 10);
        field(p, end, "name", name, sizeof name);
        if (!strstr(p, "<Real") || strstr(p, "<Real") > body) continue;
        field(p, end, "causality", value, sizeof value);
        if (strcmp(value, "input") == 0) {
            kind[real_in] = strstr(name, "position") ? 1 : strstr(name, "force") ? 2 : 0;
            in[real_in++] = vr;
        } else if (strcmp(value, "output") == 0) {
            out[real_out++] = vr;
        }
    }
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", argv[1], model);
    lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    {
        fmi2InstantiateTYPE *inst = (fmi2InstantiateTYPE *)dlsym(lib, "fmi2Instantiate");
        fmi2SetupExperimentTYPE *setup = (fmi2SetupExperimentTYPE *)dlsym(lib, "fmi2SetupExperiment");
        fmi2EnterInitializationModeTYPE *enter = (fmi2EnterInitializationModeTYPE *)dlsym(lib, "fmi2EnterInitializationMode");
        fmi2ExitInitializationModeTYPE *exit_ = (fmi2ExitInitializationModeTYPE *)dlsym(lib, "fmi2ExitInitializationMode");
        fmi2SetRealTYPE *set = (fmi2SetRealTYPE *)dlsym(lib, "fmi2SetReal");
        fmi2GetRealTYPE *get = (fmi2GetRealTYPE *)dlsym(lib, "fmi2GetReal");
        fmi2DoStepTYPE *step = (fmi2DoStepTYPE *)dlsym(lib, "fmi2DoStep");
        fmi2GetFMUstateTYPE *gets = (fmi2GetFMUstateTYPE *)dlsym(lib, "fmi2GetFMUstate");
        fmi2SetFMUstateTYPE *sets = (fmi2SetFMUstateTYPE *)dlsym(lib, "fmi2SetFMUstate");
        fmi2FreeFMUstateTYPE *frees = (fmi2FreeFMUstateTYPE *)dlsym(lib, "fmi2FreeFMUstate");
        fmi2TerminateTYPE *term = (fmi2TerminateTYPE *)dlsym(lib, "fmi2Terminate");
        fmi2FreeInstanceTYPE *release = (fmi2FreeInstanceTYPE *)dlsym(lib, "fmi2FreeInstance");
        double u[256], y[256], sum = 0.0;
        snprintf(uri, sizeof uri, "file://%s/resources/", realpath(argv[1], path));
        for (i = 0; i < instances; i++) {
            snprintf(name, sizeof name, "i%d", i);
            comp[i] = inst(name, fmi2CoSimulation, guid, uri, &cb, fmi2False, fmi2False);
            if (!comp[i] || setup(comp[i], fmi2False, 0, 0, fmi2False, 0) || enter(comp[i])) return 1;
        }
        for (k = 0; k <= steps && !failed; k++) {
            double t = k * h;
            for (i = 0; i < instances; i++) {
                unsigned int j;
                fmi2FMUstate s = NULL;
                for (j = 0; j < real_in; j++)
                    u[j] = kind[j] == 1 ? -1.0 + 40.0 * (t + h) - 1.3 * j
                         : kind[j] == 2 ? 1e5 : 0.05 * sin(30.0 * (t + h) + j + i);
                if (k == 0) {
                    if (set(comp[i], in, real_in, u) || exit_(comp[i])) { failed = 1; break; }
                    continue;
                }
                if (set(comp[i], in, real_in, u)) { failed = 1; break; }
                if (k % 50 == 0) {        /* a rollback of one step, as an iterated coupling does */
                    if (gets(comp[i], &s) || step(comp[i], t - h, h, fmi2False) || sets(comp[i], s)
                        || frees(comp[i], &s)) { failed = 1; break; }
                }
                if (step(comp[i], t - h, h, fmi2False)) { failed = 1; break; }
                if (get(comp[i], out, real_out, y)) { failed = 1; break; }
                for (j = 0; j < real_out; j++) sum += y[j];
            }
        }
        for (i = 0; i < instances; i++) { term(comp[i]); release(comp[i]); }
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

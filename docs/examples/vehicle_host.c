/* A host that knows nothing of bridges: it drives the native HalfCarVehicle FMU
 * (FMI 2.0) with a prescribed deck deflection and road elevation under each
 * wheel, the way a vehicle-dynamics tool would, and prints the contact forces.
 *
 * Build (against the FMI 2.0 headers, e.g. those fmpy ships in fmpy/c-code):
 *     cc -std=c99 -I<headers> vehicle_host.c -o vehicle_host -ldl -lm
 * Run on an FMU extracted into a folder (unzip HalfCarVehicle.fmu -d car):
 *     ./vehicle_host car 2000 0.001 > forces.csv
 *
 * Signals (SI units, up positive): the deck deflects as w(x) = -W0 sin(pi x / L)
 * on 0 <= x <= L (a deck held in its static shape, 0 off it), the road is
 * r(x) = R0 sin(2 pi x / LAMBDA); wheel i at x_i(t) (the FMU's own
 * front/rear_axle_position outputs) gets deck_deflection = w(x_i) and
 * road_elevation = r(x_i), set before each fmi2DoStep(t, h) as their values at
 * t + h (the FMU's input timing). Output: one CSV line per step, then a last
 * line saying whether a libpython is mapped into this process (it must not be:
 * the FMU is compiled C). Value references are read from modelDescription.xml
 * by name. Exit status 0 on success. */
#define _DEFAULT_SOURCE         /* realpath */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define L 50.0
#define W0 0.01
#define R0 0.005
#define LAMBDA 7.0
#define PI 3.14159265358979323846

static double deck(double x) { return (x >= 0.0 && x <= L) ? -W0 * sin(PI * x / L) : 0.0; }
static double road(double x) { return R0 * sin(2.0 * PI * x / LAMBDA); }

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env; (void)category;
    fprintf(stderr, "[%s] %d: %s\n", name, (int)status, message);
}

static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    long n;
    char *text;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    text = (char *)malloc((size_t)n + 1);
    if (fread(text, 1, (size_t)n, f) != (size_t)n) { fclose(f); free(text); return NULL; }
    text[n] = 0;
    fclose(f);
    return text;
}

/* the value reference of a variable: name="..." valueReference="N" */
static fmi2ValueReference vr_of(const char *xml, const char *name) {
    char key[256];
    const char *at;
    snprintf(key, sizeof key, "name=\"%s\" valueReference=\"", name);
    at = strstr(xml, key);
    if (!at) { fprintf(stderr, "no variable %s\n", name); exit(2); }
    return (fmi2ValueReference)strtoul(at + strlen(key), NULL, 10);
}

static const char *attribute(const char *xml, const char *name, char *out, size_t size) {
    char key[64];
    const char *at, *end;
    snprintf(key, sizeof key, "%s=\"", name);
    at = strstr(xml, key);
    if (!at) return NULL;
    at += strlen(key);
    end = strchr(at, '"');
    snprintf(out, size, "%.*s", (int)(end - at), at);
    return out;
}

static int libpython_mapped(void) {
    char line[4096];
    int found = 0;
    FILE *maps = fopen("/proc/self/maps", "r");
    if (!maps) return -1;
    while (fgets(line, sizeof line, maps))
        if (strstr(line, "libpython")) found = 1;
    fclose(maps);
    return found;
}

#define LOAD(name) name##TYPE *name = (name##TYPE *)dlsym(lib, #name); \
    if (!name) { fprintf(stderr, "missing %s\n", #name); return 2; }

int main(int argc, char **argv) {
    char path[4096], uri[4200], guid[128], model[128], *xml;
    void *lib;
    int steps, k;
    double h;
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component car;
    fmi2ValueReference in[4], out[5];
    if (argc != 4) {
        fprintf(stderr, "usage: %s <extracted FMU folder> <steps> <step [s]>\n", argv[0]);
        return 2;
    }
    steps = atoi(argv[2]);
    h = atof(argv[3]);
    snprintf(path, sizeof path, "%s/modelDescription.xml", argv[1]);
    if (!(xml = read_file(path))) { fprintf(stderr, "cannot read %s\n", path); return 2; }
    attribute(xml, "guid", guid, sizeof guid);
    attribute(xml, "modelIdentifier", model, sizeof model);
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", argv[1], model);
    if (!(lib = dlopen(path, RTLD_NOW | RTLD_LOCAL))) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    {
        LOAD(fmi2Instantiate) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
        LOAD(fmi2ExitInitializationMode) LOAD(fmi2SetReal) LOAD(fmi2GetReal) LOAD(fmi2DoStep)
        LOAD(fmi2Terminate) LOAD(fmi2FreeInstance)
        const char *inputs[4] = {"front_deck_deflection", "rear_deck_deflection",
                                 "front_road_elevation", "rear_road_elevation"};
        const char *outputs[5] = {"front_axle_position", "rear_axle_position",
                                  "front_contact_force", "rear_contact_force", "y_s"};
        double y[5], u[4];
        for (k = 0; k < 4; k++) in[k] = vr_of(xml, inputs[k]);
        for (k = 0; k < 5; k++) out[k] = vr_of(xml, outputs[k]);
        snprintf(uri, sizeof uri, "file://%s/resources/", realpath(argv[1], path));
        car = fmi2Instantiate("car", fmi2CoSimulation, guid, uri, &callbacks, fmi2False, fmi2False);
        if (!car) return 1;
        if (fmi2SetupExperiment(car, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK) return 1;
        if (fmi2EnterInitializationMode(car) != fmi2OK) return 1;
        /* the t0 inputs: the wheels' positions are outputs of the FMU itself */
        if (fmi2GetReal(car, out, 2, y) != fmi2OK) return 1;
        u[0] = deck(y[0]); u[1] = deck(y[1]); u[2] = road(y[0]); u[3] = road(y[1]);
        if (fmi2SetReal(car, in, 4, u) != fmi2OK) return 1;
        if (fmi2ExitInitializationMode(car) != fmi2OK) return 1;
        printf("t,front_axle_position,rear_axle_position,front_contact_force,rear_contact_force,y_s\n");
        for (k = 0; k <= steps; k++) {
            double t = k * h;                     /* t = t0 + k h, never a sum of steps */
            if (fmi2GetReal(car, out, 5, y) != fmi2OK) return 1;
            printf("%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", t, y[0], y[1], y[2], y[3], y[4]);
            if (k == steps) break;
            {   /* positions at t + h: x(t) + v h, read from the FMU's outputs */
                double v = 0.0, x0[2];
                fmi2ValueReference speed = vr_of(xml, "speed");
                fmi2GetReal(car, &speed, 1, &v);
                x0[0] = y[0] + v * h; x0[1] = y[1] + v * h;
                u[0] = deck(x0[0]); u[1] = deck(x0[1]); u[2] = road(x0[0]); u[3] = road(x0[1]);
            }
            if (fmi2SetReal(car, in, 4, u) != fmi2OK) return 1;
            if (fmi2DoStep(car, t, h, fmi2True) != fmi2OK) return 1;
        }
        printf("# libpython mapped: %s\n", libpython_mapped() ? "yes" : "no");
        fmi2Terminate(car);
        fmi2FreeInstance(car);
    }
    dlclose(lib);
    free(xml);
    return 0;
}

/* vbi-cosim native FMU kernel: one generic model over data written at build time.
 *
 * The kernel knows three kinds of model and no vehicle or bridge equations:
 *   VBI_VEHICLE  M u'' + C u' + K u = f with contact springs/dashpots on given
 *                DOFs (Newmark step, unilateral contact with located switches);
 *   VBI_BRIDGE   uncoupled modal equations with Hermite-interpolated mode tables
 *                and load-effect tables (plain or mode-acceleration corrected);
 *   VBI_ROAD     linear interpolation of a sampled profile.
 * Everything that defines the model (matrices, modes, tables, samples) and every
 * variable (name, type, causality, role) is read from resources/vbi_native.dat,
 * written by fmus/native/ from the Python core.  fmi2Functions.c and
 * fmi3Functions.c are thin FMI glue over the functions declared here; every FMI
 * state check happens there, with the states below as bit flags. */
#ifndef VBI_MODEL_H
#define VBI_MODEL_H

#include <stddef.h>

/* VBI_REFUSED: a call refused for its arguments (a wrong communication point,
 * a bad step size, a non-finite input), the instance unchanged and usable; the
 * glue reports it as an error status without entering the error state. */
typedef enum { VBI_OK = 0, VBI_WARNING = 1, VBI_DISCARD = 2, VBI_ERROR = 3,
               VBI_FATAL = 4, VBI_REFUSED = 5 } VbiStatus;

typedef enum {
    ST_INSTANTIATED = 1 << 0,
    ST_INIT = 1 << 1,
    ST_STEP = 1 << 2,
    ST_TERMINATED = 1 << 3,
    ST_ERROR = 1 << 4,
    ST_CONFIG = 1 << 5
} VbiState;

enum { VBI_VEHICLE = 1, VBI_BRIDGE = 2, VBI_ROAD = 3 };
enum { T_REAL = 0, T_INT = 1, T_BOOL = 2, T_STRING = 3 };
enum { K_PARAM = 0, K_INPUT = 1, K_OUTPUT = 2 };

/* variable roles (what the kernel does with a variable; index: wheel, point,
 * DOF or effect number, 0-based) */
enum {
    R_BAKED = 0,          /* parameter fixed at build time: must keep its start value */
    R_SPEED, R_DIRECTION, R_X0, R_BETA, R_GAMMA, R_SUBSTEPS, R_UNILATERAL,
    R_IN_DECK, R_IN_ROAD, R_IN_DECK_RATE, R_IN_DECK_SLOPE, R_IN_ROAD_SLOPE,
    R_OUT_POSITION, R_OUT_FORCE, R_OUT_CONTACT, R_OUT_DOF, R_OUT_BODY_ACC,
    R_IN_POSITION, R_IN_FORCE,
    R_OUT_DEFLECTION, R_OUT_EFFECT, R_OUT_MIDSPAN, R_OUT_DECK_RATE, R_OUT_DECK_SLOPE,
    R_OUT_ELEVATION, R_OUT_SLOPE,
    R_DAMPING_RATIO       /* bridge: one modal damping ratio for every mode */
};

typedef struct {
    int type, kind, role, index;
    char *name;
    double start_real;    /* Real start; Integer/Boolean start as a number */
    char *start_string;
} VbiVariable;

typedef void (*VbiLogger)(void *env, int status, const char *category, const char *message);

typedef struct VbiModel VbiModel;   /* the data of resources/vbi_native.dat */

typedef struct {
    char *instance_name;
    VbiModel *model;
    int state;
    VbiLogger logger;
    void *logger_env;
    int logging_on;
    /* what evolves, one block of doubles (FMU state = a copy of it):
       [time, t0, started, real values (nv), previous inputs (nv), x (3n),
        active (nw), w_prev (2nw)] */
    double *dyn;
    size_t n_dyn;
    char **strings;       /* String values (per variable, NULL if not a String) */
    /* derived, rebuilt when dt, beta or gamma change */
    double cached_dt, cached_beta, cached_gamma;
    double *lu;           /* vehicle: LU of K + a0 M + a1 C (n x n); bridge: k_eff (N) */
    int *piv;
    double *work;         /* scratch */
    double *shapes;       /* bridge: (n_points, N) mode shapes at the current positions */
} VbiInstance;

/* the FMU state copy: the dyn block and its size */
typedef struct { size_t n; double *dyn; } VbiSaved;

/* NULL (logged) if the resources are missing or invalid, or if `token` (the
 * host's fmuGUID / instantiationToken) is not the one the resources were
 * written with */
VbiInstance *vbi_instantiate(const char *instance_name, const char *resource_dir,
                             const char *token, VbiLogger logger, void *env,
                             int logging_on);
void vbi_free(VbiInstance *inst);
void vbi_reset(VbiInstance *inst);
void vbi_log(VbiInstance *inst, int status, const char *fmt, ...);

int vbi_variable_count(const VbiInstance *inst);
const VbiVariable *vbi_variable(const VbiInstance *inst, unsigned int vr);

VbiStatus vbi_set_real(VbiInstance *inst, unsigned int vr, double value);
VbiStatus vbi_set_int(VbiInstance *inst, unsigned int vr, int value, int type);
VbiStatus vbi_set_string(VbiInstance *inst, unsigned int vr, const char *value);
VbiStatus vbi_get_real(VbiInstance *inst, unsigned int vr, double *value);
VbiStatus vbi_get_int(VbiInstance *inst, unsigned int vr, int *value, int type);
VbiStatus vbi_get_string(VbiInstance *inst, unsigned int vr, const char **value);

void vbi_setup(VbiInstance *inst, double start_time);
VbiStatus vbi_exit_initialization(VbiInstance *inst);
VbiStatus vbi_do_step(VbiInstance *inst, double current_time, double step_size);

VbiSaved *vbi_get_state(VbiInstance *inst, VbiSaved *reuse);
VbiStatus vbi_set_state(VbiInstance *inst, const VbiSaved *saved);
void vbi_free_state(VbiSaved *saved);
size_t vbi_serialized_size(const VbiInstance *inst);
VbiStatus vbi_serialize(VbiInstance *inst, const VbiSaved *saved, char *out, size_t size);
VbiSaved *vbi_deserialize(VbiInstance *inst, const char *data, size_t size);

/* a file:// URI or a path -> a path ending in '/', malloc'ed */
char *vbi_resource_dir(const char *location);

#endif

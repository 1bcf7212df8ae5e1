/* vbi-cosim native FMU kernel (see vbi_model.h).
 *
 * The arithmetic follows the Python core step for step, so a native FMU equals
 * its pythonfmu twin to round-off:
 *   - Newmark: vbi_cosim.core newmark.LinearNewmark (displacement form, K_eff LU);
 *   - static start: newmark.LinearNewmark.static_state;
 *   - unilateral tyres: unilateral.located_step / _root on
 *     subsystems.VehicleContacts (inputs linear across the step, Illinois regula
 *     falsi on the substep length, EVENT_TOLERANCE, MIN_SUBSTEP, chatter limit);
 *   - mode shapes: beam.hermite_interpolate / element_coordinates;
 *   - load effects: load_effects.LoadEffects.influence and .response;
 *   - road: road.SampleGrid.locate and road.interpolate.
 * Time of a step: the host's communication point plus the step (no sum of steps
 * is kept); axle positions x0 + s (t - t0). */
#include "vbi_model.h"

#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DATA_FILE "vbi_native.dat"
#define EVENT_TOLERANCE 1e-9
#define MAX_EVENTS_PER_STEP 8
#define MIN_SUBSTEP 1e-6
#define N_ROLES (R_DAMPING_RATIO + 1)

struct VbiModel {
    int kind, nv;
    char *identifier, *token;
    VbiVariable *vars;
    int *role_vr[N_ROLES];
    int role_n[N_ROLES];
    /* vehicle */
    int n, nw, halfcar;
    double *M, *C, *K, *kc, *cc, *W, *offset, *half_ab, *lu_M, *lu_K;
    int *cdof, *piv_M, *piv_K;
    /* bridge */
    int N, ne, uniform, np, neff, corrected;
    double span, *omega, *zeta, *nodal, *nodes, *midshape, *modal, *adjoint, *own_sign;
    int *own_element, *own_dof;
    /* road */
    int ns;
    double period, *xs, *samples;
};

/* ----------------------------------------------------------------- utilities */
void vbi_log(VbiInstance *inst, int status, const char *fmt, ...) {
    char buffer[2048];
    va_list args;
    if (!inst || !inst->logger) return;
    if (status < VBI_WARNING && !inst->logging_on) return;
    va_start(args, fmt);
    vsnprintf(buffer, sizeof buffer, fmt, args);
    va_end(args);
    inst->logger(inst->logger_env, status, status >= VBI_ERROR ? "logStatusError" : "logAll",
                 buffer);
}

static char *dup_string(const char *s) {
    size_t n = strlen(s);
    char *out = (char *)malloc(n + 1);
    if (out) memcpy(out, s, n + 1);
    return out;
}

char *vbi_resource_dir(const char *location) {
    const char *path = location;
    size_t n, i, j = 0;
    char *out;
    if (!location) return NULL;
    if (strncmp(path, "file://", 7) == 0) {
        path += 7;
        if (strncmp(path, "localhost/", 10) == 0) path += 9;
    } else if (strncmp(path, "file:/", 6) == 0) {
        path += 5;
    }
    /* file:///C:/... -> C:/... (a drive letter after the URI's slash) */
    if (path != location && path[0] == '/' && path[1] && path[2] == ':') path++;
    n = strlen(path);
    out = (char *)malloc(n + 2);
    if (!out) return NULL;
    for (i = 0; i < n; i++) {              /* percent-decoding of a URI's path */
        if (path != location && path[i] == '%' && i + 2 < n + 1 && isxdigit((unsigned char)path[i + 1])
            && isxdigit((unsigned char)path[i + 2])) {
            char hex[3] = {path[i + 1], path[i + 2], 0};
            out[j++] = (char)strtol(hex, NULL, 16);
            i += 2;
        } else {
            out[j++] = path[i];
        }
    }
    if (j == 0 || (out[j - 1] != '/' && out[j - 1] != '\\')) out[j++] = '/';
    out[j] = 0;
    return out;
}

static double bits_to_double(const char *token) {
    uint64_t bits = (uint64_t)strtoull(token, NULL, 16);
    double d;
    memcpy(&d, &bits, sizeof d);
    return d;
}

/* the next space-separated token as an integer; -1 when there is none */
static int next_int(void) {
    char *token = strtok(NULL, " ");
    return token ? atoi(token) : -1;
}

static double next_bits(int *ok) {
    char *token = strtok(NULL, " ");
    if (!token) { *ok = 0; return 0.0; }
    return bits_to_double(token);
}

static char *read_line(FILE *f) {
    size_t cap = 256, n = 0;
    char *buf = (char *)malloc(cap);
    int c;
    if (!buf) return NULL;
    while ((c = fgetc(f)) != EOF && c != '\n') {
        if (n + 1 >= cap) {
            char *bigger = (char *)realloc(buf, cap *= 2);
            if (!bigger) { free(buf); return NULL; }
            buf = bigger;
        }
        buf[n++] = (char)c;
    }
    if (c == EOF && n == 0) { free(buf); return NULL; }
    buf[n] = 0;
    return buf;
}

/* LU with partial pivoting, in place (n x n row-major); 0, or -1 if singular */
static int lu_factor(double *a, int n, int *piv) {
    int i, j, k;
    for (k = 0; k < n; k++) {
        int p = k;
        double best = fabs(a[k * n + k]);
        for (i = k + 1; i < n; i++)
            if (fabs(a[i * n + k]) > best) { best = fabs(a[i * n + k]); p = i; }
        piv[k] = p;
        if (best == 0.0) return -1;
        if (p != k)
            for (j = 0; j < n; j++) {
                double t = a[k * n + j]; a[k * n + j] = a[p * n + j]; a[p * n + j] = t;
            }
        for (i = k + 1; i < n; i++) {
            double l = a[i * n + k] /= a[k * n + k];
            for (j = k + 1; j < n; j++) a[i * n + j] -= l * a[k * n + j];
        }
    }
    return 0;
}

static void lu_solve(const double *lu, int n, const int *piv, double *b) {
    int i, j;
    for (i = 0; i < n; i++) {
        double t = b[i]; b[i] = b[piv[i]]; b[piv[i]] = t;
        for (j = 0; j < i; j++) b[i] -= lu[i * n + j] * b[j];
    }
    for (i = n - 1; i >= 0; i--) {
        for (j = i + 1; j < n; j++) b[i] -= lu[i * n + j] * b[j];
        b[i] /= lu[i * n + i];
    }
}

static void matvec_add(const double *a, int n, const double *x, double *y) {
    int i, j;
    for (i = 0; i < n; i++) {
        double s = 0.0;
        for (j = 0; j < n; j++) s += a[i * n + j] * x[j];
        y[i] += s;
    }
}

/* Python's float floor division (floatobject.c), so that an element index
 * equals beam.element_coordinates' (xc // le) */
static double py_floordiv(double vx, double wx) {
    double mod = fmod(vx, wx), div = (vx - mod) / wx, floordiv;
    if (mod != 0.0) {
        if ((wx < 0) != (mod < 0)) div -= 1.0;
    }
    if (div != 0.0) {
        floordiv = floor(div);
        if (div - floordiv > 0.5) floordiv += 1.0;
    } else {
        floordiv = copysign(0.0, vx / wx);
    }
    return floordiv;
}

/* numpy.mod for floats (the divisor's sign) */
static double np_mod(double a, double b) {
    double mod = fmod(a, b);
    if (mod != 0.0) {
        if ((b < 0) != (mod < 0)) mod += b;
    } else {
        mod = copysign(0.0, b);
    }
    return mod;
}

/* ----------------------------------------------------------------- the data */
static void model_free(VbiModel *m) {
    int i;
    if (!m) return;
    for (i = 0; i < m->nv; i++) { free(m->vars[i].name); free(m->vars[i].start_string); }
    free(m->vars);
    for (i = 0; i < N_ROLES; i++) free(m->role_vr[i]);
    free(m->identifier); free(m->token);
    free(m->M); free(m->C); free(m->K); free(m->kc); free(m->cc); free(m->W);
    free(m->offset); free(m->half_ab); free(m->lu_M); free(m->lu_K); free(m->cdof);
    free(m->piv_M); free(m->piv_K);
    free(m->omega); free(m->zeta); free(m->nodal); free(m->nodes); free(m->midshape);
    free(m->modal); free(m->adjoint); free(m->own_sign); free(m->own_element); free(m->own_dof);
    free(m->xs); free(m->samples);
    free(m);
}

static int *to_int(const double *a, int n) {
    int i, *out = (int *)calloc((size_t)(n > 0 ? n : 1), sizeof(int));
    if (out) for (i = 0; i < n; i++) out[i] = (int)a[i];
    return out;
}

typedef struct { const char *key; double **target; int *count; } ArraySlot;

static int load_model(VbiInstance *inst, const char *dir, VbiModel **out) {
    char *path, *line;
    FILE *f;
    VbiModel *m;
    int ok = 1, version = 0;
    double *cdof = NULL, *own_element = NULL, *own_dof = NULL, *scalars = NULL;
    int n_cdof = 0, n_own_e = 0, n_own_d = 0, n_scalars = 0, n_dummy = 0;
    int n_M = 0, n_C = 0, n_K = 0, n_kc = 0, n_cc = 0, n_W = 0, n_off = 0, n_half = 0;
    int n_omega = 0, n_zeta = 0, n_nodal = 0, n_nodes = 0, n_mid = 0, n_modal = 0;
    int n_adj = 0, n_sign = 0, n_xs = 0, n_samples = 0;
    path = (char *)malloc(strlen(dir) + sizeof DATA_FILE + 1);
    if (!path) return -1;
    sprintf(path, "%s%s", dir, DATA_FILE);
    f = fopen(path, "rb");
    if (!f) {
        vbi_log(inst, VBI_ERROR, "cannot open the model data %s (the FMU's resources)", path);
        free(path);
        return -1;
    }
    m = (VbiModel *)calloc(1, sizeof *m);
    m->period = -1.0;
    while (ok && (line = read_line(f)) != NULL) {
        char *save = line, *end_of_line = line + strlen(line), *word = strtok(line, " ");
        if (!word) { free(save); continue; }
        if (strcmp(word, "vbi-native") == 0) {
            version = next_int();
        } else if (strcmp(word, "kind") == 0) {
            m->kind = next_int();
        } else if (strcmp(word, "model") == 0) {
            char *identifier = strtok(NULL, " ");
            if (identifier && !m->identifier) m->identifier = dup_string(identifier);
        } else if (strcmp(word, "token") == 0) {
            char *token = strtok(NULL, " ");
            if (token && !m->token) m->token = dup_string(token);
        } else if (strcmp(word, "variables") == 0) {
            if (m->vars) { ok = 0; }
            else {
                m->nv = next_int();
                if (m->nv > 0) m->vars = (VbiVariable *)calloc((size_t)m->nv, sizeof(VbiVariable));
                if (!m->vars) { ok = 0; m->nv = 0; }
            }
        } else if (strcmp(word, "var") == 0) {
            int vr = next_int();
            if (vr < 0 || vr >= m->nv) { ok = 0; }
            else {
                VbiVariable *v = &m->vars[vr];
                v->type = next_int();
                v->kind = next_int();
                v->role = next_int();
                v->index = next_int();
                v->start_real = next_bits(&ok);
                if (v->role < 0 || v->role >= N_ROLES || v->index < 0 || v->type < 0
                    || v->type > T_STRING || v->kind < 0 || v->kind > K_OUTPUT) ok = 0;
            }
        } else if (strcmp(word, "name") == 0 || strcmp(word, "string") == 0) {
            int is_name = word[0] == 'n';
            char *number = strtok(NULL, " ");
            int vr = number ? atoi(number) : -1;
            char *rest = number ? number + strlen(number) : NULL;
            if (rest && rest < end_of_line) rest++;
            if (vr < 0 || vr >= m->nv || !rest || rest > end_of_line) ok = 0;
            else if (is_name) { free(m->vars[vr].name); m->vars[vr].name = dup_string(rest); }
            else { free(m->vars[vr].start_string); m->vars[vr].start_string = dup_string(rest); }
        } else if (strcmp(word, "array") == 0) {
            char *key = strtok(NULL, " ");
            int count = next_int(), i;
            double *values = key && count >= 0
                ? (double *)calloc((size_t)(count > 0 ? count : 1), sizeof(double)) : NULL;
            if (!values) { ok = 0; free(save); continue; }
            ArraySlot slots[] = {
                {"M", &m->M, &n_M}, {"C", &m->C, &n_C}, {"K", &m->K, &n_K},
                {"kc", &m->kc, &n_kc}, {"cc", &m->cc, &n_cc}, {"W", &m->W, &n_W},
                {"offset", &m->offset, &n_off}, {"halfcar", &m->half_ab, &n_half},
                {"cdof", &cdof, &n_cdof}, {"omega", &m->omega, &n_omega},
                {"zeta", &m->zeta, &n_zeta}, {"nodal", &m->nodal, &n_nodal},
                {"nodes", &m->nodes, &n_nodes}, {"midshape", &m->midshape, &n_mid},
                {"modal", &m->modal, &n_modal}, {"adjoint", &m->adjoint, &n_adj},
                {"own_element", &own_element, &n_own_e}, {"own_dof", &own_dof, &n_own_d},
                {"own_sign", &m->own_sign, &n_sign}, {"xs", &m->xs, &n_xs},
                {"samples", &m->samples, &n_samples}, {"scalars", &scalars, &n_scalars},
                {NULL, NULL, &n_dummy}};
            for (i = 0; i < count && ok; i++) values[i] = next_bits(&ok);
            for (i = 0; slots[i].key; i++)
                if (strcmp(slots[i].key, key) == 0) break;
            if (!slots[i].key || *slots[i].target) { free(values); ok = 0; }
            else { *slots[i].target = values; *slots[i].count = count; }
        }
        free(save);
    }
    fclose(f);
    if (ok && version != 1) ok = 0;
    if (ok && (m->nv <= 0 || !m->identifier)) ok = 0;
    if (ok) {
        int i;
        for (i = 0; i < m->nv; i++)
            if (!m->vars[i].name || (m->vars[i].type == T_STRING && !m->vars[i].start_string)) ok = 0;
    }
    /* scalars: vehicle [n, nw, contact_rates]; bridge [N, elements, uniform, span,
       contact points, effects, corrected]; road [period (< 0: measured)] */
    if (ok && m->kind == VBI_VEHICLE && n_scalars == 3) {
        m->n = (int)scalars[0]; m->nw = (int)scalars[1];
        ok = m->n > 0 && m->nw > 0 && n_M == m->n * m->n && n_C == n_M && n_K == n_M
            && n_kc == m->nw && n_cc == m->nw && n_W == m->nw && n_off == m->nw
            && n_cdof == m->nw && (n_half == 0 || n_half == 2);
        if (ok) {
            m->cdof = to_int(cdof, m->nw);
            m->halfcar = n_half == 2;
            for (int i = 0; i < m->nw; i++) ok = ok && m->cdof[i] >= 0 && m->cdof[i] < m->n;
        }
        if (ok) {
            size_t bytes = (size_t)n_M * sizeof(double);
            m->lu_M = (double *)malloc(bytes); m->lu_K = (double *)malloc(bytes);
            m->piv_M = (int *)malloc((size_t)m->n * sizeof(int));
            m->piv_K = (int *)malloc((size_t)m->n * sizeof(int));
            memcpy(m->lu_M, m->M, bytes); memcpy(m->lu_K, m->K, bytes);
            if (lu_factor(m->lu_M, m->n, m->piv_M) || lu_factor(m->lu_K, m->n, m->piv_K)) {
                vbi_log(inst, VBI_ERROR, "model data: singular mass or stiffness matrix");
                ok = 0;
            }
        }
    } else if (ok && m->kind == VBI_BRIDGE && n_scalars == 7) {
        m->N = (int)scalars[0]; m->ne = (int)scalars[1]; m->uniform = (int)scalars[2];
        m->span = scalars[3]; m->np = (int)scalars[4]; m->neff = (int)scalars[5];
        m->corrected = (int)scalars[6];
        ok = m->N > 0 && m->ne > 0 && m->np > 0 && n_omega == m->N && n_zeta == m->N
            && n_nodal == 2 * (m->ne + 1) * m->N && n_mid == m->N
            && (m->uniform || n_nodes == m->ne + 1) && n_modal == m->neff * m->N
            && (!m->corrected || (n_adj == 2 * (m->ne + 1) * m->neff && n_own_e == m->neff
                                  && n_own_d == m->neff && n_sign == m->neff));
        if (ok && m->corrected) {
            m->own_element = to_int(own_element, m->neff);
            m->own_dof = to_int(own_dof, m->neff);
        }
    } else if (ok && m->kind == VBI_ROAD && n_scalars == 1) {
        m->period = scalars[0];
        m->ns = n_xs;
        ok = n_xs >= 2 && n_samples == n_xs;
    } else {
        ok = 0;
    }
    free(cdof); free(own_element); free(own_dof); free(scalars);
    if (ok) {   /* role -> value references */
        int i;
        for (i = 0; i < m->nv; i++) {
            int r = m->vars[i].role;
            if (m->vars[i].index + 1 > m->role_n[r]) m->role_n[r] = m->vars[i].index + 1;
        }
        for (i = 0; i < N_ROLES; i++) {
            int j;
            m->role_vr[i] = (int *)malloc((size_t)(m->role_n[i] > 0 ? m->role_n[i] : 1) * sizeof(int));
            for (j = 0; j < m->role_n[i]; j++) m->role_vr[i][j] = -1;
        }
        for (i = 0; i < m->nv; i++)
            if (m->vars[i].role != R_BAKED)
                m->role_vr[m->vars[i].role][m->vars[i].index] = i;
    }
    if (!ok) {
        vbi_log(inst, VBI_ERROR, "the model data %s is not valid vbi-native data of this "
                "kernel (rebuild the FMU with vbi-cosim build-fmus --native)", path);
        model_free(m);
        free(path);
        return -1;
    }
    free(path);
    *out = m;
    return 0;
}

/* ------------------------------------------------------------- the dyn block */
#define D_TIME 0
#define D_T0 1
#define D_STARTED 2
#define D_VALUES 3

static int n_state(const VbiModel *m) { return m->kind == VBI_VEHICLE ? m->n : m->kind == VBI_BRIDGE ? m->N : 0; }
static double *values(VbiInstance *inst) { return inst->dyn + D_VALUES; }
static double *previous(VbiInstance *inst) { return inst->dyn + D_VALUES + inst->model->nv; }
static double *xstate(VbiInstance *inst) { return inst->dyn + D_VALUES + 2 * inst->model->nv; }
static double *active_flags(VbiInstance *inst) { return xstate(inst) + 3 * n_state(inst->model); }
static double *w_previous(VbiInstance *inst) { return active_flags(inst) + inst->model->nw; }

static double value_of(VbiInstance *inst, int role, int index) {
    const VbiModel *m = inst->model;
    if (index >= m->role_n[role] || m->role_vr[role][index] < 0) return 0.0;
    return values(inst)[m->role_vr[role][index]];
}

/* an input at `fraction` of the step: previous + fraction (now - previous) */
static double input_at(VbiInstance *inst, int role, int index, double fraction) {
    const VbiModel *m = inst->model;
    int vr;
    double now, before;
    if (index >= m->role_n[role] || (vr = m->role_vr[role][index]) < 0) return 0.0;
    now = values(inst)[vr];
    if (fraction == 1.0) return now;
    before = previous(inst)[vr];
    return before + fraction * (now - before);
}

VbiInstance *vbi_instantiate(const char *instance_name, const char *resource_dir,
                             const char *token, VbiLogger logger, void *env,
                             int logging_on) {
    VbiInstance *inst = (VbiInstance *)calloc(1, sizeof *inst);
    VbiModel *m;
    int i, n;
    if (!inst) return NULL;
    inst->instance_name = dup_string(instance_name ? instance_name : "");
    inst->logger = logger;
    inst->logger_env = env;
    inst->logging_on = logging_on;
    if (!resource_dir) {
        vbi_log(inst, VBI_ERROR, "no resource location: the FMU needs its resources/" DATA_FILE);
        vbi_free(inst);
        return NULL;
    }
    if (load_model(inst, resource_dir, &inst->model) != 0) { vbi_free(inst); return NULL; }
    m = inst->model;
    if (!token || !m->token || strcmp(token, m->token) != 0) {
        vbi_log(inst, VBI_ERROR, "%s: the GUID / instantiation token given, %s, is not the one "
                "of this FMU's resources, %s (a modelDescription.xml of another build?)",
                m->identifier, token ? token : "(none)", m->token ? m->token : "(none)");
        vbi_free(inst);
        return NULL;
    }
    n = n_state(m);
    inst->n_dyn = D_VALUES + 2 * (size_t)m->nv + 3 * (size_t)n + 3 * (size_t)m->nw;
    inst->dyn = (double *)calloc(inst->n_dyn, sizeof(double));
    inst->strings = (char **)calloc((size_t)m->nv, sizeof(char *));
    {
        int scratch = 16 * (n + m->nw + 4) + 2 * n * n;
        if (m->kind == VBI_BRIDGE) scratch += m->np * m->N * 2;
        inst->work = (double *)calloc((size_t)scratch, sizeof(double));
    }
    inst->lu = (double *)calloc((size_t)(n * n > 0 ? n * n : 1), sizeof(double));
    inst->piv = (int *)calloc((size_t)(n > 0 ? n : 1), sizeof(int));
    if (m->kind == VBI_BRIDGE)
        inst->shapes = (double *)calloc((size_t)(m->np * m->N), sizeof(double));
    for (i = 0; i < m->nv; i++)
        if (m->vars[i].type == T_STRING) inst->strings[i] = dup_string(m->vars[i].start_string);
    vbi_reset(inst);
    return inst;
}

void vbi_reset(VbiInstance *inst) {
    VbiModel *m = inst->model;
    int i;
    memset(inst->dyn, 0, inst->n_dyn * sizeof(double));
    for (i = 0; i < m->nv; i++) {
        values(inst)[i] = m->vars[i].kind == K_OUTPUT ? 0.0 : m->vars[i].start_real;
        if (m->vars[i].type == T_STRING) {
            free(inst->strings[i]);
            inst->strings[i] = dup_string(m->vars[i].start_string);
        }
    }
    for (i = 0; i < m->nw; i++) active_flags(inst)[i] = 1.0;
    inst->cached_dt = inst->cached_beta = inst->cached_gamma = -1.0;
    inst->state = ST_INSTANTIATED;
}

void vbi_free(VbiInstance *inst) {
    int i;
    if (!inst) return;
    if (inst->model && inst->strings)
        for (i = 0; i < inst->model->nv; i++) free(inst->strings[i]);
    free(inst->strings);
    model_free(inst->model);
    free(inst->instance_name);
    free(inst->dyn); free(inst->lu); free(inst->piv); free(inst->work); free(inst->shapes);
    free(inst);
}

int vbi_variable_count(const VbiInstance *inst) { return inst->model->nv; }

const VbiVariable *vbi_variable(const VbiInstance *inst, unsigned int vr) {
    return vr < (unsigned int)inst->model->nv ? &inst->model->vars[vr] : NULL;
}

/* -------------------------------------------------------- parameter checks */
static int check_range(VbiInstance *inst, int verbose, const char *name, double x, double lo,
                       double hi, const char *what) {
    if (isfinite(x) && x >= lo && x <= hi) return 0;
    if (verbose)
        vbi_log(inst, VBI_ERROR, "%s '%s': bad parameter: %s = %.17g: %s", inst->model->identifier,
                inst->instance_name, name, x, what);
    return -1;
}

static const char *role_name(VbiInstance *inst, int role) {
    const VbiModel *m = inst->model;
    return m->role_n[role] > 0 && m->role_vr[role][0] >= 0 ? m->vars[m->role_vr[role][0]].name : "?";
}

/* 0 if every parameter is valid, else -1 (logged if verbose, naming it) */
static int check_parameters(VbiInstance *inst, int verbose) {
    const VbiModel *m = inst->model;
    int i, bad = 0;
    for (i = 0; i < m->nv && !bad; i++) {
        const VbiVariable *v = &m->vars[i];
        if (v->kind != K_PARAM || v->role != R_BAKED) continue;
        if (v->type == T_STRING ? strcmp(inst->strings[i], v->start_string) != 0
                                : !(values(inst)[i] == v->start_real)) {
            bad = 1;
            if (verbose) {
                if (v->type == T_STRING)
                    vbi_log(inst, VBI_ERROR, "%s '%s': bad parameter: %s = '%s': this native FMU "
                            "was built with %s = '%s', compiled into its resources; rebuild it "
                            "for the new value: vbi-cosim build-fmus --native --config FILE",
                            m->identifier, inst->instance_name, v->name, inst->strings[i],
                            v->name, v->start_string);
                else
                    vbi_log(inst, VBI_ERROR, "%s '%s': bad parameter: %s = %.17g: this native "
                            "FMU was built with %s = %.17g, compiled into its resources; "
                            "rebuild it for the new value: vbi-cosim build-fmus --native "
                            "--config FILE", m->identifier, inst->instance_name, v->name,
                            values(inst)[i], v->name, v->start_real);
            }
        }
    }
    if (bad) return -1;
    if (m->role_n[R_BETA] && check_range(inst, verbose, role_name(inst, R_BETA),
                                         value_of(inst, R_BETA, 0), 0.01, 0.5,
                                         "Run.beta must be in [0.01, 0.5]")) return -1;
    if (m->role_n[R_GAMMA] && check_range(inst, verbose, role_name(inst, R_GAMMA),
                                          value_of(inst, R_GAMMA, 0), 0.5, 1.0,
                                          "Run.gamma must be in [0.5, 1]")) return -1;
    if (m->role_n[R_DAMPING_RATIO] && check_range(inst, verbose, role_name(inst, R_DAMPING_RATIO),
                                                  value_of(inst, R_DAMPING_RATIO, 0), 0.0, nextafter(1.0, 0.0),
                                                  "Bridge.damping_ratio must be in [0, 1)"))
        return -1;
    if (m->role_n[R_SUBSTEPS] && check_range(inst, verbose, role_name(inst, R_SUBSTEPS),
                                             value_of(inst, R_SUBSTEPS, 0), 1, 2147483647.0,
                                             "must be >= 1")) return -1;
    if (m->role_n[R_SPEED]) {
        double v = value_of(inst, R_SPEED, 0);
        if (!(v > 0.0) && verbose)
            vbi_log(inst, VBI_ERROR, "%s '%s': bad parameter: %s = %.17g: Run.speed must be > 0",
                    m->identifier, inst->instance_name, role_name(inst, R_SPEED), v);
        if (!(v > 0.0)) return -1;
        if (check_range(inst, verbose, role_name(inst, R_SPEED), v, 0.0, 300.0,
                        "Run.speed must be <= 300 m/s")) return -1;
    }
    if (m->role_n[R_DIRECTION]) {
        double d = value_of(inst, R_DIRECTION, 0);
        if (d != 1.0 && d != -1.0) {
            if (verbose)
                vbi_log(inst, VBI_ERROR, "%s '%s': bad parameter: direction = %g: must be +1 or -1",
                        m->identifier, inst->instance_name, d);
            return -1;
        }
    }
    if (m->role_n[R_X0] && check_range(inst, verbose, role_name(inst, R_X0),
                                       value_of(inst, R_X0, 0), -HUGE_VAL, HUGE_VAL,
                                       "must be finite")) return -1;
    return 0;
}

/* ------------------------------------------------------------- the vehicle */
typedef struct { double a0, a1, a2, a3, a4, a5, dt, gamma; } Coefficients;

static Coefficients coefficients(double dt, double beta, double gamma) {
    Coefficients c;
    c.a0 = 1.0 / (beta * dt * dt);
    c.a1 = gamma / (beta * dt);
    c.a2 = 1.0 / (beta * dt);
    c.a3 = 0.5 / beta - 1.0;
    c.a4 = gamma / beta - 1.0;
    c.a5 = dt * (0.5 * gamma / beta - 1.0);
    c.dt = dt;
    c.gamma = gamma;
    return c;
}

static double beta_of(VbiInstance *inst) { return value_of(inst, R_BETA, 0); }
static double gamma_of(VbiInstance *inst) { return value_of(inst, R_GAMMA, 0); }

/* contact inputs y (nw), yd (nw) at `fraction` of the step */
static void vehicle_inputs(VbiInstance *inst, double fraction, double *y, double *yd) {
    const VbiModel *m = inst->model;
    double s = value_of(inst, R_DIRECTION, 0) * value_of(inst, R_SPEED, 0);
    int i, rates = m->role_n[R_IN_DECK_RATE] > 0;
    if (!m->role_n[R_DIRECTION]) s = value_of(inst, R_SPEED, 0);
    for (i = 0; i < m->nw; i++) {
        y[i] = input_at(inst, R_IN_DECK, i, fraction) + input_at(inst, R_IN_ROAD, i, fraction);
        yd[i] = rates ? input_at(inst, R_IN_DECK_RATE, i, fraction)
                        + s * (input_at(inst, R_IN_DECK_SLOPE, i, fraction)
                               + input_at(inst, R_IN_ROAD_SLOPE, i, fraction)) : 0.0;
    }
}

/* (C, K) with the airborne wheels' tyres removed (VehicleContacts.matrices) and the
 * load (VehicleContacts.load); active NULL: every wheel on the road */
static void vehicle_system(const VbiModel *m, const double *active, const double *y,
                           const double *yd, double *Cm, double *Km, double *f) {
    int i, n = m->n;
    memcpy(Cm, m->C, (size_t)(n * n) * sizeof(double));
    memcpy(Km, m->K, (size_t)(n * n) * sizeof(double));
    for (i = 0; i < n; i++) f[i] = 0.0;
    for (i = 0; i < m->nw; i++) {
        int d = m->cdof[i];
        if (!active || active[i] != 0.0) {
            f[d] = m->kc[i] * y[i] + m->cc[i] * yd[i];
        } else {
            Cm[d * n + d] -= m->cc[i];
            Km[d * n + d] -= m->kc[i];
            f[d] = -m->W[i];
        }
    }
}

/* Newmark step of length h (LinearNewmark.step); state (3n) -> out (3n) */
static int vehicle_step(VbiInstance *inst, const double *state, double h, const double *y,
                        const double *yd, const double *active, double *out) {
    const VbiModel *m = inst->model;
    int n = m->n, i, all = 1;
    double *Cm = inst->work, *Km = Cm + n * n, *f = Km + n * n, *hm = f + n, *hc = hm + n;
    double beta = beta_of(inst), gamma = gamma_of(inst);
    Coefficients co = coefficients(h, beta, gamma);
    const double *u = state, *v = state + n, *a = state + 2 * n;
    for (i = 0; active && i < m->nw; i++) all = all && active[i] != 0.0;
    vehicle_system(m, all ? NULL : active, y, yd, Cm, Km, f);
    for (i = 0; i < n; i++) {
        hm[i] = co.a0 * u[i] + co.a2 * v[i] + co.a3 * a[i];
        hc[i] = co.a1 * u[i] + co.a4 * v[i] + co.a5 * a[i];
    }
    /* rhs = f + M hm + C hc (numpy: f + (M @ hm + C @ hc)) */
    {
        double *t = out;   /* out[0..n) as scratch for M hm + C hc */
        for (i = 0; i < n; i++) t[i] = 0.0;
        matvec_add(m->M, n, hm, t);
        {
            double *tc = out + n;
            for (i = 0; i < n; i++) tc[i] = 0.0;
            matvec_add(Cm, n, hc, tc);
            for (i = 0; i < n; i++) t[i] = f[i] + (t[i] + tc[i]);
        }
    }
    if (all && h == inst->cached_dt && beta == inst->cached_beta && gamma == inst->cached_gamma) {
        lu_solve(inst->lu, n, inst->piv, out);
    } else {
        double *keff = all ? inst->lu : Cm;   /* K + a0 M + a1 C */
        int *piv = all ? inst->piv : (int *)(hc + n);
        for (i = 0; i < n * n; i++) keff[i] = Km[i] + co.a0 * m->M[i] + co.a1 * Cm[i];
        if (all) { inst->cached_dt = h; inst->cached_beta = beta; inst->cached_gamma = gamma; }
        if (lu_factor(keff, n, piv)) {
            if (all) inst->cached_dt = -1.0;
            vbi_log(inst, VBI_ERROR, "singular effective matrix in a step of %.17g s", h);
            return -1;
        }
        lu_solve(keff, n, piv, out);
    }
    for (i = 0; i < n; i++) {
        double a_new = co.a0 * (out[i] - u[i]) - co.a2 * v[i] - co.a3 * a[i];
        out[2 * n + i] = a_new;
        out[n + i] = v[i] + co.dt * ((1.0 - co.gamma) * a[i] + co.gamma * a_new);
    }
    return 0;
}

/* the acceleration from the equation of motion (VehicleContacts.balanced) */
static void vehicle_balanced(VbiInstance *inst, double *state, const double *y, const double *yd,
                             const double *active) {
    const VbiModel *m = inst->model;
    int n = m->n, i;
    double *Cm = inst->work, *Km = Cm + n * n, *f = Km + n * n, *t = f + n;
    vehicle_system(m, active, y, yd, Cm, Km, f);
    for (i = 0; i < n; i++) t[i] = 0.0;
    matvec_add(Cm, n, state + n, t);
    {
        double *k = t + n;
        for (i = 0; i < n; i++) k[i] = 0.0;
        matvec_add(Km, n, state, k);
        for (i = 0; i < n; i++) state[2 * n + i] = f[i] - t[i] - k[i];
    }
    lu_solve(m->lu_M, n, m->piv_M, state + 2 * n);
}

/* per wheel: F on the road, min(S, F) in the air (VehicleContacts.indicators) */
static void vehicle_indicators(const VbiModel *m, const double *state, const double *y,
                               const double *yd, const double *active, double *g) {
    int i, n = m->n;
    for (i = 0; i < m->nw; i++) {
        int d = m->cdof[i];
        double spring = m->W[i] + m->kc[i] * (y[i] - state[d]);
        double force = spring + m->cc[i] * (yd[i] - state[n + d]);
        g[i] = active[i] != 0.0 ? force : (spring < force ? spring : force);
    }
}

typedef struct {
    const double *y0, *yd0, *y1, *yd1;
    double t1;
    double *y, *yd;     /* scratch for inputs(t) */
} Interval;

static void interval_inputs(const VbiModel *m, Interval *iv, double t) {
    double s = (t - 0.0) / (iv->t1 - 0.0);
    int i;
    for (i = 0; i < m->nw; i++) {
        iv->y[i] = iv->y0[i] + s * (iv->y1[i] - iv->y0[i]);
        iv->yd[i] = iv->yd0[i] + s * (iv->yd1[i] - iv->yd0[i]);
    }
}

static int violated(double g, double on, double tol) { return on != 0.0 ? g < -tol : g > tol; }

/* unilateral._root: the fraction of the substep at which wheel i's indicator
 * crosses zero (Illinois regula falsi), 0 or 1 within h_min of an end */
static int located_root(VbiInstance *inst, Interval *iv, const double *state, double tau, double h,
                        const double *active, int i, double g0, double g1, double tol,
                        double h_min, double *theta_out) {
    const VbiModel *m = inst->model;
    double sign = active[i] != 0.0 ? 1.0 : -1.0;
    double a = 0.0, fa = sign * g0, b = 1.0, fb = sign * g1, theta = 1.0;
    double *trial = inst->work + 2 * m->n * m->n + 4 * m->n;   /* beyond vehicle_step's scratch */
    double *g = trial + 3 * m->n;
    int side = 0, it;
    if (fa <= 0.0) { *theta_out = 0.0; return 0; }
    for (it = 0; it < 60; it++) {
        double f;
        theta = (a * fb - b * fa) / (fb - fa);
        if (theta * h <= h_min) { *theta_out = 0.0; return 0; }
        if ((1.0 - theta) * h <= h_min) { *theta_out = 1.0; return 0; }
        interval_inputs(m, iv, tau + theta * h);
        if (vehicle_step(inst, state, theta * h, iv->y, iv->yd, active, trial)) return -1;
        interval_inputs(m, iv, tau + theta * h);
        vehicle_indicators(m, trial, iv->y, iv->yd, active, g);
        f = sign * g[i];
        if (fabs(f) <= tol || (b - a) * h <= h_min) break;
        if (f > 0.0) {
            a = theta; fa = f;
            if (side == 1) fb *= 0.5;
            side = 1;
        } else {
            b = theta; fb = f;
            if (side == -1) fa *= 0.5;
            side = -1;
        }
    }
    *theta_out = theta < 0.0 ? 0.0 : theta > 1.0 ? 1.0 : theta;
    return 0;
}

/* unilateral.located_step over [0, dt] on the interval's inputs; state in place */
static int located_step(VbiInstance *inst, Interval *iv, double *state, double *active) {
    const VbiModel *m = inst->model;
    int n = m->n, nw = m->nw, pass, i;
    double dt = iv->t1, tau = 0.0, h_min = MIN_SUBSTEP * dt;
    double *trial = (double *)malloc(sizeof(double) * (size_t)(3 * n * 2 + 6 * nw));
    double *next = trial + 3 * n, *g0 = next + 3 * n, *g1 = g0 + nw, *bad = g1 + nw;
    double *flip = bad + nw, *tol = flip + nw, *ind = tol + nw;
    int status = 0;
    if (!trial) return -1;
    for (i = 0; i < nw; i++) tol[i] = EVENT_TOLERANCE * m->W[i];
    for (pass = 0; pass < MAX_EVENTS_PER_STEP * nw + 1; pass++) {
        double h = dt - tau, best = -1.0, t_sw;
        int any = 0, first = -1;
        if (h <= h_min) goto done;
        if (vehicle_step(inst, state, h, iv->y1, iv->yd1, active, trial)) { status = -1; goto done; }
        vehicle_indicators(m, trial, iv->y1, iv->yd1, active, g1);
        for (i = 0; i < nw; i++) { bad[i] = violated(g1[i], active[i], tol[i]); any |= bad[i] != 0.0; }
        if (!any) { memcpy(state, trial, sizeof(double) * (size_t)(3 * n)); goto done; }
        interval_inputs(m, iv, tau);
        vehicle_indicators(m, state, iv->y, iv->yd, active, g0);
        for (i = 0; i < nw; i++) {
            double theta;
            if (bad[i] == 0.0) continue;
            if (located_root(inst, iv, state, tau, h, active, i, g0[i], g1[i], tol[i], h_min,
                             &theta)) { status = -1; goto done; }
            if (first < 0 || theta < best) { best = theta; first = i; }
        }
        if ((1.0 - best) * h <= h_min) {
            t_sw = dt;
            memcpy(iv->y, iv->y1, sizeof(double) * (size_t)nw);
            memcpy(iv->yd, iv->yd1, sizeof(double) * (size_t)nw);
            memcpy(state, trial, sizeof(double) * (size_t)(3 * n));
        } else if (best * h > h_min) {
            t_sw = tau + best * h;
            interval_inputs(m, iv, t_sw);
            if (vehicle_step(inst, state, best * h, iv->y, iv->yd, active, next)) { status = -1; goto done; }
            memcpy(state, next, sizeof(double) * (size_t)(3 * n));
            interval_inputs(m, iv, t_sw);
        } else {
            t_sw = tau;
            interval_inputs(m, iv, tau);
        }
        vehicle_indicators(m, state, iv->y, iv->yd, active, ind);
        for (i = 0; i < nw; i++)
            flip[i] = (active[i] != 0.0 ? ind[i] <= tol[i] : ind[i] >= -tol[i]) && bad[i] != 0.0;
        flip[first] = 1.0;
        for (i = 0; i < nw; i++)
            if (flip[i] != 0.0) {
                vbi_log(inst, VBI_OK, "wheel %d: %s within the step", i + 1,
                        active[i] != 0.0 ? "lift-off" : "touchdown");
                active[i] = active[i] != 0.0 ? 0.0 : 1.0;
            }
        vehicle_balanced(inst, state, iv->y, iv->yd, active);
        tau = t_sw;
    }
    vbi_log(inst, VBI_ERROR, "unilateral contact: more than %d switches per wheel in one step "
            "(chatter); use a smaller communication step", MAX_EVENTS_PER_STEP);
    status = -1;
done:
    free(trial);
    return status;
}

static void vehicle_start(VbiInstance *inst) {
    const VbiModel *m = inst->model;
    int n = m->n, i;
    double *x = xstate(inst), *y = inst->work, *yd = y + m->nw, *f = yd + m->nw, *k = f + n;
    vehicle_inputs(inst, 1.0, y, yd);
    for (i = 0; i < n; i++) f[i] = 0.0;
    for (i = 0; i < m->nw; i++) f[m->cdof[i]] = m->kc[i] * y[i] + m->cc[i] * yd[i];
    memcpy(x, f, sizeof(double) * (size_t)n);
    lu_solve(m->lu_K, n, m->piv_K, x);                     /* u0 = K^-1 f0 */
    for (i = 0; i < n; i++) { x[n + i] = 0.0; k[i] = 0.0; }
    matvec_add(m->K, n, x, k);
    for (i = 0; i < n; i++) x[2 * n + i] = f[i] - k[i];
    lu_solve(m->lu_M, n, m->piv_M, x + 2 * n);             /* a0 = M^-1 (f0 - K u0) */
    for (i = 0; i < m->nw; i++) {
        active_flags(inst)[i] = 1.0;
        w_previous(inst)[i] = y[i];
        w_previous(inst)[m->nw + i] = yd[i];
    }
}

static int vehicle_substep(VbiInstance *inst, double fraction, double dt) {
    const VbiModel *m = inst->model;
    int n = m->n, nw = m->nw, i, status = 0;
    double *buffer = (double *)malloc(sizeof(double) * (size_t)(4 * nw + 3 * n + 2 * nw));
    double *y = buffer, *yd = y + nw, *trial = yd + nw, *g = trial + 3 * n;
    double *x = xstate(inst), *active = active_flags(inst), *wp = w_previous(inst);
    int unilateral = value_of(inst, R_UNILATERAL, 0) != 0.0, all = 1, pulls = 0;
    if (!buffer) return -1;
    vehicle_inputs(inst, fraction, y, yd);
    for (i = 0; i < nw; i++) all = all && active[i] != 0.0;
    if (!unilateral || all) {
        status = vehicle_step(inst, x, dt, y, yd, NULL, trial);
        if (!status && unilateral) {
            vehicle_indicators(m, trial, y, yd, active, g);
            for (i = 0; i < nw; i++) pulls |= g[i] < -EVENT_TOLERANCE * m->W[i];
        }
        if (!status && !pulls) memcpy(x, trial, sizeof(double) * (size_t)(3 * n));
    }
    if (!status && unilateral && (!all || pulls)) {
        Interval iv;
        iv.y0 = wp; iv.yd0 = wp + nw; iv.y1 = y; iv.yd1 = yd; iv.t1 = dt;
        iv.y = g; iv.yd = g + nw;
        status = located_step(inst, &iv, x, active);
    }
    if (!status)
        for (i = 0; i < nw; i++) { wp[i] = y[i]; wp[nw + i] = yd[i]; }
    free(buffer);
    return status;
}

static double vehicle_output(VbiInstance *inst, const VbiVariable *v) {
    const VbiModel *m = inst->model;
    double *x = xstate(inst);
    int i = v->index;
    switch (v->role) {
    case R_OUT_POSITION: {
        double x0 = value_of(inst, R_X0, 0), t = inst->dyn[D_TIME] - inst->dyn[D_T0];
        if (m->halfcar) {
            double front = x0 + value_of(inst, R_SPEED, 0) * t;
            return i == 0 ? front : front - m->half_ab[0] - m->half_ab[1];
        } else {
            double d = value_of(inst, R_DIRECTION, 0);
            double front = x0 + d * value_of(inst, R_SPEED, 0) * t;
            return front + (-d * m->offset[i]);
        }
    }
    case R_OUT_FORCE: {
        double *y = inst->work, *yd = y + m->nw, spring;
        int d = m->cdof[i];
        if (active_flags(inst)[i] == 0.0) return 0.0;
        vehicle_inputs(inst, 1.0, y, yd);
        spring = m->W[i] + m->kc[i] * (y[i] - x[d]);
        return spring + m->cc[i] * (yd[i] - x[m->n + d]);
    }
    case R_OUT_CONTACT: return active_flags(inst)[i];
    case R_OUT_DOF: return x[i];
    case R_OUT_BODY_ACC: return x[2 * m->n];
    default: return 0.0;
    }
}

/* ------------------------------------------------------------- the bridge */
/* element, local coordinate, length and on-deck flag of x (element_coordinates) */
static int element_of(const VbiModel *m, double x, int *e, double *xi, double *le) {
    int on = x >= 0.0 && x <= m->span;
    double xc = x < 0.0 ? 0.0 : x > m->span ? m->span : x;
    if (m->uniform) {
        double k;
        *le = m->span / m->ne;
        k = py_floordiv(xc, *le);
        *e = (int)k < m->ne - 1 ? (int)k : m->ne - 1;
        *xi = xc / *le - *e;
    } else {
        int lo = 0, hi = m->ne + 1;           /* searchsorted(nodes, xc, "right") */
        while (lo < hi) {
            int mid = (lo + hi) / 2;
            if (m->nodes[mid] <= xc) lo = mid + 1; else hi = mid;
        }
        *e = lo - 1;
        if (*e < 0) *e = 0;
        if (*e > m->ne - 1) *e = m->ne - 1;
        *le = m->nodes[*e + 1] - m->nodes[*e];
        *xi = (xc - m->nodes[*e]) / *le;
    }
    return on;
}

static void hermite(double xi, double le, double *nf, double *dn) {
    double x2 = xi * xi, x3 = x2 * xi;
    nf[0] = 1.0 - 3.0 * x2 + 2.0 * x3;
    nf[1] = le * (xi - 2.0 * x2 + x3);
    nf[2] = 3.0 * x2 - 2.0 * x3;
    nf[3] = le * (x3 - x2);
    dn[0] = (6.0 * x2 - 6.0 * xi) / le;
    dn[1] = 1.0 - 4.0 * xi + 3.0 * x2;
    dn[2] = (6.0 * xi - 6.0 * x2) / le;
    dn[3] = 3.0 * x2 - 2.0 * xi;
}

/* (K,) Hermite interpolation of a nodal table (2 (ne + 1), K) at x, or its slope */
static void interpolate_table(const VbiModel *m, const double *table, int K, double x,
                              int derivative, double *out) {
    int e, k, j;
    double xi, le, nf[4], dn[4];
    int on = element_of(m, x, &e, &xi, &le);
    hermite(xi, le, nf, dn);
    for (k = 0; k < K; k++) {
        double s = 0.0;
        if (on)
            for (j = 0; j < 4; j++) s += (derivative ? dn[j] : nf[j]) * table[(2 * e + j) * K + k];
        out[k] = on ? s : 0.0;
    }
}

/* the shapes at the current position inputs (interpolated at `fraction`) */
static void bridge_shapes(VbiInstance *inst, double fraction) {
    const VbiModel *m = inst->model;
    int i;
    for (i = 0; i < m->np; i++)
        interpolate_table(m, m->nodal, m->N, input_at(inst, R_IN_POSITION, i, fraction), 0,
                          inst->shapes + i * m->N);
}

static void bridge_load(VbiInstance *inst, double fraction, double *p) {
    const VbiModel *m = inst->model;
    int n, i;
    bridge_shapes(inst, fraction);
    for (n = 0; n < m->N; n++) {
        double s = 0.0;
        for (i = 0; i < m->np; i++) s += input_at(inst, R_IN_FORCE, i, fraction) * inst->shapes[i * m->N + n];
        p[n] = -s;
    }
}

static void bridge_start(VbiInstance *inst) {
    const VbiModel *m = inst->model;
    int n, N = m->N;
    double *x = xstate(inst), *p = inst->work;
    bridge_load(inst, 1.0, p);
    for (n = 0; n < N; n++) {
        double w2 = m->omega[n] * m->omega[n];
        x[n] = p[n] / w2;
        x[N + n] = 0.0;
        x[2 * N + n] = p[n] - w2 * x[n];
    }
}

static void bridge_substep(VbiInstance *inst, double fraction, double dt) {
    const VbiModel *m = inst->model;
    int n, N = m->N;
    double *x = xstate(inst), *p = inst->work;
    Coefficients co = coefficients(dt, beta_of(inst), gamma_of(inst));
    bridge_load(inst, fraction, p);
    int settable = m->role_n[R_DAMPING_RATIO] > 0;
    double zeta = value_of(inst, R_DAMPING_RATIO, 0);
    for (n = 0; n < N; n++) {
        double w = m->omega[n], c = 2.0 * (settable ? zeta : m->zeta[n]) * w, k = w * w;
        double u = x[n], v = x[N + n], a = x[2 * N + n];
        double keff = k + co.a0 * 1.0 + co.a1 * c;
        double rhs = p[n] + (1.0 * (co.a0 * u + co.a2 * v + co.a3 * a)
                             + c * (co.a1 * u + co.a4 * v + co.a5 * a));
        double u_new = rhs / keff;
        double a_new = co.a0 * (u_new - u) - co.a2 * v - co.a3 * a;
        x[n] = u_new;
        x[N + n] = v + co.dt * ((1.0 - co.gamma) * a + co.gamma * a_new);
        x[2 * N + n] = a_new;
    }
}

/* load effect k: E_n q + sum_i F_i (G(x_i) + sum_n E_n phi_n(x_i) / omega_n^2) */
static double bridge_effect(VbiInstance *inst, int k) {
    const VbiModel *m = inst->model;
    int n, i, N = m->N;
    double *x = xstate(inst), e = 0.0;
    for (n = 0; n < N; n++) e += m->modal[k * N + n] * x[n];
    if (!m->corrected) return e;
    bridge_shapes(inst, 1.0);
    for (i = 0; i < m->np; i++) {
        double pos = value_of(inst, R_IN_POSITION, i), force = value_of(inst, R_IN_FORCE, i);
        double g = 0.0, s = 0.0, xi, le, nf[4], dn[4];
        int el, on = element_of(m, pos, &el, &xi, &le), j;
        hermite(xi, le, nf, dn);
        if (on) {
            for (j = 0; j < 4; j++) g += nf[j] * m->adjoint[(2 * el + j) * m->neff + k];
            g = -g;
            if (m->own_element[k] >= 0 && el == m->own_element[k])
                g += m->own_sign[k] * nf[m->own_dof[k]];
        }
        for (n = 0; n < N; n++)
            s += inst->shapes[i * N + n] / (m->omega[n] * m->omega[n]) * m->modal[k * N + n];
        e += force * (g + s);
    }
    return e;
}

static double bridge_output(VbiInstance *inst, const VbiVariable *v) {
    const VbiModel *m = inst->model;
    double *x = xstate(inst), *phi = inst->work, s = 0.0;
    int n, N = m->N;
    switch (v->role) {
    case R_OUT_DEFLECTION:
    case R_OUT_DECK_RATE:
    case R_OUT_DECK_SLOPE:
        interpolate_table(m, m->nodal, N, value_of(inst, R_IN_POSITION, v->index),
                          v->role == R_OUT_DECK_SLOPE, phi);
        for (n = 0; n < N; n++) s += phi[n] * x[(v->role == R_OUT_DECK_RATE ? N : 0) + n];
        return s;
    case R_OUT_MIDSPAN:
        for (n = 0; n < N; n++) s += m->midshape[n] * x[n];
        return s;
    case R_OUT_EFFECT: return bridge_effect(inst, v->index);
    default: return 0.0;
    }
}

/* ------------------------------------------------------------- the road */
static double road_output(VbiInstance *inst, const VbiVariable *v) {
    const VbiModel *m = inst->model;
    const double *xs = m->xs;
    int ns = m->ns, lo, hi, i;
    double x = value_of(inst, R_IN_POSITION, v->index), slope;
    if (m->period > 0.0) {
        x = xs[0] + np_mod(x - xs[0], m->period);
        if (x >= xs[ns - 1]) x = xs[0];
    } else {
        x = x < xs[0] ? xs[0] : x > xs[ns - 2] ? xs[ns - 2] : x;
    }
    lo = 0; hi = ns;
    while (lo < hi) { int mid = (lo + hi) / 2; if (xs[mid] <= x) lo = mid + 1; else hi = mid; }
    i = lo - 1;
    if (i < 0) i = 0;
    if (i > ns - 2) i = ns - 2;
    slope = m->samples[i + 1];
    slope -= m->samples[i];
    slope /= xs[i + 1] - xs[i];
    if (v->role == R_OUT_SLOPE) return slope;
    return slope * (x - xs[i]) + m->samples[i];
}

/* ------------------------------------------------------------ get and set */
static void start(VbiInstance *inst) {
    if (inst->model->kind == VBI_VEHICLE) vehicle_start(inst);
    else if (inst->model->kind == VBI_BRIDGE) bridge_start(inst);
    inst->dyn[D_STARTED] = 1.0;
}

VbiStatus vbi_get_real(VbiInstance *inst, unsigned int vr, double *value) {
    const VbiVariable *v = vbi_variable(inst, vr);
    if (!v || v->type != T_REAL) {
        vbi_log(inst, VBI_ERROR, "value reference %u is not a Real variable of %s", vr,
                inst->model->identifier);
        return VBI_ERROR;
    }
    if (v->kind != K_OUTPUT) { *value = values(inst)[vr]; return VBI_OK; }
    if (inst->state & (ST_INSTANTIATED | ST_INIT)) {
        /* before the step mode: the start from the current parameters and inputs
           (NaN while a parameter is invalid) */
        if (check_parameters(inst, 0)) { *value = NAN; return VBI_OK; }
        start(inst);
    }
    switch (inst->model->kind) {
    case VBI_VEHICLE: *value = vehicle_output(inst, v); break;
    case VBI_BRIDGE: *value = bridge_output(inst, v); break;
    default: *value = road_output(inst, v); break;
    }
    return VBI_OK;
}

static VbiStatus settable(VbiInstance *inst, const VbiVariable *v, unsigned int vr, int type) {
    if (!v || v->type != type) {
        static const char *names[] = {"Real", "Integer", "Boolean", "String"};
        vbi_log(inst, VBI_ERROR, "value reference %u is not a %s variable of %s", vr,
                names[type], inst->model->identifier);
        return VBI_ERROR;
    }
    if (v->kind == K_OUTPUT) {
        vbi_log(inst, VBI_ERROR, "%s is an output: it cannot be set", v->name);
        return VBI_ERROR;
    }
    if (v->kind == K_PARAM && !(inst->state & (ST_INSTANTIATED | ST_INIT))) {
        vbi_log(inst, VBI_ERROR, "parameter %s is fixed: it cannot be set after initialisation",
                v->name);
        return VBI_ERROR;
    }
    return VBI_OK;
}

VbiStatus vbi_set_real(VbiInstance *inst, unsigned int vr, double value) {
    const VbiVariable *v = vbi_variable(inst, vr);
    VbiStatus s = settable(inst, v, vr, T_REAL);
    if (s != VBI_OK) return s;
    if (!isfinite(value)) {
        vbi_log(inst, VBI_ERROR, "%s '%s': %s = %g refused: not finite", inst->model->identifier,
                inst->instance_name, v->name, value);
        return VBI_ERROR;
    }
    values(inst)[vr] = value;
    return VBI_OK;
}

VbiStatus vbi_set_int(VbiInstance *inst, unsigned int vr, int value, int type) {
    const VbiVariable *v = vbi_variable(inst, vr);
    VbiStatus s = settable(inst, v, vr, type);
    if (s != VBI_OK) return s;
    values(inst)[vr] = type == T_BOOL ? (value != 0) : (double)value;
    return VBI_OK;
}

VbiStatus vbi_set_string(VbiInstance *inst, unsigned int vr, const char *value) {
    const VbiVariable *v = vbi_variable(inst, vr);
    VbiStatus s = settable(inst, v, vr, T_STRING);
    if (s != VBI_OK) return s;
    if (!value) {
        vbi_log(inst, VBI_ERROR, "%s: a null string", v->name);
        return VBI_ERROR;
    }
    free(inst->strings[vr]);
    inst->strings[vr] = dup_string(value);
    return VBI_OK;
}

VbiStatus vbi_get_int(VbiInstance *inst, unsigned int vr, int *value, int type) {
    const VbiVariable *v = vbi_variable(inst, vr);
    if (!v || v->type != type) {
        vbi_log(inst, VBI_ERROR, "value reference %u is not an %s variable of %s", vr,
                type == T_BOOL ? "Boolean" : "Integer", inst->model->identifier);
        return VBI_ERROR;
    }
    *value = (int)values(inst)[vr];
    return VBI_OK;
}

VbiStatus vbi_get_string(VbiInstance *inst, unsigned int vr, const char **value) {
    const VbiVariable *v = vbi_variable(inst, vr);
    if (!v || v->type != T_STRING) {
        vbi_log(inst, VBI_ERROR, "value reference %u is not a String variable of %s", vr,
                inst->model->identifier);
        return VBI_ERROR;
    }
    *value = inst->strings[vr];
    return VBI_OK;
}

/* ----------------------------------------------------------- the time axis */
void vbi_setup(VbiInstance *inst, double start_time) {
    inst->dyn[D_T0] = start_time;
    inst->dyn[D_TIME] = start_time;
}

VbiStatus vbi_exit_initialization(VbiInstance *inst) {
    const VbiModel *m = inst->model;
    int i;
    if (check_parameters(inst, 1)) return VBI_ERROR;
    inst->dyn[D_TIME] = inst->dyn[D_T0];
    start(inst);
    for (i = 0; i < m->nv; i++) previous(inst)[i] = values(inst)[i];
    return VBI_OK;
}

VbiStatus vbi_do_step(VbiInstance *inst, double t, double h) {
    const VbiModel *m = inst->model;
    double now = inst->dyn[D_TIME], scale;
    int substeps, k, i;
    if (!(isfinite(h) && h > 0.0)) {
        vbi_log(inst, VBI_ERROR, "DoStep: step size %.17g s must be positive", h);
        return VBI_REFUSED;
    }
    scale = fabs(t) > h ? fabs(t) : h;
    if (scale < 1.0) scale = 1.0;
    if (!isfinite(t) || fabs(t - now) > 1e-9 * scale) {
        vbi_log(inst, VBI_ERROR, "DoStep: communication point %.17g s does not match the FMU "
                "time %.17g s", t, now);
        return VBI_REFUSED;
    }
    for (i = 0; i < m->nv; i++)
        if (m->vars[i].kind == K_INPUT && !isfinite(values(inst)[i])) {
            vbi_log(inst, VBI_ERROR, "DoStep at t = %.17g s: input %s = %g is not finite", t,
                    m->vars[i].name, values(inst)[i]);
            return VBI_REFUSED;
        }
    substeps = m->role_n[R_SUBSTEPS] ? (int)value_of(inst, R_SUBSTEPS, 0) : 1;
    for (k = 1; k <= substeps; k++) {
        double fraction = (double)k / (double)substeps, dt = h / substeps;
        if (m->kind == VBI_VEHICLE) {
            if (vehicle_substep(inst, fraction, dt)) {
                vbi_log(inst, VBI_ERROR, "DoStep at t = %.17g s failed", t);
                return VBI_ERROR;
            }
        } else if (m->kind == VBI_BRIDGE) {
            bridge_substep(inst, fraction, dt);
        }
    }
    inst->dyn[D_TIME] = t + h;
    for (i = 0; i < m->nv; i++) previous(inst)[i] = values(inst)[i];
    return VBI_OK;
}

/* ------------------------------------------------------------ FMU state */
VbiSaved *vbi_get_state(VbiInstance *inst, VbiSaved *reuse) {
    VbiSaved *s = reuse;
    if (!s) {
        s = (VbiSaved *)calloc(1, sizeof *s);
        if (!s) return NULL;
        s->n = inst->n_dyn;
        s->dyn = (double *)malloc(inst->n_dyn * sizeof(double));
        if (!s->dyn) { free(s); return NULL; }
    }
    if (s->n != inst->n_dyn) return NULL;
    memcpy(s->dyn, inst->dyn, inst->n_dyn * sizeof(double));
    return s;
}

VbiStatus vbi_set_state(VbiInstance *inst, const VbiSaved *saved) {
    if (!saved || saved->n != inst->n_dyn) {
        vbi_log(inst, VBI_ERROR, "an FMU state of another model cannot be set on %s",
                inst->model->identifier);
        return VBI_ERROR;
    }
    memcpy(inst->dyn, saved->dyn, inst->n_dyn * sizeof(double));
    return VBI_OK;
}

void vbi_free_state(VbiSaved *saved) {
    if (!saved) return;
    free(saved->dyn);
    free(saved);
}

#define MAGIC "VBINATV1"

size_t vbi_serialized_size(const VbiInstance *inst) {
    return 8 + sizeof(uint64_t) + inst->n_dyn * sizeof(double);
}

VbiStatus vbi_serialize(VbiInstance *inst, const VbiSaved *saved, char *out, size_t size) {
    uint64_t n = saved ? (uint64_t)saved->n : 0;
    if (!saved || saved->n != inst->n_dyn || size < vbi_serialized_size(inst)) {
        vbi_log(inst, VBI_ERROR, "SerializeFMUstate: bad state or buffer size %lu",
                (unsigned long)size);
        return VBI_ERROR;
    }
    memcpy(out, MAGIC, 8);
    memcpy(out + 8, &n, sizeof n);
    memcpy(out + 16, saved->dyn, saved->n * sizeof(double));
    return VBI_OK;
}

VbiSaved *vbi_deserialize(VbiInstance *inst, const char *data, size_t size) {
    uint64_t n;
    VbiSaved *s;
    if (!data || size != vbi_serialized_size(inst) || memcmp(data, MAGIC, 8) != 0) {
        vbi_log(inst, VBI_ERROR, "DeSerializeFMUstate: not a serialized state of %s",
                inst->model->identifier);
        return NULL;
    }
    memcpy(&n, data + 8, sizeof n);
    if (n != inst->n_dyn) {
        vbi_log(inst, VBI_ERROR, "DeSerializeFMUstate: a state of another model");
        return NULL;
    }
    s = (VbiSaved *)calloc(1, sizeof *s);
    if (!s) return NULL;
    s->n = inst->n_dyn;
    s->dyn = (double *)malloc(s->n * sizeof(double));
    if (!s->dyn) { free(s); return NULL; }
    memcpy(s->dyn, data + 16, s->n * sizeof(double));
    return s;
}

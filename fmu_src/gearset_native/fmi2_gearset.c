/* The FMI 2.0 Co-Simulation API of the native gear-set FMU.
 *
 * Only the API lives here: instances, their life cycle, get/set by value reference, FMU states,
 * the logger. Every equation, the set-up's result and the statistics come from the model
 * compiled ahead of time from the numba source (gearset.stepper through gearset_native.exports)
 * and from the set-up image the build wrote into resources/gearset.bin: the two arenas after
 * assembly and statics, and the variable table (what each value reference reads or writes).
 *
 * An instance owns its arenas, so any number of instances run in one process and on as many
 * threads as the host likes (no global state but the thread-local runtime-error flag).
 */
#define __USE_MINGW_ANSI_STDIO 1 /* C99 printf on Windows too: %zu, %.17g as on linux */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "gearset_arena.h" /* generated from gearset.arena's table: control indices, statuses */

/* the compiled model (gearset_native.exports) and numba's runtime stubs (numba_runtime.c) */
#include "gearset_native.h"

/* --- the set-up image (written by gearset_native.image) ------------------------------------- */
#define IMAGE_MAGIC "GEARNAT1"
#define STATE_MAGIC "GEARSTA1"
#define HASH_SIZE 64
#define GUID_SIZE 64

enum { T_REAL = 0, T_INTEGER = 1, T_BOOLEAN = 2, T_STRING = 3, N_TYPES = 4 };
/* what a value reference refers to */
enum { K_CONSTANT = 0, K_INPUT = 1, K_ARENA = 2, K_MODEL_HASH = 3, K_STATUS = 4 };

typedef struct {
    int64_t vr;
    int32_t type, kind;
    int64_t index;     /* K_INPUT: input number; K_ARENA: float arena index */
    double value;      /* K_CONSTANT, numeric */
    int64_t text;      /* K_CONSTANT, String: offset into the string table */
    int64_t name;      /* offset of the variable's name */
} Variable;

typedef struct {
    char state_hash[HASH_SIZE + 1]; /* the code and the set-up: a saved state must carry it */
    char code_hash[HASH_SIZE + 1];  /* the model_hash output */
    char guid[GUID_SIZE + 1];
    int64_t n_reals, n_ints, n_vars, n_text;
    double *reals;
    int64_t *ints;
    Variable *vars;
    char *text;
    int64_t *by_vr[N_TYPES]; /* value reference -> variable, -1 where none */
    int64_t n_vr[N_TYPES];
    int64_t input_var[GEARSET_N_INPUTS]; /* input k -> its variable */
} Image;

typedef enum { M_INSTANTIATED, M_INITIALIZATION, M_STEP, M_TERMINATED, M_ERROR } Mode;

/* log categories, as declared in the modelDescription */
static const char *CATEGORIES[] = {"logStatusWarning", "logStatusDiscard", "logStatusError",
                                   "logStatusFatal", "logAll"};
#define N_CATEGORIES 5

typedef struct {
    fmi2CallbackFunctions cb;
    char *name;
    int logging_on;
    int category_on[N_CATEGORIES];
    Image image;
    double *reals;
    int64_t *ints;
    double inputs[GEARSET_N_INPUTS];
    Mode mode;
    double start_time;
    int fresh; /* the arenas hold the initialisation of the values as set (Initialization Mode) */
    char status[2048];
} Instance;

typedef struct {
    char state_hash[HASH_SIZE + 1];
    int64_t n_reals, n_ints; /* the arenas' sizes: a state is only ever copied into its own kind */
    Mode mode;
    double start_time;
    int fresh;
    double inputs[GEARSET_N_INPUTS];
    double *reals;
    int64_t *ints;
} State;

/* --- logging ---------------------------------------------------------------------------------- */
static int category_of(fmi2Status status) {
    switch (status) {
    case fmi2Warning: return 0;
    case fmi2Discard: return 1;
    case fmi2Error: return 2;
    case fmi2Fatal: return 3;
    default: return 4;
    }
}

static void log_msg(Instance *c, fmi2Status status, const char *fmt, ...) {
    char text[2048];
    if (c == NULL)
        return;
    va_list args;
    va_start(args, fmt);
    vsnprintf(text, sizeof text, fmt, args);
    va_end(args);
    int category = category_of(status);
    /* problems are always reported; everything else when the master asked for it */
    int wanted = status >= fmi2Warning || (c->logging_on && (c->category_on[category] || c->category_on[4]));
    if (wanted && c->cb.logger) {
        /* the message is the format (loggers that cannot read varargs, such as ctypes
         * callbacks, print it as it is), so its own '%' are doubled */
        char escaped[2 * sizeof text];
        size_t k = 0;
        for (const char *p = text; *p && k + 2 < sizeof escaped; p++) {
            escaped[k++] = *p;
            if (*p == '%')
                escaped[k++] = '%';
        }
        escaped[k] = 0;
        c->cb.logger(c->cb.componentEnvironment, c->name, status, CATEGORIES[category], escaped);
    }
    if (status >= fmi2Error)
        snprintf(c->status, sizeof c->status, "%s", text);
}

/* A call in the wrong state is the master's mistake: an error, logged, nothing changed. */
static int allowed(Instance *c, const char *call, int modes) {
    if (modes & (1 << c->mode))
        return 1;
    static const char *names[] = {"instantiated", "initialization mode", "step mode", "terminated",
                                  "error"};
    log_msg(c, fmi2Error, "%s is not allowed in %s", call, names[c->mode]);
    return 0;
}
#define IN(m) (1 << (m))
#define ANY_BUT_ERROR (IN(M_INSTANTIATED) | IN(M_INITIALIZATION) | IN(M_STEP) | IN(M_TERMINATED))

/* --- the image -------------------------------------------------------------------------------- */
static void image_free(Image *im, const fmi2CallbackFunctions *cb) {
    cb->freeMemory(im->reals);
    cb->freeMemory(im->ints);
    cb->freeMemory(im->vars);
    cb->freeMemory(im->text);
    for (int t = 0; t < N_TYPES; t++)
        cb->freeMemory(im->by_vr[t]);
    memset(im, 0, sizeof *im);
}

typedef struct {
    const unsigned char *data;
    size_t size, at;
    int ok;
} Reader;

static void take(Reader *r, void *out, size_t n) {
    if (!r->ok || r->size - r->at < n) {
        r->ok = 0;
        memset(out, 0, n);
        return;
    }
    memcpy(out, r->data + r->at, n);
    r->at += n;
}

static void *take_array(Reader *r, int64_t count, size_t item, const fmi2CallbackFunctions *cb) {
    if (!r->ok || count < 0 || (uint64_t)count > (r->size - r->at) / item) {
        r->ok = 0;
        return NULL;
    }
    void *out = cb->allocateMemory((size_t)count + 1, item);
    if (out == NULL) {
        r->ok = 0;
        return NULL;
    }
    take(r, out, (size_t)count * item);
    return out;
}

/* The file's bytes parsed into ``im``; a message (and nothing allocated) if they do not fit. */
static const char *image_parse(Image *im, const unsigned char *data, size_t size,
                               const fmi2CallbackFunctions *cb) {
    Reader r = {data, size, 0, 1};
    char magic[8];
    uint32_t version[2];
    memset(im, 0, sizeof *im);
    take(&r, magic, 8);
    if (!r.ok || memcmp(magic, IMAGE_MAGIC, 8) != 0)
        return "resources/gearset.bin is not a gear-set set-up image";
    take(&r, version, sizeof version);
    if (version[0] != 1)
        return "resources/gearset.bin has another format version";
    take(&r, im->state_hash, HASH_SIZE);
    take(&r, im->code_hash, HASH_SIZE);
    take(&r, im->guid, GUID_SIZE);
    take(&r, &im->n_reals, 8);
    take(&r, &im->n_ints, 8);
    take(&r, &im->n_vars, 8);
    take(&r, &im->n_text, 8);
    im->reals = take_array(&r, im->n_reals, sizeof(double), cb);
    im->ints = take_array(&r, im->n_ints, sizeof(int64_t), cb);
    im->vars = take_array(&r, im->n_vars, sizeof(Variable), cb);
    im->text = take_array(&r, im->n_text, 1, cb);
    if (!r.ok || r.at != r.size || im->n_text < 1 || im->text[im->n_text - 1] != 0) {
        image_free(im, cb);
        return "resources/gearset.bin is truncated or corrupt";
    }
    for (int k = 0; k < GEARSET_N_INPUTS; k++)
        im->input_var[k] = -1;
    for (int64_t i = 0; i < im->n_vars; i++) {
        Variable *v = &im->vars[i];
        if (v->type < 0 || v->type >= N_TYPES || v->vr < 0 || v->name < 0 || v->name >= im->n_text ||
            v->text < 0 || v->text >= im->n_text ||
            (v->kind == K_ARENA && (v->index < 0 || v->index >= im->n_reals)) ||
            (v->kind == K_INPUT && (v->index < 0 || v->index >= GEARSET_N_INPUTS))) {
            image_free(im, cb);
            return "resources/gearset.bin has a variable that does not fit its arenas";
        }
        if (v->vr + 1 > im->n_vr[v->type])
            im->n_vr[v->type] = v->vr + 1;
        if (v->kind == K_INPUT)
            im->input_var[v->index] = i;
    }
    for (int t = 0; t < N_TYPES; t++) {
        im->by_vr[t] = cb->allocateMemory((size_t)im->n_vr[t] + 1, sizeof(int64_t));
        for (int64_t j = 0; j < im->n_vr[t]; j++)
            im->by_vr[t][j] = -1;
    }
    for (int64_t i = 0; i < im->n_vars; i++)
        im->by_vr[im->vars[i].type][im->vars[i].vr] = i;
    return NULL;
}

static int hex_value(char ch) {
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
    return -1;
}

/* The file system path of resources/gearset.bin from the fmuResourceLocation URI. */
static char *image_path(const char *location, const fmi2CallbackFunctions *cb) {
    const char *p = location;
    if (strncmp(p, "file://", 7) == 0) {
        p += 7;
        if (strncmp(p, "localhost/", 10) == 0)
            p += 9;
    } else if (strncmp(p, "file:", 5) == 0) {
        p += 5;
    }
#ifdef _WIN32
    if (p[0] == '/' && p[1] && p[2] == ':')
        p++; /* file:///C:/... */
#endif
    size_t n = strlen(p);
    char *path = cb->allocateMemory(n + 32, 1);
    if (path == NULL)
        return NULL;
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        int hi, lo;
        if (p[i] == '%' && i + 2 < n + 1 && (hi = hex_value(p[i + 1])) >= 0 && (lo = hex_value(p[i + 2])) >= 0) {
            path[k++] = (char)(16 * hi + lo);
            i += 2;
        } else {
            path[k++] = p[i];
        }
    }
    while (k > 0 && (path[k - 1] == '/' || path[k - 1] == '\\'))
        k--;
    strcpy(path + k, "/gearset.bin");
    return path;
}

static const char *image_load(Image *im, const char *location, const fmi2CallbackFunctions *cb) {
    static const char *no_file = "cannot read resources/gearset.bin (fmuResourceLocation wrong?)";
    if (location == NULL)
        return "no fmuResourceLocation: the set-up image in resources/ cannot be found";
    char *path = image_path(location, cb);
    if (path == NULL)
        return "out of memory";
    FILE *f = fopen(path, "rb");
    cb->freeMemory(path);
    if (f == NULL)
        return no_file;
    unsigned char *data = NULL;
    size_t size = 0, capacity = 0, got;
    do {
        if (size == capacity) {
            capacity = capacity ? 2 * capacity : 1 << 16;
            unsigned char *grown = realloc(data, capacity);
            if (grown == NULL) {
                free(data);
                fclose(f);
                return "out of memory";
            }
            data = grown;
        }
        got = fread(data + size, 1, capacity - size, f);
        size += got;
    } while (got > 0);
    fclose(f);
    const char *problem = image_parse(im, data, size, cb);
    free(data);
    return problem;
}

/* --- the arenas ------------------------------------------------------------------------------- */
static int runtime_ok(Instance *c, const char *call) {
    if (!gearset_runtime_failed())
        return 1;
    gearset_runtime_clear();
    c->mode = M_ERROR;
    log_msg(c, fmi2Error, "%s: the compiled model took an error path; the instance is unusable", call);
    return 0;
}

/* The arenas as initialisation leaves them with the inputs as set: the set-up image, each input,
 * then the compiled initialisation (gearset.stepper.cosim_start) at the start time. */
static int initialise_arenas(Instance *c, const char *call) {
    Image *im = &c->image;
    memcpy(c->reals, im->reals, (size_t)im->n_reals * sizeof(double));
    memcpy(c->ints, im->ints, (size_t)im->n_ints * sizeof(int64_t));
    for (int k = 0; k < GEARSET_N_INPUTS; k++)
        gearset_set_input(c->reals, im->n_reals, c->ints, im->n_ints, k, c->inputs[k]);
    gearset_start(c->reals, im->n_reals, c->ints, im->n_ints, c->start_time);
    c->fresh = 1;
    return runtime_ok(c, call);
}

static void inputs_to_start(Instance *c) {
    for (int k = 0; k < GEARSET_N_INPUTS; k++) {
        int64_t i = c->image.input_var[k];
        c->inputs[k] = i >= 0 ? c->image.vars[i].value : 0.0;
    }
}

/* --- instances -------------------------------------------------------------------------------- */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)visible;
    if (functions == NULL || functions->allocateMemory == NULL || functions->freeMemory == NULL)
        return NULL;
    Instance *c = functions->allocateMemory(1, sizeof(Instance));
    if (c == NULL)
        return NULL;
    c->cb = *functions;
    const char *name = instanceName ? instanceName : "";
    c->name = functions->allocateMemory(strlen(name) + 1, 1);
    if (c->name == NULL) {
        functions->freeMemory(c);
        return NULL;
    }
    strcpy(c->name, name);
    c->logging_on = loggingOn;
    for (int k = 0; k < N_CATEGORIES; k++)
        c->category_on[k] = 1;
    const char *problem = NULL;
    if (fmuType != fmi2CoSimulation)
        problem = "this FMU implements Co-Simulation only (fmuType = fmi2ModelExchange)";
    if (problem == NULL)
        problem = image_load(&c->image, fmuResourceLocation, functions);
    if (problem == NULL && (fmuGUID == NULL || strcmp(fmuGUID, c->image.guid) != 0)) {
        problem = "the GUID does not match this FMU's modelDescription.xml";
        image_free(&c->image, functions);
    }
    if (problem == NULL) {
        c->reals = functions->allocateMemory((size_t)c->image.n_reals, sizeof(double));
        c->ints = functions->allocateMemory((size_t)c->image.n_ints, sizeof(int64_t));
        if (c->reals == NULL || c->ints == NULL)
            problem = "out of memory";
    }
    if (problem != NULL) {
        log_msg(c, fmi2Error, "fmi2Instantiate: %s", problem);
        if (c->image.reals)
            image_free(&c->image, functions);
        functions->freeMemory(c->reals);
        functions->freeMemory(c->ints);
        functions->freeMemory(c->name);
        functions->freeMemory(c);
        return NULL;
    }
    inputs_to_start(c);
    c->mode = M_INSTANTIATED;
    return c;
}

void fmi2FreeInstance(fmi2Component component) {
    Instance *c = component;
    if (c == NULL)
        return;
    fmi2CallbackFunctions cb = c->cb;
    image_free(&c->image, &cb);
    cb.freeMemory(c->reals);
    cb.freeMemory(c->ints);
    cb.freeMemory(c->name);
    cb.freeMemory(c);
}

fmi2Status fmi2SetDebugLogging(fmi2Component component, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    Instance *c = component;
    if (c == NULL)
        return fmi2Error;
    c->logging_on = loggingOn;
    if (nCategories == 0) {
        for (int k = 0; k < N_CATEGORIES; k++)
            c->category_on[k] = loggingOn;
        return fmi2OK;
    }
    fmi2Status status = fmi2OK;
    for (size_t i = 0; i < nCategories; i++) {
        int found = 0;
        for (int k = 0; k < N_CATEGORIES; k++) {
            if (categories[i] && strcmp(categories[i], CATEGORIES[k]) == 0) {
                c->category_on[k] = loggingOn;
                found = 1;
            }
        }
        if (!found) {
            log_msg(c, fmi2Warning, "fmi2SetDebugLogging: unknown log category %s",
                    categories[i] ? categories[i] : "(null)");
            status = fmi2Warning;
        }
    }
    return status;
}

fmi2Status fmi2SetupExperiment(fmi2Component component, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Instance *c = component;
    (void)toleranceDefined, (void)tolerance, (void)stopTimeDefined, (void)stopTime;
    if (c == NULL || !allowed(c, "fmi2SetupExperiment", IN(M_INSTANTIATED)))
        return fmi2Error;
    if (!isfinite(startTime)) {
        log_msg(c, fmi2Error, "fmi2SetupExperiment: startTime = %g s must be finite", startTime);
        return fmi2Error;
    }
    c->start_time = startTime;
    c->fresh = 0;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component component) {
    Instance *c = component;
    if (c == NULL || !allowed(c, "fmi2EnterInitializationMode", IN(M_INSTANTIATED)))
        return fmi2Error;
    c->mode = M_INITIALIZATION;
    c->fresh = 0;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component component) {
    Instance *c = component;
    if (c == NULL || !allowed(c, "fmi2ExitInitializationMode", IN(M_INITIALIZATION)))
        return fmi2Error;
    if (!initialise_arenas(c, "fmi2ExitInitializationMode"))
        return fmi2Error;
    c->mode = M_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component component) {
    Instance *c = component;
    if (c == NULL || !allowed(c, "fmi2Terminate", IN(M_STEP)))
        return fmi2Error;
    c->mode = M_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component component) {
    Instance *c = component;
    if (c == NULL)
        return fmi2Error;
    c->mode = M_INSTANTIATED;
    c->start_time = 0.0;
    c->fresh = 0;
    c->status[0] = 0;
    inputs_to_start(c);
    return fmi2OK;
}

/* --- get and set ------------------------------------------------------------------------------ */
static const char *TYPE_NAMES[] = {"Real", "Integer", "Boolean", "String"};

static Variable *variable(Instance *c, int type, fmi2ValueReference vr, const char *call) {
    Image *im = &c->image;
    if ((int64_t)vr < im->n_vr[type] && im->by_vr[type][vr] >= 0)
        return &im->vars[im->by_vr[type][vr]];
    log_msg(c, fmi2Error, "%s: this FMU has no %s variable with value reference %u", call, TYPE_NAMES[type],
            (unsigned)vr);
    return NULL;
}

static const char *name_of(Instance *c, const Variable *v) { return c->image.text + v->name; }

/* Outputs read before the first step come from the initialisation of the values set so far. */
static int outputs_ready(Instance *c, const char *call) {
    if (c->mode == M_STEP || c->mode == M_TERMINATED || c->fresh)
        return 1;
    return initialise_arenas(c, call);
}

static double numeric_value(Instance *c, const Variable *v) {
    switch (v->kind) {
    case K_INPUT:
        return c->inputs[v->index];
    case K_ARENA:
        return c->reals[v->index];
    default:
        return v->value;
    }
}

static fmi2Status get_numbers(Instance *c, int type, const fmi2ValueReference vr[], size_t nvr,
                              void *values, const char *call) {
    if (c == NULL || !allowed(c, call, ANY_BUT_ERROR))
        return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        Variable *v = variable(c, type, vr[i], call);
        if (v == NULL)
            return fmi2Error;
        if (v->kind == K_ARENA && !outputs_ready(c, call))
            return fmi2Error;
        double x = numeric_value(c, v);
        if (type == T_REAL)
            ((fmi2Real *)values)[i] = x;
        else if (type == T_INTEGER)
            ((fmi2Integer *)values)[i] = (fmi2Integer)x;
        else
            ((fmi2Boolean *)values)[i] = x != 0.0;
    }
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    return get_numbers(c, T_REAL, vr, nvr, value, "fmi2GetReal");
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    return get_numbers(c, T_INTEGER, vr, nvr, value, "fmi2GetInteger");
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    return get_numbers(c, T_BOOLEAN, vr, nvr, value, "fmi2GetBoolean");
}

fmi2Status fmi2GetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    Instance *c = component;
    if (c == NULL || !allowed(c, "fmi2GetString", ANY_BUT_ERROR))
        return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        Variable *v = variable(c, T_STRING, vr[i], "fmi2GetString");
        if (v == NULL)
            return fmi2Error;
        value[i] = v->kind == K_MODEL_HASH ? c->image.code_hash
                   : v->kind == K_STATUS   ? c->status
                                           : c->image.text + v->text;
    }
    return fmi2OK;
}

/* A parameter keeps the value the set-up was compiled for: this FMU's set-up ran at build time. */
static fmi2Status refuse_parameter(Instance *c, const Variable *v, const char *shown, const char *built) {
    log_msg(c, fmi2Error,
            "set %s = %s rejected: this native FMU's set-up (assembly, statics) was computed at build "
            "time for %s = %s; build it for another value with python build_fmu.py --native --set %s=...",
            name_of(c, v), shown, name_of(c, v), built, name_of(c, v));
    return fmi2Error;
}

static fmi2Status set_number(Instance *c, Variable *v, double x, const char *call) {
    char shown[64], built[64];
    if (v->kind == K_INPUT) {
        if (c->mode == M_TERMINATED) {
            log_msg(c, fmi2Error, "%s: %s cannot be set after fmi2Terminate", call, name_of(c, v));
            return fmi2Error;
        }
        c->inputs[v->index] = x;
        if (c->mode == M_STEP) {
            Image *im = &c->image;
            gearset_set_input(c->reals, im->n_reals, c->ints, im->n_ints, v->index, x);
            return runtime_ok(c, call) ? fmi2OK : fmi2Error;
        }
        c->fresh = 0;
        return fmi2OK;
    }
    if (v->kind == K_CONSTANT && (x == v->value || (isnan(x) && isnan(v->value))))
        return fmi2OK; /* a master setting every start value */
    if (v->kind != K_CONSTANT) {
        log_msg(c, fmi2Error, "%s: %s is an output and cannot be set", call, name_of(c, v));
        return fmi2Error;
    }
    snprintf(shown, sizeof shown, "%.17g", x);
    snprintf(built, sizeof built, "%.17g", v->value);
    return refuse_parameter(c, v, shown, built);
}

static fmi2Status set_numbers(Instance *c, int type, const fmi2ValueReference vr[], size_t nvr,
                              const void *values, const char *call) {
    if (c == NULL || !allowed(c, call, IN(M_INSTANTIATED) | IN(M_INITIALIZATION) | IN(M_STEP)))
        return fmi2Error;
    fmi2Status status = fmi2OK;
    for (size_t i = 0; i < nvr; i++) {
        Variable *v = variable(c, type, vr[i], call);
        if (v == NULL)
            return fmi2Error;
        double x = type == T_REAL      ? ((const fmi2Real *)values)[i]
                   : type == T_INTEGER ? (double)((const fmi2Integer *)values)[i]
                                       : (double)(((const fmi2Boolean *)values)[i] != 0);
        fmi2Status s = set_number(c, v, x, call);
        if (s > status)
            status = s;
        if (c->mode == M_ERROR)
            return fmi2Error;
    }
    return status;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    return set_numbers(c, T_REAL, vr, nvr, value, "fmi2SetReal");
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    return set_numbers(c, T_INTEGER, vr, nvr, value, "fmi2SetInteger");
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    return set_numbers(c, T_BOOLEAN, vr, nvr, value, "fmi2SetBoolean");
}

fmi2Status fmi2SetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    Instance *c = component;
    if (c == NULL || !allowed(c, "fmi2SetString", IN(M_INSTANTIATED) | IN(M_INITIALIZATION) | IN(M_STEP)))
        return fmi2Error;
    fmi2Status status = fmi2OK;
    for (size_t i = 0; i < nvr; i++) {
        Variable *v = variable(c, T_STRING, vr[i], "fmi2SetString");
        if (v == NULL)
            return fmi2Error;
        const char *built = c->image.text + v->text;
        if (v->kind != K_CONSTANT) {
            log_msg(c, fmi2Error, "fmi2SetString: %s is an output and cannot be set", name_of(c, v));
            status = fmi2Error;
        } else if (value[i] == NULL || strcmp(value[i], built) != 0) {
            char shown[256];
            snprintf(shown, sizeof shown, "'%s'", value[i] ? value[i] : "(null)");
            char quoted[256];
            snprintf(quoted, sizeof quoted, "'%s'", built);
            status = refuse_parameter(c, v, shown, quoted);
        }
    }
    return status;
}

/* --- stepping --------------------------------------------------------------------------------- */
static void log_refused_step(Instance *c, int64_t status, double t, double h) {
    double *ctrl = c->reals;
    double now = ctrl[GEARSET_C_TIME];
    if (status == GEARSET_STATUS_TIME) {
        log_msg(c, fmi2Discard,
                "step from t = %.17g s by %.17g s discarded: currentCommunicationPoint = %.17g s is %s the "
                "FMU's time %.17g s; continue from the last communication point, or restore a saved state "
                "first",
                t, h, t, t < now ? "behind" : "ahead of", now);
    } else if (status == GEARSET_STATUS_BAD_INPUT) {
        /* what is wrong is the compiled step's own check (gearset.stepper.input_problems) */
        Image *im = &c->image;
        int64_t bad = gearset_input_problems(c->reals, im->n_reals, c->ints, im->n_ints, h);
        char text[1024] = "";
        size_t at = 0;
        for (int k = 0; k < GEARSET_N_INPUTS; k++) {
            int64_t i = im->input_var[k];
            const char *name = i >= 0 ? name_of(c, &im->vars[i]) : "?";
            if (bad & ((int64_t)1 << k))
                at += snprintf(text + at, sizeof text - at, "%sinput %s = %g is not finite", at ? "; " : "", name,
                               c->inputs[k]);
            if (at >= sizeof text)
                at = sizeof text - 1;
        }
        if (bad & GEARSET_BAD_MESH_FREQ)
            at += snprintf(text + at, sizeof text - at, "%sinput mesh_frequency = %.17g: must be >= 0", at ? "; " : "",
                           ctrl[GEARSET_C_MESH_FREQ]);
        if (at >= sizeof text)
            at = sizeof text - 1;
        if (bad & GEARSET_BAD_STEP)
            snprintf(text + at, sizeof text - at, "%scommunication step %.17g s: must be > 0", at ? "; " : "", h);
        log_msg(c, fmi2Discard, "step from t = %.17g s by %.17g s discarded: %s", t, h, text);
    } else {
        double t_grid = ctrl[GEARSET_C_T_GRID];
        log_msg(c, fmi2Discard,
                "step from t = %.17g s by %.17g s discarded: the state became non-finite near t = %.9g s; "
                "the instance keeps its state at t = %.9g s",
                t, h, t_grid + ctrl[GEARSET_C_BAD_STEP] * ctrl[GEARSET_C_H], t_grid);
    }
}

fmi2Status fmi2DoStep(fmi2Component component, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *c = component;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (c == NULL || !allowed(c, "fmi2DoStep", IN(M_STEP)))
        return fmi2Error;
    Image *im = &c->image;
    int64_t status = gearset_dostep(c->reals, im->n_reals, c->ints, im->n_ints, currentCommunicationPoint,
                                    communicationStepSize);
    if (!runtime_ok(c, "fmi2DoStep"))
        return fmi2Error;
    if (status == GEARSET_STATUS_OK)
        return fmi2OK;
    log_refused_step(c, status, currentCommunicationPoint, communicationStepSize);
    return fmi2Discard;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    log_msg(c, fmi2Error, "fmi2CancelStep: doStep always completes before it returns");
    return fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)c, (void)s, (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component component, const fmi2StatusKind s, fmi2Real *value) {
    Instance *c = component;
    if (c == NULL || s != fmi2LastSuccessfulTime || c->mode != M_STEP)
        return fmi2Discard;
    *value = c->reals[GEARSET_C_TIME];
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)c, (void)s, (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component component, const fmi2StatusKind s, fmi2Boolean *value) {
    if (component == NULL || s != fmi2Terminated)
        return fmi2Discard;
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)c, (void)s, (void)value;
    return fmi2Discard;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr, (void)nvr, (void)order, (void)value;
    log_msg(c, fmi2Error, "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs is false)");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr, (void)nvr, (void)order, (void)value;
    log_msg(c, fmi2Error, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder is 0)");
    return fmi2Error;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    log_msg(c, fmi2Error, "fmi2GetDirectionalDerivative: not supported");
    return fmi2Error;
}

/* --- FMU states ------------------------------------------------------------------------------- */
static State *state_new(Instance *c) {
    State *s = c->cb.allocateMemory(1, sizeof(State));
    if (s == NULL)
        return NULL;
    s->n_reals = c->image.n_reals;
    s->n_ints = c->image.n_ints;
    s->reals = c->cb.allocateMemory((size_t)s->n_reals, sizeof(double));
    s->ints = c->cb.allocateMemory((size_t)s->n_ints, sizeof(int64_t));
    if (s->reals == NULL || s->ints == NULL) {
        c->cb.freeMemory(s->reals);
        c->cb.freeMemory(s->ints);
        c->cb.freeMemory(s);
        return NULL;
    }
    return s;
}

static void state_take(State *s, const Instance *c) {
    memcpy(s->state_hash, c->image.state_hash, sizeof s->state_hash);
    s->mode = c->mode;
    s->start_time = c->start_time;
    s->fresh = c->fresh;
    memcpy(s->inputs, c->inputs, sizeof s->inputs);
    memcpy(s->reals, c->reals, (size_t)c->image.n_reals * sizeof(double));
    memcpy(s->ints, c->ints, (size_t)c->image.n_ints * sizeof(int64_t));
}

fmi2Status fmi2GetFMUstate(fmi2Component component, fmi2FMUstate *FMUstate) {
    Instance *c = component;
    if (c == NULL || FMUstate == NULL || !allowed(c, "fmi2GetFMUstate", ANY_BUT_ERROR))
        return fmi2Error;
    State *s = *FMUstate;
    if (s != NULL && (s->n_reals != c->image.n_reals || s->n_ints != c->image.n_ints)) {
        log_msg(c, fmi2Error, "fmi2GetFMUstate: the state given to overwrite belongs to another model");
        return fmi2Error;
    }
    if (s == NULL) {
        s = state_new(c);
        if (s == NULL) {
            log_msg(c, fmi2Error, "fmi2GetFMUstate: out of memory");
            return fmi2Error;
        }
    }
    state_take(s, c);
    *FMUstate = s;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component component, fmi2FMUstate FMUstate) {
    Instance *c = component;
    State *s = FMUstate;
    if (c == NULL || !allowed(c, "fmi2SetFMUstate", ANY_BUT_ERROR))
        return fmi2Error;
    if (s == NULL) {
        log_msg(c, fmi2Error, "fmi2SetFMUstate: no state given; the instance keeps its state");
        return fmi2Error;
    }
    if (memcmp(s->state_hash, c->image.state_hash, HASH_SIZE) != 0 || s->n_reals != c->image.n_reals ||
        s->n_ints != c->image.n_ints) {
        log_msg(c, fmi2Error,
                "fmi2SetFMUstate: saved state rejected, it was saved by another model (state hash %.16s..., "
                "this FMU's is %.16s...): restore it in the FMU that saved it; the instance keeps its state",
                s->state_hash, c->image.state_hash);
        return fmi2Error;
    }
    c->mode = s->mode;
    c->start_time = s->start_time;
    c->fresh = s->fresh;
    memcpy(c->inputs, s->inputs, sizeof c->inputs);
    memcpy(c->reals, s->reals, (size_t)c->image.n_reals * sizeof(double));
    memcpy(c->ints, s->ints, (size_t)c->image.n_ints * sizeof(int64_t));
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component component, fmi2FMUstate *FMUstate) {
    Instance *c = component;
    if (c == NULL || FMUstate == NULL)
        return fmi2Error;
    State *s = *FMUstate;
    if (s != NULL) {
        c->cb.freeMemory(s->reals);
        c->cb.freeMemory(s->ints);
        c->cb.freeMemory(s);
    }
    *FMUstate = NULL;
    return fmi2OK;
}

/* serialized: magic, state hash, mode, fresh, start time, inputs, the two arenas' sizes and bytes */
static size_t serialized_size(const Instance *c) {
    return 8 + HASH_SIZE + 2 * sizeof(int32_t) + sizeof(double) * (1 + GEARSET_N_INPUTS) + 2 * sizeof(int64_t) +
           (size_t)c->image.n_reals * sizeof(double) + (size_t)c->image.n_ints * sizeof(int64_t);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component component, fmi2FMUstate FMUstate, size_t *size) {
    Instance *c = component;
    if (c == NULL || FMUstate == NULL || size == NULL)
        return fmi2Error;
    *size = serialized_size(c);
    return fmi2OK;
}

static void put(unsigned char **at, const void *data, size_t n) {
    memcpy(*at, data, n);
    *at += n;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component component, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
    Instance *c = component;
    State *s = FMUstate;
    if (c == NULL || s == NULL || serializedState == NULL)
        return fmi2Error;
    if (s->n_reals != c->image.n_reals || s->n_ints != c->image.n_ints) {
        log_msg(c, fmi2Error, "fmi2SerializeFMUstate: the state belongs to another model");
        return fmi2Error;
    }
    if (size < serialized_size(c)) {
        log_msg(c, fmi2Error, "fmi2SerializeFMUstate: %zu bytes given, the state needs %zu", size,
                serialized_size(c));
        return fmi2Error;
    }
    unsigned char *at = (unsigned char *)serializedState;
    int32_t mode = (int32_t)s->mode, fresh = s->fresh;
    put(&at, STATE_MAGIC, 8);
    put(&at, s->state_hash, HASH_SIZE);
    put(&at, &mode, sizeof mode);
    put(&at, &fresh, sizeof fresh);
    put(&at, &s->start_time, sizeof(double));
    put(&at, s->inputs, sizeof s->inputs);
    put(&at, &c->image.n_reals, sizeof(int64_t));
    put(&at, &c->image.n_ints, sizeof(int64_t));
    put(&at, s->reals, (size_t)c->image.n_reals * sizeof(double));
    put(&at, s->ints, (size_t)c->image.n_ints * sizeof(int64_t));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component component, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    Instance *c = component;
    if (c == NULL || FMUstate == NULL || !allowed(c, "fmi2DeSerializeFMUstate", ANY_BUT_ERROR))
        return fmi2Error;
    Reader r = {(const unsigned char *)serializedState, serializedState ? size : 0, 0, 1};
    char magic[8], hash[HASH_SIZE + 1] = {0};
    int32_t mode, fresh;
    int64_t n_reals, n_ints;
    take(&r, magic, 8);
    if (!r.ok || memcmp(magic, STATE_MAGIC, 8) != 0) {
        log_msg(c, fmi2Error, "fmi2DeSerializeFMUstate: not a serialized state of this FMU");
        return fmi2Error;
    }
    take(&r, hash, HASH_SIZE);
    if (memcmp(hash, c->image.state_hash, HASH_SIZE) != 0) {
        log_msg(c, fmi2Error,
                "fmi2DeSerializeFMUstate: saved state rejected, it was saved by another model (state hash "
                "%.16s..., this FMU's is %.16s...): restore it in the FMU that saved it",
                hash, c->image.state_hash);
        return fmi2Error;
    }
    State *s = state_new(c);
    if (s == NULL) {
        log_msg(c, fmi2Error, "fmi2DeSerializeFMUstate: out of memory");
        return fmi2Error;
    }
    memcpy(s->state_hash, hash, sizeof s->state_hash);
    take(&r, &mode, sizeof mode);
    take(&r, &fresh, sizeof fresh);
    take(&r, &s->start_time, sizeof(double));
    take(&r, s->inputs, sizeof s->inputs);
    take(&r, &n_reals, sizeof n_reals);
    take(&r, &n_ints, sizeof n_ints);
    if (r.ok && (n_reals != c->image.n_reals || n_ints != c->image.n_ints))
        r.ok = 0;
    take(&r, s->reals, (size_t)c->image.n_reals * sizeof(double));
    take(&r, s->ints, (size_t)c->image.n_ints * sizeof(int64_t));
    if (!r.ok || r.at != r.size || mode < M_INSTANTIATED || mode > M_TERMINATED) {
        fmi2FreeFMUstate(c, (fmi2FMUstate *)&s);
        log_msg(c, fmi2Error, "fmi2DeSerializeFMUstate: the serialized state is truncated or corrupt");
        return fmi2Error;
    }
    s->mode = (Mode)mode;
    s->fresh = fresh;
    if (*FMUstate != NULL)
        fmi2FreeFMUstate(c, FMUstate);
    *FMUstate = s;
    return fmi2OK;
}

/* Model Exchange is not implemented: the CS-only FMU exports no ME functions. */

/* The FMI 2.0 Co-Simulation API of the native gear-set FMU.
 *
 * Only the API lives here: instances, their life cycle, get/set by value reference, FMU states,
 * the logger. Every equation, the set-up's result and the statistics come from the model
 * compiled ahead of time from the numba source (gearset.stepper, gearset.cosim_setup,
 * gearset.problems through gearset_native.exports): the set-up from the parameters as set (at
 * initialisation, and when a tunable parameter changes), the checks of those parameters, the
 * step, the outputs. The build writes the variable table into resources/gearset.bin (what each
 * value reference reads or writes) and the set-up vector's table and the problems' texts into
 * gearset_setup.h; this file holds values, renders texts and copies bytes.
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
/* the set-up vector's entries and the problems' texts (gearset.setup_vector, gearset.problems) */
#include "gearset_setup.h"

/* --- the set-up image (written by gearset_native.image) ------------------------------------- */
#define IMAGE_MAGIC "GEARNAT2"
#define STATE_MAGIC "GEARSTA2"
#define HASH_SIZE 64
#define GUID_SIZE 64

enum { T_REAL = 0, T_INTEGER = 1, T_BOOLEAN = 2, T_STRING = 3, N_TYPES = 4 };
/* what a value reference refers to; a parameter's index is its set-up vector entry */
enum {
    K_CONSTANT = 0, K_INPUT = 1, K_ARENA = 2, K_MODEL_HASH = 3, K_STATUS = 4,
    K_FIXED_PARAMETER = 5, K_TUNABLE_PARAMETER = 6, K_OUTPUT_TORQUE = 7
};
#define IS_PARAMETER(v) ((v)->kind == K_FIXED_PARAMETER || (v)->kind == K_TUNABLE_PARAMETER)
/* a choice's value as set, kept for fmi2GetString and the problems' texts */
#define TEXT_SIZE 64

typedef struct {
    int64_t vr;
    int32_t type, kind;
    int64_t index;     /* K_INPUT: input number; K_ARENA: float arena index */
    double value;      /* K_CONSTANT, numeric */
    int64_t text;      /* K_CONSTANT, String: offset into the string table */
    int64_t name;      /* offset of the variable's name */
    int64_t slot[4];   /* K_ARENA: the float arena index when the fixed member is s1, s2, r, c */
} Variable;

typedef struct {
    char state_hash[HASH_SIZE + 1]; /* the code and the variables: a saved state must carry it */
    char code_hash[HASH_SIZE + 1];  /* the model_hash output */
    char guid[GUID_SIZE + 1];
    int64_t n_vars, n_text;
    Variable *vars;
    char *text;
    int64_t *by_vr[N_TYPES]; /* value reference -> variable, -1 where none */
    int64_t n_vr[N_TYPES];
    int64_t input_var[GEARSET_N_INPUTS]; /* input k -> its variable */
} Image;

typedef enum { M_INSTANTIATED, M_INITIALIZATION, M_STEP, M_TERMINATED, M_ERROR } Mode;

/* What the master set: the parameters as the set-up vector, the inputs, and what follows. */
typedef struct {
    double setup[GEARSET_N_SETUP];
    char texts[GEARSET_N_SETUP][TEXT_SIZE]; /* choice entries: the value as set */
    double inputs[GEARSET_N_INPUTS];
    int32_t explicit_input[GEARSET_N_INPUTS]; /* set by the master (a torque input not set follows the load) */
    int32_t invalid;                           /* the values have problems (logged): steps are refused */
    int32_t dirty;                             /* a tunable parameter changed since the arenas' set-up */
    double output_torque;                      /* load.output_torque of the arenas' set-up */
} Values;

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
    Values values;
    int64_t n_reals, n_ints; /* 0 before the first set-up */
    double *reals;
    int64_t *ints;
    Mode mode;
    double start_time;
    int fresh;    /* the arenas hold the initialisation of the values as set (Initialization Mode) */
    char status[2048];
} Instance;

typedef struct {
    char state_hash[HASH_SIZE + 1];
    Values values;
    Mode mode;
    double start_time;
    int fresh;
    int64_t n_reals, n_ints;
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
    if (version[0] != 2)
        return "resources/gearset.bin has another format version";
    take(&r, im->state_hash, HASH_SIZE);
    take(&r, im->code_hash, HASH_SIZE);
    take(&r, im->guid, GUID_SIZE);
    take(&r, &im->n_vars, 8);
    take(&r, &im->n_text, 8);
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
            (v->kind == K_ARENA && (v->slot[0] < 0 || v->slot[1] < 0 || v->slot[2] < 0 || v->slot[3] < 0)) ||
            (IS_PARAMETER(v) && (v->index < 0 || v->index >= GEARSET_N_SETUP)) ||
            (v->kind == K_INPUT && (v->index < 0 || v->index >= GEARSET_N_INPUTS))) {
            image_free(im, cb);
            return "resources/gearset.bin has a variable that does not fit this FMU";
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

/* --- the values as set ---------------------------------------------------------------------- */
/* A choice's code: its index in the entry's options; a value that is not one gets a negative
 * code, shared with another entry given the same value (gearset.setup_vector.choice_code). */
static double choice_code(const Values *values, int entry, const char *text) {
    const gearset_setup_field *f = &GEARSET_SETUP_FIELDS[entry];
    for (int k = 0; k < f->n_options; k++)
        if (strcmp(text, f->options[k]) == 0)
            return (double)k;
    double lowest = 0.0;
    for (int e = 0; e < GEARSET_N_SETUP; e++) {
        if (e == entry || GEARSET_SETUP_FIELDS[e].kind != 'c' || values->setup[e] >= 0)
            continue;
        if (strncmp(values->texts[e], text, TEXT_SIZE - 1) == 0)
            return values->setup[e];
        if (values->setup[e] < lowest)
            lowest = values->setup[e];
    }
    return lowest - 1.0;
}

static void set_choice(Values *values, int entry, const char *text) {
    values->setup[entry] = choice_code(values, entry, text);
    snprintf(values->texts[entry], TEXT_SIZE, "%s", text);
}

/* The values of a fresh instance: every parameter and input at its start. */
static void values_to_start(Instance *c) {
    Values *values = &c->values;
    memset(values, 0, sizeof *values);
    for (int e = 0; e < GEARSET_N_SETUP; e++)
        values->setup[e] = NAN; /* an entry no parameter sets (output_torque: from the kinematics) */
    for (int64_t i = 0; i < c->image.n_vars; i++) {
        const Variable *v = &c->image.vars[i];
        if (IS_PARAMETER(v) && v->type == T_STRING)
            set_choice(values, (int)v->index, c->image.text + v->text);
        else if (IS_PARAMETER(v))
            values->setup[v->index] = v->value;
        else if (v->kind == K_INPUT)
            values->inputs[v->index] = v->value;
        else if (v->kind == K_OUTPUT_TORQUE)
            values->output_torque = v->value;
    }
}

/* Python's repr of a double (the shortest text that reads back to it, with ".0" when that is
 * an integer), so that the problems read as the pythonfmu FMU's. */
static void repr_double(char *out, size_t size, double x) {
    for (int digits = 1; digits <= 17; digits++) {
        snprintf(out, size, "%.*g", digits, x);
        if (strtod(out, NULL) == x || isnan(x))
            break;
    }
    if (isnan(x))
        snprintf(out, size, "nan");
    else if (strpbrk(out, ".einf") == NULL && strlen(out) + 2 < size)
        strcat(out, ".0");
}

/* an entry's value as the master gave it, as Python shows it */
static void shown_value(const Instance *c, int entry, char *out, size_t size) {
    const gearset_setup_field *f = &GEARSET_SETUP_FIELDS[entry];
    double x = c->values.setup[entry];
    if (f->kind == 'c')
        snprintf(out, size, "'%s'", c->values.texts[entry]);
    else if (f->kind == 'i')
        snprintf(out, size, "%lld", (long long)x);
    else
        repr_double(out, size, x);
}

/* One problem record (gearset.problems) in words: its code's text with the placeholders
 * {name} {value} {options} {roles} {a} {b} {c} (a number may carry a format: {a:.6g}). */
static void render_problem(const Instance *c, const double *record, char *out, size_t size) {
    const char *text = GEARSET_PROBLEM_TEXTS[(int)record[0]];
    int entry = (int)record[1];
    size_t at = 0;
    out[0] = 0;
    for (const char *p = text; *p && at + 1 < size;) {
        if (*p != '{') {
            out[at++] = *p++;
            out[at] = 0;
            continue;
        }
        const char *end = strchr(p, '}');
        if (end == NULL)
            break;
        char key[32] = {0}, spec[16] = {0}, piece[512] = {0};
        size_t n = (size_t)(end - p - 1) < sizeof key - 1 ? (size_t)(end - p - 1) : sizeof key - 1;
        memcpy(key, p + 1, n);
        char *colon = strchr(key, ':');
        if (colon) {
            snprintf(spec, sizeof spec, "%%%s", colon + 1);
            *colon = 0;
        }
        if (strcmp(key, "name") == 0 && entry >= 0)
            snprintf(piece, sizeof piece, "%s", GEARSET_SETUP_DISPLAY[entry]);
        else if (strcmp(key, "value") == 0 && entry >= 0)
            shown_value(c, entry, piece, sizeof piece);
        else if (strcmp(key, "options") == 0 && entry >= 0) {
            const gearset_setup_field *f = &GEARSET_SETUP_FIELDS[entry];
            for (int k = 0; k < f->n_options; k++) {
                size_t used = strlen(piece);
                snprintf(piece + used, sizeof piece - used, "%s'%s'", k ? ", " : "", f->options[k]);
            }
        } else if (strcmp(key, "roles") == 0) {
            snprintf(piece, sizeof piece, "{'fixed': '%s', 'input_member': '%s', 'output_member': '%s'}",
                     c->values.texts[GEARSET_V_FIXED], c->values.texts[GEARSET_V_INPUT_MEMBER],
                     c->values.texts[GEARSET_V_OUTPUT_MEMBER]);
        } else if (key[0] >= 'a' && key[0] <= 'c' && key[1] == 0) {
            double x = record[2 + (key[0] - 'a')];
            if (spec[0])
                snprintf(piece, sizeof piece, spec, x);
            else
                repr_double(piece, sizeof piece, x);
        }
        at += (size_t)snprintf(out + at, size - at, "%s", piece);
        if (at >= size)
            at = size - 1;
        p = end + 1;
    }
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

/* Every problem of the values as set, logged as an error (the compiled checks of
 * gearset.problems); 0 when there is none. */
static int log_problems(Instance *c, const char *call) {
    double records[GEARSET_MAX_PROBLEMS * GEARSET_PROBLEM_RECORD];
    int64_t count = gearset_setup_problems(c->values.setup, GEARSET_N_SETUP, records, GEARSET_MAX_PROBLEMS);
    if (!runtime_ok(c, call))
        return -1;
    char all[2048] = "";
    size_t at = 0;
    for (int64_t k = 0; k < count; k++) {
        char text[1024];
        render_problem(c, records + k * GEARSET_PROBLEM_RECORD, text, sizeof text);
        log_msg(c, fmi2Error, "%s", text);
        at += (size_t)snprintf(all + at, sizeof all - at, "%s%s", at ? "; " : "", text);
        if (at >= sizeof all)
            at = sizeof all - 1;
    }
    if (count > 0)
        snprintf(c->status, sizeof c->status, "%s", all);
    return (int)count;
}

static void arenas_free(const fmi2CallbackFunctions *cb, double **reals, int64_t **ints) {
    cb->freeMemory(*reals);
    cb->freeMemory(*ints);
    *reals = NULL;
    *ints = NULL;
}

/* New arenas holding the model of the values as set (gearset.cosim_setup.cosim_setup), or
 * NULL ones (and a logged reason). */
static int new_arenas(Instance *c, const char *call, double **reals, int64_t **ints, int64_t lengths[2]) {
    gearset_setup_lengths(c->values.setup, GEARSET_N_SETUP, lengths);
    if (!runtime_ok(c, call))
        return 0;
    *reals = c->cb.allocateMemory((size_t)lengths[0], sizeof(double));
    *ints = c->cb.allocateMemory((size_t)lengths[1], sizeof(int64_t));
    if (*reals == NULL || *ints == NULL) {
        arenas_free(&c->cb, reals, ints);
        log_msg(c, fmi2Error, "%s: out of memory", call);
        return 0;
    }
    double torque = NAN;
    int64_t status = gearset_setup(c->values.setup, GEARSET_N_SETUP, *reals, lengths[0], *ints, lengths[1], &torque);
    if (!runtime_ok(c, call) || status != GEARSET_SETUP_OK) {
        if (c->mode != M_ERROR)
            log_msg(c, fmi2Error, "%s", GEARSET_SETUP_TEXTS[status]);
        arenas_free(&c->cb, reals, ints);
        return 0;
    }
    c->values.output_torque = torque;
    return 1;
}

static void replace_arenas(Instance *c, double *reals, int64_t *ints, const int64_t lengths[2]) {
    arenas_free(&c->cb, &c->reals, &c->ints);
    c->reals = reals;
    c->ints = ints;
    c->n_reals = lengths[0];
    c->n_ints = lengths[1];
}

/* The arenas as initialisation leaves them with the values as set: the compiled checks, the
 * set-up, the static state, each input (a torque input the master never set follows the design's
 * load case), then the compiled initialisation (gearset.stepper.cosim_start) at the start time.
 * Problems with the values are logged, and the instance then refuses to step. */
static int initialise_arenas(Instance *c, const char *call) {
    Values *values = &c->values;
    int problems = log_problems(c, call);
    values->invalid = problems != 0;
    values->dirty = 0;
    if (problems != 0) {
        arenas_free(&c->cb, &c->reals, &c->ints);
        c->n_reals = c->n_ints = 0;
        c->fresh = 1;
        return problems > 0;
    }
    double *reals;
    int64_t *ints, lengths[2];
    if (!new_arenas(c, call, &reals, &ints, lengths)) {
        values->invalid = 1;
        return c->mode != M_ERROR;
    }
    replace_arenas(c, reals, ints, lengths);
    c->status[0] = 0;
    double residual = 0.0;
    int64_t status = gearset_static_state(values->setup, GEARSET_N_SETUP, c->reals, c->n_reals, c->ints, c->n_ints,
                                          &residual);
    if (!runtime_ok(c, call))
        return 0;
    if (status != GEARSET_SETUP_OK) {
        char shown[64];
        snprintf(shown, sizeof shown, "%.3g", residual);
        log_msg(c, fmi2Error, "initialisation failed: static equilibrium residual %s N m: the mean load has no "
                "static solution (check the torques against the kinematics)", shown);
        values->invalid = 1;
        return 1;
    }
    if (!values->explicit_input[GEARSET_INPUT_TAU_IN])
        values->inputs[GEARSET_INPUT_TAU_IN] = values->setup[GEARSET_V_INPUT_TORQUE];
    if (!values->explicit_input[GEARSET_INPUT_TAU_OUT])
        values->inputs[GEARSET_INPUT_TAU_OUT] = values->output_torque;
    for (int k = 0; k < GEARSET_N_INPUTS; k++)
        gearset_set_input(c->reals, c->n_reals, c->ints, c->n_ints, k, values->inputs[k]);
    gearset_start(c->reals, c->n_reals, c->ints, c->n_ints, c->start_time);
    c->fresh = 1;
    return runtime_ok(c, call);
}

/* The model rebuilt from the changed tunable parameters, in the old model's state
 * (gearset.cosim_setup.cosim_carry_state); the last valid model is kept, and the problems
 * logged, if they are invalid. */
static int rebuild_arenas(Instance *c, const char *call) {
    int problems = log_problems(c, call);
    if (problems != 0)
        return 0;
    double *reals;
    int64_t *ints, lengths[2];
    if (!new_arenas(c, call, &reals, &ints, lengths))
        return 0;
    /* the arenas may differ in size (a ripple of another order adds harmonics); the state's
       segments do not */
    gearset_carry_state(reals, lengths[0], ints, lengths[1], c->reals, c->n_reals, c->ints, c->n_ints);
    replace_arenas(c, reals, ints, lengths);
    c->values.dirty = 0;
    return runtime_ok(c, call);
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
    if (problem != NULL) {
        log_msg(c, fmi2Error, "fmi2Instantiate: %s", problem);
        if (c->image.vars)
            image_free(&c->image, functions);
        functions->freeMemory(c->name);
        functions->freeMemory(c);
        return NULL;
    }
    values_to_start(c);
    c->mode = M_INSTANTIATED;
    return c;
}

void fmi2FreeInstance(fmi2Component component) {
    Instance *c = component;
    if (c == NULL)
        return;
    fmi2CallbackFunctions cb = c->cb;
    image_free(&c->image, &cb);
    arenas_free(&cb, &c->reals, &c->ints);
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
    values_to_start(c);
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
        return c->values.inputs[v->index];
    case K_ARENA: {
        int fixed = (int)c->values.setup[GEARSET_V_FIXED];
        if (c->reals == NULL || fixed < 0 || fixed > 3)
            return 0.0; /* no model: the values as set have problems (logged) */
        return c->reals[v->slot[fixed]];
    }
    case K_FIXED_PARAMETER:
    case K_TUNABLE_PARAMETER:
        return c->values.setup[v->index];
    case K_OUTPUT_TORQUE:
        return c->values.output_torque;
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
        if ((v->kind == K_ARENA || v->kind == K_OUTPUT_TORQUE) && !outputs_ready(c, call))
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
                   : IS_PARAMETER(v)       ? c->values.texts[v->index]
                                           : c->image.text + v->text;
    }
    return fmi2OK;
}

/* A parameter may change until initialisation; after it, a tunable one rebuilds the model (in
 * its state) before the next step, and a fixed one is refused (instance.GearsetInstance.set). */
static fmi2Status set_parameter(Instance *c, const Variable *v, const char *shown, const char *call) {
    if (c->mode == M_TERMINATED) {
        log_msg(c, fmi2Error, "%s: %s cannot be set after fmi2Terminate", call, name_of(c, v));
        return fmi2Error;
    }
    if (c->mode == M_STEP && v->kind == K_FIXED_PARAMETER) {
        char kept[128];
        shown_value(c, (int)v->index, kept, sizeof kept);
        log_msg(c, fmi2Error,
                "set %s = %s rejected: a fixed parameter cannot change after initialisation (it stays %s; "
                "reset the instance to change it)",
                name_of(c, v), shown, kept);
        return fmi2Error;
    }
    if (c->mode == M_STEP)
        c->values.dirty = 1;
    else
        c->fresh = 0;
    return fmi2OK;
}

static fmi2Status set_number(Instance *c, Variable *v, double x, const char *call) {
    if (v->kind == K_INPUT) {
        if (c->mode == M_TERMINATED) {
            log_msg(c, fmi2Error, "%s: %s cannot be set after fmi2Terminate", call, name_of(c, v));
            return fmi2Error;
        }
        c->values.inputs[v->index] = x;
        c->values.explicit_input[v->index] = 1;
        if (c->mode == M_STEP && c->reals != NULL) {
            gearset_set_input(c->reals, c->n_reals, c->ints, c->n_ints, v->index, x);
            return runtime_ok(c, call) ? fmi2OK : fmi2Error;
        }
        c->fresh = 0;
        return fmi2OK;
    }
    if (!IS_PARAMETER(v)) {
        log_msg(c, fmi2Error, "%s: %s is %s and cannot be set", call, name_of(c, v),
                v->kind == K_OUTPUT_TORQUE ? "a calculated parameter" : "an output");
        return fmi2Error;
    }
    char shown[64];
    if (v->type == T_REAL)
        repr_double(shown, sizeof shown, x);
    else
        snprintf(shown, sizeof shown, "%lld", (long long)x);
    fmi2Status status = set_parameter(c, v, shown, call);
    if (status == fmi2OK)
        c->values.setup[v->index] = x;
    return status;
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
        if (!IS_PARAMETER(v)) {
            log_msg(c, fmi2Error, "fmi2SetString: %s is an output and cannot be set", name_of(c, v));
            status = fmi2Error;
            continue;
        }
        const char *text = value[i] ? value[i] : "";
        char shown[TEXT_SIZE + 2];
        snprintf(shown, sizeof shown, "'%s'", text);
        fmi2Status s = set_parameter(c, v, shown, "fmi2SetString");
        if (s == fmi2OK)
            set_choice(&c->values, (int)v->index, text);
        if (s > status)
            status = s;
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
        int64_t bad = gearset_input_problems(c->reals, c->n_reals, c->ints, c->n_ints, h);
        char text[1024] = "";
        size_t at = 0;
        for (int k = 0; k < GEARSET_N_INPUTS; k++) {
            int64_t i = im->input_var[k];
            const char *name = i >= 0 ? name_of(c, &im->vars[i]) : "?";
            if (bad & ((int64_t)1 << k))
                at += snprintf(text + at, sizeof text - at, "%sinput %s = %g is not finite", at ? "; " : "", name,
                               c->values.inputs[k]);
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
    if (c->values.invalid || c->reals == NULL) {
        log_msg(c, fmi2Discard, "doStep refused: invalid parameters: %s", c->status[0] ? c->status : "see the log");
        return fmi2Discard;
    }
    if (c->values.dirty && !rebuild_arenas(c, "fmi2DoStep"))
        return c->mode == M_ERROR ? fmi2Error : fmi2Discard;
    int64_t status = gearset_dostep(c->reals, c->n_reals, c->ints, c->n_ints, currentCommunicationPoint,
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
/* A state holds the values as set and the arenas (of their size: the model's structure follows
 * the fixed parameters, so two states of one FMU may differ in size). */
static State *state_new(Instance *c, int64_t n_reals, int64_t n_ints) {
    State *s = c->cb.allocateMemory(1, sizeof(State));
    if (s == NULL)
        return NULL;
    s->n_reals = n_reals;
    s->n_ints = n_ints;
    s->reals = n_reals ? c->cb.allocateMemory((size_t)n_reals, sizeof(double)) : NULL;
    s->ints = n_ints ? c->cb.allocateMemory((size_t)n_ints, sizeof(int64_t)) : NULL;
    if ((n_reals && s->reals == NULL) || (n_ints && s->ints == NULL)) {
        c->cb.freeMemory(s->reals);
        c->cb.freeMemory(s->ints);
        c->cb.freeMemory(s);
        return NULL;
    }
    return s;
}

static void state_free(Instance *c, State *s) {
    if (s == NULL)
        return;
    c->cb.freeMemory(s->reals);
    c->cb.freeMemory(s->ints);
    c->cb.freeMemory(s);
}

static void state_take(State *s, const Instance *c) {
    memcpy(s->state_hash, c->image.state_hash, sizeof s->state_hash);
    s->values = c->values;
    s->mode = c->mode;
    s->start_time = c->start_time;
    s->fresh = c->fresh;
    if (c->n_reals)
        memcpy(s->reals, c->reals, (size_t)c->n_reals * sizeof(double));
    if (c->n_ints)
        memcpy(s->ints, c->ints, (size_t)c->n_ints * sizeof(int64_t));
}

fmi2Status fmi2GetFMUstate(fmi2Component component, fmi2FMUstate *FMUstate) {
    Instance *c = component;
    if (c == NULL || FMUstate == NULL || !allowed(c, "fmi2GetFMUstate", ANY_BUT_ERROR))
        return fmi2Error;
    State *s = *FMUstate;
    if (s != NULL && memcmp(s->state_hash, c->image.state_hash, HASH_SIZE) != 0) {
        log_msg(c, fmi2Error, "fmi2GetFMUstate: the state given to overwrite belongs to another model");
        return fmi2Error;
    }
    if (s != NULL && (s->n_reals != c->n_reals || s->n_ints != c->n_ints)) {
        State *fresh = state_new(c, c->n_reals, c->n_ints); /* the old one is the master's: reuse its box */
        if (fresh == NULL) {
            log_msg(c, fmi2Error, "fmi2GetFMUstate: out of memory");
            return fmi2Error;
        }
        c->cb.freeMemory(s->reals);
        c->cb.freeMemory(s->ints);
        *s = *fresh;
        c->cb.freeMemory(fresh);
    }
    if (s == NULL) {
        s = state_new(c, c->n_reals, c->n_ints);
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
    if (memcmp(s->state_hash, c->image.state_hash, HASH_SIZE) != 0) {
        log_msg(c, fmi2Error,
                "fmi2SetFMUstate: saved state rejected, it was saved by another model (state hash %.16s..., "
                "this FMU's is %.16s...): restore it in the FMU that saved it; the instance keeps its state",
                s->state_hash, c->image.state_hash);
        return fmi2Error;
    }
    double *reals = NULL;
    int64_t *ints = NULL;
    if (s->n_reals) {
        reals = c->cb.allocateMemory((size_t)s->n_reals, sizeof(double));
        ints = c->cb.allocateMemory((size_t)s->n_ints, sizeof(int64_t));
        if (reals == NULL || ints == NULL) {
            arenas_free(&c->cb, &reals, &ints);
            log_msg(c, fmi2Error, "fmi2SetFMUstate: out of memory; the instance keeps its state");
            return fmi2Error;
        }
        memcpy(reals, s->reals, (size_t)s->n_reals * sizeof(double));
        memcpy(ints, s->ints, (size_t)s->n_ints * sizeof(int64_t));
    }
    const int64_t lengths[2] = {s->n_reals, s->n_ints};
    replace_arenas(c, reals, ints, lengths);
    c->values = s->values;
    c->mode = s->mode;
    c->start_time = s->start_time;
    c->fresh = s->fresh;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component component, fmi2FMUstate *FMUstate) {
    Instance *c = component;
    if (c == NULL || FMUstate == NULL)
        return fmi2Error;
    state_free(c, *FMUstate);
    *FMUstate = NULL;
    return fmi2OK;
}

/* serialized: magic, state hash, mode, fresh, start time, the values, the arenas' sizes and bytes */
static size_t serialized_size(const State *s) {
    return 8 + HASH_SIZE + 2 * sizeof(int32_t) + sizeof(double) + sizeof(Values) + 2 * sizeof(int64_t) +
           (size_t)s->n_reals * sizeof(double) + (size_t)s->n_ints * sizeof(int64_t);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component component, fmi2FMUstate FMUstate, size_t *size) {
    Instance *c = component;
    if (c == NULL || FMUstate == NULL || size == NULL)
        return fmi2Error;
    *size = serialized_size(FMUstate);
    return fmi2OK;
}

static void put(unsigned char **at, const void *data, size_t n) {
    if (n)
        memcpy(*at, data, n);
    *at += n;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component component, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
    Instance *c = component;
    State *s = FMUstate;
    if (c == NULL || s == NULL || serializedState == NULL)
        return fmi2Error;
    if (memcmp(s->state_hash, c->image.state_hash, HASH_SIZE) != 0) {
        log_msg(c, fmi2Error, "fmi2SerializeFMUstate: the state belongs to another model");
        return fmi2Error;
    }
    if (size < serialized_size(s)) {
        log_msg(c, fmi2Error, "fmi2SerializeFMUstate: %zu bytes given, the state needs %zu", size,
                serialized_size(s));
        return fmi2Error;
    }
    unsigned char *at = (unsigned char *)serializedState;
    int32_t mode = (int32_t)s->mode, fresh = s->fresh;
    put(&at, STATE_MAGIC, 8);
    put(&at, s->state_hash, HASH_SIZE);
    put(&at, &mode, sizeof mode);
    put(&at, &fresh, sizeof fresh);
    put(&at, &s->start_time, sizeof(double));
    put(&at, &s->values, sizeof(Values));
    put(&at, &s->n_reals, sizeof(int64_t));
    put(&at, &s->n_ints, sizeof(int64_t));
    put(&at, s->reals, (size_t)s->n_reals * sizeof(double));
    put(&at, s->ints, (size_t)s->n_ints * sizeof(int64_t));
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
    double start_time;
    Values values;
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
    take(&r, &mode, sizeof mode);
    take(&r, &fresh, sizeof fresh);
    take(&r, &start_time, sizeof(double));
    take(&r, &values, sizeof values);
    take(&r, &n_reals, sizeof n_reals);
    take(&r, &n_ints, sizeof n_ints);
    size_t left = r.ok ? r.size - r.at : 0;
    if (!r.ok || n_reals < 0 || n_ints < 0 || (uint64_t)n_reals > left / sizeof(double) ||
        (uint64_t)n_ints > (left - (size_t)n_reals * sizeof(double)) / sizeof(int64_t)) {
        log_msg(c, fmi2Error, "fmi2DeSerializeFMUstate: the serialized state is truncated or corrupt");
        return fmi2Error;
    }
    State *s = state_new(c, n_reals, n_ints);
    if (s == NULL) {
        log_msg(c, fmi2Error, "fmi2DeSerializeFMUstate: out of memory");
        return fmi2Error;
    }
    take(&r, s->reals, (size_t)n_reals * sizeof(double));
    take(&r, s->ints, (size_t)n_ints * sizeof(int64_t));
    int lengths_fit = n_reals == 0 || (n_ints > GEARSET_I_HEADER && n_reals > GEARSET_N_CONTROL);
    if (!r.ok || r.at != r.size || mode < M_INSTANTIATED || mode > M_TERMINATED || !lengths_fit) {
        state_free(c, s);
        log_msg(c, fmi2Error, "fmi2DeSerializeFMUstate: the serialized state is truncated or corrupt");
        return fmi2Error;
    }
    memcpy(s->state_hash, hash, sizeof s->state_hash);
    s->values = values;
    s->mode = (Mode)mode;
    s->fresh = fresh;
    s->start_time = start_time;
    if (*FMUstate != NULL)
        fmi2FreeFMUstate(c, FMUstate);
    *FMUstate = s;
    return fmi2OK;
}

/* Model Exchange is not implemented: the CS-only FMU exports no ME functions. */

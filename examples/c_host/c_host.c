/*
 * A minimal FMI 2.0 co-simulation master in C, for an FMU extracted to a folder.
 *
 *   c_host FMU_DIR OUT.csv STEP STEPS [-s NAME=VALUE]... [-o NAME]... [-c CYCLES] [-t THREADS]
 *
 * It reads the GUID, model identifier and variables from FMU_DIR/modelDescription.xml, loads
 * FMU_DIR/binaries/linux64/<modelIdentifier>.so with dlopen, instantiates the FMU with a logger
 * callback and the resources URI, sets the -s values (parameters and inputs, by name, before
 * initialisation ends), takes STEPS communication steps of STEP seconds, writes the time and
 * the -o Real outputs after every step to OUT.csv, then terminates, frees the instance and
 * unloads the library with dlclose, as a real master does.
 *
 * -c CYCLES: first CYCLES complete lives of an instance in this process (instantiate, initialise,
 * two steps, a saved state serialized and restored, terminate, free), as a long-running tool
 * creates and frees instances. -t THREADS: the run is made by THREADS instances one after the
 * other, then by THREADS instances at once on THREADS threads; the master checks that every
 * instance's outputs are bit-identical to the first serial one's and prints
 * "threads N serial_seconds S parallel_seconds P identical 1|0" (FMUs that allow it only).
 *
 * The same source builds for Windows (LoadLibrary, binaries/win64/<modelIdentifier>.dll).
 *
 * Exit codes: 0 every call returned fmi2OK; 3 the FMU returned another status (the run stops
 * there, the instance is still freed and the library unloaded); 1 a usage, file or load error.
 * The FMU's log goes to stderr, one line per message; a timing line goes to stdout.
 */
#define _POSIX_C_SOURCE 200809L
#define __USE_MINGW_ANSI_STDIO 1 /* C99 printf on Windows: %.17g as on linux */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#if defined(_WIN32)
#include <windows.h>
#define PLATFORM "win64"
#define LIBRARY_SUFFIX ".dll"
static void *open_library(const char *path) { return (void *)LoadLibraryA(path); }
static void *library_symbol(void *library, const char *name) {
    return (void *)GetProcAddress((HMODULE)library, name);
}
static int close_library(void *library) { return FreeLibrary((HMODULE)library) ? 0 : -1; }
static const char *library_error(void) { return "LoadLibrary failed"; }
typedef HANDLE thread_t;
static DWORD WINAPI thread_main(LPVOID argument);
static int start_thread(thread_t *thread, void *argument) {
    *thread = CreateThread(NULL, 0, thread_main, argument, 0, NULL);
    return *thread ? 0 : -1;
}
static void join_thread(thread_t thread) {
    WaitForSingleObject(thread, INFINITE);
    CloseHandle(thread);
}
static double now(void) {
    LARGE_INTEGER count, frequency;
    QueryPerformanceCounter(&count);
    QueryPerformanceFrequency(&frequency);
    return (double)count.QuadPart / (double)frequency.QuadPart;
}
#else
#include <dlfcn.h>
#include <pthread.h>
#define PLATFORM "linux64"
#define LIBRARY_SUFFIX ".so"
static void *open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *library_symbol(void *library, const char *name) { return dlsym(library, name); }
static int close_library(void *library) { return dlclose(library); }
static const char *library_error(void) { return dlerror(); }
typedef pthread_t thread_t;
static void *thread_main(void *argument);
static int start_thread(thread_t *thread, void *argument) {
    return pthread_create(thread, NULL, thread_main, argument);
}
static void join_thread(thread_t thread) { pthread_join(thread, NULL); }
static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
#endif

/* strndup is POSIX, not C11 (and not in Windows' runtime) */
static char *copy_text(const char *text, size_t n) {
    char *out = malloc(n + 1);
    if (out) {
        memcpy(out, text, n);
        out[n] = '\0';
    }
    return out;
}

#include "fmi2FunctionTypes.h"

enum kind { KIND_REAL, KIND_INTEGER, KIND_BOOLEAN, KIND_STRING };

struct variable {
    char *name;
    fmi2ValueReference vr;
    enum kind kind;
};

struct model {
    char *guid;
    char *identifier;
    struct variable *variables;
    size_t count;
};

static const char *status_name(fmi2Status status)
{
    static const char *names[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};
    return (unsigned)status < 6 ? names[status] : "?";
}

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)env;
    char text[8192];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "", args);
    va_end(args);
    fprintf(stderr, "[%s] %s %s: %s\n", status_name(status), instance ? instance : "",
            category ? category : "", text);
}

static char *read_file(const char *path)
{
    FILE *file = fopen(path, "rb");
    if (!file) return NULL;
    fseek(file, 0, SEEK_END);
    long size = ftell(file);
    rewind(file);
    char *text = malloc((size_t)size + 1);
    if (text && fread(text, 1, (size_t)size, file) != (size_t)size) {
        free(text);
        text = NULL;
    }
    if (text) text[size] = '\0';
    fclose(file);
    return text;
}

/* The value of attribute `key` (written ` key="`) between start and end, or NULL. */
static char *attribute(const char *start, const char *end, const char *key)
{
    char pattern[64];
    snprintf(pattern, sizeof pattern, " %s=\"", key);
    const char *found = strstr(start, pattern);
    if (!found || found >= end) return NULL;
    found += strlen(pattern);
    const char *close = strchr(found, '"');
    if (!close || close > end) return NULL;
    return copy_text(found, (size_t)(close - found));
}

static int read_model(const char *fmu_dir, struct model *model)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/modelDescription.xml", fmu_dir);
    char *xml = read_file(path);
    if (!xml) {
        fprintf(stderr, "error: cannot read %s: %s\n", path, strerror(errno));
        return -1;
    }
    const char *root = strstr(xml, "<fmiModelDescription");
    const char *cosim = strstr(xml, "<CoSimulation");
    model->guid = root ? attribute(root, root + strcspn(root, ">"), "guid") : NULL;
    model->identifier = cosim ? attribute(cosim, cosim + strcspn(cosim, ">"), "modelIdentifier") : NULL;
    model->variables = NULL;
    model->count = 0;
    size_t capacity = 0;
    for (const char *at = strstr(xml, "<ScalarVariable"); at; at = strstr(at + 1, "<ScalarVariable")) {
        const char *tag_end = at + strcspn(at, ">");
        const char *element_end = strstr(at, "</ScalarVariable>");
        if (!element_end) element_end = tag_end;
        char *name = attribute(at, tag_end, "name");
        char *vr = attribute(at, tag_end, "valueReference");
        if (!name || !vr) {
            free(name);
            free(vr);
            continue;
        }
        const char *type = tag_end + strspn(tag_end, "> \t\r\n");
        enum kind kind = KIND_REAL;
        if (strncmp(type, "<Integer", 8) == 0 || strncmp(type, "<Enumeration", 12) == 0) kind = KIND_INTEGER;
        else if (strncmp(type, "<Boolean", 8) == 0) kind = KIND_BOOLEAN;
        else if (strncmp(type, "<String", 7) == 0) kind = KIND_STRING;
        if (model->count == capacity) {
            capacity = capacity ? 2 * capacity : 64;
            model->variables = realloc(model->variables, capacity * sizeof *model->variables);
        }
        model->variables[model->count++] =
            (struct variable){name, (fmi2ValueReference)strtoul(vr, NULL, 10), kind};
        free(vr);
        at = element_end;
    }
    free(xml);
    if (!model->guid || !model->identifier) {
        fprintf(stderr, "error: %s has no guid or CoSimulation modelIdentifier\n", path);
        return -1;
    }
    return 0;
}

static const struct variable *find(const struct model *model, const char *name)
{
    for (size_t i = 0; i < model->count; i++)
        if (strcmp(model->variables[i].name, name) == 0) return &model->variables[i];
    return NULL;
}

/* The FMI functions this host calls: each named once, for the struct and for the dlsym table. */
#define FMI_FUNCTIONS(X)                                  \
    X(Instantiate, instantiate)                           \
    X(SetupExperiment, setup_experiment)                  \
    X(EnterInitializationMode, enter_initialization)      \
    X(ExitInitializationMode, exit_initialization)        \
    X(SetReal, set_real)                                  \
    X(SetInteger, set_integer)                            \
    X(SetBoolean, set_boolean)                            \
    X(SetString, set_string)                              \
    X(GetReal, get_real)                                  \
    X(DoStep, do_step)                                    \
    X(Terminate, terminate)                               \
    X(FreeInstance, free_instance)                        \
    X(GetFMUstate, get_state)                             \
    X(SetFMUstate, set_state)                             \
    X(FreeFMUstate, free_state)                           \
    X(SerializedFMUstateSize, serialized_size)            \
    X(SerializeFMUstate, serialize_state)                 \
    X(DeSerializeFMUstate, deserialize_state)

struct api {
#define API_FIELD(function, field) fmi2##function##TYPE *field;
    FMI_FUNCTIONS(API_FIELD)
#undef API_FIELD
};

static int load_api(void *library, struct api *api)
{
    struct {
        const char *name;
        void **slot;
    } table[] = {
#define API_ENTRY(function, field) {"fmi2" #function, (void **)&api->field},
        FMI_FUNCTIONS(API_ENTRY)
#undef API_ENTRY
    };
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++) {
        *table[i].slot = library_symbol(library, table[i].name);
        if (!*table[i].slot) {
            fprintf(stderr, "error: the FMU's library lacks %s\n", table[i].name);
            return -1;
        }
    }
    return 0;
}

/* Set NAME=VALUE by the variable's type; the status of the call, or -1 for a usage error. */
static int set_value(const struct api *api, fmi2Component c, const struct model *model, const char *assignment)
{
    const char *equals = strchr(assignment, '=');
    if (!equals) {
        fprintf(stderr, "error: -s needs NAME=VALUE, got %s\n", assignment);
        return -1;
    }
    char *name = copy_text(assignment, (size_t)(equals - assignment));
    const char *text = equals + 1;
    const struct variable *v = find(model, name);
    if (!v) {
        fprintf(stderr, "error: the FMU has no variable %s\n", name);
        free(name);
        return -1;
    }
    free(name);
    char *rest = NULL;
    fmi2Status status = fmi2OK;
    if (v->kind == KIND_REAL) {
        fmi2Real value = strtod(text, &rest);
        if (*text && !*rest) status = api->set_real(c, &v->vr, 1, &value);
    } else if (v->kind == KIND_INTEGER || v->kind == KIND_BOOLEAN) {
        long value = strtol(text, &rest, 10);
        fmi2Integer integer = (fmi2Integer)value;
        if (*text && !*rest)
            status = v->kind == KIND_INTEGER ? api->set_integer(c, &v->vr, 1, &integer)
                                             : api->set_boolean(c, &v->vr, 1, &integer);
    } else {
        rest = "";
        status = api->set_string(c, &v->vr, 1, &text);
    }
    if (rest == NULL || *rest) {
        fprintf(stderr, "error: %s is not a valid value for %s\n", text, v->name);
        return -1;
    }
    return (int)status;
}

static void usage(void)
{
    fprintf(stderr, "usage: c_host FMU_DIR OUT.csv STEP STEPS [-s NAME=VALUE]... [-o NAME]... [-c CYCLES] "
                    "[-t THREADS]\n");
}

/* One instance's run: what main and the threads share, and what the run gives back. */
struct run {
    const struct api *api;
    const struct model *model;
    int argc;
    char **argv; /* the -s assignments among them */
    const char *uri;
    const fmi2ValueReference *outputs;
    size_t n_outputs;
    double step;
    long steps;
    FILE *csv;    /* a row after every step, or NULL */
    double *rows; /* steps x n_outputs values, or NULL */
    int code;     /* 0, 1 (usage), 3 (an FMI status other than fmi2OK) */
    long done;
    double stepping;
};

static fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

/* Instantiate, set the -s values in Initialization Mode and leave it: the instance, or NULL. */
static fmi2Component start_instance(struct run *r, const char *name, fmi2Status *status)
{
    const struct api *api = r->api;
    fmi2Component c = api->instantiate(name, fmi2CoSimulation, r->model->guid, r->uri, &callbacks, fmi2False,
                                       fmi2True);
    if (!c) {
        fprintf(stderr, "error: fmi2Instantiate failed\n");
        r->code = 3;
        return NULL;
    }
    *status = api->setup_experiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    if (*status == fmi2OK) *status = api->enter_initialization(c);
    for (int i = 5; i < r->argc && *status == fmi2OK; i++) {
        if (strcmp(r->argv[i], "-s") != 0) {
            i++;
            continue;
        }
        int result = set_value(api, c, r->model, r->argv[++i]);
        if (result < 0) r->code = 1;
        *status = result < 0 ? fmi2Error : (fmi2Status)result;
    }
    if (*status == fmi2OK) *status = api->exit_initialization(c);
    return c;
}

static void run_instance(struct run *r, const char *name)
{
    const struct api *api = r->api;
    fmi2Status status;
    fmi2Component c = start_instance(r, name, &status);
    if (!c) return;
    fmi2Real *values = calloc(r->n_outputs + 1, sizeof *values);
    for (; status == fmi2OK && r->done < r->steps; r->done++) {
        double time = (double)r->done * r->step, started = now();
        status = api->do_step(c, time, r->step, fmi2True);
        r->stepping += now() - started;
        if (status != fmi2OK) {
            fprintf(stderr, "doStep at t = %.17g returned fmi2%s\n", time, status_name(status));
            break;
        }
        if (r->n_outputs) status = api->get_real(c, r->outputs, r->n_outputs, values);
        if (r->rows) memcpy(r->rows + r->done * (long)r->n_outputs, values, r->n_outputs * sizeof *values);
        if (r->csv) {
            fprintf(r->csv, "%.17g", (double)(r->done + 1) * r->step);
            for (size_t k = 0; k < r->n_outputs; k++) fprintf(r->csv, ",%.17g", values[k]);
            fprintf(r->csv, "\n");
        }
    }
    if (status != fmi2OK && r->code == 0) r->code = 3;
    api->terminate(c);
    api->free_instance(c);
    free(values);
}

/* One complete life of an instance, saved state included; 0, or the failing call's status. */
static int instance_cycle(struct run *r)
{
    const struct api *api = r->api;
    fmi2Status status;
    fmi2Component c = start_instance(r, "cycle", &status);
    if (!c) return 3;
    fmi2FMUstate state = NULL, restored = NULL;
    size_t size = 0;
    for (int k = 0; k < 2 && status == fmi2OK; k++) status = api->do_step(c, k * r->step, r->step, fmi2True);
    if (status == fmi2OK) status = api->get_state(c, &state);
    if (status == fmi2OK) status = api->serialized_size(c, state, &size);
    fmi2Byte *bytes = malloc(size + 1);
    if (status == fmi2OK) status = api->serialize_state(c, state, bytes, size);
    if (status == fmi2OK) status = api->deserialize_state(c, bytes, size, &restored);
    if (status == fmi2OK) status = api->set_state(c, restored);
    if (state) api->free_state(c, &state);
    if (restored) api->free_state(c, &restored);
    free(bytes);
    if (status == fmi2OK) status = api->terminate(c);
    api->free_instance(c);
    return (int)status;
}

#if defined(_WIN32)
static DWORD WINAPI thread_main(LPVOID argument)
#else
static void *thread_main(void *argument)
#endif
{
    run_instance(argument, "thread");
    return 0;
}

/* THREADS instances one after the other, then at once: the same outputs, and the two times. */
static int compare_threads(struct run *first, int threads)
{
    size_t cells = (size_t)first->steps * first->n_outputs;
    struct run *runs = calloc((size_t)(2 * threads), sizeof *runs);
    thread_t *handles = calloc((size_t)threads, sizeof *handles);
    double serial = 0.0, parallel = 0.0;
    int code = 0;
    for (int k = 0; k < 2 * threads; k++) {
        runs[k] = *first;
        runs[k].csv = NULL;
        runs[k].done = 0;
        runs[k].stepping = 0.0;
        runs[k].rows = calloc(cells + 1, sizeof(double));
    }
    double started = now();
    for (int k = 0; k < threads; k++) run_instance(&runs[k], "serial");
    serial = now() - started;
    started = now();
    for (int k = 0; k < threads; k++)
        if (start_thread(&handles[k], &runs[threads + k]) != 0) code = 1;
    for (int k = 0; k < threads && code == 0; k++) join_thread(handles[k]);
    parallel = now() - started;
    int identical = code == 0;
    for (int k = 0; k < 2 * threads; k++) {
        if (runs[k].code) code = runs[k].code;
        identical = identical && runs[k].done == first->done &&
                    memcmp(runs[k].rows, first->rows, cells * sizeof(double)) == 0;
    }
    printf("threads %d serial_seconds %.9f parallel_seconds %.9f identical %d\n", threads, serial, parallel,
           identical);
    for (int k = 0; k < 2 * threads; k++) free(runs[k].rows);
    free(runs);
    free(handles);
    return code ? code : identical ? 0 : 3;
}

int main(int argc, char **argv)
{
    if (argc < 5) {
        usage();
        return 1;
    }
    const char *fmu_dir = argv[1], *csv_path = argv[2];
    char *rest;
    double step = strtod(argv[3], &rest);
    long steps = strtol(argv[4], &rest, 10), cycles = 0, threads = 0;
    if (!(step > 0) || steps < 0) {
        usage();
        return 1;
    }
    struct model model;
    if (read_model(fmu_dir, &model) != 0) return 1;

    /* the -o outputs, resolved before anything is loaded */
    fmi2ValueReference *outputs = calloc((size_t)argc, sizeof *outputs);
    const char **output_names = calloc((size_t)argc, sizeof *output_names);
    size_t n_outputs = 0;
    for (int i = 5; i < argc; i++) {
        if (strcmp(argv[i], "-o") == 0 && i + 1 < argc) {
            const struct variable *v = find(&model, argv[++i]);
            if (!v || v->kind != KIND_REAL) {
                fprintf(stderr, "error: %s is not a Real variable of the FMU\n", argv[i]);
                return 1;
            }
            output_names[n_outputs] = v->name;
            outputs[n_outputs++] = v->vr;
        } else if ((strcmp(argv[i], "-c") == 0 || strcmp(argv[i], "-t") == 0) && i + 1 < argc) {
            long *count = argv[i][1] == 'c' ? &cycles : &threads;
            *count = strtol(argv[++i], &rest, 10);
            if (*rest || *count < 0) {
                usage();
                return 1;
            }
        } else if (strcmp(argv[i], "-s") == 0 && i + 1 < argc) {
            i++;
        } else {
            usage();
            return 1;
        }
    }

    char path[4096], uri[4200];
    snprintf(path, sizeof path, "%s/binaries/" PLATFORM "/%s" LIBRARY_SUFFIX, fmu_dir, model.identifier);
    void *library = open_library(path);
    if (!library) {
        fprintf(stderr, "error: dlopen: %s\n", library_error());
        return 1;
    }
    struct api api;
    if (load_api(library, &api) != 0) return 1;
    snprintf(uri, sizeof uri, "file://%s/resources", fmu_dir);

    struct run run = {&api, &model, argc, argv, uri, outputs, n_outputs, step, steps, NULL, NULL, 0, 0, 0.0};
    for (long k = 0; k < cycles && run.code == 0; k++) {
        int status = instance_cycle(&run);
        if (status != 0) {
            fprintf(stderr, "instance cycle %ld failed with fmi2%s\n", k, status_name((fmi2Status)status));
            run.code = 3;
        }
    }
    if (cycles) printf("cycles %ld\n", cycles);
    FILE *csv = run.code ? NULL : fopen(csv_path, "w");
    if (!csv) {
        if (!run.code) fprintf(stderr, "error: cannot write %s: %s\n", csv_path, strerror(errno));
        run.code = run.code ? run.code : 1;
    } else {
        fprintf(csv, "time");
        for (size_t k = 0; k < n_outputs; k++) fprintf(csv, ",%s", output_names[k]);
        fprintf(csv, "\n");
        run.csv = csv;
        run.rows = threads ? calloc((size_t)steps * n_outputs + 1, sizeof(double)) : NULL;
        run_instance(&run, "gear");
        fclose(csv);
        printf("steps %ld doStep_seconds %.9f per_step_us %.3f\n", run.done, run.stepping,
               run.done ? 1e6 * run.stepping / (double)run.done : 0.0);
        if (threads && run.code == 0) run.code = compare_threads(&run, (int)threads);
        free(run.rows);
    }
    fflush(stdout);

    int code = run.code;
    if (close_library(library) != 0) {
        fprintf(stderr, "error: dlclose: %s\n", library_error());
        code = 1;
    }
#if !defined(_WIN32)
    void *still_mapped = dlopen(path, RTLD_NOW | RTLD_NOLOAD);
    fprintf(stderr, "unloaded the FMU library%s\n", still_mapped ? " (it stays mapped until exit: NODELETE)" : "");
    if (still_mapped) dlclose(still_mapped);
#else
    fprintf(stderr, "unloaded the FMU library\n");
#endif
    free(outputs);
    free(output_names);
    free(model.guid);
    free(model.identifier);
    for (size_t i = 0; i < model.count; i++) free(model.variables[i].name);
    free(model.variables);
    return code;
}

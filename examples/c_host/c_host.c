/*
 * A minimal FMI 2.0 co-simulation master in C, for an FMU extracted to a folder.
 *
 *   c_host FMU_DIR OUT.csv STEP STEPS [-s NAME=VALUE]... [-o NAME]...
 *
 * It reads the GUID, model identifier and variables from FMU_DIR/modelDescription.xml, loads
 * FMU_DIR/binaries/linux64/<modelIdentifier>.so with dlopen, instantiates the FMU with a logger
 * callback and the resources URI, sets the -s values (parameters and inputs, by name, before
 * initialisation ends), takes STEPS communication steps of STEP seconds, writes the time and
 * the -o Real outputs after every step to OUT.csv, then terminates, frees the instance and
 * unloads the library with dlclose, as a real master does.
 *
 * Exit codes: 0 every call returned fmi2OK; 3 the FMU returned another status (the run stops
 * there, the instance is still freed and the library unloaded); 1 a usage, file or load error.
 * The FMU's log goes to stderr, one line per message; a timing line goes to stdout.
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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
    return strndup(found, (size_t)(close - found));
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
    X(FreeInstance, free_instance)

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
        *table[i].slot = dlsym(library, table[i].name);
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
    char *name = strndup(assignment, (size_t)(equals - assignment));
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

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void usage(void)
{
    fprintf(stderr, "usage: c_host FMU_DIR OUT.csv STEP STEPS [-s NAME=VALUE]... [-o NAME]...\n");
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
    long steps = strtol(argv[4], &rest, 10);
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
        } else if (strcmp(argv[i], "-s") == 0 && i + 1 < argc) {
            i++;
        } else {
            usage();
            return 1;
        }
    }

    char path[4096], uri[4200];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", fmu_dir, model.identifier);
    void *library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!library) {
        fprintf(stderr, "error: dlopen: %s\n", dlerror());
        return 1;
    }
    struct api api;
    if (load_api(library, &api) != 0) return 1;
    snprintf(uri, sizeof uri, "file://%s/resources", fmu_dir);

    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c = api.instantiate("gear", fmi2CoSimulation, model.guid, uri, &callbacks, fmi2False, fmi2True);
    if (!c) {
        fprintf(stderr, "error: fmi2Instantiate failed\n");
        dlclose(library);
        return 3;
    }
    int code = 0;
    fmi2Status status = api.setup_experiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    if (status == fmi2OK) status = api.enter_initialization(c);
    for (int i = 5; i < argc && status == fmi2OK; i++) {
        if (strcmp(argv[i], "-s") != 0) {
            i++;
            continue;
        }
        int result = set_value(&api, c, &model, argv[++i]);
        if (result < 0) code = 1;
        status = result < 0 ? fmi2Error : (fmi2Status)result;
    }
    if (status == fmi2OK) status = api.exit_initialization(c);

    FILE *csv = fopen(csv_path, "w");
    if (!csv) {
        fprintf(stderr, "error: cannot write %s: %s\n", csv_path, strerror(errno));
        code = 1;
    } else {
        fprintf(csv, "time");
        for (size_t k = 0; k < n_outputs; k++) fprintf(csv, ",%s", output_names[k]);
        fprintf(csv, "\n");
    }
    fmi2Real *values = calloc(n_outputs + 1, sizeof *values);
    double stepping = 0.0;
    long done = 0;
    for (; csv && status == fmi2OK && done < steps; done++) {
        double time = (double)done * step, started = now();
        status = api.do_step(c, time, step, fmi2True);
        stepping += now() - started;
        if (status != fmi2OK) {
            fprintf(stderr, "doStep at t = %.17g returned fmi2%s\n", time, status_name(status));
            break;
        }
        if (n_outputs) status = api.get_real(c, outputs, n_outputs, values);
        fprintf(csv, "%.17g", (double)(done + 1) * step);
        for (size_t k = 0; k < n_outputs; k++) fprintf(csv, ",%.17g", values[k]);
        fprintf(csv, "\n");
    }
    if (csv) fclose(csv);
    if (status != fmi2OK && code == 0) code = 3;
    printf("steps %ld doStep_seconds %.9f per_step_us %.3f\n", done, stepping,
           done ? 1e6 * stepping / (double)done : 0.0);
    fflush(stdout);

    api.terminate(c);
    api.free_instance(c);
    if (dlclose(library) != 0) {
        fprintf(stderr, "error: dlclose: %s\n", dlerror());
        code = 1;
    }
    void *still_mapped = dlopen(path, RTLD_NOW | RTLD_NOLOAD);
    fprintf(stderr, "unloaded the FMU library%s\n", still_mapped ? " (it stays mapped until exit: NODELETE)" : "");
    if (still_mapped) dlclose(still_mapped);
    free(values);
    free(outputs);
    free(output_names);
    return code;
}

/* fmi_loop: the FMI 2.0 calls of a co-simulation master, in C, for the FMUs' binaries on other
 * platforms (the same source is compiled with gcc for linux64 and with MinGW-w64 for win64, and
 * run under wine; tests/python/test_cross_platform.py compares the two).
 *
 *   fmi_loop loop CTRL_LIB CTRL_GUID PLANT_LIB PLANT_GUID STOP STEP OUT.csv CONN...
 *       The closed loop, Jacobi at a fixed STEP as `legsim run` steps it: every connection
 *       CONN = "c<vr>:p<vr>" (controller output to plant input) or "p<vr>:c<vr>" is set from the
 *       outputs of the previous communication point, then both FMUs step. OUT.csv has the time
 *       and every connection's value (%.17g) at each communication point.
 *   fmi_loop replay CTRL_LIB CTRL_GUID IN.csv STOP STEP OUT.csv CONN...
 *       The controller alone, its inputs read from IN.csv (an OUT.csv of `loop` with the same
 *       CONN list): its outputs for the very inputs of another run, to compare bit for bit.
 *   fmi_loop misuse LIB GUID VR
 *       Calls out of order or with bad arguments; prints each call's status. VR is a Real
 *       variable of the FMU.
 *   fmi_loop panic LIB GUID MODE_VR FAIL_TIME_VR
 *       The Faulty test FMU set to panic in its first step; prints the step's status and then
 *       that the process lived.
 *
 * Exit status 0 when every call returned what the mode expects, 1 otherwise, 2 on usage errors.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
typedef HMODULE lib_t;
static lib_t lib_open(const char *path) { return LoadLibraryA(path); }
static void *lib_sym(lib_t lib, const char *name) { return (void *)GetProcAddress(lib, name); }
#else
#include <dlfcn.h>
typedef void *lib_t;
static lib_t lib_open(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *lib_sym(lib_t lib, const char *name) { return dlsym(lib, name); }
#endif

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef int fmi2Status; /* fmi2OK 0, Warning 1, Discard 2, Error 3, Fatal 4, Pending 5 */

typedef void (*logger_t)(void *, const char *, fmi2Status, const char *, const char *, ...);
typedef struct {
    logger_t logger;
    void *(*allocate)(size_t, size_t);
    void (*free)(void *);
    void *step_finished;
    void *environment;
} callbacks_t;

typedef fmi2Component (*instantiate_t)(const char *, int, const char *, const char *,
                                        const callbacks_t *, fmi2Boolean, fmi2Boolean);
typedef fmi2Status (*setup_t)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean,
                              fmi2Real);
typedef fmi2Status (*call_t)(fmi2Component);
typedef fmi2Status (*real_t)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*set_real_t)(fmi2Component, const fmi2ValueReference *, size_t,
                                 const fmi2Real *);
typedef fmi2Status (*set_integer_t)(fmi2Component, const fmi2ValueReference *, size_t,
                                    const fmi2Integer *);
typedef fmi2Status (*step_t)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef void (*free_t)(fmi2Component);

typedef struct {
    instantiate_t instantiate;
    setup_t setup;
    call_t enter_init, exit_init, terminate;
    real_t get_real;
    set_real_t set_real;
    set_integer_t set_integer;
    step_t do_step;
    free_t free_instance;
} fmu_t;

static void logger(void *env, const char *name, fmi2Status status, const char *category,
                   const char *message, ...) {
    (void)env;
    va_list args;
    va_start(args, message);
    fprintf(stderr, "[%s %d %s] ", name, status, category);
    vfprintf(stderr, message, args);
    fprintf(stderr, "\n");
    va_end(args);
}

static const callbacks_t CALLBACKS = {logger, calloc, free, NULL, NULL};

static int load(const char *path, fmu_t *f) {
    lib_t lib = lib_open(path);
    if (!lib) {
        fprintf(stderr, "fmi_loop: cannot load %s\n", path);
        return 0;
    }
#define SYM(field, name)                                                                        \
    if (!(*(void **)&f->field = lib_sym(lib, name))) {                                          \
        fprintf(stderr, "fmi_loop: %s has no %s\n", path, name);                                \
        return 0;                                                                               \
    }
    SYM(instantiate, "fmi2Instantiate");
    SYM(setup, "fmi2SetupExperiment");
    SYM(enter_init, "fmi2EnterInitializationMode");
    SYM(exit_init, "fmi2ExitInitializationMode");
    SYM(terminate, "fmi2Terminate");
    SYM(get_real, "fmi2GetReal");
    SYM(set_real, "fmi2SetReal");
    SYM(set_integer, "fmi2SetInteger");
    SYM(do_step, "fmi2DoStep");
    SYM(free_instance, "fmi2FreeInstance");
#undef SYM
    return 1;
}

static fmi2Component start(const fmu_t *f, const char *name, const char *guid) {
    fmi2Component c = f->instantiate(name, 1 /* fmi2CoSimulation */, guid, NULL, &CALLBACKS, 0, 0);
    if (!c) fprintf(stderr, "fmi_loop: fmi2Instantiate(%s) returned NULL\n", name);
    return c;
}

static int initialise(const fmu_t *f, fmi2Component c, double stop) {
    return f->setup(c, 0, 0.0, 0.0, 1, stop) == 0 && f->enter_init(c) == 0 && f->exit_init(c) == 0;
}

typedef struct {
    int from_plant; /* 1: plant output -> controller input */
    fmi2ValueReference from, to;
} connection_t;

static int parse_connections(int n, char **args, connection_t *conns) {
    for (int i = 0; i < n; i++) {
        char a, b;
        if (sscanf(args[i], "%c%u:%c%u", &a, &conns[i].from, &b, &conns[i].to) != 4 ||
            !((a == 'p' && b == 'c') || (a == 'c' && b == 'p'))) {
            fprintf(stderr, "fmi_loop: bad connection %s\n", args[i]);
            return 0;
        }
        conns[i].from_plant = a == 'p';
    }
    return 1;
}

/* Reads the next row of a `loop` CSV into values (n columns after the time); 0 at its end. */
static int read_row(FILE *in, int n, double *values) {
    double t;
    if (fscanf(in, "%lf", &t) != 1) return 0;
    for (int i = 0; i < n; i++)
        if (fscanf(in, ",%lf", &values[i]) != 1) return 0;
    return 1;
}

/* The closed loop (plant != NULL) or the controller replaying the plant's outputs of `in`. */
static int run(const fmu_t *fc, fmi2Component c, const fmu_t *fp, fmi2Component p, FILE *in,
               double stop, double step, int n, char **names, const connection_t *conns,
               FILE *out) {
    fprintf(out, "time");
    for (int i = 0; i < n; i++) fprintf(out, ",%s", names[i]);
    fprintf(out, "\n");
    if (in) {
        int ch;
        while ((ch = fgetc(in)) != EOF && ch != '\n') {} /* the header */
    }
    double *values = calloc((size_t)n, sizeof *values);
    double *recorded = calloc((size_t)n, sizeof *recorded);
    long steps = (long)(stop / step + 0.5);
    for (long k = 0;; k++) {
        double t = (double)k * step;
        if (in && !read_row(in, n, recorded)) {
            fprintf(stderr, "fmi_loop: the replayed file ends before t = %g\n", t);
            return 1;
        }
        for (int i = 0; i < n; i++) {
            if (conns[i].from_plant && !p) {
                values[i] = recorded[i];
                continue;
            }
            const fmu_t *f = conns[i].from_plant ? fp : fc;
            if (f->get_real(conns[i].from_plant ? p : c, &conns[i].from, 1, &values[i]) != 0)
                return 1;
        }
        fprintf(out, "%.17g", t);
        for (int i = 0; i < n; i++) fprintf(out, ",%.17g", values[i]);
        fprintf(out, "\n");
        if (k == steps) break;
        /* Jacobi: every input from the outputs at t, then each FMU steps from t. */
        for (int i = 0; i < n; i++) {
            if (!conns[i].from_plant && !p) continue;
            const fmu_t *f = conns[i].from_plant ? fc : fp;
            if (f->set_real(conns[i].from_plant ? c : p, &conns[i].to, 1, &values[i]) != 0)
                return 1;
        }
        if (fc->do_step(c, t, step, 1) != 0 || (p && fp->do_step(p, t, step, 1) != 0)) {
            fprintf(stderr, "fmi_loop: fmi2DoStep failed at t = %g\n", t);
            return 1;
        }
    }
    return 0;
}

static int run_loop(int argc, char **argv, int replay) {
    /* loop: CTRL_LIB CTRL_GUID PLANT_LIB PLANT_GUID STOP STEP OUT CONN...
     * replay: CTRL_LIB CTRL_GUID IN STOP STEP OUT CONN... */
    int first = replay ? 8 : 9;
    if (argc <= first) return 2;
    fmu_t fc, fp;
    if (!load(argv[2], &fc) || (!replay && !load(argv[4], &fp))) return 1;
    double stop = atof(argv[first - 3]), step = atof(argv[first - 2]);
    int n = argc - first;
    connection_t *conns = calloc((size_t)n, sizeof *conns);
    if (!parse_connections(n, argv + first, conns)) return 2;
    fmi2Component c = start(&fc, "controller", argv[3]);
    fmi2Component p = replay ? NULL : start(&fp, "plant", argv[5]);
    if (!c || (!replay && !p) || !initialise(&fc, c, stop) || (p && !initialise(&fp, p, stop)))
        return 1;
    FILE *in = replay ? fopen(argv[4], "rb") : NULL;
    FILE *out = fopen(argv[first - 1], "wb");
    if ((replay && !in) || !out) return 1;
    int rc = run(&fc, c, &fp, p, in, stop, step, n, argv + first, conns, out);
    fclose(out);
    fc.terminate(c);
    fc.free_instance(c);
    if (p) {
        fp.terminate(p);
        fp.free_instance(p);
    }
    return rc;
}

static int expect(const char *what, fmi2Status got, fmi2Status want) {
    printf("%s: status %d (expected %d)\n", what, got, want);
    return got == want;
}

static int run_misuse(int argc, char **argv) {
    if (argc != 5) return 2;
    fmu_t f;
    if (!load(argv[2], &f)) return 1;
    fmi2ValueReference vr = (fmi2ValueReference)atoi(argv[4]), bad = 999999;
    int ok = 1;
    fmi2Component wrong = f.instantiate("wrong", 1, "{not-the-guid}", NULL, &CALLBACKS, 0, 0);
    printf("fmi2Instantiate with another GUID: %s (expected NULL)\n", wrong ? "an instance" : "NULL");
    ok &= wrong == NULL;
    fmi2Component c = start(&f, "misuse", argv[3]);
    if (!c) return 1;
    ok &= expect("fmi2DoStep before initialisation", f.do_step(c, 0.0, 0.001, 1), 3);
    fmi2Component d = start(&f, "misuse2", argv[3]);
    if (!d || !initialise(&f, d, 1.0)) return 1;
    double v = 0.0;
    ok &= expect("fmi2GetReal of an unknown value reference", f.get_real(d, &bad, 1, &v), 3);
    ok &= expect("fmi2GetReal into a null array", f.get_real(d, &vr, 1, NULL), 3);
    ok &= expect("fmi2DoStep with a negative step", f.do_step(d, 0.0, -1.0, 1), 3);
    f.free_instance(c);
    f.free_instance(d);
    printf("the process lived\n");
    return ok ? 0 : 1;
}

static int run_panic(int argc, char **argv) {
    if (argc != 6) return 2;
    fmu_t f;
    if (!load(argv[2], &f)) return 1;
    fmi2ValueReference mode_vr = (fmi2ValueReference)atoi(argv[4]);
    fmi2ValueReference fail_vr = (fmi2ValueReference)atoi(argv[5]);
    fmi2Component c = start(&f, "faulty", argv[3]);
    if (!c) return 1;
    fmi2Integer mode = 3; /* panic */
    fmi2Real fail_time = 0.0;
    if (f.set_integer(c, &mode_vr, 1, &mode) != 0 || f.set_real(c, &fail_vr, 1, &fail_time) != 0)
        return 1;
    if (!initialise(&f, c, 1.0)) return 1;
    fmi2Status status = f.do_step(c, 0.0, 0.1, 1);
    printf("fmi2DoStep of a panicking FMU: status %d\n", status);
    fmi2Status again = f.do_step(c, 0.1, 0.1, 1);
    printf("fmi2DoStep after it: status %d\n", again);
    f.free_instance(c);
    printf("the process lived\n");
    return status >= 3 && again >= 3 ? 0 : 1;
}

int main(int argc, char **argv) {
    int rc = 2;
    if (argc > 1 && strcmp(argv[1], "loop") == 0) rc = run_loop(argc, argv, 0);
    else if (argc > 1 && strcmp(argv[1], "replay") == 0) rc = run_loop(argc, argv, 1);
    else if (argc > 1 && strcmp(argv[1], "misuse") == 0) rc = run_misuse(argc, argv);
    else if (argc > 1 && strcmp(argv[1], "panic") == 0) rc = run_panic(argc, argv);
    if (rc == 2) fprintf(stderr, "usage: see the comment at the top of fmi_loop.c\n");
    return rc;
}

/* Full FMI 2.0 CS lifecycle of a packaged WheelRail.so, loaded with dlopen like an importer
 * does; run under valgrind by scripts/memcheck.sh.
 *   driver <path/to/WheelRail.so> <file:-URI of resources/> <GUID> [LOADS [close|keep [full|short]]]
 * LOADS (default 1) times: dlopen, the lifecycle, and dlclose unless "keep". "short" runs a
 * reduced lifecycle per load (instantiate, initialize, 10 steps, get, set, terminate, free)
 * so that many load/unload cycles stay fast under valgrind.
 * Exit code 0 when every call returned the expected status. */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef struct {
  void (*logger)(void *, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
  void *(*allocateMemory)(size_t, size_t);
  void (*freeMemory)(void *);
  void (*stepFinished)(void *, fmi2Status);
  void *componentEnvironment;
} fmi2CallbackFunctions;

static int messages = 0;
static void logger(void *env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String format, ...) {
  char buf[4096];
  va_list ap;
  va_start(ap, format);
  vsnprintf(buf, sizeof buf, format, ap);
  va_end(ap);
  (void)env; (void)name; (void)category;
  messages++;
  if (status >= fmi2Error) fprintf(stderr, "  [log %d] %s\n", status, buf);
}

static void *lib;
static void *sym(const char *name) {
  void *p = dlsym(lib, name);
  if (!p) { fprintf(stderr, "missing symbol %s\n", name); exit(2); }
  return p;
}

static int failures = 0;
#define EXPECT(call, want) do { fmi2Status s_ = (call); if (s_ != (want)) { \
  fprintf(stderr, "line %d: %s returned %d, expected %d\n", __LINE__, #call, s_, want); failures++; } } while (0)

static int lifecycle(char **argv);
static int short_lifecycle(char **argv);

int main(int argc, char **argv) {
  if (argc < 4) { fprintf(stderr, "usage: driver SO URI GUID [LOADS [close|keep]]\n"); return 2; }
  int loads = argc > 4 ? atoi(argv[4]) : 1;
  int close_lib = !(argc > 5 && strcmp(argv[5], "keep") == 0);
  int brief = argc > 6 && strcmp(argv[6], "short") == 0;
  int rc = 0;
  for (int i = 0; i < loads; i++) {
    rc |= brief ? short_lifecycle(argv) : lifecycle(argv);
    if (close_lib) dlclose(lib);
  }
  printf("%d load(s), dlclose %s, %s lifecycle\n", loads, close_lib ? "yes" : "no", brief ? "short" : "full");
  return rc;
}

static int lifecycle(char **argv) {
  lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
  if (!lib) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 2; }
  fmi2Component (*inst)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean) = sym("fmi2Instantiate");
  void (*freeinst)(fmi2Component) = sym("fmi2FreeInstance");
  fmi2Status (*setup)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) = sym("fmi2SetupExperiment");
  fmi2Status (*enter)(fmi2Component) = sym("fmi2EnterInitializationMode");
  fmi2Status (*exit_)(fmi2Component) = sym("fmi2ExitInitializationMode");
  fmi2Status (*terminate)(fmi2Component) = sym("fmi2Terminate");
  fmi2Status (*reset)(fmi2Component) = sym("fmi2Reset");
  fmi2Status (*getReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *) = sym("fmi2GetReal");
  fmi2Status (*setReal)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *) = sym("fmi2SetReal");
  fmi2Status (*getString)(fmi2Component, const fmi2ValueReference *, size_t, fmi2String *) = sym("fmi2GetString");
  fmi2Status (*setString)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2String *) = sym("fmi2SetString");
  fmi2Status (*doStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) = sym("fmi2DoStep");
  fmi2Status (*getState)(fmi2Component, fmi2FMUstate *) = sym("fmi2GetFMUstate");
  fmi2Status (*setState)(fmi2Component, fmi2FMUstate) = sym("fmi2SetFMUstate");
  fmi2Status (*freeState)(fmi2Component, fmi2FMUstate *) = sym("fmi2FreeFMUstate");
  fmi2Status (*stateSize)(fmi2Component, fmi2FMUstate, size_t *) = sym("fmi2SerializedFMUstateSize");
  fmi2Status (*serialize)(fmi2Component, fmi2FMUstate, fmi2Byte *, size_t) = sym("fmi2SerializeFMUstate");
  fmi2Status (*deserialize)(fmi2Component, const fmi2Byte *, size_t, fmi2FMUstate *) = sym("fmi2DeSerializeFMUstate");
  fmi2Status (*dirDer)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2ValueReference *, size_t, const fmi2Real *, fmi2Real *) = sym("fmi2GetDirectionalDerivative");

  fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
  const fmi2ValueReference outs[] = {1000, 1001, 1010, 1050, 1095};
  fmi2Real v[5];
  for (int round = 0; round < 3; round++) {
    fmi2Component a = inst("a", fmi2CoSimulation, argv[3], argv[2], &cb, 0, 1);
    fmi2Component b = inst("b", fmi2CoSimulation, argv[3], argv[2], &cb, 0, 0);
    if (!a || !b) { fprintf(stderr, "fmi2Instantiate returned NULL\n"); return 1; }
    fmi2ValueReference vr_flat = 110, vr_speed = 1, vr_prof = 116;
    fmi2Real flat = 0.5e-3, speed = 20.0, nan_ = 0.0 / 0.0;
    EXPECT(setReal(a, &vr_flat, 1, &flat), fmi2OK);
    EXPECT(setReal(a, &vr_speed, 1, &nan_), fmi2Error);
    EXPECT(setup(a, 0, 0.0, 0.0, 1, 1.0), fmi2OK);
    EXPECT(enter(a), fmi2OK);
    EXPECT(exit_(a), fmi2OK);
    for (int k = 0; k < 100; k++) EXPECT(doStep(a, k * 1e-4, 1e-4, 1), fmi2OK);
    EXPECT(getReal(a, outs, 5, v), fmi2OK);
    EXPECT(setReal(a, &vr_speed, 1, &speed), fmi2OK);
    fmi2String prof = NULL;
    EXPECT(getString(a, &vr_prof, 1, &prof), fmi2OK);
    /* FMU state: get, serialize, deserialize into b, continue both. */
    fmi2FMUstate st = NULL, st2 = NULL;
    size_t size = 0;
    EXPECT(getState(a, &st), fmi2OK);
    EXPECT(stateSize(a, st, &size), fmi2OK);
    fmi2Byte *buf = malloc(size);
    EXPECT(serialize(a, st, buf, size), fmi2OK);
    EXPECT(setup(b, 0, 0.0, 0.0, 1, 1.0), fmi2OK);
    EXPECT(enter(b), fmi2OK);
    EXPECT(exit_(b), fmi2OK);
    EXPECT(deserialize(b, buf, size, &st2), fmi2OK);
    EXPECT(setState(b, st2), fmi2OK);
    buf[size / 2] ^= 1;
    fmi2FMUstate bad = NULL;
    EXPECT(deserialize(b, buf, size, &bad), fmi2Error);
    free(buf);
    EXPECT(freeState(b, &st2), fmi2OK);
    for (int k = 100; k < 150; k++) {
      EXPECT(doStep(a, k * 1e-4, 1e-4, 1), fmi2OK);
      EXPECT(doStep(b, k * 1e-4, 1e-4, 1), fmi2OK);
    }
    EXPECT(setState(a, st), fmi2OK);
    EXPECT(freeState(a, &st), fmi2OK);
    fmi2ValueReference unk = 1000, known = 500;
    fmi2Real seed = 1.0, d = 0.0;
    EXPECT(dirDer(a, &unk, 1, &known, 1, &seed, &d), fmi2OK);
    /* Error path: a missing profile fails initialization, reset recovers. */
    EXPECT(reset(b), fmi2OK);
    fmi2String missing = "profiles/missing.csv";
    EXPECT(setString(b, &vr_prof, 1, &missing), fmi2OK);
    EXPECT(setup(b, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
    EXPECT(enter(b), fmi2OK);
    EXPECT(exit_(b), fmi2Error);
    EXPECT(reset(b), fmi2OK);
    EXPECT(setup(b, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
    EXPECT(enter(b), fmi2OK);
    EXPECT(exit_(b), fmi2OK);
    EXPECT(doStep(b, 0.0, 1e-3, 1), fmi2OK);
    /* An FMU state left unfreed is freed with its instance? No: the importer must free
     * it; here every state is freed. Illegal call after terminate. */
    EXPECT(terminate(a), fmi2OK);
    EXPECT(doStep(a, 0.015, 1e-4, 1), fmi2Error);
    freeinst(a);
    freeinst(b);
  }
  freeinst(NULL);
  printf("lifecycle done: 3 rounds x 2 instances, %d log messages, %d failures\n", messages, failures);
  return failures ? 1 : 0;
}

/* One instance through the states that build every lazily initialized table: instantiate,
 * set a parameter, initialize, 10 steps, get outputs, terminate, free. */
static int short_lifecycle(char **argv) {
  lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
  if (!lib) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 2; }
  fmi2Component (*inst)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean) = sym("fmi2Instantiate");
  void (*freeinst)(fmi2Component) = sym("fmi2FreeInstance");
  fmi2Status (*setup)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) = sym("fmi2SetupExperiment");
  fmi2Status (*enter)(fmi2Component) = sym("fmi2EnterInitializationMode");
  fmi2Status (*exit_)(fmi2Component) = sym("fmi2ExitInitializationMode");
  fmi2Status (*terminate)(fmi2Component) = sym("fmi2Terminate");
  fmi2Status (*getReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *) = sym("fmi2GetReal");
  fmi2Status (*setReal)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *) = sym("fmi2SetReal");
  fmi2Status (*doStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) = sym("fmi2DoStep");
  fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
  const fmi2ValueReference outs[] = {1000, 1001, 1010, 1050, 1095};
  fmi2Real v[5];
  fmi2Component a = inst("a", fmi2CoSimulation, argv[3], argv[2], &cb, 0, 1);
  if (!a) { fprintf(stderr, "fmi2Instantiate returned NULL\n"); return 1; }
  fmi2ValueReference vr_flat = 110;
  fmi2Real flat = 0.5e-3;
  EXPECT(setReal(a, &vr_flat, 1, &flat), fmi2OK);
  EXPECT(setup(a, 0, 0.0, 0.0, 1, 1.0), fmi2OK);
  EXPECT(enter(a), fmi2OK);
  EXPECT(exit_(a), fmi2OK);
  for (int k = 0; k < 10; k++) EXPECT(doStep(a, k * 1e-4, 1e-4, 1), fmi2OK);
  EXPECT(getReal(a, outs, 5, v), fmi2OK);
  EXPECT(terminate(a), fmi2OK);
  freeinst(a);
  return failures ? 1 : 0;
}

/*
 * The Python / numba runtime symbols the compiled kernel names, for a library with no Python.
 *
 * numba's cfunc wrapper reaches these only when the compiled code raised an exception (a
 * ZeroDivisionError, say): it takes the GIL, turns the exception into a Python error, prints it
 * as "unraisable" and returns whatever its return slot holds (0 for an int64). Here each of
 * them records the failure in a thread-local flag and returns safely (NULL for an object), so
 * the C layer must check gearset_runtime_failed() after a call whose result it trusts, and call
 * gearset_runtime_clear() before the next. NRT_Free and NRT_MemInfo_call_dtor are named by the
 * reference counting of arrays; the kernel's arrays own no memory (they view the caller's
 * arenas), so those are never reached either, and they free nothing (nothing here allocated).
 *
 * The list is what `nm -u` of the kernel's object shows outside libc/libm; a symbol missing
 * here fails the link (-z defs on linux, always on Windows), it cannot go unnoticed.
 */
#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#define GEARSET_API __declspec(dllexport)
#define GEARSET_INTERNAL
#define GEARSET_TLS _Thread_local
#else
#define GEARSET_API __attribute__((visibility("default")))
#define GEARSET_INTERNAL __attribute__((visibility("hidden")))
/* initial-exec: no __tls_get_addr, so the library needs nothing of ld.so; its 16 bytes come
   from the static TLS surplus glibc keeps for libraries loaded with dlopen */
#define GEARSET_TLS _Thread_local __attribute__((tls_model("initial-exec")))
#endif

/* nonzero once compiled code on this thread raised; the message of the error, when it had one */
static GEARSET_TLS int gearset_runtime_error = 0;
static GEARSET_TLS const char *gearset_runtime_message = NULL;

static void fail(const char *message) {
    gearset_runtime_error = 1;
    if (message != NULL && gearset_runtime_message == NULL) {
        gearset_runtime_message = message;
    }
}

GEARSET_API int gearset_runtime_failed(void) { return gearset_runtime_error; }

/* the first error's message since the last clear (a constant string of the library), or NULL */
GEARSET_API const char *gearset_runtime_error_message(void) { return gearset_runtime_message; }

GEARSET_API void gearset_runtime_clear(void) {
    gearset_runtime_error = 0;
    gearset_runtime_message = NULL;
}

/* the exception types numba names: only their addresses are used, as PyObject * arguments */
GEARSET_INTERNAL void *PyExc_RuntimeError = NULL;
GEARSET_INTERNAL void *PyExc_StopIteration = NULL;
GEARSET_INTERNAL void *PyExc_SystemError = NULL;

/* the GIL: a state slot numba passes back to release */
GEARSET_INTERNAL void numba_gil_ensure(void *state) {
    (void)state;
    fail("exception raised in compiled code");
}
GEARSET_INTERNAL void numba_gil_release(void *state) { (void)state; }

/* building and raising the exception object: no object, the flag says it */
GEARSET_INTERNAL void *numba_unpickle(const char *data, int n, const char *hashed) {
    (void)data;
    (void)n;
    (void)hashed;
    fail(NULL);
    return NULL;
}
GEARSET_INTERNAL void *numba_runtime_build_excinfo_struct(void *struct_gv, void *exc_args) {
    (void)struct_gv;
    (void)exc_args;
    fail(NULL);
    return NULL;
}
GEARSET_INTERNAL void numba_do_raise(void *exc_packed) {
    (void)exc_packed;
    fail(NULL);
}
GEARSET_INTERNAL void *PyBytes_FromStringAndSize(const char *data, int64_t n) {
    (void)data;
    (void)n;
    fail(NULL);
    return NULL;
}
GEARSET_INTERNAL void *PyUnicode_FromString(const char *text) {
    (void)text;
    fail(NULL);
    return NULL;
}
GEARSET_INTERNAL void PyErr_SetString(void *type, const char *message) {
    (void)type;
    fail(message);
}
GEARSET_INTERNAL void PyErr_SetNone(void *type) {
    (void)type;
    fail("StopIteration");
}
GEARSET_INTERNAL void PyErr_Clear(void) {}
GEARSET_INTERNAL void PyErr_WriteUnraisable(void *where) {
    (void)where;
    fail(NULL);
}
GEARSET_INTERNAL void Py_DecRef(void *object) { (void)object; }

/* reference counting of arrays that own memory: none do here */
GEARSET_INTERNAL void NRT_MemInfo_call_dtor(void *meminfo) {
    (void)meminfo;
    fail("NRT_MemInfo_call_dtor: an array owning memory was released");
}
GEARSET_INTERNAL void NRT_Free(void *pointer) {
    (void)pointer;
    fail("NRT_Free: memory the runtime did not allocate");
}

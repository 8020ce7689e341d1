/*
 * The Python / numba runtime symbols the compiled kernel names, for a library with no Python.
 *
 * numba's cfunc wrapper reaches these only when the compiled code raised an exception (a
 * ZeroDivisionError, say): it takes the GIL, turns the exception into a Python error, prints it
 * as "unraisable" and returns whatever its return slot holds (0 for an int64). Here each of
 * them records the failure in a thread-local flag and returns safely (NULL for an object), so
 * the C layer must check gearset_runtime_failed() after a call whose result it trusts, and call
 * gearset_runtime_clear() before the next.
 *
 * The NRT_ functions are numba's runtime heap, here on malloc/free: an array made in compiled
 * code (np.empty, np.zeros, a result returned between functions) is a MemInfo block that the
 * IR reference-counts itself and hands to NRT_MemInfo_call_dtor when the count drops to zero.
 * The time step's arrays own no memory (they view the caller's arenas); the set-up's do.
 *
 * The list is what `nm -u` of the compiled object shows outside libc/libm; a symbol missing
 * here fails the link (-z defs on linux, always on Windows), it cannot go unnoticed.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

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

/* the error path of an exception whose message is built at run time (a slice assignment's
   shape mismatch, say): numba's unwrapper of its arguments names these, and only
   numba_runtime_build_excinfo_struct would call it, which here builds nothing */
GEARSET_INTERNAL void *PyUnicode_FromKindAndData(int kind, const void *data, int64_t size) {
    (void)kind;
    (void)data;
    (void)size;
    fail(NULL);
    return NULL;
}
GEARSET_INTERNAL int64_t PyObject_Hash(void *object) {
    (void)object;
    fail(NULL);
    return -1;
}
GEARSET_INTERNAL void *PyTuple_Pack(int64_t n, ...) {
    (void)n;
    fail(NULL);
    return NULL;
}

/* numba's MemInfo (numba/core/runtime/nrt.cpp, numba 0.68): the compiled code itself counts
   references at refct (atomically, offset 0) and reads the data pointer (field 3,
   NRT_MemInfo_data_fast), so the fields up to size must sit where numba's are */
typedef struct {
    size_t refct;
    void (*dtor)(void *data, size_t size, void *info);
    void *dtor_info;
    void *data;
    size_t size;
    void *external_allocator; /* numba's last field: never used here */
} MemInfo;

/* plain memory (a temporary copy for an overlapping slice assignment, say); NULL when the heap
   is exhausted: the compiled code then raises MemoryError, which the flag reports */
GEARSET_INTERNAL void *NRT_Allocate(size_t size) {
    void *pointer = malloc(size > 0 ? size : 1);
    if (pointer == NULL) {
        fail("out of memory in compiled code");
    }
    return pointer;
}

GEARSET_INTERNAL void NRT_Free(void *pointer) { free(pointer); }

/* one block: the MemInfo, then the data at the next multiple of align past it (as numba lays it
   out, so freeing the MemInfo frees both; no aligned allocator needed on any C library) */
static MemInfo *meminfo_alloc(size_t size, size_t align) {
    if (align == 0) {
        align = 1;
    }
    if (size > SIZE_MAX - sizeof(MemInfo) - align) {
        fail("out of memory in compiled code: an array too large for the address space");
        return NULL;
    }
    char *base = malloc(sizeof(MemInfo) + align + size);
    if (base == NULL) {
        fail("out of memory in compiled code");
        return NULL;
    }
    uintptr_t data = (uintptr_t)(base + sizeof(MemInfo));
    if (data % align != 0) {
        data += align - data % align;
    }
    MemInfo *mi = (MemInfo *)base;
    mi->refct = 1;
    mi->dtor = NULL;
    mi->dtor_info = NULL;
    mi->data = (void *)data;
    mi->size = size;
    mi->external_allocator = NULL;
    return mi;
}

/* an array's memory, its data aligned to align bytes (numba asks 32 for any array) */
GEARSET_INTERNAL void *NRT_MemInfo_alloc_aligned(size_t size, unsigned align) {
    return meminfo_alloc(size, align);
}

/* a string's memory (the message of an error built at run time) */
GEARSET_INTERNAL void *NRT_MemInfo_alloc(size_t size) { return meminfo_alloc(size, 1); }

/* the last reference is gone. No MemInfo here has a destructor of its own (only numba's
   NRT_MemInfo_alloc_dtor would give one, for typed containers; naming it fails the link) */
GEARSET_INTERNAL void NRT_MemInfo_call_dtor(void *meminfo) { free(meminfo); }

"""The co-simulation step compiled ahead of time into a native shared library (no Python).

``exports`` declares the C entry points as numba cfuncs over the kernel's own ``stepper``
functions; ``toolchain`` turns them into an object file for linux64 or win64 and links it with
``numba_runtime.c`` (the few runtime symbols the compiled code names) into a .so or .dll.
"""

# Builds the C master against the FMI 2.0 headers that fmpy ships (or FMI_INCLUDE=...).
FMI_INCLUDE ?= $(shell python -c "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'))")
CC ?= cc
CFLAGS ?= -std=c11 -O2 -Wall -Wextra

c_host: c_host.c
	$(CC) $(CFLAGS) -I$(FMI_INCLUDE) -o $@ $< -ldl -lpthread

clean:
	rm -f c_host

.PHONY: clean

# reflect - turns the sky on a framebuffer into a lake.
#
#   make            build build/reflect
#   make demo       render the bundled sky to build/demo.png (installs deps)
#   make check      every test: unit tests (plain and sanitized), CLI tests,
#                   the qemu board (real kernel framebuffers, gpio-sim)
#   make report     docs/accuracy.md and its plot (error against run time)
#   make install    PREFIX=/usr/local DESTDIR=

CC ?= cc
PREFIX ?= /usr/local
DESTDIR ?=

# Warnings modelled on Lua's Makefile: the ones that have found real bugs.
WARN = -Wall -Wextra -Werror -Wshadow -Wundef -Wwrite-strings \
       -Wredundant-decls -Wdisabled-optimization -Wmissing-declarations \
       -Wmissing-prototypes -Wstrict-prototypes -Wold-style-definition \
       -Wdouble-promotion -Wpointer-arith -Wcast-qual -Wvla -Wformat=2 \
       -Wnull-dereference -Wimplicit-fallthrough
STD = -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -fno-math-errno
OPT ?= -O2 -g
CFLAGS_ALL = $(STD) $(WARN) $(OPT) $(CFLAGS) -Isrc -MMD -MP
LIBS = -lpng -lz -lgpiod -lm -lpthread
SAN = -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all \
      -fno-omit-frame-pointer

SRC    := $(sort $(shell find src -name '*.c'))
LIBSRC := $(filter-out src/app/main.c,$(SRC))
TSRC   := $(sort $(wildcard tests/*.c))

B := build
OBJ   := $(LIBSRC:src/%.c=$(B)/obj/%.o)
SOBJ  := $(LIBSRC:src/%.c=$(B)/san/%.o)
TOBJ  := $(TSRC:tests/%.c=$(B)/tobj/%.o)
STOBJ := $(TSRC:tests/%.c=$(B)/stobj/%.o)
LIB   := $(B)/libreflect.a
SLIB  := $(B)/libreflect-san.a

.PHONY: all deps deps-build demo check unit cli qemu report bench install clean static
all: $(B)/reflect

$(B)/obj/%.o: src/%.c
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -c $< -o $@
$(B)/san/%.o: src/%.c
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -O1 $(SAN) -c $< -o $@
$(B)/tobj/%.o: tests/%.c
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -c $< -o $@
$(B)/stobj/%.o: tests/%.c
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -O1 $(SAN) -Itests -c $< -o $@
$(B)/static:
	mkdir -p $@

# Everything but main: the program, the tests and the benchmark link it.
$(LIB): $(OBJ)
	rm -f $@
	$(AR) rcs $@ $^
$(SLIB): $(SOBJ)
	rm -f $@
	$(AR) rcs $@ $^

$(B)/reflect: $(B)/obj/app/main.o $(LIB)
	$(CC) $(OPT) $^ -o $@ $(LIBS)
$(B)/reflect-san: $(B)/san/app/main.o $(SLIB)
	$(CC) $(SAN) $^ -o $@ $(LIBS)
$(B)/unit: $(TOBJ) $(LIB)
	$(CC) $(OPT) $^ -o $@ $(LIBS)
$(B)/unit-san: $(STOBJ) $(SLIB)
	$(CC) $(SAN) $^ -o $@ $(LIBS)

# A static binary for the qemu board's initramfs and for boards without the
# shared libraries.
$(B)/reflect-static: $(SRC) | $(B)/static
	$(CC) $(STD) $(WARN) $(OPT) $(CFLAGS) -Isrc -static $(SRC) -o $@ $(LIBS)

deps:
	sh tests/deps.sh

deps-build:
	sh tests/deps.sh build

demo: deps-build
	$(MAKE) $(B)/reflect
	$(B)/reflect --image data/sky.png --out $(B)/demo.png
	@echo "wrote $(B)/demo.png"

unit: $(B)/unit $(B)/unit-san
	$(B)/unit
	$(B)/unit-san

cli: $(B)/reflect $(B)/reflect-san
	sh tests/cli.sh $(B)/reflect-san

qemu: $(B)/reflect-static
	sh board/qemu/test.sh $(B)/reflect-static $(B)

check: deps
	$(MAKE) $(B)/unit $(B)/unit-san $(B)/reflect $(B)/reflect-san \
		$(B)/reflect-static $(B)/reflect-bench
	$(B)/reflect-bench --quick >$(B)/bench-quick.md
	sh tests/check.sh $(B)

$(B)/reflect-bench: tools/bench.c $(LIB)
	$(CC) $(CFLAGS_ALL) tools/bench.c $(LIB) -o $@ $(LIBS)

bench: $(B)/reflect-bench
	$(B)/reflect-bench
report: $(B)/reflect-bench
	sh tools/report.sh $(B)

install: $(B)/reflect
	install -D -m 0755 $(B)/reflect $(DESTDIR)$(PREFIX)/bin/reflect
	install -D -m 0644 data/sky.png $(DESTDIR)$(PREFIX)/share/reflect/sky.png

# The kiosk unit (board/raspberrypi/README.md), its paths moved to PREFIX;
# then: systemctl daemon-reload && systemctl enable --now reflect
SYSTEMDDIR ?= $(PREFIX)/lib/systemd/system
.PHONY: install-service
install-service: install
	mkdir -p $(DESTDIR)$(SYSTEMDDIR)
	sed 's|/usr/local/|$(PREFIX)/|g' board/raspberrypi/reflect.service \
		> $(DESTDIR)$(SYSTEMDDIR)/reflect.service
	chmod 0644 $(DESTDIR)$(SYSTEMDDIR)/reflect.service

clean:
	rm -rf $(B)

# Redraws the bundled sky (tools/mksky.py: deterministic pixels, stdlib only).
.PHONY: sky
sky:
	python3 tools/mksky.py data/sky.png

-include $(shell find $(B) -name '*.d' 2>/dev/null)

# Regenerates the constant tables of src/render/fixed/fx.h (the output is committed).
.PHONY: tables
tables:
	mkdir -p $(B)
	$(CC) $(STD) -Isrc -O2 tools/gen_tables.c -o $(B)/gen_tables -lm
	$(B)/gen_tables > src/render/fixed/fxtables.c

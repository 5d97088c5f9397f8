# reflect - turns the sky on a framebuffer into a lake.
#
#   make            build build/reflect
#   make demo       render the bundled sky to build/demo.png (installs deps)
#   make check      every test: unit tests (plain and sanitized), CLI tests,
#                   the Raspberry Pi builds under qemu-user, the qemu board
#                   (real kernel framebuffers, gpio-sim)
#   make arm        only the Raspberry Pi builds and their tests (tests/arm.sh)
#   make report     docs/accuracy.md and its plot (error against run time),
#                   the accuracy claim on random scenes, and the Pi builds'
#                   instructions per water pixel under qemu-user
#   make install    PREFIX=/usr/local DESTDIR=
#   make CROSS=aarch64-linux-gnu     the same for a 64-bit Raspberry Pi OS,
#   make CROSS=arm-linux-gnueabihf   or a 32-bit one, in build/aarch64 and
#                   build/armhf (board/raspberrypi/README.md)

CC ?= cc
PREFIX ?= /usr/local
DESTDIR ?=
PKG_CONFIG ?= pkg-config
B := build

# Cross builds use the Debian cross compiler of that triplet and the Pi's
# libraries from Debian's multiarch packages (libpng-dev:arm64 and so on).
# 32-bit: ARMv7 with NEON and VFPv4, the least a Pi 2, 3 or Zero 2 offers
# and what Raspberry Pi OS's armhf builds for.
CROSS ?=
ifneq ($(CROSS),)
CC := $(CROSS)-gcc
AR := $(CROSS)-ar
ARCH := $(if $(filter arm-linux-gnueabihf,$(CROSS)),armhf,$(firstword $(subst -, ,$(CROSS))))
B := build/$(ARCH)
PKG_CONFIG := PKG_CONFIG_LIBDIR=/usr/lib/$(CROSS)/pkgconfig:/usr/share/pkgconfig pkg-config
endif
ARCHFLAGS_arm-linux-gnueabihf = -march=armv7-a -mfpu=neon-vfpv4 -mfloat-abi=hard
ARCHFLAGS = $(ARCHFLAGS_$(CROSS))

# Warnings modelled on Lua's Makefile: the ones that have found real bugs.
WARN = -Wall -Wextra -Werror -Wshadow -Wundef -Wwrite-strings \
       -Wredundant-decls -Wdisabled-optimization -Wmissing-declarations \
       -Wmissing-prototypes -Wstrict-prototypes -Wold-style-definition \
       -Wdouble-promotion -Wpointer-arith -Wcast-qual -Wvla -Wformat=2 \
       -Wnull-dereference -Wimplicit-fallthrough
# 64-bit off_t and ino_t on 32-bit ARM too, so that stat and readdir do
# not fail with EOVERFLOW on large file systems (a no-op on 64-bit targets).
# Not _TIME_BITS=64: Debian 12's armhf libgpiod is built with a 32-bit
# time_t, and struct gpiod_line_event (a struct timespec inside) would no
# longer match it; reflect reads only monotonic clocks, which 2038 leaves
# alone.
STD = -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -fno-math-errno \
      -D_FILE_OFFSET_BITS=64
OPT ?= -O2 -g
PKGS = libpng zlib libgpiod libturbojpeg
PKG_CFLAGS = $(shell $(PKG_CONFIG) --cflags $(PKGS))
# A function or table of its own section each, so that the installed
# binary's link drops what only the tests and the benchmark call (the
# accuracy measure, the guard checks, conditioning: tests/symbols.sh).
SECTIONS = -ffunction-sections -fdata-sections
CFLAGS_ALL = $(STD) $(WARN) $(OPT) $(SECTIONS) $(ARCHFLAGS) $(CFLAGS) \
	     $(PKG_CFLAGS) -Isrc -MMD -MP
LDFLAGS_ALL = $(OPT) $(ARCHFLAGS) $(LDFLAGS)
GC = -Wl,--gc-sections
LIBS = $(shell $(PKG_CONFIG) --libs $(PKGS)) -lm -lpthread
LIBS_STATIC = $(shell $(PKG_CONFIG) --static --libs $(PKGS)) -lm -lpthread
SAN = -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all \
      -fno-omit-frame-pointer

SRC    := $(sort $(shell find src -name '*.c'))
LIBSRC := $(filter-out src/app/main.c,$(SRC))
TSRC   := $(sort $(wildcard tests/*.c))

OBJ   := $(LIBSRC:src/%.c=$(B)/obj/%.o)
SOBJ  := $(LIBSRC:src/%.c=$(B)/san/%.o)
TOBJ  := $(TSRC:tests/%.c=$(B)/tobj/%.o)
STOBJ := $(TSRC:tests/%.c=$(B)/stobj/%.o)
LIB   := $(B)/libreflect.a
SLIB  := $(B)/libreflect-san.a

.PHONY: all deps deps-build demo check unit cli arm qemu report bench install clean
all: $(B)/reflect

# Objects depend on the Makefile too: a change of flags rebuilds them.
$(B)/obj/%.o: src/%.c Makefile
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -c $< -o $@
$(B)/san/%.o: src/%.c Makefile
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -O1 $(SAN) -c $< -o $@
$(B)/tobj/%.o: tests/%.c Makefile
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -Itests -c $< -o $@
$(B)/stobj/%.o: tests/%.c Makefile
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_ALL) -O1 $(SAN) -Itests -c $< -o $@

# Everything but main: the program, the tests and the benchmark link it.
$(LIB): $(OBJ)
	rm -f $@
	$(AR) rcs $@ $^
$(SLIB): $(SOBJ)
	rm -f $@
	$(AR) rcs $@ $^

$(B)/reflect: $(B)/obj/app/main.o $(LIB)
	$(CC) $(LDFLAGS_ALL) $(GC) $^ -o $@ $(LIBS)
$(B)/reflect-san: $(B)/san/app/main.o $(SLIB)
	$(CC) $(LDFLAGS_ALL) $(SAN) $^ -o $@ $(LIBS)
$(B)/unit: $(TOBJ) $(LIB)
	$(CC) $(LDFLAGS_ALL) $^ -o $@ $(LIBS)
$(B)/unit-san: $(STOBJ) $(SLIB)
	$(CC) $(LDFLAGS_ALL) $(SAN) $^ -o $@ $(LIBS)

# A static binary for the qemu board's initramfs and for boards without the
# shared libraries: the same objects as build/reflect.
$(B)/reflect-static: $(B)/obj/app/main.o $(LIB)
	$(CC) $(LDFLAGS_ALL) $(GC) -static $^ -o $@ $(LIBS_STATIC)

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

arm: $(B)/reflect
	sh tests/arm.sh $(B)

qemu: $(B)/reflect-static
	sh board/qemu/test.sh $(B)/reflect-static $(B)

check: deps
	$(MAKE) $(B)/unit $(B)/unit-san $(B)/reflect $(B)/reflect-san \
		$(B)/reflect-static $(B)/reflect-bench $(B)/reflect-accuracy \
		$(B)/fxtables.c $(SLIB)
	$(B)/reflect-bench --quick >$(B)/bench-quick.md
	$(FUZZ_ENV) sh tests/check.sh $(B)

$(B)/reflect-bench: tools/bench.c $(LIB) Makefile
	$(CC) $(CFLAGS_ALL) $(LDFLAGS) tools/bench.c $(LIB) -o $@ $(LIBS)
$(B)/reflect-accuracy: tools/accuracy.c $(LIB) Makefile
	$(CC) $(CFLAGS_ALL) $(LDFLAGS) tools/accuracy.c $(LIB) -o $@ $(LIBS)
# Instruction counts of the Raspberry Pi builds under qemu-user
# (tools/icount.sh): the tool that renders, static so that its code runs at
# the addresses nm gives, and the plugin that counts, a library of this
# machine's (HOST_CC) whatever CROSS is.
$(B)/reflect-icount: tools/icount.c $(LIB) Makefile
	$(CC) $(CFLAGS_ALL) $(LDFLAGS_ALL) -static tools/icount.c $(LIB) -o $@ \
		$(LIBS_STATIC)
HOST_CC ?= cc
build/icount.so: tools/icount/plugin.c tools/icount/qemu_plugin_api.h Makefile
	@mkdir -p $(@D)
	$(HOST_CC) $(STD) $(WARN) -O2 -shared -fPIC $< -o $@

# The fuzz harnesses (tests/fuzz/README.md): make check replays their
# corpora under gcc's sanitizers; make fuzz runs each with libFuzzer (clang)
# for FUZZ_SECONDS.
FUZZ_SECONDS ?= 60
FUZZ_ENV = FUZZ_CFLAGS='$(STD) $(WARN) $(CFLAGS)' FUZZ_SAN='$(SAN)' \
	   FUZZ_LIBS='$(LIBS)'
.PHONY: fuzz fuzz-replay fuzz-merge
fuzz-replay: $(SLIB)
	$(FUZZ_ENV) sh tests/fuzz/run.sh replay $(B)
fuzz:
	$(FUZZ_ENV) sh tests/fuzz/run.sh fuzz $(B) $(FUZZ_SECONDS)
fuzz-merge:
	$(FUZZ_ENV) sh tests/fuzz/run.sh merge $(B)

bench: $(B)/reflect-bench
	$(B)/reflect-bench
report: $(B)/reflect-bench $(B)/reflect-accuracy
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

# Not in the Debian trees of the qemu board's systemd test (rc2.d/,
# invoke-rc.d).
-include $(shell find $(B) -name debian-rootfs -prune -o -name '*.d' -type f -print \
	2>/dev/null)

# Regenerates the constant tables of src/render/fixed/fx.h (the output is
# committed; make check compares it with a fresh build/fxtables.c).  The
# generator runs here, so it is built with the build machine's compiler.
HOSTCC ?= cc
.PHONY: tables
tables: $(B)/fxtables.c
	cp $(B)/fxtables.c src/render/fixed/fxtables.c
$(B)/gen_tables: tools/gen_tables.c Makefile
	@mkdir -p $(@D)
	$(HOSTCC) $(STD) -Isrc -O2 -MMD -MP $< -o $@ -lm
$(B)/fxtables.c: $(B)/gen_tables
	$(B)/gen_tables > $@.tmp
	mv $@.tmp $@

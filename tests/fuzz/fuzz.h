/*
 * fuzz.h - the entry point every harness defines.
 *
 * libFuzzer calls it with each input it makes; tests/fuzz/replay.c calls
 * it with the files of a corpus, so the same harness runs under gcc's
 * sanitizers in make check.  A harness returns 0 and calls abort() when an
 * invariant breaks, so either driver reports the input.
 */
#ifndef FUZZ_H
#define FUZZ_H

#include <stddef.h>
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#endif

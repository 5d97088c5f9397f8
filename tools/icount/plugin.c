/*
 * plugin.c - a QEMU TCG plugin that counts the guest instructions a
 * program executes, in total and per function.
 *
 *   qemu-aarch64 -plugin icount.so,syms=SYMS,out=FILE[,vcpus=on] PROGRAM ...
 *
 * SYMS is `nm -S --defined-only PROGRAM` of a static (non-PIE) program, so
 * that symbol addresses are the addresses the code runs at.  Each
 * translated block is cut where it crosses from one function's range into
 * another's, and each piece adds its length to its function's counter
 * when its first instruction is about to execute (an inline add, no call
 * into the plugin).  The counts depend only on the guest's path through
 * its code: the same program and input give the same counts every run.
 * One guest thread: the inline adds are not atomic.  With vcpus=on, for a
 * program of several threads (in qemu-user each guest thread is a vCPU),
 * each piece calls into the plugin instead, which adds to the counter of
 * its function on that vCPU: every vCPU writes only its own counters, so
 * none is lost; slower, the same totals.
 *
 * FILE (stderr without out=) gets "total N", "outside N" (code of no
 * symbol, e.g. the vDSO) and "N NAME" for each function that ran, in
 * address order; with vcpus=on then, for each vCPU that ran,
 * "vcpu K total N" and "vcpu K N NAME" for its functions.
 */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qemu_plugin_api.h"

int qemu_plugin_version = QEMU_PLUGIN_API_VERSION;

typedef struct sym {
	uint64_t start, end;
	char *name;
} sym;

static sym *syms;
static size_t nsyms;
static uint64_t *counts; /* nsyms + 1: the last is "outside" */
static char out_path[4096];

/* vcpus=on: the counters of vCPU k are vcounts[k * (nsyms + 1) ...]. */
#define MAX_VCPUS 64
static int per_vcpu;
static uint64_t *vcounts;

/* What a piece adds when it runs on some vCPU. */
typedef struct piece {
	size_t sym;
	uint64_t len;
} piece;

static int by_start(const void *a, const void *b)
{
	const sym *x = a, *y = b;

	if (x->start != y->start)
		return x->start < y->start ? -1 : 1;
	return strcmp(x->name, y->name);
}

/* Code symbols of nm -S output ("ADDR SIZE TYPE NAME"); aliases of one
 * address keep the first name in sort order. */
static int read_syms(const char *path)
{
	FILE *f = fopen(path, "r");
	char line[1024], name[900], type;
	unsigned long long addr, size;
	size_t cap = 0, k = 0;

	if (!f) {
		fprintf(stderr, "icount: %s: %s\n", path, strerror(errno));
		return -1;
	}
	while (fgets(line, sizeof(line), f)) {
		if (sscanf(line, "%llx %llx %c %899s", &addr, &size, &type, name) != 4 ||
		    size == 0 || !strchr("tTWi", type))
			continue;
		if (nsyms == cap) {
			sym *n = realloc(syms, (cap = cap ? 2 * cap : 1024) * sizeof(*n));

			if (!n)
				goto fail;
			syms = n;
		}
		syms[nsyms].start = addr;
		syms[nsyms].end = addr + size;
		if (!(syms[nsyms].name = strdup(name)))
			goto fail;
		nsyms++;
	}
	fclose(f);
	qsort(syms, nsyms, sizeof(*syms), by_start);
	for (size_t i = 0; i < nsyms; i++)
		if (k == 0 || syms[i].start != syms[k - 1].start)
			syms[k++] = syms[i];
		else
			free(syms[i].name);
	nsyms = k;
	counts = calloc(nsyms + 1, sizeof(*counts));
	if (per_vcpu)
		vcounts = calloc((size_t)MAX_VCPUS * (nsyms + 1), sizeof(*vcounts));
	if (!counts || (per_vcpu && !vcounts)) {
		fprintf(stderr, "icount: out of memory\n");
		return -1;
	}
	return 0;
fail:
	fclose(f);
	fprintf(stderr, "icount: %s: out of memory\n", path);
	return -1;
}

/* The index of the function holding pc, or nsyms. */
static size_t find(uint64_t pc)
{
	size_t lo = 0, hi = nsyms;

	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;

		if (syms[mid].start <= pc)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo > 0 && pc < syms[lo - 1].end ? lo - 1 : nsyms;
}

/* vCPUs past MAX_VCPUS count to the last one. */
static void piece_exec(unsigned int vcpu, void *udata)
{
	const piece *pc = udata;

	if (vcpu >= MAX_VCPUS)
		vcpu = MAX_VCPUS - 1;
	vcounts[(size_t)vcpu * (nsyms + 1) + pc->sym] += pc->len;
}

/* Counts a piece of len instructions of function s from its first one. */
static void count_piece(struct qemu_plugin_insn *first, size_t s, size_t len)
{
	piece *pc;

	if (!per_vcpu) {
		qemu_plugin_register_vcpu_insn_exec_inline(
			first, QEMU_PLUGIN_INLINE_ADD_U64, &counts[s], len);
		return;
	}
	/* kept for as long as the translated block may run: to the exit */
	pc = malloc(sizeof(*pc));
	if (!pc) {
		qemu_plugin_outs("icount: out of memory\n");
		abort();
	}
	pc->sym = s;
	pc->len = len;
	qemu_plugin_register_vcpu_insn_exec_cb(first, piece_exec,
					       QEMU_PLUGIN_CB_NO_REGS, pc);
}

static void tb_trans(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
	size_t n = qemu_plugin_tb_n_insns(tb);

	(void)id;
	for (size_t i = 0; i < n;) {
		struct qemu_plugin_insn *first = qemu_plugin_tb_get_insn(tb, i);
		size_t s = find(qemu_plugin_insn_vaddr(first)), len = 1;

		while (i + len < n &&
		       find(qemu_plugin_insn_vaddr(qemu_plugin_tb_get_insn(tb, i + len))) == s)
			len++;
		count_piece(first, s, len);
		i += len;
	}
}

static void print_vcpu(FILE *f, int k)
{
	const uint64_t *c = vcounts + (size_t)k * (nsyms + 1);
	uint64_t total = 0;

	for (size_t i = 0; i <= nsyms; i++)
		total += c[i];
	if (!total)
		return;
	fprintf(f, "vcpu %d total %" PRIu64 "\n", k, total);
	if (c[nsyms])
		fprintf(f, "vcpu %d %" PRIu64 " (no symbol)\n", k, c[nsyms]);
	for (size_t i = 0; i < nsyms; i++)
		if (c[i])
			fprintf(f, "vcpu %d %" PRIu64 " %s\n", k, c[i], syms[i].name);
}

static void at_exit(qemu_plugin_id_t id, void *userdata)
{
	FILE *f = out_path[0] ? fopen(out_path, "w") : stderr;
	uint64_t total = 0;

	(void)id;
	(void)userdata;
	if (!f) {
		qemu_plugin_outs("icount: cannot write the out= file\n");
		return;
	}
	for (int k = 0; per_vcpu && k < MAX_VCPUS; k++)
		for (size_t i = 0; i <= nsyms; i++)
			counts[i] += vcounts[(size_t)k * (nsyms + 1) + i];
	for (size_t i = 0; i <= nsyms; i++)
		total += counts[i];
	fprintf(f, "total %" PRIu64 "\noutside %" PRIu64 "\n", total, counts[nsyms]);
	for (size_t i = 0; i < nsyms; i++)
		if (counts[i])
			fprintf(f, "%" PRIu64 " %s\n", counts[i], syms[i].name);
	for (int k = 0; per_vcpu && k < MAX_VCPUS; k++)
		print_vcpu(f, k);
	if (f != stderr)
		fclose(f);
}

int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc,
			char **argv)
{
	const char *syms_path = NULL;

	(void)info;
	for (int a = 0; a < argc; a++) {
		if (!strncmp(argv[a], "syms=", 5))
			syms_path = argv[a] + 5;
		else if (!strncmp(argv[a], "out=", 4))
			snprintf(out_path, sizeof(out_path), "%s", argv[a] + 4);
		else if (!strcmp(argv[a], "vcpus=on"))
			per_vcpu = 1;
		else {
			fprintf(stderr, "icount: unknown option %s (syms=FILE, out=FILE, "
					"vcpus=on)\n",
				argv[a]);
			return -1;
		}
	}
	if (!syms_path) {
		fprintf(stderr, "icount: syms=FILE (nm -S --defined-only) is needed\n");
		return -1;
	}
	if (read_syms(syms_path) < 0)
		return -1;
	qemu_plugin_register_vcpu_tb_trans_cb(id, tb_trans);
	qemu_plugin_register_atexit_cb(id, at_exit, NULL);
	return 0;
}

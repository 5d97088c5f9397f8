/*
 * qemu_plugin_api.h - the part of QEMU's TCG plugin interface that
 * plugin.c uses, declared here from QEMU's documented plugin API (version
 * 1, as in QEMU 7.2: Debian 12's qemu-user), since Debian ships no
 * header for it.  The symbols are resolved against the qemu-user binary
 * that loads the plugin (-plugin FILE.so,ARG=VALUE,...).
 */
#ifndef QEMU_PLUGIN_API_H
#define QEMU_PLUGIN_API_H

#include <stddef.h>
#include <stdint.h>

/* The loader refuses a plugin whose exported qemu_plugin_version is
 * outside the versions it supports (7.2: 0 and 1). */
#define QEMU_PLUGIN_API_VERSION 1

typedef uint64_t qemu_plugin_id_t;
/* Passed to qemu_plugin_install; its fields are not read here. */
typedef struct qemu_info_t qemu_info_t;
struct qemu_plugin_tb;
struct qemu_plugin_insn;

/* The only inline operation of version 1: *ptr += imm, when the
 * instruction it is attached to is about to execute. */
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };

/* Whether a callback reads the guest's registers: these do not. */
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS };

typedef void (*qemu_plugin_vcpu_udata_cb_t)(unsigned int vcpu_index,
					    void *userdata);
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id,
					       struct qemu_plugin_tb *tb);
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void *userdata);

void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id,
					   qemu_plugin_vcpu_tb_trans_cb_t cb);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id,
				    qemu_plugin_udata_cb_t cb, void *userdata);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb,
						 size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn *insn);
void qemu_plugin_register_vcpu_insn_exec_inline(struct qemu_plugin_insn *insn,
						enum qemu_plugin_op op,
						void *ptr, uint64_t imm);
/* cb(vcpu index, userdata) when the instruction is about to execute. */
void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn *insn,
					    qemu_plugin_vcpu_udata_cb_t cb,
					    enum qemu_plugin_cb_flags flags,
					    void *userdata);
void qemu_plugin_outs(const char *string);

/* What the plugin exports: its version, and the entry point the loader
 * calls with the plugin's ARG=VALUE options (0: loaded; else refused). */
extern int qemu_plugin_version;
int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc,
			char **argv);

#endif

/*
 * skyrecord.h - the pristine sky kept in a file while reflect draws, so
 * that a run that died without its cleanup (SIGKILL, the OOM killer, a
 * hung process killed by the watchdog) can be undone by the next one.
 *
 * While a display is open, DIR/NAME.sky holds the screen as found (what
 * close would put back), the geometry and pan offset as found, the
 * console mode as found and the writer's PID.  NAME is the screen's: the
 * fbdev device whose pixels are shown, fbN, for an fbdev display and for
 * a DRM display that reads the console through that device (its fbdev
 * emulation), so that fbdev and DRM runs on one screen find each other's
 * record; cardM-CONNECTOR (as sysfs names the output) for a DRM display
 * without one (drm.h).  DIR is the runtime
 * directory: $RUNTIME_DIRECTORY when systemd sets it (RuntimeDirectory=),
 * else /run/reflect (made 0700 when missing).  /run is a tmpfs, so no
 * record outlives a reboot, and the boot ID in the record keeps one from
 * another boot from counting where the directory is not.  The lock needs
 * no runtime file: it is a flock on the device itself (fbdev_lock.h).
 *
 * The file: a 144-byte header (little-endian; magic, version, device,
 * geometry, console, PID, boot ID, pixel byte count), the rows of the sky
 * without padding (xres * bpp / 8 bytes each), and an 8-byte FNV-1a 64
 * checksum of everything before it.  It is written to a temporary name and
 * renamed into place (file.h), so a reader sees a whole record or none.
 *
 * Pure parts (encode, decode, judge) are separate from the file I/O, so
 * that tests can feed them any bytes and any answer to "is that PID a
 * live reflect?".
 */
#ifndef SKYRECORD_H
#define SKYRECORD_H

#include <stddef.h>
#include <stdint.h>

#include "pixels/canvas.h"

#define SKYREC_VERSION 1
#define SKYREC_HEADER 144
#define SKYREC_TRAILER 8
/* kd_mode of a run that left the console alone (--no-vt). */
#define SKYREC_NO_CONSOLE (-1)
#define SKYREC_BOOT_ID 40

typedef struct skyrec {
	uint64_t rdev;               /* the device (st_rdev) */
	uint32_t xres, yres;         /* the visible page */
	uint32_t xres_virtual, yres_virtual, xoffset, yoffset; /* as found */
	uint32_t stride;             /* line_length */
	canvas_format fmt;           /* bpp and channels */
	int32_t kd_mode;             /* KD_TEXT, KD_GRAPHICS or NO_CONSOLE */
	int32_t vt;                  /* its number; 0 with NO_CONSOLE */
	int64_t pid;                 /* the run that wrote it */
	char boot_id[SKYREC_BOOT_ID]; /* "" when unknown */
} skyrec;

/* ---- pure parts ------------------------------------------------------ */

/* Bytes of the sky's rows (xres * bpp / 8 * yres). */
size_t skyrec_pixels_len(const skyrec *r);

/* FNV-1a 64 of n bytes at p, continuing from h (start with
 * SKYREC_SUM_INIT). */
#define SKYREC_SUM_INIT 0xcbf29ce484222325ull
uint64_t skyrec_sum(uint64_t h, const void *p, size_t n);

/* The header of r into out (the checksum is not part of it: it follows
 * the pixels). */
void skyrec_encode_header(const skyrec *r, uint8_t out[SKYREC_HEADER]);

/*
 * A whole record in buf (len bytes): 0 with *out and *pixels (inside buf,
 * skyrec_pixels_len bytes); or -1 with a reason in why: "truncated",
 * "not a sky record", "version N", impossible geometry or console, a size
 * that does not match the geometry, "checksum mismatch".
 */
int skyrec_decode(const uint8_t *buf, size_t len, skyrec *out,
		  const uint8_t **pixels, char *why, size_t whylen);

typedef enum skyrec_verdict {
	SKYREC_RESTORE, /* its writer is gone, and it fits the device */
	SKYREC_LIVE,    /* its writer still runs: not this run's business */
	SKYREC_STALE,   /* another boot, device or geometry: to remove */
} skyrec_verdict;

/*
 * What a run that holds the device's lock does with record r.  dev is the
 * device as found now (rdev, xres, yres, stride and fmt are compared; the
 * virtual size and offsets may be what the dead run left), boot_id this
 * boot's ("" when unknown: not compared).  alive(pid, ctx) says whether
 * pid is a live reflect other than the caller.  STALE and LIVE leave a
 * reason in why.
 */
skyrec_verdict skyrec_judge(const skyrec *r, const skyrec *dev,
			    const char *boot_id,
			    int (*alive)(int64_t pid, void *ctx), void *ctx,
			    char *why, size_t whylen);

/* ---- files ----------------------------------------------------------- */

/*
 * The record's path for device rdev in the runtime directory (see above):
 * DIR/fbN.sky for a framebuffer, DIR/dev-MAJ-MIN.sky for anything else.
 * 0, or -1 with errno ENAMETOOLONG.
 */
int skyrec_path(uint64_t rdev, char *path, size_t len);

/* DIR/NAME.sky (NAME as above): 0, or -1 with errno ENAMETOOLONG, or
 * EINVAL for a NAME that is empty or has a '/'. */
int skyrec_path_named(const char *name, char *path, size_t len);

/*
 * Writes r and the sky (a canvas of r's geometry) to path atomically,
 * mode 0600, after removing the temporary files of killed runs; the
 * default directory is made if missing.  0, or -1 with errno and
 * "DIR: why" in err.
 */
int skyrec_save(const char *path, const skyrec *r, const canvas *sky,
		char *err, size_t errlen);

/*
 * Reads and decodes path: 1 with *out, the whole file in *buf (to free)
 * and *pixels inside it; 0 when there is none; -1 with errno and a reason
 * in why: EINVAL for a file that is no good record (what skyrec_decode
 * says, or too large), else why it could not be read (EACCES: another
 * user's directory or file).
 */
int skyrec_load(const char *path, skyrec *out, uint8_t **buf,
		const uint8_t **pixels, char *why, size_t whylen);

/* This boot's ID (/proc/sys/kernel/random/boot_id), or "". */
void skyrec_boot_id(char out[SKYREC_BOOT_ID]);

/* An alive() for skyrec_judge: pid runs, is not the caller, and its
 * command name starts with "reflect" (or /proc cannot tell). */
int skyrec_pid_alive(int64_t pid, void *ctx);

/* The record a crash handler removes (NULL: none); the path is copied. */
void skyrec_emergency_arm(const char *path);
/* Async-signal-safe: unlinks the armed record, once. */
void skyrec_emergency_remove(void);

#endif

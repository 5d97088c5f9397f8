/*
 * vt.h - the Linux virtual console reflect draws over.
 *
 * While reflect runs, its VT is in graphics mode (KDSETMODE KD_GRAPHICS),
 * so the text console and its cursor do not draw over the picture, and in
 * VT_PROCESS mode, so a console switch (Ctrl-Alt-Fn, chvt) asks first:
 * the kernel sends SIGRTMIN+1 to release the screen and SIGRTMIN+2 when
 * it is back.  The handlers only set flags; vt_poll(), called between frames,
 * acknowledges the switch (VT_RELDISP) and says whether drawing is allowed.
 * Closing puts the VT back into VT_AUTO and the mode it was found in
 * (KD_TEXT, or KD_GRAPHICS when another program left it so).
 *
 * SIGRTMIN+1 and SIGRTMIN+2 belong to this module while a vt is open.
 *
 * Which VT: the controlling terminal when it is a VT (a service with
 * TTYPath=/dev/tty1, or reflect started from a console login); else the
 * active VT, found through /dev/tty0 (VT_GETSTATE).  Changing a VT's mode
 * needs that VT as the controlling terminal or CAP_SYS_TTY_CONFIG (root).
 */
#ifndef VT_H
#define VT_H

#include <stddef.h>

typedef struct vt vt;

/*
 * Takes over the console.  NULL with errno and a one-line message in err
 * when there is no VT to use (no /dev/tty0: ENOENT; not allowed: EACCES or
 * EPERM), or when the kernel refuses the mode changes; nothing is left
 * changed then.
 */
vt *vt_open(char *err, size_t errlen);

/*
 * Handles pending console switches: acknowledges a release or an
 * acquisition.  Returns 1 while this VT is shown (drawing allowed), 0 while
 * switched away.  *acquired is set to 1 when the VT came back since the
 * last call (every page must be redrawn), else 0.
 */
int vt_poll(vt *v, int *acquired);

/* 1 if this VT is the one shown right now (asks the kernel), else 0. */
int vt_shown(vt *v);

/* The VT's number (1 for /dev/tty1). */
int vt_number(const vt *v);

/* The mode the VT was found in: KD_TEXT or KD_GRAPHICS. */
int vt_found_mode(const vt *v);

/* Makes kd_mode (KD_TEXT or KD_GRAPHICS) the mode close and the emergency
 * restore put back, as if found so: for a console a killed run left in
 * graphics mode (skyrecord.h). */
void vt_set_found_mode(vt *v, int kd_mode);

/* VT_AUTO, the mode as found (KD_TEXT: the text console redraws itself,
 * and sets its own var and pan offset), the old signal handlers back.
 * NULL is fine. */
void vt_close(vt *v);

/*
 * Async-signal-safe: VT_AUTO and the mode as found on the open VT, if
 * any, with two ioctls and nothing else, for a crash handler or a second
 * signal during cleanup.  Does nothing when no vt is open.  vt_close() is still safe
 * afterwards.
 */
void vt_emergency_restore(void);

#endif

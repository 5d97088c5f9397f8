/*
 * memdisplay.h - a display over a screen in memory (a PNG loaded into a
 * memfb): frames are written as PNG files instead of being shown.
 */
#ifndef MEMDISPLAY_H
#define MEMDISPLAY_H

#include "display/display.h"
#include "pixels/memfb.h"

/*
 * The screen stays the caller's, to free after display_close(): close puts
 * the pristine screen back into it (or, with keep, leaves the last frame),
 * as a framebuffer's close does.  out: a PNG path, written at each present
 * (the last frame stays), or, ending in '/', a directory that receives
 * frame-00000.png, frame-00001.png, ...  NULL with errno ENOMEM.
 */
display *memdisplay_new(memfb *screen, const char *out);

/* The last error of a present() (a failed PNG write), for main. */
const char *memdisplay_error(const display *d);

#endif

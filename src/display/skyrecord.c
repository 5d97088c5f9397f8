/*
 * skyrecord.c - the sky record's bytes and what a record found means
 * (the pure parts of skyrecord.h; the files: skyrecord_file.c).
 *
 * Header layout, little-endian:
 *   0 magic "reflsky\n"    8 version        12 header size
 *  16 rdev (64 bits)      24 xres          28 yres
 *  32 xres_virtual        36 yres_virtual  40 xoffset      44 yoffset
 *  48 stride              52 bpp           56 .. 79 red, green, blue
 *                                             (offset, length each)
 *  80 kd_mode (signed)    84 vt            88 pid (64 bits, signed)
 *  96 boot ID (40 bytes, NUL-padded)      136 pixel bytes (64 bits)
 */
#include "display/skyrecord.h"
#include "base/err.h"

#include <linux/kd.h>
#include <string.h>

#include "pixels/memfb.h"

static const char magic[8] = {'r', 'e', 'f', 'l', 's', 'k', 'y', '\n'};

/* The highest VT number (tty1 .. tty63). */
#define MAX_VT 63

static void put32(uint8_t *p, uint32_t v)
{
	for (int k = 0; k < 4; k++)
		p[k] = (uint8_t)(v >> (8 * k));
}

static void put64(uint8_t *p, uint64_t v)
{
	for (int k = 0; k < 8; k++)
		p[k] = (uint8_t)(v >> (8 * k));
}

static uint32_t get32(const uint8_t *p)
{
	uint32_t v = 0;

	for (int k = 0; k < 4; k++)
		v |= (uint32_t)p[k] << (8 * k);
	return v;
}

static uint64_t get64(const uint8_t *p)
{
	uint64_t v = 0;

	for (int k = 0; k < 8; k++)
		v |= (uint64_t)p[k] << (8 * k);
	return v;
}

size_t skyrec_pixels_len(const skyrec *r)
{
	return (size_t)r->xres * (r->fmt.bpp / 8) * r->yres;
}

uint64_t skyrec_sum(uint64_t h, const void *p, size_t n)
{
	const uint8_t *b = p;

	for (size_t k = 0; k < n; k++) {
		h ^= b[k];
		h *= 0x100000001b3ull;
	}
	return h;
}

void skyrec_encode_header(const skyrec *r, uint8_t out[SKYREC_HEADER])
{
	const canvas_field *ch[3] = {&r->fmt.red, &r->fmt.green, &r->fmt.blue};

	memset(out, 0, SKYREC_HEADER);
	memcpy(out, magic, sizeof(magic));
	put32(out + 8, SKYREC_VERSION);
	put32(out + 12, SKYREC_HEADER);
	put64(out + 16, r->rdev);
	put32(out + 24, r->xres);
	put32(out + 28, r->yres);
	put32(out + 32, r->xres_virtual);
	put32(out + 36, r->yres_virtual);
	put32(out + 40, r->xoffset);
	put32(out + 44, r->yoffset);
	put32(out + 48, r->stride);
	put32(out + 52, r->fmt.bpp);
	for (int k = 0; k < 3; k++) {
		put32(out + 56 + 8 * k, ch[k]->offset);
		put32(out + 60 + 8 * k, ch[k]->length);
	}
	put32(out + 80, (uint32_t)r->kd_mode);
	put32(out + 84, (uint32_t)r->vt);
	put64(out + 88, (uint64_t)r->pid);
	memcpy(out + 96, r->boot_id, strnlen(r->boot_id, SKYREC_BOOT_ID - 1));
	put64(out + 136, skyrec_pixels_len(r));
}

static void decode_fields(const uint8_t *b, skyrec *r)
{
	canvas_field *ch[3] = {&r->fmt.red, &r->fmt.green, &r->fmt.blue};

	memset(r, 0, sizeof(*r));
	r->rdev = get64(b + 16);
	r->xres = get32(b + 24);
	r->yres = get32(b + 28);
	r->xres_virtual = get32(b + 32);
	r->yres_virtual = get32(b + 36);
	r->xoffset = get32(b + 40);
	r->yoffset = get32(b + 44);
	r->stride = get32(b + 48);
	r->fmt.bpp = get32(b + 52);
	for (int k = 0; k < 3; k++) {
		ch[k]->offset = get32(b + 56 + 8 * k);
		ch[k]->length = get32(b + 60 + 8 * k);
	}
	r->kd_mode = (int32_t)get32(b + 80);
	r->vt = (int32_t)get32(b + 84);
	r->pid = (int64_t)get64(b + 88);
	memcpy(r->boot_id, b + 96, SKYREC_BOOT_ID);
}

/* Whether r's fields make sense on their own: NULL, or what does not. */
static const char *impossible(const skyrec *r)
{
	if (r->xres < 1 || r->xres > MEMFB_MAX_SIDE || r->yres < 1 ||
	    r->yres > MEMFB_MAX_SIDE ||
	    canvas_format_check(&r->fmt, NULL, 0) < 0 ||
	    r->stride < (uint64_t)r->xres * (r->fmt.bpp / 8) ||
	    (uint64_t)r->xoffset + r->xres > r->xres_virtual ||
	    (uint64_t)r->yoffset + r->yres > r->yres_virtual)
		return "impossible geometry";
	if (!(r->kd_mode == SKYREC_NO_CONSOLE && r->vt == 0) &&
	    !((r->kd_mode == KD_TEXT || r->kd_mode == KD_GRAPHICS) &&
	      r->vt >= 1 && r->vt <= MAX_VT))
		return "impossible console";
	if (r->pid <= 0)
		return "impossible PID";
	if (memchr(r->boot_id, '\0', SKYREC_BOOT_ID) == NULL)
		return "unterminated boot ID";
	return NULL;
}

int skyrec_decode(const uint8_t *buf, size_t len, skyrec *out,
		  const uint8_t **pixels, char *why, size_t whylen)
{
	const char *bad;
	size_t want;
	uint64_t sum;

	if (len < SKYREC_HEADER + SKYREC_TRAILER)
		return err_set(why, whylen, "truncated (%zu bytes)", len);
	if (memcmp(buf, magic, sizeof(magic)))
		return err_set(why, whylen, "not a sky record");
	if (get32(buf + 8) != SKYREC_VERSION)
		return err_set(why, whylen, "version %u (this reflect reads "
				"version %d)", (unsigned)get32(buf + 8),
				SKYREC_VERSION);
	if (get32(buf + 12) != SKYREC_HEADER)
		return err_set(why, whylen, "a header of %u bytes, not %d",
			       (unsigned)get32(buf + 12), SKYREC_HEADER);
	decode_fields(buf, out);
	bad = impossible(out);
	if (bad)
		return err_set(why, whylen, "%s", bad);
	want = SKYREC_HEADER + skyrec_pixels_len(out) + SKYREC_TRAILER;
	if (get64(buf + 136) != skyrec_pixels_len(out))
		return err_set(why, whylen, "the pixel count does not match "
				"the geometry");
	if (len < want)
		return err_set(why, whylen, "truncated (%zu of %zu bytes)", len,
				want);
	if (len > want)
		return err_set(why, whylen, "%zu bytes, %zu expected", len, want);
	sum = skyrec_sum(SKYREC_SUM_INIT, buf, want - SKYREC_TRAILER);
	if (get64(buf + want - SKYREC_TRAILER) != sum)
		return err_set(why, whylen, "checksum mismatch");
	*pixels = buf + SKYREC_HEADER;
	return 0;
}

/* "800x600 xrgb8888, stride 3200" */
static void describe(const skyrec *r, char *s, size_t n)
{
	err_set(s, n, "%ux%u %s, stride %u", (unsigned)r->xres,
		(unsigned)r->yres, canvas_format_name(&r->fmt),
		(unsigned)r->stride);
}

skyrec_verdict skyrec_judge(const skyrec *r, const skyrec *dev,
			    const char *boot_id,
			    int (*alive)(int64_t pid, void *ctx), void *ctx,
			    char *why, size_t whylen)
{
	char was[80], now[80];

	if (boot_id[0] && r->boot_id[0] && strcmp(boot_id, r->boot_id)) {
		err_set(why, whylen, "written before the last boot");
		return SKYREC_STALE;
	}
	if (alive(r->pid, ctx)) {
		err_set(why, whylen, "reflect (pid %lld) still runs",
			(long long)r->pid);
		return SKYREC_LIVE;
	}
	if (r->rdev != dev->rdev) {
		err_set(why, whylen, "written for another device");
		return SKYREC_STALE;
	}
	if (r->xres != dev->xres || r->yres != dev->yres ||
	    r->stride != dev->stride ||
	    memcmp(&r->fmt, &dev->fmt, sizeof(r->fmt))) {
		describe(r, was, sizeof(was));
		describe(dev, now, sizeof(now));
		err_set(why, whylen, "written for %s, the device is %s now",
			was, now);
		return SKYREC_STALE;
	}
	return SKYREC_RESTORE;
}

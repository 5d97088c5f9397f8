/*
 * exif.c - the orientation tag of a JPEG's EXIF block, read by hand.
 *
 * Only what is needed is read: the marker segments up to the first scan,
 * the TIFF header of the first APP1 "Exif" segment, and IFD0's entries.
 * All reads go through get16/get32, which refuse any offset outside the
 * bytes they are given, so a lying length or offset cannot reach past the
 * segment.
 */
#include "pixels/exif.h"

#include <string.h>

/* The bytes of one TIFF structure and its byte order. */
struct tiff {
	const uint8_t *p;
	size_t n;
	int big; /* "MM": big-endian; "II": little-endian */
};

/* The 16-bit value at off, or -1 if it does not fit in t. */
static long get16(const struct tiff *t, size_t off)
{
	const uint8_t *q;

	if (off > t->n || t->n - off < 2)
		return -1;
	q = t->p + off;
	return t->big ? (long)(q[0] << 8 | q[1]) : (long)(q[1] << 8 | q[0]);
}

/* The 32-bit value at off in *v: 0, or -1 if it does not fit in t. */
static int get32(const struct tiff *t, size_t off, uint32_t *v)
{
	long a = get16(t, off), b = get16(t, off + 2);

	if (a < 0 || b < 0)
		return -1;
	*v = t->big ? (uint32_t)a << 16 | (uint32_t)b
		    : (uint32_t)b << 16 | (uint32_t)a;
	return 0;
}

#define TAG_ORIENTATION 0x0112
#define TYPE_SHORT 3
#define IFD_ENTRY 12

/* The orientation in the TIFF structure of an Exif payload, or 1. */
static int tiff_orientation(const uint8_t *p, size_t n)
{
	struct tiff t = { p, n, 0 };
	uint32_t ifd, count;
	long entries;

	if (n < 8)
		return 1;
	if (!memcmp(p, "MM", 2))
		t.big = 1;
	else if (memcmp(p, "II", 2))
		return 1;
	if (get16(&t, 2) != 42 || get32(&t, 4, &ifd) < 0)
		return 1;
	entries = get16(&t, ifd);
	for (long k = 0; k < entries; k++) {
		/* ifd < n and k < 65536: no overflow in a size_t */
		size_t e = (size_t)ifd + 2 + (size_t)k * IFD_ENTRY;
		long tag = get16(&t, e), type = get16(&t, e + 2), v;

		if (tag < 0 || type < 0 || get32(&t, e + 4, &count) < 0)
			return 1;
		if (tag != TAG_ORIENTATION)
			continue;
		if (type != TYPE_SHORT || count != 1)
			return 1;
		v = get16(&t, e + 8);
		return v >= 1 && v <= 8 ? (int)v : 1;
	}
	return 1;
}

int exif_orientation(const uint8_t *data, size_t n)
{
	static const uint8_t exif_id[6] = { 'E', 'x', 'i', 'f', 0, 0 };
	size_t pos = 2;

	if (n < 4 || data[0] != 0xff || data[1] != 0xd8)
		return 1;
	while (pos + 4 <= n) {
		unsigned marker;
		size_t len;

		if (data[pos] != 0xff)
			return 1;
		marker = data[pos + 1];
		if (marker == 0xff) { /* a fill byte before the marker */
			pos++;
			continue;
		}
		/* the first scan, or the end: no EXIF before it */
		if (marker == 0xda || marker == 0xd9)
			return 1;
		if (marker == 0x01 || (marker >= 0xd0 && marker <= 0xd7)) {
			pos += 2; /* markers without a length */
			continue;
		}
		len = (size_t)data[pos + 2] << 8 | data[pos + 3];
		if (len < 2 || len > n - pos - 2)
			return 1;
		if (marker == 0xe1 && len - 2 >= sizeof exif_id &&
		    !memcmp(data + pos + 4, exif_id, sizeof exif_id))
			return tiff_orientation(data + pos + 4 + sizeof exif_id,
						len - 2 - sizeof exif_id);
		pos += 2 + len;
	}
	return 1;
}

/*
 * drm_find.c - the DRM card behind the console's fbdev device, from sysfs
 * (drm_find.h).  Which card an fbdev device belongs to is fbdev_drm.h's
 * answer, the one fbdev's pan check takes too.
 */
#include "display/drm_find.h"
#include "display/fbdev_drm.h"

#include <dirent.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define SUFFIX "drmfb"
/* fix.id is 16 bytes: a longer "<driver>drmfb" is cut to 15 characters */
#define FIX_ID_MAX 15
#define MAX_CARDS 64

/* The first line of a small file, without its newline; -1 if unreadable. */
static int read_line(const char *path, char *buf, size_t len)
{
	int fd = open(path, O_RDONLY | O_CLOEXEC);
	ssize_t n;

	if (fd < 0)
		return -1;
	n = read(fd, buf, len - 1);
	close(fd);
	if (n < 0)
		return -1;
	buf[n] = '\0';
	buf[strcspn(buf, "\n")] = '\0';
	return 0;
}

static int cmp_int(const void *a, const void *b)
{
	return *(const int *)a - *(const int *)b;
}

/* The cards listed in dir, in increasing order; how many (at most max). */
static size_t list_cards(const char *dir, int *cards, size_t max)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	size_t n = 0;

	if (!d)
		return 0;
	while ((e = readdir(d)) && n < max)
		if (fbdev_drm_card_number(e->d_name) >= 0)
			cards[n++] = fbdev_drm_card_number(e->d_name);
	closedir(d);
	qsort(cards, n, sizeof(cards[0]), cmp_int);
	return n;
}

/*
 * Whether card has a connected connector (writeback ones aside: they are
 * always "connected" and show nothing).  1 with its name in conn, or 0
 * with the others and their states in conn ("" when there are none).
 */
static int connected(const char *root, int card, char *conn, size_t len)
{
	char dir[512], path[1024], prefix[24], status[32];
	size_t used = 0, plen;
	struct dirent *e;
	DIR *d;

	snprintf(dir, sizeof(dir), "%s/sys/class/drm", root);
	plen = (size_t)snprintf(prefix, sizeof(prefix), "card%d-", card);
	conn[0] = '\0';
	d = opendir(dir);
	if (!d)
		return 0;
	while ((e = readdir(d))) {
		const char *name = e->d_name + plen;

		if (strncmp(e->d_name, prefix, plen) ||
		    !strncmp(name, "Writeback-", 10))
			continue;
		snprintf(path, sizeof(path), "%s/%s/status", dir, e->d_name);
		if (read_line(path, status, sizeof(status)) < 0)
			continue;
		if (!strcmp(status, "connected")) {
			snprintf(conn, len, "%s", name);
			closedir(d);
			return 1;
		}
		if (used < len)
			used += (size_t)snprintf(conn + used, len - used, "%s%s %s",
						 used ? ", " : "", name, status);
	}
	closedir(d);
	return 0;
}

/* No fbdev device: the first card with a device node and a connected
 * connector. */
static void without_fbdev(const char *root, const char *fb, drm_find *f)
{
	char dir[512], node[512], conn[160];
	int cards[MAX_CARDS];
	size_t n;
	struct stat st;

	snprintf(dir, sizeof(dir), "%s/sys/class/drm", root);
	n = list_cards(dir, cards, MAX_CARDS);
	for (size_t k = 0; k < n; k++) {
		snprintf(node, sizeof(node), "%s/dev/dri/card%d", root, cards[k]);
		if (stat(node, &st) < 0 || !connected(root, cards[k], conn,
						      sizeof(conn)))
			continue;
		f->verdict = DRM_FIND_CARD;
		snprintf(f->card, sizeof(f->card), "/dev/dri/card%d", cards[k]);
		snprintf(f->why, sizeof(f->why),
			 "no fbdev device /dev/%s; card%d has %s connected", fb,
			 cards[k], conn);
		return;
	}
	snprintf(f->why, sizeof(f->why),
		 "no fbdev device /dev/%s, and no DRM card with a connected "
		 "connector",
		 fb);
}

static void not_drm(drm_find *f, const char *fb, const char *id)
{
	f->verdict = DRM_FIND_FBDEV;
	f->driver[0] = '\0';
	snprintf(f->why, sizeof(f->why),
		 "/dev/%s (%s) is not a DRM driver's fbdev emulation", fb, id);
}

void drm_find_card(const char *root, const char *fb, drm_find *f)
{
	char path[512], id[64], conn[160], sysfs[512], card[16];
	size_t n;
	int m;

	memset(f, 0, sizeof(*f));
	f->verdict = DRM_FIND_FBDEV;
	snprintf(path, sizeof(path), "%s/sys/class/graphics/%s/name", root, fb);
	if (read_line(path, id, sizeof(id)) < 0) {
		without_fbdev(root, fb, f);
		return;
	}
	n = strlen(id);
	if (n >= strlen(SUFFIX) && !strcmp(id + n - strlen(SUFFIX), SUFFIX))
		n -= strlen(SUFFIX);
	else if (n != FIX_ID_MAX) {
		not_drm(f, fb, id);
		return;
	}
	snprintf(f->driver, sizeof(f->driver), "%.*s", (int)n, id);
	snprintf(sysfs, sizeof(sysfs), "%s/sys", root);
	if (!fbdev_drm_card(sysfs, fbdev_drm_numbered(fb, "fb"), card, sizeof(card))) {
		/* a cut name without a card is some other driver's */
		if (n == strlen(id)) {
			not_drm(f, fb, id);
			return;
		}
		f->verdict = DRM_FIND_FALLBACK;
		snprintf(f->why, sizeof(f->why),
			 "/dev/%s is %s's DRM fbdev emulation, but its device "
			 "has no DRM card in sysfs",
			 fb, f->driver);
		return;
	}
	m = fbdev_drm_card_number(card);
	snprintf(f->card, sizeof(f->card), "/dev/dri/%s", card);
	if (!connected(root, m, conn, sizeof(conn))) {
		f->verdict = DRM_FIND_FALLBACK;
		snprintf(f->why, sizeof(f->why),
			 "%s: no connected connector%s%s%s", f->card,
			 conn[0] ? " (" : "", conn, conn[0] ? ")" : "");
		return;
	}
	f->verdict = DRM_FIND_CARD;
	snprintf(f->why, sizeof(f->why),
		 "/dev/%s is %s's DRM fbdev emulation (%s, %s connected)", fb,
		 f->driver, card, conn);
}

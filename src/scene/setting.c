/* setting.c - reading a setting's value by its table row. */
#include "scene/setting.h"
#include "base/err.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The column where --help's descriptions start. */
#define HELP_COLUMN 24

const setting *setting_find(const setting *rows, size_t n, const char *name)
{
	for (size_t k = 0; k < n; k++)
		if (!strcmp(rows[k].name, name))
			return &rows[k];
	return NULL;
}

/* How many decimal digits s starts with. */
static size_t digits(const char *s)
{
	return strspn(s, "0123456789");
}

/* The end of the decimal number s starts with: [+-] digits [. digits]
 * [e [+-] digits], with a digit before or after the point; NULL if s does
 * not start with one. */
static const char *decimal_end(const char *s)
{
	size_t n;

	if (*s == '+' || *s == '-')
		s++;
	n = digits(s);
	s += n;
	if (*s == '.') {
		n += digits(s + 1);
		s += 1 + digits(s + 1);
	}
	if (!n)
		return NULL;
	if (*s == 'e' || *s == 'E') {
		s++;
		if (*s == '+' || *s == '-')
			s++;
		if (!digits(s))
			return NULL;
		s += digits(s);
	}
	return s;
}

int setting_parse_double(const char *s, double *out)
{
	const char *end, *p;
	char *stop;
	double v;

	while (isspace((unsigned char)*s))
		s++;
	end = decimal_end(s);
	if (!end)
		return -1;
	for (p = end; isspace((unsigned char)*p); p++)
		;
	if (*p)
		return -1;
	/* strtod reads more (hex, inf, nan): it only converts what the
	 * grammar above let through, and must stop where it does. */
	errno = 0;
	v = strtod(s, &stop);
	if (stop != end || errno == ERANGE || !isfinite(v))
		return -1;
	*out = v;
	return 0;
}

static int parse_flag(const char *s, double *out)
{
	if (!strcmp(s, "yes") || !strcmp(s, "1"))
		*out = 1;
	else if (!strcmp(s, "no") || !strcmp(s, "0"))
		*out = 0;
	else
		return -1;
	return 0;
}

static int parse_word(const char *const *words, const char *s, int *out)
{
	for (int k = 0; words[k]; k++)
		if (!strcmp(words[k], s)) {
			*out = k;
			return 0;
		}
	return -1;
}

/* Reads text by the row's kind into v: 0, or -1 (not of that kind). */
static int parse_value(const setting *s, const char *text, setting_value *v)
{
	switch (s->kind) {
	case SETTING_FLAG:
		if (!text) {
			v->num = 1;
			return 0;
		}
		return parse_flag(text, &v->num);
	case SETTING_NUMBER:
	case SETTING_WHOLE:
		if (setting_parse_double(text, &v->num) < 0 ||
		    !(v->num >= s->lo && v->num <= s->hi))
			return -1;
		return s->kind == SETTING_WHOLE && v->num != floor(v->num) ? -1
									   : 0;
	case SETTING_WORD:
		return parse_word(s->words, text, &v->word);
	case SETTING_TEXT:
		return *text ? 0 : -1;
	case SETTING_PARSED:
		break;
	}
	return 0;
}

static int seen_before(setting_source *src, const setting *s)
{
	for (int k = 0; k < src->n; k++)
		if (src->seen[k] == s)
			return 1;
	if (src->n < SETTING_MAX_LISTS)
		src->seen[src->n++] = s;
	return 0;
}

int setting_apply(const setting *s, void *obj, const char *text,
		  setting_source *src, char *err, size_t errlen)
{
	setting_value v = { text ? text : "", 0, 0 };
	char why[256] = "";

	if (parse_value(s, text, &v) < 0)
		goto refuse;
	if (s->clear && src && !seen_before(src, s))
		s->clear(obj);
	if (s->set(obj, &v, why, sizeof(why)) < 0)
		goto refuse;
	return 0;
refuse:
	if (s->kind == SETTING_FLAG)
		return err_set(err, errlen, "%s: bad value '%s' (yes or no)",
			       s->name, v.text);
	if (!why[0] && s->want)
		snprintf(why, sizeof(why), "%s", s->want);
	else if (!why[0]) /* a number's range says it all */
		snprintf(why, sizeof(why), "%g .. %g", s->lo, s->hi);
	return err_set(err, errlen, "%s: bad value '%s' (%s)", s->name,
		       v.text, why);
}

void setting_help(const setting *s, FILE *fp)
{
	const char *line = s->help, *nl;
	int n = fprintf(fp, "  --%s%s%s", s->name, s->arg ? " " : "",
			s->arg ? s->arg : "");

	if (n >= HELP_COLUMN) {
		fputc('\n', fp);
		n = 0;
	}
	fprintf(fp, "%*s", HELP_COLUMN - n, "");
	for (;;) {
		nl = strchr(line, '\n');
		if (!nl) {
			fprintf(fp, "%s\n", line);
			return;
		}
		fprintf(fp, "%.*s\n%*s", (int)(nl - line), line, HELP_COLUMN,
			"");
		line = nl + 1;
	}
}

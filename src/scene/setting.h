/*
 * setting.h - one table row per setting: a key with a value, the same on
 * the command line (--key VALUE) and in a scene file (key = value).
 *
 * A row says everything about its key once: its name, the kind and range
 * of its value, the function that stores it, whether a scene file may set
 * it, and its --help line.  The scene layer has the table of the model's
 * parameters (scene.h), the program has its own options; parsing, refusal
 * messages, --help and the scene-file keys all come from these rows.
 *
 * A refused value has one message, wherever it was given:
 *   fov: bad value '171' (1 .. 170)
 * and a scene file's reader puts "FILE:LINE: " before it.
 */
#ifndef SETTING_H
#define SETTING_H

#include <stddef.h>
#include <stdio.h>

typedef enum setting_kind {
	SETTING_FLAG,   /* no value on the command line; yes|no|1|0 in a file */
	SETTING_NUMBER, /* a finite number from lo to hi */
	SETTING_WHOLE,  /* a whole number from lo to hi */
	SETTING_WORD,   /* one of words[] */
	SETTING_TEXT,   /* a string that is not empty: a path, a name */
	SETTING_PARSED  /* the setter reads the text itself */
} setting_kind;

enum {
	SETTING_CLI_ONLY = 1, /* belongs to one run: refused in a scene file */
	SETTING_HIDDEN = 2    /* not in --help (an alias, a tool for tests) */
};

/* A value, as given and as the row's kind read it. */
typedef struct setting_value {
	const char *text; /* as given ("" for a flag on the command line) */
	double num;       /* NUMBER, WHOLE; FLAG: 1 yes, 0 no */
	int word;         /* WORD: the index into words[] */
} setting_value;

typedef struct setting {
	const char *name; /* --name on the command line, name = in a file */
	setting_kind kind;
	double lo, hi;            /* NUMBER, WHOLE: the range, inclusive */
	const char *const *words; /* WORD: the accepted words, NULL-ended */
	const char *want;         /* what a refusal says is accepted */
	/* Stores the value into obj.  Returns 0, or -1 to refuse it, with a
	 * reason in why (left empty: `want` is the reason). */
	int (*set)(void *obj, const setting_value *v, char *why,
		   size_t whylen);
	/* A repeatable key (wave, button) has one: it empties the list, so
	 * that a source's first value replaces what came before it. */
	void (*clear)(void *obj);
	unsigned flags;   /* SETTING_CLI_ONLY, SETTING_HIDDEN */
	int group;        /* which block of --help lists it (the caller's) */
	const char *arg;  /* --help: the value's placeholder, NULL for a flag */
	const char *help; /* --help: the text; '\n' starts a continuation line */
} setting;

/* The row named `name` among n rows, or NULL. */
const setting *setting_find(const setting *rows, size_t n, const char *name);

/*
 * What one source (a scene file, the command line) has set of the
 * repeatable keys: their first value from a source replaces the earlier
 * ones (the scene's preset waves, a file's buttons).
 */
#define SETTING_MAX_LISTS 4
typedef struct setting_source {
	const setting *seen[SETTING_MAX_LISTS];
	int n;
} setting_source;

/*
 * Reads `text` by the row's kind and stores it with the row's setter
 * (text NULL: a flag given on the command line).  src may be NULL (a
 * repeatable key then adds to its list).  Returns 0, or -1 with
 * "NAME: bad value 'TEXT' (REASON)" in err.
 */
int setting_apply(const setting *s, void *obj, const char *text,
		  setting_source *src, char *err, size_t errlen);

/* Writes the row's --help entry: "  --name ARG", its text from column 24
 * (on the next line if the head is too wide), continuation lines. */
void setting_help(const setting *s, FILE *fp);

/*
 * The one reader of every number a user types: decimal only, an optional
 * sign, digits with an optional point, an optional exponent with its
 * digits ("12", "-0.5", ".5", "1e9"), spaces around it allowed.  Hex,
 * inf, nan, an empty field, anything else before or after it, and a value
 * that overflows or underflows a double are refused.  0, or -1.
 */
int setting_parse_double(const char *s, double *out);

#endif

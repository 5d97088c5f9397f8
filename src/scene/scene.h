/*
 * scene.h - the scene model of docs/model.md: parameters, validation,
 * and the derived geometry that every renderer shares.
 *
 * A `scene` is what the user says (scene file, command line).  A
 * `scene_geom` is that scene fitted to one screen: the camera frame, the
 * focal length F in pixels, the sky distance Y, the shore row R and the
 * projection, all in double precision.  Renderers build their tables from
 * a scene_geom; the reference renderer evaluates it per pixel.
 *
 * Units: metres, degrees in the scene (what people type), radians in the
 * geometry.  World axes: x right, y forward (toward the sky), z up; the eye
 * is at p = (0, -H, V).
 */
#ifndef SCENE_H
#define SCENE_H

#include <stddef.h>
#include <stdint.h>

#include "pixels/canvas.h"
#include "scene/setting.h"

#define SCENE_MAX_WAVES 8
#define SCENE_G 9.81 /* m/s^2, for the deep-water dispersion */
#define SCENE_FRESNEL_R0 0.02

typedef enum scene_projection {
	SCENE_RECTILINEAR,
	SCENE_SPHERE
} scene_projection;

typedef enum scene_shore_mode {
	SCENE_SHORE_DEFAULT, /* auto where the bottom rows are blank, else centre */
	SCENE_SHORE_AUTO,    /* auto, and an error if there is no blank area */
	SCENE_SHORE_ROW,     /* shore_row given */
	SCENE_SHORE_DISTANCE /* sky_distance Y given */
} scene_shore_mode;

typedef enum scene_refl_mode {
	SCENE_REFL_NONE,    /* out = sky (docs/model.md §8.1) */
	SCENE_REFL_CONST,   /* out = R sky + (1 - R) c, R constant */
	SCENE_REFL_FRESNEL  /* R = Schlick's term with R0 = 0.02 */
} scene_refl_mode;

/* What a ray above the top of the saved sky shows (docs/model.md §5.8). */
typedef enum scene_above {
	SCENE_ABOVE_CLAMP,  /* the top row of its column */
	SCENE_ABOVE_EXTEND, /* a gradient fitted to the top rows, continued */
	SCENE_ABOVE_MIRROR  /* the sky reflected about its top edge */
} scene_above;

typedef struct scene_wave {
	double amplitude; /* A, m */
	double length;    /* l, m, > 0 */
	double direction; /* degrees; 0 along +x, 90 toward the sky */
	double phase;     /* degrees */
} scene_wave;

/* A moment as whole seconds and nanoseconds: exact for any uptime, unlike
 * a double, so that wave phases wrap exactly (see scene_wave_time_phase). */
typedef struct scene_time {
	int64_t sec;
	int32_t nsec; /* 0 .. 999999999 */
} scene_time;

typedef struct scene {
	double H;       /* horizontal distance of the eye from the origin, > 0 */
	double V;       /* eye height above the water, > 0 */
	double fov_deg; /* horizontal field of view, 1 .. 170 */
	scene_projection projection;
	scene_shore_mode shore_mode;
	int shore_row;       /* R, with SCENE_SHORE_ROW */
	double sky_distance; /* Y, with SCENE_SHORE_DISTANCE */
	scene_above above;   /* the sky above its top edge */
	int nwaves;
	scene_wave waves[SCENE_MAX_WAVES];
	scene_refl_mode refl;
	double reflectance;      /* with SCENE_REFL_CONST, 0 .. 1 */
	canvas_rgb water_colour; /* c, with any reflectance */
	scene_time time;         /* the frame to render */
	unsigned given;          /* SCENE_GIVEN_*: keys a user set */
} scene;

/* Keys whose having been set changes what the program may choose. */
enum {
	SCENE_GIVEN_HEIGHT = 1,      /* scene_choose_eye leaves V alone */
	SCENE_GIVEN_REFLECTANCE = 2  /* a water colour no longer picks one */
};

/* The defaults: a person standing on a bank, looking over a lake. */
void scene_defaults(scene *sc);

/*
 * The scene's keys, one row each (setting.h): distance, height, fov,
 * projection, shore, sky-distance, above, wave, waves, preset, time, reflectance,
 * water-colour (and water-color).  The setters take a scene *.
 *
 * Reflectance and water colour, in any order and from any source: both
 * given, both as given; a water colour alone implies reflectance fresnel;
 * a reflectance alone (0 .. 1, fresnel) blends in the default colour
 * 10303a.
 */
extern const setting scene_settings[];
extern const size_t scene_nsettings;

/*
 * Sets one key, as named in a scene file or a long option without its
 * dashes; a wave is added to the scene's waves.  Returns 0; 1 if the key
 * is not a scene key (the caller may know it); -1 for a bad value, with
 * "KEY: bad value 'VALUE' (REASON)" in err.
 */
int scene_set(scene *sc, const char *key, const char *value, char *err,
	      size_t errlen);

/*
 * The scene on one W x S screen.  Everything a renderer needs that does not
 * depend on the pixel: the camera frame f, r = (1,0,0), up; F; the sky
 * distance Y (given, or derived from the shore row); the shore row R of the
 * centre column (the first water row there).
 */
typedef struct scene_geom {
	int W, S;
	scene_projection projection;
	double H, V, L;   /* L = sqrt(H^2 + V^2) */
	double F;         /* pixels per unit of tan(theta) or of theta */
	double f[3], up[3];
	double Y;         /* the sky plane y = Y */
	int shore_row;    /* R in the centre column */
	double fov;       /* radians */
} scene_geom;

/* The least distance of the sky plane in front of the eye, relative to H
 * (docs/model.md §9.3): closer, the water's arithmetic cannot tell the
 * two apart. */
#define SCENE_MIN_SKY_GAP 1e-9

/*
 * Fits the scene to a screen.  `sky_end` is the shore row found by looking
 * at the screen (the first row of the blank area at the bottom, or -1 if
 * there is none); it serves SCENE_SHORE_AUTO and SCENE_SHORE_DEFAULT.
 * Returns 0, or -1 with a message naming the impossible combination.
 */
int scene_geom_init(scene_geom *g, const scene *sc, int W, int S,
		    int sky_end, char *err, size_t errlen);

/*
 * The default eye on a W x S screen (docs/model.md §4.7).  When the height
 * was not given and the shore row (as scene_geom_init would take it) lies
 * at or above the water's vanishing line, or too close below it for a
 * finite sky, the eye is raised, keeping the distance H: V is chosen so
 * that the vanishing line lies SCENE_HORIZON_MARGIN of the screen's height
 * (at least one row) above the shore line, rounded up to three significant
 * figures.  Returns 1 with the new V in sc->V and, in note, one line
 * "height 1.6 m cannot show a shore at row 264 on this 1280x800 screen;
 * using height 4.12 m"; 0 with sc unchanged when the scene is valid as it
 * is, the height was given, the shore comes from a sky distance, or no
 * height of at most 1e7 m makes it valid (scene_geom_init then says why).
 */
#define SCENE_HORIZON_MARGIN 0.02
int scene_choose_eye(scene *sc, int W, int S, int sky_end, char *note,
		     size_t notelen);

/* The line of sight of pixel (i, j)'s centre (not normalised). */
void scene_pixel_dir(const scene_geom *g, double u, double w, double d[3]);

/*
 * Screen position (u, w) of direction v by the scene's projection.  Returns
 * 0, or -1 when v has no position (rectilinear and v.f <= 0).
 */
int scene_project(const scene_geom *g, const double v[3], double *u,
		  double *w);

/* Where the line of sight of pixel centre (u, w) meets z = 0 with y < Y:
 * 1 (and the point r, if not NULL), else 0 (a sky pixel). */
int scene_water_point(const scene_geom *g, double u, double w, double r[3]);
/* The same for the line of sight d of a pixel (scene_pixel_dir). */
int scene_water_dir(const scene_geom *g, const double d[3], double r[3]);

/* R(i): the first water row of column i (S if it has none; 0 if it has no
 * sky).  Exact with respect to scene_water_point at pixel centres. */
int scene_first_water_row(const scene_geom *g, int i);

/*
 * The first row of the blank area at the bottom of a screen: the smallest
 * R such that rows R .. S-1 hold one colour; -1 if the last row is not one
 * colour or the whole screen is (no sky).
 */
int scene_find_sky_end(const canvas *c);

/* A wave's derived constants. */
typedef struct scene_wave_k {
	double K;            /* 2 pi / l, rad/m */
	double omega;        /* sqrt(g K), rad/s */
	double cos_a, sin_a; /* direction */
	double c;            /* phase, radians */
	uint64_t freq_frac;  /* omega / 2 pi in turns/s: fractional part, Q0.64 */
	uint64_t freq_int;   /* and its whole part */
} scene_wave_k;

void scene_wave_derive(const scene_wave *w, scene_wave_k *k);

/*
 * omega t mod 2 pi, as a fraction of a turn in Q0.32.  Exact modular
 * arithmetic on the whole seconds (a 64-bit product that wraps), so the
 * phase at t = 1e9 s is as precise as at t = 1 s: a display that has run
 * for months shows the same motion as one started a second ago.
 */
uint32_t scene_wave_time_phase(const scene_wave_k *k, scene_time t);

#endif

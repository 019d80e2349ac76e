/* Plots: a linear field written with the kernel's output functions is drawn
 * with the colour map's colour at its nodes and inside its triangles, the
 * zero contour of y - 0.5 lies on the row of y = 0.5, the colour bar runs
 * through the map, the background stays white; a chart puts a known line
 * at known pixels; the report embeds PNGs of the size it states; bad input
 * gives one-line errors. */
#include "ctx.h"
#include "fields.h"
#include "mesh.h"
#include "output.h"
#include "plot.h"
#include "scene.h"
#include "test.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Colour tolerance per channel: the map is interpolated linearly in RGB
 * inside each sub-triangle and the image is 8 bits per channel. */
#define COLOUR_TOL (6.0 / 255.0)
/* [px] the contour may sit half a line width off the exact row. */
#define ROW_TOL 1.5
/* [px] half the side of the window searched for a reference marker's ring
 * (radius 4 px, plus antialiasing). */
#define MARKER_WIN 6
/* Channel sum below which a pixel counts as the markers' black ink, and
 * above which as background (white is 3). */
#define INK_MAX 1.2
#define PAPER_MIN 2.7

/* [Pa] a linear field (exact on any triangulation), shifted by t. */
static double f_at(double x, double y, double t) { return x + 2 * y + t; }

static void write_run(breach_ctx *ctx, const char *dir)
{
  struct breach_mesh *mesh = NULL;
  /* the unit square as four triangles around its centre */
  T_OK(ctx, breach_mesh_create(ctx, 2, 5, 4, &mesh));
  const double x[] = {0, 0, 1, 0, 1, 1, 0, 1, 0.5, 0.5};
  const breach_idx elem[] = {0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4};
  memcpy(mesh->x, x, sizeof x);
  memcpy(mesh->elem, elem, sizeof elem);
  T_OK(ctx, breach_mesh_finish(ctx, mesh));
  breach_fields *fields = NULL;
  T_OK(ctx, breach_fields_create(ctx, &fields));
  const struct breach_field_spec specs[] = {
    {"f", BREACH_LOC_NODE, 1, 0, BREACH_FIELD_STATE, "Pa", ""},
    {"phi", BREACH_LOC_NODE, 1, 0, BREACH_FIELD_STATE, "m", ""},
    {"velocity", BREACH_LOC_NODE, -1, 0, BREACH_FIELD_STATE, "m/s", ""},
    {"particle_position", BREACH_LOC_PARTICLE, -1, 0, BREACH_FIELD_STATE, "m", ""},
  };
  for (size_t i = 0; i < sizeof specs / sizeof specs[0]; i++)
    T_OK(ctx, breach_fields_declare(fields, &specs[i], "test"));
  T_OK(ctx, breach_fields_allocate(fields, 5, 4, 2));
  T_OK(ctx, breach_fields_resize_particles(fields, 2));
  double *f = breach_field_data(breach_fields_find(fields, "f"), 0);
  double *phi = breach_field_data(breach_fields_find(fields, "phi"), 0);
  double *u = breach_field_data(breach_fields_find(fields, "velocity"), 0);
  double *p = breach_field_data(breach_fields_find(fields, "particle_position"), 0);
  p[0] = 0.2, p[1] = 0.8, p[2] = 0.8, p[3] = 0.2;
  breach_output *out = NULL;
  T_OK(ctx, breach_output_create(ctx, dir, mesh, fields, NULL, false, &out));
  T_OK(ctx, breach_output_commit(out));
  for (int k = 0; k < 2; k++) {
    for (int i = 0; i < 5; i++) {
      f[i] = f_at(x[2 * i], x[2 * i + 1], k);
      phi[i] = x[2 * i + 1] - 0.5;
      u[2 * i] = 1.0;
      u[2 * i + 1] = x[2 * i];
    }
    T_OK(ctx, breach_output_write(out, (double)k));
  }
  breach_output_destroy(&out);
  breach_fields_destroy(&fields);
  breach_mesh_destroy(&mesh);
}

static void pixel(cairo_surface_t *s, double px, double py, double rgb[3])
{
  const unsigned char *d = cairo_image_surface_get_data(s);
  int stride = cairo_image_surface_get_stride(s);
  uint32_t v;
  memcpy(&v, d + (int)py * stride + (int)px * 4, sizeof v);
  rgb[0] = ((v >> 16) & 255) / 255.0;
  rgb[1] = ((v >> 8) & 255) / 255.0;
  rgb[2] = (v & 255) / 255.0;
}

static void check_colour(cairo_surface_t *s, double px, double py,
                         const double want[3], const char *what)
{
  double got[3];
  pixel(s, px, py, got);
  for (int c = 0; c < 3; c++)
    T_CHECK_MSG(fabs(got[c] - want[c]) <= COLOUR_TOL, "%s at (%g, %g): channel "
                "%d is %g, expected %g", what, px, py, c, got[c], want[c]);
}

static void to_px(const struct breach_field_frame *fr, double x, double y,
                  double *px, double *py)
{
  *px = fr->left + (x - fr->x0) * fr->scale;
  *py = fr->top + (fr->y1 - y) * fr->scale;
}

static void test_field(breach_ctx *ctx, breach_results *r)
{
  T_CHECK(breach_results_step_count(r) == 2);
  size_t step = 9;
  T_OK(ctx, breach_results_find_time(r, 0.8, &step));
  T_CHECK(step == 1);
  T_ERR(ctx, breach_results_find_time(r, 5.0, &step), BREACH_ERR_INPUT,
        "outside the run's output times");
  struct breach_field_plot opt = {.field = "f", .component = -1,
                                  .cmap = BREACH_CMAP_AUTO};
  cairo_surface_t *s = NULL;
  struct breach_field_frame fr;
  T_OK(ctx, breach_field_plot_render(r, 1, &opt, &s, &fr));
  if (!s) return;
  T_CHECK(fr.cmap == BREACH_CMAP_VIRIDIS); /* f > 0: sequential */
  T_CLOSE(fr.vmin, 1.0, 1e-12);
  T_CLOSE(fr.vmax, 4.0, 1e-12);
  /* the node at the centre, and points inside two triangles */
  const double pts[][2] = {{0.5, 0.5}, {0.25, 0.7}, {0.8, 0.3}, {0.5, 0.1}};
  for (size_t i = 0; i < sizeof pts / sizeof pts[0]; i++) {
    double px, py, want[3];
    to_px(&fr, pts[i][0], pts[i][1], &px, &py);
    breach_cmap_eval(fr.cmap, (f_at(pts[i][0], pts[i][1], 1) - fr.vmin) /
                                  (fr.vmax - fr.vmin), want);
    check_colour(s, px, py, want, "field");
  }
  /* the colour bar runs from the map's bottom to its top */
  for (double sv = 0.1; sv < 0.95; sv += 0.2) {
    double want[3];
    breach_cmap_eval(fr.cmap, sv, want);
    check_colour(s, fr.bar_x + 0.5 * fr.bar_w, fr.bar_y + (1 - sv) * fr.bar_h,
                 want, "colour bar");
  }
  /* background: the corner, and between the drawing and the bar */
  const double white[3] = {1, 1, 1};
  check_colour(s, 2, 2, white, "background");
  check_colour(s, fr.left + fr.area_w + 10, fr.top + 0.5 * fr.area_h, white,
               "gap");
  cairo_surface_destroy(s);

  /* the zero contour of phi = y - 0.5: black pixels on the row of y = 0.5 */
  opt.contour = "phi";
  T_OK(ctx, breach_field_plot_render(r, 1, &opt, &s, &fr));
  if (!s) return;
  double px, py_want;
  to_px(&fr, 0.3, 0.5, &px, &py_want);
  double sum = 0;
  int n = 0;
  for (int row = (int)fr.top + 2; row < (int)(fr.top + fr.area_h) - 2; row++) {
    double rgb[3];
    pixel(s, px, row, rgb);
    if (rgb[0] + rgb[1] + rgb[2] < 0.3) {
      sum += row + 0.5;
      n++;
    }
  }
  T_CHECK_MSG(n >= 1 && n <= 4, "%d black rows in the contour's column", n);
  if (n) T_CLOSE(sum / n, py_want, ROW_TOL);
  cairo_surface_destroy(s);

  /* a signed field gets the diverging map, symmetric about 0 */
  opt.field = "phi";
  opt.contour = NULL;
  opt.particles = true;
  opt.arrows = "velocity";
  T_OK(ctx, breach_field_plot_render(r, 1, &opt, &s, &fr));
  T_CHECK(fr.cmap == BREACH_CMAP_COOLWARM);
  T_CLOSE(fr.vmax, -fr.vmin, 1e-12);
  if (s) cairo_surface_destroy(s);

  /* bad requests */
  opt = (struct breach_field_plot){.field = "velocty", .component = -1};
  T_ERR(ctx, breach_field_plot_render(r, 1, &opt, &s, NULL), BREACH_ERR_INPUT,
        "did you mean 'velocity'");
  opt.field = "f";
  opt.component = 1;
  T_ERR(ctx, breach_field_plot_render(r, 1, &opt, &s, NULL), BREACH_ERR_INPUT,
        "is a scalar");
  opt.component = -1;
  opt.contour = "velocity";
  T_ERR(ctx, breach_field_plot_render(r, 1, &opt, &s, NULL), BREACH_ERR_INPUT,
        "not a scalar node field");
  opt.contour = NULL;
  opt.arrows = "f";
  T_ERR(ctx, breach_field_plot_render(r, 1, &opt, &s, NULL), BREACH_ERR_INPUT,
        "not a vector field");
  T_CHECK(s == NULL);
}

static void test_chart(breach_ctx *ctx, const char *dir)
{
  /* a = 2 t: the line passes through the pixel of (0.5, 1) */
  t_write_file(dir, "series-ledger.csv", "t,a,b\n0,0,1\n0.5,1,1\n1,2,1\n");
  struct breach_csv csv;
  T_OK(ctx, breach_csv_read(ctx, t_write_file(dir, "ref.csv",
                                              "# measured\nx,height\n0,0\n1,2\n"), &csv));
  T_CHECK(csv.n_cols == 2 && csv.n_rows == 2);
  size_t col = 9;
  T_OK(ctx, breach_csv_column(ctx, &csv, "height", &col));
  T_CHECK(col == 1);
  T_ERR(ctx, breach_csv_column(ctx, &csv, "heigth", &col), BREACH_ERR_INPUT,
        "did you mean 'height'");
  /* a sloped line, and b = 1 level: its pixels are fully covered */
  const double one[2] = {1, 1};
  const struct breach_chart_line lines[] = {
    {.label = "a", .x = csv.v, .y = csv.v + 2, .n = 2},
    {.label = "b", .x = csv.v, .y = one, .n = 2},
  };
  struct breach_chart c = {.title = "t", .xlabel = "x", .ylabel = "y",
                           .lines = lines, .n_lines = 2};
  cairo_surface_t *s = NULL;
  struct breach_chart_frame fr;
  T_OK(ctx, breach_chart_render(ctx, &c, &s, &fr));
  if (s) {
    double px = fr.left + (0.25 - fr.xmin) / (fr.xmax - fr.xmin) * fr.w;
    double py = fr.top + (fr.ymax - 1.0) / (fr.ymax - fr.ymin) * fr.h;
    const double vermillion[3] = {0.835, 0.369, 0.0}; /* the palette's second */
    check_colour(s, px, py, vermillion, "level line");
    /* the sloped line through (0.5, 1): bluish around its pixel */
    double rgb[3];
    px = fr.left + (0.75 - fr.xmin) / (fr.xmax - fr.xmin) * fr.w;
    py = fr.top + (fr.ymax - 1.5) / (fr.ymax - fr.ymin) * fr.h;
    pixel(s, px, py, rgb);
    T_CHECK_MSG(rgb[2] > rgb[0] + 0.3, "sloped line: %g %g %g", rgb[0], rgb[1], rgb[2]);
    pixel(s, px, fr.top + 0.9 * fr.h, rgb);
    T_CHECK_MSG(rgb[0] > 0.8 && rgb[1] > 0.8 && rgb[2] > 0.8,
                "below the line is not background: %g %g %g", rgb[0], rgb[1], rgb[2]);
    cairo_surface_destroy(s);
  }
  breach_csv_free(&csv);

  const char *refs[] = {t_write_file(dir, "ref2.csv", "# h\n0,0.5\n1,1.5\n")};
  T_OK(ctx, breach_plot_series_chart(ctx, NULL, dir, "ledger", "t", "a,b", refs,
                                     1, 0, &s));
  if (s) cairo_surface_destroy(s);
  T_ERR(ctx, breach_plot_series_chart(ctx, NULL, dir, "ledger", NULL, "c", NULL,
                                      0, 0, &s), BREACH_ERR_INPUT, "no column 'c'");
  T_ERR(ctx, breach_plot_series_chart(ctx, NULL, dir, "nope", NULL, NULL, NULL,
                                      0, 0, &s), BREACH_ERR_IO, "series-nope.csv");
  /* a line probe of three points sampled twice: a profile at a time */
  t_write_file(dir, "probe-floor.csv",
               "t,point,x,y,f\n0,0,0,0,1\n0,1,0.5,0,2\n0,2,1,0,3\n"
               "1,0,0,0,2\n1,1,0.5,0,3\n1,2,1,0,4\n");
  T_OK(ctx, breach_plot_probe_chart(ctx, NULL, dir, "floor", NULL, NULL, -1,
                                    true, 0.9, NULL, 0, 0, &s, NULL));
  if (s) cairo_surface_destroy(s);
  T_OK(ctx, breach_plot_probe_chart(ctx, NULL, dir, "floor", "t", "f", 2,
                                    false, 0, NULL, 0, 0, &s, NULL));
  if (s) cairo_surface_destroy(s);
  T_ERR(ctx, breach_plot_probe_chart(ctx, NULL, dir, "floor", NULL, NULL, -1,
                                     true, 7.0, NULL, 0, 0, &s, NULL),
        BREACH_ERR_INPUT, "--time 7 s is outside the samples");
  T_ERR(ctx, breach_plot_probe_chart(ctx, NULL, dir, "floor", "t", NULL, 5,
                                     false, 0, NULL, 0, 0, &s, NULL),
        BREACH_ERR_INPUT, "--point 5");
  T_ERR(ctx, breach_plot_probe_chart(ctx, NULL, dir, "floor", "w", NULL, -1,
                                     false, 0, NULL, 0, 0, &s, NULL),
        BREACH_ERR_INPUT, "against t, s");
  t_write_file(dir, "series-bad.csv", "t,a\n0,1\n1,x\n");
  T_ERR(ctx, breach_plot_series_chart(ctx, NULL, dir, "bad", NULL, NULL, NULL,
                                      0, 0, &s), BREACH_ERR_INPUT, "series-bad.csv:3:");
}

/* Decode base64 up to the first character outside the alphabet. */
static size_t unbase64(const char *s, unsigned char *out, size_t max)
{
  static const char digits[] =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  size_t n = 0;
  unsigned acc = 0;
  int bits = 0;
  for (; *s && *s != '=' && strchr(digits, *s); s++) {
    acc = (acc << 6) | (unsigned)(strchr(digits, *s) - digits);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      if (n < max) out[n] = (unsigned char)(acc >> bits);
      n++;
    }
  }
  return n;
}

static void test_report(breach_ctx *ctx, const char *dir)
{
  char path[8192 + 64];
  snprintf(path, sizeof path, "%s/report.html", dir);
  T_OK(ctx, breach_report_write(ctx, dir, path));
  FILE *f = fopen(path, "rb");
  T_CHECK(f != NULL);
  if (!f) return;
  static char html[1 << 22];
  size_t n = fread(html, 1, sizeof html - 1, f);
  fclose(f);
  html[n] = '\0';
  T_CHECK(strstr(html, "series-ledger.csv") != NULL);
  T_CHECK(strstr(html, "<figcaption>velocity</figcaption>") != NULL);
  const char *img = strstr(html, "<img width=\"");
  T_CHECK(img != NULL);
  if (!img) return;
  int w = 0, h = 0;
  T_CHECK(sscanf(img, "<img width=\"%d\" height=\"%d\"", &w, &h) == 2);
  const char *data = strstr(img, "data:image/png;base64,");
  T_CHECK(data != NULL);
  if (!data) return;
  static unsigned char png[1 << 21];
  size_t len = unbase64(data + strlen("data:image/png;base64,"), png, sizeof png);
  T_CHECK(len > 33 && len <= sizeof png);
  /* PNG signature, then the IHDR chunk: big-endian width and height */
  T_CHECK(memcmp(png, "\x89PNG\r\n\x1a\n", 8) == 0);
  T_CHECK(memcmp(png + 12, "IHDR", 4) == 0);
  uint32_t pw = (uint32_t)png[16] << 24 | (uint32_t)png[17] << 16 | (uint32_t)png[18] << 8 | png[19];
  uint32_t ph = (uint32_t)png[20] << 24 | (uint32_t)png[21] << 16 | (uint32_t)png[22] << 8 | png[23];
  T_CHECK((int)pw == w && (int)ph == h && w > 100 && h > 100);
  T_ERR(ctx, breach_report_write(ctx, "/nonexistent/run", path), BREACH_ERR_IO,
        "run directory '/nonexistent/run'");
}

/* The darkest pixel's channel sum in the window around (px, py). */
static double darkest(cairo_surface_t *s, double px, double py)
{
  double least = 3;
  for (int dy = -MARKER_WIN; dy <= MARKER_WIN; dy++)
    for (int dx = -MARKER_WIN; dx <= MARKER_WIN; dx++) {
      double rgb[3];
      pixel(s, px + dx, py + dy, rgb);
      least = fmin(least, rgb[0] + rgb[1] + rgb[2]);
    }
  return least;
}

/* The probe file's scene with a reference (the `REF` placeholder). */
static const char *reference_scene(const char *ref, char *buf, size_t size)
{
  snprintf(buf, size,
           "output:\n"
           "  probes:\n"
           "    - name: floor\n"
           "      line: {from: [0, 0], to: [1, 0], n: 3}\n"
           "      fields: [f]\n"
           "      reference: %s\n"
           "      reference_label: measured head\n", ref);
  return buf;
}

static int copy_refs(breach_ctx *ctx, const char *text, const char *scene_dir,
                     const char *dir)
{
  breach_scene *scene = NULL;
  int rc = breach_scene_parse(ctx, "scene.yaml", text, strlen(text), &scene);
  if (!rc)
    rc = breach_plot_copy_references(ctx, breach_snode_get(breach_scene_root(scene),
                                                           "output"),
                                     scene_dir, dir);
  breach_scene_destroy(&scene);
  return rc;
}

/* A reference file named by the scene: copied into the run directory at
 * setup, drawn as black open circles at its points on the probe's chart
 * (with and without it the chart differs there), and in the report; bad
 * references are one-line errors at the scene location. */
static void test_scene_reference(breach_ctx *ctx, const char *tmp, const char *dir)
{
  char sdir[8192], text[1024], path[8192 + 64];
  snprintf(sdir, sizeof sdir, "%s/scene", tmp);
  mkdir(sdir, 0755);
  /* off the profile f = 2 + 2 x of t = 1 in probe-floor.csv */
  const double mx[2] = {0.25, 0.75}, my[2] = {3.8, 2.2};
  t_write_file(sdir, "measured.csv",
               "# pressure head along the floor\n# x [m], head [Pa]\n"
               "x,other,head\n0.25,9,3.8\n0.75,9,2.2\n");
  t_write_file(sdir, "bad.csv", "x,head\n0,1\n1,z\n");
  const char *spec = "measured.csv:x,head";
  T_OK(ctx, copy_refs(ctx, reference_scene(spec, text, sizeof text), sdir, dir));
  snprintf(path, sizeof path, "%s/reference-floor.csv", dir);
  T_CHECK(access(path, R_OK) == 0);

  cairo_surface_t *plain = NULL, *with = NULL;
  struct breach_chart_frame f0, f1;
  T_OK(ctx, breach_plot_probe_chart(ctx, NULL, dir, "floor", NULL, NULL, -1,
                                    false, 0, NULL, 0, 0, &plain, &f0));
  /* the run's copy of the scene is how the chart finds the reference */
  t_write_file(dir, "scene.yaml", text);
  T_OK(ctx, breach_plot_probe_chart(ctx, NULL, dir, "floor", NULL, NULL, -1,
                                    false, 0, NULL, 0, 0, &with, &f1));
  for (int k = 0; plain && with && k < 2; k++) {
    double px0 = f0.left + (mx[k] - f0.xmin) / (f0.xmax - f0.xmin) * f0.w;
    double py0 = f0.top + (f0.ymax - my[k]) / (f0.ymax - f0.ymin) * f0.h;
    double px1 = f1.left + (mx[k] - f1.xmin) / (f1.xmax - f1.xmin) * f1.w;
    double py1 = f1.top + (f1.ymax - my[k]) / (f1.ymax - f1.ymin) * f1.h;
    double ink = darkest(with, px1, py1), blank = darkest(plain, px0, py0);
    T_CHECK_MSG(ink < INK_MAX, "no marker at reference point %d: darkest %g", k, ink);
    T_CHECK_MSG(blank > PAPER_MIN, "without the reference, point %d is not "
                "background: %g", k, blank);
    double rgb[3];
    pixel(with, px1, py1, rgb);
    T_CHECK_MSG(rgb[0] + rgb[1] + rgb[2] > PAPER_MIN, "marker %d is not open", k);
  }

  /* the report's chart of the probe is this chart at the report's width */
  snprintf(path, sizeof path, "%s/report.html", dir);
  T_OK(ctx, breach_report_write(ctx, dir, path));
  FILE *fh = fopen(path, "rb");
  static char html[1 << 22];
  size_t n = fh ? fread(html, 1, sizeof html - 1, fh) : 0;
  if (fh) fclose(fh);
  html[n] = '\0';
  const char *cap = strstr(html, "alt=\"probe-floor.csv\"");
  const char *data = cap ? strstr(cap, "data:image/png;base64,") : NULL;
  T_CHECK(data != NULL);
  static unsigned char png[1 << 21];
  size_t len = data ? unbase64(data + strlen("data:image/png;base64,"), png,
                               sizeof png) : 0;
  snprintf(path, sizeof path, "%s/report-floor.png", tmp);
  FILE *pf = len ? fopen(path, "wb") : NULL;
  if (pf) {
    fwrite(png, 1, len, pf);
    fclose(pf);
  }
  cairo_surface_t *rep = pf ? cairo_image_surface_create_from_png(path) : NULL;
  T_CHECK(rep && cairo_surface_status(rep) == CAIRO_STATUS_SUCCESS);
  cairo_surface_t *at = NULL;
  struct breach_chart_frame fr;
  if (rep && cairo_surface_status(rep) == CAIRO_STATUS_SUCCESS)
    T_OK(ctx, breach_plot_probe_chart(ctx, NULL, dir, "floor", NULL, NULL, -1,
                                      false, 0, NULL, 0,
                                      cairo_image_surface_get_width(rep), &at, &fr));
  for (int k = 0; at && k < 2; k++) {
    double px = fr.left + (mx[k] - fr.xmin) / (fr.xmax - fr.xmin) * fr.w;
    double py = fr.top + (fr.ymax - my[k]) / (fr.ymax - fr.ymin) * fr.h;
    T_CHECK_MSG(darkest(rep, px, py) < INK_MAX, "no marker %d in the report", k);
  }
  if (at) cairo_surface_destroy(at);
  if (rep) cairo_surface_destroy(rep);
  if (plain) cairo_surface_destroy(plain);
  if (with) cairo_surface_destroy(with);

  T_ERR(ctx, copy_refs(ctx, reference_scene("nope.csv", text, sizeof text), sdir, dir),
        BREACH_ERR_INPUT, "scene.yaml:6:18: probe 'floor': cannot read reference "
        "'nope.csv': No such file or directory");
  T_ERR(ctx, copy_refs(ctx, reference_scene("bad.csv", text, sizeof text), sdir, dir),
        BREACH_ERR_INPUT, "bad.csv:3: expected 2 numbers");
  T_ERR(ctx, copy_refs(ctx, reference_scene("measured.csv:x,hed", text, sizeof text),
                       sdir, dir),
        BREACH_ERR_INPUT, "scene.yaml:6:18: probe 'floor': reference "
        "'measured.csv': ");
  T_ERR(ctx, copy_refs(ctx, reference_scene("measured.csv:x,hed", text, sizeof text),
                       sdir, dir),
        BREACH_ERR_INPUT, "no column 'hed' (did you mean 'head'?");
  T_ERR(ctx, copy_refs(ctx, "output:\n  probes:\n    - {name: floor, reference_label: x}\n",
                       sdir, dir),
        BREACH_ERR_INPUT, "scene.yaml:3:38: probe 'floor': reference_label");
  /* a reference the run directory lost is an error, not a silent omission */
  t_write_file(dir, "scene.yaml", reference_scene(spec, text, sizeof text));
  snprintf(path, sizeof path, "%s/reference-floor.csv", dir);
  unlink(path);
  cairo_surface_t *s = NULL;
  T_ERR(ctx, breach_plot_probe_chart(ctx, NULL, dir, "floor", NULL, NULL, -1,
                                     false, 0, NULL, 0, 0, &s, NULL),
        BREACH_ERR_IO, "reference-floor.csv: No such file");
  snprintf(path, sizeof path, "%s/scene.yaml", dir);
  unlink(path);
}

static void test_bad_runs(breach_ctx *ctx, const char *tmp)
{
  breach_results *r = NULL;
  char dir[8192];
  snprintf(dir, sizeof dir, "%s/missing", tmp);
  T_ERR(ctx, breach_results_open(ctx, dir, &r), BREACH_ERR_IO, "No such file");
  T_ERR(ctx, breach_results_open(ctx, tmp, &r), BREACH_ERR_IO, "run.h5");
  snprintf(dir, sizeof dir, "%s/junk", tmp);
  mkdir(dir, 0755);
  t_write_file(dir, "run.h5", "not hdf5");
  T_ERR(ctx, breach_results_open(ctx, dir, &r), BREACH_ERR_INPUT, "not an HDF5 file");
  /* a 3D run: one tetrahedron */
  struct breach_mesh *mesh = NULL;
  T_OK(ctx, breach_mesh_create(ctx, 3, 4, 1, &mesh));
  const double x[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  const breach_idx elem[] = {0, 1, 2, 3};
  memcpy(mesh->x, x, sizeof x);
  memcpy(mesh->elem, elem, sizeof elem);
  T_OK(ctx, breach_mesh_finish(ctx, mesh));
  breach_fields *fields = NULL;
  T_OK(ctx, breach_fields_create(ctx, &fields));
  const struct breach_field_spec g_spec = {"g", BREACH_LOC_NODE, 1, 0,
                                           BREACH_FIELD_STATE, "m", ""};
  T_OK(ctx, breach_fields_declare(fields, &g_spec, "test"));
  T_OK(ctx, breach_fields_allocate(fields, 4, 1, 3));
  double *g = breach_field_data(breach_fields_find(fields, "g"), 0);
  for (int i = 0; i < 4; i++) g[i] = x[3 * i] + x[3 * i + 1] + x[3 * i + 2];
  breach_output *out = NULL;
  snprintf(dir, sizeof dir, "%s/tet", tmp);
  T_OK(ctx, breach_output_create(ctx, dir, mesh, fields, NULL, false, &out));
  T_OK(ctx, breach_output_commit(out));
  T_OK(ctx, breach_output_write(out, 0.0));
  breach_output_destroy(&out);
  T_ERR(ctx, breach_results_open(ctx, dir, &r), BREACH_ERR_INPUT, "3D mesh");
  T_CHECK(r == NULL);
  /* the slice z = 0.25 of the tetrahedron: one triangle, on which the
   * linear g = x + y + z is interpolated exactly */
  T_OK(ctx, breach_results_open_slice(ctx, dir, 2, 0.25, &r));
  if (r) {
    const struct breach_mesh *sm = breach_results_mesh(r);
    T_CHECK(sm->n_elems == 1 && sm->n_nodes == 3);
    struct breach_result_field sf;
    T_OK(ctx, breach_results_field(r, 0, "g", &sf));
    for (breach_idx i = 0; sf.values && i < sm->n_nodes; i++)
      T_CLOSE(sf.values[i], sm->x[2 * i] + sm->x[2 * i + 1] + 0.25, 1e-12);
    free(sf.values);
    T_CHECK(breach_results_axis(r, 0) == 'x' && breach_results_axis(r, 1) == 'y');
    struct breach_field_plot opt = {.field = "g", .component = -1};
    cairo_surface_t *s = NULL;
    T_OK(ctx, breach_field_plot_render(r, 0, &opt, &s, NULL));
    if (s) cairo_surface_destroy(s);
    breach_results_destroy(&r);
  }
  T_ERR(ctx, breach_results_open_slice(ctx, dir, 2, 2.0, &r), BREACH_ERR_INPUT,
        "spans z from 0 m to 1 m");
  breach_fields_destroy(&fields);
  breach_mesh_destroy(&mesh);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  const char *tmp = t_tmpdir();
  char dir[8192];
  snprintf(dir, sizeof dir, "%s/run", tmp);
  write_run(ctx, dir);
  breach_results *r = NULL;
  T_OK(ctx, breach_results_open(ctx, dir, &r));
  if (r) {
    test_field(ctx, r);
    breach_results_destroy(&r);
  }
  test_chart(ctx, dir);
  test_report(ctx, dir);
  test_scene_reference(ctx, tmp, dir);
  test_bad_runs(ctx, tmp);
  double rgb[3];
  breach_cmap_eval(BREACH_CMAP_VIRIDIS, 0.0, rgb);
  T_CLOSE(rgb[0], 68 / 255.0, 1e-12); /* viridis starts dark purple */
  breach_cmap_eval(BREACH_CMAP_VIRIDIS, 1.0, rgb);
  T_CLOSE(rgb[1], 231 / 255.0, 1e-12); /* and ends yellow */
  enum breach_cmap map;
  T_ERR(ctx, breach_cmap_parse(ctx, "viridus", &map), BREACH_ERR_INPUT,
        "did you mean 'viridis'");
  breach_ctx_destroy(&ctx);
  return t_done("plot");
}

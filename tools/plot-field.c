/* Images of a field on a 2D mesh: triangles shaded by linear interpolation
 * of the nodal values (cairo mesh patterns, one patch per sub-triangle),
 * a colour bar, axes in metres, and optional overlays: a contour (the free
 * surface), arrows of a vector field, particles, element edges. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"

/* [px] default width of the drawing area: fits a report column. */
#define AREA_W_DEFAULT 800
/* [px] a drawing lower than AREA_H_MIN at the default width is widened, up
 * to AREA_W_WIDE. */
#define AREA_H_MIN 160.0
#define AREA_W_WIDE 1600.0
/* [px] tallest drawing area: a tall domain shrinks to this height. */
#define AREA_H_MAX 700.0
/* [px] margins: room for the y labels, the title, the x labels. */
#define MARGIN_LEFT 78.0
#define MARGIN_TOP 52.0
#define MARGIN_BOTTOM 58.0
/* [px] colour bar: gap to the drawing, width, room for its labels, and the
 * least height (a thin flume still gets a readable bar). */
#define BAR_GAP 28.0
#define BAR_W 22.0
#define BAR_LABELS 92.0
#define BAR_MIN_H 180.0
/* [px] room below the colour bar for the arrow key. */
#define BAR_BOTTOM 44.0
/* Most ticks on an axis or the colour bar. */
#define TICKS_MAX 8
/* [px] font sizes: title, tick labels. */
#define FONT_TITLE 17.0
#define FONT_LABEL 13.0
/* Sub-triangles per unit of the colour map spanned by one element: RGB is
 * interpolated linearly inside a patch, so a patch should span less than
 * one of the map's control intervals (eight for viridis). */
#define SUBDIV_PER_MAP 24.0
/* [px] smallest sub-triangle edge worth drawing. */
#define SUBDIV_MIN_PX 3.0
/* Most subdivisions of an element edge (a patch count bound). */
#define SUBDIV_MAX 16
/* Colour bar gradient stops: finer than the control points. */
#define BAR_STOPS 64
/* [px] spacing of the arrow grid, and the longest arrow as a fraction of
 * it (arrows of neighbouring grid points never overlap). */
#define ARROW_SPACING 30.0
#define ARROW_FILL 0.9
/* Arrows shorter than this fraction of the longest are left out: a dot
 * says nothing about a direction. */
#define ARROW_MIN_FRACTION 0.03
/* [px] contour line and halo widths, particle dot radius. */
#define CONTOUR_W 2.0
#define CONTOUR_HALO_W 4.5
#define PARTICLE_R 2.2
/* A range narrower than this fraction of its magnitude (or of 1) is
 * treated as constant and widened so that the colour bar has ticks. */
#define RANGE_FLAT 1e-12
#define RANGE_WIDEN 0.05

/* Components that make up a vector's magnitude: 2D vectors are stored
 * padded to 3 with z = 0. */
static int vector_comps(const struct breach_result_field *f, int dim)
{
  return f->ncomp == 3 && dim == 2 ? 2 : f->ncomp;
}

static double quantity(const struct breach_result_field *f, size_t i,
                       int component, int dim)
{
  const double *v = f->values + i * (size_t)f->ncomp;
  if (f->ncomp == 1) return v[0];
  if (component >= 0) return v[component];
  double s = 0;
  for (int c = 0; c < vector_comps(f, dim); c++) s += v[c] * v[c];
  return sqrt(s);
}

static int check_component(breach_ctx *ctx, const char *name,
                           const struct breach_result_field *f, int component)
{
  BREACH_CHECK(component < 0 || f->ncomp > 1, ctx, BREACH_ERR_INPUT,
               "--component: field '%s' is a scalar", name);
  BREACH_CHECK(component < f->ncomp, ctx, BREACH_ERR_INPUT,
               "--component %d: field '%s' has %d components", component,
               name, f->ncomp);
  return BREACH_OK;
}

static void value_range(const struct breach_result_field *f, int component,
                        int dim, double *lo, double *hi)
{
  for (size_t i = 0; i < f->n; i++) {
    double v = quantity(f, i, component, dim);
    if (!isfinite(v)) continue;
    *lo = fmin(*lo, v);
    *hi = fmax(*hi, v);
  }
}

int breach_field_plot_range(breach_results *r, const size_t *steps, size_t n,
                            const struct breach_field_plot *opt, double *vmin,
                            double *vmax)
{
  *vmin = INFINITY;
  *vmax = -INFINITY;
  for (size_t k = 0; k < n; k++) {
    struct breach_result_field f;
    BREACH_CALL(breach_results_field(r, steps[k], opt->field, &f));
    value_range(&f, opt->component, breach_results_dim(r), vmin, vmax);
    free(f.values);
  }
  return BREACH_OK;
}

/* Pixel of a point: the drawing area keeps the mesh's aspect ratio. */
static void to_px(const struct breach_field_frame *fr, const double *x,
                  double *px, double *py)
{
  *px = fr->left + (x[0] - fr->x0) * fr->scale;
  *py = fr->top + (fr->y1 - x[1]) * fr->scale;
}

static void layout(const struct breach_mesh *m, int width,
                   struct breach_field_frame *fr, int *img_w, int *img_h)
{
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (breach_idx i = 0; i < m->n_nodes; i++)
    for (int d = 0; d < 2; d++) {
      lo[d] = fmin(lo[d], m->x[2 * i + d]);
      hi[d] = fmax(hi[d], m->x[2 * i + d]);
    }
  double dx = hi[0] - lo[0], dy = hi[1] - lo[1];
  if (!(dx > 0)) dx = dy > 0 ? dy : 1;
  if (!(dy > 0)) dy = dx;
  double w = width > 0 ? width : AREA_W_DEFAULT;
  /* a long flume gets a wider default drawing rather than a sliver */
  if (width <= 0 && dy * w / dx < AREA_H_MIN) w = fmin(AREA_W_WIDE, AREA_H_MIN * dx / dy);
  fr->scale = w / dx;
  if (dy * fr->scale > AREA_H_MAX) fr->scale = AREA_H_MAX / dy;
  fr->x0 = lo[0];
  fr->y1 = lo[1] + dy;
  fr->area_w = dx * fr->scale;
  fr->area_h = dy * fr->scale;
  fr->left = MARGIN_LEFT;
  fr->top = MARGIN_TOP;
  fr->bar_w = BAR_W;
  fr->bar_h = fmax(fr->area_h, BAR_MIN_H);
  fr->bar_x = fr->left + fr->area_w + BAR_GAP;
  fr->bar_y = fr->top;
  *img_w = (int)ceil(fr->bar_x + BAR_W + BAR_LABELS);
  *img_h = (int)ceil(fr->top + fmax(fr->area_h + MARGIN_BOTTOM, fr->bar_h + BAR_BOTTOM));
}

static void corner(cairo_pattern_t *p, int k, const struct breach_field_frame *fr,
                   double s)
{
  double rgb[3];
  breach_cmap_eval(fr->cmap, s, rgb);
  cairo_mesh_pattern_set_corner_color_rgb(p, (unsigned)k, rgb[0], rgb[1], rgb[2]);
}

/* One triangle (pixel corners q, map positions s) as n x n sub-triangles
 * on its barycentric grid, so that the colour follows the map and not a
 * straight line through RGB. */
static void shade_triangle(cairo_pattern_t *p, const struct breach_field_frame *fr,
                           double q[3][2], const double s[3])
{
  double span = fmax(s[0], fmax(s[1], s[2])) - fmin(s[0], fmin(s[1], s[2]));
  int n = isfinite(span) ? (int)ceil(span * SUBDIV_PER_MAP) : 1;
  /* sub-triangles smaller than a few pixels show nothing more */
  double edge = 0;
  for (int k = 0; k < 3; k++)
    edge = fmax(edge, hypot(q[(k + 1) % 3][0] - q[k][0], q[(k + 1) % 3][1] - q[k][1]));
  int by_size = (int)ceil(edge / SUBDIV_MIN_PX);
  if (n > by_size) n = by_size;
  if (n < 1) n = 1;
  if (n > SUBDIV_MAX) n = SUBDIV_MAX;
  for (int i = 0; i < n; i++)
    for (int j = 0; i + j < n; j++)
      for (int up = 0; up < (i + j < n - 1 ? 2 : 1); up++) {
        /* upward (i,j),(i+1,j),(i,j+1); downward (i+1,j),(i+1,j+1),(i,j+1) */
        int a[3][2] = {{i, j}, {i + 1, j}, {i, j + 1}};
        if (up) {
          a[0][0] = i + 1;
          a[1][0] = i + 1;
          a[1][1] = j + 1;
        }
        cairo_mesh_pattern_begin_patch(p);
        for (int k = 0; k < 3; k++) {
          double u = (double)a[k][0] / n, v = (double)a[k][1] / n, w = 1 - u - v;
          double px = w * q[0][0] + u * q[1][0] + v * q[2][0];
          double py = w * q[0][1] + u * q[1][1] + v * q[2][1];
          if (k == 0) cairo_mesh_pattern_move_to(p, px, py);
          else cairo_mesh_pattern_line_to(p, px, py);
        }
        for (int k = 0; k < 3; k++) {
          double u = (double)a[k][0] / n, v = (double)a[k][1] / n;
          corner(p, k, fr, (1 - u - v) * s[0] + u * s[1] + v * s[2]);
        }
        cairo_mesh_pattern_end_patch(p);
      }
}

static double map_pos(const struct breach_field_frame *fr, double v)
{
  return (v - fr->vmin) / (fr->vmax - fr->vmin);
}

static int draw_field(breach_ctx *ctx, cairo_t *cr, const struct breach_mesh *m,
                      const struct breach_result_field *f, int component,
                      int dim, const struct breach_field_frame *fr)
{
  cairo_pattern_t *p = cairo_pattern_create_mesh();
  for (breach_idx e = 0; e < m->n_elems; e++) {
    double q[3][2], s[3];
    for (int k = 0; k < 3; k++) {
      breach_idx node = m->elem[3 * e + k];
      to_px(fr, m->x + 2 * node, &q[k][0], &q[k][1]);
      size_t at = f->location == BREACH_LOC_NODE ? (size_t)node : (size_t)e;
      s[k] = map_pos(fr, quantity(f, at, component, dim));
    }
    shade_triangle(p, fr, q, s);
  }
  cairo_status_t st = cairo_pattern_status(p);
  if (st == CAIRO_STATUS_SUCCESS) {
    cairo_set_source(cr, p);
    cairo_paint(cr);
  }
  cairo_pattern_destroy(p);
  BREACH_CHECK(st == CAIRO_STATUS_SUCCESS, ctx, BREACH_ERR_NOMEM,
               "cannot shade %ld triangles: %s", (long)m->n_elems,
               cairo_status_to_string(st));
  return BREACH_OK;
}

static void draw_edges(cairo_t *cr, const struct breach_mesh *m,
                       const struct breach_field_frame *fr, bool all)
{
  cairo_new_path(cr);
  if (all) {
    for (breach_idx e = 0; e < m->n_elems; e++)
      for (int k = 0; k < 3; k++) {
        double px, py;
        to_px(fr, m->x + 2 * m->elem[3 * e + k], &px, &py);
        if (k == 0) cairo_move_to(cr, px, py);
        else cairo_line_to(cr, px, py);
      }
    cairo_set_source_rgba(cr, 0, 0, 0, 0.35);
    cairo_set_line_width(cr, 0.6);
    cairo_stroke(cr);
  }
  for (breach_idx b = 0; b < m->n_bfaces; b++) {
    double px, py;
    to_px(fr, m->x + 2 * m->bface[2 * b], &px, &py);
    cairo_move_to(cr, px, py);
    to_px(fr, m->x + 2 * m->bface[2 * b + 1], &px, &py);
    cairo_line_to(cr, px, py);
  }
  cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
}

/* Marching triangles: where the linear interpolant crosses `level`.  A node
 * exactly at the level counts as above, so each crossing is found once. */
static void contour_path(cairo_t *cr, const struct breach_mesh *m,
                         const struct breach_result_field *f, double level,
                         const struct breach_field_frame *fr)
{
  cairo_new_path(cr);
  for (breach_idx e = 0; e < m->n_elems; e++) {
    double pts[2][2];
    int n = 0;
    for (int k = 0; k < 3 && n < 2; k++) {
      breach_idx a = m->elem[3 * e + k], b = m->elem[3 * e + (k + 1) % 3];
      double fa = f->values[(size_t)a * (size_t)f->ncomp] - level;
      double fb = f->values[(size_t)b * (size_t)f->ncomp] - level;
      if (!isfinite(fa) || !isfinite(fb) || (fa >= 0) == (fb >= 0)) continue;
      double w = fa / (fa - fb);
      double x[2] = {(1 - w) * m->x[2 * a] + w * m->x[2 * b],
                     (1 - w) * m->x[2 * a + 1] + w * m->x[2 * b + 1]};
      to_px(fr, x, &pts[n][0], &pts[n][1]);
      n++;
    }
    if (n == 2) {
      cairo_move_to(cr, pts[0][0], pts[0][1]);
      cairo_line_to(cr, pts[1][0], pts[1][1]);
    }
  }
}

static void draw_contour(cairo_t *cr, const struct breach_mesh *m,
                         const struct breach_result_field *f, double level,
                         const struct breach_field_frame *fr)
{
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  contour_path(cr, m, f, level, fr);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_set_line_width(cr, CONTOUR_HALO_W);
  cairo_stroke(cr);
  contour_path(cr, m, f, level, fr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, CONTOUR_W);
  cairo_stroke(cr);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
}

static void arrow(cairo_t *cr, double x, double y, double ux, double uy)
{
  double len = hypot(ux, uy);
  /* [px] head size grows with the arrow but stays visible when short */
  double head = fmin(7.0, 0.35 * len + 2.0);
  double ex = x + ux, ey = y + uy, tx = ux / len, ty = uy / len;
  cairo_move_to(cr, x, y);
  cairo_line_to(cr, ex - tx * head * 0.8, ey - ty * head * 0.8);
  cairo_stroke(cr);
  cairo_move_to(cr, ex, ey);
  cairo_line_to(cr, ex - tx * head - ty * head * 0.45, ey - ty * head + tx * head * 0.45);
  cairo_line_to(cr, ex - tx * head + ty * head * 0.45, ey - ty * head - tx * head * 0.45);
  cairo_close_path(cr);
  cairo_fill(cr);
}

/* Arrows of a vector field sampled on a regular pixel grid; returns the
 * magnitude of the longest arrow (for the key). */
static double draw_arrows(cairo_t *cr, const struct breach_mesh *m,
                          const struct breach_result_field *f, const int comp[2],
                          const struct breach_field_frame *fr, double *len_px)
{
  int nx = (int)floor(fr->area_w / ARROW_SPACING), ny = (int)floor(fr->area_h / ARROW_SPACING);
  if (nx < 1) nx = 1;
  if (ny < 1) ny = 1;
  /* arrows show the components in the image's plane */
  double vmax = 0;
  for (size_t i = 0; i < f->n; i++) {
    const double *v = f->values + i * (size_t)f->ncomp;
    double mag = hypot(v[comp[0]], v[comp[1]]);
    if (isfinite(mag)) vmax = fmax(vmax, mag);
  }
  *len_px = ARROW_FILL * ARROW_SPACING;
  if (!(vmax > 0)) return 0;
  double k = *len_px / vmax;
  breach_idx hint = 0;
  cairo_set_source_rgb(cr, 0.05, 0.05, 0.05);
  cairo_set_line_width(cr, 1.3);
  for (int j = 0; j < ny; j++)
    for (int i = 0; i < nx; i++) {
      double px = fr->left + (i + 0.5) * fr->area_w / nx;
      double py = fr->top + (j + 0.5) * fr->area_h / ny;
      double x[2] = {fr->x0 + (px - fr->left) / fr->scale,
                     fr->y1 - (py - fr->top) / fr->scale};
      double bary[4];
      breach_idx e = breach_mesh_locate(m, x, hint, bary);
      if (e < 0) continue;
      hint = e;
      double u[2] = {0, 0};
      for (int c = 0; c < 2; c++) {
        size_t col = (size_t)comp[c];
        if (f->location == BREACH_LOC_ELEM) {
          u[c] = f->values[(size_t)e * (size_t)f->ncomp + col];
          continue;
        }
        for (int q = 0; q < 3; q++)
          u[c] += bary[q] * f->values[(size_t)m->elem[3 * e + q] * (size_t)f->ncomp + col];
      }
      double mag = hypot(u[0], u[1]);
      if (!isfinite(mag) || mag < ARROW_MIN_FRACTION * vmax) continue;
      arrow(cr, px - 0.5 * k * u[0], py + 0.5 * k * u[1], k * u[0], -k * u[1]);
    }
  return vmax;
}

static void draw_particles(cairo_t *cr, const double *xyz, size_t n,
                           const struct breach_field_frame *fr)
{
  cairo_new_path(cr);
  for (size_t i = 0; i < n; i++) {
    double px, py;
    to_px(fr, xyz + 3 * i, &px, &py);
    cairo_new_sub_path(cr);
    cairo_arc(cr, px, py, PARTICLE_R, 0, 2 * M_PI);
  }
  /* dark dots with a light rim: visible on both ends of every map */
  cairo_set_source_rgba(cr, 1, 1, 1, 0.8);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke_preserve(cr);
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_fill(cr);
}

static void draw_axes(cairo_t *cr, const struct breach_field_frame *fr,
                      const char axis[2])
{
  char name[2][16];
  for (int k = 0; k < 2; k++) snprintf(name[k], sizeof name[k], "%c [m]", axis[k]);
  double t[TICKS_MAX + 2];
  char label[32];
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.0);
  breach_plot_font(cr, FONT_LABEL, false);
  double x1 = fr->x0 + fr->area_w / fr->scale, y0 = fr->y1 - fr->area_h / fr->scale;
  size_t n = breach_plot_ticks(fr->x0, x1, TICKS_MAX, t);
  double step = n > 1 ? t[1] - t[0] : 1;
  double base = fr->top + fr->area_h;
  for (size_t i = 0; i < n; i++) {
    double px = fr->left + (t[i] - fr->x0) * fr->scale;
    cairo_move_to(cr, px, base + 3);
    cairo_line_to(cr, px, base + 9);
    cairo_stroke(cr);
    breach_plot_tick_label(t[i], step, label, sizeof label);
    breach_plot_text(cr, px, base + 12, 0.5, 0, label);
  }
  breach_plot_text(cr, fr->left + 0.5 * fr->area_w, base + 32, 0.5, 0, name[0]);
  n = breach_plot_ticks(y0, fr->y1, fr->area_h < 120 ? 3 : TICKS_MAX, t);
  step = n > 1 ? t[1] - t[0] : 1;
  for (size_t i = 0; i < n; i++) {
    double py = fr->top + (fr->y1 - t[i]) * fr->scale;
    cairo_move_to(cr, fr->left - 3, py);
    cairo_line_to(cr, fr->left - 9, py);
    cairo_stroke(cr);
    breach_plot_tick_label(t[i], step, label, sizeof label);
    breach_plot_text(cr, fr->left - 12, py, 1, 0.5, label);
  }
  cairo_save(cr);
  cairo_translate(cr, 16, fr->top + 0.5 * fr->area_h);
  cairo_rotate(cr, -M_PI / 2);
  breach_plot_text(cr, 0, 0, 0.5, 0.5, name[1]);
  cairo_restore(cr);
}

static void draw_bar(cairo_t *cr, const struct breach_field_frame *fr,
                     const char *label)
{
  cairo_pattern_t *g = cairo_pattern_create_linear(0, fr->bar_y + fr->bar_h, 0, fr->bar_y);
  for (int i = 0; i <= BAR_STOPS; i++) {
    double rgb[3], s = (double)i / BAR_STOPS;
    breach_cmap_eval(fr->cmap, s, rgb);
    cairo_pattern_add_color_stop_rgb(g, s, rgb[0], rgb[1], rgb[2]);
  }
  cairo_rectangle(cr, fr->bar_x, fr->bar_y, fr->bar_w, fr->bar_h);
  cairo_set_source(cr, g);
  cairo_fill_preserve(cr);
  cairo_pattern_destroy(g);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
  double t[TICKS_MAX + 2];
  char text[32];
  size_t n = breach_plot_ticks(fr->vmin, fr->vmax, TICKS_MAX, t);
  double step = n > 1 ? t[1] - t[0] : fr->vmax - fr->vmin;
  breach_plot_font(cr, FONT_LABEL, false);
  for (size_t i = 0; i < n; i++) {
    double py = fr->bar_y + fr->bar_h * (1 - map_pos(fr, t[i]));
    cairo_move_to(cr, fr->bar_x + fr->bar_w, py);
    cairo_line_to(cr, fr->bar_x + fr->bar_w + 5, py);
    cairo_stroke(cr);
    breach_plot_tick_label(t[i], step, text, sizeof text);
    breach_plot_text(cr, fr->bar_x + fr->bar_w + 8, py, 0, 0.5, text);
  }
  breach_plot_text(cr, fr->bar_x, fr->bar_y - 28, 0, 0, label);
}

static void arrow_key(cairo_t *cr, const struct breach_field_frame *fr,
                      double vmax, double len_px, const char *unit)
{
  /* a nice value near the longest arrow, drawn at its length */
  double t[TICKS_MAX + 2];
  size_t n = breach_plot_ticks(0, vmax, 3, t);
  double v = n > 1 ? t[n - 1] : vmax;
  if (!(v > 0)) return;
  double l = len_px * v / vmax, y = fr->bar_y + fr->bar_h + 24;
  cairo_set_source_rgb(cr, 0.05, 0.05, 0.05);
  cairo_set_line_width(cr, 1.3);
  arrow(cr, fr->bar_x, y, l, 0);
  char text[64], num[32];
  breach_plot_tick_label(v, n > 1 ? t[1] - t[0] : v, num, sizeof num);
  snprintf(text, sizeof text, "%s%s%s", num, unit[0] ? " " : "", unit);
  breach_plot_font(cr, FONT_LABEL, false);
  breach_plot_text(cr, fr->bar_x + l + 6, y, 0, 0.5, text);
}

static void set_range(const struct breach_field_plot *opt,
                      const struct breach_result_field *f, int dim,
                      struct breach_field_frame *fr)
{
  double lo = INFINITY, hi = -INFINITY;
  if (opt->range_set) {
    lo = opt->vmin;
    hi = opt->vmax;
  } else {
    value_range(f, opt->component, dim, &lo, &hi);
    if (!isfinite(lo)) lo = hi = 0;
  }
  bool signed_field = lo < 0 && hi > 0;
  fr->cmap = opt->cmap != BREACH_CMAP_AUTO ? opt->cmap
             : signed_field                ? BREACH_CMAP_COOLWARM
                                           : BREACH_CMAP_VIRIDIS;
  if (fr->cmap == BREACH_CMAP_COOLWARM && signed_field && !opt->range_set) {
    hi = fmax(-lo, hi);
    lo = -hi;
  }
  double mag = fmax(fabs(lo), fabs(hi));
  if (!(hi - lo > RANGE_FLAT * fmax(mag, 1.0))) {
    double w = RANGE_WIDEN * fmax(mag, 1.0);
    lo -= w;
    hi += w;
  }
  fr->vmin = lo;
  fr->vmax = hi;
}

static int render_impl(breach_ctx *ctx, breach_results *r, size_t step,
                       const struct breach_field_plot *opt, cairo_t *cr,
                       const struct breach_result_field *f,
                       struct breach_field_frame *fr)
{
  const struct breach_mesh *m = breach_results_mesh(r);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  BREACH_CALL(draw_field(ctx, cr, m, f, opt->component, breach_results_dim(r), fr));
  draw_edges(cr, m, fr, opt->edges);
  if (opt->contour) {
    struct breach_result_field c;
    BREACH_CALL(breach_results_field(r, step, opt->contour, &c));
    int rc = c.location == BREACH_LOC_NODE && c.ncomp == 1
                 ? BREACH_OK
                 : BREACH_ERROR(ctx, BREACH_ERR_INPUT, "--contour: '%s' is not "
                                "a scalar node field", opt->contour);
    if (!rc) draw_contour(cr, m, &c, opt->contour_value, fr);
    free(c.values);
    BREACH_CALL(rc);
  }
  double arrow_max = 0, arrow_len = 0;
  char arrow_unit[64] = "";
  if (opt->arrows) {
    struct breach_result_field a;
    BREACH_CALL(breach_results_field(r, step, opt->arrows, &a));
    int rc = a.ncomp >= 2 ? BREACH_OK
                          : BREACH_ERROR(ctx, BREACH_ERR_INPUT, "--arrows: '%s' "
                                         "is not a vector field", opt->arrows);
    const int comp[2] = {breach_results_axis_component(r, 0),
                         breach_results_axis_component(r, 1)};
    if (!rc && comp[1] >= a.ncomp)
      rc = BREACH_ERROR(ctx, BREACH_ERR_INPUT, "--arrows: '%s' has no %c "
                        "component", opt->arrows, breach_results_axis(r, 1));
    if (!rc) arrow_max = draw_arrows(cr, m, &a, comp, fr, &arrow_len);
    snprintf(arrow_unit, sizeof arrow_unit, "%s", a.unit);
    free(a.values);
    BREACH_CALL(rc);
  }
  if (opt->particles) {
    double *xyz = NULL;
    size_t n = 0;
    BREACH_CALL(breach_results_particles(r, step, &xyz, &n));
    draw_particles(cr, xyz, n, fr);
    free(xyz);
  }
  const char axis[2] = {breach_results_axis(r, 0), breach_results_axis(r, 1)};
  draw_axes(cr, fr, axis);
  char label[160], what[96] = "";
  if (f->ncomp > 1 && opt->component < 0) snprintf(what, sizeof what, " magnitude");
  else if (f->ncomp > 1)
    snprintf(what, sizeof what, " %s",
             opt->component < 3 && f->ncomp <= 3 ? (const char *[]){"x", "y", "z"}[opt->component]
                                                 : "component");
  /* the title names the field; the bar carries its unit (none for "1") */
  bool unit = f->unit[0] && strcmp(f->unit, "1") != 0;
  snprintf(label, sizeof label, "%s%s%s", unit ? "[" : "", unit ? f->unit : "",
           unit ? "]" : "");
  draw_bar(cr, fr, label);
  if (arrow_max > 0) arrow_key(cr, fr, arrow_max, arrow_len, arrow_unit);
  char title[256];
  snprintf(title, sizeof title, "%s%s%s at t = %g s", opt->field, what,
           breach_results_slice_text(r), breach_results_time(r, step));
  breach_plot_font(cr, FONT_TITLE, true);
  cairo_set_source_rgb(cr, 0, 0, 0);
  breach_plot_text(cr, fr->left + 0.5 * fr->area_w, 14, 0.5, 0, title);
  return BREACH_OK;
}

int breach_field_plot_render(breach_results *r, size_t step,
                             const struct breach_field_plot *opt,
                             cairo_surface_t **image,
                             struct breach_field_frame *frame)
{
  *image = NULL;
  const struct breach_mesh *m = breach_results_mesh(r);
  breach_ctx *ctx = breach_results_ctx(r);
  struct breach_result_field f;
  BREACH_CALL(breach_results_field(r, step, opt->field, &f));
  int rc = check_component(ctx, opt->field, &f, opt->component);
  struct breach_field_frame fr;
  int w = 0, h = 0;
  memset(&fr, 0, sizeof fr);
  layout(m, opt->width, &fr, &w, &h);
  set_range(opt, &f, breach_results_dim(r), &fr);
  cairo_surface_t *s = rc ? NULL : cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
  if (!rc && cairo_surface_status(s) != CAIRO_STATUS_SUCCESS)
    rc = BREACH_ERROR(ctx, BREACH_ERR_NOMEM, "cannot create a %d x %d image", w, h);
  if (!rc) {
    cairo_t *cr = cairo_create(s);
    rc = render_impl(ctx, r, step, opt, cr, &f, &fr);
    cairo_destroy(cr);
  }
  free(f.values);
  if (rc) {
    if (s) cairo_surface_destroy(s);
    return rc;
  }
  cairo_surface_flush(s);
  *image = s;
  if (frame) *frame = fr;
  return BREACH_OK;
}

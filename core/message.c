/* Helpers for error messages: the nearest name to a misspelt one, and a
 * point written as "(x, y)" or "(x, y, z)". */
#include <breach/plugin.h>

#include <ctype.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* Longest word breach_suggest compares [bytes]: keys are short, and the
 * quadratic edit distance must stay cheap on hostile keys. */
#define SUGGEST_MAX_LEN 64

/* Optimal string alignment distance (Levenshtein plus adjacent
 * transpositions), case-insensitive; both lengths <= SUGGEST_MAX_LEN. */
static size_t edit_distance(const char *a, size_t la, const char *b, size_t lb)
{
  size_t rows[3][SUGGEST_MAX_LEN + 1];
  size_t *prev2 = rows[0], *prev = rows[1], *cur = rows[2];
  for (size_t j = 0; j <= lb; j++) prev[j] = j;
  for (size_t i = 1; i <= la; i++) {
    cur[0] = i;
    for (size_t j = 1; j <= lb; j++) {
      char ca = (char)tolower((unsigned char)a[i - 1]);
      char cb = (char)tolower((unsigned char)b[j - 1]);
      size_t cost = ca != cb;
      size_t best = prev[j - 1] + cost;
      if (prev[j] + 1 < best) best = prev[j] + 1;
      if (cur[j - 1] + 1 < best) best = cur[j - 1] + 1;
      if (i > 1 && j > 1 && ca == tolower((unsigned char)b[j - 2]) &&
          tolower((unsigned char)a[i - 2]) == cb && prev2[j - 2] + 1 < best)
        best = prev2[j - 2] + 1;
      cur[j] = best;
    }
    size_t *t = prev2;
    prev2 = prev;
    prev = cur;
    cur = t;
  }
  return prev[lb];
}

const char *breach_suggest(const char *word, const char *const *candidates,
                           size_t n)
{
  size_t lw = word ? strlen(word) : 0;
  if (lw == 0 || lw > SUGGEST_MAX_LEN) return NULL;
  const char *best = NULL;
  size_t best_d = SIZE_MAX;
  for (size_t i = 0; i < n; i++) {
    if (!candidates[i]) continue;
    size_t lc = strlen(candidates[i]);
    if (lc == 0 || lc > SUGGEST_MAX_LEN) continue;
    size_t d = edit_distance(word, lw, candidates[i], lc);
    /* a plausible typo changes about one character in four, and never
     * the whole word */
    size_t longer = lw > lc ? lw : lc, shorter = lw < lc ? lw : lc;
    size_t limit = 1 + longer / 4;
    if (d <= limit && d < shorter && d < best_d) {
      best = candidates[i];
      best_d = d;
    }
  }
  return best;
}

const char *breach_format_point(char *buf, size_t size, const double *x,
                                int dim)
{
  if (!buf || size == 0) return buf;
  size_t len = 0;
  int w = snprintf(buf, size, "(");
  for (int d = 0; d < dim && w >= 0; d++) {
    len += (size_t)w;
    if (len >= size) return buf; /* truncated, still terminated */
    w = snprintf(buf + len, size - len, "%s%g", d ? ", " : "", x[d]);
  }
  if (w >= 0 && (len += (size_t)w) < size) snprintf(buf + len, size - len, ")");
  return buf;
}

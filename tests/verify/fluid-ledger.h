/* The volume ledger of a fluid-levelset instance, read back from its
 * series (t, inflow, outflow, stored) in the run's output directory. */
#ifndef BREACH_FLUID_LEDGER_H
#define BREACH_FLUID_LEDGER_H

#include "fluid-test.h"

#include <stdio.h>

/* Rows of a ledger series kept (a CI-sized run has a few thousand steps). */
#define FLUID_LEDGER_ROWS 200000

/* Rates [m^d/s] in, out and of the stored volume over the last `window`
 * seconds of the series of instance `name`; total[3] (if not NULL) gets
 * the volumes [m^d] in, out and stored from the first row (the start) to
 * the last.  1 if read, 0 if not. */
static inline int fluid_ledger(const char *dir, const char *name,
                               double window, double *in, double *out,
                               double *stored, double *total)
{
  char file[4300], line[512];
  snprintf(file, sizeof file, "%s/series-%s-volume.csv", dir, name);
  FILE *fp = fopen(file, "r");
  if (!fp) return 0;
  static double rows[FLUID_LEDGER_ROWS][4];
  int n = 0;
  while (fgets(line, sizeof line, fp) && n < FLUID_LEDGER_ROWS)
    if (sscanf(line, "%lf,%lf,%lf,%lf", &rows[n][0], &rows[n][1], &rows[n][2],
               &rows[n][3]) == 4)
      n++;
  fclose(fp);
  if (n < 2) return 0;
  int a = n - 1;
  while (a > 0 && rows[a][0] > rows[n - 1][0] - window) a--;
  const double dt = rows[n - 1][0] - rows[a][0];
  *in = (rows[n - 1][1] - rows[a][1]) / dt;
  *out = (rows[n - 1][2] - rows[a][2]) / dt;
  *stored = (rows[n - 1][3] - rows[a][3]) / dt;
  if (total) {
    for (int k = 0; k < 3; k++) total[k] = rows[n - 1][k + 1] - rows[0][k + 1];
  }
  return 1;
}

#endif

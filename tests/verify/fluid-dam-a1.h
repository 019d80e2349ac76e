/* Dam A1's two downstream set-ups.  examples/dam-a1 meshes the air over
 * the dam's slope and 1 m of flume past the toe (a wall-law floor to a free
 * outfall); the earlier set-up makes the slope a seepage face (p = 0, no
 * water entering) and meshes no flume.  a1_seepage_face turns the example's
 * text into the second. */
#ifndef BREACH_FLUID_DAM_A1_H
#define BREACH_FLUID_DAM_A1_H

#include "fluid-test.h"

/* 1 when every replacement was made. */
static inline int a1_seepage_face(char *text, size_t size)
{
  static const char *const edits[][2] = {
    {"      - region: downstream\n"
     "        points: [[1.5, 1.0], [1.8, 1.0], [3.3, 0], [4.3, 0], [4.3, 0.2], "
     "[3.5, 0.2], [1.8, 1.4], [1.5, 1.4]]\n", ""},
    {"      - {name: flume, from: [3.3, 0], to: [4.3, 0]}\n"
     "      - {name: outfall, from: [4.3, 0], to: [4.3, 0.2]}\n"
     "      - {name: top, from: [1.5, 1.4], to: [1.8, 1.4]}\n"
     "      - {name: top, from: [1.8, 1.4], to: [3.5, 0.2]}\n"
     "      - {name: top, from: [3.5, 0.2], to: [4.3, 0.2]}\n",
     "      - {name: top, from: [1.5, 1.4], to: [1.5, 1.0]}\n"
     "      - {name: crest, from: [1.5, 1.0], to: [1.8, 1.0]}\n"
     "      - {name: downstream, from: [1.8, 1.0], to: [3.3, 0]}\n"},
    {"        - {name: flume, type: wall_law}\n"
     "        # a free outfall at the flume's end: p = 0 with no tailwater\n"
     "        - {name: outfall, type: pressure, level: 0 m}\n",
     "        - {name: crest, type: pressure, value: 0 Pa}\n"
     "        - {name: downstream, type: pressure, level: 0 m}\n"},
    /* still water at 0.6 m over the reservoir and the whole dam */
    {"initial: {boxes: [{min: [-2, -1], max: [2.4, 0.6]}]}",
     "initial: {level: 0.6 m}"},
    {"line: {from: [-1, 0], to: [4.3, 0], n: 107}",
     "line: {from: [-1, 0], to: [3.3, 0], n: 87}"},
  };
  int ok = 1;
  for (size_t k = 0; k < sizeof edits / sizeof *edits; k++)
    ok &= fluid_text_replace(text, size, edits[k][0], edits[k][1]);
  return ok;
}

#endif

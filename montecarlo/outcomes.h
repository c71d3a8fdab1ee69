/* outcomes.h: the per-trial outcomes, defined once.
 *
 * DR_TIP_STATES is the one reading of the tipped_over result column (src/result.h), used by
 * summary, report, sweep, compare, sensitivity and export: X(id, stored value, label, doc).
 * A trial that did not come to rest (or blew up: NaN) has no verdict: undetermined, never
 * tipped. Rates are taken over the determined trials (upright + tipped), with their number.
 *
 * DR_STUDY_OUTCOMES lists the outcomes the design-study tools (sensitivity, compare) look at
 * by /trials column: X(column, binary). Binary outcomes are 0/1 (rates; dr_binary_of gives
 * -1 for a value that is neither, e.g. tipped_over of an unrested trial); the others are
 * distributions. An array column (loads_arm_root_moment_max) counts as its largest element
 * (the worst arm). A file without a column simply lacks that outcome. */
#ifndef DR_OUTCOMES_H
#define DR_OUTCOMES_H
#include <math.h>
#include <string.h>

#define DR_TIP_STATES(X)                                                                                  \
  X(UPRIGHT, 0, "upright", "came to rest and did not tip over (tipped_over 0)")                          \
  X(TIPPED, 1, "tipped", "upright at first contact, beyond metrics.upright_tilt at rest (tipped_over 1)") \
  X(UNDETERMINED, -1, "undetermined", "did not come to rest before the run ended: no verdict (tipped_over -1)")

#define DR_TIP_ENUM(id, v, label, doc) DR_TIP_##id,
typedef enum dr_tip_state { DR_TIP_STATES(DR_TIP_ENUM) DR_TIP_NSTATES } dr_tip_state;
#undef DR_TIP_ENUM

/* the state of a stored tipped_over value (any other value, NaN included: undetermined) */
static inline dr_tip_state dr_tip_state_of(double tipped_over) {
#define DR_TIP_MATCH(id, v, label, doc) \
  if (tipped_over == (v)) return DR_TIP_##id;
  DR_TIP_STATES(DR_TIP_MATCH)
#undef DR_TIP_MATCH
  return DR_TIP_UNDETERMINED;
}

static inline const char *dr_tip_state_label(dr_tip_state s) {
#define DR_TIP_LABEL(id, v, label, doc) label,
  static const char *const names[] = {DR_TIP_STATES(DR_TIP_LABEL)};
#undef DR_TIP_LABEL
  return (unsigned)s < DR_TIP_NSTATES ? names[s] : "undetermined";
}

/* a binary outcome's value: 1, 0, or -1 when undetermined (tipped_over uses DR_TIP_STATES;
 * the others are 1 for any nonzero finite value) */
static inline int dr_binary_of(const char *column, double v) {
  if (column && column[0] == 't' && !strcmp(column, "tipped_over")) {
    dr_tip_state s = dr_tip_state_of(v);
    return s == DR_TIP_TIPPED ? 1 : s == DR_TIP_UPRIGHT ? 0 : -1;
  }
  if (!isfinite(v)) return -1;
  return v != 0;
}

/* counts of the tip states over a set of trials */
typedef struct dr_tip_count {
  long n[DR_TIP_NSTATES];  /* trials per state */
} dr_tip_count;

static inline void dr_tip_add(dr_tip_count *c, double tipped_over) { c->n[dr_tip_state_of(tipped_over)]++; }
static inline long dr_tip_determined(const dr_tip_count *c) { return c->n[DR_TIP_UPRIGHT] + c->n[DR_TIP_TIPPED]; }

#define DR_STUDY_OUTCOMES(X)            \
  X("retained", 1)                      \
  X("tipped_over", 1)                   \
  X("rested", 1)                        \
  X("tilt_at_impact", 0)                \
  X("max_tilt", 0)                      \
  X("max_roll", 0)                      \
  X("max_pitch", 0)                     \
  X("loads_arm_peak_force", 0)          \
  X("loads_gear_peak_force", 0)         \
  X("loads_prop_peak_force", 0)         \
  X("loads_stage_peak_force", 0)        \
  X("loads_peak_total_force", 0)        \
  X("loads_arm_root_moment_max", 0)

#endif

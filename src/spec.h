/* spec.h: internal name of the public droprig/spec.h (the configuration key table, dr_spec). */
#ifndef DR_SPEC_H
#define DR_SPEC_H
#include <droprig/spec.h>
#endif

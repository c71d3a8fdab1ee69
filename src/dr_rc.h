/* dr_rc.h: internal name of the public droprig/errors.h (dr_rc, DR_STATUS_*). */
#ifndef DR_RC_H
#define DR_RC_H
#include <droprig/errors.h>
#endif

/* droprig.h: internal name of the public umbrella header droprig/droprig.h. */
#ifndef DROPRIG_H
#define DROPRIG_H
#include <droprig/droprig.h>
#endif

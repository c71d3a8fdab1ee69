/* droprig.h: umbrella header of the droprig core library. */
#ifndef DROPRIG_H
#define DROPRIG_H
const char *dr_version(void);
#endif

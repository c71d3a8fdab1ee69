/* version.c: the library version string, set by CMake */
#include "droprig.h"
const char *dr_version(void) { return DR_VERSION_STRING; }

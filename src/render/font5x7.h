/* font5x7.h: the built-in bitmap font (private to overlay.c). */
#ifndef DR_FONT5X7_H
#define DR_FONT5X7_H
#define DR_FONT_FIRST 32
#define DR_FONT_LAST 126
/* 5 columns per glyph, bit 0 = top row, ASCII DR_FONT_FIRST .. DR_FONT_LAST */
extern const unsigned char dr_font5x7[DR_FONT_LAST - DR_FONT_FIRST + 1][5];
#endif

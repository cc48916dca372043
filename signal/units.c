/*
 * This file contains the table of units a measured channel may carry
 * (SPEC 9) and their conversion to SI.
 */
#include <string.h>
#include "units.h"
#include "text.h"

const struct unit units_table[] = {
	{"g", "m/s^2", UNITS_G, "acceleration"},
	{"G", "m/s^2", UNITS_G, "acceleration"},       /* NHTSA's spellings */
	{"G'S", "m/s^2", UNITS_G, "acceleration"},
	{"G's", "m/s^2", UNITS_G, "acceleration"},
	{"g's", "m/s^2", UNITS_G, "acceleration"},
	{"m/s**2", "m/s^2", 1, "acceleration"},
	{"m/s^2", "m/s^2", 1, "acceleration"},
	{"m/s2", "m/s^2", 1, "acceleration"},
	{"m/s\xc2\xb2", "m/s^2", 1, "acceleration"},  /* m/s² */
	{"m/(s*s)", "m/s^2", 1, "acceleration"},       /* a BASt channel header */
	{"m/(s^2)", "m/s^2", 1, "acceleration"},
	{"m/s/s", "m/s^2", 1, "acceleration"},
	{"m", "m", 1, "length"},
	{"mm", "m", 1e-3, "length"},
	{"MM", "m", 1e-3, "length"},
	{"km/h", "m/s", 1 / 3.6, "velocity"},
	{"m/s", "m/s", 1, "velocity"},
	{"N", "N", 1, "force"},
	{"kN", "N", 1e3, "force"},
	{"KN", "N", 1e3, "force"},
	{"N*m", "N*m", 1, "moment"},
	{"Nm", "N*m", 1, "moment"},
	{"N.m", "N*m", 1, "moment"},
	{"N-m", "N*m", 1, "moment"},
	{"N m", "N*m", 1, "moment"},
	{NULL, NULL, 0, NULL},
};

const struct unit *units_lookup(const char *name)
{
	size_t len = strlen(name);

	text_trim(&name, &len);
	for (const struct unit *u = units_table; u->name; u++)
		if (strlen(u->name) == len && !memcmp(u->name, name, len))
			return u;
	return NULL;
}

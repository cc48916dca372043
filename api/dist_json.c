/*
 * This file contains one input distribution of SPEC 14 as JSON,
 * {"normal": [mean, sd]} and the like, parsed and checked into a struct
 * uq_dist (optim/uq.h) for the robustness problems, the surrogate
 * studies' and the direct optimisations' "uncertainty" (declared in
 * surrogate.h).  A leaf: it calls nothing else of api/.
 */
#include <jansson.h>
#include "surrogate.h"

/* One distribution: {"normal": [a, b]} and the like (surrogate.h). */
int robustness_parse_dist(json_t *v, const char *f, struct uq_dist *d, struct err *e)
{
	const char *key;
	json_t *arg;
	int k;

	if (!json_is_object(v) || json_object_size(v) != 1)
		return err_field(e, ERR_BAD_INPUT, f, "'%s' must be one of "
				 "{\"normal\": [mean, sd]}, {\"uniform\": [lo, hi]}, "
				 "{\"lognormal\": [mean, sd]}, {\"normal_rel\": r}", f);
	json_object_foreach(v, key, arg) {
		if ((k = uq_dist_find(key)) < 0)
			return err_field(e, ERR_BAD_INPUT, f, "'%s.%.40s' is not a "
					 "distribution (normal, uniform, lognormal, "
					 "normal_rel)", f, key);
		d->kind = k;
		if (k == UQ_NORMAL_REL) {
			if (!json_is_number(arg))
				return err_field(e, ERR_BAD_INPUT, f, "'%s.normal_rel' "
						 "must be a number (the relative "
						 "standard deviation)", f);
			d->a = 0;
			d->b = json_number_value(arg);
		} else {
			if (!json_is_array(arg) || json_array_size(arg) != 2 ||
			    !json_is_number(json_array_get(arg, 0)) ||
			    !json_is_number(json_array_get(arg, 1)))
				return err_field(e, ERR_BAD_INPUT, f, "'%s.%s' must be "
						 "an array of two numbers", f, key);
			d->a = json_number_value(json_array_get(arg, 0));
			d->b = json_number_value(json_array_get(arg, 1));
		}
	}
	return uq_dist_check(d, f, e);
}

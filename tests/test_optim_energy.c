/*
 * The docs' "most energy absorbed" problem (docs/optim.md: eidv, lambda1,
 * lambda2 in [0.1, 0.3], mu1 in [0.1, 2], mu2 in [0.1, 5], HIC15 <= 350,
 * deformation <= 0.55 m, maximise addon_energy_ratio) at 50 km/h, and the
 * "local_method" field.
 *  - Best-known from dense grids (bench/optim_quality.sh): a 5 x 5 x 11 x 99
 *    grid over the box, then 5 x 5 x 6 x 51 around its best: muE 93.3693 %
 *    at lambda1 = lambda2 = 0.1, mu1 = 2, mu2 = 2.964 -- a narrow spike
 *    (mu2 in about [2.85, 3.05]) beside a plateau that rises to 92.96 % at
 *    the bound mu2 = 5, where GA, SLSQP and the old hybrid (one SLSQP run
 *    from the GA's best) all ended.  hybrid, de and sqp (auto: COBYLA, the
 *    metric being non-smooth) must each reach 93.3693 - 0.02 %, feasible,
 *    with mu2 in [2.9, 3.0].
 *  - local_method: "cobyla" in the canonical problem of a hybrid, "auto"
 *    and absent not (the ids stay); a number is 400, an unknown name 422,
 *    the field on ga 422, each naming local_method.
 */
#include <string.h>
#include "test.h"
#include "test_optim_job.h"


#define ENERGY "{\"model\": \"eidv\", \"speed_kmh\": 50, \"objectives\": " \
	"[\"-addon_energy_ratio\"], \"variables\": {\"lambda1\": [0.1, 0.3], " \
	"\"lambda2\": [0.1, 0.3], \"mu1\": [0.1, 2], \"mu2\": [0.1, 5]}, " \
	"\"constraints\": [{\"metric\": \"hic15\", \"max\": 350}, " \
	"{\"metric\": \"max_deformation_m\", \"max\": 0.55}], \"algorithm\": "
#define IV "{\"model\": \"iv\", \"speed_kmh\": 50, \"objectives\": [\"hic15\"], " \
	"\"variables\": {\"mu1\": [0.1, 5]}, \"algorithm\": "

int main(void)
{
	static const char *const algos[] = {"\"hybrid\"", "\"de\"", "\"sqp\""};
	const double best_known = 93.3693, tol = 0.02;

	for (int k = 0; k < 3; k++) {
		char body[1024];
		struct err e;
		json_t *r, *b;
		double mu, mu2;

		snprintf(body, sizeof(body), "%s%s}", ENERGY, algos[k]);
		r = solve(body, &e);
		b = json_object_get(r, "best");
		mu = json_number_value(json_object_get(json_object_get(b, "metrics"),
						       "addon_energy_ratio"));
		mu2 = json_number_value(json_object_get(json_object_get(b, "design"), "mu2"));
		CHECK(r && json_is_true(json_object_get(b, "feasible")) &&
		      mu >= best_known - tol && mu2 >= 2.9 && mu2 <= 3.0,
		      "%s: muE %.4f %% at mu2 %.4f, want >= %.4f %% (best-known %.4f, "
		      "tolerance %.2f) at mu2 in [2.9, 3.0]", algos[k], mu, mu2,
		      best_known - tol, best_known, tol);
		printf("energy problem, 50 km/h, %s: muE %.4f %% at mu2 %.4f, %lld "
		       "evaluations\n", algos[k], mu, mu2,
		       (long long)json_integer_value(json_object_get(r, "evaluations")));
		json_decref(r);
	}

	{
		struct err e;
		json_t *b = json_loads(IV "\"hybrid\", \"local_method\": \"cobyla\"}", 0, NULL);
		json_t *c = job_kind_optimization.validate(b, &e);
		CHECK(c && !strcmp(json_string_value(json_object_get(c, "local_method")) ?
				   json_string_value(json_object_get(c, "local_method")) : "",
				   "cobyla"), "local_method cobyla kept in the canonical problem");
		json_decref(b);
		json_decref(c);
		b = json_loads(IV "\"sqp\", \"local_method\": \"auto\"}", 0, NULL);
		c = job_kind_optimization.validate(b, &e);
		json_t *b2 = json_loads(IV "\"sqp\"}", 0, NULL);
		json_t *c2 = job_kind_optimization.validate(b2, &e);
		char *t1 = c ? json_dump_exact(c, 0) : NULL, *t2 = c2 ? json_dump_exact(c2, 0) : NULL;
		CHECK(c && !json_object_get(c, "local_method") && t1 && t2 && !strcmp(t1, t2),
		      "local_method auto: the canonical problem of no local_method");
		free(t1);
		free(t2);
		json_decref(b);
		json_decref(c);
		json_decref(b2);
		json_decref(c2);
	}
	check_bad(IV "\"hybrid\", \"local_method\": 3}", ERR_BAD_INPUT, "local_method");
	check_bad(IV "\"hybrid\", \"local_method\": \"simplex\"}", ERR_UNUSABLE,
		  "local_method");
	check_bad(IV "\"ga\", \"local_method\": \"cobyla\"}", ERR_UNUSABLE, "local_method");
	TEST_MAIN_END();
}

/*
 * NSGA-II, population 100 x 100 generations, on the EIDV problem of SPEC 6
 * (config 1 ranges, HIC15 <= 350, deformation <= 0.55 m) at a speed, run
 * through the "optimization" job kind on 1 and on 2 threads.  Prints one
 * JSON line per run: threads, wall time, evaluations, simulations, the
 * hypervolume against the reference point (350, 0.55), and the front as
 * (hic15, max_deformation_m) pairs for bench/optim.sh to compare with
 * DEAP's.  A benchmark: it never fails the suite.
 *
 * Usage: nsga2_bench [--speed 50] [--pop 100] [--gen 100] [--threads 1,2]
 *                    [--seed 1] [--metrics NAME,...]
 * --metrics: the problem's "metrics" list (issue 24: the runs compute only
 * what the objectives, constraints and these need; the same front).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "../api/optimization.h"
#include "../api/scenario.h"

int main(int argc, char **argv)
{
	double speed = 50;
	int pop = 100, gen = 100, seed = 1;
	const char *threads = "1,2", *metrics = NULL;
	char body[1024];

	for (int i = 1; i + 1 < argc; i += 2) {
		if (!strcmp(argv[i], "--speed"))
			speed = atof(argv[i + 1]);
		else if (!strcmp(argv[i], "--pop"))
			pop = atoi(argv[i + 1]);
		else if (!strcmp(argv[i], "--gen"))
			gen = atoi(argv[i + 1]);
		else if (!strcmp(argv[i], "--seed"))
			seed = atoi(argv[i + 1]);
		else if (!strcmp(argv[i], "--threads"))
			threads = argv[i + 1];
		else if (!strcmp(argv[i], "--metrics"))
			metrics = argv[i + 1];
	}
	snprintf(body, sizeof(body),
		 "{\"model\": \"eidv\", \"speed_kmh\": %g, \"algorithm\": \"nsga2\", "
		 "\"variables\": {\"lambda1\": [0.1, 0.3], \"lambda2\": [0.1, 0.3], "
		 "\"mu1\": [0.1, 2], \"mu2\": [0.1, 5]}, "
		 "\"objectives\": [\"hic15\", \"max_deformation_m\"], "
		 "\"constraints\": [{\"metric\": \"hic15\", \"max\": 350}, "
		 "{\"metric\": \"max_deformation_m\", \"max\": 0.55}], "
		 "\"reference_point\": [350, 0.55], "
		 "\"population\": %d, \"generations\": %d, \"seed\": %d}", speed, pop, gen,
		 seed);
	json_t *b = json_loads(body, 0, NULL);
	struct err e;
	if (metrics) {
		json_t *l = json_array();
		char buf[512];
		snprintf(buf, sizeof buf, "%s", metrics);
		for (char *sv, *tok = strtok_r(buf, ",", &sv); tok; tok = strtok_r(NULL, ",", &sv))
			json_array_append_new(l, json_string(tok));
		json_object_set_new(b, "metrics", l);
	}
	json_t *canon = job_kind_optimization.validate(b, &e);
	if (!canon) {
		fprintf(stderr, "nsga2_bench: %s\n", e.msg);
		return 0;
	}
	for (const char *t = threads; *t;) {
		int n = atoi(t);
		struct study_ctx c;
		struct job_run jr;
		json_t *r = NULL;
		memset(&c, 0, sizeof(c));
		c.workers = n > 0 ? n : 1;
		if (job_run_init(&jr, &job_kind_optimization, canon, NULL, &e) == 0)
			r = job_run_go(&jr, &c, &e);
		job_run_release(&jr);
		if (!r) {
			fprintf(stderr, "nsga2_bench: %s\n", e.msg);
			break;
		}
		json_t *out = json_object(), *fr = json_array(), *f = json_object_get(r, "front");
		for (size_t i = 0; i < json_array_size(f); i++) {
			json_t *m = json_object_get(json_array_get(f, i), "metrics");
			json_array_append_new(fr, json_pack("[OO]", json_object_get(m, "hic15"),
							    json_object_get(m, "max_deformation_m")));
		}
		json_object_set_new(out, "threads", json_integer(c.workers));
		json_object_set(out, "wall_s", json_object_get(r, "wall_s"));
		json_object_set(out, "evaluations", json_object_get(r, "evaluations"));
		json_object_set(out, "simulations", json_object_get(r, "simulations"));
		json_object_set(out, "hypervolume", json_object_get(r, "hypervolume"));
		json_object_set_new(out, "reference_point", json_pack("[ff]", 350.0, 0.55));
		json_object_set_new(out, "front", fr);
		char *txt = json_dump_exact(out, 0);
		printf("%s\n", txt);
		fflush(stdout);
		free(txt);
		json_decref(out);
		json_decref(r);
		while (*t && *t != ',')
			t++;
		if (*t == ',')
			t++;
	}
	json_decref(canon);
	json_decref(b);
	return 0;
}

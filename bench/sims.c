/*
 * Simulation throughput: runs/s of one model on 1 thread and on N threads
 * (each thread its own solver), every run a full sim_run (the default
 * integrator, 10 kHz sampling, all metrics).
 * Usage: sims MODEL SPEED_KMH SECONDS [THREADS]
 * Prints one line: model, threads, runs, wall, runs/s, us/run.
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "../api/scenario.h"
#include "../common/clock.h"

struct job {
	const char *model;
	double speed, seconds;
	long runs;
};

static void *bench(void *arg)
{
	struct job *j = arg;
	struct solver *s = solver_new();
	struct scenario sc;
	struct sim r;
	struct err e;
	json_t *o = json_pack("{s:s, s:f}", "model", j->model, "speed_kmh", j->speed);

	sim_init(&r);
	if (scenario_from_json(o, NULL, &sc, &e)) {
		fprintf(stderr, "sims: %s\n", e.msg);
		exit(1);
	}
	json_decref(o);
	double t0 = clock_mono_s();
	while (clock_mono_s() - t0 < j->seconds) {
		for (int k = 0; k < 10; k++) {
			/* vary the speed a little so no run is a repeat */
			sc.speed_kmh = j->speed + 1e-3 * (double)(j->runs % 1000);
			if (sim_run(&sc, s, &r, &e)) {
				fprintf(stderr, "sims: %s\n", e.msg);
				exit(1);
			}
			j->runs++;
		}
	}
	sim_release(&r);
	scenario_release(&sc);
	solver_free(s);
	return NULL;
}

int main(int argc, char **argv)
{
	if (argc < 4) {
		fprintf(stderr, "usage: sims MODEL SPEED_KMH SECONDS [THREADS]\n");
		return 2;
	}
	int nt = argc > 4 ? atoi(argv[4]) : 1;
	struct job jobs[64];
	pthread_t th[64];
	if (nt < 1 || nt > 64)
		return 2;
	double t0 = clock_mono_s();
	for (int i = 0; i < nt; i++) {
		jobs[i] = (struct job){argv[1], atof(argv[2]), atof(argv[3]), 0};
		if (pthread_create(&th[i], NULL, bench, &jobs[i]) != 0) {
			fprintf(stderr, "sims: cannot start thread %d\n", i);
			return 1;
		}
	}
	long runs = 0;
	for (int i = 0; i < nt; i++) {
		pthread_join(th[i], NULL);
		runs += jobs[i].runs;
	}
	double wall = clock_mono_s() - t0;
	printf("%s threads=%d runs=%ld wall_s=%.2f runs_per_s=%.0f us_per_run=%.1f\n",
	       argv[1], nt, runs, wall, runs / wall, 1e6 * wall * nt / runs);
	return 0;
}

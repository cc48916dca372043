/*
 * The cost of a load case (SPEC 12) against the rigid wall: us per full
 * sim_run of MODEL at 56 km/h into the wall, head-on against itself at
 * 56 km/h, against a 2400 kg bl at 56 km/h, into the MPDB (1400 kg
 * trolley at 50 km/h) and the ODB face, one thread, each for SECONDS.
 * Usage: loadcase SECONDS MODEL...
 * Prints one line per model and case: model, case, us_per_run, ratio to
 * the wall, integrator.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "../api/scenario.h"
#include "../common/clock.h"

static double us_per_run(const char *text, double seconds, const char **method)
{
	struct solver *s = solver_new();
	struct scenario sc;
	struct sim r;
	struct err e;
	long runs = 0;

	sim_init(&r);
	if (scenario_parse(text, strlen(text), &sc, &e)) {
		fprintf(stderr, "loadcase: %s\n", e.msg);
		exit(1);
	}
	double base = sc.speed_kmh, t0 = clock_mono_s(), t;
	while ((t = clock_mono_s() - t0) < seconds || runs < 3) {
		sc.speed_kmh = base + 1e-3 * (double)(runs % 1000);
		if (sim_run(&sc, s, &r, &e)) {
			fprintf(stderr, "loadcase: %s\n", e.msg);
			exit(1);
		}
		runs++;
	}
	*method = r.tr.method;
	sim_release(&r);
	scenario_release(&sc);
	solver_free(s);
	return 1e6 * t / (double)runs;
}

int main(int argc, char **argv)
{
	if (argc < 3) {
		fprintf(stderr, "usage: loadcase SECONDS MODEL...\n");
		return 2;
	}
	double secs = atof(argv[1]);
	for (int i = 2; i < argc; i++) {
		const char *m = argv[i];
		char buf[5][512];
		const char *names[] = {"wall", "vtv_self", "vtv_bl2400", "mpdb", "odb"};
		snprintf(buf[0], sizeof buf[0], "{\"model\":\"%s\",\"speed_kmh\":56}", m);
		snprintf(buf[1], sizeof buf[1], "{\"model\":\"%s\",\"speed_kmh\":56,\"load_case\":"
			 "{\"type\":\"vehicle\",\"speed_kmh\":56,\"partner\":{\"model\":\"%s\"}}}", m, m);
		snprintf(buf[2], sizeof buf[2], "{\"model\":\"%s\",\"speed_kmh\":56,\"load_case\":"
			 "{\"type\":\"vehicle\",\"speed_kmh\":56,\"partner\":{\"model\":\"bl\","
			 "\"vehicle_mass_kg\":2400}}}", m);
		snprintf(buf[3], sizeof buf[3], "{\"model\":\"%s\",\"speed_kmh\":50,\"load_case\":"
			 "{\"type\":\"moving_barrier\",\"mass_kg\":1400,\"speed_kmh\":50,"
			 "\"face\":\"mpdb\"}}", m);
		snprintf(buf[4], sizeof buf[4], "{\"model\":\"%s\",\"speed_kmh\":64,\"load_case\":"
			 "{\"type\":\"deformable_barrier\",\"face\":\"odb\"}}", m);
		double wall = 0;
		for (int k = 0; k < 5; k++) {
			const char *method = "";
			double us = us_per_run(buf[k], secs, &method);
			if (k == 0)
				wall = us;
			printf("model=%s case=%s us_per_run=%.1f vs_wall=%.2f integrator=%s\n",
			       m, names[k], us, us / wall, method);
			fflush(stdout);
		}
	}
	return 0;
}

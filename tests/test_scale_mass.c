/*
 * "scale_with_mass": false (issue 11): vehicle_mass_kg then changes only
 * the vehicle masses, not the stiffness, damping or strokes that SPEC 7's
 * scaling moves.
 *
 *   - every model at 1200 kg without scaling: each parameter that is not
 *     a vehicle mass has its default, the vehicle masses add up to 1200 kg
 *     and keep their shares;
 *   - bl at 56 km/h, physics: with scaling, lengths go with B = (m/M)^(1/3)
 *     (SPEC 7), so the crush ratio x(1200) / x(1500) is B = 0.9283.
 *     Without, the structure keeps F = k_L x + k_NL x^3 and the crush comes
 *     from the energy balance at peak crush,
 *         1/2 (m_v + m_o) v0^2 = 1/2 k_L x^2 + 1/4 k_NL x^4,
 *     which gives x(1200) / x(1500) = 0.9439.  The restraint's losses
 *     (a few % of the energy, SPEC 8's Table A crush is 0.6 % below the
 *     balance) cancel in the ratio: tolerance 0.5 % on each ratio, while the
 *     two ratios are 1.7 % apart, so the test tells the readings apart;
 *   - the canonical scenario carries the field only when false (ids of
 *     earlier runs stay), and re-parsing it gives the same run.
 */
#include <string.h>
#include "test.h"
#include "../api/scenario.h"
#include "../study/sim.h"

static struct solver *sv;

static int parse(const char *json, struct scenario *sc)
{
	struct err e;
	int rc = scenario_parse(json, strlen(json), sc, &e);
	CHECK(rc == 0, "parse %s: %s", json, rc ? e.msg : "");
	return rc;
}

/* max_deformation_m of bl at 56 km/h with the scenario fields extra. */
static double crush(const char *extra)
{
	char json[200];
	struct scenario sc;
	struct sim r;
	struct err e = {0};
	double x = NAN;

	snprintf(json, sizeof(json), "{\"model\": \"bl\", \"speed_kmh\": 56%s}", extra);
	if (parse(json, &sc))
		return NAN;
	sim_init(&r);
	if (sim_run(&sc, sv, &r, &e) == 0)
		x = r.mx.max_deformation_m;
	CHECK(isfinite(x), "%s runs: %s", json, e.msg);
	sim_release(&r);
	scenario_release(&sc);
	return x;
}

/* x with 1/2 M v^2 = 1/2 kL x^2 + 1/4 kNL x^4 (a quadratic in x^2). */
static double balance_crush(double M, double v, double kL, double kNL)
{
	double E = 0.5 * M * v * v, a = kNL / 4, b = kL / 2;
	return sqrt((-b + sqrt(b * b + 4 * a * E)) / (2 * a));
}

static int is_vehicle_mass(const struct model *m, int k)
{
	for (const int *i = m->vehicle_mass_params; *i >= 0; i++)
		if (*i == k)
			return 1;
	return 0;
}

static void every_model(void)
{
	for (int i = 0; model_table[i]; i++) {
		const struct model *m = model_table[i];
		char json[200];
		struct scenario sc;
		struct model_inst *mi = xmalloc(sizeof(*mi));
		double M = model_own_mass(m), sum = 0;
		int other_ok = 1;

		snprintf(json, sizeof(json), "{\"model\": \"%s\", \"speed_kmh\": 56, "
			 "\"vehicle_mass_kg\": 1200, \"scale_with_mass\": false}", m->id);
		if (parse(json, &sc)) {
			free(mi);
			continue;
		}
		scenario_prepare(&sc, mi);
		for (int k = 0; k < m->n_params; k++) {
			if (is_vehicle_mass(m, k)) {
				sum += mi->p[k];
				/* each mass keeps its share of the vehicle */
				CHECK_NEAR(mi->p[k] / 1200, m->params[k].def / M, 1e-12,
					   m->params[k].name);
			} else if (mi->p[k] != m->params[k].def) {
				other_ok = 0;
			}
		}
		CHECK_NEAR(sum, 1200, 1e-12, m->id);
		CHECK(other_ok, "%s: every other parameter at its default", m->id);
		free(mi);
		scenario_release(&sc);
	}
}

static void canonical(void)
{
	struct scenario a, b, c;
	char ia[65], ib[65], ic[65];

	if (parse("{\"model\": \"bl\", \"speed_kmh\": 56, \"vehicle_mass_kg\": 1200}", &a) ||
	    parse("{\"model\": \"bl\", \"speed_kmh\": 56, \"vehicle_mass_kg\": 1200, "
		  "\"scale_with_mass\": true}", &b) ||
	    parse("{\"model\": \"bl\", \"speed_kmh\": 56, \"vehicle_mass_kg\": 1200, "
		  "\"scale_with_mass\": false}", &c))
		return;
	scenario_id(&a, ia);
	scenario_id(&b, ib);
	scenario_id(&c, ic);
	CHECK(strcmp(ia, ib) == 0, "true is the default: same id");
	CHECK(strcmp(ia, ic) != 0, "false is another run: another id");
	json_t *ca = scenario_canonical(&a), *cc = scenario_canonical(&c);
	CHECK(json_object_get(ca, "scale_with_mass") == NULL, "default: not in the canonical form");
	CHECK(json_is_false(json_object_get(cc, "scale_with_mass")), "false: in the canonical form");
	char *text = json_dumps(cc, JSON_COMPACT);
	struct scenario d;
	char id2[65];
	if (parse(text, &d) == 0) {
		scenario_id(&d, id2);
		CHECK(strcmp(ic, id2) == 0, "the canonical form re-parses to the same id");
		scenario_release(&d);
	}
	free(text);
	json_decref(ca);
	json_decref(cc);
	scenario_release(&a);
	scenario_release(&b);
	scenario_release(&c);
}

/* `crashpulse models` (and GET /api/v1/models) document the field. */
static void documented(void)
{
	json_t *m = models_encode(), *f;
	size_t i;
	int found = 0;

	json_array_foreach(json_object_get(m, "scenario_fields"), i, f)
		if (!strcmp(json_string_value(json_object_get(f, "name")), "scale_with_mass"))
			found = strstr(json_string_value(json_object_get(f, "doc")),
				       "only the vehicle masses") != NULL;
	CHECK(found, "models lists scale_with_mass with its doc");
	json_decref(m);
}

int main(void)
{
	const struct model *bl = model_find("bl");
	double v = 56 / 3.6, mo = bl->params[model_param_index(bl, "m_o")].def;
	double kL = bl->params[model_param_index(bl, "k_L")].def;
	double kNL = bl->params[model_param_index(bl, "k_NL")].def;
	double B = cbrt(1200.0 / 1500.0);
	double want = balance_crush(1200 + mo, v, kL, kNL) /
		      balance_crush(1500 + mo, v, kL, kNL);

	sv = solver_new();
	every_model();
	canonical();
	documented();
	double x0 = crush(""), xs = crush(", \"vehicle_mass_kg\": 1200");
	double xm = crush(", \"vehicle_mass_kg\": 1200, \"scale_with_mass\": false");
	CHECK(fabs(want - B) > 0.01 * B, "the two readings differ by more than 1 %% "
	      "(%.4f vs %.4f)", want, B);
	CHECK_NEAR(xs / x0, B, 0.005, "scaled: crush ratio = B (SPEC 7)");
	CHECK_NEAR(xm / x0, want, 0.005, "mass only: crush ratio from the energy balance");
	solver_free(sv);
	TEST_MAIN_END();
}

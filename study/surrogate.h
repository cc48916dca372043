/*
 * surrogate.h - the surrogate study (SPEC 10): an optimisation problem
 * (study/optimize.h) solved on response surfaces.  The design of
 * experiments (optim/doe.h) is evaluated with the real model (or an
 * external solver, study/external.h), a surface (optim/rsm.h) is fitted
 * to each objective and constrained metric, the problem's algorithm runs
 * on the surfaces, and with verify the optimum (or every front point) is
 * run again with the real model.
 *
 * Plain structs in and out; api/surrogate.c parses and encodes.  Progress
 * goes out per design point (study_progress: done / planned real runs,
 * stage 0 the design, 1 the optimisation on the surfaces, 2 the
 * verification; no snapshot); a checkpoint follows each batch of design
 * points (one batch = as many points as the study has workers) and holds
 * the responses so far, so a resumed study runs only the points still
 * missing and ends with the same result.
 */
#ifndef CRASHPULSE_SURROGATE_H
#define CRASHPULSE_SURROGATE_H

#include "optimize.h"
#include "../optim/rsm.h"
#include "../optim/surface.h"
#include "../optim/uq.h"

enum surr_design { SURR_D_OPTIMAL, SURR_LATIN_HYPERCUBE, SURR_FULL_FACTORIAL };

/* Coordinate-exchange starts of a D-optimal design, and swap trials of a
 * maximin Latin hypercube. */
enum { SURR_DOPT_STARTS = 40, SURR_LHS_ITERS = 20000,
       SURR_MAX_FIT = OPTIM_MAX_OBJ + OPTIM_MAX_CON };

struct surr_spec {
	enum surr_design design;
	int points;                   /* N (d-optimal, latin-hypercube) */
	long long seed;
	int levels[OPTIM_MAX_VAR];    /* full-factorial: per variable;
				       * d-optimal: levels[0], the grid */
	enum doe_model surface;       /* the polynomial; the design's model
				       * (quadratic for the learning ones) */
	enum surf_kind learn;         /* what is fitted: SURF_LINEAR or
				       * SURF_QUADRATIC (= surface), or
				       * SURF_KRIGING, SURF_RBF, SURF_AUTO */
	int verify;
	/* the learning surfaces' options (optim/surface.h); zero: the
	 * defaults (constant trend, Gaussian correlation, cubic rbf) */
	enum surf_trend trend;
	enum surf_corr corr;
	enum surf_kernel kernel;
	int nugget_set;               /* 0: 1e-10 */
	double nugget;                /* < 0: estimated */
};

struct ext_spec;
struct surr_remote;
struct surr_result;

struct surr_problem {
	const struct opt_problem *opt;   /* borrowed; n_speed 0 */
	struct surr_spec sp;
	int doe_only;                    /* 1: design and fit only */
	const struct ext_spec *ext;      /* NULL: the built-in model */
	const struct surr_remote *remote;/* NULL: this process runs the
					  * design points */
	/* Reliability constraints (SPEC 14): constraint rel_con[k] of opt
	 * must hold with probability rel_prob[k] under the relative normal
	 * scatter scatter_rel[i] of design variable scatter_var[i].  On the
	 * surfaces the constraint reads the rel_prob quantile of the metric
	 * over rel_samples draws (common to every candidate); the optimum is
	 * verified by rel_verify runs of such draws (P with its Wilson
	 * interval).  One objective. */
	int n_rel;
	int rel_con[OPTIM_MAX_CON];
	double rel_prob[OPTIM_MAX_CON];
	int n_scatter;
	int scatter_var[OPTIM_MAX_VAR];
	double scatter_rel[OPTIM_MAX_VAR];
	int rel_samples, rel_verify;
	/* Scattered fields that are not design variables (speed, mass,
	 * parameters): 0, or opt's variables past the first n_design are
	 * such fields, over their 0.1 %..99.9 % range (a uniform's bounds):
	 * the design and the surfaces span them, the optimiser moves the
	 * first n_design only (the others at noise_nominal), and the
	 * reliability draws take each from noise[i] (resolved). */
	int n_design;
	struct uq_dist noise[OPTIM_MAX_VAR];
	double noise_nominal[OPTIM_MAX_VAR];
	/* "strategy": "sequential" (SRSM, study/sequential.c): iterations
	 * of the study above in a subregion that pans and zooms */
	int sequential;
	int iterations;                  /* at most */
	int iteration;                   /* 0, or the sequential study's
					  * iteration (1-based) this single
					  * stage is: its design points on a
					  * remote go to a folder of its own */
	double initial_range;            /* the first region's width, a
					  * fraction of the box, (0, 1] */
};

/* The design points run elsewhere (a Slurm job array, api/surrogate_
 * slurm.c): run fills res->raw, res->ok and res->why (malloc'd reasons
 * of failed points, or NULL) of every point 0..res->N-1 of res->x, as
 * surr_eval_range gives them, reporting progress and honouring
 * cancellation through c (its checkpoint too: surr_run checkpoints its
 * own state only once the design is complete).  0, or -1 with e set.
 * Only the design goes out: the surfaces, the optimisation on them and
 * the verification run in the calling process. */
struct surr_remote {
	int (*run)(void *ud, const struct surr_problem *p, struct surr_result *res,
		   const struct study_ctx *c, struct err *e);
	void *ud;
};

/* Number of design points p plans (checked problem). */
int surr_points(const struct surr_problem *p);
/* Real runs p plans: the design, and the verification (one, or the
 * algorithm's population for a front). */
long surr_cost(const struct surr_problem *p);
/* The metrics fitted: each objective's, then each constraint's not
 * already among them, into m[SURR_MAX_FIT]; returns how many. */
int surr_fit_metrics(const struct opt_problem *s, int *m);
/* The same with load cases: per surface its metric m, the raw output it
 * fits col and how it reads the cases over (0: the worst case, as a
 * plain metric; OPT_OVER_MEAN; case + 1), an objective or constraint
 * that reads one case or the mean with a surface of its own. */
int surr_fit_columns(const struct opt_problem *s, int *m, int *col, int *over);
/* The raw outputs of a point of s: every metric, the run's validity,
 * then with load cases one per objective and constraint that reads one
 * case or the mean (optimize.h). */
int surr_raw_count(const struct opt_problem *s);

struct surr_result {
	int n, N, nr;                 /* variables, design points, raw outputs */
	double *x;                    /* N * n, the variables' units */
	double *u;                    /* N * n, coded */
	double *raw;                  /* N * nr, every metric */
	int *ok;                      /* N: 0 failed (counted infeasible) */
	int n_failed;
	char **why;                   /* N: a failed point's reason (malloc'd,
				       * external solvers), else NULL */
	double d_efficiency;
	int n_fit;
	int fit_metric[SURR_MAX_FIT];     /* the metric of each surface */
	int fit_col[SURR_MAX_FIT];        /* the raw output it fits: the metric
					   * (with load cases its worst case), or
					   * one read in a case or the mean */
	int fit_over[SURR_MAX_FIT];       /* 0, OPT_OVER_MEAN or case + 1 */
	struct rsm_fit fit[SURR_MAX_FIT];   /* the polynomials (learn linear
					     * or quadratic, or auto's pick) */
	struct surface *surf;         /* n_fit, malloc'd: what predicts */
	int n_warn;
	char **warn;                  /* malloc'd: where the surfaces are
				       * not to be believed, fallbacks */
	int best_doe;                 /* index of the best feasible design
				       * point (one objective), -1 none */
	int has_opt;                  /* the optimisation ran */
	struct algo_result r;         /* on the surfaces: raw = predicted */
	int n_ver;                    /* verified points (best, or front) */
	struct algo_point *ver;       /* malloc'd, the real runs */
	/* reliability constraints at the optimum: on the surfaces and
	 * verified (P(constraint holds), its Wilson interval, the runs) */
	double rel_pred_p[OPTIM_MAX_CON], rel_p[OPTIM_MAX_CON];
	double rel_ci[OPTIM_MAX_CON][2];
	int rel_runs[OPTIM_MAX_CON];
	int *ver_keep;                /* n_ver (a front, verified): 1 when
				       * the run is ok, feasible and not
				       * dominated by another verified run */
	int n_kept;
	double hv_verified;           /* hypervolume of the kept runs (the
				       * reference by NSGA-II's rule on
				       * their verified values); NAN */
	int hv_predicted_untrusted;   /* a front prediction outside its
				       * metric's physical range */
	long evaluations;             /* real runs (design + verification) */
	double wall_s;
	int resumed_at;               /* design points a checkpoint held, -1 */
	/* sequential: every iteration; one objective: best (r.best) and
	 * ver[0] are those of iteration best_iter; several: r.front, ver
	 * (n_ver, all kept) and hv_verified the verified front of every
	 * iteration filtered for dominance; x, u, raw hold no design (N 0) */
	int n_iter;
	struct surr_iter *iter;       /* malloc'd */
	int best_iter;                /* one objective; -1 for a front */
	int *front_iter;              /* several objectives: the iteration
				       * (0-based) of each front point */
	char stop[112];               /* why the iterations stopped */
};

/* One iteration of a sequential study: its region and its single-stage
 * study there (verified), and how far its verified optimum moved. */
struct surr_iter {
	double lo[OPTIM_MAX_VAR], hi[OPTIM_MAX_VAR];
	struct surr_result res;
	double objective;             /* verified, minimised units (NAN failed);
				       * several objectives: minus the
				       * hypervolume of the front verified
				       * up to this iteration */
	double violation;             /* verified constraint violation, 0 feasible */
	double design_change, objective_change;   /* NAN at the first */
};

/* The sequential strategy (SRSM): iterations of surr_run in a region
 * placed by optim/srsm.h, each verified; stops when the verified optimum
 * moves less than 1 % of the box and its objective changes less than
 * 1 %, or after p->iterations.  The answer is the best verified design
 * of all iterations (feasible where any verified run was).  Progress per
 * iteration (generation = iteration, 1-based); a checkpoint holds every
 * iteration's own, so a resumed study runs only what is missing (an
 * iteration done before reruns only its verification).  Several
 * objectives (a front algorithm): each iteration verifies its front; the
 * region pans to the middle of the box its kept points span and zooms as
 * above, never below that span; the stop compares that middle and the
 * hypervolume of the front verified so far (reference: the problem's,
 * else the first iteration's nadir plus 10 % of its span); the answer is
 * every iteration's verified front filtered for dominance.  Design
 * points go where p->remote sends them, each iteration's marked with
 * its number (surr_problem.iteration).  As surr_run otherwise. */
int surr_seq_run(const struct surr_problem *p, const struct study_ctx *c,
		 struct surr_result *res, struct err *e);

/* The physical range of a metric (a prediction outside is flagged),
 * from the range column of the metric table (models/metrics.c):
 * metric_range(metric_names[metric]). */
void surr_metric_range(int metric, double *lo, double *hi);

/* Run p.  0 with res filled (surr_result_release), or -1 with e set:
 * ERR_CANCELLED when c asked to stop, ERR_UNUSABLE when the surfaces
 * cannot be fitted (too many failed points), ERR_INTERNAL. */
int surr_run(const struct surr_problem *p, const struct study_ctx *c,
	     struct surr_result *res, struct err *e);
void surr_result_release(struct surr_result *res);

/* Raw outputs per design point: every metric, then the run's validity. */
int surr_n_raw(void);
/* Design points first..end-1 of p (the design surr_run makes) evaluated
 * here, workers at a time (an external solver: its "parallel"), into
 * raw[(k - first) * surr_n_raw()], ok[k - first] and why[k - first] (a
 * failed point's reason, malloc'd, or NULL): one shard of a design on an
 * executor (`crashpulse shard`).  0, or -1 with e set. */
int surr_eval_range(const struct surr_problem *p, int first, int end, int workers,
		    double *raw, int *ok, char **why, struct err *e);

/* The design of p in coded units into u (surr_points(p) * n rows);
 * returns its D-efficiency for p's surface. */
double surr_design_coded(const struct surr_problem *p, double *u);

/* The "optimization" study with its strategy: the problem solved
 * directly (opt_run) or, with "strategy": "surrogate", on response
 * surfaces (surr_run; `crashpulse doe`: the design and fit only). */
struct opt_study {
	struct opt_problem opt;
	int surrogate;                   /* 1: the surrogate strategy */
	struct surr_problem sp;          /* surrogate: sp.opt == &opt */
};

struct opt_study_result {
	int surrogate;
	struct opt_result opt;           /* direct */
	struct surr_result surr;         /* surrogate */
};

/* The study's runner (study.h): problem a struct opt_study, the result a
 * struct opt_study_result (opt_study_result_free).  Progress snapshots
 * are struct opt_snapshot (direct; none with the surrogate strategy). */
void *opt_study_run(const void *problem, const struct study_ctx *c,
		    struct err *e);
void opt_study_result_free(struct opt_study_result *r);

#endif

/*
 * surface.h - response surfaces that learn (SPEC 14): kriging (a Gaussian
 * process) and radial basis functions beside the least-squares
 * polynomials of rsm.h, each with cross-validated predicted R^2, one
 * chooser ("auto"), and the flags that say where a surface is not to be
 * believed.  Pure C over coded points (each variable in [-1, 1], doe.h).
 *
 * Kriging (Sacks et al. 1989; the DACE formulation, Lophaven et al. 2002):
 *   y(u) = f(u)' beta + Z(u),  cov Z(u), Z(v) = sigma^2 R(u, v),
 *   R(u, v) = exp(-sum_k theta_k (u_k - v_k)^2)   (anisotropic Gaussian)
 * with f = 1 (constant trend) or (1, u_1..u_n) (linear trend).  On the
 * responses y standardised to mean 0 and deviation 1, K = R + nugget I
 * over the design; beta by generalised least squares, sigma^2 =
 * (y - F beta)' K^-1 (y - F beta) / N, and theta (and the nugget, when
 * estimated) maximise the concentrated log likelihood
 *   -N/2 ln sigma^2 - 1/2 ln det K
 * over log10 theta_k in [-2, 2] (log10 nugget in [-8, 0]) by NLopt's
 * BOBYQA from `restarts` starts (the first at theta = 1, the others
 * seeded uniform draws).  The prediction and its variance:
 *   yhat(u) = f' beta + r' K^-1 (y - F beta)
 *   s^2(u)  = sigma^2 (1 - r' K^-1 r + v' (F' K^-1 F)^-1 v),
 *             v = F' K^-1 r - f,  r_i = R(u, u_i).
 * Cholesky of K accepts a pivot only above 1e-12; when it fails (points
 * that coincide, or correlations so long that K is numerically
 * singular) jitter 1e-12, 1e-11 ... 1e-4 is added to the diagonal, and
 * the jitter used is reported (a fit that needs more is an error).
 *
 * RBF (Powell 1992; Rippa 1999 for the cross-validation):
 *   y(u) = sum_i lambda_i phi(|u - u_i|) + c' (1, u_1..u_n),
 *   [Phi P; P' 0] [lambda; c] = [y; 0],
 * phi(r) = r^3 (cubic) or r^2 ln r (thin plate); both are conditionally
 * positive definite of order 2, so the linear tail makes the system
 * uniquely solvable for a design not all on one hyperplane.  Points
 * that coincide are merged (their responses averaged), and that is
 * said in the note.
 *
 * Cross-validation with the hyperparameters held at the full fit (for
 * the polynomials: refitted on each fold):  for kriging and RBF let Q be
 * the N x N leading block of the inverse of the bordered matrix
 * [K F; F' 0] and w = Q y; then the leave-one-out residual is
 * e_i = w_i / Q_ii and the residuals of a held-out fold f are
 * e_f = (Q_ff)^-1 w_f (Dubrule 1983), exact for the trend refitted
 * without the held-out points.  PRESS = sum e_i^2,
 * r2_pred = 1 - PRESS / SST (leave-one-out), r2_kfold likewise from the
 * k-fold residuals; folds from a seeded permutation, point at position
 * j of it in fold j mod k.
 */
#ifndef CRASHPULSE_SURFACE_H
#define CRASHPULSE_SURFACE_H

#include <stdint.h>
#include "doe.h"
#include "rsm.h"
#include "../common/err.h"

enum surf_kind {
	SURF_LINEAR,
	SURF_QUADRATIC,
	SURF_KRIGING,
	SURF_RBF,
	SURF_AUTO,
};

enum surf_trend { SURF_TREND_CONSTANT, SURF_TREND_LINEAR };
enum surf_kernel { SURF_CUBIC, SURF_THIN_PLATE };
enum surf_corr { SURF_GAUSSIAN, SURF_MATERN52 };

/* Where a prediction is not to be believed (surf_trust). */
enum {
	SURF_OUT_OF_RANGE = 1,  /* outside the response's physical range */
	SURF_FAR = 2,           /* far from the design (see surf_trust) */
	SURF_UNCERTAIN = 4,     /* kriging: prediction deviation above
				 * half the responses' deviation */
};

struct surf_opts {
	enum surf_trend trend;    /* kriging; default constant */
	enum surf_corr corr;      /* kriging; default Gaussian */
	double nugget;            /* kriging: >= 0 fixed, < 0 estimated by
				   * maximum likelihood; relative to the
				   * standardised variance.  Default 1e-10 */
	int restarts;             /* kriging likelihood starts, default 5 */
	const double *theta;      /* kriging: theta[n] held fixed (no
				   * search; the nugget then as given,
				   * never estimated); NULL: searched */
	enum surf_kernel kernel;  /* rbf; default cubic */
	int kfold;                /* folds, default 5 (min N) */
	uint64_t seed;            /* restarts and folds */
	double lo, hi;            /* the response's physical range: a
				   * prediction outside is flagged; -INF /
				   * INF for none */
};

/* The defaults above. */
void surf_opts_init(struct surf_opts *o);

struct krig_fit {
	int n, N, p;
	enum surf_trend trend;
	enum surf_corr corr;
	double theta[DOE_MAX_VAR];
	double nugget, jitter, sigma2, loglik;
	double ymean, ysd;
	double beta[1 + DOE_MAX_VAR];
	int evals;                /* likelihood evaluations */
	double *u;                /* N * n design */
	double *l;                /* N x N Cholesky factor of K */
	double *alpha;            /* K^-1 (y - F beta) */
	double *kif;              /* N x p, K^-1 F (row-major) */
	double *g;                /* p x p Cholesky factor of F' K^-1 F */
};

struct rbf_fit {
	int n, N, p;
	enum surf_kernel kernel;
	double ymean, ysd;
	double c[1 + DOE_MAX_VAR];
	double *u;                /* N * n (after merging) */
	double *lambda;
};

struct surface {
	enum surf_kind kind;      /* the fitted one (never SURF_AUTO) */
	int n, N;                 /* N: points given */
	/* statistics on the given responses; r2_pred / r2_kfold NAN when
	 * SST is 0 or (polynomials) a point has leverage 1 */
	double r2, rmse, press, r2_pred, press_kfold, r2_kfold;
	int kfold;
	/* auto: each candidate's r2_pred (NAN when it could not be fitted),
	 * indexed by enum surf_kind */
	double candidate_r2_pred[SURF_AUTO];
	double ymin, ymax, ysd;   /* the responses' range and deviation */
	double lo, hi;            /* physical range (opts) */
	double near_max;          /* largest nearest-neighbour distance of
				   * the design (coded) */
	double *u;                /* N * n design, coded */
	char note[256];           /* a fallback taken (jitter, merged
				   * points), "" if none */
	struct rsm_fit rsm;       /* SURF_LINEAR / SURF_QUADRATIC */
	struct krig_fit krig;     /* SURF_KRIGING */
	struct rbf_fit rbf;       /* SURF_RBF */
};

/* Fit a surface of kind k (SURF_AUTO: each of linear, quadratic, kriging
 * and rbf that the design can carry, kept by the highest leave-one-out
 * predicted R^2, ties to the earlier of that list) over n variables to N responses y
 * at coded points u (N * n).  0, or -1 with e set: ERR_BAD_INPUT when a
 * response is not finite, ERR_UNUSABLE when the design cannot carry the
 * surface (too few points, rank deficient, kriging needing more jitter
 * than 1e-4).  The caller releases s with surf_release (also after a
 * failure). */
int surf_fit(enum surf_kind k, int n, int N, const double *u, const double *y,
	     const struct surf_opts *o, struct surface *s, struct err *e);
/* The prediction at the coded point u[n]; *sd (if not NULL) its standard
 * deviation: kriging's s(u), NAN for the others. */
double surf_predict(const struct surface *s, const double *u, double *sd);
/* The flags of a prediction y (with its sd, NAN if none) at u:
 * SURF_OUT_OF_RANGE when y is outside [lo, hi]; SURF_FAR when u is more
 * than twice the design's largest nearest-neighbour distance from every
 * design point, or outside the design's bounding box by more than 10 %
 * of its width on some variable; SURF_UNCERTAIN when sd > 0.5 ysd. */
unsigned surf_trust(const struct surface *s, const double *u, double y,
		    double sd);
/* "kriging", "rbf", ... ; surf_kind_find: the kind named, or -1. */
const char *surf_kind_name(enum surf_kind k);
int surf_kind_find(const char *name);
void surf_release(struct surface *s);

/* The parts (surf_fit calls them; tests and benchmarks may too).  Each
 * fits f and writes the cross-validation residuals of the given points
 * (y minus the prediction without them) into loo[N] (leave-one-out) and
 * kf[N] (fold[i] in 0..k-1 the fold of point i); 0 or -1 with e set as
 * surf_fit.  note (note_size bytes) gets a fallback taken, else "". */
int krig_fit(int n, int N, const double *u, const double *y,
	     const struct surf_opts *o, const int *fold, int k,
	     struct krig_fit *f, double *loo, double *kf, char *note,
	     int note_size, struct err *e);
double krig_predict(const struct krig_fit *f, const double *u, double *sd);
void krig_release(struct krig_fit *f);
int rbf_fit(int n, int N, const double *u, const double *y,
	    const struct surf_opts *o, const int *fold, int k,
	    struct rbf_fit *f, double *loo, double *kf, char *note,
	    int note_size, struct err *e);
double rbf_predict(const struct rbf_fit *f, const double *u);
void rbf_release(struct rbf_fit *f);

/* The cross-validation of the bordered systems (above): Q (N x N,
 * row-major, in the standardised units), ys the standardised responses,
 * scale their deviation: the leave-one-out residuals into loo[N] and
 * the k-fold ones into kf[N] (folds of surf_folds), in y units.  0, or
 * -1 when a fold's block of Q is singular. */
int surf_cv_bordered(int N, const double *q, const double *ys, double scale,
		     const int *fold, int k, double *loo, double *kf);
/* fold[N]: the fold of each point, k folds, from seed. */
void surf_folds(int N, int k, uint64_t seed, int *fold);

#endif

/*
 * This file contains the /api/v1/tests handlers: a measured crash test
 * uploaded (a CSV body, or a tar, gzip'd tar or zip of an ISO-MME folder),
 * analysed (SPEC 9) and stored content-addressed (the id is the SHA-256 of
 * the upload, so the same file twice is one test); listed, read back with
 * its figures, and each channel as CSV, raw or filtered by a CFC class.
 *
 * An upload is checked from its head first (tests_post_head: the content
 * type and the query, before the server reads the body), then read within
 * the upload budgets (api/budget.h: the bytes it unpacks to, counted while
 * inflating, and its samples) and analysed on the server's upload workers
 * (api_offload), never on a network thread; so is a channel read back.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include <nettle/sha2.h>
#include "api.h"
#include "../api/test_json.h"
#include "../api/budget.h"
#include "../study/testref.h"
#include "../common/csv.h"
#include "../db/db.h"
#include "../signal/archive.h"
#include "../signal/csvtest.h"
#include "../signal/j211.h"
#include "../signal/select.h"

int (*api_offload)(void (*work)(void *arg), void *arg, void (*wake)(void *ud),
		   void *wake_ud, struct err *e);

static void upload_id(const char *data, size_t len, char hex[65])
{
	static const char tag[] = "crashpulse-test\n";
	struct sha256_ctx h;
	unsigned char dg[SHA256_DIGEST_SIZE];

	sha256_init(&h);
	sha256_update(&h, sizeof tag - 1, (const unsigned char *)tag);
	sha256_update(&h, len, (const unsigned char *)data);
	sha256_digest(&h, sizeof dg, dg);
	for (int i = 0; i < SHA256_DIGEST_SIZE; i++)
		snprintf(hex + 2 * i, 3, "%02x", dg[i]);
}

/* The document of a stored test: its analysis plus id, name, links. */
static json_t *test_doc(const struct db_test *row)
{
	json_t *o = json_loads(row->analysis, 0, NULL);
	char href[120];

	if (!o)
		o = json_object();
	snprintf(href, sizeof href, "/api/v1/tests/%s", row->id);
	json_object_set_new(o, "id", json_string(row->id));
	json_object_set_new(o, "name", json_string(row->name));
	json_object_set_new(o, "format", json_string(row->format));
	json_object_set_new(o, "href", json_string(href));
	json_object_set_new(o, "created_at", api_time_json(row->created_at, 6));
	strncat(href, "/channels/{code}.csv", sizeof href - strlen(href) - 1);
	json_object_set_new(o, "channel_csv", json_string(href));
	return o;
}

/* The query of a POST: name, speed_kmh, vehicle, head. */
static int post_opts(const struct api_req *rq, struct api_resp *rs,
		     struct test_analyze_opts *o, const char **name)
{
	static const char *const allowed[] = {"name", "speed_kmh", "vehicle", "head", NULL};
	const char *sp = api_query(rq, "speed_kmh");
	struct err e;

	memset(o, 0, sizeof(*o));
	o->speed_kmh = NAN;
	o->vehicle_what = "vehicle";
	o->speed_what = "the query parameter speed_kmh";
	if (api_query_only(rq, rs, allowed) < 0)
		return -1;
	*name = api_query(rq, "name");
	o->vehicle = api_query(rq, "vehicle");
	o->head = api_query(rq, "head");
	err_clear(&e);
	if ((o->vehicle && select_check(o->vehicle, "vehicle", &e)) ||
	    (o->head && select_check(o->head, "head", &e))) {
		api_problem(rs, ERR_BAD_INPUT, o->vehicle ? "vehicle" : "head", "%s", e.msg);
		return -1;
	}
	if (sp) {
		char *end;
		o->speed_kmh = strtod(sp, &end);
		if (!*sp || *end || !(o->speed_kmh >= 0 && o->speed_kmh <= 300)) {
			api_problem(rs, ERR_BAD_INPUT, "speed_kmh", "'speed_kmh' must be a number in [0, 300]");
			return -1;
		}
	}
	return 0;
}

static int store(struct db_test *row, struct api_resp *rs, int *inserted)
{
	struct err e;
	struct db *d;

	err_clear(&e);
	if (!(d = db_thread(&e)) || db_test_put(d, row, inserted, &e) < 0) {
		api_problem_err(rs, &e);
		return -1;
	}
	return 0;
}

/* The content types of an upload: CSV, or an archive (sniffed from its
 * bytes; octet-stream: any of them).  Every one needs a CORS preflight
 * from another origin (text/plain, the form types do not). */
static const char *const upload_types[] = {
	"text/csv", "application/zip", "application/x-tar", "application/gzip",
	"application/x-gzip", "application/octet-stream", NULL,
};

static int media_is(const char *ct, const char *type)
{
	size_t n = strlen(type);
	while (*ct == ' ')
		ct++;
	return !strncasecmp(ct, type, n) && (!ct[n] || ct[n] == ';' || ct[n] == ' ');
}

int tests_post_head(const struct api_req *rq, struct api_resp *rs)
{
	struct test_analyze_opts o;
	const char *name, *ct = rq->content_type;

	if (ct && media_is(ct, "application/json")) {
		api_problem(rs, ERR_MEDIA_TYPE, "Content-Type", "a test is a CSV body (text/csv) or a tar "
			    "or zip of an ISO-MME folder, not JSON");
		return -1;
	}
	for (const char *const *t = upload_types; ct && *t; t++)
		if (media_is(ct, *t))
			return post_opts(rq, rs, &o, &name);
	api_problem(rs, ERR_MEDIA_TYPE, "Content-Type", "a test is text/csv, or application/zip, "
		    "application/x-tar, application/gzip (a tar.gz) or application/octet-stream "
		    "of an ISO-MME folder; "
		    "got '%.100s'", ct ? ct : "(none)");
	return -1;
}

/* How many '\n' the n bytes at p hold. */
static long count_lines(const char *p, size_t n)
{
	long k = 0;
	for (const char *c = p, *end = p + n; (c = memchr(c, '\n', (size_t)(end - c))); c++)
		k++;
	return k;
}

/* Lines of an archive's files beyond its samples: the .mme and .chn
 * headers and each channel file's own header lines. */
#define UPLOAD_HEADER_LINES 100000

/* The test an upload holds, read within the upload budgets: the bytes
 * counted as they are unpacked, the samples bounded by the lines before
 * a value is parsed and counted exactly after; a channel code given
 * twice is refused.  0, or -1 with e. */
static int upload_read(const char *data, size_t len, const char **format,
		       struct sig_test *t, struct err *e)
{
	long max_bytes = budget_get(BUDGET_UPLOAD_BYTES);
	long max_samples = budget_get(BUDGET_UPLOAD_SAMPLES);
	long samples = 0;

	if (archive_kind(data, len) != ARCHIVE_NONE) {
		struct archive_limits lim = {(size_t)max_bytes, max_samples + UPLOAD_HEADER_LINES,
					     0, 0, 0};
		*format = "isomme";
		if (archive_read_test_limited(data, len, &lim, t, e) < 0) {
			if (lim.over == ARCHIVE_OVER_BYTES) {
				err_clear(e);
				budget_check(BUDGET_UPLOAD_BYTES, "body", (double)lim.bytes, e);
			} else if (lim.over == ARCHIVE_OVER_LINES) {
				err_clear(e);
				budget_check(BUDGET_UPLOAD_SAMPLES, "body",
					     (double)(lim.lines - UPLOAD_HEADER_LINES), e);
			}
			return -1;
		}
	} else {
		*format = "csv";
		if (!len)
			return err_field(e, ERR_BAD_INPUT, "body", "the body is empty (a CSV test, "
					 "or a tar or zip of an ISO-MME folder)");
		if (budget_check(BUDGET_UPLOAD_BYTES, "body", (double)len, e) < 0)
			return -1;
		/* rows x the separators of the header row bound the samples */
		size_t hl = strcspn(data, "\n");
		long cols = 0;
		for (size_t i = 0; i < hl; i++)
			cols += data[i] == ',' || data[i] == ';' || data[i] == '\t';
		double bound = (double)count_lines(data, len) * (double)(cols ? cols : 1);
		if (bound > (double)max_samples + UPLOAD_HEADER_LINES &&
		    budget_check(BUDGET_UPLOAD_SAMPLES, "body", bound, e) < 0)
			return -1;
		if (csvtest_parse(data, len, "the CSV body", t, e) < 0)
			return -1;
	}
	for (int i = 0; i < t->n_ch; i++)
		samples += t->ch[i].n;
	if (budget_check(BUDGET_UPLOAD_SAMPLES, "body", (double)samples, e) < 0)
		goto bad;
	for (int i = 0; i < t->n_ch; i++)
		for (int j = i + 1; j < t->n_ch; j++)
			if (!strcmp(t->ch[i].code, t->ch[j].code)) {
				err_field(e, ERR_BAD_INPUT, "body", "the channel code '%s' is given "
					  "twice (channels %d and %d): each channel of a test needs "
					  "a code of its own", t->ch[i].code, i + 1, j + 1);
				goto bad;
			}
	return 0;
bad:
	sig_test_release(t);
	sig_test_init(t);
	return -1;
}

/* One request's work, done on an upload worker (or in place): an upload
 * (its body the request's, alive until the request is answered) or a
 * channel read back (id, code, cfc). */
struct upload {
	const char *body;
	size_t len;
	struct test_analyze_opts o;
	char *name, *vehicle, *head;
	char id[80], code[SIG_CODE_LEN + 1];
	long cfc;
	struct api_resp out;
};

static char *dup_or_null(const char *s)
{
	return s ? xstrdup(s) : NULL;
}

static void upload_free(struct upload *u)
{
	api_resp_release(&u->out);
	free(u->name);
	free(u->vehicle);
	free(u->head);
	free(u);
}

/* The decoded channels of a new test, stored beside it: a channel is read
 * back from its row.  A failure is only logged in the answer's absence:
 * the test is stored, and its channels can still be read from the
 * upload. */
static void store_channels(const char *id, const struct sig_test *t)
{
	struct db_test_channel *ch = xcalloc((size_t)(t->n_ch ? t->n_ch : 1), sizeof *ch);
	struct err e;
	struct db *d;

	err_clear(&e);
	for (int i = 0; i < t->n_ch; i++) {
		const struct sig_channel *c = &t->ch[i];
		snprintf(ch[i].code, sizeof ch[i].code, "%s", c->code);
		snprintf(ch[i].raw_unit, sizeof ch[i].raw_unit, "%s", c->raw_unit);
		ch[i].scale = c->scale;
		ch[i].dt_s = c->dt_s;
		ch[i].t0_s = c->t0_s;
		ch[i].n = c->n;
		ch[i].values = c->values;
	}
	if ((d = db_thread(&e)))
		db_test_channels_put(d, id, ch, t->n_ch, &e);
	free(ch);
}

static void upload_work(void *arg)
{
	struct upload *u = arg;
	struct api_resp *rs = &u->out;
	struct sig_test t;
	struct db_test row;
	const char *format = NULL;
	json_t *an = NULL;
	struct err e;
	int inserted = 0;

	err_clear(&e);
	sig_test_init(&t);
	memset(&row, 0, sizeof row);
	u->o.vehicle = u->vehicle;
	u->o.head = u->head;
	if (upload_read(u->body, u->len, &format, &t, &e) ||
	    !(an = test_analyze_json(&t, &u->o, &e))) {
		if (!e.field[0])
			snprintf(e.field, sizeof e.field, "%s", strstr(e.msg, "speed") ? "speed_kmh"
				 : "body");
		api_problem_err(rs, &e);
		goto out;
	}
	upload_id(u->body, u->len, row.id);
	row.name = xstrdup(u->name ? u->name : t.name && *t.name ? t.name : "test");
	row.format = xstrdup(format);
	row.analysis = json_dumps(an, JSON_COMPACT | JSON_SORT_KEYS);
	row.data = (char *)u->body;
	row.data_len = u->len;
	if (store(&row, rs, &inserted) == 0) {
		struct db_test back;
		if (inserted)
			store_channels(row.id, &t);
		struct db *d = db_thread(&e);
		if (d && db_test_get(d, row.id, 0, &back, &e) == 1) {
			json_t *doc = test_doc(&back);
			json_object_set_new(doc, "stored", json_boolean(inserted));
			api_json(rs, inserted ? HTTP_CREATED : HTTP_OK, doc);
			snprintf(rs->location, sizeof rs->location, "/api/v1/tests/%s", row.id);
			db_test_release(&back);
		} else {
			api_problem_err(rs, &e);
		}
	}
	row.data = NULL;
	db_test_release(&row);
out:
	json_decref(an);
	sig_test_release(&t);
}

/* A parked request's answer, on its network thread (api_resp.finish). */
static void work_finish(void *p, struct api_resp *rs)
{
	struct upload *u = p;
	*rs = u->out;
	api_resp_init(&u->out);
	upload_free(u);
}

/* Run work(u) on an upload worker, the request parked meanwhile, when
 * the server has workers and can park; else here. */
static void run_off_network(const struct api_req *rq, struct api_resp *rs,
			    void (*work)(void *arg), struct upload *u)
{
	struct err e;

	err_clear(&e);
	api_resp_init(&u->out);
	if (api_offload && rq->wake) {
		if (api_offload(work, u, rq->wake, rq->wake_ud, &e) < 0) {
			api_problem_err(rs, &e);
			if (e.status == ERR_BUSY)
				rs->retry_after = 1;
			upload_free(u);
			return;
		}
		rs->pending = u;
		rs->finish = work_finish;
		return;
	}
	work(u);
	work_finish(u, rs);
}

void tests_post(const struct api_req *rq, struct api_resp *rs)
{
	struct upload *u;
	const char *name = NULL;

	/* made by the server from the head already; again for any other */
	if (tests_post_head(rq, rs) < 0)
		return;
	u = xcalloc(1, sizeof *u);
	post_opts(rq, rs, &u->o, &name);
	u->body = rq->body;
	u->len = rq->body_len;
	u->name = dup_or_null(name);
	u->vehicle = dup_or_null(u->o.vehicle);
	u->head = dup_or_null(u->o.head);
	run_off_network(rq, rs, upload_work, u);
}

void tests_list(const struct api_req *rq, struct api_resp *rs)
{
	static const char *const allowed[] = {"limit", "offset", NULL};
	long limit, offset, total;
	struct db_test *rows;
	struct err e;
	struct db *d;
	int n;

	err_clear(&e);
	if (api_query_page(rq, rs, allowed, &limit, &offset) < 0)
		return;
	if (!(d = db_thread(&e)) || db_test_list(d, limit, offset, &rows, &n, &total, &e) < 0) {
		api_problem_err(rs, &e);
		return;
	}
	json_t *items = json_array();
	for (int i = 0; i < n; i++) {
		json_t *doc = test_doc(&rows[i]);
		json_object_del(doc, "test");       /* the header stays on the test's page */
		json_array_append_new(items, doc);
	}
	db_test_list_free(rows, n);
	api_page(rs, items, total, limit, offset);
}

/* The stored test of the route's {id}: 1 found (row filled), else rs
 * filled. */
static int load(const struct api_req *rq, struct api_resp *rs, int want_data,
		struct db_test *row)
{
	const char *id = rq->params[0];
	struct err e;
	struct db *d;
	int found;

	err_clear(&e);
	if (!api_is_id(id)) {
		api_problem(rs, ERR_NOT_FOUND, "id", "no test '%s' (ids are 64 hex digits)", id);
		return 0;
	}
	if (!(d = db_thread(&e)) || (found = db_test_get(d, id, want_data, row, &e)) < 0) {
		api_problem_err(rs, &e);
		return 0;
	}
	if (!found)
		api_problem(rs, ERR_NOT_FOUND, "id", "no test '%s'", id);
	return found;
}

void tests_get(const struct api_req *rq, struct api_resp *rs)
{
	struct db_test row;

	if (!load(rq, rs, 0, &row))
		return;
	api_json(rs, HTTP_OK, test_doc(&row));
	snprintf(rs->etag, sizeof rs->etag, "\"%s\"", row.id);
	rs->cache_control = "public, max-age=86400";
	db_test_release(&row);
}

static char *channel_csv(const struct sig_channel *c, const double *y)
{
	struct strbuf sb = STRBUF_INIT;
	struct csv w;
	char head[64];

	csv_init(&w, &sb);
	csv_str(&w, "time_s");
	snprintf(head, sizeof head, "value_%s", c->raw_unit[0] ? c->raw_unit : "1");
	csv_str(&w, head);
	csv_end_row(&w);
	for (int i = 0; i < c->n; i++) {
		csv_num(&w, sig_time(c, i));
		csv_num(&w, y[i] / c->scale);
		csv_end_row(&w);
	}
	return strbuf_detach(&sb, NULL);
}

/* The {code}.csv segment: a 16-character channel code. */
static int channel_code(const char *seg, char code[SIG_CODE_LEN + 1])
{
	size_t n = strlen(seg);
	if (n != SIG_CODE_LEN + 4 || strcmp(seg + SIG_CODE_LEN, ".csv"))
		return -1;
	memcpy(code, seg, SIG_CODE_LEN);
	code[SIG_CODE_LEN] = 0;
	return 0;
}

/* Channel c's CSV (filtered with u->cfc) into u->out. */
static void channel_answer(struct upload *u, const struct sig_channel *c)
{
	struct api_resp *rs = &u->out;
	double *y = xmalloc(sizeof(double) * (size_t)(c->n ? c->n : 1));
	struct err e;

	err_clear(&e);
	if (u->cfc ? j211_filter((int)u->cfc, c->dt_s, c->values, c->n, y, &e)
		: (memcpy(y, c->values, sizeof(double) * (size_t)c->n), 0)) {
		snprintf(e.field, sizeof e.field, "cfc");
		api_problem_err(rs, &e);
	} else {
		char *csv = channel_csv(c, y);
		api_text(rs, HTTP_OK, "text/csv; charset=utf-8", csv, strlen(csv));
	}
	free(y);
}

/* The channel from its stored row: 1 answered, 0 to be read from the
 * upload (a selector with '?', a test stored before channels were kept). */
static int channel_stored(struct db *d, struct upload *u)
{
	struct db_test_channel ch;
	struct sig_channel c;
	struct err e;
	int any, found;

	err_clear(&e);
	for (const char *p = u->code; *p; p++)
		if (*p == '?' || (*p >= 'a' && *p <= 'z'))
			return 0;
	found = db_test_channel_get(d, u->id, u->code, &ch, &any, &e);
	if (found < 0) {
		api_problem_err(&u->out, &e);
		return 1;
	}
	if (!found && !any)
		return 0;
	if (!found) {
		api_problem(&u->out, ERR_NOT_FOUND, "code", "'code' %s matches no channel of the test",
			    u->code);
		return 1;
	}
	memset(&c, 0, sizeof c);
	snprintf(c.code, sizeof c.code, "%s", ch.code);
	snprintf(c.raw_unit, sizeof c.raw_unit, "%s", ch.raw_unit);
	c.scale = ch.scale;
	c.dt_s = ch.dt_s;
	c.t0_s = ch.t0_s;
	c.n = ch.n;
	c.values = ch.values;
	channel_answer(u, &c);
	free(ch.values);
	return 1;
}

static void channel_work(void *arg)
{
	struct upload *u = arg;
	struct api_resp *rs = &u->out;
	struct db_test row;
	struct sig_test t;
	const char *format;
	struct err e;
	struct db *d;
	int i, found;

	err_clear(&e);
	if ((d = db_thread(&e)) && channel_stored(d, u))
		return;
	if (!d || (found = db_test_get(d, u->id, 1, &row, &e)) < 0) {
		api_problem_err(rs, &e);
		return;
	}
	if (!found) {
		api_problem(rs, ERR_NOT_FOUND, "id", "no test '%s'", u->id);
		return;
	}
	sig_test_init(&t);
	if (upload_read(row.data, row.data_len, &format, &t, &e) ||
	    (i = select_one(&t, u->code, "code", &e)) < 0) {
		e.status = e.status == ERR_BAD_INPUT ? ERR_NOT_FOUND : e.status;
		snprintf(e.field, sizeof e.field, "code");
		api_problem_err(rs, &e);
	} else {
		channel_answer(u, &t.ch[i]);
	}
	sig_test_release(&t);
	db_test_release(&row);
}

void tests_channel_csv(const struct api_req *rq, struct api_resp *rs)
{
	static const char *const allowed[] = {"cfc", NULL};
	char code[SIG_CODE_LEN + 1];
	long cfc;

	if (api_query_only(rq, rs, allowed) < 0 ||
	    api_query_long(rq, rs, "cfc", 0, 0, 1000, &cfc) < 0)
		return;
	if (cfc && !j211_valid_cfc((int)cfc)) {
		api_problem(rs, ERR_BAD_INPUT, "cfc", "'cfc' must be 60, 180, 600 or 1000 (0: unfiltered)");
		return;
	}
	if (channel_code(rq->params[1], code) < 0) {
		api_problem(rs, ERR_NOT_FOUND, "code", "a channel is named CODE.csv, CODE its 16-character "
			    "ISO-MME code");
		return;
	}
	if (!api_is_id(rq->params[0])) {
		api_problem(rs, ERR_NOT_FOUND, "id", "no test '%s' (ids are 64 hex digits)", rq->params[0]);
		return;
	}
	/* the stored upload is read again, within the upload budgets, on an
	 * upload worker: never on a network thread */
	struct upload *u = xcalloc(1, sizeof *u);
	snprintf(u->id, sizeof u->id, "%s", rq->params[0]);
	memcpy(u->code, code, sizeof code);
	u->cfc = cfc;
	run_off_network(rq, rs, channel_work, u);
}

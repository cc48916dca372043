/*
 * This file contains the /api/v1/tests handlers: a measured crash test
 * uploaded (a CSV body, or a tar or zip of an ISO-MME folder), analysed
 * (SPEC 9) and stored content-addressed (the id is the SHA-256 of the
 * upload, so the same file twice is one test); listed, read back with its
 * figures, and each channel as CSV, raw or filtered by a CFC class.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <nettle/sha2.h>
#include "api.h"
#include "test_json.h"
#include "../study/testref.h"
#include "../common/csv.h"
#include "../db/db.h"
#include "../signal/archive.h"
#include "../signal/csvtest.h"
#include "../signal/j211.h"
#include "../signal/select.h"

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
		api_problem(rs, 400, o->vehicle ? "vehicle" : "head", "%s", e.msg);
		return -1;
	}
	if (sp) {
		char *end;
		o->speed_kmh = strtod(sp, &end);
		if (!*sp || *end || !(o->speed_kmh >= 0 && o->speed_kmh <= 300)) {
			api_problem(rs, 400, "speed_kmh", "'speed_kmh' must be a number in [0, 300]");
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

void tests_post(const struct api_req *rq, struct api_resp *rs)
{
	struct test_analyze_opts o;
	struct sig_test t;
	struct db_test row;
	const char *name = NULL, *format = NULL;
	json_t *an = NULL;
	struct err e;
	int inserted = 0;

	err_clear(&e);
	sig_test_init(&t);
	memset(&row, 0, sizeof row);
	if (rq->content_type && !strncmp(rq->content_type, "application/json", 16)) {
		api_problem(rs, 415, "Content-Type", "a test is a CSV body (text/csv) or a tar "
			    "or zip of an ISO-MME folder, not JSON");
		return;
	}
	if (post_opts(rq, rs, &o, &name) < 0)
		return;
	if (test_read_upload(rq->body, rq->body_len, &format, &t, &e) ||
	    !(an = test_analyze_json(&t, &o, &e))) {
		if (!e.field[0])
			snprintf(e.field, sizeof e.field, "%s", strstr(e.msg, "speed") ? "speed_kmh"
				 : "body");
		api_problem_err(rs, &e);
		goto out;
	}
	upload_id(rq->body, rq->body_len, row.id);
	row.name = xstrdup(name ? name : t.name && *t.name ? t.name : "test");
	row.format = xstrdup(format);
	row.analysis = json_dumps(an, JSON_COMPACT | JSON_SORT_KEYS);
	row.data = (char *)rq->body;
	row.data_len = rq->body_len;
	if (store(&row, rs, &inserted) == 0) {
		struct db_test back;
		struct db *d = db_thread(&e);
		if (d && db_test_get(d, row.id, 0, &back, &e) == 1) {
			json_t *doc = test_doc(&back);
			json_object_set_new(doc, "stored", json_boolean(inserted));
			api_json(rs, inserted ? 201 : 200, doc);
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
		api_problem(rs, 404, "id", "no test '%s' (ids are 64 hex digits)", id);
		return 0;
	}
	if (!(d = db_thread(&e)) || (found = db_test_get(d, id, want_data, row, &e)) < 0) {
		api_problem_err(rs, &e);
		return 0;
	}
	if (!found)
		api_problem(rs, 404, "id", "no test '%s'", id);
	return found;
}

void tests_get(const struct api_req *rq, struct api_resp *rs)
{
	struct db_test row;

	if (!load(rq, rs, 0, &row))
		return;
	api_json(rs, 200, test_doc(&row));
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

void tests_channel_csv(const struct api_req *rq, struct api_resp *rs)
{
	static const char *const allowed[] = {"cfc", NULL};
	struct db_test row;
	struct sig_test t;
	char code[SIG_CODE_LEN + 1];
	const char *format;
	long cfc;
	struct err e;
	int i;

	err_clear(&e);
	if (api_query_only(rq, rs, allowed) < 0 ||
	    api_query_long(rq, rs, "cfc", 0, 0, 1000, &cfc) < 0)
		return;
	if (cfc && !j211_valid_cfc((int)cfc)) {
		api_problem(rs, 400, "cfc", "'cfc' must be 60, 180, 600 or 1000 (0: unfiltered)");
		return;
	}
	if (channel_code(rq->params[1], code) < 0) {
		api_problem(rs, 404, "code", "a channel is named CODE.csv, CODE its 16-character "
			    "ISO-MME code");
		return;
	}
	if (!load(rq, rs, 1, &row))
		return;
	sig_test_init(&t);
	if (test_read_upload(row.data, row.data_len, &format, &t, &e) ||
	    (i = select_one(&t, code, "code", &e)) < 0) {
		e.status = e.status == ERR_BAD_INPUT ? 404 : e.status;
		snprintf(e.field, sizeof e.field, "code");
		api_problem_err(rs, &e);
	} else {
		double *y = xmalloc(sizeof(double) * (size_t)(t.ch[i].n ? t.ch[i].n : 1));
		if (cfc ? j211_filter((int)cfc, t.ch[i].dt_s, t.ch[i].values, t.ch[i].n, y, &e)
			: (memcpy(y, t.ch[i].values, sizeof(double) * (size_t)t.ch[i].n), 0)) {
			snprintf(e.field, sizeof e.field, "cfc");
			api_problem_err(rs, &e);
		} else {
			char *csv = channel_csv(&t.ch[i], y);
			api_text(rs, 200, "text/csv; charset=utf-8", csv, strlen(csv));
		}
		free(y);
	}
	sig_test_release(&t);
	db_test_release(&row);
}

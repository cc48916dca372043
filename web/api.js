// api.js - the only module that talks HTTP (one fetch, call()).  Every
// call goes to this page's own origin (relative URLs); errors become
// ApiError carrying the RFC 9457 problem document so views can show
// `detail` next to `field`.  The shapes are the daemon's encoders', read
// as they are (api/*.c), never guessed.
import { setMetricCatalogue, setScenarioFields, setFaces } from './result.js';

export class ApiError extends Error {
	constructor(status, problem) {
		const p = problem || {};
		super(p.detail || p.title || `HTTP ${status}`);
		this.status = status;
		this.problem = p;
		this.field = p.field || null;
	}
}

// The one fetch of the views: METHOD url with a body (an object sent as
// JSON, or a File / text sent as `type`) and the Accept type.  A 4xx or
// 5xx becomes an ApiError with the problem document; a network error an
// ApiError with status 0.  Returns {status, location, text, res}.
async function call(method, url, { body, type, accept = 'application/json' } = {}) {
	const init = { method, headers: { Accept: accept } };
	if (body !== undefined) {
		const raw = type !== undefined;
		init.headers['Content-Type'] = raw ? type : 'application/json';
		init.body = raw ? body : JSON.stringify(body);
	}
	let res;
	try {
		res = await fetch(url, init);
	} catch (e) {
		throw new ApiError(0, { title: 'network error', detail: `cannot reach the daemon: ${e.message}` });
	}
	const text = await res.text();
	if (!res.ok) {
		let doc = null;
		try { doc = text ? JSON.parse(text) : null; } catch { doc = null; }
		throw new ApiError(res.status, doc || { title: res.statusText, detail: text.slice(0, 300) });
	}
	return { status: res.status, location: res.headers.get('Location'), text, res };
}

// A JSON answer: {status, location, body}.
async function request(method, url, body) {
	const r = await call(method, url, { body });
	return { status: r.status, location: r.location, body: r.text ? JSON.parse(r.text) : null };
}

// A raw body (a File or text) with its own content type; the answer is
// JSON (a test document) or a problem.
async function upload(url, body, type) {
	const r = await call('POST', url, { body, type });
	return { status: r.status, body: r.text ? JSON.parse(r.text) : null };
}

// A CSV answer as its columns: {header: [...], cols: [[...], ...]}.
async function csv(url) {
	const { text } = await call('GET', url, { accept: 'text/csv' });
	const lines = text.split(/\r?\n/).filter(l => l !== '');
	const header = (lines.shift() || '').split(',');
	const cols = header.map(() => new Array(lines.length));
	lines.forEach((l, i) => l.split(',').forEach((v, k) => { if (k < cols.length) cols[k][i] = +v; }));
	return { header, cols };
}

let modelsCache = null;

export const api = {
	// GET /api/v1/models (api/result.c models_encode): {models: [{id,
	// title, doc, version, vehicle_mass_kg, masses, elements: [{name, doc,
	// addon}], flags, params, design: [{name, unit, doc, default, min,
	// max}], metric_notes}], metrics, scenario_fields, load_case_faces:
	// [{name, doc, force_deflection_n, unloading_slope_n_per_m, mass_kg}],
	// version}; the models here, the metric list and faces to result.js.
	async models() {
		if (!modelsCache) {
			const r = await request('GET', '/api/v1/models');
			modelsCache = r.body.models;
			setMetricCatalogue(r.body.metrics);
			setScenarioFields(r.body.scenario_fields);
			setFaces(r.body.load_case_faces);
		}
		return modelsCache;
	},
	// GET /healthz: true when the daemon answers 200.
	async health() {
		return (await call('GET', '/healthz')).status === 200;
	},
	async simulate(scenario) {
		// stored with source "web" (the Results list shows who ran what)
		const r = await request('POST', '/api/v1/simulations?source=web', scenario);
		return r.body;
	},
	async simulation(id) {
		return (await request('GET', `/api/v1/simulations/${encodeURIComponent(id)}`)).body;
	},
	async simulations(query) {
		const q = new URLSearchParams();
		for (const [k, v] of Object.entries(query)) if (v !== '' && v != null) q.set(k, v);
		return (await request('GET', `/api/v1/simulations?${q}`)).body;
	},
	// POST a job (server/jobs_api.c job_post): 202 with the job document
	// ({id, kind, status, href, progress, ...}) and its Location, or 200
	// with the finished job of the same problem (its "result" too).
	// Returns {status, job: the id, location, body: the job document}.
	async submit(kind, problem) {
		const r = await request('POST', `/api/v1/${kind}`, problem);
		return { status: r.status, job: r.body.id, location: r.location, body: r.body };
	},
	async job(id) {
		return (await request('GET', `/api/v1/jobs/${encodeURIComponent(id)}`)).body;
	},
	// POST /api/v1/jobs/{id}/predict (api/surrogate_predict.c): a finished
	// study's kriging or RBF surface at points; body {metric, points:
	// [{VAR: value}], iteration?}, answer {metric, surface, iteration?,
	// points, mean: [...], sd?: [...]}.
	async predict(id, body) {
		return (await request('POST', `/api/v1/jobs/${encodeURIComponent(id)}/predict`, body)).body;
	},
	async cancel(id) {
		return (await request('DELETE', `/api/v1/jobs/${encodeURIComponent(id)}`)).body;
	},
	// Measured tests: upload (body a File or text, query {name, speed_kmh,
	// vehicle, head}), the paged list, one test, one channel's CSV.
	async uploadTest(body, type, query) {
		const q = new URLSearchParams();
		for (const [k, v] of Object.entries(query || {})) if (v !== '' && v != null) q.set(k, v);
		return upload(`/api/v1/tests${q.toString() ? '?' + q : ''}`, body, type);
	},
	async tests(limit = 200) {
		return (await request('GET', `/api/v1/tests?limit=${limit}`)).body;
	},
	async test(id) {
		return (await request('GET', `/api/v1/tests/${encodeURIComponent(id)}`)).body;
	},
	// {t_s, values, unit} of one channel, raw (cfc 0) or filtered
	async testChannel(id, code, cfc) {
		const r = await csv(`/api/v1/tests/${encodeURIComponent(id)}/channels/${encodeURIComponent(code)}.csv?cfc=${cfc}`);
		return { t_s: r.cols[0] || [], values: r.cols[1] || [], unit: (r.header[1] || '').replace(/^value_/, '') };
	},
};

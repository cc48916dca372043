// api.js - the only module that talks HTTP.  Every call goes to this
// page's own origin (relative URLs); errors become ApiError carrying the
// RFC 9457 problem document so views can show `detail` next to `field`.
import { setMetricCatalogue } from './result.js';

export class ApiError extends Error {
	constructor(status, problem) {
		const p = problem || {};
		super(p.detail || p.title || `HTTP ${status}`);
		this.status = status;
		this.problem = p;
		this.field = p.field || null;
	}
}

async function request(method, url, body) {
	const init = { method, headers: { Accept: 'application/json' } };
	if (body !== undefined) {
		init.headers['Content-Type'] = 'application/json';
		init.body = JSON.stringify(body);
	}
	let res;
	try {
		res = await fetch(url, init);
	} catch (e) {
		throw new ApiError(0, { title: 'network error', detail: `cannot reach the daemon: ${e.message}` });
	}
	const text = await res.text();
	let doc = null;
	if (text) {
		try { doc = JSON.parse(text); } catch { doc = null; }
	}
	if (!res.ok) throw new ApiError(res.status, doc || { title: res.statusText, detail: text.slice(0, 300) });
	return { status: res.status, location: res.headers.get('Location'), body: doc };
}

// A raw body (a File or text) with its own content type; the answer is
// JSON (a test document) or a problem.
async function upload(url, body, type) {
	let res;
	try {
		res = await fetch(url, { method: 'POST', headers: { Accept: 'application/json', 'Content-Type': type }, body });
	} catch (e) {
		throw new ApiError(0, { title: 'network error', detail: `cannot reach the daemon: ${e.message}` });
	}
	const text = await res.text();
	let doc = null;
	try { doc = text ? JSON.parse(text) : null; } catch { doc = null; }
	if (!res.ok) throw new ApiError(res.status, doc || { title: res.statusText, detail: text.slice(0, 300) });
	return { status: res.status, body: doc };
}

// A CSV answer as its columns: {header: [...], cols: [[...], ...]}.
async function csv(url) {
	let res;
	try {
		res = await fetch(url, { headers: { Accept: 'text/csv' } });
	} catch (e) {
		throw new ApiError(0, { title: 'network error', detail: `cannot reach the daemon: ${e.message}` });
	}
	const text = await res.text();
	if (!res.ok) {
		let doc = null;
		try { doc = JSON.parse(text); } catch { doc = null; }
		throw new ApiError(res.status, doc || { title: res.statusText, detail: text.slice(0, 300) });
	}
	const lines = text.split(/\r?\n/).filter(l => l !== '');
	const header = (lines.shift() || '').split(',');
	const cols = header.map(() => new Array(lines.length));
	lines.forEach((l, i) => l.split(',').forEach((v, k) => { if (k < cols.length) cols[k][i] = +v; }));
	return { header, cols };
}

let modelsCache = null;

export const api = {
	// [{id, title, doc, params: [...], design: [...]}] whatever the envelope;
	// the metric list beside them goes to result.js.
	async models() {
		if (!modelsCache) {
			const r = await request('GET', '/api/v1/models');
			modelsCache = normaliseModels(r.body);
			setMetricCatalogue(r.body && r.body.metrics);
		}
		return modelsCache;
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
	// POST a job; returns {job: id or null, location, result (when the
	// daemon answered 200 with a stored result)}.
	async submit(kind, problem) {
		const r = await request('POST', `/api/v1/${kind}`, problem);
		const loc = r.location || (r.body && r.body.location) || null;
		let id = r.body && (r.body.job_id || (r.body.job && r.body.job.id) || r.body.id) || null;
		if (loc) id = loc.replace(/\/+$/, '').split('/').pop();
		return { status: r.status, job: id, location: loc, body: r.body };
	},
	async job(id) {
		return (await request('GET', `/api/v1/jobs/${encodeURIComponent(id)}`)).body;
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

// The models resource as a list; params and design factors as arrays of
// {name, unit, default, min, max, doc}.
export function normaliseModels(body) {
	let list = body;
	if (list && !Array.isArray(list)) list = list.models || list.items || Object.entries(list).map(([id, m]) => ({ id, ...m }));
	return (list || []).map(m => ({
		...m,
		id: m.id || m.name,
		params: asArray(m.params || m.parameters),
		design: asArray(m.design || m.design_factors),
	}));
}

function asArray(x) {
	if (!x) return [];
	if (Array.isArray(x)) return x;
	return Object.entries(x).map(([name, p]) => ({ name, ...p }));
}

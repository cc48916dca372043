// study_cards.js - the cards of the Studies view that read a study's
// verification: the warnings where the surfaces are not to be believed,
// predicted vs verified per verified point (per iteration for a
// sequential study, coloured by iteration), the iterations with their
// regions, and a 1-D cut through the optimum with the surface's ±2 sd
// band (kriging).  The shapes are api/surrogate.c's: a sequential result
// has "iterations" [{iteration, region, design, responses, fit, best,
// design_change, objective_change, evaluations}], "best_iteration",
// "stop"; a kriging or RBF fit a "prediction" (surface.js).  Figures
// read by unit (ui.js fmtUnit, result.js fmtMetric): a metric by its
// table's unit, a design factor by its own, errors and changes in %.
import { h, fmt, fmtUnit } from './ui.js';
import { scatter } from './scatter.js';
import { cutPlot, surfaceOf } from './surface.js';
import { SERIES, ROLE, INK } from './palette.js';
import { metricLabel, fmtMetric, metricUnitShown } from './result.js';

// A fitted response's value by its metric's unit ("hic15@frontal": hic15's;
// a fraction in %, said).
const fm = (m, v) => {
	const base = m.split('@')[0], t = fmtMetric(base, v);
	return v != null && Number.isFinite(v) && metricUnitShown(base) === '%' ? `${t} %` : t;
};
const fpct = v => (v == null ? '—' : `${fmtUnit(v, '%')} %`);

// The stage the surfaces belong to: a sequential study's best iteration
// (its design, fit and region), else the study itself.
export function stageOf(r) {
	if (r.strategy !== 'sequential' || !Array.isArray(r.iterations) || !r.iterations.length) return r;
	return r.iterations.find(it => it.iteration === r.best_iteration) || r.iterations[r.iterations.length - 1];
}

function table(head, rows, id) {
	return h('table', { class: 'list', id },
		h('thead', {}, h('tr', {}, head.map(c => h('th', {}, c)))),
		h('tbody', {}, rows));
}

// The study's warnings, prominent; the box hidden when there are none.
export function warningsCard(box, r) {
	const w = Array.isArray(r.warnings) ? r.warnings : [];
	box.hidden = !w.length;
	box.replaceChildren(...(w.length ? [h('div', { class: 'banner warn', id: 'studies-warnings', role: 'alert' },
		`${w.length} warning${w.length > 1 ? 's' : ''}: where the surfaces are not to be believed`,
		h('ul', { class: 'wlist' }, w.map(t => h('li', {}, t))))] : []));
}

// Every verified point: {label, group (the colour's index), p (a point
// with design, predicted, metrics, feasible), fit (the surfaces it was
// predicted on, for its sd; null when not at the fit's optimum),
// dropped (a front point another verified run dominates)}.
export function verifiedPoints(r) {
	if (r.strategy === 'sequential' && Array.isArray(r.iterations))
		return r.iterations.filter(it => it.best && it.best.metrics)
			.map(it => ({ label: `iteration ${it.iteration}`, group: it.iteration - 1, p: it.best, fit: it.fit, best: it.iteration === r.best_iteration }));
	const out = [];
	if (r.front) r.front.forEach((p, i) => out.push({ label: `#${i}`, group: 0, p, fit: i === 0 ? r.fit : null }));
	else if (r.best) out.push({ label: 'optimum', group: 0, p: r.best, fit: r.fit });
	(r.front_dropped || []).forEach((p, i) => out.push({ label: `dropped #${i}`, group: 0, p, fit: null, dropped: true }));
	return out.filter(v => v.p.metrics);
}

// Kriging's deviation of the prediction at the point (its fit's
// optimum), or null.
function sdAt(v, m) {
	const pr = v.fit && v.fit[m] && v.fit[m].prediction;
	return pr && Number.isFinite(pr.at_sd) ? pr.at_sd : null;
}

const pct = (pred, ver) => (ver != null && ver !== 0 && pred != null ? 100 * (pred - ver) / Math.abs(ver) : null);

// The table the plot replaces, collapsed: every point's predicted and
// verified value of each fitted metric.
function compareTable(pts) {
	const rows = [];
	pts.forEach((v, i) => {
		for (const [m, pred] of Object.entries(v.p.predicted || {})) {
			const ver = v.p.metrics ? v.p.metrics[m] : null, err = pct(pred, ver);
			rows.push(h('tr', { dataset: { metric: m, point: String(i) } }, h('td', {}, pts.length > 1 ? `${v.label} ${m}` : m),
				h('td', { class: 'num pred' }, fm(m, pred)), h('td', { class: 'num ver' }, ver == null ? '—' : fm(m, ver)),
				h('td', { class: 'num err' }, fpct(err))));
		}
	});
	return table(['metric', 'predicted', 'verified', 'surface error'], rows, 'studies-compare');
}

function pvvSets(pts, m, sequential) {
	const groups = new Map();
	for (const v of pts) {
		const key = v.dropped ? 'dropped' : sequential ? v.label : 'verified';
		if (!groups.has(key)) groups.set(key, { label: key, color: sequential ? SERIES[v.group % SERIES.length] : ROLE.pareto, line: false, points: [] });
		const sd = sdAt(v, m);
		groups.get(key).points.push({ x: v.p.metrics[m], y: v.p.predicted[m], yErr: sd == null ? null : 2 * sd, hollow: v.dropped || v.p.feasible === false, v });
	}
	return [...groups.values()];
}

function pvvLegend(sets, m) {
	return sets.map(set => h('div', { class: 'pvv-item', dataset: { set: set.label } },
		h('span', { class: 'swatch', style: { background: set.color } }),
		set.points.length === 1 ? (() => {
			const q = set.points[0], e = pct(q.y, q.x);
			return `${set.label}${q.v.best ? ' (the answer)' : ''}: predicted ${fm(m, q.y)}${q.yErr != null ? ` ± ${fm(m, q.yErr)} (2 sd)` : ''}, verified ${fm(m, q.x)}${e == null ? '' : ` (${fpct(e)})`}${q.hollow ? ', infeasible' : ''}`;
		})() : `${set.label}: ${set.points.length} points`));
}

// A sequential study's surface error (predicted − verified) against the
// iteration, ±2 sd whiskers, the zero line: how the surfaces closed in.
function errorByIteration(el, sets, m) {
	const n = sets.length;
	const zero = { label: 'no error', color: INK.axis, dots: false, points: [{ x: 0.5, y: 0 }, { x: n + 0.5, y: 0 }] };
	const pts = sets.map((set, k) => ({ ...set, points: set.points.map(q => ({ x: k + 1, y: q.y - q.x, yErr: q.yErr, hollow: q.hollow })) }));
	const ys = pts.flatMap(set => set.points.flatMap(q => [q.y - (q.yErr || 0), q.y + (q.yErr || 0)])).filter(Number.isFinite).concat(0);
	const lo = Math.min(...ys), hi = Math.max(...ys), pad = (hi - lo) * 0.08 || 1;
	scatter(el, [zero, ...pts], { xLabel: 'iteration', yLabel: `predicted − verified ${metricLabel(m)}`, xDomain: [0.5, n + 0.5],
		yDomain: [lo - pad, hi + pad], xTicks: Array.from({ length: n }, (_, k) => k + 1), height: 240 });
}

// Predicted (up) against verified (across) for one metric, the line
// predicted = verified, ±2 sd whiskers where kriging gives one.
export function pvvCard(box, r) {
	const pts = verifiedPoints(r), seq = r.strategy === 'sequential';
	const mets = pts.length ? Object.keys(pts[0].p.predicted || {}) : [];
	const sel = h('select', { id: 'studies-pvv-metric' }, mets.map(m => h('option', { value: m }, metricLabel(m))));
	const plot = h('div', { id: 'studies-pvv', class: 'scatter-box' }), legend = h('div', { id: 'studies-pvv-legend', class: 'pvv-legend' });
	const byIter = seq ? h('div', { id: 'studies-pvv-iter', class: 'scatter-box' }) : '';
	const draw = () => {
		const m = sel.value, sets = pvvSets(pts, m, seq);
		const vals = sets.flatMap(s => s.points.flatMap(q => [q.x, q.y - (q.yErr || 0), q.y + (q.yErr || 0)])).filter(Number.isFinite);
		let lo = Math.min(...vals), hi = Math.max(...vals);
		const pad = Math.max((hi - lo) * 0.08, Math.abs(hi + lo) / 2 * 1e-4) || 1;
		lo -= pad; hi += pad;
		const diag = { label: 'predicted = verified', color: INK.axis, dots: false, points: [{ x: lo, y: lo }, { x: hi, y: hi }] };
		scatter(plot, [diag, ...sets], { xLabel: `verified ${metricLabel(m)}`, yLabel: `predicted ${metricLabel(m)}`, xDomain: [lo, hi], yDomain: [lo, hi], height: 340 });
		legend.replaceChildren(...pvvLegend(sets, m));
		if (seq) errorByIteration(byIter, sets, m);
	};
	sel.addEventListener('change', draw);
	box.replaceChildren(h('div', { class: 'filter-row' }, h('label', {}, 'metric ', sel)), plot, legend, byIter,
		h('p', { class: 'sub' }, seq ? 'each iteration\'s optimum on its surfaces against its verification run; whiskers ±2 sd (kriging); on the line the surface was right'
			: 'the optimum (or each front point) on the surfaces against its verification run; whiskers ±2 sd (kriging); hollow: infeasible or dropped'),
		h('details', { id: 'studies-compare-box' }, h('summary', {}, 'as a table'), compareTable(pts)));
	if (!pts.length) { plot.replaceChildren(h('p', { class: 'sub' }, 'no verified point')); return; }
	draw();
}

const regionText = (reg, vars, fv) => vars.map(v => `${v} ${fv(v, reg[v][0])}–${fv(v, reg[v][1])}`).join(', ');

// A sequential study's iterations: the region each designed in, how far
// its verified optimum moved, its objective predicted and verified.
// fmtVar(v, x): a design factor's value by its unit.
export function iterationsCard(box, r, objective, fmtVar = (v, x) => fmt(x, 4)) {
	if (r.strategy !== 'sequential') { box.hidden = true; return; }
	box.hidden = false;
	const vars = Object.keys((r.iterations[0] || {}).region || {});
	const rows = r.iterations.map(it => {
		const b = it.best || {};
		return h('tr', { class: it.iteration === r.best_iteration ? 'best' : '', dataset: { iteration: String(it.iteration) } },
			h('td', { class: 'num' }, String(it.iteration)), h('td', { class: 'design region' }, regionText(it.region, vars, fmtVar)),
			h('td', { class: 'num pred' }, fm(objective, (b.predicted || {})[objective])), h('td', { class: 'num ver' }, fm(objective, (b.metrics || {})[objective])),
			h('td', {}, b.feasible ? 'yes' : 'no'),
			h('td', { class: 'num moved' }, fpct(it.design_change == null ? null : 100 * it.design_change)),
			h('td', { class: 'num changed' }, fpct(it.objective_change == null ? null : 100 * it.objective_change)),
			h('td', { class: 'num' }, String(it.evaluations)));
	});
	box.replaceChildren(h('h3', {}, 'Iterations', h('span', { class: 'sub' }, `the region each designed in; stopped: ${r.stop || '—'}`)),
		h('div', { class: 'table-wrap' }, table(['#', 'region', `${objective} predicted`, `${objective} verified`, 'feasible', 'design moved', 'objective changed', 'runs'], rows, 'studies-iterations')));
}

// The cut of metric m's surface along v through the optimum: the
// daemon's for kriging and RBF, evaluated here for a polynomial.
function cutOf(ctx, stage, m, v) {
	const fit = stage.fit[m], pr = fit.prediction;
	if (pr) {
		const c = pr.cuts[v];
		return { x: c.x, mean: c.mean, sd: c.sd || null, at: pr.at[v], atMean: pr.at_mean };
	}
	const f = surfaceOf(fit, ctx.vars, ctx.bounds), [lo, hi] = ctx.bounds[v], n = 41;
	const opt = ctx.optimum || Object.fromEntries(ctx.vars.map(k => [k, (ctx.bounds[k][0] + ctx.bounds[k][1]) / 2]));
	const x = Array.from({ length: n }, (_, i) => lo + (hi - lo) * i / (n - 1));
	return { x, mean: x.map(t => f({ ...opt, [v]: t })), sd: null, at: opt[v], atMean: f(opt) };
}

// ctx: the Studies view's context ({vars, bounds, optimum, label}).
export function cutCard(box, ctx, stage, verified) {
	const mets = Object.keys(stage.fit);
	const met = h('select', { id: 'studies-cut-metric' }, mets.map(m => h('option', { value: m }, metricLabel(m))));
	const ax = h('select', { id: 'studies-cut-var' }, ctx.vars.map(v => h('option', { value: v }, ctx.label(v))));
	const plot = h('div', { id: 'studies-cut' }), note = h('p', { class: 'sub', id: 'studies-cut-note' });
	const draw = () => {
		const m = met.value, v = ax.value, fit = stage.fit[m];
		let c;
		try { c = cutOf(ctx, stage, m, v); } catch (e) { plot.replaceChildren(h('div', { class: 'banner bad' }, e.message)); return; }
		const ver = verified && verified.metrics ? verified.metrics[m] : null;
		const rest = ctx.vars.filter(k => k !== v).map(k => `${k} ${ctx.fmtVar(k, (fit.prediction ? fit.prediction.at : ctx.optimum || {})[k])}`).join(', ');
		cutPlot(plot, { ...c, verified: ver, xLabel: ctx.label(v), valueLabel: metricLabel(m),
			title: `${metricLabel(m)} along ${v}${rest ? ` at ${rest}` : ''}` });
		note.textContent = c.sd ? `the ${fit.surface || 'kriging'} prediction with its ±2 sd band; the cross its optimum, the dot the verified run`
			: `the ${fit.surface || 'polynomial'} surface (it gives no prediction deviation: no band); the cross its optimum, the dot the verified run`;
	};
	for (const el of [met, ax]) el.addEventListener('change', draw);
	box.replaceChildren(h('div', { class: 'filter-row' }, h('label', {}, 'metric ', met), h('label', {}, ' along ', ax)), plot, note);
	if (mets.length) draw();
}

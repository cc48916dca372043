// rob_plots.js - the SVG plots of the Robustness view: a histogram of a
// metric's samples (limits dashed, the mean and the 5 %/95 % quantiles
// marked), the exceedance probabilities with their 95 % intervals, and
// the Sobol' first- and total-order indices with their bootstrap
// intervals.
import { svg as s } from './svg.js';
import { ticks } from './ticks.js';
import { INK, ROLE, SERIES } from './palette.js';
import { fmt } from './ui.js';

function text(parent, x, y, str, attrs) {
	const t = s('text', { x, y, 'font-size': 11, fill: INK.muted, ...attrs }, parent);
	t.textContent = str;
	return t;
}

// The bins of values (nulls left out): k = ceil(sqrt(n)) in [8, 40],
// equal widths over [min, max].  {edges (k + 1), counts (k), n}.
export function bins(values) {
	const v = values.filter(Number.isFinite);
	if (!v.length) return { edges: [], counts: [], n: 0 };
	let lo = Math.min(...v), hi = Math.max(...v);
	if (!(hi > lo)) { const d = Math.abs(lo) * 0.01 || 1; lo -= d; hi += d; }
	const k = Math.max(8, Math.min(40, Math.ceil(Math.sqrt(v.length))));
	const counts = new Array(k).fill(0);
	for (const x of v) counts[Math.min(k - 1, Math.floor((x - lo) / (hi - lo) * k))]++;
	return { edges: Array.from({ length: k + 1 }, (_, i) => lo + (hi - lo) * i / k), counts, n: v.length };
}

// el: container; values: the samples; o {label, stats ({mean, std,
// quantiles}), limits ([{max}]), surface (the surface predicting them,
// '' for the model's runs), fmt (a value for reading: by its unit)}.  Sets el.dataset.n, .bins, .counts.
export function robHistogram(el, values, o) {
	el.replaceChildren();
	const W = 440, H = 230, m = { l: 46, r: 12, t: 24, b: 40 };
	const b = bins(values), f = o.fmt || fmt;
	const svg = s('svg', { width: W, height: H, viewBox: `0 0 ${W} ${H}`, class: 'rob-hist-svg', role: 'img', 'aria-label': `histogram of ${o.label}`, 'font-family': 'system-ui, sans-serif' }, el);
	text(svg, m.l, 14, `${o.label}: ${b.n} samples${o.surface ? ` on the ${o.surface} surface` : ''}`, { 'font-weight': 600, fill: INK.text, 'font-size': 12 });
	if (!b.n) return svg;
	const lims = (o.limits || []).map(l => l.max).filter(Number.isFinite);
	const x0 = Math.min(b.edges[0], ...lims), x1 = Math.max(b.edges[b.edges.length - 1], ...lims);
	const top = Math.max(...b.counts);
	const px = v => m.l + (v - x0) / (x1 - x0) * (W - m.l - m.r), py = c => H - m.b - c / top * (H - m.t - m.b);
	for (const v of ticks(0, top, 4)) {
		s('line', { x1: m.l, x2: W - m.r, y1: py(v), y2: py(v), stroke: INK.grid }, svg);
		text(svg, m.l - 5, py(v) + 4, String(v), { 'text-anchor': 'end' });
	}
	b.counts.forEach((c, i) => s('rect', { x: px(b.edges[i]) + 0.5, y: py(c), width: Math.max(0.5, px(b.edges[i + 1]) - px(b.edges[i]) - 1), height: H - m.b - py(c),
		fill: ROLE.vehicle, 'fill-opacity': 0.75, class: 'rob-bar', 'data-count': c }, svg));
	for (const v of ticks(x0, x1, 5)) text(svg, px(v), H - m.b + 15, f(v), { 'text-anchor': 'middle' });
	text(svg, (m.l + W - m.r) / 2, H - 6, o.label, { 'text-anchor': 'middle', fill: INK.text, 'font-weight': 600 });
	const mark = (v, color, dash, cls, title) => {
		if (!Number.isFinite(v)) return;
		const l = s('line', { x1: px(v), x2: px(v), y1: m.t, y2: H - m.b, stroke: color, 'stroke-width': 1.6, 'stroke-dasharray': dash, class: cls }, svg);
		s('title', {}, l).textContent = title;
	};
	const st = o.stats || {}, q = st.quantiles || {};
	mark(st.mean, INK.text, '', 'rob-mean', `mean ${f(st.mean)}`);
	mark(q.p05, INK.axis, '2 2', 'rob-q', `5 % ${f(q.p05)}`);
	mark(q.p95, INK.axis, '2 2', 'rob-q', `95 % ${f(q.p95)}`);
	for (const l of o.limits || []) mark(l.max, ROLE.occupant, '6 3', 'rob-limit', `limit ${f(l.max)}: P = ${fmt(l.p, 3)}`);
	Object.assign(el.dataset, { n: String(b.n), bins: String(b.counts.length), counts: b.counts.join(',') });
	return svg;
}

// The probabilities [{metric, max, p, ci95, runs}] as rows: the number,
// its interval, and a bar on a shared axis from 0.  fmtOf(metric, v): a
// limit for reading (by the metric's unit); probabilities are plain
// numbers (3 digits).
export function probBars(probs, labelOf, fmtOf = (m, v) => fmt(v)) {
	const W = 640, rowH = 34, L = 230, Rm = 170, T = 8, H = T + probs.length * rowH + 26;
	const hi = Math.min(1, Math.max(0.05, ...probs.flatMap(p => (p.ci95 || []).concat(p.p)).filter(Number.isFinite)) * 1.15);
	const x = v => L + v / hi * (W - L - Rm);
	const svg = s('svg', { viewBox: `0 0 ${W} ${H}`, width: W, height: H, class: 'rob-prob-svg', role: 'img', 'aria-label': 'exceedance probabilities', 'font-family': 'system-ui, sans-serif' });
	probs.forEach((p, i) => {
		const y = T + i * rowH, g = s('g', { class: 'rob-prob-row', 'data-metric': p.metric, 'data-max': p.max, 'data-p': p.p }, svg);
		text(g, L - 8, y + 20, `P(${labelOf(p.metric)} > ${fmtOf(p.metric, p.max)})`, { 'text-anchor': 'end', fill: INK.text, 'font-size': 12 });
		s('rect', { x: L, y: y + 8, width: Math.max(1, x(p.p) - L), height: rowH - 16, fill: ROLE.occupant, 'fill-opacity': 0.7, class: 'rob-p' }, g);
		const [a, b] = p.ci95 || [];
		if (Number.isFinite(a) && Number.isFinite(b)) {
			s('path', { d: `M${x(a)},${y + 17}H${x(b)}M${x(a)},${y + 11}V${y + 23}M${x(b)},${y + 11}V${y + 23}`, stroke: INK.text, 'stroke-width': 1.4, class: 'rob-ci' }, g);
		}
		text(g, W - Rm + 8, y + 20, `${fmt(p.p, 3)}  [${fmt(a, 3)}, ${fmt(b, 3)}]`, { fill: INK.text, 'font-size': 12, class: 'rob-p-text' });
	});
	const ax = s('g', { class: 'rob-axis' }, svg), yb = T + probs.length * rowH;
	s('line', { x1: L, x2: x(hi), y1: yb, y2: yb, stroke: INK.axis }, ax);
	for (const v of ticks(0, hi, 5)) text(ax, x(v), yb + 16, fmt(v, 3), { 'text-anchor': 'middle' });
	return svg;
}

// The indices {input: {first, total, first_ci95, total_ci95}} as bars per
// input (sorted by total), on an axis from min(0, ...) to max(1, ...).
export function sobolBars(el, idx, o) {
	el.replaceChildren();
	const rows = Object.entries(idx || {}).sort((a, b) => (b[1].total ?? 0) - (a[1].total ?? 0));
	const W = 640, rowH = 44, L = 150, Rm = 90, T = 26, H = T + rows.length * rowH + 28;
	const all = rows.flatMap(([, v]) => [v.first, v.total, ...(v.first_ci95 || []), ...(v.total_ci95 || [])]).filter(Number.isFinite);
	const lo = Math.min(0, ...all), hi = Math.max(1, ...all);
	const x = v => L + (v - lo) / (hi - lo) * (W - L - Rm);
	const svg = s('svg', { viewBox: `0 0 ${W} ${H}`, width: W, height: H, class: 'rob-sobol-svg', role: 'img', 'aria-label': `Sobol indices of ${o.label}`, 'font-family': 'system-ui, sans-serif' }, el);
	text(svg, L, 14, `${o.label}${o.rows ? ` (${o.rows} rows)` : ''}`, { 'font-weight': 600, fill: INK.text, 'font-size': 12 });
	rows.forEach(([name, v], i) => {
		const y = T + i * rowH;
		text(svg, L - 8, y + 22, name, { 'text-anchor': 'end', fill: INK.text, 'font-size': 12 });
		[['first', 0, SERIES[0], 1], ['total', 1, SERIES[0], 0.35]].forEach(([k, j, color, op]) => {
			const val = v[k], yy = y + 4 + j * 18;
			if (!Number.isFinite(val)) return;
			s('rect', { x: Math.min(x(0), x(val)), y: yy, width: Math.max(1, Math.abs(x(val) - x(0))), height: 15, fill: color, 'fill-opacity': op,
				class: `rob-sobol-bar ${k}`, 'data-input': name, 'data-kind': k, 'data-value': val }, svg);
			const ci = v[`${k}_ci95`] || [];
			if (Number.isFinite(ci[0]) && Number.isFinite(ci[1]))
				s('path', { d: `M${x(ci[0])},${yy + 7.5}H${x(ci[1])}M${x(ci[0])},${yy + 3}V${yy + 12}M${x(ci[1])},${yy + 3}V${yy + 12}`, stroke: INK.text, 'stroke-width': 1.2, class: `rob-sobol-ci ${k}` }, svg);
			text(svg, W - Rm + 8, yy + 12, `${k} ${fmt(val, 3)}`, { 'font-size': 11, class: `rob-sobol-val ${k}` });
		});
	});
	const yb = T + rows.length * rowH;
	s('line', { x1: x(lo), x2: x(hi), y1: yb, y2: yb, stroke: INK.axis }, svg);
	for (const v of ticks(lo, hi, 5)) text(svg, x(v), yb + 16, fmt(v, 3), { 'text-anchor': 'middle' });
	el.dataset.inputs = String(rows.length);
	return svg;
}

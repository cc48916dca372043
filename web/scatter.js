// scatter.js - an SVG scatter plot for Pareto fronts: few hundred points,
// each one hoverable and clickable, linear or log y axis.

import { svg as s } from './svg.js';
import { ticks as linTicks } from './ticks.js';
import { INK } from './palette.js';

// Decades with 1-2-5 steps; every integer mantissa when that gives too
// few; a linear set (placed on the log scale) inside a short range.
function stepOf(t) {
	return t.length > 1 ? t[1] - t[0] : Math.abs(t[0]) || 1;
}

function logTicks(lo, hi) {
	const pick = ms => {
		const out = [];
		for (let e = Math.floor(Math.log10(lo)); e <= Math.ceil(Math.log10(hi)); e++)
			for (const m of ms) {
				const v = m * 10 ** e;
				if (v >= lo * 0.999 && v <= hi * 1.001) out.push(+v.toPrecision(12));
			}
		return out;
	};
	let t = pick([1, 2, 5]);
	if (t.length < 3) t = pick([1, 2, 3, 4, 5, 6, 7, 8, 9]);
	if (t.length < 3) t = linTicks(lo, hi, 5).filter(v => v > 0);
	return t;
}

// As many decimals as the tick step needs (ticks 0.05 apart print 0.05,
// 0.10, ...), exponent form for very large or small values.
function tickLabel(v, step) {
	const a = Math.abs(v);
	if (a >= 1e6 || (a > 0 && a < 1e-4)) return v.toExponential(2);
	if (step == null) return String(+v.toPrecision(4));
	const d = step > 0 ? Math.min(8, Math.max(0, -Math.floor(Math.log10(step) + 1e-9))) : 2;
	return v.toFixed(d);
}

// Extent of several point sets along key, padded by 5 %.
export function extent(sets, key, log) {
	let lo = Infinity, hi = -Infinity;
	for (const set of sets) for (const p of set.points) {
		const v = p[key];
		if (!Number.isFinite(v) || (log && v <= 0)) continue;
		lo = Math.min(lo, v); hi = Math.max(hi, v);
	}
	if (!Number.isFinite(lo)) return log ? [1, 10] : [0, 1];
	if (log) return [lo / 1.15, hi * 1.15];
	// points that (nearly) coincide still get a readable span: 0.5 % of
	// their magnitude at least
	const pad = Math.max((hi - lo) * 0.06, Math.abs((hi + lo) / 2) * 0.0025) || 1;
	return [lo - pad, hi + pad];
}

// Each set's line and points (with their whiskers) into svg; the points
// as [{p, set, c (the circle), x, y (pixels)}].
function drawSets(svg, sets, px, py, logY, opts) {
	const hits = [];
	for (const set of sets) {
		const pts = set.points.filter(p => Number.isFinite(p.x) && Number.isFinite(p.y) && (!logY || p.y > 0));
		const sorted = pts.slice().sort((a, b) => a.x - b.x);
		if (sorted.length > 1 && set.line !== false)
			s('polyline', { points: sorted.map(p => `${px(p.x)},${py(p.y)}`).join(' '), class: 'sc-line', stroke: set.color }, svg);
		if (set.dots === false) continue;
		const g = s('g', { class: 'sc-points', 'data-set': set.label }, svg);
		for (const p of pts) {
			if (Number.isFinite(p.yErr) && p.yErr > 0 && !logY)
				s('line', { x1: px(p.x), x2: px(p.x), y1: py(p.y - p.yErr), y2: py(p.y + p.yErr), stroke: set.color, 'stroke-width': 1.5, class: 'sc-err' }, g);
			// hollow: a point not to trust (infeasible or invalid)
			const c = s('circle', { cx: px(p.x), cy: py(p.y), r: 4.5, fill: p.hollow ? INK.paper : set.color, stroke: set.color,
				class: p.hollow ? 'sc-pt hollow' : 'sc-pt', tabindex: 0, 'data-x': p.x, 'data-y': p.y }, g);
			if (p.hollow) c.style.stroke = set.color;
			c.addEventListener('focus', e => opts.onHover && opts.onHover(p, { clientX: c.getBoundingClientRect().x, clientY: c.getBoundingClientRect().y }, set));
			c.addEventListener('keydown', e => { if (e.key === 'Enter') opts.onClick && opts.onClick(p, set); });
			hits.push({ p, set, c, x: px(p.x), y: py(p.y) });
		}
	}
	return hits;
}

// el: container.  sets: [{label, color, points: [{x, y, yErr, ...}], line
// (false: no polyline through the points), dots (false: the line only,
// no points)}]; a point's yErr draws a whisker y ± yErr.
// opts: {xLabel, yLabel, logY, xDomain, yDomain, xTicks (the values, else
// round ones), onHover(p|null, evt), onClick(p)}
export function scatter(el, sets, opts) {
	el.replaceChildren();
	const W = Math.max(320, el.clientWidth || 520), H = opts.height || 360;
	const m = { l: 64, r: 16, t: 28, b: 46 };
	const svg = s('svg', { width: W, height: H, viewBox: `0 0 ${W} ${H}`, class: 'scatter', role: 'img' }, el);
	const logY = !!opts.logY;
	const [x0, x1] = opts.xDomain || extent(sets, 'x', false);
	const [y0, y1] = opts.yDomain || extent(sets, 'y', logY);
	const px = v => m.l + (v - x0) / (x1 - x0) * (W - m.l - m.r);
	const fy = logY ? v => Math.log10(v) : v => v;
	const py = v => H - m.b - (fy(v) - fy(y0)) / (fy(y1) - fy(y0)) * (H - m.t - m.b);

	if (opts.title) s('text', { x: m.l, y: 18, class: 'sc-title' }, svg).textContent = opts.title;
	const grid = s('g', { class: 'sc-grid' }, svg);
	const xt = opts.xTicks || linTicks(x0, x1, Math.max(3, Math.floor(W / 90)));
	for (const v of xt) {
		s('line', { x1: px(v), x2: px(v), y1: m.t, y2: H - m.b }, grid);
		s('text', { x: px(v), y: H - m.b + 16, class: 'sc-tick', 'text-anchor': 'middle' }, svg).textContent = tickLabel(v, stepOf(xt));
	}
	const yt = logY ? logTicks(y0, y1) : linTicks(y0, y1, Math.max(3, Math.floor(H / 60)));
	for (const v of yt) {
		s('line', { x1: m.l, x2: W - m.r, y1: py(v), y2: py(v) }, grid);
		s('text', { x: m.l - 6, y: py(v) + 4, class: 'sc-tick', 'text-anchor': 'end' }, svg).textContent = tickLabel(v, logY ? null : stepOf(yt));
	}
	s('rect', { x: m.l, y: m.t, width: W - m.l - m.r, height: H - m.t - m.b, class: 'sc-frame' }, svg);
	s('text', { x: (m.l + W - m.r) / 2, y: H - 8, class: 'sc-label', 'text-anchor': 'middle' }, svg).textContent = opts.xLabel;
	s('text', { x: 14, y: (m.t + H - m.b) / 2, class: 'sc-label', 'text-anchor': 'middle',
		transform: `rotate(-90 14 ${(m.t + H - m.b) / 2})` }, svg).textContent = opts.yLabel + (logY ? ' (log)' : '');

	// Points are found by the nearest one to the pointer (within 14 px), so
	// close or overlapping points stay reachable.
	const hits = drawSets(svg, sets, px, py, logY, opts);
	const nHollow = hits.filter(hp => hp.p.hollow).length;
	if (nHollow) {
		const lg = s('g', { class: 'sc-legend' }, svg);
		s('circle', { cx: W - m.r - 196, cy: 14, r: 4.5, fill: INK.paper, stroke: INK.muted, class: 'hollow' }, lg);
		s('text', { x: W - m.r - 186, y: 18, class: 'sc-tick' }, lg).textContent = `hollow: infeasible or invalid (${nHollow})`;
	}
	const n = hits.length;
	let cur = null;
	const nearest = e => {
		const r = svg.getBoundingClientRect(), mx = e.clientX - r.left, my = e.clientY - r.top;
		let best = null, bd = 14 * 14;
		for (const hp of hits) {
			const d = (hp.x - mx) ** 2 + (hp.y - my) ** 2;
			if (d <= bd) { bd = d; best = hp; }
		}
		return best;
	};
	svg.addEventListener('mousemove', e => {
		const hp = nearest(e);
		if (hp !== cur) {
			if (cur) cur.c.classList.remove('hot');
			cur = hp;
			if (cur) { cur.c.classList.add('hot'); cur.c.parentNode.append(cur.c); }
		}
		svg.style.cursor = hp ? 'pointer' : 'default';
		opts.onHover && opts.onHover(hp ? hp.p : null, e, hp && hp.set);
	});
	svg.addEventListener('mouseleave', e => {
		if (cur) cur.c.classList.remove('hot');
		cur = null;
		opts.onHover && opts.onHover(null, e);
	});
	svg.addEventListener('click', e => {
		const hp = nearest(e);
		if (hp) {
			for (const o of el.querySelectorAll('.sc-pt.picked')) o.classList.remove('picked');
			hp.c.classList.add('picked');
			opts.onClick && opts.onClick(hp.p, hp.set);
		}
	});
	if (!n) s('text', { x: W / 2, y: H / 2, class: 'sc-empty', 'text-anchor': 'middle' }, svg).textContent = 'no points';
	el.dataset.points = String(n);
	return svg;
}

// surface.js - the response surfaces of a surrogate study evaluated in the
// browser from their coded coefficients, and the two SVG plots of the
// Studies view: the scatter matrix of the design and the contour of a
// surface over two factors.
//
// A surface is the API's "fit"[metric].coefficients, in coded units: each
// variable u = 2 (x - lo) / (hi - lo) - 1 over its bounds; the terms are
// the coefficients' names ("1", "x", "x*y", "x^2") in the daemon's order,
// read from the result, never assumed here.

import { svg as s } from './svg.js';
import { ticks } from './ticks.js';
import { INK, ROLE, ramp } from './palette.js';

// The terms of a fit, in the order of its coefficients (the daemon writes
// them in its own term order): each {name, a, b}, the indices in vars of
// the variables it multiplies (-1 when absent; a == b for a square).
// Throws when a term names a variable that is not one of vars.
export function terms(vars, fit) {
	const at = v => {
		const i = vars.indexOf(v);
		if (i < 0) throw new Error(`the surface's term '${v}' names no variable of the problem (${vars.join(', ')})`);
		return i;
	};
	return Object.keys((fit && fit.coefficients) || {}).map(name => {
		if (name === '1') return { name, a: -1, b: -1 };
		const sq = /^(.+)\^2$/.exec(name);
		if (sq) { const i = at(sq[1]); return { name, a: i, b: i }; }
		const pr = name.split('*');
		if (pr.length === 2) return { name, a: at(pr[0]), b: at(pr[1]) };
		return { name, a: at(name), b: -1 };
	});
}

export function coded(x, lo, hi) {
	return 2 * (x - lo) / (hi - lo) - 1;
}

// The surface fit (one metric's "fit" entry) as a function of a design
// {name: value}.  bounds: {name: [lo, hi]}.  Throws when a term names no
// variable of the problem: every value would be wrong.
export function surfaceOf(fit, vars, bounds) {
	const t = terms(vars, fit);
	if (!t.length) throw new Error('the fit has no coefficients');
	const b = t.map(k => fit.coefficients[k.name]);
	return x => {
		const u = vars.map(v => coded(x[v], bounds[v][0], bounds[v][1]));
		let y = 0;
		t.forEach((k, i) => { y += b[i] * (k.a < 0 ? 1 : k.b < 0 ? u[k.a] : u[k.a] * u[k.b]); });
		return y;
	};
}

// ---- labels ----

export function label(v) {
	const a = Math.abs(v);
	if (a >= 1e5 || (a > 0 && a < 1e-3)) return v.toExponential(1);
	return String(+v.toPrecision(4));
}

function text(parent, x, y, str, attrs) {
	const t = s('text', { x, y, 'font-size': 11, fill: INK.muted, ...attrs }, parent);
	t.textContent = str;
	return t;
}

// A vertical colour bar from lo to hi at (x, y), h high.
function colorBar(svg, x, y, h, lo, hi, title) {
	const g = s('g', { class: 'colorbar' }, svg);
	const n = 32;
	for (let i = 0; i < n; i++)
		s('rect', { x, y: y + h - (i + 1) * h / n, width: 12, height: h / n + 0.5, fill: ramp((i + 0.5) / n) }, g);
	s('rect', { x, y, width: 12, height: h, fill: 'none', stroke: INK.tick }, g);
	const span = hi - lo || 1;
	for (const v of ticks(lo, hi, 5)) text(g, x + 16, y + h - (v - lo) / span * h + 4, label(v));
	if (title) {
		const cy = y + h / 2;
		text(g, x + 62, cy, title, { 'font-weight': 600, fill: INK.text, 'text-anchor': 'middle', transform: `rotate(-90 ${x + 62} ${cy})`, class: 'cb-title' });
	}
	return g;
}

// A cross marking the optimum at (x, y).
function optMark(parent, x, y, r, cls) {
	const g = s('g', { class: cls }, parent);
	const d = `M${x - r},${y}H${x + r}M${x},${y - r}V${y + r}`;
	s('path', { d, stroke: INK.paper, 'stroke-width': 5, 'stroke-linecap': 'round' }, g);
	s('path', { d, stroke: ROLE.optimum, 'stroke-width': 2.5, 'stroke-linecap': 'round' }, g);
	s('title', {}, g).textContent = 'the optimum';
	return g;
}

// Pixel positions xy ([[x, y]]) with the points that coincide (within a
// pixel) spread on a small ring around their place, so that a design of
// few levels, whose rows share a position in every projection, still
// shows each of its points.
export function spread(xy, gap) {
	const groups = new Map();
	xy.forEach(([x, y], k) => {
		const key = `${Math.round(x)},${Math.round(y)}`;
		if (!groups.has(key)) groups.set(key, []);
		groups.get(key).push(k);
	});
	const out = xy.map(p => p.slice());
	for (const ks of groups.values()) {
		if (ks.length < 2) continue;
		const r = gap * ks.length / (2 * Math.PI);
		ks.forEach((k, i) => {
			const a = 2 * Math.PI * i / ks.length - Math.PI / 2;
			out[k] = [xy[k][0] + Math.max(r, gap / 2) * Math.cos(a), xy[k][1] + Math.max(r, gap / 2) * Math.sin(a)];
		});
	}
	return out;
}

// ---- the scatter matrix of the design ----

// One off-diagonal panel at (x0, y0), size S: factor vx across, vy up.
function matrixPanel(svg, o, vx, vy, x0, y0, S) {
	const g = s('g', { class: 'sm-panel off', 'data-x': vx, 'data-y': vy }, svg);
	s('rect', { x: x0, y: y0, width: S, height: S, fill: INK.paper, stroke: INK.tick }, g);
	const pad = 14, px = v => x0 + pad + (v - o.bounds[vx][0]) / (o.bounds[vx][1] - o.bounds[vx][0]) * (S - 2 * pad);
	const py = v => y0 + S - pad - (v - o.bounds[vy][0]) / (o.bounds[vy][1] - o.bounds[vy][0]) * (S - 2 * pad);
	const xy = spread(o.points.map(p => [px(p.x[vx]), py(p.x[vy])]), 6);
	o.points.forEach((p, k) => {
		const c = s('circle', { cx: xy[k][0].toFixed(1), cy: xy[k][1].toFixed(1), r: 2.8, class: 'sm-pt',
			fill: p.value == null ? INK.paper : o.color(p.value), stroke: p.value == null ? ROLE.failed : INK.point, 'stroke-width': 0.6 }, g);
		s('title', {}, c).textContent = p.title || `#${k}`;
	});
	if (o.optimum) o.marks.push(() => optMark(svg, px(o.optimum[vx]), py(o.optimum[vy]), 5, 'sm-opt'));
	return g;
}

// The diagonal panel of factor v: its name and a histogram of its values.
function matrixDiag(svg, o, v, x0, y0, S) {
	const g = s('g', { class: 'sm-panel diag', 'data-var': v }, svg);
	s('rect', { x: x0, y: y0, width: S, height: S, fill: INK.panel, stroke: INK.tick }, g);
	const [lo, hi] = o.bounds[v], nb = 8, cnt = new Array(nb).fill(0);
	for (const p of o.points) cnt[Math.min(nb - 1, Math.max(0, Math.floor((p.x[v] - lo) / (hi - lo) * nb)))]++;
	const top = Math.max(1, ...cnt), bw = (S - 12) / nb;
	cnt.forEach((c, i) => {
		const hgt = c / top * (S - 34);
		s('rect', { x: x0 + 6 + i * bw + 1, y: y0 + S - 6 - hgt, width: bw - 2, height: hgt, fill: INK.bar, class: 'sm-bar' }, g);
	});
	text(g, x0 + S / 2, y0 + 16, o.label(v), { 'text-anchor': 'middle', 'font-weight': 600, fill: INK.text });
	return g;
}

// el: container.  opts: {vars, bounds, label(v), points: [{x: design,
// value: response or null (failed), title}], optimum: design or null,
// valueLabel}.  Points are coloured by value; failed points hollow red.
export function scatterMatrix(el, opts) {
	el.replaceChildren();
	const n = opts.vars.length, L = 44, B = 30, R = 90;
	const S = Math.max(70, Math.min(170, Math.floor(((el.clientWidth || 640) - L - R) / Math.max(1, n))));
	const W = L + n * S + R, H = n * S + B + 8;
	const svg = s('svg', { width: W, height: H, viewBox: `0 0 ${W} ${H}`, class: 'scatter-matrix', role: 'img', 'font-family': 'system-ui, sans-serif' }, el);
	const vals = opts.points.map(p => p.value).filter(Number.isFinite);
	const lo = Math.min(...vals), hi = Math.max(...vals);
	const o = { ...opts, marks: [], color: v => ramp(hi > lo ? (v - lo) / (hi - lo) : 0.5) };
	opts.vars.forEach((vy, i) => opts.vars.forEach((vx, j) => {
		const x0 = L + j * S, y0 = 4 + i * S;
		if (i === j) matrixDiag(svg, o, vx, x0, y0, S);
		else matrixPanel(svg, o, vx, vy, x0, y0, S);
	}));
	// the optimum over every panel, even where it sits on a panel's edge
	o.marks.forEach(f => f());
	// the bounds on the outer edges: left column and bottom row
	opts.vars.forEach((v, k) => {
		const [a, b] = opts.bounds[v];
		text(svg, L + (k + 0.5) * S, H - B + 14, `${label(a)} – ${label(b)}`, { 'text-anchor': 'middle' });
		text(svg, L - 4, 4 + (k + 1) * S - 14, label(a), { 'text-anchor': 'end' });
		text(svg, L - 4, 4 + k * S + 18, label(b), { 'text-anchor': 'end' });
	});
	if (vals.length) colorBar(svg, L + n * S + 12, 24, Math.min(200, n * S - 30), lo, hi, opts.valueLabel);
	el.dataset.panels = String(n * (n - 1));
	return svg;
}

// ---- the contour of a surface over two factors ----

// The segments of the iso-line z = level through the grid z[j][i] (nx x ny
// nodes), by marching squares, in grid coordinates; a saddle is split by
// the cell's mean.
export function isoSegments(z, nx, ny, level) {
	const seg = [];
	const cut = (i0, j0, i1, j1) => {
		const a = z[j0][i0], b = z[j1][i1], t = (level - a) / (b - a);
		return [i0 + (i1 - i0) * t, j0 + (j1 - j0) * t];
	};
	for (let j = 0; j + 1 < ny; j++) for (let i = 0; i + 1 < nx; i++) {
		// corners counter-clockwise from (i, j); edges 0 bottom, 1 right, 2 top, 3 left
		const c = [z[j][i], z[j][i + 1], z[j + 1][i + 1], z[j + 1][i]];
		const hi = c.map(v => v > level);
		const e = [];
		const edges = [[i, j, i + 1, j], [i + 1, j, i + 1, j + 1], [i + 1, j + 1, i, j + 1], [i, j + 1, i, j]];
		for (let k = 0; k < 4; k++) if (hi[k] !== hi[(k + 1) % 4]) e.push(k);
		if (e.length === 2) seg.push([cut(...edges[e[0]]), cut(...edges[e[1]])]);
		else if (e.length === 4) {
			const mid = (c[0] + c[1] + c[2] + c[3]) / 4 > level;
			const pairs = mid === hi[0] ? [[0, 1], [2, 3]] : [[0, 3], [1, 2]];
			for (const [p, q] of pairs) seg.push([cut(...edges[p]), cut(...edges[q])]);
		}
	}
	return seg;
}

// The surface f over [x bounds] x [y bounds] on an (N+1)^2 grid, the other
// factors at fixed: {z, lo, hi}.
function grid(f, vx, vy, bx, by, fixed, N) {
	const z = [];
	let lo = Infinity, hi = -Infinity;
	for (let j = 0; j <= N; j++) {
		const row = [];
		for (let i = 0; i <= N; i++) {
			const v = f({ ...fixed, [vx]: bx[0] + (bx[1] - bx[0]) * i / N, [vy]: by[0] + (by[1] - by[0]) * j / N });
			row.push(v);
			lo = Math.min(lo, v); hi = Math.max(hi, v);
		}
		z.push(row);
	}
	return { z, lo, hi };
}

function contourAxes(svg, o, m, W, H, px, py) {
	const g = s('g', { class: 'ct-axes' }, svg);
	const fr = o.frame || o.bounds;
	for (const v of ticks(fr[o.x][0], fr[o.x][1], 5)) {
		// clear of the design points spread around the frame's edges
		s('line', { x1: px(v), x2: px(v), y1: H - m.b + 6, y2: H - m.b + 10, stroke: INK.axis }, g);
		text(g, px(v), H - m.b + 22, label(v), { 'text-anchor': 'middle' });
	}
	for (const v of ticks(fr[o.y][0], fr[o.y][1], 5)) {
		s('line', { x1: m.l - 12, x2: m.l - 8, y1: py(v), y2: py(v), stroke: INK.axis }, g);
		text(g, m.l - 14, py(v) + 4, label(v), { 'text-anchor': 'end' });
	}
	const bold = { 'text-anchor': 'middle', 'font-weight': 600, 'font-size': 12, fill: INK.text };
	text(g, (m.l + W - m.r) / 2, H - 8, o.label(o.x), { ...bold, class: 'ct-xlabel' });
	const cy = (m.t + H - m.b) / 2;
	text(g, 14, cy, o.label(o.y), { ...bold, class: 'ct-ylabel', transform: `rotate(-90 14 ${cy})` });
}

function contourLines(svg, z, N, lo, hi, px, py, toX, toY) {
	const g = s('g', { class: 'ct-iso' }, svg);
	const levels = hi > lo ? ticks(lo, hi, 8).filter(v => v > lo && v < hi) : [];
	for (const lv of levels) {
		const seg = isoSegments(z, N + 1, N + 1, lv);
		if (!seg.length) continue;
		const d = seg.map(([[a, b], [c, e]]) => `M${px(toX(a)).toFixed(1)},${py(toY(b)).toFixed(1)}L${px(toX(c)).toFixed(1)},${py(toY(e)).toFixed(1)}`).join('');
		s('path', { d, fill: 'none', stroke: INK.paper, 'stroke-width': 1, 'stroke-opacity': 0.85, class: 'ct-line', 'data-level': lv }, g);
		const [[a, b]] = seg[Math.floor(seg.length / 2)];
		// the label inside the frame, whatever the segment's place
		const lx = Math.min(px(toX(a)) + 2, px(toX(N)) - 26), ly = Math.max(py(toY(b)) - 2, py(toY(N)) + 12);
		text(g, lx, ly, label(lv), { fill: INK.paper, 'font-size': 10, class: 'ct-level' });
	}
	return levels.length;
}

// Rectangles of regions [{box: {var: [lo, hi]}, label, best}] over the
// frame (a sequential study's iterations): outlined, each labelled at its
// corner, the best one heavier.  Each rect carries data-x0 .. data-y1.
function regionRects(svg, o, px, py) {
	const g = s('g', { class: 'ct-regions' }, svg);
	for (const r of o.regions || []) {
		const [x0, x1] = r.box[o.x], [y0, y1] = r.box[o.y];
		const rect = s('rect', { x: px(x0).toFixed(1), y: py(y1).toFixed(1), width: (px(x1) - px(x0)).toFixed(1), height: (py(y0) - py(y1)).toFixed(1),
			fill: 'none', stroke: r.best ? ROLE.optimum : INK.text, 'stroke-width': r.best ? 2.4 : 1.1, 'stroke-dasharray': r.best ? '' : '4 3',
			class: `ct-region${r.best ? ' best' : ''}`, 'data-label': r.label, 'data-x0': x0, 'data-x1': x1, 'data-y0': y0, 'data-y1': y1 }, g);
		s('title', {}, rect).textContent = `${r.title || r.label}${r.best ? ' (the answer)' : ''}`;
		text(g, px(x0) + 3, py(y1) + 11, r.label, { fill: r.best ? ROLE.optimum : INK.text, 'font-size': 10, 'font-weight': r.best ? 700 : 400, class: 'ct-region-label' });
	}
	return g;
}

// el: container.  opts: {f (design -> value), x, y (the two factors),
// bounds (the surface's box), fixed (a full design: the other factors'
// values), label(v), points: [{x: design, failed}], optimum: design or
// null, valueLabel, title, N (cells per side, 60), frame (the plotted
// box when larger than bounds: the surface is drawn inside it), regions
// (rectangles over the frame, regionRects)}.  Sets el.dataset.min, .max,
// .levels.
export function contour(el, opts) {
	el.replaceChildren();
	const W = Math.max(360, Math.min(760, el.clientWidth || 560)), H = Math.round(W * 0.72);
	const m = { l: 70, r: 92, t: 38, b: 52 }, N = opts.N || 60;
	const svg = s('svg', { width: W, height: H, viewBox: `0 0 ${W} ${H}`, class: 'contour', role: 'img', 'font-family': 'system-ui, sans-serif' }, el);
	const bx = opts.bounds[opts.x], by = opts.bounds[opts.y];
	const fx = opts.frame ? opts.frame[opts.x] : bx, fy = opts.frame ? opts.frame[opts.y] : by;
	const { z, lo, hi } = grid(opts.f, opts.x, opts.y, bx, by, opts.fixed, N);
	const px = v => m.l + (v - fx[0]) / (fx[1] - fx[0]) * (W - m.l - m.r);
	const py = v => H - m.b - (v - fy[0]) / (fy[1] - fy[0]) * (H - m.t - m.b);
	const toX = i => bx[0] + (bx[1] - bx[0]) * i / N, toY = j => by[0] + (by[1] - by[0]) * j / N;
	const cw = (px(bx[1]) - px(bx[0])) / N, ch = (py(by[0]) - py(by[1])) / N, span = hi - lo;
	const x0 = opts.frame ? px(bx[0]) : m.l, y0 = opts.frame ? py(by[0]) : H - m.b;
	const heat = s('g', { class: 'ct-heat', 'shape-rendering': 'crispEdges' }, svg);
	for (let j = 0; j < N; j++) for (let i = 0; i < N; i++) {
		const v = (z[j][i] + z[j][i + 1] + z[j + 1][i] + z[j + 1][i + 1]) / 4;
		s('rect', { x: (x0 + i * cw).toFixed(2), y: (y0 - (j + 1) * ch).toFixed(2), width: (cw + 0.6).toFixed(2),
			height: (ch + 0.6).toFixed(2), fill: ramp(span > 0 ? (v - lo) / span : 0.5) }, heat);
	}
	const nl = contourLines(svg, z, N, lo, hi, px, py, toX, toY);
	if (opts.regions) regionRects(svg, opts, px, py);
	s('rect', { x: m.l, y: m.t, width: W - m.l - m.r, height: H - m.t - m.b, fill: 'none', stroke: INK.axis }, svg);
	contourAxes(svg, opts, m, W, H, px, py);
	const pts = s('g', { class: 'ct-points' }, svg);
	const xy = spread(opts.points.map(p => [px(p.x[opts.x]), py(p.x[opts.y])]), 7);
	opts.points.forEach((p, k) => s('circle', { cx: xy[k][0].toFixed(1), cy: xy[k][1].toFixed(1), r: 3, class: 'ct-pt',
		fill: p.failed ? 'none' : INK.paper, stroke: p.failed ? ROLE.failed : INK.text, 'stroke-width': 1 }, pts));
	if (opts.optimum) optMark(svg, px(opts.optimum[opts.x]), py(opts.optimum[opts.y]), 7, 'ct-opt');
	colorBar(svg, W - m.r + 14, m.t, H - m.t - m.b, lo, hi, opts.valueLabel);
	if (opts.title) text(svg, m.l, 16, opts.title, { 'font-weight': 600, fill: INK.text, 'font-size': 12, class: 'ct-title' });
	Object.assign(el.dataset, { min: String(lo), max: String(hi), levels: String(nl) });
	return svg;
}

// ---- a learning surface's predictions, as the daemon gives them ----

// A kriging or RBF fit carries "prediction": {at, at_mean, at_sd, region,
// cuts: {var: {x, mean, sd}}, grids: [{x, y, n, mean, sd}]} (the browser
// cannot evaluate those surfaces).  The grid over factors vx and vy (in
// either order) as a function of a design, reading the node nearest to
// it, and its cells per side (contour's N, so that the contour's nodes are
// the daemon's): {f, N}, or null when the result has no such grid.
// layer: 'mean' or 'sd'.
export function gridSurface(fit, vx, vy, layer) {
	const p = fit && fit.prediction;
	const g = p && (p.grids || []).find(q => (q.x === vx && q.y === vy) || (q.x === vy && q.y === vx));
	if (!g || !Array.isArray(g[layer])) return null;
	const n = g.n, [ax0, ax1] = p.region[g.x], [ay0, ay1] = p.region[g.y];
	const idx = (v, lo, hi) => Math.max(0, Math.min(n - 1, Math.round((v - lo) / (hi - lo) * (n - 1))));
	const f = x => {
		const v = g[layer][idx(x[g.y], ay0, ay1) * n + idx(x[g.x], ax0, ax1)];
		return v == null ? NaN : v;
	};
	return { f, N: n - 1 };
}

// A 1-D cut through the optimum: el container; opts {x: [values], mean,
// sd (or null), at (the factor's value at the optimum), atMean, verified
// (the real run's value there, or null), xLabel, valueLabel, title}.
// Draws the prediction, its ±2 sd band (kriging) and the optimum.  Sets
// el.dataset.points, .band ('1' with a band), .bandMax (the largest 2 sd).
export function cutPlot(el, o) {
	el.replaceChildren();
	const W = Math.max(320, Math.min(760, el.clientWidth || 560)), H = 280;
	const m = { l: 64, r: 16, t: 30, b: 46 };
	const svg = s('svg', { width: W, height: H, viewBox: `0 0 ${W} ${H}`, class: 'cut', role: 'img', 'font-family': 'system-ui, sans-serif' }, el);
	const band = Array.isArray(o.sd) && o.sd.some(Number.isFinite);
	const lo = o.mean.map((v, i) => (band ? v - 2 * o.sd[i] : v)), hi = o.mean.map((v, i) => (band ? v + 2 * o.sd[i] : v));
	const ys = [...lo, ...hi, o.atMean, o.verified].filter(Number.isFinite);
	let y0 = Math.min(...ys), y1 = Math.max(...ys);
	const pad = (y1 - y0) * 0.06 || Math.abs(y0) * 0.01 || 1;
	y0 -= pad; y1 += pad;
	const x0 = o.x[0], x1 = o.x[o.x.length - 1];
	const px = v => m.l + (v - x0) / (x1 - x0 || 1) * (W - m.l - m.r), py = v => H - m.b - (v - y0) / (y1 - y0) * (H - m.t - m.b);
	const g = s('g', { class: 'cut-axes' }, svg);
	for (const v of ticks(x0, x1, 5)) text(g, px(v), H - m.b + 16, label(v), { 'text-anchor': 'middle' });
	for (const v of ticks(y0, y1, 5)) {
		s('line', { x1: m.l, x2: W - m.r, y1: py(v), y2: py(v), stroke: INK.grid }, g);
		text(g, m.l - 6, py(v) + 4, label(v), { 'text-anchor': 'end' });
	}
	s('rect', { x: m.l, y: m.t, width: W - m.l - m.r, height: H - m.t - m.b, fill: 'none', stroke: INK.axis }, svg);
	const bold = { 'text-anchor': 'middle', 'font-weight': 600, 'font-size': 12, fill: INK.text };
	text(svg, (m.l + W - m.r) / 2, H - 8, o.xLabel, bold);
	const cy = (m.t + H - m.b) / 2;
	text(svg, 14, cy, o.valueLabel, { ...bold, transform: `rotate(-90 14 ${cy})` });
	const ok = o.x.map((_, i) => Number.isFinite(o.mean[i]));
	const path = (arr, idx) => idx.filter(i => ok[i]).map((i, k) => `${k ? 'L' : 'M'}${px(o.x[i]).toFixed(1)},${py(arr[i]).toFixed(1)}`).join('');
	const fwd = o.x.map((_, i) => i);
	if (band) {
		const d = path(hi, fwd) + path(lo, fwd.slice().reverse()).replace(/^M/, 'L') + 'Z';
		s('path', { d, fill: ROLE.vehicle, 'fill-opacity': 0.18, stroke: 'none', class: 'cut-band' }, svg);
	}
	s('path', { d: path(o.mean, fwd), fill: 'none', stroke: ROLE.vehicle, 'stroke-width': 2, class: 'cut-mean' }, svg);
	if (Number.isFinite(o.atMean)) optMark(svg, px(o.at), py(o.atMean), 6, 'cut-opt');
	if (Number.isFinite(o.verified)) {
		const c = s('circle', { cx: px(o.at), cy: py(o.verified), r: 4.5, fill: INK.text, class: 'cut-ver' }, svg);
		s('title', {}, c).textContent = 'the verified run';
	}
	if (o.title) text(svg, m.l, 18, o.title, { 'font-weight': 600, fill: INK.text, 'font-size': 12 });
	const widths = band ? o.sd.filter(Number.isFinite).map(v => 2 * v) : [];
	Object.assign(el.dataset, { points: String(ok.filter(Boolean).length), band: band ? '1' : '0', bandMax: widths.length ? String(Math.max(...widths)) : '' });
	return svg;
}

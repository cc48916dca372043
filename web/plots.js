// plots.js - uPlot charts: time histories (with the HIC window shaded on
// the occupant curve) and line plots over a numeric x such as speed.
import uPlot from './vendor/uPlot.esm.js';
import { INK } from './palette.js';
import { fmtUnit } from './ui.js';

const charts = new WeakMap();

function axisFont() {
	return '12px system-ui, -apple-system, "Segoe UI", sans-serif';
}

function axis(label, extra) {
	return {
		label,
		font: axisFont(),
		labelFont: 'bold 12px system-ui, -apple-system, "Segoe UI", sans-serif',
		stroke: INK.muted,
		grid: { stroke: INK.grid, width: 1 },
		ticks: { stroke: INK.tick, width: 1 },
		...extra,
	};
}

// Linear interpolation of (xs, ys) at x (xs increasing); null outside.
function interp(xs, ys, x) {
	const n = xs.length;
	if (!n || x < xs[0] || x > xs[n - 1]) return null;
	let lo = 0, hi = n - 1;
	while (hi - lo > 1) {
		const mid = (lo + hi) >> 1;
		if (xs[mid] <= x) lo = mid; else hi = mid;
	}
	if (xs[hi] === xs[lo]) return ys[lo];
	return ys[lo] + (ys[hi] - ys[lo]) * (x - xs[lo]) / (xs[hi] - xs[lo]);
}

function same(a, b) {
	if (a.length !== b.length) return false;
	for (let i = 0; i < a.length; i += Math.max(1, a.length >> 4)) if (a[i] !== b[i]) return false;
	return a[a.length - 1] === b[b.length - 1];
}

// Shade the HIC window under each series that carries one: the area
// between the curve and zero from t1 to t2.
function hicShade(u) {
	const ctx = u.ctx;
	ctx.save();
	ctx.beginPath();
	ctx.rect(u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height);
	ctx.clip();
	// the labels' boxes, so that one window's label never covers another's
	// (two runs' windows overlap): a label that would is moved a line down
	const placed = [];
	u._hicLabels = placed;
	u.series.forEach((s, si) => {
		if (!si || !s.show || !s._hic) return;
		const { t1, t2, color, label } = s._hic;
		const xs = u.data[0], ys = u.data[si];
		const y0 = u.valToPos(0, 'y', true);
		ctx.beginPath();
		ctx.moveTo(u.valToPos(t1, 'x', true), y0);
		const v1 = interp(xs, ys, t1);
		if (v1 != null) ctx.lineTo(u.valToPos(t1, 'x', true), u.valToPos(v1, 'y', true));
		for (let i = 0; i < xs.length; i++) {
			if (xs[i] <= t1 || xs[i] >= t2 || ys[i] == null) continue;
			ctx.lineTo(u.valToPos(xs[i], 'x', true), u.valToPos(ys[i], 'y', true));
		}
		const v2 = interp(xs, ys, t2);
		if (v2 != null) ctx.lineTo(u.valToPos(t2, 'x', true), u.valToPos(v2, 'y', true));
		ctx.lineTo(u.valToPos(t2, 'x', true), y0);
		ctx.closePath();
		ctx.globalAlpha = 0.16;
		ctx.fillStyle = color;
		ctx.fill();
		ctx.globalAlpha = 0.9;
		ctx.strokeStyle = color;
		ctx.lineWidth = 1 * devicePixelRatio;
		ctx.setLineDash([3 * devicePixelRatio, 3 * devicePixelRatio]);
		for (const t of [t1, t2]) {
			const x = u.valToPos(t, 'x', true);
			ctx.beginPath();
			ctx.moveTo(x, u.bbox.top);
			ctx.lineTo(x, u.bbox.top + u.bbox.height);
			ctx.stroke();
		}
		ctx.setLineDash([]);
		if (label) {
			ctx.globalAlpha = 1;
			ctx.fillStyle = color;
			ctx.font = `${12 * devicePixelRatio}px system-ui, sans-serif`;
			ctx.textAlign = 'left';
			const lx = u.valToPos(t2, 'x', true) + 4 * devicePixelRatio, w = ctx.measureText(label).width;
			const line = 16 * devicePixelRatio;
			let ly = u.bbox.top + line;
			while (placed.some(b => lx < b.x + b.w && b.x < lx + w && Math.abs(b.y - ly) < line)) ly += line;
			placed.push({ x: lx, y: ly, w, h: line, label });
			ctx.fillText(label, lx, ly);
		}
	});
	ctx.restore();
}

// ISO/TS 18571's corridors around each series that carries one: the
// band curve ± outer (lighter) and curve ± inner, drawn under the curves.
function corridorShade(u) {
	const ctx = u.ctx;
	u._corridors = [];
	u.series.forEach((s, si) => {
		if (!si || !s.show || !s._corridor) return;
		const xs = u.data[0], ys = u.data[si], { inner, outer, color } = s._corridor;
		const pts = [];
		for (let i = 0; i < xs.length; i++) if (ys[i] != null) pts.push(i);
		if (pts.length < 2) return;
		ctx.save();
		ctx.beginPath();
		ctx.rect(u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height);
		ctx.clip();
		for (const [d, alpha] of [[outer, 0.14], [inner, 0.32]]) {
			ctx.beginPath();
			pts.forEach((i, k) => ctx[k ? 'lineTo' : 'moveTo'](u.valToPos(xs[i], 'x', true), u.valToPos(ys[i] + d, 'y', true)));
			for (let k = pts.length - 1; k >= 0; k--) ctx.lineTo(u.valToPos(xs[pts[k]], 'x', true), u.valToPos(ys[pts[k]] - d, 'y', true));
			ctx.closePath();
			ctx.globalAlpha = alpha;
			ctx.fillStyle = color;
			ctx.fill();
		}
		ctx.restore();
		u._corridors.push({ series: si, inner, outer });
	});
}

function sizeOf(el, height) {
	return { width: Math.max(320, el.clientWidth || 640), height };
}

function mount(el, opts, data) {
	destroy(el);
	const u = new uPlot(opts, data, el);
	charts.set(el, u);
	el._uplot = u; // for the browser tests and the console
	const ro = new ResizeObserver(() => {
		const w = Math.max(320, el.clientWidth);
		if (Math.abs(w - u.width) > 2) u.setSize({ width: w, height: u.height });
	});
	ro.observe(el);
	u._ro = ro;
	return u;
}

export function destroy(el) {
	const u = charts.get(el);
	if (u) {
		u._ro && u._ro.disconnect();
		u.destroy();
		charts.delete(el);
		el._uplot = null;
	}
}

// runs: [{t_s: [...], curves: [{label, values, color, dash, width, hic: {t1_s, t2_s, label},
//         corridor: {inner, outer, color}}]}] (corridor: half-widths in y's unit)
// Every run is put on the first run's time grid (interpolated only when
// the grids differ).  x is shown in ms.  unit (or a curve's own unit):
// the legend's values by unit (ui.js fmtUnit), else 4 significant digits.
export function timeChart(el, { yLabel, runs, height = 300, unit }) {
	if (!runs.length) { destroy(el); el.dataset.points = '0'; return null; }
	const base = runs[0].t_s;
	const x = base.map(t => t * 1000);
	const data = [x];
	const series = [{ label: 'time (ms)', value: (u, v) => v == null ? '–' : fmtUnit(v, 'ms') + ' ms' }];
	for (const r of runs) {
		const grid = same(r.t_s, base);
		for (const c of r.curves) {
			data.push(grid ? c.values : base.map(t => interp(r.t_s, c.values, t)));
			const s = {
				label: c.label,
				stroke: c.color,
				width: c.width || 1.75,
				dash: c.dash,
				points: { show: false },
				value: legendValue(c.unit || unit),
			};
			if (c.hic && c.hic.t2_s > c.hic.t1_s)
				s._hic = { t1: c.hic.t1_s * 1000, t2: c.hic.t2_s * 1000, color: c.color, label: c.hic.label };
			if (c.corridor && c.corridor.outer > 0)
				s._corridor = { inner: c.corridor.inner, outer: c.corridor.outer, color: c.corridor.color || c.color };
			series.push(s);
		}
	}
	const opts = {
		...sizeOf(el, height),
		scales: { x: { time: false } },
		axes: [axis('time (ms)'), axis(yLabel, { size: 60 })],
		series,
		cursor: { drag: { x: true, y: false } },
		legend: { live: true },
		hooks: {
			drawAxes: [corridorShade],
			draw: [hicShade, u => { el.dataset.points = String(u.data[0].length); el.dataset.series = String(u.series.length - 1); }],
		},
	};
	// uPlot keeps the extra _hic key on the series objects it is given.
	const u = mount(el, opts, data);
	u.series.forEach((s, i) => {
		if (series[i]._hic) s._hic = series[i]._hic;
		if (series[i]._corridor) s._corridor = series[i]._corridor;
	});
	u.redraw(false, false);
	return u;
}

// A legend's value: by unit where the series has one (ui.js fmtUnit).
function legendValue(unit) {
	return (u, v) => v == null ? '–' : unit ? fmtUnit(v, unit) : v.toPrecision(4);
}

// Line plot of several series over one increasing x (e.g. speed):
// series: [{label, values, color, scale: 'y' | 'y2', unit}].
export function linePlot(el, { xLabel, yLabel, y2Label, x, series, height = 300 }) {
	const scales = { x: { time: false } };
	const axes = [axis(xLabel), axis(yLabel, { scale: 'y', size: 60 })];
	if (y2Label) {
		scales.y2 = {};
		axes.push(axis(y2Label, { scale: 'y2', side: 1, grid: { show: false }, size: 60 }));
	}
	const opts = {
		...sizeOf(el, height),
		scales,
		axes,
		series: [{ label: xLabel }, ...series.map(s => ({
			label: s.label, stroke: s.color, width: 2, scale: s.scale || 'y', dash: s.dash,
			points: { show: true, size: 7, fill: s.color },
			value: legendValue(s.unit),
		}))],
		hooks: { draw: [u => { el.dataset.points = String(u.data[0].length); }] },
	};
	return mount(el, opts, [x, ...series.map(s => s.values)]);
}

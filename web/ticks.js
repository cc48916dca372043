// ticks.js - the one tick step of the views: a round step (1, 2 or 5 x
// 10^k) that cuts span into about n parts, and the ticks it puts between
// lo and hi.  Plot axes, colour bars, contour levels and slider steps use
// it.

export function niceStep(span, n) {
	const raw = (span || 1) / Math.max(1, n);
	const p = 10 ** Math.floor(Math.log10(raw)), f = raw / p;
	return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * p;
}

// The multiples of niceStep(hi - lo, n) in [lo, hi].
export function ticks(lo, hi, n) {
	const st = niceStep(hi - lo || Math.abs(hi) || 1, n);
	const out = [];
	for (let v = Math.ceil(lo / st - 1e-9) * st; v <= hi + st * 1e-9; v += st) out.push(+v.toPrecision(12));
	return out;
}

// svg.js - the one SVG helper of the views: svg('circle', {cx, cy, r},
// parent) -> the element (appended to parent when given).

export const SVG_NS = 'http://www.w3.org/2000/svg';

export function svg(tag, attrs, parent) {
	const el = document.createElementNS(SVG_NS, tag);
	for (const [k, v] of Object.entries(attrs || {})) el.setAttribute(k, v);
	if (parent) parent.append(el);
	return el;
}

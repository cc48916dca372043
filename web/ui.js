// ui.js - small DOM, formatting and URL-state helpers shared by the views.

// h('div', {class: 'x', onclick: f}, child, 'text', [more]) -> element
export function h(tag, attrs, ...kids) {
	const el = document.createElement(tag);
	for (const [k, v] of Object.entries(attrs || {})) {
		if (v == null || v === false) continue;
		if (k.startsWith('on') && typeof v === 'function') el.addEventListener(k.slice(2), v);
		else if (k === 'class') el.className = v;
		else if (k === 'style' && typeof v === 'object') Object.assign(el.style, v);
		else if (k === 'dataset') Object.assign(el.dataset, v);
		else if (k in el && typeof v !== 'string') el[k] = v;
		else el.setAttribute(k, v === true ? '' : v);
	}
	append(el, kids);
	return el;
}

function append(el, kids) {
	for (const k of kids) {
		if (k == null || k === false) continue;
		if (Array.isArray(k)) append(el, k);
		else el.append(k instanceof Node ? k : document.createTextNode(String(k)));
	}
}

// Numbers for people: significant digits, no exponent for everyday sizes.
export function fmt(v, digits = 4) {
	if (v == null || !Number.isFinite(v)) return '–';
	if (v === 0) return '0';
	const a = Math.abs(v);
	if (a >= 1e6 || a < 1e-3) return v.toExponential(2);
	return Number(v.toPrecision(digits)).toString();
}

// Numbers for reading by unit (the units of GET /api/v1/models' tables):
// about 3 significant digits (4 for forces and stiffnesses), a whole
// number never rounded (HIC 1234, not 1230), or a fixed resolution where
// the unit has a natural one: metres to the mm, km/h to 0.1, masses to
// 0.1 kg.  Energy reads in kJ, times in ms (unitShown says which unit a
// number is in).  Downloads (CSV, JSON) keep every digit: this is only
// for the page.  A unit not listed reads as fmt does.
const BY_UNIT = {
	'g': { sig: 3 }, '1': { sig: 3 }, '%': { sig: 3 },
	'm': { dec: 3 }, 'mm': { dec: 1 }, 'km/h': { dec: 1 }, 'kg': { dec: 1 },
	's': { dec: 1, scale: 1e3, shown: 'ms' }, 'ms': { dec: 1 },
	'J': { sig: 3, scale: 1e-3, shown: 'kJ' }, 'kJ': { sig: 3 },
	'N': { sig: 4 }, 'kN': { sig: 3 }, 'N/m': { sig: 4 }, 'N*s/m': { sig: 4 },
};

// sig significant digits, the integer part whole; exponent form (its
// trailing zeros dropped: 5e+7) from 1e6 and below 1e-3.  report/report.c
// report_fmt_unit prints the same.
function sigText(v, sig) {
	const a = Math.abs(v);
	if (a >= 1e6 || a < 1e-3) return v.toExponential(sig - 1).replace(/\.?0+e/, 'e');
	const d = Math.max(0, sig - 1 - Math.floor(Math.log10(a)));
	return String(Number(v.toFixed(Math.min(d, 20))));
}

export function fmtUnit(v, unit) {
	if (v == null || !Number.isFinite(v)) return '–';
	const r = BY_UNIT[unit];
	if (!r) return fmt(v);
	const x = v * (r.scale || 1);
	if (x === 0) return '0';
	if (r.sig) return sigText(x, r.sig);
	const t = String(Number(x.toFixed(r.dec)));
	// a value below the resolution is not shown as 0
	return t === '0' || t === '-0' ? sigText(x, 2) : t;
}

// The unit fmtUnit's number is in: 'kJ' for 'J', 'ms' for 's', '' for a
// plain number ('1').
export function unitShown(unit) {
	const r = BY_UNIT[unit];
	return r && r.shown ? r.shown : unit === '1' ? '' : unit || '';
}

// The shortest form of a stored number that people type: 1200, not
// 1199.9999999999998 (12 significant digits drop the binary residue).
export function shortNum(v) {
	return typeof v === 'number' && Number.isFinite(v) ? Number(v.toPrecision(12)) : v;
}

export function fmtFixed(v, d) {
	return v == null || !Number.isFinite(v) ? '–' : v.toFixed(d);
}

// ---- URL state: "#/view?key=value&..." ----
export function parseHash() {
	const raw = location.hash.replace(/^#\/?/, '');
	const q = raw.indexOf('?');
	const view = (q < 0 ? raw : raw.slice(0, q)) || 'run';
	const params = new URLSearchParams(q < 0 ? '' : raw.slice(q + 1));
	return { view, params };
}

// Rewrite the hash without adding history or re-rendering the view.
export function setHash(view, params) {
	const q = new URLSearchParams();
	for (const [k, v] of Object.entries(params)) if (v !== '' && v != null) q.set(k, v);
	const s = q.toString();
	const hash = `#/${view}${s ? '?' + s : ''}`;
	if (location.hash !== hash) {
		history.replaceState(null, '', hash);
	}
}

// ---- API errors next to the field they name ----
// Inputs carry data-field="speed_kmh" / "design.mu1"; the problem's field
// may be written "design.mu1", "/design/mu1" or "design/mu1".
export function normField(f) {
	return String(f || '').replace(/^\/+/, '').replace(/\//g, '.').replace(/\[(\d+)\]/g, '.$1');
}

export function clearErrors(root) {
	for (const el of root.querySelectorAll('.field-error-row, .field-error')) el.remove();
	for (const el of root.querySelectorAll('.has-error')) el.classList.remove('has-error');
	const b = root.querySelector('.form-error');
	if (b) { b.textContent = ''; b.hidden = true; }
}

// Show err (an ApiError or Error) at its field inside root; falls back to
// the form's banner.  Returns the element holding the message.
export function showError(root, err) {
	const field = normField(err.field);
	const msg = err.message || String(err);
	let target = null;
	if (field) {
		const parts = field.split('.');
		// the longest prefix that names an input: "variables.mu2.0" -> "variables.mu2"
		for (let n = parts.length; n > 0 && !target; n--) {
			const key = parts.slice(0, n).join('.');
			target = root.querySelector(`[data-field="${CSS.escape(key)}"]`) ||
				root.querySelector(`[data-alias="${CSS.escape(key)}"]`);
		}
	}
	if (target) {
		// two jobs of one form may fail alike: say it once
		for (const old of root.querySelectorAll('.field-error'))
			if (old.dataset.for === field && old.textContent === msg) return old;
		const row = target.closest('.field') || target.parentElement;
		row.classList.add('has-error');
		const m = h('div', { class: 'field-error', role: 'alert', dataset: { for: field } }, msg);
		if (row.tagName === 'TR') {
			// a table row takes the message as a row of its own below it
			const tr = h('tr', { class: 'field-error-row' }, h('td', { colspan: String(row.children.length) }, m));
			row.after(tr);
		} else {
			row.append(m);
		}
		return m;
	}
	const b = root.querySelector('.form-error');
	if (b) {
		b.textContent = (field ? `${field}: ` : '') + msg;
		b.hidden = false;
		return b;
	}
	console.error(err);
	return null;
}

export function debounce(f, ms) {
	let t = 0;
	return (...a) => { clearTimeout(t); t = setTimeout(() => f(...a), ms); };
}

// app.js - the router: one view per hash route (#/run, #/results,
// #/optimise, #/speeds, #/studies, #/robustness, #/tests, #/calibrate, #/sensitivity), each view's state in the hash's query so a URL
// can be shared.
import { parseHash } from './ui.js';
import { api } from './api.js';
import * as run from './view_run.js';
import * as results from './view_results.js';
import * as optimise from './view_optimise.js';
import * as speeds from './view_speeds.js';
import * as studies from './view_studies.js';
import * as robustness from './view_robustness.js';
import * as tests from './view_tests.js';
import * as calibrate from './view_calibrate.js';
import * as sensitivity from './view_sensitivity.js';

const VIEWS = { run, results, optimise, speeds, studies, robustness, tests, calibrate, sensitivity };
const TITLES = { run: 'Run', results: 'Results', optimise: 'Optimise', speeds: 'Speeds', studies: 'Studies', robustness: 'Robustness', tests: 'Tests', calibrate: 'Calibrate', sensitivity: 'Sensitivity' };
let current = null;

function route() {
	const { view } = parseHash();
	const name = VIEWS[view] ? view : 'run';
	if (current) current.unmount();
	const main = document.getElementById('main');
	main.replaceChildren();
	main.dataset.view = name;
	for (const a of document.querySelectorAll('nav a')) a.classList.toggle('active', a.dataset.view === name);
	document.title = `${TITLES[name]} · crashpulse`;
	current = VIEWS[name].mount(main);
}

window.addEventListener('hashchange', route);
route();
document.body.dataset.ready = '1';

api.health().then(ok => {
	const el = document.getElementById('health');
	el.textContent = ok ? 'daemon ok' : 'daemon not ok';
	el.className = ok ? 'health ok' : 'health bad';
}).catch(e => {
	const el = document.getElementById('health');
	el.textContent = e.status ? `daemon ${e.status}` : 'daemon unreachable';
	el.className = 'health bad';
});

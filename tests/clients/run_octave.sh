#!/usr/bin/env bash
# The MATLAB/Octave client (clients/matlab/*.m) under Debian's GNU Octave
# against a real daemon: simulate (the API's metrics), sweep (rows in grid
# order, design factors under scenario.design), optimise (its front),
# upload_test + calibrate (k_L = 130 kN/m found again from 100 kN/m within
# 0.5 %), a bad scenario (an error naming the field, id crashpulse:400), a
# cancelled job (crashpulse:job_cancelled).
# Ends with "N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
ROOT=$PWD
SUITE_VERBOSE=1
. tests/lib/suite.sh
. tests/clients/fixtures.sh
need_daemon run_octave
command -v octave >/dev/null || { bad "octave is missing (make deps-test)"; finish; }
make_test_tar || { bad "the test fixture"; finish; }
if ! start_daemon "$tmp/oct.db" "$tmp/daemon.log" --workers 2 --quiet; then
	bad "crashpulsed did not start: $(head -c 400 "$tmp/daemon.log")"; finish
fi
cat >"$tmp/t.m" <<EOF2
addpath('$ROOT/clients/matlab');
B = '$url';
tar = '$tmp/bl130.tar';
EOF2
cat >>"$tmp/t.m" <<'EOF2'
passed = 0; failed = 0;
function [p, f] = check(p, f, cond, name, why)
  if cond, p = p + 1; printf('ok   %s\n', name);
  else, f = f + 1; printf('FAIL %s: %s\n', name, why); end
end
r = crashpulse_simulate(B, struct('model', 'eidv', 'speed_kmh', 56));
r2 = crashpulse_request(B, 'GET', ['/api/v1/simulations/' r.id]);
[passed, failed] = check(passed, failed, strcmp(r.id, r2.id) && r.metrics.hic15 == r2.metrics.hic15 && r.valid, ...
  'simulate: the stored result', r.id);
rows = crashpulse_sweep(B, struct('model', 'eidv', 'speed_kmh', 50, 'grid', struct('speed_kmh', [40 50], 'mu2', [0.5 1 1.5])));
mu = cellfun(@(x) x.scenario.design.mu2, rows); sp = cellfun(@(x) x.scenario.speed_kmh, rows);
ix = cellfun(@(x) x.index, rows);
[passed, failed] = check(passed, failed, numel(rows) == 6 && isequal(ix, 0:5) && isequal(mu, [0.5 1 1.5 0.5 1 1.5]) ...
  && isequal(sp, [40 40 40 50 50 50]), 'sweep: rows in grid order, design under scenario.design', mat2str(mu));
p = struct('model', 'eidv', 'speed_kmh', 56, 'variables', struct('mu2', [0.1 0.9]), ...
  'objectives', {{'hic15', 'max_deformation_m'}}, 'algorithm', 'nsga2', 'population', 16, 'generations', 20, 'seed', 5);
res = crashpulse_optimise(B, p);
[passed, failed] = check(passed, failed, isfield(res, 'front') && numel(res.front) > 0, 'optimise: its front', 'no front');
t = crashpulse_upload_test(B, tar);
[passed, failed] = check(passed, failed, ischar(t.id) && numel(t.id) == 64, 'upload_test: the analysis', 'no id');
target = struct('quantity', 'pulse', 'test', t.id, 'cfc', 60);
cal = struct('model', 'bl', 'speed_kmh', 50, 'variables', struct('k_L', struct('min', 50000, 'max', 200000, 'start', 100000)), ...
  'cases', {{struct('speed_kmh', 50, 'targets', {{target}})}}, 'max_evaluations', 200);
fit = crashpulse_calibrate(B, cal);
k = fit.variables.k_L;
[passed, failed] = check(passed, failed, abs(k - 130000) <= 0.005 * 130000, sprintf('calibrate: k_L %.6g N/m (true 130000, 0.5 %%)', k), '');
try
  crashpulse_simulate(B, struct('model', 'eidv', 'speed_kmh', 560));
  [passed, failed] = check(passed, failed, false, 'a bad scenario raises', 'no error');
catch err
  [passed, failed] = check(passed, failed, strcmp(err.identifier, 'crashpulse:400') && ~isempty(strfind(err.message, '''speed_kmh''')), ...
    'a bad scenario: crashpulse:400 naming speed_kmh', err.message);
end
big = struct('model', 'eidv', 'speeds_kmh', [40 50 60], 'speed_kmh', 40, 'variables', struct('mu2', [0.1 0.9]), ...
  'objectives', {{'hic15', 'max_deformation_m'}}, 'algorithm', 'nsga2', 'population', 64, 'generations', 300, 'seed', 98);
job = crashpulse_submit(B, 'optimizations', big);
crashpulse_request(B, 'DELETE', ['/api/v1/jobs/' job.id]);
try
  crashpulse_wait(B, job.id);
  [passed, failed] = check(passed, failed, false, 'a cancelled job raises', 'it returned');
catch err
  [passed, failed] = check(passed, failed, strcmp(err.identifier, 'crashpulse:job_cancelled'), 'a cancelled job: crashpulse:job_cancelled', err.identifier);
end
printf('%d passed, %d failed\n', passed, failed);
EOF2
# the script's functions need it to start with a statement (Octave: a script file)
( cd "$tmp" && timeout 300 octave --no-gui --no-window-system --quiet --norc t.m ) >"$tmp/client.log" 2>&1
grep -v 'execution_exception' "$tmp/client.log" >"$tmp/client2.log"
tally "$tmp/client2.log"
finish

function rows = crashpulse_sweep(base, spec, show_progress)
% CRASHPULSE_SWEEP  A sweep job (a grid of scenarios), waited for: its rows
% as a cell array of structs in grid order (row.index, row.scenario with
% swept design factors under row.scenario.design, row.metrics, row.valid).
  if nargin < 3, show_progress = false; end
  job = crashpulse_submit(base, 'sweeps', spec);
  if ~strcmp(job.status, 'done')
    crashpulse_wait(base, job.id, show_progress);
  end
  txt = crashpulse_request(base, 'GET', ['/api/v1/jobs/' job.id '/result.jsonl']);
  lines = strsplit(strtrim(txt), sprintf('\n'));
  rows = cellfun(@jsondecode, lines, 'UniformOutput', false);
end

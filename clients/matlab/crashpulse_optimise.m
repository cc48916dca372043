function result = crashpulse_optimise(base, problem, show_progress)
% CRASHPULSE_OPTIMISE  An optimisation (docs/optim.md), submitted and waited
% for: result.best (one objective) or result.front (several).
  if nargin < 3, show_progress = false; end
  job = crashpulse_submit(base, 'optimizations', problem);
  result = crashpulse_wait(base, job.id, show_progress);
end

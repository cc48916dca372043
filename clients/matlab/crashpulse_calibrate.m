function result = crashpulse_calibrate(base, problem, show_progress)
% CRASHPULSE_CALIBRATE  A calibration (fit model parameters to targets, e.g.
% a measured test's pulse), submitted and waited for: result.variables holds
% the fitted values.
  if nargin < 3, show_progress = false; end
  job = crashpulse_submit(base, 'calibrations', problem);
  result = crashpulse_wait(base, job.id, show_progress);
end

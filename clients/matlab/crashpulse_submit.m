function job = crashpulse_submit(base, kind, problem)
% CRASHPULSE_SUBMIT  POST /api/v1/KIND (optimizations, sweeps, calibrations,
% sensitivities, ...): the job document (job.id, job.status).
  job = crashpulse_request(base, 'POST', ['/api/v1/' kind], problem);
end

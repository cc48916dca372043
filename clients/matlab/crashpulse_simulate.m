function r = crashpulse_simulate(base, scenario)
% CRASHPULSE_SIMULATE  One simulation: POST /api/v1/simulations.
%   r = crashpulse_simulate('http://127.0.0.1:8080', struct('model', 'eidv', 'speed_kmh', 56));
%   r.metrics.hic15, r.valid, r.id; with scenario.pulse = true, r.pulse.t_s etc.
  r = crashpulse_request(base, 'POST', '/api/v1/simulations?source=api', scenario);
end

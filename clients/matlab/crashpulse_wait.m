function result = crashpulse_wait(base, id, show_progress)
% CRASHPULSE_WAIT  Poll job ID until it ends; its result.
%   result = crashpulse_wait(base, id)        % quietly
%   result = crashpulse_wait(base, id, true)  % a progress line per poll (done/planned)
% A failed job raises 'crashpulse:job_failed' with its detail, a cancelled
% one 'crashpulse:job_cancelled'.
  if nargin < 3, show_progress = false; end
  while true
    j = crashpulse_request(base, 'GET', ['/api/v1/jobs/' id]);
    switch j.status
      case 'done'
        result = j.result;
        if show_progress, fprintf('%s done\n', id(1:12)); end
        return;
      case 'cancelled'
        error('crashpulse:job_cancelled', 'job %s was cancelled', id);
      case 'failed'
        d = 'failed';
        if isfield(j, 'error') && isfield(j.error, 'detail'), d = j.error.detail; end
        error('crashpulse:job_failed', 'job %s failed: %s', id, d);
    end
    if show_progress && isfield(j, 'progress') && isstruct(j.progress)
      fprintf('%s %s %d/%d evaluations\n', id(1:12), j.status, j.progress.done, j.progress.planned);
    end
    pause(0.3);
  end
end

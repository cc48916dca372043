function t = crashpulse_upload_test(base, file, speed_kmh)
% CRASHPULSE_UPLOAD_TEST  Upload a measured test: an ISO-MME folder as .tar,
% .tar.gz or .zip, or a CSV (speed_kmh needed).  Its analysis comes back;
% t.id names it in a calibration target {"quantity": "pulse", "test": t.id}.
  [~, ~, ext] = fileparts(file);
  switch lower(ext)
    case '.csv', ctype = 'text/csv';
    case '.zip', ctype = 'application/zip';
    case {'.gz', '.tgz'}, ctype = 'application/gzip';
    case '.tar', ctype = 'application/x-tar';
    otherwise, error('crashpulse:input', '%s: a test is a .csv, .tar, .tar.gz or .zip', file);
  end
  fid = fopen(file, 'r');
  if fid < 0, error('crashpulse:input', 'cannot open %s', file); end
  bytes = fread(fid, Inf, 'uint8=>uint8')';
  fclose(fid);
  path = '/api/v1/tests';
  if nargin >= 3 && ~isempty(speed_kmh)
    path = sprintf('%s?speed_kmh=%g', path, speed_kmh);
  end
  t = crashpulse_request(base, 'POST', path, bytes, ctype);
end

function doc = crashpulse_request(base, method, path, body, ctype)
% CRASHPULSE_REQUEST  One request to crashpulsed; the answer decoded.
%   doc = crashpulse_request(base, method, path)             % GET, DELETE
%   doc = crashpulse_request(base, 'POST', path, body)       % body: a struct (sent as JSON)
%   doc = crashpulse_request(base, 'POST', path, bytes, ctype) % raw bytes (a test upload)
% base is e.g. 'http://127.0.0.1:8080'.  A JSON answer comes back as
% jsondecode gives it; a 4xx/5xx raises an error 'crashpulse:STATUS'
% whose message is the problem's detail and field.
%
% MATLAB: webread / webwrite with weboptions.  GNU Octave 7's webwrite
% sends only form fields (never a raw JSON body), so under Octave a POST
% or DELETE goes through curl (system), a GET through webread.
  if nargin < 4, body = []; end
  if nargin < 5, ctype = 'application/json'; end
  url = [base path];
  if isstruct(body) || iscell(body)
    body = jsonencode(body);
  end
  octave = exist('OCTAVE_VERSION', 'builtin') ~= 0;
  if ~octave
    o = weboptions('MediaType', ctype, 'Timeout', 120, 'ContentType', 'text', 'RequestMethod', lower(method));
    try
      if strcmpi(method, 'GET') || strcmpi(method, 'DELETE')
        txt = webread(url, o);
      else
        txt = webwrite(url, body, o);
      end
    catch err
      error('crashpulse:http', '%s %s: %s', method, path, err.message);
    end
  elseif strcmpi(method, 'GET')
    try
      txt = webread(url, weboptions('ContentType', 'text', 'Timeout', 120));
    catch err
      error('crashpulse:http', 'GET %s: %s', path, err.message);
    end
  else
    [txt, status] = curl_request(method, url, body, ctype);
    if status >= 400 || status == 0
      p = struct('detail', txt, 'field', '');
      try
        p = jsondecode(txt);
      catch
      end
      f = '';
      if isfield(p, 'field') && ~isempty(p.field), f = sprintf(' (field ''%s'')', p.field); end
      d = txt;
      if isfield(p, 'detail'), d = p.detail; end
      error(sprintf('crashpulse:%d', status), '%s %s: %d %s%s', method, path, status, d, f);
    end
  end
  raw = numel(path) > 6 && (strcmp(path(end-5:end), '.jsonl') || strcmp(path(end-3:end), '.csv'));
  if ischar(txt) && ~isempty(txt) && any(txt(1) == '{[') && ~raw
    doc = jsondecode(txt);
  else
    doc = txt;
  end
end

function [txt, status] = curl_request(method, url, body, ctype)
  out = [tempname() '.out'];
  args = sprintf('curl -s -o %s -w "%%{http_code}" -X %s', out, method);
  inf = '';
  if ~isempty(body)
    inf = [tempname() '.in'];
    fid = fopen(inf, 'w');
    fwrite(fid, body);
    fclose(fid);
    args = sprintf('%s -H "Content-Type: %s" --data-binary @%s', args, ctype, inf);
  end
  [rc, code] = system(sprintf('%s "%s"', args, url));
  status = str2double(code);
  if rc ~= 0 || isnan(status), status = 0; end
  txt = '';
  if exist(out, 'file')
    fid = fopen(out, 'r');
    txt = char(fread(fid, Inf, 'uint8')');
    fclose(fid);
    delete(out);
  end
  if ~isempty(inf), delete(inf); end
end

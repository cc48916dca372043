"""The metrics table of a report page (report/report.c section_metrics):
each metric's cell holds its exact value in data-value and a number for
reading by unit (report_fmt_unit: about 3 significant digits, metres to
the mm, km/h and kg to 0.1, times in ms, energies in kJ, fractions in %),
the unit it is in beside it.

    metric_cell(page, name, v) -> None when the cell is right, else why
"""
import re

# the page's unit back to the result's: ms -> s, kJ -> J
_BACK = {"ms": 1e-3, "kJ": 1e3}
# half the resolution of a unit printed with fixed decimals, in the
# result's unit (mm of m, 0.1 km/h and kg, 0.1 ms)
_HALF = {"m": 5e-4, "km/h": 0.05, "kg": 0.05, "ms": 5e-5}


def metric_cell(page, name, v):
    m = re.search(r'<td class="num"(?: data-value="([^"]+)")?>([^<]*)</td><td>([^<]*)</td>'
                  r'<td class="mono">%s</td>' % re.escape(name), page)
    if not m:
        return "no row for %s" % name
    dv, text, shown = m.groups()
    if v is None:
        return None if text == "\u2013" and dv is None else "%s: %r shown for null" % (name, text)
    if dv is None or float(dv) != v:
        return "%s: data-value %s, result %r" % (name, dv, v)
    try:
        x = float(text)
    except ValueError:
        return "%s: %r is not a number" % (name, text)
    fraction = shown == "%" and re.search(r"_(risk|error)$", name)
    back = x / 100 if fraction else x * _BACK.get(shown, 1)
    if abs(back - v) > 5e-3 * abs(v) + _HALF.get(shown, 0) + 1e-300:
        return "%s: reads %s %s, result %r" % (name, text, shown, v)
    if len(re.sub(r"[-.]|e[-+]\d+$", "", text).lstrip("0")) > max(4, len(str(int(abs(x))))):
        return "%s: %s has more digits than reading needs" % (name, text)
    return None

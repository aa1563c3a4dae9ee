"""Read the rule table / output centres of the controller FCL and write a variant of it.

The writer edits a template (the checked-in ``firmware/config/seat_fuzzy.fcl``) instead of printing a new
file from scratch, so the result keeps its format, comments, ranges and input terms: only the consequents
of the 25 rules and (optionally) the output terms' points change. ``tools/fuzzygen`` validates the result.
Term order (contract): inputs NB, NS, Z, PS, PB = 0..4; output S, MS, M, MB, B = 0..4; ``rule[ec][e]``.
"""
from __future__ import annotations

import math
import re

IN_TERMS = ("NB", "NS", "Z", "PS", "PB")
OUT_TERMS = ("S", "MS", "M", "MB", "B")

_RULE = re.compile(r"(?P<head>RULE\s+\w+\s*:\s*IF\s+(?P<v1>\w+)\s+IS\s+(?P<t1>\w+)\s+AND\s+(?P<v2>\w+)\s+IS\s+"
                   r"(?P<t2>\w+)\s+THEN\s+(?P<out>\w+)\s+IS\s+)(?P<cons>\w+)(?P<tail>\s*;)")
_DEFUZZ = re.compile(r"DEFUZZIFY\s+(\w+)(.*?)END_DEFUZZIFY", re.S)
_TERM = re.compile(r"(?P<head>TERM\s+(?P<name>\w+)\s*:=\s*)(?P<pts>(\(\s*[-+0-9.eE]+\s*,\s*[-+0-9.eE]+\s*\)\s*)+)"
                   r"(?P<tail>;)")
_PT = re.compile(r"\(\s*([-+0-9.eE]+)\s*,\s*([-+0-9.eE]+)\s*\)")


class FclError(ValueError):
    """The FCL text lacks what this module needs (names line and problem)."""


def _line(text: str, pos: int) -> int:
    return text.count("\n", 0, pos) + 1


def _rule_matches(text: str):
    for m in _RULE.finditer(text):
        d = {m["v1"]: m["t1"], m["v2"]: m["t2"]}
        if set(d) != {"e", "ec"}:
            raise FclError(f"line {_line(text, m.start())}: rule must test e and ec, got {sorted(d)}")
        yield m, IN_TERMS.index(d["e"]), IN_TERMS.index(d["ec"])


def read_rules(text: str) -> list:
    """The 5x5 rule table ``rule[ec][e]`` (output term indices) of an FCL text."""
    table = [[None] * 5 for _ in range(5)]
    for m, ie, iec in _rule_matches(text):
        if table[iec][ie] is not None:
            raise FclError(f"line {_line(text, m.start())}: duplicate rule for e={IN_TERMS[ie]} ec={IN_TERMS[iec]}")
        table[iec][ie] = OUT_TERMS.index(m["cons"])
    for iec in range(5):
        for ie in range(5):
            if table[iec][ie] is None:
                raise FclError(f"no rule for e={IN_TERMS[ie]} ec={IN_TERMS[iec]}")
    return table


def read_out_centres(text: str) -> list:
    """The 5 output term centres (N*s/m): the x where each output triangle's membership is 1."""
    m = _DEFUZZ.search(text)
    if not m:
        raise FclError("no DEFUZZIFY block")
    centres = {}
    for t in _TERM.finditer(m.group(2)):
        pts = [(float(x), float(y)) for x, y in _PT.findall(t["pts"])]
        top = [x for x, y in pts if y == 1.0]
        if len(top) != 1:
            raise FclError(f"output term {t['name']}: expected one point with membership 1")
        centres[t["name"]] = top[0]
    try:
        return [centres[n] for n in OUT_TERMS]
    except KeyError as e:
        raise FclError(f"output term {e.args[0]} missing") from None


def flat(table) -> list:
    """Row-major flattening ``rule[ec][e]`` -> 25 ints (the plant's ``fuzzy.rules`` order)."""
    return [int(v) for row in table for v in row]


def unflat(rules) -> list:
    """25 ints -> 5x5 ``rule[ec][e]``."""
    rules = [int(v) for v in rules]
    if len(rules) != 25 or any(not 0 <= v <= 4 for v in rules):
        raise ValueError("need 25 rule consequents in 0..4")
    return [rules[5 * i:5 * i + 5] for i in range(5)]


def _fmt(x: float) -> str:
    return repr(int(x)) if float(x).is_integer() else repr(float(x))


def write_variant(template: str, rules, out_centres=None, note: str = "") -> str:
    """The template FCL with new rule consequents (25 ints, ``rule[ec][e]`` row-major) and optional output centres.

    Parameters
    ----------
    template : str
        FCL text (``firmware/config/seat_fuzzy.fcl``).
    rules : sequence of 25 int
        New consequents, 0=S..4=B.
    out_centres : sequence of 5 float, optional
        New output centres in N*s/m, strictly increasing; the triangles are rewritten as the Ruspini
        partition on them (shoulders at the first and last centre).
    note : str
        A comment put at the top (what produced the file).
    """
    table = unflat(rules)
    out = []
    last = 0
    for m, ie, iec in _rule_matches(template):
        out.append(template[last:m.start("cons")])
        out.append(OUT_TERMS[table[iec][ie]])
        last = m.end("cons")
    out.append(template[last:])
    text = "".join(out)
    if read_rules(text) != table:  # every (e, ec) pair present exactly once
        raise FclError("template rule block incomplete")
    if out_centres is not None:
        c = [float(v) for v in out_centres]
        if len(c) != 5 or any(b <= a for a, b in zip(c, c[1:])):
            raise ValueError("output centres must be 5 strictly increasing numbers")
        pts = {0: [(c[0], 1), (c[1], 0)], 4: [(c[3], 0), (c[4], 1)]}
        for k in (1, 2, 3):
            pts[k] = [(c[k - 1], 0), (c[k], 1), (c[k + 1], 0)]
        m = _DEFUZZ.search(text)
        body = m.group(2)

        def repl(t):
            k = OUT_TERMS.index(t["name"])
            return t["head"] + " ".join(f"({_fmt(x)}, {y})" for x, y in pts[k]) + t["tail"]

        new_body = _TERM.sub(repl, body)
        new_body = re.sub(r"RANGE\s*:=\s*\(\s*[-+0-9.eE]+\s*\.\.\s*[-+0-9.eE]+\s*\)",
                          f"RANGE := ({_fmt(c[0])} .. {_fmt(c[4])})", new_body)
        # DEFAULT must lie in the new RANGE on the 1/16 N*s/m grid (tools/fuzzygen): the midpoint, as the firmware's
        new_body = re.sub(r"DEFAULT\s*:=\s*[-+0-9.eE]+\s*;",
                          f"DEFAULT := {_fmt(math.floor((c[0] + c[4]) * 8) / 16)};", new_body)
        text = text[:m.start(2)] + new_body + text[m.end(2):]
    if note:
        text = "(* " + note.replace("*)", "* )") + " *)\n" + text
    return text

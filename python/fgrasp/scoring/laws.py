"""Friction laws written as text, ``"norm(0.5, 0.1)"``: a scipy.stats distribution by name."""

from __future__ import annotations

import ast
import math

from fgrasp import _validate as v
from fgrasp.robust import check_law

__all__ = ["parse_law"]


def parse_law(text: str, name: str = "friction"):
    """The frozen scipy.stats distribution ``text`` names, e.g. ``"norm(0.5, 0.1)"``,
    ``"uniform(0.2, 0.8)"`` or ``"lognorm(0.5, scale=0.5)"``: a distribution's name and numbers
    (positional or as keywords). Nothing but numbers is evaluated.

    Raises ValueError naming ``name`` for anything else or an unknown distribution.
    """
    from scipy import stats

    expected = 'a scipy.stats distribution and its parameters, like "norm(0.5, 0.1)"'
    if not isinstance(text, str):
        raise v.fail(name, expected, text)
    try:
        call = ast.parse(text.strip(), mode="eval").body
    except SyntaxError:
        raise v.fail(name, expected, text) from None
    if not (isinstance(call, ast.Call) and isinstance(call.func, ast.Name)):
        raise v.fail(name, expected, text)
    law = getattr(stats, call.func.id, None)
    if not isinstance(law, (stats.rv_continuous, stats.rv_discrete)):
        raise v.fail(name, "the name of a scipy.stats distribution", call.func.id)

    def number(node):
        try:
            value = ast.literal_eval(node)
        except ValueError:
            raise v.fail(name, "numbers as the parameters", ast.unparse(node)) from None
        return v.real(value, name)

    args = [number(a) for a in call.args]
    kwargs = {k.arg: number(k.value) for k in call.keywords}
    try:
        frozen = law(*args, **kwargs)
        median = float(frozen.ppf(0.5))
    except (TypeError, ValueError) as e:
        raise v.fail(name, f"valid parameters of {call.func.id} ({e})", text) from None
    if math.isnan(median):  # scipy answers NaN for parameters outside the family's domain
        raise v.fail(name, f"valid parameters of {call.func.id}", text)
    return check_law(frozen, name)

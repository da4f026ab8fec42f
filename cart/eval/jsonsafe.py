"""Strict JSON for summary lines: NaN and infinities (e.g. no successful trial to time) become null."""

from __future__ import annotations

import math


def json_safe(obj):
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_safe(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj

"""JSON output shared by every layer: non-finite floats and numpy values made valid JSON (no rclpy)."""
from __future__ import annotations

import json
import math
from pathlib import Path

__all__ = ["json_safe", "write_json"]


def json_safe(obj):
    """``obj`` with non-finite floats replaced by the strings 'inf', '-inf', 'nan' (valid JSON)."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return "nan" if math.isnan(obj) else ("inf" if obj > 0 else "-inf")
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if hasattr(obj, "tolist"):
        return json_safe(obj.tolist())
    return obj


def write_json(path: str | Path, obj) -> None:
    """``obj`` (through :func:`json_safe`) as indented JSON with a final newline."""
    Path(path).write_text(json.dumps(json_safe(obj), indent=2) + "\n")
